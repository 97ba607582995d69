"""CGAL's ``isotropic_remeshing`` through the PyPI ``cgal`` SWIG bindings (``cgal-isotropic``).

The bindings expose it only on a ``Polyhedron_3`` with a uniform target length (no sizing field,
relaxation or projection options). The adapter builds the polyhedron with a
``Polyhedron_modifier`` (exact coordinates, no file round trip) and reads it back through vertex
ids. Knob: ``target_edge_length``, searched from the area estimate.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ._tools import edge_length_for, mesh_arrays
from .registry import get_info
from .size_search import KnobMethod


def _polyhedron(vertices, faces):
    # optional third-party (competitors extra)
    from CGAL.CGAL_Kernel import Point_3
    from CGAL.CGAL_Polyhedron_3 import Polyhedron_3, Polyhedron_modifier

    mod = Polyhedron_modifier()
    mod.begin_surface(len(vertices), len(faces))
    for x, y, z in vertices.tolist():
        mod.add_vertex(Point_3(x, y, z))
    for a, b, c in faces.tolist():
        mod.begin_facet()
        mod.add_vertex_to_facet(a)
        mod.add_vertex_to_facet(b)
        mod.add_vertex_to_facet(c)
        mod.end_facet()
    mod.end_surface()
    poly = Polyhedron_3()
    poly.delegate(mod)
    if poly.size_of_facets() != len(faces):
        raise SolverError(f"CGAL rejected the input: {poly.size_of_facets()} of {len(faces)} "
                          "faces built (non-manifold or inconsistently oriented input)")
    return poly


def _arrays(poly):
    points = []
    for i, vh in enumerate(poly.vertices()):
        vh.set_id(i)
        p = vh.point()
        points.append((p.x(), p.y(), p.z()))
    tris = []
    for fh in poly.facets():
        h = fh.halfedge()
        tris.append((h.vertex().id(), h.next().vertex().id(), h.next().next().vertex().id()))
    return np.array(points, dtype=np.float64), np.array(tris, dtype=np.int64)


class CGALIsotropic(KnobMethod):
    """CGAL ``Polygon_mesh_processing::isotropic_remeshing(faces, length, poly, iterations)``.

    Parameters
    ----------
    target_edge_length : float, optional
        Given, it runs once (no size search).
    iterations : int
        Remeshing iterations (default 3, between the 1 (CGAL's default) and 5 timed in
        docs/metrics-and-competitors.md; not tuned further).
    max_tries : int
        Cap of the size search (default 6).
    """

    info = get_info("cgal-isotropic")
    knob = "target_edge_length"
    slope = -2.0
    defaults = {"target_edge_length": None, "iterations": 3}

    def start(self, vertices, faces, target):
        return edge_length_for(vertices, faces, target)

    def run_once(self, vertices, faces, value):
        from CGAL import CGAL_Polygon_mesh_processing as pmp  # optional (competitors extra)

        poly = _polyhedron(vertices, faces)
        pmp.isotropic_remeshing(list(poly.facets()), float(value), poly,
                                int(self.param("iterations")))
        if not poly.is_pure_triangle():
            raise SolverError("CGAL isotropic_remeshing returned non-triangle faces")
        v, f = _arrays(poly)
        return v, f, {"target_edge_length": float(value),
                      "iterations": int(self.param("iterations"))}
