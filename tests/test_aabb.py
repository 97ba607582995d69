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


@pytest.mark.parametrize("which", ["icosphere", "soup", "fan_strip"])
def test_hint_gives_identical_result_and_threads_do_not_matter(which):
    """A seeded query starts at the hint's leaf and walks up the tree (aabb.cpp, search): on a
    sphere, on a soup of overlapping triangles and on split-clipped fans and slivers (faces with
    several leaf entries), with random, exact and no hints, its bits are the unseeded query's."""
    rng = np.random.default_rng(2)
    V, F = {"icosphere": _icosphere, "soup": lambda: _soup(rng),
            "fan_strip": lambda: _fan_and_strip(rng)}[which]()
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


def _cad_box_or(which, make, rng):
    """procedural cad_box(1000) when ``which`` is "cad_box", else ``make(rng)``: (V, F)."""
    if which == "cad_box":
        from remeshbench.datasets import procedural

        V, F = procedural.cad_box(1000)
        return np.ascontiguousarray(V, dtype=float), np.ascontiguousarray(F, dtype=np.int32)
    return make(rng)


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
    V, F = _cad_box_or(which, _fan_and_strip, rng)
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


def _near_slivers(rng, V, F, n=600):
    """Query points around the thinnest faces of (V, F), at the scale of their own height: on the
    face, across its long edge by up to 3 heights (in the plane: the nearest face is often a
    neighbouring sliver), and off the plane by 0 to half a height, plus one ulp off the face."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e = np.stack([b - a, c - b, a - c], 1)
    longest = np.linalg.norm(e, axis=2).max(1)
    height = np.linalg.norm(np.cross(b - a, c - a), axis=1) / longest
    thin = np.argsort(height / longest)[: max(50, len(F) // 4)]
    f = thin[rng.integers(0, len(thin), n)]
    on = np.einsum("kj,kjd->kd", rng.dirichlet([1, 1, 1], size=n), V[F[f]])
    k = np.argmax(np.linalg.norm(e[f], axis=2), 1)
    u = e[f, k] / np.linalg.norm(e[f, k], axis=1)[:, None]
    nrm = np.cross(b[f] - a[f], c[f] - a[f])
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    across = np.cross(nrm, u)
    h = height[f][:, None]
    P = [on, on + rng.uniform(-3, 3, (n, 1)) * h * across,
         on + rng.uniform(-3, 3, (n, 1)) * h * across + rng.choice([0, 1e-6, 1e-3, 0.5], (n, 1)) * h * nrm,
         np.nextafter(on, on + rng.normal(size=on.shape))]
    return np.ascontiguousarray(np.vstack(P))


@pytest.mark.parametrize("which", ["fan_strip", "cad_box"])
def test_sliver_capsules_prune_without_changing_a_bit(which):
    """The leaf scan passes over a sliver piece whose capsule (around its longest edge, of its
    height as radius) is farther than the best so far. Around slivers, at the scale of their
    height (where a bound that forgot the radius or the rounding pad would drop the answer or a
    tie), every output of the split tree (with capsules) equals the unsplit tree's (none) and the
    brute force's faces and distances."""
    rng = np.random.default_rng(23)
    V, F = _cad_box_or(which, _fan_and_strip, rng)
    P = _near_slivers(rng, V, F)
    ref = _core.closest_points(V, F, P, max_refs_per_face=1.0)
    got = _core.closest_points(V, F, P)
    for a, b in zip(ref, got):
        assert a.tobytes() == b.tobytes()
    sub = np.arange(0, len(P), 7)
    best_face, best_d2 = _brute_exact(V, F, P[sub])
    np.testing.assert_array_equal(got[1][sub], best_face)
    np.testing.assert_array_equal(got[3][sub], best_d2)
    # the remesher's seeded queries too (walk, tree from the hint's leaf)
    r = _core.Remesher(V, F, np.ones(len(V)))
    hints = np.ascontiguousarray(rng.integers(0, len(F), len(P)), dtype=np.int32)
    for a, b in zip(ref, r.closest_points(P, hints)):
        assert a.tobytes() == b.tobytes()


def _ring_zipper(a_idx, a_ang, b_idx, b_ang):
    """Faces joining an inner ring a to an outer ring b (angles sorted, both starting at 0),
    counter-clockwise seen from +z: long thin triangles when the rings' spacings differ."""
    na, nb = len(a_idx), len(b_idx)
    out, i, j = [], 0, 0
    while i < na or j < nb:
        nxt_a = a_ang[(i + 1) % na] + (2 * np.pi if i + 1 >= na else 0) if i < na else np.inf
        nxt_b = b_ang[(j + 1) % nb] + (2 * np.pi if j + 1 >= nb else 0) if j < nb else np.inf
        if nxt_a <= nxt_b:
            out.append((a_idx[i % na], b_idx[j % nb], a_idx[(i + 1) % na]))
            i += 1
        else:
            out.append((a_idx[i % na], b_idx[j % nb], b_idx[(j + 1) % nb]))
            j += 1
    return out


def _flat_fan_in_slivers(rng):
    """A dense fan (2000 spokes) on the plane z = 0 inside two rings of slivers (aspect up to
    ~1e3), so that the fan's corners are interior vertices and points on it are at distance
    exactly 0 (the CAD case: a flat, axis-aligned face)."""
    radii, counts = (1.0, 2.0, 2.3), (2000, 90, 130)
    V, rings = [np.zeros(3)], []
    for r, n in zip(radii, counts):
        ang = np.concatenate([[0.0], np.sort(rng.uniform(0, 2 * np.pi, n - 1))])
        rings.append((len(V) + np.arange(n), ang))
        V += list(np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)], 1))
    rim = rings[0][0]
    F = [(0, rim[k], rim[(k + 1) % len(rim)]) for k in range(len(rim))]
    F += _ring_zipper(*rings[0], *rings[1]) + _ring_zipper(*rings[1], *rings[2])
    return np.ascontiguousarray(np.array(V)), np.ascontiguousarray(np.array(F), dtype=np.int32)


def _brute_exact(V, F, P):
    """Per query the lowest face index at the smallest distance, each face's distance computed
    by the core's own point-triangle test (one-face trees): the tree's rule, by brute force."""
    d2 = np.stack([_core.closest_points(V, F[[g]], P)[3] for g in range(len(F))], 1)
    return np.argmin(d2, axis=1), d2.min(axis=1)  # argmin: the first (lowest) of equal minima


@pytest.mark.parametrize("which", ["flat_fan", "cad_box"])
def test_ties_at_distance_zero_answered_locally(which):
    """The remesher's closest-point query (a walk from a hint face; a walk that ends at distance
    exactly 0 is answered from the faces around it, not the tree) gives the tree's bits: points
    inside faces, exactly on edges (midpoints, where one face may class the point as interior and
    its neighbour's edge projection round to it, or not), one ulp off edges, at corners (ties over
    a whole fan, 2000 faces at the fan's centre) -- the lowest index at distance 0, as brute force
    says. Fails when the local answer keeps the walk's face instead of the lowest index, or looks
    only across the edge with a zero weight."""
    rng = np.random.default_rng(19)
    V, F = _cad_box_or(which, _flat_fan_in_slivers, rng)
    r = _core.Remesher(V, F, np.ones(len(V)))
    n = 300
    f = rng.integers(0, len(F), n)
    inside = np.einsum("kj,kjd->kd", rng.dirichlet([1, 1, 1], size=n), V[F[f]])
    k = rng.integers(0, 3, n)
    a, b = V[F[f, k]], V[F[f, (k + 1) % 3]]
    mid = 0.5 * (a + b)
    t = rng.uniform(0, 1, n)[:, None]
    on_edge = a + t * (b - a)
    off_edge = np.nextafter(mid, mid + rng.normal(size=mid.shape))  # one ulp off, any side
    corner = V[F[f, k]]
    P = np.ascontiguousarray(np.vstack([inside, mid, on_edge, off_edge, corner, V[:1]]))
    hint_face = np.concatenate([f, f, f, f, f, f[:1]])
    ref = _core.closest_points(V, F, P)
    best_face, best_d2 = _brute_exact(V, F, P)
    np.testing.assert_array_equal(ref[1], best_face)
    np.testing.assert_array_equal(ref[3], best_d2)
    zero = ref[3] == 0
    assert zero.sum() > 0.5 * len(P)  # most queries are exact ties at 0, the case under test
    # the walk's face is not the answer for many of them (the rule has work to do)
    assert np.sum(zero & (ref[1] != hint_face)) > 0.2 * len(P)
    # hints: the face the point was made on, a random face of its corner's fan, and none
    fan_face = np.array([rng.choice(np.flatnonzero((F == F[g, kk]).any(1))) for g, kk in
                         zip(np.concatenate([f] * 5 + [f[:1]]), np.concatenate([k] * 5 + [k[:1]]))])
    for hints in (hint_face, fan_face, np.full(len(P), -1)):
        got = r.closest_points(P, np.ascontiguousarray(hints, dtype=np.int32))
        for x, y in zip(ref, got):
            assert x.tobytes() == y.tobytes()


def _unit_face_normals(V, F):
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    return np.ascontiguousarray(n / np.linalg.norm(n, axis=1)[:, None])


@pytest.mark.parametrize("which", ["cad_box", "cad_gear"])
def test_sides_near_agree_with_the_closest_faces_side(which):
    # The remesher's crease test asks only which side of dot(n, m) > cos_min the closest input
    # face is on; sides_near answers from the faces that may lie within a bound (some face's
    # distance), deciding whole subtrees by their normal cones. Wherever it answers, the answer
    # must be the closest face's side; where it cannot (both sides near), it says 0.
    from remeshbench.datasets import procedural

    rng = np.random.default_rng(7)
    V, F = getattr(procedural, which)(1500)
    V, F = np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int32)
    FN = _unit_face_normals(V, F)
    k = 3000
    scale = np.linalg.norm(V.max(0) - V.min(0))
    P = np.ascontiguousarray(V[rng.integers(0, len(V), k)] + 0.01 * scale * rng.normal(size=(k, 3)))
    _, closest, _, d2 = _core.closest_points(V, F, P)
    # the bound: the distance to a hint face near the closest one (as the remesher's hints are)
    _, hint, _, _ = _core.closest_points(V, F, P + 0.002 * scale * rng.normal(size=(k, 3)))
    hint_d2 = ((trimesh.triangles.closest_point(V[F[hint]], P) - P) ** 2).sum(axis=1)
    bound = np.ascontiguousarray(np.maximum(hint_d2, d2))
    # test normals: a face normal near the point, tilted at random (both sides occur)
    N = FN[hint] + 1.5 * rng.normal(size=(k, 3))
    N = np.ascontiguousarray(N / np.linalg.norm(N, axis=1)[:, None])
    for cos_min in (0.2, 0.7):
        side = _core.sides_near(V, F, P, N, bound, cos_min, FN)
        assert side.shape == (k,) and side.dtype == np.int32
        dots = np.einsum("ij,ij->i", N, FN[closest])
        clear = np.abs(dots - cos_min) > 1e-9  # rounding of numpy's dot aside
        truth = np.where(dots > cos_min, 1, -1)
        decided = (side != 0) & clear
        np.testing.assert_array_equal(side[decided], truth[decided])
        # every kind of answer occurs, and most points are decided (else the test is idle)
        assert (side == 1).sum() > k // 20 and (side == -1).sum() > k // 20
        assert 0 < (side == 0).sum() < k // 2
        # a bound that takes in every face sees both sides on these closed meshes (a face's own
        # normal passes, the opposite face's fails)
        own = np.ascontiguousarray(FN[hint[:50]])
        everything = _core.sides_near(V, F, P[:50], own, np.full(50, 4 * scale * scale), cos_min, FN)
        assert (everything == 0).all()


def test_sides_near_rejects_bad_input():
    V, F = _icosphere()
    FN = _unit_face_normals(V, F)
    P, N = V[:3].copy(), np.ascontiguousarray(FN[:3])
    b = np.ones(3)
    with pytest.raises(InvalidInputError, match="3 faces|normals for"):
        _core.sides_near(V, F, P, N, b, 0.2, np.ascontiguousarray(FN[:3]))
    with pytest.raises(InvalidInputError, match="bounds for 3 query points"):
        _core.sides_near(V, F, P, N, b[:2], 0.2, FN)
    with pytest.raises(InvalidInputError, match="bounds for 3 query points"):
        _core.sides_near(V, F, P, np.ascontiguousarray(N[:1]), b, 0.2, FN)
    Nb = N.copy()
    Nb[2, 0] = np.nan
    with pytest.raises(InvalidInputError, match="test normal 2"):
        _core.sides_near(V, F, P, Nb, b, 0.2, FN)
    with pytest.raises(InvalidInputError, match="empty"):
        _core.sides_near(V, np.zeros((0, 3), np.int32), P, N, b, 0.2, FN[:0])
