"""Child process of :mod:`remeshbench.bench.isolation`: runs one method on one mesh.

    python -m remeshbench.bench.worker JOB_DIR

Reads ``JOB_DIR/job.json`` (method, params, target) and ``JOB_DIR/input.npz``; writes
``JOB_DIR/output.npz`` and ``JOB_DIR/result.json``. Kept tiny: the parent judges crashes,
timeouts and memory from outside. What the method returns is checked here (a plug-in may return
anything): a wrong type, NaN coordinates or out-of-range indices give ``invalid_output`` with
the reason, and no mesh is kept. Timing follows the size-search contract (docs/competitors.md):
``seconds`` is the final run of a searched knob (``info["size_search"]["final_seconds"]``), else
the whole remesh call; ``search_seconds`` is always the whole call. The modules a method
``requires`` are imported before the clock starts (adapters import them lazily).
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
from ..results import Status


def _save(job_path: Path, vertices, faces) -> None:
    np.savez(job_path / "output.npz", vertices=np.asarray(vertices, dtype=np.float64),
             faces=np.asarray(faces, dtype=np.int64))


def _timing(result: dict, info, whole: float) -> None:
    """Fill seconds / search_seconds / knob / knob_tries from the size-search contract."""
    search = info.get("size_search") if isinstance(info, dict) else None
    result["search_seconds"] = whole
    result["seconds"] = whole
    if isinstance(search, dict):
        result["seconds"] = float(search.get("final_seconds", whole))
        result["knob"] = search.get("knob", "")
        result["knob_tries"] = search.get("tries", [])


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


def main(job_dir: str) -> int:
    _die_with_parent()
    job_path = Path(job_dir)
    job = json.loads((job_path / "job.json").read_text())
    data = np.load(job_path / "input.npz")
    result: dict = {"status": Status.EXCEPTION}
    try:
        info_meta = get_info(job["method"])
        method = load(job["method"], **job.get("params", {}))
        result["method_version"] = method_version(method, info_meta)
        for module in info_meta.requires:  # import time is not remeshing time
            importlib.import_module(module)
        t = time.perf_counter()
        try:
            out = method.remesh(data["vertices"], data["faces"],
                                target_vertices=job.get("target"))
        finally:
            result["search_seconds"] = time.perf_counter() - t
        v, f, info = remesh_output(out)
        _timing(result, info, result["search_seconds"])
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
                _timing(result, info, result.get("search_seconds", float("nan")))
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
