"""AABB tree and kd-tree of the C++ core against brute force (numpy / trimesh)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from remeshbench import _core
from remeshbench.errors import InvalidInputError

from _meshes_for_core import PARALLEL_MIN_PER_THREAD


def _brute_closest(V, F, P):
    """Closest point over all triangles for every query, via trimesh's vectorised Ericson."""
    tri = V[F]  # (m, 3, 3)
    pts = np.empty_like(P)
    d2 = np.empty(len(P))
    for i, p in enumerate(P):
        q = trimesh.triangles.closest_point(tri, np.repeat(p[None], len(F), axis=0))
        dd = ((q - p) ** 2).sum(axis=1)
        j = int(np.argmin(dd))
        pts[i], d2[i] = q[j], dd[j]
    return pts, d2


def _icosphere():
    m = trimesh.creation.icosphere(subdivisions=3)
    return np.ascontiguousarray(m.vertices, dtype=np.float64), np.ascontiguousarray(m.faces, dtype=np.int32)


def _soup(rng, m=300):
    V = rng.normal(size=(3 * m, 3))
    # small random triangles scattered in a box: many overlapping boxes, no shared vertices
    centers = rng.uniform(-2, 2, size=(m, 3))
    V = (centers[:, None, :] + 0.3 * V.reshape(m, 3, 3)).reshape(-1, 3)
    F = np.arange(3 * m, dtype=np.int32).reshape(m, 3)
    return np.ascontiguousarray(V), F


def _queries(rng, V, k=150):
    near = V[rng.integers(0, len(V), k)] + 0.05 * rng.normal(size=(k, 3))
    far = 10.0 * rng.normal(size=(k, 3))
    return np.ascontiguousarray(np.vstack([near, far]))


@pytest.mark.parametrize("which", ["icosphere", "soup"])
def test_closest_matches_brute_force(which):
    rng = np.random.default_rng(1)
    V, F = _icosphere() if which == "icosphere" else _soup(rng)
    P = _queries(rng, V)
    pts, faces, bary, d2 = _core.closest_points(V, F, P)
    bpts, bd2 = _brute_closest(V, F, P)
    assert pts.shape == P.shape and faces.shape == (len(P),) and faces.dtype == np.int32
    np.testing.assert_allclose(d2, bd2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pts, bpts, rtol=0, atol=1e-12 * (1 + np.abs(bpts).max()))
    # the reported face and barycentrics reproduce the point, and sqdist is |p - q|^2
    np.testing.assert_allclose(bary.sum(axis=1), 1.0, atol=1e-12)
    assert (bary >= -1e-12).all()
    recon = np.einsum("kj,kjd->kd", bary, V[F[faces]])
    np.testing.assert_allclose(recon, pts, atol=1e-12)
    np.testing.assert_allclose(((P - pts) ** 2).sum(axis=1), d2, rtol=1e-12, atol=1e-15)


def test_hint_gives_identical_result_and_threads_do_not_matter():
    rng = np.random.default_rng(2)
    V, F = _icosphere()
    # enough queries that the query loop really splits over 2 threads (cpp/parallel.h)
    P = _queries(rng, V, 3 * PARALLEL_MIN_PER_THREAD)
    ref = _core.closest_points(V, F, P, threads=1)
    for hints in (rng.integers(0, len(F), len(P)).astype(np.int32), ref[1].copy(),
                  np.full(len(P), -1, np.int32)):
        got = _core.closest_points(V, F, P, threads=2, hints=hints)
        for a, b in zip(ref, got):
            np.testing.assert_array_equal(a, b)


def test_ties_resolve_to_lowest_face_index():
    V, F = _icosphere()
    P = V[:20].copy()  # query exactly at vertices: every incident face is at distance 0
    _, faces, _, d2 = _core.closest_points(V, F, P)
    assert (d2 == 0).all()
    for i in range(20):
        incident = np.nonzero((F == i).any(axis=1))[0]
        assert faces[i] == incident.min()


def test_degenerate_triangle_is_handled():
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 0, 0]], float)
    F = np.array([[0, 1, 2], [0, 3, 1]], np.int32)  # collinear corners; two coincident corners
    P = np.array([[0.5, 1.0, 0.0], [3.0, 0.0, 0.0], [-1.0, -1.0, 0.0]])
    pts, faces, bary, d2 = _core.closest_points(V, F, P)
    np.testing.assert_allclose(pts, [[0.5, 0, 0], [2, 0, 0], [0, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(d2, [1.0, 1.0, 2.0], atol=1e-15)
    assert np.isfinite(bary).all()


def test_kdtree_matches_brute_force_with_ties():
    rng = np.random.default_rng(3)
    V = rng.uniform(-1, 1, size=(3000, 3))
    V[1500:1600] = V[:100]  # exact duplicates: the lower index must win
    P = np.vstack([rng.uniform(-1.5, 1.5, size=(500, 3)), V[:100], 5 * rng.normal(size=(50, 3))])
    idx = _core.nearest_vertices(V, P)
    d2 = ((P[:, None, :] - V[None]) ** 2).sum(axis=2)
    np.testing.assert_array_equal(idx, np.argmin(d2, axis=1))  # argmin returns the first minimum
    assert idx.dtype == np.int32


def test_bad_input_raises_typed_errors():
    V, F = _icosphere()
    with pytest.raises(InvalidInputError, match="empty"):
        _core.closest_points(V, np.zeros((0, 3), np.int32), V[:3])
    with pytest.raises(InvalidInputError, match="face 0"):
        _core.closest_points(V, np.array([[0, 1, len(V)]], np.int32), V[:3])
    P = V[:3].copy()
    P[1, 2] = np.nan
    with pytest.raises(InvalidInputError, match="query point 1"):
        _core.closest_points(V, F, P)
    Vb = V.copy()
    Vb[5, 0] = np.inf
    with pytest.raises(InvalidInputError, match="vertex 5"):
        _core.closest_points(Vb, F, V[:3])
    with pytest.raises(InvalidInputError, match="empty"):
        _core.nearest_vertices(np.zeros((0, 3)), V[:3])
    with pytest.raises(InvalidInputError, match="hints"):
        _core.closest_points(V, F, P[:1], hints=np.zeros(2, np.int32))


def test_exact_on_slivers():
    """Points inside CAD fan slivers (aspect ~1e4): the distance is rounding-level, not the
    ~eps * aspect^2 of the barycentric formula."""
    from remeshbench.datasets import procedural

    V, F = procedural.cad_box(1000)
    V, F = np.ascontiguousarray(V, dtype=float), np.ascontiguousarray(F, dtype=np.int32)
    rng = np.random.default_rng(5)
    w = rng.dirichlet([1, 1, 1], size=len(F))
    P = np.ascontiguousarray(np.einsum("kj,kjd->kd", w, V[F]))
    _, _, _, d2 = _core.closest_points(V, F, P)
    assert np.sqrt(d2.max()) < 1e-14


def _fan_and_strip(rng):
    """A dense planar fan (long spokes at every angle) and a strip of near-parallel slivers, both
    turned to a random orientation so that no sliver lies along an axis."""
    n = 400
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    rim = np.stack([np.cos(ang), np.sin(ang), np.zeros(n)], 1)
    V = [np.zeros((1, 3)), rim]
    F = [np.stack([np.zeros(n, int), 1 + np.arange(n), 1 + (np.arange(n) + 1) % n], 1)]
    # strip: two rows of points 2 apart, unevenly spaced, joined as quads split into slivers
    k = 300
    t0 = np.sort(rng.uniform(0, 1, k)); t1 = np.sort(rng.uniform(0, 1, k))
    a = np.stack([3 + 0.2 * t0, -1 + 0.5 * t0, np.zeros(k)], 1)
    b = np.stack([5 + 0.2 * t1, 0.5 * t1, np.zeros(k)], 1)
    base = 1 + n
    V += [a, b]
    i = np.arange(k - 1)
    F += [np.stack([base + i, base + k + i, base + i + 1], 1),
          np.stack([base + i + 1, base + k + i, base + k + i + 1], 1)]
    V = np.vstack(V)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V = V @ q.T + rng.normal(size=3)
    return np.ascontiguousarray(V), np.ascontiguousarray(np.vstack(F), dtype=np.int32)


@pytest.mark.parametrize("which", ["fan_strip", "cad_box"])
def test_split_clipping_gives_the_same_bits(which):
    """The tree's split clipping (long triangles entered in several leaves with clipped boxes)
    changes only the pruning: on fans and slivers, with queries on the surface, at shared
    vertices (ties between many faces at distance 0) and off it, every output is bit-identical
    to the unsplit tree's, whatever the budget; ties go to the lowest incident face; results
    agree with brute force."""
    rng = np.random.default_rng(11)
    if which == "cad_box":
        from remeshbench.datasets import procedural

        V, F = procedural.cad_box(1000)
        V, F = np.ascontiguousarray(V, dtype=float), np.ascontiguousarray(F, dtype=np.int32)
    else:
        V, F = _fan_and_strip(rng)
    # the split path is exercised: most of these faces get several entries
    assert _core.aabb_references(V, F, max_refs_per_face=1.0) == len(F)
    assert _core.aabb_references(V, F, max_refs_per_face=4.0) > 3 * len(F)
    w = rng.dirichlet([1, 1, 1], size=400)
    f = rng.integers(0, len(F), 400)
    on = np.einsum("kj,kjd->kd", w, V[F[f]])
    verts = rng.integers(0, len(V), 200)
    P = np.ascontiguousarray(np.vstack([on, V[verts], on + 0.01 * rng.normal(size=on.shape),
                                        _queries(rng, V, 100)]))
    ref = _core.closest_points(V, F, P, max_refs_per_face=1.0)
    for budget in (1.3, 4.0, 64.0):
        got = _core.closest_points(V, F, P, max_refs_per_face=budget)
        for a, b in zip(ref, got):
            assert a.tobytes() == b.tobytes(), budget
    got = _core.closest_points(V, F, P, hints=np.ascontiguousarray(f[rng.integers(0, 400, len(P))], dtype=np.int32))
    for a, b in zip(ref, got):
        assert a.tobytes() == b.tobytes()
    # ties at a vertex: distance 0 on every incident face, the lowest one wins
    lowest = np.full(len(V), len(F))
    np.minimum.at(lowest, F.ravel(), np.repeat(np.arange(len(F)), 3))
    vq = slice(400, 600)
    assert np.all(ref[3][vq] == 0)
    np.testing.assert_array_equal(ref[1][vq], lowest[verts])
    sub = np.concatenate([np.arange(0, 400, 8), np.arange(600, len(P), 8)])
    _, d2 = _brute_closest(V, F, P[sub])
    np.testing.assert_allclose(ref[3][sub], d2, rtol=1e-9, atol=1e-12)  # trimesh: eps * aspect^2
