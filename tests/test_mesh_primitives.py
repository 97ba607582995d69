"""The mesh layer's primitives on meshes whose answers are known by construction: edge keys,
twins, fans, vertex areas, and the one topology summary that the datasets record and the
metrics' validity fields are read from."""

import numpy as np

from remeshbench.datasets import procedural
from remeshbench.mesh import (face_areas, halfedge_twins, halfedges, summary, unique_edges,
                              vertex_areas)
from remeshbench.metrics.validity import validity

TETRA_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_unique_edges_are_sorted_pairs_with_their_half_edges():
    edges, face_edge, counts = unique_edges(TETRA_F)
    assert edges.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    assert (counts == 2).all()
    src, dst = halfedges(TETRA_F)
    assert (edges[face_edge.ravel()] == np.sort(np.stack([src, dst], 1), axis=1)).all()


def test_twins_run_the_other_way_and_a_boundary_has_none():
    twin = halfedge_twins(TETRA_F, 4)
    src, dst = halfedges(TETRA_F)
    assert (twin >= 0).all() and (src[twin] == dst).all() and (dst[twin] == src).all()
    open_twin = halfedge_twins(TETRA_F[:3], 4)  # the tetrahedron without a face: three open
    assert (open_twin < 0).sum() == 3


def test_vertex_areas_are_a_third_of_the_incident_faces():
    V, F = procedural.make("torus", 600)
    per_vertex = vertex_areas(V, F)
    assert np.isclose(per_vertex.sum(), face_areas(V, F).sum(), rtol=1e-12)
    expected = np.zeros(len(V))
    np.add.at(expected, F.ravel(), np.repeat(face_areas(V, F) / 3, 3))
    assert np.allclose(per_vertex, expected, rtol=1e-12, atol=0)


def test_every_vertex_of_a_nonmanifold_edge_is_a_nonmanifold_vertex():
    # three triangles on edge (0, 1): no fan is glued across it, so 0 and 1 have three fans each
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    t = summary(np.zeros((5, 3)), F)
    assert t["nonmanifold_edges"] == 1 and t["nonmanifold_vertices"] == 2
    assert not t["vertex_manifold"] and not t["watertight"]


def test_the_metrics_read_the_same_summary_as_the_datasets():
    # an open, pinched, partly flipped soup: every shared count must agree
    V, F = procedural.make("open_patch", 400)
    F = np.vstack([F, F[:3] + 0, [[F[0, 0], F[5, 1], F[9, 2]]]])
    F[7] = F[7][::-1]
    t = summary(V, F)
    row = validity(V, F)
    for key in ("edges", "boundary_edges", "boundary_loops", "components", "euler",
                "nonmanifold_edges", "nonmanifold_vertices", "orientation_errors",
                "duplicate_faces", "watertight", "unreferenced_vertices"):
        assert row[key] == t[key], key
    assert t["duplicate_faces"] == 3 and t["orientation_errors"] > 0
