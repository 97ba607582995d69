"""Procedural meshes: deterministic per seed, the size asked for, valid and outward-oriented."""

import numpy as np
import pytest

from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError

# name -> (size asked, expected Euler characteristic, closed?)
CASES = {
    "sphere": (3000, 2, True),
    "torus": (3000, 0, True),
    "torus_knot": (3000, 0, True),
    "genus3": (3000, -4, True),
    "open_patch": (3000, 1, False),
    "cad_cylinder": (1000, 2, True),
    "cad_box": (1000, 2, True),
    "cad_gear": (1000, 2, True),
}


def edge_use_counts(faces):
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return counts


def directed_edges_unique(faces):
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    return len(np.unique(directed, axis=0)) == len(directed)


@pytest.mark.parametrize("name", sorted(CASES))
def test_shape_is_valid_and_sized(name):
    n, euler, closed = CASES[name]
    v, f = procedural.make(name, n, seed=3)
    assert v.dtype == np.float64 and v.shape[1] == 3 and f.dtype == np.int64 and f.shape[1] == 3
    assert abs(len(v) - n) <= 0.02 * n
    assert np.isfinite(v).all()
    counts = edge_use_counts(f)
    assert counts.max() == 2 and (counts.min() == 2) == closed
    assert directed_edges_unique(f), "inconsistent orientation"
    n_edges = len(counts)
    assert len(v) - n_edges + len(f) == euler
    tri = v[f]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    assert area.min() > 0
    used = np.zeros(len(v), bool)
    used[f.ravel()] = True
    assert used.all(), "unreferenced vertices"
    if closed:
        volume = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6
        assert volume > 0, "faces must point outward"


@pytest.mark.parametrize("name", sorted(CASES))
def test_same_seed_same_mesh_other_seed_other_mesh(name):
    n = CASES[name][0]
    a = procedural.make(name, n, seed=7)
    b = procedural.make(name, n, seed=7)
    c = procedural.make(name, n, seed=8)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not (a[0].shape == c[0].shape and np.array_equal(a[0], c[0]))


@pytest.mark.parametrize("n", [5000, 20000])
def test_sizes_within_two_percent(n):
    for name in ("torus", "torus_knot", "open_patch", "genus3"):
        v, _ = procedural.make(name, n)
        assert abs(len(v) - n) <= 0.02 * n, name


def test_cad_cylinder_has_long_slivers():
    v, f = procedural.cad_cylinder(400, height=4.0)
    tri = v[f]
    lengths = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
    assert (lengths.max(1) / lengths.min(1)).max() > 20


def test_bad_sizes_and_names_raise_typed_errors():
    with pytest.raises(InvalidInputError, match="at least"):
        procedural.sphere(3)
    with pytest.raises(InvalidInputError, match="integer"):
        procedural.torus(100.5)
    with pytest.raises(InvalidInputError, match="unknown procedural mesh 'cube'"):
        procedural.make("cube", 100)
