"""Sizing fields other than the CSF (remeshbench._core): uniform, the max |principal curvature|
from the cotan Laplacian and the angle deficit, and Dunyach et al.'s h = sqrt(6e/kappa - 3e^2)."""

import numpy as np
import pytest

from remeshbench import _core
from remeshbench.errors import InvalidInputError

from test_field import grid


def sphere(radius, subdivisions=4):
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return np.array(m.vertices), np.array(m.faces, dtype=np.int32)


def mean_edge(V, F):
    e = np.unique(np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), 1), axis=0)
    return np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1).mean()


def test_uniform_is_the_mean_edge_length():
    V, F = sphere(1.0, 2)
    h = _core.uniform_sizing(V, F)
    assert h.shape == (len(V),)
    np.testing.assert_allclose(h, mean_edge(V, F), rtol=1e-12)


@pytest.mark.parametrize("radius", [0.5, 2.0])
def test_sphere_curvature_is_one_over_radius(radius):
    V, F = sphere(radius)
    k = _core.max_abs_curvature(V, F, 1)
    np.testing.assert_allclose(k, 1 / radius, rtol=0.02)


def test_dunyach_on_sphere_follows_the_formula():
    r = 2.0
    V, F = sphere(r)
    e = 0.001
    h = _core.dunyach_sizing(V, F, e, 1e-6, 1e6, 1, 1)
    # the discrete max |principal curvature| of an icosphere(4) is 1/r to a few 1e-6 (measured
    # max relative error of h 2.9e-6), so 2e-5 still fails any formula slip
    np.testing.assert_allclose(h, np.sqrt(6 * e * r - 3 * e * e), rtol=2e-5)
    # e >= 1/kappa: the formula is continued by sqrt(3) e, exactly
    big = _core.dunyach_sizing(V, F, 3.0, 1e-6, 1e6, 1, 1)
    np.testing.assert_allclose(big, np.sqrt(3) * 3.0, rtol=1e-12)
    # clamping
    clamped = _core.dunyach_sizing(V, F, e, 0.2, 0.3, 1, 1)
    assert np.all(clamped == 0.2)


def test_plane_gives_hmax():
    V, F = grid(12)
    assert np.all(_core.max_abs_curvature(V, F, 1) < 1e-6)  # round-off in the angle deficit
    h = _core.dunyach_sizing(V, F, 0.01, 0.001, 0.3, 2, 0)
    assert np.all(h == 0.3)


def test_open_cylinder_boundary_takes_interior_values():
    # radius 1 cylinder: kappa_max = 1 (H = 1/2, K = 0); boundary rows copy interior neighbours
    n, m = 64, 20
    t, z = np.meshgrid(np.linspace(0, 2 * np.pi, n, endpoint=False), np.linspace(0, 2, m), indexing="ij")
    V = np.stack([np.cos(t).ravel(), np.sin(t).ravel(), z.ravel()], 1)
    idx = np.arange(n * m).reshape(n, m)
    a, b = idx, np.roll(idx, -1, axis=0)
    F = np.concatenate([np.stack([a[:, :-1], b[:, :-1], b[:, 1:]], -1).reshape(-1, 3),
                        np.stack([a[:, :-1], b[:, 1:], a[:, 1:]], -1).reshape(-1, 3)]).astype(np.int32)
    k = _core.max_abs_curvature(V, F, 1)
    np.testing.assert_allclose(k, 1.0, rtol=0.02)


def test_defaults_and_determinism():
    V, F = sphere(1.0, 5)  # 10k vertices: the parallel loops split
    a = _core.dunyach_sizing(V, F, 0, 0, 0, 1, 1)
    b = _core.dunyach_sizing(V, F, 0, 0, 0, 1, 2)
    assert np.array_equal(a, b)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    l = mean_edge(V, F)
    e = 0.001 * diag
    want = np.clip(np.sqrt(6 * e * 1.0 - 3 * e * e), 0.1 * l, 10 * l)
    np.testing.assert_allclose(a, want, rtol=1e-5)  # measured max relative error 7.3e-7
    assert np.array_equal(_core.max_abs_curvature(V, F, 1), _core.max_abs_curvature(V, F, 2))


@pytest.mark.parametrize(
    "args",
    [(0.01, 0.5, 0.1, 1), (np.nan, 0, 0, 1), (0.01, 0, 0, -1), (0.01, np.inf, 0, 1)],
)
def test_bad_parameters_raise(args):
    V, F = sphere(1.0, 1)
    with pytest.raises(InvalidInputError):
        _core.dunyach_sizing(V, F, *args, 0)


def test_empty_mesh_raises():
    with pytest.raises(InvalidInputError):
        _core.max_abs_curvature(np.zeros((0, 3)), np.zeros((0, 3), np.int32), 0)
    with pytest.raises(InvalidInputError):
        _core.uniform_sizing(np.zeros((3, 3)), np.zeros((0, 3), np.int32))


def test_core_vertex_areas_are_numpys_to_the_bit():
    # the output guard's density (and so csf's first scale) uses the core's vertex_areas: it must
    # be mesh.geometry.vertex_areas bit for bit (red on any reordering of the arithmetic)
    from remeshbench import _core
    from remeshbench.datasets import procedural
    from remeshbench.mesh.geometry import vertex_areas
    from remeshbench.methods.output_guard import _vertex_areas

    rng = np.random.default_rng(3)
    meshes = [procedural.torus_knot(5000, seed=1), procedural.sphere(3000, seed=2),
              procedural.cad_gear(2000, seed=0), procedural.open_patch(2000, seed=4)]
    v = rng.normal(size=(500, 3)) * 10.0 ** rng.integers(-6, 6, size=(500, 1))
    meshes.append((v, rng.integers(0, 500, size=(900, 3))))
    for v, f in meshes:
        v, f = np.ascontiguousarray(v, np.float64), np.ascontiguousarray(f, np.int32)
        ref = vertex_areas(v, f)
        assert np.array_equal(_core.vertex_areas(v, f), ref)
        assert np.array_equal(_vertex_areas(v, f), ref)
        assert np.array_equal(_vertex_areas(v, f.astype(np.int64)), ref)  # numpy path
