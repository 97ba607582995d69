"""Sub-remeshing (paper Alg. 1) of the C++ core: invariants on CAD-like meshes and Fig. 5's cases."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from remeshbench import _core
from remeshbench.errors import InvalidInputError, TopologyError


# --------------------------------------------------------------------------------------------
# meshes


def cad_cylinder(segments=32, radius=1.0, height=10.0, caps=True):
    """Cylinder as CAD exporters write it: caps are fans from a centre vertex, the side is one
    strip of long slivers (two triangles per segment, spanning the full height). Outward normals."""
    t = 2 * np.pi * np.arange(segments) / segments
    ring = np.c_[radius * np.cos(t), radius * np.sin(t), np.zeros(segments)]
    V = [ring, ring + [0, 0, height]]
    F = []
    for i in range(segments):
        j = (i + 1) % segments
        a, b, c, d = i, j, segments + j, segments + i
        F += [[a, b, c], [a, c, d]]
    if caps:
        V.append([[0, 0, 0], [0, 0, height]])
        cb, ct = 2 * segments, 2 * segments + 1
        for i in range(segments):
            j = (i + 1) % segments
            F += [[cb, j, i], [ct, segments + i, segments + j]]
    return np.ascontiguousarray(np.vstack(V), dtype=float), np.asarray(F, dtype=np.int32)


def sliver_box(length=20.0):
    """Box [0, L] x [0, 1] x [0, 1], two triangles per side: four sides of L x 1 slivers."""
    V = np.array([[x, y, z] for x in (0, length) for y in (0, 1) for z in (0, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    F = [[a, b, c] for a, b, c, d in quads] + [[a, c, d] for a, b, c, d in quads]
    return V, np.asarray(F, dtype=np.int32)


def stretched_sphere():
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=2)
    V = np.ascontiguousarray(m.vertices * [1.0, 1.0, 12.0])
    return V, np.ascontiguousarray(m.faces, dtype=np.int32)


def merged(*meshes):
    Vs, Fs, off = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + off)
        off += len(V)
    return np.ascontiguousarray(np.vstack(Vs)), np.ascontiguousarray(np.vstack(Fs), dtype=np.int32)


# --------------------------------------------------------------------------------------------
# mesh facts


def unique_edges(F):
    e = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)


def edge_lengths(V, F):
    e, _ = unique_edges(F)
    return np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)


def face_normals(V, F):
    return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])


def topology(V, F):
    """(euler characteristic, boundary loops, components) of the referenced part of the mesh."""
    e, counts = unique_edges(F)
    used = np.unique(F)
    chi = len(used) - len(e) + len(F)
    b = e[counts == 1]
    loops = 0
    if len(b):
        n = len(V)
        g = sp.coo_matrix((np.ones(len(b)), (b[:, 0], b[:, 1])), shape=(n, n))
        _, lab = connected_components(g, directed=False)
        loops = len(np.unique(lab[np.unique(b)]))
    n = len(V)
    g = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    comps = len(np.unique(lab[used]))
    return chi, loops, comps


def assert_manifold_and_oriented(F):
    _, counts = unique_edges(F)
    assert counts.max() <= 2, "non-manifold edge"
    directed = np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed), "an edge is used twice in one direction"
    # vertex-manifold: the link of every vertex is one path or one cycle
    nv = F.max() + 1
    link = [[] for _ in range(nv)]
    for a, b, c in F:
        link[a].append((b, c))
        link[b].append((c, a))
        link[c].append((a, b))
    for v, edges in enumerate(link):
        nodes = {x for ed in edges for x in ed}
        parent = {x: x for x in nodes}

        def find(x):
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        for x, y in edges:
            parent[find(x)] = find(y)
        assert len({find(x) for x in nodes}) == 1, f"vertex {v} is not manifold"


def check_subremesh(V, F, res, ratio=2.0):
    V2, F2 = res["vertices"], res["faces"]
    e_ave = res["e_ave"]
    scale = np.abs(V).max()
    assert res["remaining_long_edges"] == 0
    # the documented bound: no edge longer than ratio * E_ave of the input
    assert edge_lengths(V2, F2).max() <= ratio * e_ave * (1 + 1e-12)
    # input vertices are kept, in order; the counts reported match
    np.testing.assert_array_equal(V2[: len(V)], V)
    assert res["inserted_vertices"] == len(V2) - len(V)
    # same surface: same area, every vertex on the input (to rounding)
    a0 = 0.5 * np.linalg.norm(face_normals(V, F), axis=1)
    a1 = 0.5 * np.linalg.norm(face_normals(V2, F2), axis=1)
    assert abs(a1.sum() - a0.sum()) <= 1e-9 * a0.sum()
    assert a1.min() > 1e-12 * a1.max(), "zero-area face"
    _, _, _, d2 = _core.closest_points(V, F, V2)
    assert np.sqrt(d2.max()) <= 1e-12 * scale
    # orientation: each new face agrees with the input face it lies in
    centroids = np.ascontiguousarray(V2[F2].mean(axis=1))
    _, parent, _, d2c = _core.closest_points(V, F, centroids)
    assert np.sqrt(d2c.max()) <= 1e-12 * scale
    n0 = face_normals(V, F)[parent]
    n1 = face_normals(V2, F2)
    cos = (n0 * n1).sum(axis=1) / np.linalg.norm(n0, axis=1) / np.linalg.norm(n1, axis=1)
    assert cos.min() > 1 - 1e-9
    # and each input face's area is exactly covered by its children
    np.testing.assert_allclose(np.bincount(parent, weights=a1, minlength=len(F)), a0, rtol=1e-9)
    assert topology(V, F) == topology(V2, F2)
    assert_manifold_and_oriented(F2)


def shifted(mesh, offset):
    return mesh[0] + np.asarray(offset, float), mesh[1]


# name -> (mesh factory, ratio): an open side strip alone has no edge > 2 x mean, so it uses 1.5
CAD_MESHES = {
    "cylinder": (cad_cylinder, 2.0),
    "open_cylinder": (lambda: cad_cylinder(segments=24, height=7.0, caps=False), 1.5),
    "wide_cylinder": (lambda: cad_cylinder(segments=48, radius=6.0, height=1.0), 2.0),
    "sliver_box": (sliver_box, 2.0),
    "stretched_sphere": (stretched_sphere, 2.0),
    "two_components": (lambda: merged(cad_cylinder(16), shifted(sliver_box(30.0), [5, 0, 0])), 2.0),
}


# --------------------------------------------------------------------------------------------
# tests


@pytest.mark.parametrize("name", sorted(CAD_MESHES))
@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_cad_meshes_keep_surface_topology_and_orientation(name, variant):
    make, ratio = CAD_MESHES[name]
    V, F = make()
    V = np.ascontiguousarray(V)
    assert _core.has_long_edges(V, F, ratio=ratio)
    res = _core.subremesh(V, F, variant=variant, ratio=ratio)
    mean = edge_lengths(V, F).mean()
    assert res["e_ave"] == pytest.approx(mean if variant == "paper" else 0.75 * mean, rel=1e-12)
    assert res["long_edges"] == int((edge_lengths(V, F) > ratio * res["e_ave"]).sum()) > 0
    assert res["passes"] >= 1 and res["inserted_vertices"] > 0
    check_subremesh(V, F, res, ratio=ratio)


def test_sliver_cylinder_side_is_cut_into_rows():
    V, F = cad_cylinder(segments=32, height=10.0)
    res = _core.subremesh(V, F)
    n = int(np.floor(np.hypot(10.0, 2 * np.sin(np.pi / 32)) / res["e_ave"]))  # diagonal's count
    V2 = res["vertices"]
    new = V2[len(V):]
    # every vertical edge and every side diagonal carries n points, at heights k / (n + 1) * 10
    side = new[np.abs(np.linalg.norm(new[:, :2], axis=1) - 1.0) > 1e-9]  # not on the rim circle
    heights = np.unique(np.round(new[:, 2], 9))
    np.testing.assert_allclose(heights, 10.0 * np.arange(1, n + 1) / (n + 1), atol=1e-9)
    assert len(new) == 2 * 32 * n
    assert len(side) == 32 * n  # diagonals' points are inside the circle; verticals' on it


def test_mesh_without_long_edges_is_returned_unchanged():
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=2)
    V, F = np.ascontiguousarray(m.vertices), np.ascontiguousarray(m.faces, dtype=np.int32)
    assert not _core.has_long_edges(V, F)
    res = _core.subremesh(V, F)
    np.testing.assert_array_equal(res["vertices"], V)
    np.testing.assert_array_equal(res["faces"], F)
    assert res["passes"] == 0 and res["inserted_vertices"] == 0 and res["long_edges"] == 0
    assert _core.subremesh(*cad_cylinder(), max_passes=0)["inserted_vertices"] == 0


def points_on_segment(P, a, b, tol=1e-12):
    ab = b - a
    t = (P - a) @ ab / (ab @ ab)
    d = np.linalg.norm(P - (a + t[:, None] * ab), axis=1)
    inside = (d < tol) & (t > tol) & (t < 1 - tol)
    return np.sort(t[inside])


def test_fig5_one_long_edge():
    a, b, c = np.array([0.0, 0, 0]), np.array([5.0, 1.0, 0]), np.array([10.0, 0, 0])
    V = np.array([a, c, b])
    F = np.array([[0, 1, 2]], np.int32)
    res = _core.subremesh(V, F, e_ave=3.0)  # threshold 6: only ac (10) is long; ab = bc = 5.10
    new = res["vertices"][3:]
    assert res["long_edges"] == 1 and res["passes"] == 1
    np.testing.assert_allclose(points_on_segment(new, a, c), [0.25, 0.5, 0.75])  # floor(10/3) = 3
    n_ab, n_bc = len(points_on_segment(new, a, b)), len(points_on_segment(new, b, c))
    assert n_ab + n_bc == 3 and {n_ab, n_bc} == {1, 2}  # same number, split by length ratio
    assert len(new) == 6 and len(res["faces"]) == 7  # a strip of 2 triangles + 2 quads + 1 pentagon
    check_subremesh(V, F, res)


def test_fig5_two_long_edges_pair_longest_with_second():
    a, b, c = np.array([0.0, 0, 0]), np.array([9.5, 1.0, 0]), np.array([10.0, 0, 0])
    V = np.array([a, c, b])
    F = np.array([[0, 1, 2]], np.int32)
    res = _core.subremesh(V, F, e_ave=2.5)  # threshold 5: ac = 10, ab = 9.55 long; bc = 1.12
    new = res["vertices"][3:]
    assert res["long_edges"] == 2 and res["passes"] == 1
    t_ac, t_ab = points_on_segment(new, a, c), points_on_segment(new, a, b)
    np.testing.assert_allclose(t_ac, [0.2, 0.4, 0.6, 0.8])  # floor(10 / 2.5) = 4
    np.testing.assert_allclose(t_ab, [0.2, 0.4, 0.6, 0.8])  # 4 as well, not floor(9.55/2.5) = 3
    assert len(points_on_segment(new, b, c)) == 0
    # corresponding points are joined: rungs from the k-th point of ac to the k-th point of ab
    F2, V2 = res["faces"], res["vertices"]
    edges = {tuple(sorted(e)) for f in F2 for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))}
    idx = {tuple(np.round(p, 12)): i for i, p in enumerate(V2)}
    for t in t_ac:
        i = idx[tuple(np.round(a + t * (c - a), 12))]
        j = idx[tuple(np.round(a + t * (b - a), 12))]
        assert (min(i, j), max(i, j)) in edges
    check_subremesh(V, F, res)


def test_shared_edge_points_conform_across_faces():
    # two triangles sharing the long edge (0, 1); each asks for points on it
    V = np.array([[0, 0, 0], [12, 0, 0], [6, 1, 0], [6, -2, 0.5]], float)
    F = np.array([[0, 1, 2], [1, 0, 3]], np.int32)
    res = _core.subremesh(V, F, e_ave=2.0)
    assert len(points_on_segment(res["vertices"][4:], V[0], V[1])) == 6  # floor(12 / 2)
    check_subremesh(V, F, res)


def test_deterministic():
    V, F = CAD_MESHES["two_components"][0]()
    V = np.ascontiguousarray(V)
    r1, r2 = _core.subremesh(V, F), _core.subremesh(V, F)
    np.testing.assert_array_equal(r1["vertices"], r2["vertices"])
    np.testing.assert_array_equal(r1["faces"], r2["faces"])


def test_max_passes_reports_remaining_long_edges():
    V, F = cad_cylinder(segments=8, radius=20.0, height=1.0)  # fat cap triangles need several passes
    full = _core.subremesh(V, F, e_ave=1.0)
    assert full["passes"] >= 2 and full["remaining_long_edges"] == 0
    one = _core.subremesh(V, F, e_ave=1.0, max_passes=1)
    assert one["passes"] == 1 and one["remaining_long_edges"] > 0


def test_bad_input_raises_typed_errors():
    V, F = sliver_box()
    with pytest.raises(InvalidInputError, match="variant"):
        _core.subremesh(V, F, variant="nope")
    with pytest.raises(InvalidInputError, match="ratio"):
        _core.subremesh(V, F, ratio=0.0)
    with pytest.raises(InvalidInputError, match="max_passes"):
        _core.subremesh(V, F, max_passes=-1)
    with pytest.raises(InvalidInputError, match="fan_max_angle"):
        _core.subremesh(V, F, fan_max_angle=30.0)
    Vn = V.copy()
    Vn[3, 1] = np.nan
    with pytest.raises(InvalidInputError, match="vertex 3"):
        _core.subremesh(Vn, F)
    with pytest.raises(InvalidInputError, match="face 1"):
        _core.subremesh(V, np.array([[0, 1, 2], [0, 0, 1]], np.int32))
    with pytest.raises(InvalidInputError, match="at least one face"):
        _core.subremesh(V, np.zeros((0, 3), np.int32))
    # a huge edge among tiny ones: a clear error, not an int overflow or a 100 GB allocation
    Vh = np.array([[0, 0, 0], [1e9, 0, 0], [0, 1e-3, 0], [1e-3, 1e-3, 0]], float)
    with pytest.raises(InvalidInputError, match="E_ave"):
        _core.subremesh(Vh, np.array([[0, 1, 2], [0, 2, 3]], np.int32), e_ave=1e-3)
    # an edge shared by three faces
    Vt = np.array([[0, 0, 0], [30, 0, 0], [1, 1, 0], [1, -1, 0], [1, 0, 1]], float)
    Ft = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], np.int32)
    with pytest.raises(TopologyError, match=r"edge \(0, 1\) is shared by more than two faces \(faces 0, 1, 2\)"):
        _core.subremesh(Vt, Ft)
    # zero-area face that would need refinement
    Vz = np.array([[0, 0, 0], [30, 0, 0], [15, 0, 0], [0, 1, 0], [0, -1, 0]], float)
    with pytest.raises(InvalidInputError, match="zero area"):
        _core.subremesh(Vz, np.array([[0, 1, 2], [0, 3, 1]], np.int32), e_ave=1.0)


def random_hull(seed):
    """Convex hull of random anisotropic points: closed, with long thin faces (outward normals)."""
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(seed)
    P = rng.normal(size=(60, 3)) * [1.0, 3.0, 15.0]
    h = ConvexHull(P)
    F = h.simplices.copy()
    c = P.mean(axis=0)
    n = np.cross(P[F[:, 1]] - P[F[:, 0]], P[F[:, 2]] - P[F[:, 0]])
    flip = ((P[F[:, 0]] - c) * n).sum(axis=1) < 0
    F[flip] = F[flip][:, ::-1]
    used, inv = np.unique(F, return_inverse=True)
    return np.ascontiguousarray(P[used]), inv.reshape(-1, 3).astype(np.int32)


def random_patch(seed):
    """Delaunay triangulation of random points on a height field: one boundary loop, slivers along
    the hull."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 1, size=(80, 2)) * [10.0, 1.0]
    F = Delaunay(xy).simplices.astype(np.int32)
    V = np.c_[xy, 0.3 * np.sin(xy[:, 0]) * np.cos(3 * xy[:, 1])]
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    F[n[:, 2] < 0] = F[n[:, 2] < 0][:, ::-1]
    return np.ascontiguousarray(V), np.ascontiguousarray(F)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("make", [random_hull, random_patch])
def test_random_meshes_keep_invariants(make, seed):
    V, F = make(seed)
    ratio = 2.0 if _core.has_long_edges(V, F) else 1.5
    res = _core.subremesh(V, F, ratio=ratio)
    assert res["long_edges"] > 0
    check_subremesh(V, F, res, ratio=ratio)


@pytest.mark.parametrize("name,n", [("cad_box", 1000), ("cad_cylinder", 2000)])
def test_procedural_cad_meshes(name, n):
    """The datasets' CAD meshes: invariants, and no triangle more obtuse than the input's worst
    (without the obtuse-face propagation, points pushed into cad_box's fan slivers by their
    neighbours were fanned from the near-collinear corner: 179.9 degree triangles)."""
    import trimesh

    from remeshbench.datasets import procedural

    V, F = getattr(procedural, name)(n)
    V, F = np.ascontiguousarray(V, dtype=float), np.ascontiguousarray(F, dtype=np.int32)
    res = _core.subremesh(V, F)
    assert res["long_edges"] > 0
    check_subremesh(V, F, res)
    worst_in = trimesh.triangles.angles(V[F]).max()
    worst_out = trimesh.triangles.angles(res["vertices"][res["faces"]]).max()
    assert worst_out <= worst_in + 1e-9
    if name == "cad_box":  # the literal rule (never pass points on) does make needles here
        literal = _core.subremesh(V, F, fan_max_angle=180.0)
        check_subremesh(V, F, literal)
        assert trimesh.triangles.angles(literal["vertices"][literal["faces"]]).max() > worst_in + 0.1


def test_flat_sliver_next_to_a_long_edge_continues_the_strip():
    # face 0 has the long edge (0, 1); face 1 = (0, 2, 3) is a flat sliver on the short edge
    # (0, 2) that face 0's split puts points on; a fan from corner 3 (just beyond 2) would make
    # needles, so its other long side (0, 3) gets the points too
    # threshold 4: only (0, 1) = 5 is long; (0, 2) gets one of its floor(5 / 2) = 2 points
    V = np.array([[0, 0, 0], [5, 0, 0], [2.5, 1.0, 0], [2.575, 1.05, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    res = _core.subremesh(V, F, e_ave=2.0)
    new = res["vertices"][4:]
    n02 = len(points_on_segment(new, V[0], V[2]))
    assert n02 > 0
    assert len(points_on_segment(new, V[0], V[3])) == n02  # the tiny side (2, 3) gets none
    assert len(points_on_segment(new, V[2], V[3])) == 0
    check_subremesh(V, F, res)
    literal = _core.subremesh(V, F, e_ave=2.0, fan_max_angle=180.0)
    assert len(points_on_segment(literal["vertices"][4:], V[0], V[3])) == 0


def test_authors_code_variant_cuts_into_floor_plus_one_pieces():
    V, F = cad_cylinder(segments=32, height=10.0)
    res = _core.subremesh(V, F, variant="authors-code")
    e_ave = 0.75 * edge_lengths(V, F).mean()
    assert res["e_ave"] == pytest.approx(e_ave, rel=1e-12)
    pieces = int(np.floor(np.hypot(10.0, 2 * np.sin(np.pi / 32)) / e_ave)) + 1
    heights = np.unique(np.round(res["vertices"][len(V):, 2], 9))
    np.testing.assert_allclose(heights, 10.0 * np.arange(1, pieces) / pieces, atol=1e-9)


def test_fuzz_random_meshes_and_parameters():
    rng = np.random.default_rng(7)
    for it in range(16):
        V, F = (random_hull, random_patch)[it % 2](int(rng.integers(0, 10_000)))
        ratio = float(rng.choice([1.0, 1.2, 2.0, 3.0]))
        e_ave = float(rng.uniform(0.3, 1.5)) * edge_lengths(V, F).mean()
        fan = float(rng.choice([120.0, 160.0, 180.0]))
        res = _core.subremesh(V, F, ratio=ratio, e_ave=e_ave, fan_max_angle=fan)
        check_subremesh(V, F, res, ratio=ratio)


def test_has_long_edges_is_subremesh_e_ave_test_at_the_threshold():
    # has_long_edges walks the unique edges without building the edge table: its answer must be
    # "some edge > ratio x the e_ave subremesh computes", also with the ratio a hair either side
    # of the longest edge's own ratio (red if its mean or its longest edge were off)
    from remeshbench.datasets.procedural import cad_cylinder as cylinder, torus_knot

    for V, F in (torus_knot(3000, seed=1), cylinder(800, seed=0)):
        V, F = np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int32)
        e_ave = _core.subremesh(V, F, ratio=1e6)["e_ave"]  # no edge is long: only its mean
        at = edge_lengths(V, F).max() / e_ave
        assert _core.has_long_edges(V, F, ratio=at * (1 - 1e-9))
        assert not _core.has_long_edges(V, F, ratio=at * (1 + 1e-9))
    Vt = np.array([[0, 0, 0], [30, 0, 0], [1, 1, 0], [1, -1, 0], [1, 0, 1]], float)
    Ft = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], np.int32)
    with pytest.raises(TopologyError, match=r"edge \(0, 1\) is shared by more than two faces \(faces 0, 1, 2\)"):
        _core.has_long_edges(Vt, Ft)


def test_only_if_longer_is_has_long_edges_in_the_same_walk():
    # the "auto" trigger inside subremesh: ran=False, and nothing else, exactly when
    # has_long_edges is false at that ratio (a hair either side of the longest edge's own ratio),
    # and otherwise the same output as an unconditional call
    from remeshbench.datasets.procedural import cad_cylinder as cylinder, torus_knot

    for V, F in (torus_knot(3000, seed=1), cylinder(800, seed=0)):
        V, F = np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int32)
        mean = edge_lengths(V, F).mean()
        at = edge_lengths(V, F).max() / mean
        skipped = _core.subremesh(V, F, only_if_longer=at * (1 + 1e-9))
        assert skipped == {"ran": False}
        ran = _core.subremesh(V, F, only_if_longer=at * (1 - 1e-9))
        always = _core.subremesh(V, F)
        assert ran["ran"] and always["ran"]
        assert np.array_equal(ran["vertices"], always["vertices"])
        assert np.array_equal(ran["faces"], always["faces"])
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(InvalidInputError, match="only_if_longer"):
            _core.subremesh(V, F, only_if_longer=bad)

