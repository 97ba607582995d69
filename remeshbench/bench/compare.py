"""Compare two benchmark runs task by task, as asv's ``compare`` does: a CI gate that cannot be
fooled (the rules and their reasons: docs/protocol.md and docs/track-regressions.md).

Tasks are matched on (group, mesh, method, target_vertices) -- ``group`` only when both runs
record it (records written by hand may leave it empty). Each task gets one mark:

``newly failing``  ok in BASE, any other status in NEW (``target_not_reached``, ``unavailable``
                   included);
``missing``        in BASE, not in NEW (a dropped mesh or method, an unfinished run);
``new``            in NEW, not in BASE (the runs cover different methods or meshes);
``worse``          a metric moved in its bad direction beyond its threshold;
``at the limit``   ok in one run, ``timeout`` at the CPU limit in the other, where the ok run
                   used more than the limit / :data:`LIMIT_NOISE` CPU seconds: within what the
                   same work's CPU time moves between runs on one machine, so neither a
                   regression nor a fix (it fails only ``strict``);
``fixed``          failing in BASE, ok in NEW;
``better``         a metric moved in its good direction beyond its threshold, none got worse;
``skipped``        the method version, parameters, input or seed changed and ``skip_changed``
                   leaves such pairs out;
``unchanged``      nothing beyond a threshold (also: failing in both runs).

A pair whose method version, parameters, input checksum or seed changed is compared anyway and
says so (``version changed: 0.1.0 -> 0.2.0``): "I changed my remesher" is the common case, and
its regressions must fail the gate. ``newly failing``, ``worse``, ``missing`` and ``new`` fail
the comparison (the last two not with ``allow_missing``), and so does an unfinished run; an
empty run cannot be compared at all (exit 2).

Thresholds are each metric's declared noise (:data:`remeshbench.results.METRICS`, ``noise``):
what two equivalent runs may differ by. Metrics without a direction are judged only when a
threshold names them (a drift either way is ``worse``). Times (:data:`remeshbench.results.TIMES`)
are judged by a test on the repeats (:mod:`.compare_stats`). ``strict`` compares every metric
column bit for bit and fails on any difference.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
from pathlib import Path

from ..errors import InvalidInputError
from ..results import (HIGHER, ID_COLUMNS, LOWER, METRIC_COLUMNS, METRICS, TIMES, RunData,
                       RunWriter, Status, load_run)
from .compare_stats import judge_times
from .limits import LIMIT_NOISE, recorded_cpu_limits

__all__ = ["Threshold", "parse_threshold", "default_thresholds", "compare_runs", "Comparison",
           "Entry", "MetricChange", "HEADLINE", "MARKS", "write_baseline"]

#: Quality metrics summarised per method (mean difference NEW - BASE).
HEADLINE = ("Q_min", "Q_avg", "Hd", "Md", "min_angle_deg")
#: Marks, most urgent first (the order of the Markdown table).
MARKS = ("newly failing", "missing", "new", "worse", "at the limit", "fixed", "better", "skipped",
         "unchanged")
#: Marks that fail a comparison (``missing`` and ``new`` unless missing tasks are allowed).
FAILING = ("newly failing", "missing", "new", "worse")
#: What a changed pair is changed in: (column, name in the note).
CHANGE_COLUMNS = (("method_version", "version"), ("params", "parameters"),
                  ("mesh_sha256", "input"), ("seed", "seed"))


@dataclasses.dataclass(frozen=True)
class Threshold:
    """How large a change must be to count: beyond ``absolute`` and beyond ``relative`` x |BASE|
    (whichever are given). For times the relative part is the factor: 0.1 = 10 % slower."""

    absolute: float | None = None
    relative: float | None = None

    def exceeded(self, base: float, new: float) -> bool:
        limit = max(self.absolute or 0.0, (self.relative or 0.0) * abs(base))
        return abs(new - base) > limit

    def factor(self, base: float) -> float:
        """The relative change a time must exceed (an absolute threshold over BASE)."""
        if self.relative is not None:
            return self.relative
        return (self.absolute or 0.0) / base if base > 0 else 0.0

    @classmethod
    def from_text(cls, text: str) -> "Threshold":
        """``"0.01"`` (absolute), ``"5%"`` (relative) or ``"1e-9+5%"`` (both) -- the form
        ``str`` gives back."""
        absolute = relative = None
        for part in str(text).replace(" ", "").split("+"):
            if part.endswith("%"):
                relative = float(part[:-1]) / 100
            elif part:
                absolute = float(part)
        return cls(absolute, relative)

    def __str__(self):
        parts = ([f"{self.absolute:g}"] if self.absolute is not None else []) + (
            [f"{100 * self.relative:g}%"] if self.relative is not None else [])
        return "+".join(parts) or "0"


def default_thresholds(strict: bool = False) -> dict:
    """metric -> :class:`Threshold`: the declared noise of every metric and time, or zero for
    every metric column with ``strict`` (times are then not judged)."""
    if strict:
        return {m: Threshold(absolute=0.0) for m in METRIC_COLUMNS if m != "reason"}
    out = {m: Threshold.from_text(info.noise) for m, info in METRICS.items()}
    out.update({m: Threshold.from_text(info.noise) for m, info in TIMES.items()})
    return out


def parse_threshold(text: str) -> tuple[str, Threshold]:
    """``"Q_min=0.05"`` (absolute) or ``"Hd=10%"`` (relative to BASE) -> (metric, Threshold).

    Raises
    ------
    InvalidInputError
        Not ``METRIC=VALUE[%]``, an unknown metric, or a negative value.
    """
    match = re.fullmatch(r"\s*([A-Za-z0-9_]+)\s*=\s*([0-9.eE+-]+)\s*(%?)\s*", text or "")
    if not match:
        raise InvalidInputError(f"threshold {text!r} is not METRIC=VALUE or METRIC=VALUE%")
    name, number, percent = match.groups()
    if name not in METRICS and name not in TIMES:
        raise InvalidInputError(f"threshold {text!r}: unknown metric {name!r}")
    try:
        value = float(number)
    except ValueError:
        raise InvalidInputError(f"threshold {text!r}: {number!r} is not a number") from None
    if not value >= 0:
        raise InvalidInputError(f"threshold {text!r}: must be >= 0")
    return name, (Threshold(relative=value / 100) if percent else Threshold(absolute=value))


@dataclasses.dataclass
class MetricChange:
    """One metric of one task: BASE and NEW values (medians over repeats) and the judgement."""

    metric: str
    base: float
    new: float
    mark: str  # worse / better / noisy
    note: str = ""

    def describe(self) -> str:
        if self.metric in TIMES and self.base > 0 and math.isfinite(self.new):
            text = f"{self.metric} x{self.new / self.base:.2f}"
        else:
            text = f"{self.metric} {_fmt(self.base)} -> {_fmt(self.new)}"
            if math.isfinite(self.base) and math.isfinite(self.new):
                text += f" ({self.new - self.base:+.3g})"
        return text + (f" [{self.note}]" if self.note else "")


@dataclasses.dataclass
class Entry:
    """One task key compared: its mark, why, what changed between the runs, and the metrics
    that moved."""

    key: dict
    mark: str
    reason: str = ""
    base_status: str = ""
    new_status: str = ""
    changes: list = dataclasses.field(default_factory=list)
    n_base: int = 0
    n_new: int = 0
    changed: list = dataclasses.field(default_factory=list)  # "version changed: a -> b", ...

    def summary(self, limit: int = 4) -> str:
        # worse first, the headline metrics first among them
        rank = {m: i for i, m in enumerate(HEADLINE)}
        shown = sorted(self.changes, key=lambda c: (c.mark != "worse",
                                                    rank.get(c.metric, len(rank))))
        text = "; ".join(c.describe() + ("" if c.mark in ("worse", "better") else f" {c.mark}")
                         for c in shown[:limit])
        if len(shown) > limit:
            text += f"; +{len(shown) - limit} more"
        return "; ".join(t for t in ("; ".join(self.changed), self.reason, text) if t)


@dataclasses.dataclass
class Comparison:
    """Result of :func:`compare_runs`.

    Attributes
    ----------
    problems : list of str
        Run-level reasons to fail (an unfinished run); warnings instead with ``allow_missing``.
    fatal : str
        Why the runs could not be compared at all (an empty run); "" when they could.
    """

    base: dict  # {"path", "label", "environment"}
    new: dict
    entries: list
    methods: list  # per-method aggregates (dicts)
    thresholds: dict  # metric -> threshold text, for every judged metric
    warnings: list
    problems: list = dataclasses.field(default_factory=list)
    fatal: str = ""
    allow_missing: bool = False
    strict: bool = False

    def counts(self) -> dict:
        out = {mark: 0 for mark in MARKS}
        for entry in self.entries:
            out[entry.mark] += 1
        return out

    def failing_marks(self) -> tuple:
        """The marks that fail this comparison."""
        marks = [m for m in FAILING if not (self.allow_missing and m in ("missing", "new"))]
        return tuple(marks + (["at the limit", "fixed", "better"] if self.strict else []))

    @property
    def failed(self) -> bool:
        """True when a task fails the gate (:meth:`failing_marks`) or a run-level problem does."""
        failing = self.failing_marks()
        return bool(self.fatal or self.problems or any(e.mark in failing for e in self.entries))

    @property
    def verdict(self) -> str:
        return "could not compare" if self.fatal else ("FAIL" if self.failed else "ok")

    @property
    def exit_code(self) -> int:
        """0 clean, 1 a regression (a failing mark or an unfinished run), 2 could not compare."""
        return 2 if self.fatal else (1 if self.failed else 0)


def _fmt(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "nan"
    return f"{value:.4g}"


def _finite(values) -> list[float]:
    out = []
    for v in values:
        try:
            f = float(v)
        except (TypeError, ValueError):
            continue
        if math.isfinite(f):
            out.append(f)
    return out


def _median(values: list[float]) -> float:
    if not values:
        return float("nan")
    s = sorted(values)
    mid = len(s) // 2
    return s[mid] if len(s) % 2 else 0.5 * (s[mid - 1] + s[mid])


def _judge_quality(metric: str, direction, base_rows, new_rows, threshold: Threshold):
    if metric not in base_rows.columns or metric not in new_rows.columns:
        return None
    b, n = _finite(base_rows[metric]), _finite(new_rows[metric])
    if not b and not n:
        return None
    if not b or not n:  # a value appeared or became NaN (not computable: the output broke)
        mark = "better" if not b else "worse"
        if direction is None:
            mark = "worse"
        return MetricChange(metric, _median(b), _median(n), mark,
                            "became NaN" if not n else "was NaN")
    base, new = _median(b), _median(n)
    if not threshold.exceeded(base, new):
        return None
    if direction is None:  # judged only because a threshold names it: a drift either way
        return MetricChange(metric, base, new, "worse", f"drift beyond {threshold}")
    improved = new > base if direction == HIGHER else new < base
    return MetricChange(metric, base, new, "better" if improved else "worse")


def _judge_time(metric: str, base_rows, new_rows, threshold: Threshold):
    if metric not in base_rows.columns or metric not in new_rows.columns:
        return None
    b, n = _finite(base_rows[metric]), _finite(new_rows[metric])
    if not b or not n or _median(b) <= 0:
        return None
    verdict = judge_times(b, n, threshold.factor(_median(b)))
    if verdict is None:
        return None
    return MetricChange(metric, _median(b), _median(n), verdict.mark, verdict.note())


def _first_line(text) -> str:
    text = str(text or "").strip()
    return text.splitlines()[0][:120] if text else ""


def _uniq(rows, column) -> list:
    if column not in rows.columns:
        return []
    out = []
    for value in rows[column]:
        value = json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else value
        if isinstance(value, float) and math.isnan(value):
            continue
        if value not in out:
            out.append(value)
    return out


def _changed(base_rows, new_rows) -> list[str]:
    """What differs between the two sides of a pair: ``["version changed: 1.0 -> 2.0"]``."""
    def show(values, column):
        text = ", ".join(str(v)[:12] if column == "mesh_sha256" else str(v) for v in values)
        return text[:60] or "-"

    out = []
    for column, what in CHANGE_COLUMNS:
        b, n = _uniq(base_rows, column), _uniq(new_rows, column)
        if b and n and b != n:
            out.append(f"{what} changed: {show(b, column)} -> {show(n, column)}")
    return out


def _at_the_limit(keyd: dict, rb, rn, limits: tuple, noise: float) -> str:
    """Why an ok <-> timeout pair is within the machine's noise of the CPU limit, or "".

    Both runs must record the same CPU limit for the task's group; every failing row must be a
    ``timeout`` that used the whole limit (not the wall-clock backstop of a hang); the ok rows'
    largest CPU time times ``noise`` must reach the limit."""
    lb, ln = (_group_limit(keyd, lim) for lim in limits)
    if lb is None or lb != ln or not (math.isfinite(noise) and noise >= 1):
        return ""
    if any("cpu_seconds" not in r.columns for r in (rb, rn)):
        return ""
    ok, failing = [], []
    for r in (rb, rn):
        for status, cpu in zip(r["status"], r["cpu_seconds"]):
            (ok if status == Status.OK else failing).append((status, float(cpu)))
    if not ok or not failing:
        return ""
    # 0.98: the monitor samples /proc twice a second, the kill lands a tick past the limit
    if any(s != Status.TIMEOUT or not (c >= 0.98 * lb) for s, c in failing):
        return ""
    used = max(c for _, c in ok)
    if not (used * noise >= lb):
        return ""
    return (f"timeout at the {lb:g} CPU s limit; the ok run used {used:.1f} CPU s, within the "
            f"machine's noise (x{noise:g}) of it")


def _group_limit(keyd: dict, limits: dict):
    if "group" in keyd:
        return limits.get(keyd["group"])
    return next(iter(limits.values())) if len(limits) == 1 else None


def _judge_pair(entry: Entry, rb, rn, judged, thresholds, skip_changed: bool,
                limits: tuple = ({}, {}), limit_noise: float = LIMIT_NOISE) -> None:
    """Set ``entry``'s mark, reason and metric changes from its BASE and NEW rows."""
    entry.changed = _changed(rb, rn)
    if entry.changed and skip_changed:
        entry.mark, entry.reason = "skipped", "left out (--skip-changed)"
        return
    base_ok, new_ok = (rb["status"] == Status.OK).all(), (rn["status"] == Status.OK).all()
    if base_ok != new_ok:
        why = _at_the_limit(entry.key, rb, rn, limits, limit_noise)
        if why:
            entry.mark, entry.reason = "at the limit", f"{entry.base_status} -> {entry.new_status}: {why}"
            return
    if base_ok and not new_ok:
        failing = rn[rn["status"] != Status.OK].iloc[0]
        entry.mark = "newly failing"
        entry.reason = f"{failing['status']}: {_first_line(failing.get('error', ''))}".rstrip(": ")
        return
    if new_ok and not base_ok:
        entry.mark, entry.reason = "fixed", f"was {entry.base_status}"
        return
    if not base_ok:
        entry.reason = f"failing in both ({entry.base_status} -> {entry.new_status})"
        return
    for metric in judged:
        if metric in TIMES:
            change = _judge_time(metric, rb, rn, thresholds[metric])
        else:
            change = _judge_quality(metric, METRICS[metric].direction, rb, rn,
                                    thresholds[metric])
        if change is not None:
            entry.changes.append(change)
    marks = {c.mark for c in entry.changes}
    entry.mark = "worse" if "worse" in marks else ("better" if "better" in marks else "unchanged")


def _judged_metrics(metrics, thresholds: dict, named: dict, strict: bool) -> list[str]:
    """The metrics a comparison judges: the given ones, else every metric with a direction,
    those a threshold names, and the times (none with ``strict``: every metric column)."""
    if metrics is not None:
        judged = list(metrics)
    elif strict:
        judged = [m for m in METRIC_COLUMNS if m != "reason"]
    else:
        judged = [m for m, info in METRICS.items() if info.direction in (HIGHER, LOWER)]
        judged += [m for m in named if m not in judged and m not in TIMES]
        judged += list(TIMES)
    unknown = [m for m in judged if m not in METRICS and m not in TIMES]
    if unknown:
        raise InvalidInputError(f"unknown metric(s): {', '.join(unknown)}")
    return judged


def _unfinished(run: RunData, side: str) -> str:
    """Why ``run`` is unfinished ("" when it finished, or does not say: a legacy file)."""
    meta = run.meta or {}
    keys = run.records["task_key"] if "task_key" in run.records.columns else []
    recorded = len(set(keys)) if len(keys) else len(run.records)
    total = meta.get("tasks_total")
    if "finished" in meta and not meta.get("finished"):
        return (f"{side} run did not finish (no end time in run.json; {recorded}"
                + (f" of {total}" if isinstance(total, int) else "") + " tasks recorded)")
    if isinstance(total, int) and recorded < total:
        return f"{side} run is incomplete: {recorded} of {total} tasks recorded"
    return ""


def compare_runs(base, new, *, thresholds: dict | None = None, metrics=None,
                 allow_missing: bool = False, skip_changed: bool = False,
                 strict: bool = False, limit_noise: float = LIMIT_NOISE) -> Comparison:
    """Compare run NEW against run BASE.

    Parameters
    ----------
    base, new : path-like or RunData
        Run directories or result files (anything :func:`remeshbench.results.load_run`
        reads), or already loaded runs.
    thresholds : dict, optional
        metric -> :class:`Threshold`, overriding :func:`default_thresholds`; a metric without a
        direction is judged only when named here.
    metrics : iterable of str, optional
        Judge only these metrics (default: every directional metric and every time).
    allow_missing : bool
        Tasks of one run only (``missing``, ``new``) and an unfinished run do not fail.
    skip_changed : bool
        Leave out of the verdict the pairs whose method version, parameters, input or seed
        changed (marked ``skipped``); by default they are judged, and marked as changed.
    strict : bool
        Bit-level: every metric column judged with a zero threshold, any difference fails.
    limit_noise : float
        An ok <-> timeout pair is ``at the limit`` (not ``newly failing`` / ``fixed``) when the
        ok run used more than the CPU limit / ``limit_noise`` (default :data:`LIMIT_NOISE`;
        1 turns the mark off).
    """
    base_run = base if isinstance(base, RunData) else load_run(base)
    new_run = new if isinstance(new, RunData) else load_run(new)
    named = dict(thresholds or {})
    used = {**default_thresholds(strict), **named}
    judged = _judged_metrics(metrics, used, named, strict)
    for metric in judged:
        used.setdefault(metric, Threshold(absolute=0.0))
    ga, gb, key_columns = _tasks(base_run.records, new_run.records)
    limits = (recorded_cpu_limits(base_run.meta), recorded_cpu_limits(new_run.meta))
    entries, pairs = [], []
    for key in list(ga) + [k for k in gb if k not in ga]:
        keyd = dict(zip(key_columns, key))
        if isinstance(keyd.get("target_vertices"), float) and math.isfinite(keyd["target_vertices"]):
            keyd["target_vertices"] = int(keyd["target_vertices"])
        if key not in gb or key not in ga:
            entries.append(_one_sided(keyd, ga.get(key), gb.get(key)))
            continue
        rb, rn = ga[key], gb[key]
        entry = Entry(keyd, "unchanged", base_status="/".join(_uniq(rb, "status")),
                      new_status="/".join(_uniq(rn, "status")), n_base=len(rb), n_new=len(rn))
        _judge_pair(entry, rb, rn, judged, used, skip_changed, limits, limit_noise)
        entries.append(entry)
        pairs.append((entry, rb, rn))
    comparison = Comparison(base_run.describe(), new_run.describe(), entries, [],
                            {m: str(used[m]) for m in judged}, [], allow_missing=allow_missing,
                            strict=strict)
    _run_level(comparison, base_run, new_run, ga, gb)
    comparison.methods = _aggregate(entries, pairs, [m for m in judged if m not in TIMES])
    return comparison


def _tasks(a, b):
    """The tasks of both runs by key, and the key's columns."""
    # records without a group (written by hand): tasks match on the rest of the key
    use_group = bool(len(a) and len(b)) and all(
        "group" in r.columns and (r["group"] != "").any() for r in (a, b))
    key_columns = (["group"] if use_group else []) + ["mesh", "method", "target_vertices"]

    def groups(frame):
        out = {}
        if not len(frame):
            return out
        for key, rows in frame.groupby(key_columns, sort=False, dropna=False):
            key = key if isinstance(key, tuple) else (key,)
            out[tuple("" if isinstance(k, float) and math.isnan(k) else k for k in key)] = rows
        return out

    return groups(a), groups(b), key_columns


def _one_sided(keyd: dict, rb, rn) -> Entry:
    """The entry of a task recorded in one run only: ``missing`` (BASE) or ``new`` (NEW)."""
    rows = rb if rb is not None else rn
    status = "/".join(_uniq(rows, "status"))
    if rb is not None:
        return Entry(keyd, "missing", "in BASE, not in NEW", base_status=status,
                     n_base=len(rows))
    return Entry(keyd, "new", "in NEW, not in BASE", new_status=status, n_new=len(rows))


def _run_level(comparison: Comparison, base_run, new_run, ga, gb) -> None:
    """Empty runs (fatal), unfinished runs and different sets of methods or meshes (problems),
    different machines (a warning)."""
    for side, run in (("BASE", base_run), ("NEW", new_run)):
        if not len(run.records):
            comparison.fatal = f"{side} ({run.path}) has no records: nothing to compare"
            return
    for side, run in (("BASE", base_run), ("NEW", new_run)):
        why = _unfinished(run, side)
        if why:
            (comparison.warnings if comparison.allow_missing else comparison.problems).append(why)
    for what, column in (("methods", "method"), ("meshes", "mesh")):
        b = set(base_run.records[column]) if column in base_run.records.columns else set()
        n = set(new_run.records[column]) if column in new_run.records.columns else set()
        if b != n:
            text = (f"different {what}: only in BASE {sorted(b - n) or '-'}, only in NEW "
                    f"{sorted(n - b) or '-'}")
            comparison.warnings.append(text + (" (allowed)" if comparison.allow_missing else ""))
    if base_run.describe()["machine"] != new_run.describe()["machine"]:
        comparison.warnings.append("the runs come from different machines: times are not "
                                   "comparable")


def _aggregate(entries, pairs, quality_metrics) -> list[dict]:
    """Per method: counts of marks, geometric mean of the time ratios (median NEW / median
    BASE of ``seconds`` per task) and mean differences NEW - BASE of the headline metrics, over
    the tasks ok in both runs and judged."""
    rows_of = {id(entry): (rb, rn) for entry, rb, rn in pairs}
    by_method: dict[str, dict] = {}
    headline = [m for m in HEADLINE if m in quality_metrics]
    for entry in entries:
        method = entry.key["method"]
        agg = by_method.setdefault(method, {"method": method, "tasks": 0,
                                            **{mark: 0 for mark in MARKS},
                                            "_log_ratios": [], "_diffs": {m: [] for m in headline}})
        agg["tasks"] += 1
        agg[entry.mark] += 1
        if entry.mark in ("missing", "new", "skipped", "newly failing", "at the limit",
                          "fixed") or entry.reason:
            continue
        rb, rn = rows_of[id(entry)]
        if "seconds" in rb.columns:
            tb, tn = _median(_finite(rb["seconds"])), _median(_finite(rn["seconds"]))
            if tb > 0 and tn > 0:
                agg["_log_ratios"].append(math.log(tn / tb))
        for metric in headline:
            if metric in rb.columns and metric in rn.columns:
                vb, vn = _median(_finite(rb[metric])), _median(_finite(rn[metric]))
                if math.isfinite(vb) and math.isfinite(vn):
                    agg["_diffs"][metric].append(vn - vb)
    out = []
    for agg in by_method.values():
        logs = agg.pop("_log_ratios")
        diffs = agg.pop("_diffs")
        agg["time_ratio_geomean"] = math.exp(sum(logs) / len(logs)) if logs else float("nan")
        agg["time_pairs"] = len(logs)
        agg["mean_diff"] = {m: (sum(v) / len(v) if v else float("nan")) for m, v in diffs.items()}
        out.append(agg)
    return out


# --- baselines ------------------------------------------------------------------------------

def write_baseline(run, out, columns) -> int:
    """Write a slim copy of ``run`` (identity columns, status and ``columns`` only) as a run
    directory at ``out``: small enough to commit, and loadable as BASE by :func:`compare_runs`.

    Returns the number of records written.
    """
    run = run if isinstance(run, RunData) else load_run(run)
    out = Path(out)
    if (out / "records.csv").exists():
        (out / "records.csv").unlink()
    if out.exists() and not any(out.iterdir()):
        shutil.rmtree(out)
    writer = RunWriter(out)
    meta = {k: v for k, v in run.meta.items() if k not in ("schema",)}
    meta["meshes"] = {m: {k: v for k, v in (meta.get("meshes", {}).get(m) or {}).items()
                          if k in ("source", "sha256_arrays", "sha256_bytes", "vertices", "faces")}
                      for m in meta.get("meshes", {})}
    meta["notes"] = (f"slim baseline of {run.path} (columns: {', '.join(columns)}); "
                     "regenerate with scripts/update-baseline")
    writer.write_meta(meta)
    keep = set(ID_COLUMNS) | {"status", "error"} | set(columns)
    count = 0
    for record in run.records.to_dict("records"):
        writer.append({k: (None if isinstance(v, float) and math.isnan(v) else v)
                       for k, v in record.items() if k in keep})
        count += 1
    return count
