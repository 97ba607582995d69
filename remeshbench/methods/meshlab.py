"""MeshLab's isotropic explicit remeshing through pymeshlab (``meshlab-isotropic``).

Knob: ``targetlen``, the absolute target edge length (``pymeshlab.PureValue``), searched from the
area estimate. Its ``adaptive=True`` option gives a bit-identical mesh (the adaptive factors are
fixed to 1 inside the filter), so this is a uniform baseline only.
"""

from __future__ import annotations

from ._tools import edge_length_for, mesh_arrays, quiet
from .registry import get_info
from .size_search import KnobMethod


class MeshlabIsotropic(KnobMethod):
    """pymeshlab ``meshing_isotropic_explicit_remeshing``.

    Parameters
    ----------
    targetlen : float, optional
        Absolute target edge length; given, it runs once (no size search).
    iterations : int
        Remeshing iterations (default 10, MeshLab's default).
    featuredeg : float
        Crease angle in degrees kept as a feature (default 30, MeshLab's default).
    max_tries : int
        Cap of the size search (default 6).
    """

    info = get_info("meshlab-isotropic")
    knob = "targetlen"
    slope = -2.0
    defaults = {"targetlen": None, "iterations": 10, "featuredeg": 30.0}

    def start(self, vertices, faces, target):
        return edge_length_for(vertices, faces, target)

    def run_once(self, vertices, faces, value):
        import pymeshlab  # optional third-party (competitors extra)

        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vertices, faces))
        with quiet():
            ms.meshing_isotropic_explicit_remeshing(
                iterations=int(self.param("iterations")),
                targetlen=pymeshlab.PureValue(float(value)),
                featuredeg=float(self.param("featuredeg")))
        m = ms.current_mesh()
        v, f = mesh_arrays(m.vertex_matrix(), m.face_matrix())
        return v, f, {"targetlen": float(value), "iterations": int(self.param("iterations"))}
