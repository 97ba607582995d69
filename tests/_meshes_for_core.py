"""Small test meshes and independent checks for the halfedge / remesher core tests.

Meshes come from ``trimesh.creation`` and ``remeshbench.datasets.procedural``; all arrays are
returned as ``vertices : (n, 3) float64``, ``faces : (m, 3) int32``. The checks here use numpy and
the AABB helper's closest-point binding, never the halfedge class under test.
"""

from __future__ import annotations

import numpy as np
import trimesh

from remeshbench import _core
from remeshbench.datasets import procedural


# cpp/parallel.h: parallel_for runs serially below 2 x this many items (min_per_thread = 4096);
# thread-count determinism tests use inputs and outputs above 2 x this, or they test nothing.
PARALLEL_MIN_PER_THREAD = 4096


def _arrays(v, f):
    return np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int32)


def icosphere(subdivisions: int = 1):
    m = trimesh.creation.icosphere(subdivisions=subdivisions)
    return _arrays(m.vertices, m.faces)


def grid(n: int = 5):
    """Flat (n x n)-vertex square with one boundary loop."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    v = np.stack([i.ravel(), j.ravel(), np.zeros(n * n)], 1).astype(float)
    a = (i[:-1, :-1] * n + j[:-1, :-1]).ravel()
    b, c, d = a + n, a + n + 1, a + 1
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return _arrays(v, f)


def torus(n_vertices: int = 200):
    return _arrays(*procedural.torus(n_vertices))


def shape(name: str, n_vertices: int):
    """A procedural shape; ``"cad_gear12"`` is a 12-tooth gear (``n_vertices`` ignored), coarse
    enough that its teeth are wider than the test's target edge length."""
    if name == "cad_gear12":
        return _arrays(*procedural.cad_gear(98, teeth=12))
    return _arrays(*procedural.make(name, n_vertices))


def uniform_sizing(vertices, faces, target_vertices: int):
    """Per-vertex target length giving about ``target_vertices`` vertices (equilateral estimate)."""
    area = trimesh.Trimesh(vertices, faces, process=False).area
    return np.full(len(vertices), np.sqrt(2 * area / (np.sqrt(3) * target_vertices)))


def random_sizing(vertices, faces, target_vertices: int, spread: float, seed: int):
    """The uniform sizing for ``target_vertices`` times ``exp(spread * u)``, u uniform in [-1, 1]
    per vertex from ``seed``: up to ``exp(2 spread)`` contrast between neighbours. The property
    test of random sizings draws it, and the regression tests pin its failing draws by
    ``(seed, spread, target)``."""
    u = np.random.default_rng(seed).uniform(-1, 1, len(vertices))
    return uniform_sizing(vertices, faces, target_vertices) * np.exp(spread * u)


def quality(vertices, faces):
    """Eq. 9 triangle quality per face, (m,) float."""
    t = np.asarray(vertices)[faces]
    la = np.linalg.norm(t[:, 1] - t[:, 2], axis=1)
    lb = np.linalg.norm(t[:, 0] - t[:, 2], axis=1)
    lc = np.linalg.norm(t[:, 0] - t[:, 1], axis=1)
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    return 6 / np.sqrt(3) * area / (0.5 * (la + lb + lc) * np.maximum(la, np.maximum(lb, lc)))


def flipped_faces(v0, f0, v, f) -> int:
    """Faces of (v, f) whose normal points against the input face closest to their centroid."""
    _, fi, _, _ = _core.closest_points(v0, f0, np.ascontiguousarray(v[f].mean(1)))
    n0 = np.cross(v0[f0[:, 1]] - v0[f0[:, 0]], v0[f0[:, 2]] - v0[f0[:, 0]])
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    return int((np.einsum("ij,ij->i", n, n0[fi]) <= 0).sum())


def euler(vertices, faces) -> int:
    faces = np.asarray(faces)
    e = np.unique(np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    return len(np.unique(faces)) - len(e) + len(faces)


def tube(nu: int = 24, nv: int = 12, height: float = 2.0):
    """Open cylinder: two boundary loops, genus 0."""
    a = 2 * np.pi * np.arange(nu) / nu
    z = np.linspace(0, height, nv)
    v = np.stack([np.repeat(np.cos(a), nv), np.repeat(np.sin(a), nv), np.tile(z, nu)], 1)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv - 1), indexing="ij")
    p = i * nv + j
    q = ((i + 1) % nu) * nv + j
    f = np.concatenate([np.stack([p, q, q + 1], -1).reshape(-1, 3), np.stack([p, q + 1, p + 1], -1).reshape(-1, 3)])
    return _arrays(v, f)


def tetrahedron():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    return _arrays(v, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def two_spheres_and_a_stray_vertex():
    """Two components plus one vertex no face uses (the output must drop it)."""
    v, f = icosphere(2)
    return _arrays(np.vstack([v, v + [3.0, 0, 0], [[9.0, 9.0, 9.0]]]), np.vstack([f, f + len(v)]))
