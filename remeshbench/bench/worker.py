"""The task process of :mod:`remeshbench.bench.isolation`: runs one method on one mesh.

    python -m remeshbench.bench.worker JOB_DIR

or :func:`main` in a fresh fork of a fork server (:mod:`remeshbench.bench.forkserver`).
Reads ``JOB_DIR/job.json`` (method, params, target, knob hint) and ``JOB_DIR/vertices.npy``,
``faces.npy``; writes ``out_vertices.npy``, ``out_faces.npy``, ``result.json``, and each
finished try of a size search to ``tries.jsonl`` as it happens (so that a task killed by its
limit still shows its tries). The method's temporary files go to ``JOB_DIR/tmp`` ($TMPDIR), so
they go with the job folder even when the task is killed. Kept tiny: the parent judges crashes,
timeouts and memory from outside. What the method returns is checked here (a plug-in may return
anything): a wrong type, NaN coordinates or out-of-range indices give ``invalid_output`` with
the reason, and no mesh is kept. Timing follows the protocol (docs/protocol.md): ``seconds`` is
one run at the kept size (a searched knob's ``info["size_search"]["final_seconds"]``), else the
whole remesh call; ``search_seconds`` is always the whole call; every try is in ``knob_tries``
(one try for a method that took the count itself). The task's window (``job["window"]``) is set
for the method's size search (:func:`~remeshbench.methods.size_search.search_window`). The
modules a method ``requires`` are imported before the clock starts (adapters import them
lazily).
"""

from __future__ import annotations

import importlib
import json
import os
import resource
import signal
import sys
import threading
import time
import traceback
from pathlib import Path

import numpy as np

from .._json import jsonable
from ..errors import InvalidOutputError, MethodUnavailableError
from ..methods import get_info, load
from ..methods.plugins import method_version, remesh_output
from ..methods.size_search import learned_start, one_try, search_window
from ..results import Status


def _save(job_path: Path, vertices, faces) -> None:
    np.save(job_path / "out_vertices.npy", np.asarray(vertices, dtype=np.float64))
    np.save(job_path / "out_faces.npy", np.asarray(faces, dtype=np.int64))


def _try_log(job_path: Path):
    """``on_try`` of the size search: one JSON line per finished try, flushed at once."""
    path = job_path / "tries.jsonl"

    def write(attempt: dict) -> None:
        with open(path, "a") as fh:
            fh.write(json.dumps(jsonable(attempt), default=str) + "\n")

    return write


def _timing(result: dict, info, whole: float, vertices: int, target) -> None:
    """Fill seconds / search_seconds / knob / knob_tries by the protocol (docs/protocol.md):
    ``seconds`` is one run at the kept size (a searched knob's ``final_seconds``), never more
    than ``search_seconds``, the whole call; a method that ran once without a search (it took
    the count itself) has one try, its whole call, recorded with the asked count as its value."""
    search = info.get("size_search") if isinstance(info, dict) else None
    result["search_seconds"] = whole
    result["seconds"] = whole
    tries = search.get("tries") if isinstance(search, dict) else None
    if isinstance(tries, list) and tries:
        final = search.get("final_seconds", whole)
        final = float(final) if isinstance(final, (int, float)) else whole
        result["seconds"] = min(final, whole)
        result["knob"] = str(search.get("knob", ""))
        result["knob_tries"] = tries
    else:
        result["knob"] = ""
        result["knob_tries"] = one_try(target, vertices, whole)


def _die_with_parent(interval: float = 0.5) -> None:
    """End this worker's whole process group when the runner that started it is gone.

    The runner kills the group itself after a timeout; but a runner killed with SIGKILL (or a
    crashed shell) cannot, and its workers (and the binaries they run, e.g. ACVD) would go on
    for minutes, orphaned. A daemon thread notices the parent change and kills the group.
    """
    parent = os.getppid()

    def watch():
        while True:
            time.sleep(interval)
            if os.getppid() != parent:
                os.killpg(os.getpgrp(), signal.SIGKILL)

    threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def _private_tmp(job_path: Path) -> None:
    """Temporary files of the method (and of the binaries it runs) go under the job folder, which
    the parent removes when the task ends: a method killed by its limit cannot clean up after
    itself, and each timed-out ACVD or MMG run used to leave its input copy in /tmp."""
    import tempfile

    tmp = job_path / "tmp"
    tmp.mkdir(exist_ok=True)
    os.environ["TMPDIR"] = str(tmp)
    tempfile.tempdir = str(tmp)


def main(job_dir: str) -> int:
    _die_with_parent()
    job_path = Path(job_dir)
    _private_tmp(job_path)
    job = json.loads((job_path / "job.json").read_text())
    data = {"vertices": np.load(job_path / "vertices.npy"),
            "faces": np.load(job_path / "faces.npy")}
    result: dict = {"status": Status.EXCEPTION}
    try:
        info_meta = get_info(job["method"])
        method = load(job["method"], **job.get("params", {}))
        result["method_version"] = method_version(method, info_meta)
        for module in info_meta.requires:  # import time is not remeshing time
            importlib.import_module(module)
        t = time.perf_counter()
        try:
            with search_window(job.get("window")), \
                    learned_start(job.get("knob_hint"), _try_log(job_path)):
                out = method.remesh(data["vertices"], data["faces"],
                                    target_vertices=job.get("target"))
        finally:
            result["search_seconds"] = time.perf_counter() - t
        v, f, info = remesh_output(out)
        _timing(result, info, result["search_seconds"], len(v), job.get("target"))
        _save(job_path, v, f)
        result.update(status=Status.OK, info=info)
    except MemoryError:
        result.update(status=Status.OOM, error="MemoryError in the method")
    except Exception as exc:  # every failure of the method becomes a recorded status
        partial = getattr(exc, "result", None)
        if partial is not None:  # e.g. SolverError carrying its closest result
            try:
                v, f, info = remesh_output(partial)
            except InvalidOutputError as bad:
                result.update(status=Status.INVALID_OUTPUT, error=f"{exc}; {bad}")
            else:
                _save(job_path, v, f)
                result["info"] = info
                _timing(result, info, result.get("search_seconds", float("nan")), len(v),
                        job.get("target"))
                # a usable mesh that missed the asked size: evaluated, but marked as such
                result["status"] = Status.TARGET_NOT_REACHED
        if result["status"] != Status.INVALID_OUTPUT:
            result.update(error=str(exc))
        result.update(error_type=type(exc).__name__, traceback=traceback.format_exc(limit=8))
        if isinstance(exc, InvalidOutputError):
            result["status"] = Status.INVALID_OUTPUT
        elif isinstance(exc, MethodUnavailableError):
            result["status"] = Status.UNAVAILABLE
    result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    (job_path / "result.json").write_text(json.dumps(jsonable(result), default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
