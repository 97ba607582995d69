"""Curvature sensitivity: Eq. 1 on known shapes, and adaptive vs uniform meshes of a bent sheet."""

import numpy as np
import pytest
import trimesh

from remeshbench.metrics import evaluate
from remeshbench.metrics.curvature import face_curvature, sensitivity, vertex_curvature

R, A, L = 0.5, 0.5, 2.0  # fillet radius, half arc length, half sheet length (arc length units)


def _bend(u):
    """A sheet bent around a fillet: flat for |u| > A, a circular arc of radius R for |u| <= A.
    u is arc length, so a uniform (u, w) grid has triangles of (almost) equal area."""
    t = np.clip(u, -A, A)
    x = R * np.sin(t / R)
    z = R * (1 - np.cos(t / R))
    extra = u - t  # straight continuation along the arc's end tangent
    return np.stack([x + extra * np.cos(t / R), z + extra * np.sin(t / R)], axis=1)


def _sheet(u_nodes, nw, jitter=0.0, seed=0):
    rng = np.random.default_rng(seed)
    w_nodes = np.linspace(0, 1, nw)
    uu, ww = np.meshgrid(u_nodes, w_nodes, indexing="ij")
    if jitter:
        du = np.gradient(u_nodes)[:, None] * np.ones_like(uu)
        inner = np.zeros_like(uu, bool)
        inner[1:-1, 1:-1] = True
        uu = uu + inner * rng.uniform(-jitter, jitter, uu.shape) * du
        ww = ww + inner * rng.uniform(-jitter, jitter, uu.shape) / (nw - 1)
    xz = _bend(uu.ravel())
    v = np.stack([xz[:, 0], ww.ravel(), xz[:, 1]], axis=1)
    nu = len(u_nodes)
    i, j = np.meshgrid(np.arange(nu - 1), np.arange(nw - 1), indexing="ij")
    a = (i * nw + j).ravel()
    f = np.concatenate([np.stack([a, a + nw, a + 1], 1), np.stack([a + 1, a + nw, a + nw + 1], 1)])
    return v, f


def test_eq1_is_zero_on_a_plane_and_matches_neighbour_angles_on_a_sphere():
    v, f = _sheet(np.linspace(1.0, 2.0, 20), 10)  # only the flat part
    assert np.abs(vertex_curvature(v, f)).max() < 1e-7
    m = trimesh.creation.icosphere(subdivisions=3)
    sv, sf = np.asarray(m.vertices), np.asarray(m.faces)
    s = vertex_curvature(sv, sf)
    edges = np.asarray(m.edges_unique)
    ang = np.arccos(np.clip(np.einsum("ij,ij->i", sv[edges[:, 0]], sv[edges[:, 1]]), -1, 1))
    expect = np.zeros(len(sv))
    np.maximum.at(expect, edges[:, 0], ang)
    np.maximum.at(expect, edges[:, 1], ang)
    # vertex normals of an icosphere are nearly radial: measured max relative error 0.060
    assert np.allclose(s, expect, rtol=0.07, atol=0)


def test_eq1_on_an_octahedron_is_a_right_angle():
    # every vertex has four equal faces, so its normal is radial; neighbours are 90 degrees apart
    v = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    assert np.allclose(vertex_curvature(v, f), np.pi / 2)


def test_face_curvature_modes():
    vals = np.array([0.0, 1.0, 2.0])
    f = np.array([[0, 1, 2]])
    bary = np.array([[0.2, 0.5, 0.3]])
    assert face_curvature(vals, f, [0], bary, "barycentric")[0] == pytest.approx(1.1)
    assert face_curvature(vals, f, [0], bary, "nearest")[0] == 1.0
    with pytest.raises(ValueError):
        face_curvature(vals, f, [0], bary, "other")


def test_monotone_share_and_spearman_on_synthetic_fields():
    c = np.linspace(0, 1, 1000)
    down = sensitivity(c, 2 - c, bins=10, details=True)
    assert down["monotone_share"] == 1.0 and down["spearman_area_curvature"] == pytest.approx(-1)
    assert down["curvature_curve"]["count"] == [100] * 10
    assert down["curvature_curve"]["area_mean"][0] > 0.9  # normalised to [0, 1]
    up = sensitivity(c, 1 + c, bins=10)
    assert up["monotone_share"] == 0.0 and up["spearman_area_curvature"] == pytest.approx(1)
    flat = sensitivity(c, np.ones(1000))
    assert np.isnan(flat["spearman_area_curvature"])


def test_refined_where_it_bends_is_strongly_negative_uniform_is_near_zero():
    original = _sheet(np.linspace(-L, L, 401), 41)
    uniform = _sheet(np.linspace(-L, L, 41), 9, jitter=0.3)
    # same vertex count budget, spacing 4x finer on the fillet than on the flat parts
    graded_u = np.unique(np.concatenate([np.linspace(-L, -A, 8), np.linspace(-A, A, 26),
                                         np.linspace(A, L, 8)]))
    adaptive = _sheet(graded_u, 9, jitter=0.3)
    for mode in ("barycentric", "nearest"):
        ru = evaluate(original, uniform, samples=2000, curvature_mode=mode)
        ra = evaluate(original, adaptive, samples=2000, curvature_mode=mode)
        assert abs(ru["spearman_area_curvature"]) < 0.2, mode
        assert ra["spearman_area_curvature"] < -0.55, mode  # measured -0.69 to -0.71
