"""Small helpers shared by the competitor adapters: versions, the area estimate of the size
knob, quiet temporary working directories for binaries, and the input/output array forms."""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import tempfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from ..errors import SolverError

__all__ = ["distribution_version", "surface_area", "edge_length_for", "quiet", "work_dir",
           "run_binary", "mesh_arrays", "face_budget"]


def distribution_version(distribution: str) -> str:
    """Installed version of a distribution (``importlib.metadata``); ``"not installed"`` if none.

    ``open3d`` is also looked up as ``open3d-cpu`` (the same API in a smaller wheel) and the
    other way round, so the reported version is that of whichever is installed.
    """
    aliases = {"open3d": ("open3d", "open3d-cpu"), "open3d-cpu": ("open3d-cpu", "open3d")}
    for name in aliases.get(distribution, (distribution,)):
        try:
            return version(name)
        except PackageNotFoundError:
            continue
    return "not installed"


def surface_area(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Total area of a triangle mesh ``(vertices (n, 3), faces (m, 3))``."""
    tri = np.asarray(vertices, dtype=np.float64)[np.asarray(faces)]
    return float(0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                      axis=1).sum())


def edge_length_for(vertices: np.ndarray, faces: np.ndarray, n_vertices: int) -> float:
    """Edge length of an equilateral mesh of the same area with ``n_vertices`` vertices.

    Such a mesh has ``2 / (sqrt(3) h^2)`` vertices per unit area, so ``h = sqrt(2 A / (sqrt(3)
    N))``: the starting point of every length-knob search.
    """
    area = surface_area(vertices, faces)
    return math.sqrt(2.0 * area / (math.sqrt(3.0) * max(int(n_vertices), 1)))


def face_budget(vertices: np.ndarray, faces: np.ndarray, n_vertices: int) -> int:
    """Face count of a simplification that keeps ``n_vertices`` vertices and the topology.

    Euler: ``V - E + F = chi`` and ``2 E = 3 F + B`` give ``F = 2 (V - chi) - B``; the boundary
    edge count ``B`` of the output is estimated from the input's scaled by the edge-length ratio
    ``sqrt(N / n)``.
    """
    faces = np.asarray(faces, dtype=np.int64)
    n = len(vertices)
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = int((counts == 1).sum())
    chi = n - len(unique) + len(faces)
    b_out = boundary * math.sqrt(min(1.0, n_vertices / max(n, 1)))
    return max(4, int(round(2 * (n_vertices - chi) - b_out)))


def mesh_arrays(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices (n, 3) float64, faces (m, 3) int64)``, C-contiguous copies of any array-likes."""
    return (np.ascontiguousarray(np.asarray(vertices, dtype=np.float64).reshape(-1, 3)),
            np.ascontiguousarray(np.asarray(faces, dtype=np.int64).reshape(-1, 3)))


@contextlib.contextmanager
def quiet():
    """Send this process's file descriptors 1 and 2 to a temporary log while the block runs.

    C++ libraries (Instant Meshes, pymeshlab filters) print from native code, which Python's
    ``sys.stdout`` redirection does not catch; their noise must not flood the runner. Yields a
    callable returning the log's last lines (for error messages).
    """
    with tempfile.TemporaryFile(mode="w+b") as log:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        saved = [os.dup(1), os.dup(2)]
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)

        def tail(lines: int = 5) -> str:
            log.flush()
            log.seek(0)
            return " | ".join(log.read().decode(errors="replace").strip().splitlines()[-lines:])

        try:
            yield tail
        finally:
            for stream in (sys.stdout, sys.stderr):
                with contextlib.suppress(Exception):
                    stream.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


@contextlib.contextmanager
def work_dir(prefix: str):
    """A temporary directory for a binary's input and output files, removed afterwards."""
    with tempfile.TemporaryDirectory(prefix=f"remeshbench-{prefix}-") as tmp:
        yield Path(tmp)


def run_binary(argv: list[str], cwd: Path, *, env: dict | None = None,
               timeout: float | None = None) -> None:
    """Run a competitor's executable in ``cwd`` with its output sent to ``cwd/log.txt``.

    Raises
    ------
    SolverError
        Non-zero exit or a signal; the message holds the log's last lines.
    """
    log_path = Path(cwd) / "log.txt"
    with open(log_path, "wb") as log:
        proc = subprocess.run([str(a) for a in argv], cwd=cwd, env=env, stdout=log,
                              stderr=subprocess.STDOUT, timeout=timeout, check=False)
    if proc.returncode != 0:
        tail = " | ".join(log_path.read_text(errors="replace").strip().splitlines()[-4:])
        how = (f"killed by signal {-proc.returncode}" if proc.returncode < 0
               else f"exit code {proc.returncode}")
        raise SolverError(f"{Path(argv[0]).name} failed ({how}): {tail}")
