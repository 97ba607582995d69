"""The C++ curvature smoothed field (remeshbench._core): Eq. 1 on shapes with known answers, the
Jacobi smoothing against a direct numpy computation, the histogram classes of Eqs. 5-6, fixed
vertices, convergence, determinism, typed errors, and the authors-code reference dumps."""

from pathlib import Path

import numpy as np
import pytest

from remeshbench import _core
from remeshbench.errors import InvalidInputError

SHARED = Path(__file__).resolve().parents[1].parent / "shared"


# ---------------------------------------------------------------------------------------------
# meshes
def cube_with_face_centres():
    """Unit cube, each square split into 4 triangles around its centre, outward oriented."""
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    verts, faces = list(corners), []
    for axis in range(3):
        for side in (0, 1):
            quad = [i for i, c in enumerate(corners) if c[axis] == side]
            centre = corners[quad].mean(0)
            ci = len(verts)
            verts.append(centre)
            # order the quad's corners by angle around the centre
            u, w = [a for a in range(3) if a != axis]
            ang = [np.arctan2(corners[i][w] - centre[w], corners[i][u] - centre[u]) for i in quad]
            quad = [quad[j] for j in np.argsort(ang)]
            for j in range(4):
                a, b = quad[j], quad[(j + 1) % 4]
                n = np.cross(corners[a] - centre, corners[b] - centre)
                outward = np.zeros(3)
                outward[axis] = 1 if side else -1
                faces.append([ci, a, b] if n @ outward > 0 else [ci, b, a])
    return np.array(verts), np.array(faces, dtype=np.int32)


def grid(n=12, z=None):
    """(n x n) vertex grid on [0,1]^2 (z = 0 unless given as a function), 2(n-1)^2 faces."""
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(n * n) if z is None else z(x, y).ravel()], 1)
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    return V, F


def bumpy_sphere(subdivisions=3, seed=0, radius=1.0):
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    V = np.array(m.vertices)
    rng = np.random.default_rng(seed)
    V *= 1 + 0.05 * np.sin(3 * V[:, [0]]) * np.cos(2 * V[:, [1]]) + 0.01 * rng.standard_normal((len(V), 1))
    return V, np.array(m.faces, dtype=np.int32)


def load_obj(path):
    """Tiny OBJ reader that keeps the file's vertex order (v and f lines only)."""
    V, F = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                V.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                F.append([int(t.split("/")[0]) - 1 for t in line.split()[1:4]])
    return np.array(V), np.array(F, dtype=np.int32)


def csr_path(weights):
    """CSR of a path graph 0-1-...-n with edge weights (n,) (symmetric)."""
    n = len(weights) + 1
    rows = [[] for _ in range(n)]
    for i, w in enumerate(weights):
        rows[i].append((i + 1, w))
        rows[i + 1].append((i, w))
    indptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
    indices = np.array([j for r in rows for j, _ in sorted(r)], dtype=np.int32)
    wts = np.array([w for r in rows for _, w in sorted(r)], dtype=float)
    return indptr, indices, wts


def numpy_jacobi(values, indptr, indices, weights, fixed, mu, tol, max_iter):
    s = values.astype(float).copy()
    trace = []
    n = len(s)
    for _ in range(max_iter):
        ds = np.zeros(n)
        for i in range(n):
            if fixed[i]:
                continue
            sl = slice(indptr[i], indptr[i + 1])
            w = weights[sl]
            if w.sum() > 0:
                ds[i] = (w * s[indices[sl]]).sum() / w.sum() - s[i]
        s = s + (1 - mu) * ds
        trace.append(np.abs(ds[~fixed]).mean())
        if trace[-1] < tol:
            break
    return s, np.array(trace)


# ---------------------------------------------------------------------------------------------
# Eq. 1
def test_eq1_cube_corner_paper_and_authors():
    V, F = cube_with_face_centres()
    # corner normal ~ (1,1,1)/sqrt3 by symmetry; neighbours: 3 corners, normal ~ (1,1,-1)/sqrt3
    # (cos = 1/3) and 3 face centres, normal = axis (cos = 1/sqrt3).
    corner_corner, corner_centre = np.arccos(1 / 3), np.arccos(1 / np.sqrt(3))
    s = _core.curvature_eq1(V, F, "paper", 1)
    np.testing.assert_allclose(s[:8], corner_corner, atol=1e-12)  # max over the 1-ring
    np.testing.assert_allclose(s[8:], corner_centre, atol=1e-12)  # centres see only corners
    # authors: mean per incident face; each triangle at a corner holds one corner, one centre.
    # The unnormalised corner normal has length 1/sqrt3, so the dots shrink accordingly.
    n_corner = np.ones(3) / 3  # mean of the three unit axis normals (equal areas)
    n_adjacent = np.array([1, 1, -1]) / 3
    expected = (np.arccos(n_corner @ n_adjacent) + np.arccos(n_corner @ np.array([1, 0, 0]))) / 2
    a = _core.curvature_eq1(V, F, "authors-code", 1)
    np.testing.assert_allclose(a[:8], expected, atol=1e-6)  # float-rounded coordinates


def test_vertex_normals_area_weighted():
    V, F = cube_with_face_centres()
    n = _core.vertex_normals(V, F, True)
    np.testing.assert_allclose(n[7], np.ones(3) / np.sqrt(3), atol=1e-12)  # corner (1,1,1)
    m = _core.vertex_normals(V, F, False)
    np.testing.assert_allclose(m[7], np.ones(3) / 3, atol=1e-12)


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_flat_plane_has_zero_curvature_and_one_class(variant):
    V, F = grid(10)
    assert np.all(_core.curvature_eq1(V, F, variant, 0) == 0)
    r = _core.csf_field(V, F, variant=variant)
    assert np.all(r["raw"] == 0) and np.all(r["smoothed"] == 0)
    if variant == "paper":  # no value below or above the base: everything in the middle class
        assert list(r["class_counts"]) == [0, 0, len(V), 0, 0]
        np.testing.assert_allclose(r["target_length"], r["mean_edge"])



@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_classes_are_relative_so_a_sphere_gets_every_factor(variant):
    """The classes of Eqs. 5-6 are ranks, not curvature levels: on a sphere, where Eq. 1 varies by
    ~2 % (the icosphere's own irregularity), the field still spans the whole factor range (1.8 to
    0.6, a 3x spread of target lengths). This is the paper's rule, not a bug of ours
    (docs/csf-field.md, "Constant curvature"); an absolute rule would make this test fail."""
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=4)
    V, F = np.asarray(m.vertices), np.asarray(m.faces, dtype=np.int32)
    r = _core.csf_field(V, F, variant=variant)
    raw = np.asarray(r["raw"])
    assert raw.std() / raw.mean() < 0.03
    assert np.asarray(r["class_counts"]).min() > 0.1 * len(V)  # every class well populated
    tl = np.asarray(r["target_length"])
    assert np.isclose(tl.max() / tl.min(), 1.8 / 0.6)


# ---------------------------------------------------------------------------------------------
# Eqs. 2-4 on a generic graph
def test_smoothing_on_path_graph_matches_numpy():
    rng = np.random.default_rng(3)
    n = 30
    weights = rng.uniform(0.1, 2.0, n - 1)
    indptr, indices, wts = csr_path(weights)
    values = rng.uniform(0, 1, n)
    fixed = np.zeros(n, bool)
    fixed[[0, 17]] = True
    got, trace = _core.smooth_graph(values, indptr, indices, wts, fixed, 0.3, 1e-3, 50)
    want, want_trace = numpy_jacobi(values, indptr, indices, wts, fixed, 0.3, 1e-3, 50)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
    np.testing.assert_allclose(trace, want_trace, rtol=0, atol=1e-13)
    assert got[0] == values[0] and got[17] == values[17]  # fixed: untouched, bit for bit
    # uint8 masks are accepted too and give the same answer
    got8, _ = _core.smooth_graph(values, indptr, indices, wts, fixed.astype(np.uint8), 0.3, 1e-3, 50)
    assert np.array_equal(got8, got)


def test_smoothing_without_fixed_vertices_goes_flat():
    indptr, indices, wts = csr_path(np.ones(9))
    values = np.arange(10.0)
    got, trace = _core.smooth_graph(values, indptr, indices, wts, np.zeros(10, bool), 0.5, 1e-10, 5000)
    np.testing.assert_allclose(got, values.mean(), atol=1e-6)  # path Laplacian preserves the mean
    assert trace[-1] < 1e-10 and len(trace) < 5000


@pytest.mark.parametrize(
    "bad",
    [
        dict(indptr=np.array([0, 1, 5], np.int64)),  # indptr[-1] != len(indices)
        dict(indices=np.array([1, 7], np.int32)),  # out of range
        dict(weights=np.array([1.0, -1.0])),  # negative weight
        dict(values=np.zeros(5)),  # wrong number of values
        dict(mu=1.0),
        dict(max_iter=0),
    ],
)
def test_smooth_graph_rejects_bad_input(bad):
    args = dict(values=np.zeros(2), indptr=np.array([0, 1, 2], np.int64),
                indices=np.array([1, 0], np.int32), weights=np.array([1.0, 1.0]),
                fixed=np.zeros(2, bool), mu=0.5, tol=1e-3, max_iter=10)
    args.update(bad)
    with pytest.raises(InvalidInputError):
        _core.smooth_graph(**args)


# ---------------------------------------------------------------------------------------------
# Eqs. 5-6
def test_paper_classes_are_the_stated_quantiles():
    rng = np.random.default_rng(5)
    values = rng.gamma(3.0, 0.1, 10007)
    r = _core.classify(values, 5, [1.8, 1.4, 1.0, 0.8, 0.6], 40, "paper")
    counts, edges = np.histogram(values, bins=40, range=(values.min(), values.max()))
    best = np.flatnonzero(counts == counts.max())
    b = best[(len(best) - 1) // 2]
    assert r["base_bin"] == b
    assert np.isclose(r["base_value"], 0.5 * (edges[b] + edges[b + 1]), rtol=0, atol=1e-12)
    assert np.array_equal(r["histogram"], counts)
    tl = int((values < r["base_value"]).sum())
    tr = int((values > r["base_value"]).sum())
    n = len(values)
    left = [2 * tl // 5, 4 * tl // 5 - 2 * tl // 5]
    right = [4 * tr // 5 - 2 * tr // 5, 2 * tr // 5]
    expected = left + [n - sum(left) - sum(right)] + right
    assert list(r["class_counts"]) == expected
    # classes grow with the value; factors follow the classes; thresholds start the classes
    order = np.argsort(values, kind="stable")
    assert np.all(np.diff(r["vertex_class"][order]) >= 0)
    np.testing.assert_array_equal(r["factors"], np.array([1.8, 1.4, 1.0, 0.8, 0.6])[r["vertex_class"]])
    for c, t in enumerate(r["thresholds"]):
        assert values[r["vertex_class"] == c + 1].min() == t


def test_histogram_tie_takes_the_middle_bin():
    # bins of width 1 on [0, 6]: counts 3,1,3,1,3,1 -> ties at bins 0, 2, 4 -> middle is 2
    values = np.array([0.0, 0.2, 0.3, 1.5, 2.1, 2.2, 2.3, 3.5, 4.1, 4.2, 4.3, 6.0])
    r = _core.classify(values, 3, [1.5, 1.0, 0.5], 6, "paper")
    assert r["base_bin"] == 2 and np.isclose(r["base_value"], 2.5)
    assert list(r["histogram"]) == [3, 1, 3, 1, 3, 1]  # closed bins: the max sits in the last


def test_authors_classes_use_integer_rank_arithmetic():
    rng = np.random.default_rng(6)
    values = rng.uniform(0, 1, 997) ** 2
    r = _core.classify(values, 5, [1.8, 1.4, 1.0, 0.8, 0.6], 40, "authors-code")
    s = np.sort(values)
    idx = int(np.searchsorted(s, r["base_value"]))
    n = len(values)
    assert r["base_rank"] == idx
    ranks = [idx // 5 * 2, idx // 5 * 4, idx + (n - idx) // 5, idx + (n - idx) // 5 * 3]
    np.testing.assert_array_equal(r["thresholds"], s[ranks])
    np.testing.assert_array_equal(r["vertex_class"], np.searchsorted(s[ranks], values, side="right"))


# ---------------------------------------------------------------------------------------------
# The whole field
def one_ring(F, v):
    return set(F[(F == v).any(1)].ravel())


def test_paper_field_fixes_vmax_and_vmin_per_component():
    V1, F1 = bumpy_sphere(2, seed=1)
    V2, F2 = bumpy_sphere(2, seed=2)
    V = np.concatenate([V1, V2 + [5, 0, 0]])
    F = np.concatenate([F1, F2 + len(V1)]).astype(np.int32)
    r = _core.csf_field(V, F, tol=1e-4, max_iter=30)
    fixed = list(r["fixed_vertices"])
    assert len(fixed) == 4
    raw = r["raw"]
    for (vmax, vmin), (lo, hi) in zip([fixed[:2], fixed[2:]], [(0, len(V1)), (len(V1), len(V))]):
        comp = np.arange(lo, hi)
        assert vmax == comp[np.argmax(raw[comp])]
        outside = np.array([v for v in comp if v not in one_ring(F, vmax)])
        assert vmin == outside[np.argmin(raw[outside])]
    assert np.array_equal(r["smoothed"][fixed], raw[fixed])
    free = np.setdiff1d(np.arange(len(V)), fixed)
    assert not np.array_equal(r["smoothed"][free], raw[free])


def test_trace_decreases_and_converged_flag():
    V, F = bumpy_sphere(3)
    r = _core.csf_field(V, F, tol=0.005, max_iter=100)
    t = r["trace"]
    assert len(t) == r["iterations"] and t[-1] < t[0]
    assert r["converged"] == (t[-1] < 0.005) and r["converged"]
    assert np.all(t[:-1] >= 0.005)  # it stopped at the first iteration under tol
    short = _core.csf_field(V, F, tol=1e-12, max_iter=3)
    assert short["iterations"] == 3 and not short["converged"]
    # smoothing reduces the spread of the field
    assert r["smoothed"].std() < r["raw"].std()


def test_target_lengths_are_factor_times_mean_edge():
    V, F = bumpy_sphere(3)
    r = _core.csf_field(V, F)
    e = np.unique(np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), 1), axis=0)
    l = np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1).mean()
    assert np.isclose(r["mean_edge"], l, rtol=1e-12)
    np.testing.assert_allclose(r["target_length"], r["factors"] * l, rtol=1e-12)
    assert r["class_counts"].sum() == len(V) and len(r["thresholds"]) == 4


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_bit_identical_for_any_thread_count(variant):
    V, F = bumpy_sphere(5)  # 10k vertices: the parallel loops really split
    a = _core.csf_field(V, F, variant=variant, threads=1)
    b = _core.csf_field(V, F, variant=variant, threads=2)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize(
    "kwargs",
    [dict(k=4, factors=[1, 1, 1, 1]), dict(factors=[1.0, 1.0]), dict(mu=0.0), dict(mu=1.0),
     dict(tol=0.0), dict(max_iter=0), dict(variant="Paper"), dict(bins=0),
     dict(factors=[1.8, 1.4, 1.0, 0.8, -0.6])],
)
def test_bad_parameters_raise_invalid_input(kwargs):
    V, F = bumpy_sphere(1)
    with pytest.raises(InvalidInputError):
        _core.csf_field(V, F, **kwargs)


def test_bad_mesh_raises_invalid_input():
    V, F = bumpy_sphere(1)
    with pytest.raises(InvalidInputError, match="face 3"):
        bad = F.copy()
        bad[3, 1] = len(V)
        _core.csf_field(V, bad)
    with pytest.raises(InvalidInputError, match="vertex 2"):
        W = V.copy()
        W[2, 0] = np.nan
        _core.csf_field(W, F)
    with pytest.raises(InvalidInputError):
        _core.csf_field(V, np.zeros((0, 3), np.int32))
    with pytest.raises(InvalidInputError):
        _core.curvature_eq1(V, F, "max", 1)


# ---------------------------------------------------------------------------------------------
# The authors' own dumps on hand.obj
def test_authors_code_reproduces_reference_dumps():
    ref = SHARED / "data" / "authors-code"
    if not (ref / "hand_sizing.txt").exists():
        pytest.skip("shared reference data not available")
    V, F = load_obj(SHARED / "data" / "hand.obj")
    r = _core.csf_field(V, F, variant="authors-code")
    # the spec allows ~1e-5 (that code computes in single precision); ours rounds the coordinates
    # to float the same way and matches far closer: measured max 2.2e-11 / 5.8e-12 / 1.6e-12
    # (benchmarks/bench_authors_code.py), so 1e-9 leaves room for the dumps' printed digits only
    np.testing.assert_allclose(r["raw"], np.loadtxt(ref / "hand_rawN.txt"), rtol=0, atol=1e-9)
    np.testing.assert_allclose(r["intermediate"], np.loadtxt(ref / "hand_HN.txt"), rtol=0, atol=1e-9)
    np.testing.assert_allclose(r["smoothed"], np.loadtxt(ref / "hand_curv.txt"), rtol=0, atol=1e-9)

    from remeshbench.methods.authors_dumps import read_sizing_dump

    header, bins, sizes = read_sizing_dump(ref / "hand_sizing.txt")
    assert len(sizes) == header["N"] == len(V)
    assert np.isclose(r["mean_edge"], header["L_ave"], rtol=0, atol=1e-15)
    assert np.isclose(r["smoothed"].min(), header["min"], atol=1e-9)
    assert np.isclose(r["smoothed"].max(), header["max"], atol=1e-9)
    assert r["base_bin"] == header["hisMax"]
    assert np.isclose(r["base_value"], header["c_base"], atol=1e-9)
    assert r["base_rank"] == header["indexC_Base"]
    np.testing.assert_allclose(r["thresholds"], header["li"], rtol=0, atol=1e-9)
    assert np.array_equal(r["histogram"], bins)
    np.testing.assert_allclose(r["target_length"], sizes, rtol=0, atol=1e-9)
    factors = np.array([1.8, 1.4, 1.0, 0.8, 0.6])
    want_class = np.argmin(np.abs(sizes[:, None] / header["L_ave"] - factors[None]), axis=1)
    assert np.array_equal(r["vertex_class"], want_class)  # every vertex in the same class


def test_eq3_weights_on_a_right_triangle_grid():
    # every triangle is right isosceles: an interior axis edge sees two 45-degree angles
    # (cot = 1 each -> w = 1), a boundary axis edge one (w = 1/2), a diagonal two right angles
    # (cot = 0 -> not positive -> eta).
    V, F = grid(5)
    indptr, indices, w = _core.cotan_graph(V, F, 1e-4, 1)
    rows = np.repeat(np.arange(len(V)), np.diff(indptr))
    d = V[indices] - V[rows]
    diagonal = (np.abs(d[:, 0]) > 1e-12) & (np.abs(d[:, 1]) > 1e-12)
    on_boundary_line = np.array([
        (np.isclose(V[i, 0], V[j, 0]) and V[i, 0] in (0.0, 1.0)) or
        (np.isclose(V[i, 1], V[j, 1]) and V[i, 1] in (0.0, 1.0))
        for i, j in zip(rows, indices)])
    assert np.all(w[diagonal] == 1e-4)
    np.testing.assert_allclose(w[~diagonal & on_boundary_line], 0.5, atol=1e-12)
    np.testing.assert_allclose(w[~diagonal & ~on_boundary_line], 1.0, atol=1e-12)
    assert np.array_equal(np.diff(indptr) > 0, np.ones(len(V), bool))


def _cotan_reference(V, F, eta):
    """Eq. 3's weights from the face list: (cot a + cot b) / 2 per edge, eta where not positive."""
    from collections import defaultdict
    w = defaultdict(float)
    for tri in F:
        for c in range(3):
            i, j, k = tri[c], tri[(c + 1) % 3], tri[(c + 2) % 3]
            u, v = V[j] - V[i], V[k] - V[i]
            cot = np.dot(u, v) / np.linalg.norm(np.cross(u, v))
            for a, b in ((j, k), (k, j)):
                w[a, b] += 0.5 * cot
    return {key: (x if x > 0 else eta) for key, x in w.items()}


def test_cotan_graph_rows_of_a_dense_fan():
    # A fan of 600 spokes (a CAD cap's centre): its row has 1200 entries before the merge, far
    # beyond the short rows the insertion sort is for. Every row must still come out sorted,
    # merged and equal to the reference.
    m = 600
    a = 2 * np.pi * np.arange(m) / m
    V = np.vstack([[0.0, 0.0, 0.0], np.c_[np.cos(a), np.sin(a), 0.1 * np.sin(3 * a)]])
    F = np.array([[0, 1 + i, 1 + (i + 1) % m] for i in range(m)], np.int32)
    eta = 1e-4
    indptr, indices, w = _core.cotan_graph(V, F, eta, 2)
    ref = _cotan_reference(V, F, eta)
    assert indptr[-1] == len(ref)
    for i in range(len(V)):
        row = indices[indptr[i]:indptr[i + 1]]
        assert np.all(np.diff(row) > 0) and i not in row, i
        got = w[indptr[i]:indptr[i + 1]]
        np.testing.assert_allclose(got, [ref[i, j] for j in row], rtol=1e-10, atol=0)
    assert indptr[1] - indptr[0] == m  # the centre's row: every spoke once


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("k", [3, 5, 7])
def test_classes_equal_a_full_sort_with_ties(variant, k):
    """The classes and thresholds from the boundary ranks alone (the core selects them) equal a
    full (value, index) sort's: values with many exact ties across the class boundaries, so the
    vertex-index order inside a tie decides classes."""
    rng = np.random.default_rng(11 + k)
    values = np.round(rng.gamma(2.0, 1.0, 5003), 1)  # ~100 distinct values
    factors = list(np.linspace(2.0, 0.5, k))
    r = _core.classify(values, k, factors, 40, variant)
    n = len(values)
    order = np.lexsort((np.arange(n), values))  # by value, ties by index
    s = values[order]
    idx = int(np.searchsorted(s, r["base_value"]))
    h = (k - 1) // 2
    if variant == "paper":
        tl, tr = idx, n - int(np.searchsorted(s, r["base_value"], side="right"))
        ranks = [g * 2 * tl // k for g in range(1, h + 1)] + [n - g * 2 * tr // k for g in range(h, 0, -1)]
        rank_of = np.empty(n, int)
        rank_of[order] = np.arange(n)
        expected = np.searchsorted(ranks, rank_of, side="right")
    else:
        ranks = [idx // k * 2 * g for g in range(1, h + 1)] + [idx + (n - idx) // k * (2 * g - 1) for g in range(1, h + 1)]
        expected = np.searchsorted(s[np.minimum(ranks, n - 1)], values, side="right")
    assert r["base_rank"] == idx
    np.testing.assert_array_equal(r["thresholds"], s[np.minimum(ranks, n - 1)])
    np.testing.assert_array_equal(r["vertex_class"], expected)
    np.testing.assert_array_equal(r["class_counts"], np.bincount(expected, minlength=k))


def test_classes_invariants_on_random_inputs():
    from hypothesis import given, settings, strategies as st

    @settings(max_examples=60, deadline=None)
    @given(st.lists(st.floats(0, 10, allow_nan=False), min_size=1, max_size=300),
           st.sampled_from([1, 3, 5, 7]), st.integers(1, 50), st.sampled_from(["paper", "authors-code"]))
    def check(values, k, bins, variant):
        values = np.array(values)
        factors = list(np.linspace(2.0, 0.5, k))
        r = _core.classify(values, k, factors, bins, variant)
        assert r["class_counts"].sum() == len(values) == r["histogram"].sum()
        assert len(r["thresholds"]) == k - 1 and np.all(np.diff(r["thresholds"]) >= 0)
        cls = r["vertex_class"]
        assert cls.min() >= 0 and cls.max() < k
        order = np.lexsort((np.arange(len(values)), values))
        assert np.all(np.diff(cls[order]) >= 0)  # larger value, never a lower class
        assert np.array_equal(np.bincount(cls, minlength=k), r["class_counts"])
        if variant == "paper":
            tl = int((values < r["base_value"]).sum())
            tr = int((values > r["base_value"]).sum())
            h = (k - 1) // 2
            left = np.diff([0] + [g * 2 * tl // k for g in range(1, h + 1)])
            right = np.diff([g * 2 * tr // k for g in range(h, 0, -1)] + [0]) * -1
            assert list(r["class_counts"][:h]) == list(left)
            assert list(r["class_counts"][k - h:]) == list(right)

    check()


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_degenerate_pieces_give_finite_fields(variant):
    # cleaning normally removes these; the core must still not crash or produce NaN
    V, F = bumpy_sphere(1)
    n = len(V)
    V = np.vstack([V, [[5, 5, 5]], [[0, 0, 0], [1, 0, 0], [2, 0, 0]]])  # unreferenced + collinear
    F = np.vstack([F, [[0, 1, 1]], F[:1], [[n + 1, n + 2, n + 3]]]).astype(np.int32)
    r = _core.csf_field(V, F, variant=variant)
    for key in ("raw", "smoothed", "target_length"):
        assert np.all(np.isfinite(r[key])), key
    assert r["class_counts"].sum() == len(V)
    if variant == "paper":
        assert n in r["fixed_vertices"]  # the unreferenced vertex is a component of its own
    assert np.all(np.isfinite(_core.dunyach_sizing(V, F, 0, 0, 0, 1, 0)))
