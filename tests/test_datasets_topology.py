"""clean() and the topology summary on meshes whose answers are known by construction."""

import numpy as np
import pytest

from remeshbench.datasets import clean, topology_summary

TETRA_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def grid(nu, nv, wrap_u=False, wrap_v=False):
    idx = lambda i, j: (i % nu) * nv + (j % nv)  # noqa: E731
    F = []
    for i in range(nu if wrap_u else nu - 1):
        for j in range(nv if wrap_v else nv - 1):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            F += [(a, b, c), (a, c, d)]
    return np.array(F)


def torus(nu=12, nv=8):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, nu, endpoint=False), np.linspace(0, 2 * np.pi, nv, endpoint=False), indexing="ij")
    V = np.stack([(2 + np.cos(v)) * np.cos(u), (2 + np.cos(v)) * np.sin(u), np.sin(v)], -1).reshape(-1, 3)
    return V, grid(nu, nv, True, True)


def test_tetrahedron():
    t = topology_summary(TETRA_V, TETRA_F)
    assert (t["vertices"], t["faces"], t["edges"], t["euler"], t["genus"]) == (4, 4, 6, 2, 0)
    assert t["closed"] and t["oriented"] and t["edge_manifold"] and t["vertex_manifold"]
    assert t["boundary_loops"] == 0 and t["components"] == 1


def test_torus_genus_one_and_two_components():
    V, F = torus()
    t = topology_summary(V, F)
    assert t["genus"] == 1 and t["euler"] == 0 and t["closed"]
    V2 = np.vstack([V, V + 10])
    F2 = np.vstack([F, F + len(V)])
    t2 = topology_summary(V2, F2)
    assert t2["components"] == 2 and t2["genus"] == 2  # summed over components


def test_open_grid_one_boundary_loop_and_cylinder_two():
    t = topology_summary(np.zeros((20, 3)), grid(4, 5))
    assert t["boundary_loops"] == 1 and t["genus"] == 0 and not t["closed"]
    t = topology_summary(np.zeros((20, 3)), grid(4, 5, wrap_u=True))
    assert t["boundary_loops"] == 2 and t["genus"] == 0


def test_nonmanifold_edge_vertex_and_orientation():
    # three triangles on one edge
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    t = topology_summary(np.zeros((5, 3)), F)
    assert t["nonmanifold_edges"] == 1 and not t["edge_manifold"] and t["genus"] is None
    # two triangles touching at one vertex (a bow tie)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    t = topology_summary(np.zeros((5, 3)), F)
    assert t["edge_manifold"] and t["nonmanifold_vertices"] == 1 and not t["vertex_manifold"]
    # one face of the tetrahedron flipped
    F = TETRA_F.copy()
    F[0] = F[0][::-1]
    t = topology_summary(TETRA_V, F)
    assert not t["oriented"] and t["genus"] is None


def test_clean_records_everything_and_keeps_order():
    V = np.vstack([TETRA_V, TETRA_V[1:2], [[9, 9, 9]]])  # 4: duplicate of 1, 5: unreferenced
    F = np.vstack([TETRA_F, [[0, 4, 3]], [[4, 2, 3]], [[2, 2, 3]]])  # dup (after merge), ok... , degenerate
    F[5] = [2, 1, 3]  # duplicate of face 3 with another orientation
    V0, F0 = V.copy(), F.copy()
    Vc, Fc, rep = clean(V, F)
    np.testing.assert_array_equal(V, V0)  # inputs untouched
    np.testing.assert_array_equal(F, F0)
    assert (rep.merged_vertices, rep.degenerate_faces, rep.duplicate_faces, rep.unreferenced_vertices) == (1, 1, 2, 1)
    np.testing.assert_array_equal(Vc, TETRA_V)
    np.testing.assert_array_equal(Fc, TETRA_F)
    assert rep.vertex_map.tolist() == [0, 1, 2, 3, 1, -1]
    assert rep.changed and "1 duplicate vertices merged" in rep.summary()
    d = rep.to_dict()
    assert d["faces_in"] == 7 and d["faces_out"] == 4 and "vertex_map" not in d


def test_clean_unchanged_and_zero_area_option():
    _, _, rep = clean(TETRA_V, TETRA_F)
    assert not rep.changed and rep.summary() == "unchanged"
    V = np.vstack([TETRA_V, [[0.5, 0, 0]]])
    F = np.vstack([TETRA_F, [[0, 4, 1]]])  # collinear corners: zero area
    assert len(clean(V, F)[1]) == 5
    Vc, Fc, rep = clean(V, F, drop_zero_area=True)
    assert rep.zero_area_faces_dropped == 1 and len(Fc) == 4 and len(Vc) == 4


def test_clean_merge_tolerance():
    V = np.vstack([TETRA_V, TETRA_V[1:2] + 1e-9])
    F = np.vstack([TETRA_F[:3], [[4, 2, 3]]])
    assert clean(V, F)[2].merged_vertices == 0
    Vc, Fc, rep = clean(V, F, merge_tolerance=1e-6)
    assert rep.merged_vertices == 1 and topology_summary(Vc, Fc)["closed"]
