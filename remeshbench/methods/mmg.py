"""MMG's surface remesher ``mmgs`` (MMGS 5.7.0, the ``mmgs_O3`` binary of PyPI ``pymmg``).

``pymmg`` has no Python API: the adapter writes a Medit ``.mesh`` (meshio) into a temporary
directory, runs ``mmgs_O3 -in in.mesh -out out.mesh -hmax H -hausd D -hgrad G [-nr]`` there
(output to a log) and reads the triangles back. Knob: ``hmax``, searched from the area estimate.

Ridge detection: MMG's default detects ridges (dihedral angle > 45 deg) and keeps them as
feature lines; on smooth scans that pins slivers along spurious "ridges" (Q_min near 0). The
``ridges`` parameter switches it (False passes ``-nr``); the default was chosen by measurement
(docs/competitors.md, "MMG ridge detection").
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import SolverError
from ._tools import edge_length_for, mesh_arrays, quiet, run_binary, work_dir
from .registry import get_info
from .size_search import KnobMethod


def _binary():
    import mmgs  # optional third-party (competitors extra)

    return Path(mmgs.__file__).resolve().parent / "mmgs_O3"


class MMG(KnobMethod):
    """``mmgs_O3`` with a searched ``hmax``.

    Parameters
    ----------
    hmax : float, optional
        Maximal edge length; given, it runs once (no size search).
    hausd : float or None
        Hausdorff tolerance of the boundary/surface approximation; None: 0.01 x the bounding-box
        diagonal (MMG's default 0.01, made scale-free).
    hgrad : float
        Gradation of neighbouring sizes (default 1.3, MMG's default).
    ridges : bool
        Detect ridges (MMG's default behaviour); False (default here, by measurement) passes
        ``-nr``.
    max_tries : int
        Cap of the size search (default 6).
    """

    info = get_info("mmg")
    knob = "hmax"
    slope = -2.0
    defaults = {"hmax": None, "hausd": None, "hgrad": 1.3, "ridges": False}

    @classmethod
    def available(cls):
        try:
            exe = _binary()
        except ImportError as exc:
            return False, f"mmgs does not import: {exc}"
        return (True, "") if exe.exists() else (False, f"mmgs_O3 binary missing: {exe}")

    def start(self, vertices, faces, target):
        # MMG accepts edges up to sqrt(2) hmax and splits beyond: its mean edge is shorter than
        # hmax, so start a little above the area estimate
        return 1.35 * edge_length_for(vertices, faces, target)

    def run_once(self, vertices, faces, value):
        import meshio  # optional third-party (competitors extra)

        hausd = self.param("hausd")
        if hausd is None:
            hausd = 0.01 * float(np.linalg.norm(vertices.max(0) - vertices.min(0)))
        argv = [_binary(), "-in", "in.mesh", "-out", "out.mesh", "-hmax", f"{value:.10g}",
                "-hausd", f"{hausd:.10g}", "-hgrad", f"{float(self.param('hgrad')):g}"]
        if not self.param("ridges"):
            argv.append("-nr")
        with work_dir("mmg") as tmp:
            meshio.write(tmp / "in.mesh", meshio.Mesh(vertices, [("triangle", faces)]))
            run_binary(argv, tmp)
            if not (tmp / "out.mesh").exists():
                raise SolverError("mmgs_O3 wrote no output mesh")
            with quiet():  # meshio prints a warning per Medit keyword it skips
                mesh = meshio.read(tmp / "out.mesh")
        tris = [c.data for c in mesh.cells if c.type == "triangle"]
        if not tris:
            raise SolverError("mmgs_O3 output has no triangles")
        v, f = mesh_arrays(mesh.points, np.vstack(tris))
        used = np.unique(f)
        if len(used) < len(v):  # drop points not on any triangle (required corners, etc.)
            remap = np.full(len(v), -1, dtype=np.int64)
            remap[used] = np.arange(len(used))
            v, f = v[used], remap[f]
        return v, f, {"hmax": float(value), "hausd": float(hausd),
                      "ridges": bool(self.param("ridges"))}
