"""MeshLab's isotropic explicit remeshing through pymeshlab (``meshlab-isotropic``).

Knob: ``targetlen``, the absolute target edge length (``pymeshlab.PureValue``), searched from the
area estimate. Its ``adaptive=True`` option gives a bit-identical mesh (the adaptive factors are
fixed to 1 inside the filter), so this is a uniform baseline only.

pymeshlab keeps, per process, the values of the previous call of a filter for the parameters a
call leaves out (measured: a call with ``iterations=1`` makes the next plain call run 1
iteration). The adapters therefore pass every parameter of the filters they call
(:func:`apply_filter` with the documented defaults of :func:`isotropic_defaults` /
:func:`quadric_defaults`), so a run does not depend on what ran before it in the process.
"""

from __future__ import annotations

from ._tools import edge_length_for, mesh_arrays, quiet
from .registry import get_info
from .size_search import KnobMethod


def isotropic_defaults() -> dict:
    """Every parameter of ``meshing_isotropic_explicit_remeshing`` at MeshLab's default
    (pymeshlab 2025.7.post1, ``pymeshlab.print_filter_parameter_list``); ``targetlen`` is set by
    the caller."""
    import pymeshlab  # optional third-party (competitors extra)

    return {"iterations": 10, "adaptive": False, "selectedonly": False, "featuredeg": 30.0,
            "checksurfdist": True, "maxsurfdist": pymeshlab.PercentageValue(1.0),
            "splitflag": True, "collapseflag": True, "swapflag": True, "smoothflag": True,
            "reprojectflag": True}


def quadric_defaults() -> dict:
    """Every parameter of ``meshing_decimation_quadric_edge_collapse`` at MeshLab's default
    (pymeshlab 2025.7.post1); ``targetfacenum`` is set by the caller."""
    return {"targetperc": 0.0, "qualitythr": 0.3, "preserveboundary": False,
            "boundaryweight": 1.0, "preservenormal": False, "preservetopology": False,
            "optimalplacement": True, "planarquadric": False, "planarweight": 0.001,
            "qualityweight": False, "autoclean": True, "selected": False}


def apply_filter(vertices, faces, name: str, params: dict):
    """Run the pymeshlab filter ``name`` with ``params`` on the mesh, its C++ output to a
    temporary log; returns ``(vertices (n, 3) float64, faces (m, 3) int64)``."""
    import pymeshlab  # optional third-party (competitors extra)

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertices, faces))
    with quiet():
        getattr(ms, name)(**params)
    m = ms.current_mesh()
    return mesh_arrays(m.vertex_matrix(), m.face_matrix())


class MeshlabIsotropic(KnobMethod):
    """pymeshlab ``meshing_isotropic_explicit_remeshing``.

    Parameters
    ----------
    targetlen : float, optional
        Absolute target edge length; given, it runs once (no size search).
    iterations : int
        Remeshing iterations. Default 30, by measurement: MeshLab's default 10 leaves the torus
        knot at Q_min 0.50 (0.46-0.51 over sizes 9.4k-10.6k), 30 gives 0.56 (0.56-0.61), for
        3x the time; on hand.obj the two are within each other's spread (docs/competitors.md;
        no other count was tried).
    featuredeg : float
        Edges whose dihedral angle exceeds it are kept as creases. Default 180 (none), by
        measurement: MeshLab's default 30 takes the noise of a scan for creases and pins
        slivers along them (hand.obj -> 10k: Q_min 0.020 with 30, 0.508 with 180; equal on the
        smooth torus knot; docs/competitors.md). Pass 30 for CAD parts whose creases must stay.
    max_tries : int
        Cap of the size search (default 6).
    """

    info = get_info("meshlab-isotropic")
    knob = "targetlen"
    slope = -2.0
    defaults = {"targetlen": None, "iterations": 30, "featuredeg": 180.0}

    def start(self, vertices, faces, target):
        return edge_length_for(vertices, faces, target)

    def run_once(self, vertices, faces, value):
        import pymeshlab  # optional third-party (competitors extra)

        params = isotropic_defaults()
        params.update(iterations=int(self.param("iterations")),
                      featuredeg=float(self.param("featuredeg")),
                      targetlen=pymeshlab.PureValue(float(value)))
        v, f = apply_filter(vertices, faces, "meshing_isotropic_explicit_remeshing", params)
        return v, f, {"targetlen": float(value), "iterations": int(self.param("iterations")),
                      "featuredeg": float(self.param("featuredeg"))}
