"""What earlier tasks taught: the knob value that gave a method its size on a mesh, and what a
task cost. Used to start size searches where they ended before and to schedule by cost.

A task's **knob key** is (method name, method version, params, mesh checksum, target): the same
computation up to the metrics' seed and the repeat. For each key the runner keeps the knob value
a size search kept (``info["size_search"]["final"]``) when that run landed inside the window and
the task ended ``ok`` or ``invalid_output`` -- starting there again reproduces the same result --
and, for every task, what it cost. It learns from three sources, newest last:

1. the **knob cache** of earlier runs on this machine (``$REMESHBENCH_KNOB_CACHE``, default
   ``~/.cache/remeshbench/knobs.jsonl``, one JSON object per finished task, appended; opt-out
   ``--no-knob-cache``), unless disabled;
2. the records of the run being **resumed**;
3. every task of this run as it finishes (e.g. the other seeds and repeats of a task).

A task whose key is known gets a **hint** (:meth:`KnobTable.hint`), passed to the method's size
search (:func:`remeshbench.methods.size_search.learned_start`): the search starts from that value,
and stops after that one run when it lands inside the window again. Every try is still recorded
in ``knob_tries``, and ``seconds`` is still the final run alone, so a hinted task's numbers mean
what an unhinted task's mean; ``info["size_search"]["start"]`` says where the search started.

What is not learnt, on purpose: the best try of a search that timed out, crashed or missed the
window. Starting such a task from there could change its outcome (a search that needed more CPU
time than its limit from the estimate may fit from a better start), so a rerun would no longer
repeat the first run's statuses. Those tasks search from the estimate again, as the first time.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import statistics
import threading
import time
from pathlib import Path

from .._json import jsonable
from ..datasets import cache_dir
from ..results import Status

__all__ = ["KNOB_CACHE_ENV", "knob_cache_path", "knob_key", "KnobTable"]

KNOB_CACHE_ENV = "REMESHBENCH_KNOB_CACHE"

#: Statuses whose kept knob is learnt (when its count lies in the window): starting there again
#: reproduces the same result. A timeout, a crash or a missed window is not learnt: a search
#: started elsewhere could end differently (e.g. ``ok`` after a first run's ``timeout``), and a
#: rerun must give the statuses and numbers of the run it repeats.
_LEARNABLE = (Status.OK, Status.INVALID_OUTPUT)


def knob_cache_path() -> Path:
    """``$REMESHBENCH_KNOB_CACHE``, else ``knobs.jsonl`` in the datasets' cache folder."""
    env = os.environ.get(KNOB_CACHE_ENV)
    if env:
        return Path(env)
    return cache_dir() / "knobs.jsonl"


def knob_key(name: str, version: str, params, mesh_sha256: str, target) -> str:
    """A short hash of what makes two tasks the same size search."""
    blob = json.dumps([name, version, jsonable(params or {}), mesh_sha256,
                       None if target is None else int(target)], sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _task_key(task) -> str:
    return knob_key(task.name, task.method_version, task.params, task.mesh_sha256, task.target)


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _kept(record: dict):
    """(knob, value, vertices) of the search's kept run when it lies in the search's window and
    the task ended ``ok`` or ``invalid_output``; else None."""
    knob = record.get("knob") or ""
    if not knob or record.get("status") not in _LEARNABLE:
        return None
    info = record.get("info") if isinstance(record.get("info"), dict) else {}
    search = info.get("size_search") if isinstance(info.get("size_search"), dict) else {}
    tries = [t for t in (search.get("tries") or record.get("knob_tries") or [])
             if isinstance(t, dict) and t.get("value") == search.get("final")]
    window = search.get("window")
    if not _finite(search.get("final")) or not tries or not isinstance(window, list):
        return None
    count = tries[0].get("vertices")
    if not (_finite(count) and len(window) == 2 and window[0] <= count <= window[1]):
        return None
    return knob, float(search["final"]), count


def _learnt(entry: dict) -> bool:
    """Whether a cache entry holds a knob to start from (see :func:`_kept`)."""
    return (_finite(entry.get("value")) and bool(entry.get("knob"))
            and entry.get("knob_status", entry.get("status")) in _LEARNABLE)


class KnobTable:
    """Knob values and costs by knob key, for one run.

    Parameters
    ----------
    cache : path-like or None
        The machine's knob cache file (read at once, appended to by :meth:`learn`); None: none.
    """

    def __init__(self, cache=None):
        self.path = Path(cache) if cache else None
        self._entries: dict = {}
        self._lock = threading.Lock()
        self.loaded = 0
        self.hints = 0
        if self.path is not None:
            self._read_cache()

    def _read_cache(self) -> None:
        try:
            lines = self.path.read_text().splitlines()
        except OSError:
            return
        for line in lines:
            try:
                entry = json.loads(line)
            except ValueError:
                continue  # a line cut by a kill, or written by a newer version
            if isinstance(entry, dict) and isinstance(entry.get("key"), str):
                self._entries[entry["key"]] = entry
        self.loaded = len(self._entries)
        if len(lines) > 2 * len(self._entries) + 1000:  # mostly superseded lines: compact
            tmp = self.path.with_name(self.path.name + f".{os.getpid()}.tmp")
            try:
                tmp.write_text("".join(json.dumps(e, sort_keys=True) + "\n"
                                       for e in self._entries.values()))
                os.replace(tmp, self.path)
            except OSError:
                tmp.unlink(missing_ok=True)

    def describe(self) -> dict:
        """For run.json: where the cache is, how much it knew, how many hints it gave."""
        return {"path": str(self.path) if self.path else None, "enabled": self.path is not None,
                "entries_loaded": self.loaded, "hints": self.hints}

    def seed_from_records(self, tasks, records) -> None:
        """Learn from the records of a run being resumed (task keys -> knob keys via ``tasks``)."""
        by_key = {t.key: t for t in tasks}
        for record in records:
            task = by_key.get(record.get("task_key"))
            if task is not None:
                self._remember(task, record)

    def _remember(self, task, record: dict) -> dict:
        entry = {"key": _task_key(task), "method": task.name, "version": task.method_version,
                 "params": jsonable(task.params or {}), "mesh_sha256": task.mesh_sha256,
                 "mesh_vertices": task.mesh_vertices, "target": task.target,
                 "status": record.get("status"), "tries": record.get("tries"),
                 "seconds": record.get("seconds"), "search_seconds": record.get("search_seconds"),
                 "wall_seconds": record.get("wall_seconds"),
                 "cpu_seconds": record.get("cpu_seconds"), "at": time.time()}
        kept = _kept(record)
        if kept is not None:
            entry.update(knob=kept[0], value=kept[1], vertices=kept[2],
                         knob_status=record.get("status"))
        with self._lock:
            old = self._entries.get(entry["key"])
            if kept is None and old is not None and _learnt(old):
                # e.g. a crash this time: keep the knob learnt before, take the new costs
                entry.update({k: old.get(k) for k in ("knob", "value", "vertices", "knob_status")})
            self._entries[entry["key"]] = entry
        return entry

    def learn(self, task, record: dict) -> None:
        """Remember a finished task (and append it to the machine's cache)."""
        if record.get("status") == Status.UNAVAILABLE:
            return
        entry = self._remember(task, record)
        if self.path is None:
            return
        line = json.dumps(jsonable(entry, nan_to_none=True), sort_keys=True) + "\n"
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "a") as fh:  # one short append per task: atomic enough
                fh.write(line)
        except OSError:
            pass  # a cache that cannot be written costs time on the next run, nothing else

    def hint(self, task) -> dict | None:
        """Where ``task``'s size search starts, or None (nothing known)."""
        with self._lock:
            entry = self._entries.get(_task_key(task))
        if not entry or not _learnt(entry):
            return None
        with self._lock:
            self.hints += 1
        return {"knob": entry["knob"], "value": entry["value"], "target": task.target,
                "vertices": entry.get("vertices"), "source": "knob-cache"}

    # -- expected cost, for scheduling --------------------------------------------------------

    def _rates(self) -> dict:
        """Seconds per input vertex of each method, median over what is known."""
        per: dict = {}
        with self._lock:
            entries = list(self._entries.values())
        for e in entries:
            cost = e.get("wall_seconds")
            if _finite(cost) and _finite(e.get("mesh_vertices")) and e["mesh_vertices"] > 0:
                per.setdefault(e["method"], []).append(cost / e["mesh_vertices"])
        return {m: statistics.median(v) for m, v in per.items()}

    def expected_costs(self, tasks) -> dict:
        """{task key: expected seconds}: the task's own cost when known (one run when its knob
        is known and landed in the window, the whole search otherwise), else its mesh's size
        times the method's seconds per vertex (the median over all methods when the method has
        never run here, 1 ms per vertex when nothing has)."""
        rates = self._rates()
        default = statistics.median(rates.values()) if rates else 1e-3
        out = {}
        for t in tasks:
            with self._lock:
                e = self._entries.get(_task_key(t))
            cost = None
            if e is not None and _finite(e.get("wall_seconds")):
                cost = e["wall_seconds"]
                one_run = (_finite(e.get("seconds")) and _finite(e.get("search_seconds"))
                           and e.get("status") == Status.OK and _learnt(e))
                if one_run:  # the next search stops at its first try
                    cost -= max(0.0, e["search_seconds"] - e["seconds"])
            if cost is None:
                cost = t.mesh_vertices * rates.get(t.name, default)
            out[t.key] = float(cost)
        return out
