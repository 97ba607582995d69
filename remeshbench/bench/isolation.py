"""Run one method on one mesh in a process of its own, so that a crash, a hang or a memory blow-up
becomes a recorded status (the paper's "Nan") instead of a dead benchmark.

Each task runs in a fresh child of a warm fork server (:mod:`~remeshbench.bench.forkserver`:
the imports are done once per method, the isolation is the same as a fresh interpreter's); when
no fork server can be started the task runs in a fresh interpreter instead (``start`` in the
result says which). Its limits (:mod:`~remeshbench.bench.limits`) are judged on the CPU time of
its process group, with a wall-clock backstop, and on its memory.

Statuses: ``ok``; ``target_not_reached`` (a valid result that missed the asked vertex count,
kept and evaluated); ``exception`` (the method raised; message kept); ``crash`` (killed by a
signal, e.g. a segfault in a C++ competitor); ``timeout`` (CPU limit or wall backstop); ``oom``
(memory limit hit); ``unavailable`` (an optional dependency is missing); ``invalid_output`` is
decided later by the runner from the metrics' validity fields.
"""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..results import Status
from . import tempdirs
from .forkserver import ForkServerError, default_pool
from .limits import TaskLimits, default_memory_mb, kill_group, monitor

__all__ = ["RunResult", "run_isolated", "child_environment", "WARM_ENV"]

#: Set to ``0`` to run every task in a fresh interpreter (no fork server), e.g. to compare.
WARM_ENV = "REMESHBENCH_FORKSERVER"


@dataclasses.dataclass
class RunResult:
    """Outcome of one isolated run.

    Attributes
    ----------
    status : str
    vertices : (n, 3) float64 or None
    faces : (m, 3) int64 or None
    seconds : float
        Wall time of the method's remesh call alone (no I/O, no process start); NaN if unknown.
    wall_seconds : float
        The task's process from its start to its end (start-up and I/O included).
    peak_rss_mb : float
        Peak resident memory of the task's process (input copy and imports included).
    info : dict
    error : str
    search_seconds : float
        The whole remesh call, a size-knob search included (= ``seconds`` without a search).
    knob : str
        Name of the searched size knob ("" when the method took the count directly).
    knob_tries : list of dict
        Every run of the search: ``{"value", "vertices", "seconds"}`` (also those finished before
        a timeout or a crash).
    cpu_seconds : float
        CPU time (user + system) of the task's process group, children included: what the time
        limit is judged on.
    limits : dict
        The limits the task ran under (:meth:`TaskLimits.describe`).
    start : str
        ``"fork-server"`` or ``"fresh-process"``.
    server_seconds : float
        Time spent starting the method's fork server for this task (0 once it runs).
    """

    status: str
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    seconds: float = float("nan")
    wall_seconds: float = float("nan")
    peak_rss_mb: float = float("nan")
    method_version: str = ""
    info: dict = dataclasses.field(default_factory=dict)
    error: str = ""
    search_seconds: float = float("nan")
    knob: str = ""
    knob_tries: list = dataclasses.field(default_factory=list)
    error_type: str = ""
    cpu_seconds: float = float("nan")
    limits: dict = dataclasses.field(default_factory=dict)
    start: str = ""
    server_seconds: float = 0.0

    @property
    def tries(self) -> int:
        """Number of runs of the method (1 without a size search)."""
        return len(self.knob_tries) or (0 if self.vertices is None else 1)


def child_environment() -> dict:
    """Environment for a child Python that imports the SAME remeshbench as this process.

    The child runs in its own directory (``python -m`` puts the working directory first on
    ``sys.path``, where a source checkout would shadow the installed, compiled package), and the
    directory this process imported remeshbench from goes first on ``PYTHONPATH``.
    """
    package_parent = str(Path(__file__).resolve().parents[2])  # remeshbench/bench/isolation.py
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [package_parent] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


def _tail(path: Path, size: int = 8192) -> str:
    """The last ``size`` bytes of a log file, decoded (what a failure message quotes)."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - size))
            return fh.read().decode(errors="replace")
    except OSError:
        return ""


class _Fresh:
    """A task in a fresh interpreter (``python -m remeshbench.bench.worker JOB``): the fallback
    when no fork server runs. Same interface as :class:`~remeshbench.bench.forkserver.Spawned`."""

    def __init__(self, job: Path, env: dict, memory_mb):
        def isolate():  # in the child, before exec
            if memory_mb:
                limit = int(memory_mb) * 2**20
                resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            os.setsid()  # own process group, so a timeout kills the method's children too

        # output goes to files, not pipes: a verbose method cannot grow this process, and a
        # grandchild holding an inherited pipe open cannot keep us waiting for EOF
        with open(job / "stdout.log", "wb") as out, open(job / "stderr.log", "wb") as err:
            self.proc = subprocess.Popen([sys.executable, "-m", "remeshbench.bench.worker",
                                          str(job)], stdout=out, stderr=err,
                                         stdin=subprocess.DEVNULL, cwd=job, env=env,
                                         preexec_fn=isolate)
        self.pid = self.proc.pid
        self.status = None
        self.cpu = float("nan")
        self.maxrss_kb = 0
        self.lost, self.error = False, ""

    def wait(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while True:
            try:
                pid, status, usage = os.wait4(self.pid, os.WNOHANG)
            except ChildProcessError:
                self.status = self.proc.returncode if self.proc.returncode is not None else -9
                return True
            if pid:
                self.status = os.waitstatus_to_exitcode(status)
                self.proc.returncode = self.status  # reaped here; Popen must not wait again
                self.cpu = usage.ru_utime + usage.ru_stime
                self.maxrss_kb = usage.ru_maxrss
                return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.02)


def _start(method: str, job: Path, memory_mb, pool):
    """The task's process: forked by the method's fork server, else a fresh interpreter.

    Returns (process, how, seconds spent starting a fork server for it: 0 once one runs).
    """
    env = child_environment()
    t = time.perf_counter()
    if os.environ.get(WARM_ENV, "1") != "0":
        try:
            server = (pool or default_pool()).server(method, env)
            started = time.perf_counter() - t
            return server.spawn(job, memory_mb), "fork-server", started
        except ForkServerError:
            pass  # e.g. a preload that kills the server: this task runs the cold way
    return _Fresh(job, env, memory_mb), "fresh-process", time.perf_counter() - t


def _read_tries(job: Path) -> tuple[str, list]:
    """(knob, tries) the method's size search finished, streamed by the worker one JSON object
    per line: what is known of a search whose task was killed."""
    try:
        lines = (job / "tries.jsonl").read_text().splitlines()
    except OSError:
        return "", []
    knob, out = "", []
    for line in lines:
        try:
            attempt = json.loads(line)
        except ValueError:
            break  # a line cut by the kill
        knob = attempt.pop("knob", knob) or knob
        out.append(attempt)
    return knob, out


def run_isolated(method: str, vertices, faces, *, params: dict | None = None,
                 target_vertices: int | None = None, timeout: float = 600.0,
                 memory_mb: int | None = None, window=None, wall_timeout: float | None = None,
                 knob_hint: dict | None = None, pool=None) -> RunResult:
    """Run ``method`` on ``(vertices (n, 3), faces (m, 3))`` in a process of its own.

    Parameters
    ----------
    method : str
        Registry name (:func:`remeshbench.methods.list_methods`).
    params : dict, optional
        Adapter parameters.
    target_vertices : int, optional
    timeout : float
        CPU seconds (user + system, the task's process group with its children) before the task
        is killed: status ``timeout``.
    memory_mb : int, optional
        Memory cap of the task (address space per process, resident memory of the group):
        status ``oom``. None: :func:`~remeshbench.bench.limits.default_memory_mb`; 0: no cap.
    window : (float, float), optional
        The accepted vertex counts as fractions of ``target_vertices``, for the method's size
        search (default the paper's [0.9, 1.3]; docs/protocol.md).
    wall_timeout : float, optional
        Wall-clock backstop; default ``WALL_BACKSTOP * timeout``.
    knob_hint : dict, optional
        ``{"knob", "value", "vertices", "target", "source"}``: where the method's size search
        starts (:mod:`~remeshbench.bench.knob_cache`).
    pool : ForkServerPool, optional
        Whose fork servers run the task (default: this process's pool).
    """
    if memory_mb is None:
        memory_mb = default_memory_mb()
    limits = TaskLimits.of(timeout, memory_mb)
    if wall_timeout is not None:
        limits = dataclasses.replace(limits, wall_seconds=float(wall_timeout))
    with tempfile.TemporaryDirectory(prefix="remeshbench-job-") as tmp:
        job = Path(tmp)
        tempdirs.mark_owned(job)  # removed by a later runner if this one is killed (tempdirs.py)
        np.save(job / "vertices.npy", np.asarray(vertices, dtype=np.float64))
        np.save(job / "faces.npy", np.asarray(faces, dtype=np.int64))
        (job / "job.json").write_text(json.dumps(
            {"method": method, "params": params or {}, "target": target_vertices,
             "window": list(window) if window else None, "knob_hint": knob_hint}))
        start = time.perf_counter()
        proc, how, server_seconds = _start(method, job, limits.memory_mb, pool)
        start += server_seconds  # the task's own process starts now
        watch = monitor().watch(proc.pid, limits)
        try:
            while not proc.wait(0.5):
                pass
        finally:
            kill_group(proc.pid)  # whatever the method started is ended with it (also on ^C)
            monitor().unwatch(watch)
        cpu = max(watch.cpu, proc.cpu if proc.cpu == proc.cpu else 0.0)
        knob, tries = _read_tries(job)
        common = {"wall_seconds": time.perf_counter() - start, "cpu_seconds": cpu,
                  "limits": limits.describe(), "start": how, "server_seconds": server_seconds,
                  "knob": knob, "knob_tries": tries}
        return _outcome(job, proc, watch, limits, common)


def _outcome(job: Path, proc, watch, limits: TaskLimits, common: dict) -> RunResult:
    """What a finished task process left: a limit's verdict, a crash, or its result files."""
    cpu = common["cpu_seconds"]
    over_cpu = watch.verdict == "cpu" or cpu > limits.cpu_seconds
    if over_cpu or watch.verdict == "wall":
        why = (f"used {cpu:.1f} s of CPU, over the limit of {limits.cpu_seconds:g} s"
               if over_cpu else
               f"no result after {limits.wall_seconds:g} s of wall time (the backstop, "
               f"{limits.wall_seconds / limits.cpu_seconds:g} x the CPU limit of "
               f"{limits.cpu_seconds:g} s) with {cpu:.1f} s of CPU used")
        return RunResult(Status.TIMEOUT, error=why + "; killed", **common)
    if watch.verdict == "memory":
        return RunResult(Status.OOM, error=f"resident memory of the task's processes reached "
                                           f"{watch.rss_peak_mb:.0f} MB, over the cap of "
                                           f"{limits.memory_mb} MB; killed", **common)
    result_file = job / "result.json"
    if proc.lost or proc.status is None or proc.status < 0 or not result_file.exists():
        tail = _tail(job / "stderr.log").strip().splitlines()[-3:]
        if proc.lost:
            why = proc.error
        elif proc.status is not None and proc.status < 0:
            sig = -proc.status
            why = f"killed by signal {sig} ({signal.Signals(sig).name})"
        else:
            why = f"exited with code {proc.status} without a result"
        status = Status.CRASH
        if limits.memory_mb and any("MemoryError" in line or "bad_alloc" in line
                                    for line in tail):
            status = Status.OOM
        return RunResult(status, error=why + ("; " + " | ".join(tail) if tail else ""), **common)
    record = json.loads(result_file.read_text())
    common["knob_tries"] = record.get("knob_tries") or common["knob_tries"]
    common["knob"] = record.get("knob") or common["knob"]
    out = RunResult(record["status"], seconds=record.get("seconds", float("nan")),
                    peak_rss_mb=record.get("peak_rss_mb", float("nan")),
                    method_version=record.get("method_version", ""),
                    info=record.get("info", {}), error=record.get("error", ""),
                    search_seconds=record.get("search_seconds", float("nan")),
                    error_type=record.get("error_type", ""), **common)
    if (job / "out_vertices.npy").exists():
        out.vertices = np.load(job / "out_vertices.npy")
        out.faces = np.load(job / "out_faces.npy")
    return out
