"""Our CVT [49] and Particle [43] baselines (remeshbench.methods.cvt / .particle): valid output
checked by independent numpy code (tests/_mesh_checks.py), vertex count, shape quality,
determinism, adaptivity, the shared dual's pieces, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("open3d")
pytest.importorskip("scipy")

from _mesh_checks import assert_valid_like, summary  # noqa: E402

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.errors import InvalidInputError  # noqa: E402
from remeshbench.methods import registry  # noqa: E402
from remeshbench.methods._surface_dual import delaunay_flips, subdivide  # noqa: E402

UNIFORM = ("cvt-lloyd", "particle")
ADAPTIVE = ("cvt-lloyd-adaptive", "particle-adaptive")
METHODS = UNIFORM + ADAPTIVE

# (mesh, input vertices, target N)
CASES = [("sphere", 2000, 500), ("torus", 3000, 800), ("open_patch", 2000, 500)]

# Q_avg lower bounds, from the values measured on 2026-12-16 (seed 0) written beside them; the
# bound sits ~0.02 below the measurement, so a real loss of shape quality fails.
Q_AVG_MIN = {
    ("cvt-lloyd", "sphere"): 0.86,           # measured 0.886
    ("cvt-lloyd", "torus"): 0.87,            # measured 0.890
    ("cvt-lloyd", "open_patch"): 0.86,       # measured 0.886
    ("particle", "sphere"): 0.87,            # measured 0.889
    ("particle", "torus"): 0.87,             # measured 0.898
    ("particle", "open_patch"): 0.86,        # measured 0.879
    ("cvt-lloyd-adaptive", "sphere"): 0.86,  # measured 0.886 (the sphere's field is ~uniform)
    ("cvt-lloyd-adaptive", "torus"): 0.86,   # measured 0.880
    ("cvt-lloyd-adaptive", "open_patch"): 0.85,  # measured 0.878
    ("particle-adaptive", "sphere"): 0.83,   # measured 0.854
    ("particle-adaptive", "torus"): 0.81,    # measured 0.833
    ("particle-adaptive", "open_patch"): 0.85,  # measured 0.869
}


def _quality(v, f):
    """Eq. 9 per face, computed here (not by the package)."""
    t = v[f]
    e = np.linalg.norm(t - np.roll(t, 1, axis=1), axis=2)
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    return 6.0 / np.sqrt(3.0) * area / (0.5 * e.sum(1) * e.max(1))


@pytest.fixture(scope="module")
def meshes():
    return {name: procedural.make(name, n) for name, n, _ in CASES}


@pytest.fixture(scope="module")
def results(meshes):
    """Each method on each small mesh, run once for the module."""
    out = {}
    for method in METHODS:
        adapter = registry.load(method)
        for name, _, target in CASES:
            v, f = meshes[name]
            out[method, name] = adapter.remesh(v, f, target_vertices=target)
    return out


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_valid_count_quality(method, case, meshes, results):
    name, _, target = case
    v, f = meshes[name]
    res = results[method, name]
    assert res.vertices.dtype == np.float64 and res.faces.dtype == np.int64
    # manifold, oriented, no duplicate / zero-area faces, same Euler number, boundary loops
    # and components as the input
    assert_valid_like(res.vertices, res.faces, summary(v, f))
    assert 0.9 * target <= len(res.vertices) <= 1.3 * target
    assert len(res.vertices) >= target - 5  # N sites for N asked, minus rare empty cells
    q = _quality(res.vertices, res.faces)
    assert q.mean() >= Q_AVG_MIN[method, name], f"Q_avg {q.mean():.3f}"
    # orientation follows the input's normals: the signed volume keeps its sign on closed ones
    if summary(v, f)["boundary_loops"] == 0:
        def volume(vv, ff):
            t = vv[ff]
            return np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum()
        assert volume(res.vertices, res.faces) > 0 and volume(v, f) > 0
    json.dumps(res.info)  # the runner stores it


@pytest.mark.parametrize("method", METHODS)
def test_info_reports_iterations_and_stages(method, results):
    info = results[method, "sphere"].info
    assert info["iterations"] == len(info["energy"]) == len(info["movement"]) > 0
    assert info["sites"] == 500 and info["adaptive"] == (method in ADAPTIVE)
    assert info["seconds"]["total"] > 0 and "dual_label" in info["seconds"]
    assert "ours" in registry.get_info(method).description
    # the relaxation lowers its energy: last below first
    assert info["energy"][-1] < info["energy"][0]


def test_open_patch_keeps_its_boundary(meshes, results):
    v, f = meshes["open_patch"]
    for method in METHODS:
        res = results[method, "open_patch"]
        info = res.info
        assert info["boundary_sites"] > 10
        # the boundary sites lie on the input's boundary square |x| = 1 or |y| = 1
        b = res.vertices[:info["boundary_sites"] - info["dual"]["sites_dropped"]]
        on_edge = np.isclose(np.abs(b[:, :2]).max(axis=1), 1.0, atol=1e-6)
        assert on_edge.mean() > 0.95, method
        # and no face is flat (an interior vertex slid onto the boundary would make one);
        # measured Q_min 0.51-0.60
        assert _quality(res.vertices, res.faces).min() > 0.3, method


@pytest.mark.parametrize("method", ["cvt-lloyd", "particle-adaptive"])
def test_deterministic_with_seed(method, meshes):
    v, f = meshes["sphere"]
    a = registry.load(method, seed=3).remesh(v, f, target_vertices=300)
    b = registry.load(method, seed=3).remesh(v, f, target_vertices=300)
    c = registry.load(method, seed=4).remesh(v, f, target_vertices=300)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)
    assert a.vertices.shape != c.vertices.shape or not np.array_equal(a.vertices, c.vertices)


@pytest.fixture(scope="module")
def knot_rho():
    """Spearman rho between face area and curvature (the metrics package's definition) on a
    torus knot, every method."""
    from remeshbench.metrics import evaluate
    from remeshbench.metrics.evaluation import Reference

    v, f = procedural.torus_knot(8000)
    ref = Reference((v, f))
    out = {}
    for method in METHODS:
        res = registry.load(method).remesh(v, f, target_vertices=2000)
        out[method] = evaluate(ref, (res.vertices, res.faces))["spearman_area_curvature"]
    return out


def test_adaptive_variants_adapt_and_uniform_ones_do_not(knot_rho):
    # measured 2026-12-16: cvt-lloyd -0.03, particle +0.00, cvt-lloyd-adaptive -0.49,
    # particle-adaptive -0.55
    for method in ADAPTIVE:
        assert knot_rho[method] < -0.3, (method, knot_rho[method])
    for method in UNIFORM:
        assert abs(knot_rho[method]) < 0.1, (method, knot_rho[method])


def test_subdivide_keeps_orientation_and_interpolates():
    v, f = procedural.sphere(100)
    values = v[:, 2].copy()
    v2, f2, val2 = subdivide(v, f, values)
    s = summary(v2, f2)
    assert s["euler"] == 2 and s["edge_manifold"] and s["oriented"] and len(f2) == 4 * len(f)
    np.testing.assert_allclose(val2, v2[:, 2])  # z is linear, so it is interpolated exactly
    # orientation: every child face's normal agrees with its parent's
    def normals(vv, ff):
        t = vv[ff]
        return np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    parent = np.tile(normals(v, f), (4, 1))
    assert (np.einsum("ij,ij->i", normals(v2, f2), parent) > 0).all()


def _delaunay_violations(v, f):
    """Interior edges whose two opposite angles sum to more than pi (computed here)."""
    he = {}
    for i, (a, b, c) in enumerate(f.tolist()):
        for x, y, z in ((a, b, c), (b, c, a), (c, a, b)):
            he[x, y] = z

    def angle(p, q, r):
        u, w = v[q] - v[p], v[r] - v[p]
        return np.arccos(np.clip(u @ w / np.linalg.norm(u) / np.linalg.norm(w), -1, 1))

    return sum(1 for (a, b), c in he.items() if a < b and (b, a) in he
               and angle(c, a, b) + angle(he[b, a], a, b) > np.pi + 1e-9)


def test_delaunay_flips_make_a_flat_patch_delaunay():
    v, f = procedural.open_patch(400)
    v = v.copy()
    v[:, 2] = 0.0  # flat: the Delaunay criterion is the planar one
    before = _delaunay_violations(v, f)
    g, flips = delaunay_flips(v, f)
    assert before > 20 and flips > 20
    assert _delaunay_violations(v, g) == 0
    assert_valid_like(v, g, summary(v, f))
    n = np.cross(v[g[:, 1]] - v[g[:, 0]], v[g[:, 2]] - v[g[:, 0]])
    assert (n[:, 2] > 0).all()  # same side as the input's faces
    g2, flips2 = delaunay_flips(v, g)  # already Delaunay: untouched
    assert flips2 == 0 and np.array_equal(g2, g)


@pytest.mark.parametrize("method", ["cvt-lloyd", "particle"])
def test_bad_input_is_a_typed_error(method, meshes):
    v, f = meshes["sphere"]
    adapter = registry.load(method)
    with pytest.raises(InvalidInputError, match="target_vertices"):
        adapter.remesh(v, f, target_vertices=3)
    with pytest.raises(InvalidInputError):
        adapter.remesh(v[:, :2], f, target_vertices=100)
    pv, pf = meshes["open_patch"]
    with pytest.raises(InvalidInputError, match="boundary"):
        adapter.remesh(pv, pf, target_vertices=10)  # fewer sites than the boundary needs
    with pytest.raises(InvalidInputError, match="iterations"):
        registry.load(method, iterations=-1).remesh(v, f, target_vertices=100)


@pytest.mark.parametrize("far", [False, True], ids=["adjacent", "far"])
def test_repair_removes_a_nonmanifold_edge_and_refills(far):
    from remeshbench.methods._surface_dual import _repair

    v, f = procedural.sphere(80)
    a, b, c = f[0]
    # a stray face on the existing edge (a, b), which then has 3 faces; its third corner is a
    # neighbour of a (holes that touch) or the far side of the sphere (a stray fan at x)
    if far:
        x = int(np.argmax(np.linalg.norm(v - v[a], axis=1)))
    else:
        ring = f[(f == a).any(axis=1)].ravel()
        x = int(next(w for w in ring if w not in (a, b, c)))
    bad = np.concatenate([f, [[a, b, x]]])
    assert not summary(v, bad)["edge_manifold"]
    fixed, info = _repair(v, bad, n_boundary=0)
    assert info["repair_removed"] > 0 and info["repair_added"] > 0
    assert info["repair_unfilled"] == 0
    # a vertex whose whole star was cut out (x's fan plus the stray face: not vertex-manifold)
    # is left unreferenced; the dual drops such sites (info["dual"]["sites_dropped"]). How many
    # depends on the triangulation: 0-3 over sphere(80) seeds 0-59 (1 on this seed's old
    # sphere, 2 on the sphere rotated the CPU-independent way), never more
    used = np.unique(fixed)
    assert len(v) - len(used) <= 3
    remap = np.full(len(v), -1)
    remap[used] = np.arange(len(used))
    assert_valid_like(v[used], remap[fixed], summary(v, f))


@pytest.mark.parametrize("method", UNIFORM)
def test_cad_part_keeps_every_site(method):
    # a CAD gear: large cap fans and slivers. The refined copy must sample every cell (before
    # the area criterion of the refinement, particle lost 142 of 1009 sites here)
    v, f = procedural.cad_gear(2000)
    res = registry.load(method).remesh(v, f, target_vertices=1009)
    assert res.info["dual"]["sites_dropped"] <= 2
    assert 0.9 * 1009 <= len(res.vertices) <= 1.3 * 1009
    s = summary(res.vertices, res.faces)
    assert s["edge_manifold"] and s["vertex_manifold"] and s["oriented"]


def test_labelling_modes_agree_and_cells_are_connected():
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from remeshbench.methods._surface_dual import Domain

    # a thin plate: Euclidean cells reach across it to the other side
    v, f = procedural.cad_box(1000, size=(2.0, 1.0, 0.02))
    dom = Domain(v.astype(np.float64), f.astype(np.int64), 300, seed=1)
    sites, _ = dom.project(dom.initial_sites())
    labels = {mode: dom.label(sites, mode=mode) for mode in ("euclidean", "connected", "graph")}
    a, b = dom.edges[:, 0], dom.edges[:, 1]

    def extra_pieces(lab):
        same = lab[a] == lab[b]
        g = coo_matrix((np.ones(same.sum()), (a[same], b[same])), shape=(len(lab),) * 2)
        _, comp = connected_components(g, directed=False)
        return len(np.unique(np.stack([lab, comp], 1), axis=0)) - len(np.unique(lab))

    assert extra_pieces(labels["euclidean"]) > 10  # the case the clean-up is for
    assert extra_pieces(labels["connected"]) == 0
    assert extra_pieces(labels["graph"]) == 0
    # and each cell holds its own site (the piece kept is the site's, not the other side's)
    from scipy.spatial import cKDTree

    _, anchor = cKDTree(dom.rv).query(sites)
    for mode in ("connected", "graph"):
        assert (labels[mode][anchor] == np.arange(len(sites))).mean() > 0.97, mode
    with pytest.raises(InvalidInputError, match="labelling"):
        dom.label(sites, mode="nearest")


def test_cvt_polish_option_runs_and_rebuilds_the_dual(meshes):
    v, f = meshes["torus"]
    res = registry.load("cvt-lloyd", polish_iterations=2).remesh(v, f, target_vertices=800)
    assert res.info["polish_iterations"] == 2 and len(res.info["polish_energy"]) == 2
    assert "final_dual_label" in res.info["seconds"]
    assert_valid_like(res.vertices, res.faces, summary(v, f))
    assert _quality(res.vertices, res.faces).mean() > 0.85


# --- the speed-ups of branch cvt-speed, each against the formulation it replaced (bit for bit)

def _coarse_as_first_written(v, f, spacing0):
    t = v[f]
    longest = np.linalg.norm(t[:, [1, 2, 0]] - t, axis=2).max(axis=1)
    area = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    return area[longest > spacing0].sum() > 0.01 * area.sum(), longest, area


def test_coarse_test_matches_the_norm_formulation():
    from remeshbench.methods import _surface_dual

    v, f = procedural.cad_cylinder(2000)
    _, longest, area = _coarse_as_first_written(v, f, 1.0)
    # thresholds on both sides of the 1 % decision, and at edge lengths that occur exactly
    order = np.argsort(-longest)
    cum = np.cumsum(area[order]) / area.sum()
    at = longest[order][np.searchsorted(cum, 0.01)]
    thresholds = [at * (1 - 1e-12), at, at * (1 + 1e-12), longest.max(), 0.5 * longest.min(),
                  float(np.median(longest))]
    for s0 in thresholds:
        assert _surface_dual._coarse(v, f, s0) == _coarse_as_first_written(v, f, s0)[0]
    assert {_surface_dual._coarse(v, f, s0) for s0 in thresholds} == {True, False}


def test_twins_and_edge_lookup_match_halfedge_twins_and_isin():
    from remeshbench.mesh.edges import halfedge_twins, halfedges, pair_keys
    from remeshbench.methods._surface_dual import _has_key

    v, f = procedural.make("open_patch", 500)
    n = len(v)
    a, b = halfedges(f)
    twin, sorted_keys = halfedge_twins(f, n, return_sorted_keys=True)
    assert np.array_equal(twin, halfedge_twins(f, n)) and (twin < 0).any()
    assert np.array_equal(sorted_keys, np.sort(pair_keys(a, b, n)))
    rng = np.random.default_rng(0)
    c, d = rng.integers(0, n, 5000), rng.integers(0, n, 5000)
    c[:500], d[:500] = b[:500], a[:500]  # existing edges, both directions
    c[500:1000], d[500:1000] = a[500:1000], b[500:1000]
    undirected = pair_keys(np.minimum(a, b), np.maximum(a, b), n)
    expected = np.isin(pair_keys(np.minimum(c, d), np.maximum(c, d), n), undirected)
    got = _has_key(sorted_keys, pair_keys(c, d, n)) | _has_key(sorted_keys, pair_keys(d, c, n))
    assert np.array_equal(got, expected) and expected[:1000].all() and not expected.all()


def test_connect_cells_matches_row_unique():
    """The (label, piece) pairs as int64 keys give the pieces np.unique(axis=0) gave: the thin
    plate's Euclidean cells are cut the same way as labelled with the row-wise pairs."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    from remeshbench.methods._surface_dual import Domain

    v, f = procedural.cad_box(1000, size=(2.0, 1.0, 0.02))
    dom = Domain(v.astype(np.float64), f.astype(np.int64), 300, seed=1)
    sites, _ = dom.project(dom.initial_sites())
    _, lab = cKDTree(sites).query(dom.rv)
    lab = np.asarray(lab, np.int64)
    a, b = dom.edges[:, 0], dom.edges[:, 1]
    same = lab[a] == lab[b]
    g = coo_matrix((np.ones(int(same.sum())), (a[same], b[same])), shape=(len(lab),) * 2)
    n_comp, comp = connected_components(g, directed=False)
    rows, size = np.unique(np.stack([lab, comp], 1), axis=0, return_counts=True)
    keys, size2 = np.unique(lab * np.int64(n_comp) + comp, return_counts=True)
    assert np.array_equal(rows, np.stack([keys // n_comp, keys % n_comp], 1))
    assert np.array_equal(size, size2) and len(rows) > len(np.unique(lab))
    # and the clean-up built on them gives cells of one piece each
    out = dom.label(sites, mode="connected")
    same = out[a] == out[b]
    g = coo_matrix((np.ones(int(same.sum())), (a[same], b[same])), shape=(len(out),) * 2)
    _, comp = connected_components(g, directed=False)
    assert len(np.unique(np.stack([out, comp], 1), axis=0)) == len(np.unique(out))


def test_random_points_probabilities_are_cached_unchanged():
    from remeshbench.methods._surface_dual import Domain

    v, f = procedural.make("open_patch", 1000)
    dom, again = (Domain(v, f, 200, seed=3) for _ in range(2))
    first = dom.random_points(50)
    p = again.area_weights * again.number_density
    p[again.boundary_vertices] = 0.0
    expected = again.rv[np.sort(again.rng.choice(len(again.rv), size=50, replace=False,
                                                 p=p / p.sum()))]
    assert np.array_equal(first, expected)
    assert np.array_equal(dom.random_points(50), again.random_points(50))  # the cache, reused
    assert not dom._pick_p.flags.writeable
