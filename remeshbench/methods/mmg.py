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


#: MMG's default ``-hausd`` (0.01) is for "an object of size 1": the adapter scales it by the
#: input's bounding-box diagonal.
HAUSD_PER_SIZE = 0.01


def _binary():
    import mmgs  # optional third-party (competitors extra)

    return Path(mmgs.__file__).resolve().parent / "mmgs_O3"


def run_mmgs(vertices, faces, args: list[str]):
    """``mmgs_O3 -in in.mesh -out out.mesh ARGS`` on the mesh, in a temporary directory.

    Returns ``(vertices (n, 3) float64, faces (m, 3) int64)`` of the output triangles, without
    the points that lie on no triangle (required corners etc.).

    Raises
    ------
    SolverError
        The binary failed, or wrote no output or no triangles.
    """
    import meshio  # optional third-party (competitors extra)

    with work_dir("mmg") as tmp:
        meshio.write(tmp / "in.mesh", meshio.Mesh(vertices, [("triangle", faces)]))
        run_binary([_binary(), "-in", "in.mesh", "-out", "out.mesh", *args], tmp)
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
    return v, f


class MMG(KnobMethod):
    """``mmgs_O3`` with a searched ``hmax``.

    Parameters
    ----------
    hmax : float, optional
        Maximal edge length; given, it runs once (no size search).
    hausd : float or None
        Hausdorff tolerance of the surface approximation; None (default): 0.01 x the bounding-box
        diagonal. MMG's docs: its default 0.01 "is a suitable value for an object of size 1",
        to be scaled with the object. A tighter tolerance also bounds how coarse MMG may go
        (MMG's absolute 0.01 cannot bring a unit sphere of 1,200 vertices below ~1,100, 0.01 x
        the largest side not below ~570, 0.01 x the diagonal reaches 400); on hand.obj and the
        torus knot the three give the same Q_min within its spread (docs/competitors.md).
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
        hausd = self.param("hausd")
        if hausd is None:
            hausd = HAUSD_PER_SIZE * float(np.linalg.norm(vertices.max(0) - vertices.min(0)))
        args = ["-hmax", f"{value:.10g}", "-hausd", f"{hausd:.10g}",
                "-hgrad", f"{float(self.param('hgrad')):g}"]
        if not self.param("ridges"):
            args.append("-nr")
        v, f = run_mmgs(vertices, faces, args)
        return v, f, {"hmax": float(value), "hausd": float(hausd),
                      "ridges": bool(self.param("ridges"))}
