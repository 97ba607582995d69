"""Distances: known answers, and the float32 Embree path cross-checked against float64 trimesh."""

import numpy as np
import pytest
import trimesh

from remeshbench.metrics import evaluate
from remeshbench.metrics.distance import Surface, closest_on_triangles, distances, sample_surface


def _sphere(subdivisions=4, radius=1.0):
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_closest_on_triangles_matches_trimesh_float64():
    rng = np.random.default_rng(1)
    tri = rng.normal(size=(3000, 3, 3))
    p = rng.normal(size=(3000, 3)) * 2
    ours, bary = closest_on_triangles(p, tri[:, 0], tri[:, 1], tri[:, 2])
    ref = trimesh.triangles.closest_point(tri, p)
    assert np.abs(ours - ref).max() < 1e-10
    assert np.allclose(bary.sum(axis=1), 1) and bary.min() >= -1e-12


def test_degenerate_triangle_falls_back_to_a_vertex():
    a = np.array([[0.0, 0, 0]]); b = np.array([[0.0, 0, 0]]); c = np.array([[0.0, 0, 0]])
    closest, bary = closest_on_triangles(np.array([[1.0, 2, 3]]), a, b, c)
    assert np.all(np.isfinite(closest)) and np.allclose(closest, 0) and bary.sum() == 1


def test_surface_distance_matches_trimesh_proximity():
    v, f = _sphere(3)
    rng = np.random.default_rng(2)
    q = rng.normal(size=(500, 3)) * rng.uniform(0.2, 2.0, size=(500, 1))
    d, face, bary = Surface(v, f).closest(q)
    _, d_ref, _ = trimesh.proximity.closest_point(trimesh.Trimesh(v, f, process=False), q)
    assert np.abs(d - d_ref).max() < 1e-5
    # barycentric coordinates of the found triangle reproduce a point at that distance
    p = np.einsum("ij,ijk->ik", bary, v[f[face]])
    assert np.allclose(np.linalg.norm(q - p, axis=1), d)


def test_identical_meshes_give_zero():
    v, f = _sphere(3)
    row = distances(Surface(v, f), Surface(v, f), samples=20000)
    for key in ("Hd", "Md", "Hd_vertex", "Md_vertex", "Md_sym", "RMS_sym"):
        assert row[key] < 1e-9, key


def test_scaled_sphere_gives_epsilon_times_radius():
    r, eps = 2.0, 0.01
    v, f = _sphere(4, r)
    row = distances(Surface(v, f), Surface(v * (1 + eps), f), samples=20000)
    # Hd includes the vertices, each exactly eps * r above its original: measured rel 1e-14
    assert row["Hd_abs"] == pytest.approx(eps * r, rel=1e-9)
    assert row["Hd_vertex_abs"] == pytest.approx(eps * r, rel=1e-9)  # vertex above vertex
    # face interiors of the scaled sphere sit slightly closer than eps * r: measured rel 9.7e-4
    assert row["Md_abs"] == pytest.approx(eps * r, rel=2e-3)
    diag = np.linalg.norm(v.max(0) - v.min(0))
    assert row["Hd"] == pytest.approx(row["Hd_abs"] / diag)


def test_translated_cube():
    box = trimesh.creation.box()
    v, f = np.asarray(box.vertices), np.asarray(box.faces)
    t = 0.05
    row = distances(Surface(v, f), Surface(v + [t, 0, 0], f), samples=20000)
    assert row["Hd_abs"] == pytest.approx(t, rel=1e-6)
    assert 0 < row["Md_abs"] < t
    assert row["RMS_sym_abs"] >= row["Md_sym_abs"]


def test_vertex_only_distance_misses_what_sampling_sees():
    # Same four vertices, other diagonal: a valley remeshed as a ridge. Every vertex lies on both
    # surfaces, so the paper's vertex-only Hd is 0, but the surfaces are 1 apart at the middle.
    v = np.array([[0.0, 0, 0], [1, 0, 1], [1, 1, 0], [0, 1, 1]])
    valley = np.array([[0, 1, 2], [0, 2, 3]])
    ridge = np.array([[0, 1, 3], [1, 2, 3]])
    row = distances(Surface(v, valley), Surface(v, ridge), samples=20000)
    assert row["Hd_vertex_abs"] < 1e-12 and row["Md_vertex_abs"] < 1e-12
    assert row["Hd_abs"] > 0.5 and row["Md_abs"] > 0.1


def test_coarse_mesh_with_vertices_on_a_fine_sphere():
    fine, coarse = _sphere(5), _sphere(1)  # icosphere subdivision keeps the coarse vertices
    row = distances(Surface(*fine), Surface(*coarse), samples=50000)
    assert row["Md_vertex_abs"] < 1e-6  # Eq. 8: remeshed vertices lie on the original
    assert row["Md_abs"] > 100 * max(row["Md_vertex_abs"], 1e-9)
    assert row["Hd_r2o_abs"] > 0.02


def test_samples_are_area_uniform_and_seeded():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [3, 0, 0], [3, 1, 0]])
    f = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]])  # unit square + 2x1 rectangle
    pts = sample_surface(v, f, 30000, np.random.default_rng(0))
    assert np.mean(pts[:, 0] > 1) == pytest.approx(2 / 3, abs=0.01)
    again = sample_surface(v, f, 30000, np.random.default_rng(0))
    assert np.array_equal(pts, again)


def test_sampled_values_are_stable_to_three_digits():
    v, f = _sphere(5)
    w = v * (1 + 0.002 * np.sin(7 * v[:, :1]))  # a wavy remesh
    a = distances(Surface(v, f), Surface(w, f), seed=0)
    b = distances(Surface(v, f), Surface(w, f), seed=1)
    # measured over seed pairs (0,1), (2,3), (4,5): Md differs by <= 4.7e-4 relative; Hd by 0
    # (its refinement grid finds the same maximum whatever the seed)
    assert a["Md"] == pytest.approx(b["Md"], rel=2e-3)
    assert a["Hd"] == pytest.approx(b["Hd"], rel=1e-6)


def test_evaluate_headline_is_sampled():
    v = np.array([[0.0, 0, 0], [1, 0, 1], [1, 1, 0], [0, 1, 1]])
    row = evaluate((v, [[0, 1, 2], [0, 2, 3]]), (v, [[0, 1, 3], [1, 2, 3]]), samples=5000)
    assert row["Hd"] > 0.1 and row["Hd_vertex"] == 0


def test_sampled_distances_agree_with_meshlab_metro():
    pymeshlab = pytest.importorskip("pymeshlab")
    v, f = _sphere(4)
    cv, cf = _sphere(2)
    cv = cv * (1 + 0.01 * np.sin(5 * cv[:, :1]))  # a coarse, wavy remesh
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    ms.add_mesh(pymeshlab.Mesh(cv, cf))
    r2o = ms.get_hausdorff_distance(sampledmesh=1, targetmesh=0, samplevert=False,
                                    sampleface=True, samplenum=50000)
    o2r = ms.get_hausdorff_distance(sampledmesh=0, targetmesh=1, samplevert=True,
                                    sampleface=True, samplenum=50000)
    ours = distances(Surface(v, f), Surface(cv, cf), samples=50000)
    assert ours["Md_abs"] == pytest.approx(r2o["mean"], rel=0.01)
    assert ours["Hd_abs"] == pytest.approx(max(r2o["max"], o2r["max"]), rel=2e-3)


def test_kept_original_samples_give_the_rows_of_a_fresh_original():
    # the original keeps its samples per (count, seed) across evaluations: a row must equal the
    # one of a freshly built original, whatever seeds and remeshes came before
    v, f = _sphere(3)
    wavy = v * (1 + 0.01 * np.sin(5 * v[:, :1]))
    kept = Surface(v, f)
    for seed, remesh in ((0, wavy), (1, wavy), (0, v * 1.01), (2, wavy), (0, wavy)):
        fresh = distances(Surface(v, f), Surface(remesh, f), samples=3000, seed=seed)
        assert distances(kept, Surface(remesh, f), samples=3000, seed=seed) == fresh
    assert distances(kept, Surface(wavy, f), samples=2000, seed=0) \
        == distances(Surface(v, f), Surface(wavy, f), samples=2000, seed=0)


def test_closest_on_triangles_regions_in_order():
    # a point in each Voronoi region of the triangle (0,0,0), (1,0,0), (0,1,0); the weights of a
    # vertex region are exact unit vectors, of an edge region exact zeros off the edge
    a, b, c = np.zeros(3), np.array([1.0, 0, 0]), np.array([0.0, 1, 0])
    p = np.array([[-1.0, -1, 1], [2, -0.5, 0], [-0.5, 2, 0], [0.25, -1, 0], [-1, 0.5, 0],
                  [1, 1, 0.5], [0.25, 0.25, 3]])
    k = len(p)
    closest, w = closest_on_triangles(p, *(np.tile(x, (k, 1)) for x in (a, b, c)))
    assert np.array_equal(w[:3], np.eye(3))
    assert np.array_equal(w[3], [0.75, 0.25, 0]) and np.array_equal(w[4], [0.5, 0, 0.5])
    assert np.array_equal(w[5], [0, 0.5, 0.5]) and np.array_equal(w[6], [0.5, 0.25, 0.25])
    assert np.array_equal(closest[6], [0.25, 0.25, 0])
