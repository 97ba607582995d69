"""Child process of :mod:`remeshbench.bench.isolation`: runs one method on one mesh.

    python -m remeshbench.bench.worker JOB_DIR

Reads ``JOB_DIR/job.json`` (method, params, target) and ``JOB_DIR/input.npz``; writes
``JOB_DIR/output.npz`` and ``JOB_DIR/result.json``. Kept tiny: the parent judges crashes,
timeouts and memory from outside.
"""

from __future__ import annotations

import json
import resource
import sys
import time
import traceback
from pathlib import Path

import numpy as np

from .._json import jsonable


def main(job_dir: str) -> int:
    job_path = Path(job_dir)
    job = json.loads((job_path / "job.json").read_text())
    data = np.load(job_path / "input.npz")
    result: dict = {"status": "exception"}
    try:
        from ..methods import load

        method = load(job["method"], **job.get("params", {}))
        result["method_version"] = method.version()
        t = time.perf_counter()
        out = method.remesh(data["vertices"], data["faces"], target_vertices=job.get("target"))
        result["seconds"] = time.perf_counter() - t
        np.savez(job_path / "output.npz", vertices=np.asarray(out.vertices, dtype=np.float64),
                 faces=np.asarray(out.faces, dtype=np.int64))
        result.update(status="ok", info=out.info)
    except MemoryError:
        result.update(status="oom", error="MemoryError in the method")
    except Exception as exc:  # every failure of the method becomes a recorded status
        partial = getattr(exc, "result", None)
        if partial is not None:  # e.g. SolverError carrying its closest result
            v, f, info = partial
            np.savez(job_path / "output.npz", vertices=np.asarray(v, dtype=np.float64),
                     faces=np.asarray(f, dtype=np.int64))
            result["info"] = info
            # a usable mesh that missed the asked size: evaluated, but marked as such
            result["status"] = "target_not_reached"
        result.update(error_type=type(exc).__name__, error=str(exc),
                      traceback=traceback.format_exc(limit=8))
        from ..errors import MethodUnavailableError

        if isinstance(exc, MethodUnavailableError):
            result["status"] = "unavailable"
    result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    (job_path / "result.json").write_text(json.dumps(jsonable(result), default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
