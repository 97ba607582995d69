"""Run one method on one mesh in a child process, so that a crash, a hang or a memory blow-up
becomes a recorded status (the paper's "Nan") instead of a dead benchmark.

Statuses: ``ok``; ``target_not_reached`` (a valid result that missed the asked vertex count,
kept and evaluated); ``exception`` (the method raised; message kept); ``crash`` (killed by a
signal, e.g. a segfault in a C++ competitor); ``timeout``; ``oom`` (memory limit hit);
``unavailable`` (an optional dependency is missing); ``invalid_output`` is decided later by the
runner from the metrics' validity fields.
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

__all__ = ["RunResult", "run_isolated", "child_environment"]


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
        Whole child process, start-up included.
    peak_rss_mb : float
        Peak resident memory of the child (input copy and imports included).
    info : dict
    error : str
    search_seconds : float
        The whole remesh call, a size-knob search included (= ``seconds`` without a search).
    knob : str
        Name of the searched size knob ("" when the method took the count directly).
    knob_tries : list of dict
        Every run of the search: ``{"value", "vertices", "seconds"}``.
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

    @property
    def tries(self) -> int:
        """Number of runs of the method (1 without a size search)."""
        return len(self.knob_tries) or (0 if self.vertices is None else 1)


def _limit_memory(memory_mb):
    def apply():  # runs in the child before exec
        if memory_mb:
            limit = int(memory_mb) * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.setsid()  # own process group, so a timeout kills the method's children too

    return apply


def _kill_group(pgid: int) -> None:
    """SIGKILL the child's process group (the child called setsid, so pgid == its pid)."""
    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def child_environment() -> dict:
    """Environment for a child Python that imports the SAME remeshbench as this process.

    The child runs in its job directory (``python -m`` puts the working directory first on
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


def run_isolated(method: str, vertices, faces, *, params: dict | None = None,
                 target_vertices: int | None = None, timeout: float = 600.0,
                 memory_mb: int | None = None) -> RunResult:
    """Run ``method`` on ``(vertices (n, 3), faces (m, 3))`` in a fresh Python process.

    Parameters
    ----------
    method : str
        Registry name (:func:`remeshbench.methods.list_methods`).
    params : dict, optional
        Adapter parameters.
    target_vertices : int, optional
    timeout : float
        Seconds before the child (and its process group) is killed: status ``timeout``.
    memory_mb : int, optional
        Address-space limit of the child: exceeding it gives status ``oom``.
    """
    with tempfile.TemporaryDirectory(prefix="remeshbench-job-") as tmp:
        job = Path(tmp)
        np.savez(job / "input.npz", vertices=np.asarray(vertices, dtype=np.float64),
                 faces=np.asarray(faces, dtype=np.int64))
        (job / "job.json").write_text(json.dumps(
            {"method": method, "params": params or {}, "target": target_vertices}))
        start = time.perf_counter()
        # The child's output goes to files, not pipes: a verbose method cannot grow this process,
        # and a grandchild holding an inherited pipe open cannot keep us waiting for EOF.
        with open(job / "stdout.log", "wb") as out, open(job / "stderr.log", "wb") as err:
            proc = subprocess.Popen([sys.executable, "-m", "remeshbench.bench.worker", str(job)],
                                    stdout=out, stderr=err, stdin=subprocess.DEVNULL, cwd=job,
                                    env=child_environment(), preexec_fn=_limit_memory(memory_mb))
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                _kill_group(proc.pid)
                proc.wait()
                return RunResult(Status.TIMEOUT, wall_seconds=time.perf_counter() - start,
                                 error=f"no result after {timeout:g} s; killed")
            finally:
                _kill_group(proc.pid)  # whatever the method started is ended with it
        wall = time.perf_counter() - start
        stderr = _tail(job / "stderr.log")
        result_file = job / "result.json"
        if proc.returncode < 0 or not result_file.exists():
            sig = -proc.returncode if proc.returncode < 0 else None
            tail = stderr.strip().splitlines()[-3:]
            if sig is not None:
                name = signal.Signals(sig).name
                status, why = Status.CRASH, f"killed by signal {sig} ({name})"
            else:
                status, why = Status.CRASH, f"exited with code {proc.returncode} without a result"
            if memory_mb and any("MemoryError" in line or "bad_alloc" in line for line in tail):
                status = Status.OOM
            return RunResult(status, wall_seconds=wall, error=why + ("; " + " | ".join(tail)
                                                                      if tail else ""))
        record = json.loads(result_file.read_text())
        out = RunResult(record["status"], seconds=record.get("seconds", float("nan")),
                        wall_seconds=wall, peak_rss_mb=record.get("peak_rss_mb", float("nan")),
                        method_version=record.get("method_version", ""),
                        info=record.get("info", {}), error=record.get("error", ""),
                        search_seconds=record.get("search_seconds", float("nan")),
                        knob=record.get("knob", ""), knob_tries=record.get("knob_tries", []),
                        error_type=record.get("error_type", ""))
        if (job / "output.npz").exists():
            data = np.load(job / "output.npz")
            out.vertices, out.faces = data["vertices"], data["faces"]
        return out
