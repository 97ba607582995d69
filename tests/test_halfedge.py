"""Halfedge mesh: construction errors name the problem; random split / collapse / flip sequences
keep the connectivity consistent, the Euler characteristic and the boundary loops (checked with
independent numpy code on the exported arrays)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from remeshbench import _core
from remeshbench.errors import InvalidInputError, TopologyError

from _mesh_checks import summary
from _meshes_for_core import euler, grid, icosphere, torus

V4 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)


def faces(*rows):
    return np.array(rows, dtype=np.int32)


def test_non_manifold_edge_is_named():
    f = faces([0, 1, 2], [1, 0, 3], [0, 1, 4])
    with pytest.raises(TopologyError, match=r"non-manifold edge \(0, 1\) shared by 3 faces"):
        _core.check_manifold(V4, f)
    with pytest.raises(TopologyError, match="non-manifold edge"):
        _core.HalfedgeMesh(V4, f)


def test_inconsistent_orientation_is_named():
    f = faces([0, 1, 2], [0, 1, 3])
    with pytest.raises(TopologyError, match=r"inconsistent orientation at edge \(0, 1\) \(faces 0 and 1\)"):
        _core.check_manifold(V4, f)


def test_bowtie_vertex_is_named():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float)
    with pytest.raises(TopologyError, match=r"non-manifold vertex 0 \(2 fans\)"):
        _core.check_manifold(v, faces([0, 1, 2], [0, 3, 4]))


def test_two_closed_fans_at_one_vertex_are_named():
    # Two tetrahedra sharing only vertex 0: every edge is manifold, the vertex is not.
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]], float)
    tet = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    f = np.array(tet + [[0 if x == 0 else x + 3 for x in t] for t in tet], dtype=np.int32)
    with pytest.raises(TopologyError, match=r"non-manifold vertex 0 \(2 fans\)"):
        _core.check_manifold(v, f)


def test_bad_indices_raise_invalid_input():
    with pytest.raises(InvalidInputError, match="face 0 .*outside"):
        _core.check_manifold(V4, faces([0, 1, 9]))
    with pytest.raises(InvalidInputError, match="face 0 has a repeated vertex index"):
        _core.check_manifold(V4, faces([0, 1, 1]))


def test_valid_meshes_construct_and_round_trip():
    for v, f in (icosphere(1), grid(4), torus(200)):
        m = _core.HalfedgeMesh(v, f)
        assert m.is_valid() == []
        assert (m.n_vertices(), m.n_faces()) == (len(v), len(f))
        assert m.n_vertices() - m.n_edges() + m.n_faces() == euler(v, f)
        v2, f2 = m.to_arrays()
        assert v2.dtype == np.float64 and f2.dtype == np.int32
        np.testing.assert_array_equal(v2, v)
        np.testing.assert_array_equal(f2, f)  # same faces, same corner order


def test_tetrahedron_cannot_collapse_and_boundary_cannot_flip():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    m = _core.HalfedgeMesh(v, faces([0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]))
    assert not any(m.collapse_ok(h) for h in range(2 * m.edges_capacity()))
    with pytest.raises(TopologyError):
        m.collapse(0, (0.0, 0.0, 0.0))
    g = _core.HalfedgeMesh(*grid(3))
    for e in range(g.edges_capacity()):
        if g.is_boundary_edge(e):
            assert not g.flip_ok(e)
    with pytest.raises(InvalidInputError):
        g.flip(10_000)


def _octahedron():
    v = np.array([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = faces(*[[i, (i + 1) % 4, 4] for i in range(4)], *[[(i + 1) % 4, i, 5] for i in range(4)])
    return _core.HalfedgeMesh(v, f)


def _flip_rule(v, f, a, b):
    """is_flip_ok from the face list: an interior edge whose new diagonal does not exist yet and
    whose ends both keep valence >= 3 (have > 3 now)."""
    rows = [r for r in f.tolist() if a in r and b in r]
    if len(rows) != 2:
        return False
    c, d = ({x for x in rows[0]} - {a, b}).pop(), ({x for x in rows[1]} - {a, b}).pop()
    edges = {frozenset(e) for r in f.tolist() for e in ((r[0], r[1]), (r[1], r[2]), (r[2], r[0]))}
    valence = {x: sum(1 for e in edges if x in e) for x in (a, b)}
    return c != d and frozenset((c, d)) not in edges and valence[a] > 3 and valence[b] > 3


@pytest.mark.parametrize("which", ["octahedron", "grid"])
def test_flip_ok_follows_the_valence_rule(which):
    # On the octahedron every vertex has valence 4 (each edge may flip, its ends keep 3); after
    # one flip two vertices have valence 3. A grid's boundary vertices have valence 2-4, so its
    # interior edges from them test the limit where the diagonal check does not decide.
    m = _octahedron() if which == "octahedron" else _core.HalfedgeMesh(*grid(5))
    if which == "octahedron":
        assert all(m.flip_ok(e) for e in range(m.edges_capacity()))
        m.flip(0)
        assert m.is_valid() == []
    v, f = m.to_arrays()
    decided_by_valence = 0
    for e in range(m.edges_capacity()):
        a, b = (int(x) for x in m.edge_vertices(e))
        assert m.flip_ok(e) == _flip_rule(v, f, a, b), (a, b)
    if which == "octahedron":
        return  # a closed mesh's valence-3 vertex has its ring's diagonal: that check decides
    # the cases that only the valence rule refuses exist (else the test could not fail there)
    for e in range(m.edges_capacity()):
        a, b = (int(x) for x in m.edge_vertices(e))
        rows = [r for r in f.tolist() if a in r and b in r]
        edges = {frozenset(x) for r in f.tolist() for x in ((r[0], r[1]), (r[1], r[2]), (r[2], r[0]))}
        if len(rows) == 2:
            c, d = ({x for x in rows[0]} - {a, b}).pop(), ({x for x in rows[1]} - {a, b}).pop()
            if frozenset((c, d)) not in edges and not m.flip_ok(e):
                decided_by_valence += 1
    assert decided_by_valence > 0


def _ring_torus(rings=3, around=3):
    """Closed torus of ``rings`` rings of ``around`` vertices (triangular cross-section at 3):
    each ring is a cycle of edges bounding no face."""
    v = [[(2 + np.cos(2 * np.pi * j / around)) * np.cos(2 * np.pi * i / rings),
          (2 + np.cos(2 * np.pi * j / around)) * np.sin(2 * np.pi * i / rings),
          np.sin(2 * np.pi * j / around)] for i in range(rings) for j in range(around)]
    f = []
    for i in range(rings):
        for j in range(around):
            a, b = i * around + j, i * around + (j + 1) % around
            c, d = ((i + 1) % rings) * around + j, ((i + 1) % rings) * around + (j + 1) % around
            f += [[a, c, d], [a, d, b]]
    return np.array(v, float), np.array(f, dtype=np.int32)


def _link_ok(f, a, b):
    """Independent link condition: the common neighbours of a and b are exactly the opposite
    vertices of the faces on edge ab."""
    nb = {}
    for t in f:
        for k in range(3):
            nb.setdefault(t[k], set()).update((t[(k + 1) % 3], t[(k + 2) % 3]))
    opposite = {x for t in f if a in t and b in t for x in t if x not in (a, b)}
    return nb[a] & nb[b] == opposite


@pytest.mark.parametrize("mesh", ["ring_torus", "torus", "icosphere"])
def test_collapse_respects_the_link_condition(mesh):
    v, f = _ring_torus() if mesh == "ring_torus" else MESHES[mesh]
    m = _core.HalfedgeMesh(v, f)
    refused = 0
    for e in range(m.edges_capacity()):
        a, b = m.edge_vertices(e)
        if not _link_ok(f, a, b):
            refused += 1
            assert not m.collapse_ok(2 * e) and not m.collapse_ok(2 * e + 1), (a, b)
    if mesh == "ring_torus":
        # with 3 rings each vertex neighbours 6 of the other 8 and all 27 edges fail the link
        # condition (the ring 3-cycles most plainly); valence 6 everywhere, so no other rule
        # of collapse_ok refuses them
        assert refused == m.n_edges() == 27


def test_single_triangle_and_triangle_hole_stay():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    m = _core.HalfedgeMesh(v, faces([0, 1, 2]))
    assert not any(m.collapse_ok(h) for h in range(6))


def test_split_interior_and_boundary_edges():
    m = _core.HalfedgeMesh(*grid(3))
    boundary = [e for e in range(m.edges_capacity()) if m.is_boundary_edge(e)]
    interior = [e for e in range(m.edges_capacity()) if not m.is_boundary_edge(e)]
    nv, nf = m.n_vertices(), m.n_faces()
    m.split_edge(boundary[0], (0.5, 0.0, 0.0))
    assert (m.n_vertices(), m.n_faces()) == (nv + 1, nf + 1)
    m.split_edge(interior[0], (0.5, 0.5, 0.0))
    assert (m.n_vertices(), m.n_faces()) == (nv + 2, nf + 3)
    assert m.is_valid() == []
    v, f = m.to_arrays()
    s = summary(v, f)
    assert s["boundary_loops"] == 1 and s["edge_manifold"] and s["vertex_manifold"]


MESHES = {"icosphere": icosphere(1), "grid": grid(5), "torus": torus(200)}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(MESHES)),
       ops=st.lists(st.tuples(st.sampled_from(["split", "collapse", "flip", "gc", "reorder"]),
                              st.integers(0, 10**6)), min_size=1, max_size=60))
def test_random_operations_keep_the_mesh_valid(name, ops):
    v0, f0 = MESHES[name]
    ref = summary(v0, f0)
    m = _core.HalfedgeMesh(v0, f0)
    rng = np.random.default_rng(0)
    done = 0
    for op, k in ops:
        if op == "gc":
            m.garbage_collection()
            continue
        if op == "reorder":
            m.garbage_collection()
            m.reorder(list(np.random.default_rng(k).permutation(m.n_vertices())))
            assert m.is_valid() == []
            continue
        live = [e for e in range(m.edges_capacity()) if not m.is_deleted_edge(e)]
        e = live[k % len(live)]
        if op == "split":
            m.split_edge(e, tuple(rng.normal(size=3)))
        elif op == "collapse":
            h = 2 * e + (k // len(live)) % 2
            if not m.collapse_ok(h):
                continue
            m.collapse(h, tuple(rng.normal(size=3)))
        else:
            if not m.flip_ok(e):
                continue
            m.flip(e)
        done += 1
        problems = m.is_valid()
        assert problems == [], (op, problems[:3])
    v, f = m.to_arrays()
    s = summary(v, f)
    assert s["edge_manifold"] and s["vertex_manifold"] and s["oriented"]
    assert s["duplicate_faces"] == 0 and s["unreferenced"] == 0
    for key in ("euler", "boundary_loops", "components"):
        assert s[key] == ref[key], key
    assert m.n_vertices() - m.n_edges() + m.n_faces() == ref["euler"]


def _cyclic_rows(f):
    """Faces as rows rotated to start at their smallest index (orientation kept), sorted."""
    f = np.asarray(f)
    r = np.argmin(f, axis=1)
    rows = np.stack([f[np.arange(len(f)), (r + k) % 3] for k in range(3)], 1)
    return rows[np.lexsort(rows.T[::-1])]


def test_reorder_renumbers_the_same_mesh_in_the_new_order():
    """HalfedgeMesh::reorder (the remesher's spatial_renumbering): vertex k becomes old vertex
    order[k], the edges follow in order of their (smaller, larger) new end, the faces in order of
    their smallest new corner; the faces and their orientation are the same."""
    m = _core.HalfedgeMesh(*torus(200))
    rng = np.random.default_rng(3)
    for e in rng.choice(m.edges_capacity(), 20, replace=False):  # appended vertices, as splits leave
        a, b = m.edge_vertices(int(e))
        m.split_edge(int(e), tuple(0.5 * (m.positions()[a] + m.positions()[b])))
    m.garbage_collection()
    v0, f0 = m.to_arrays()
    order = rng.permutation(m.n_vertices())
    m.reorder(list(order))
    assert m.is_valid() == []
    v1, f1 = m.to_arrays()
    np.testing.assert_array_equal(v1, v0[order])
    np.testing.assert_array_equal(_cyclic_rows(order[f1]), _cyclic_rows(f0))
    assert np.all(np.diff(f1.min(axis=1)) >= 0)
    ends = np.array([sorted(m.edge_vertices(e)) for e in range(m.edges_capacity())])
    assert np.all(np.lexsort(ends.T[::-1]) == np.arange(len(ends)))


def test_reorder_validates_its_order():
    m = _core.HalfedgeMesh(*grid(4))
    n = m.n_vertices()
    with pytest.raises(InvalidInputError, match="entries for"):
        m.reorder(list(range(n - 1)))
    with pytest.raises(InvalidInputError, match="appears twice"):
        m.reorder([0] + list(range(n - 1)))
    with pytest.raises(InvalidInputError, match="is not a vertex"):
        m.reorder(list(range(1, n + 1)))
    m.collapse(next(h for h in range(2 * m.edges_capacity()) if m.collapse_ok(h)), (0.5, 0.5, 0.0))
    with pytest.raises(InvalidInputError, match="garbage_collection"):
        m.reorder(list(range(n)))
