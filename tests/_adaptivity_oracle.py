"""Independent checks of adaptivity: curvature of the input surface and sizes of the output mesh.

Plain numpy / scipy only: neither remeshbench.metrics nor the compiled core is used, so a bug in
either cannot make the oracle agree with it.

Curvature oracle ("normal spread"): the input surface is sampled densely and uniformly by area,
each sample carrying its face's unit normal. The curvature proxy at a query point is the mean
angle between the normal of the nearest sample and the normals of all samples within a ball of
radius ``rho`` around it (``CurvatureOracle``). On a smooth surface this grows with the principal
curvatures (about rho * sqrt(k1^2 + k2^2) / 2 for small rho); across a crease it saturates at the dihedral angle.
Only the ranks are used (Spearman correlation, deciles), so the scale of the proxy does not matter.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree
from scipy.stats import spearmanr


def face_areas(v, f):
    """(m,) triangle areas."""
    v, f = np.asarray(v, float), np.asarray(f)
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def sample_surface(v, f, n_samples: int, seed: int = 0):
    """(n_samples, 3) points uniform by area on the mesh and (n_samples, 3) their unit normals."""
    v, f = np.asarray(v, float), np.asarray(f)
    rng = np.random.default_rng(seed)
    area = face_areas(v, f)
    idx = rng.choice(len(f), size=n_samples, p=area / area.sum())
    r1, r2 = rng.random(n_samples), rng.random(n_samples)
    s = np.sqrt(r1)
    a, b, c = v[f[idx, 0]], v[f[idx, 1]], v[f[idx, 2]]
    pts = (1 - s)[:, None] * a + (s * (1 - r2))[:, None] * b + (s * r2)[:, None] * c
    n = np.cross(b - a, c - a)
    return pts, n / np.linalg.norm(n, axis=1)[:, None]


class CurvatureOracle:
    """Normal-spread curvature proxy of an input surface, queried at arbitrary points.

    Each of ``n_samples`` area-uniform samples gets the mean angle between its normal and those of
    its ``neighbours`` nearest samples (a ball of nearly constant radius, the samples being uniform
    by area: radius ~ sqrt(neighbours * area / (pi * n_samples))). A query point takes the value of
    its nearest sample.

    Parameters
    ----------
    v : (n, 3) float
    f : (m, 3) int
    n_samples, neighbours : int
    """

    def __init__(self, v, f, n_samples: int = 40000, neighbours: int = 48, seed: int = 0):
        self.points, normals = sample_surface(v, f, n_samples, seed)
        self.tree = cKDTree(self.points)
        _, nb = self.tree.query(self.points, k=neighbours)
        cos = np.clip(np.einsum("ikd,id->ik", normals[nb], normals), -1.0, 1.0)
        self.values = np.arccos(cos).mean(axis=1)

    def __call__(self, q):
        """(k,) curvature proxy at the (k, 3) query points."""
        _, nearest = self.tree.query(np.asarray(q, float))
        return self.values[nearest]


def face_curvature(oracle, v, f):
    """(m,) oracle curvature at the output faces' centroids."""
    v, f = np.asarray(v, float), np.asarray(f)
    return oracle(v[f].mean(axis=1))


def area_curvature_correlation(oracle, v, f) -> float:
    """Spearman rank correlation of face area against curvature on the output mesh."""
    return float(spearmanr(face_areas(v, f), face_curvature(oracle, v, f)).statistic)


def decile_edge_ratio(oracle, v, f) -> float:
    """Median edge length in the lowest-curvature decile of edges / that in the highest.

    > 1 means short edges where the surface bends most. Edges are ranked by the oracle at their
    midpoints; medians, so a few edges stretched across a crease do not decide it.
    """
    v, f = np.asarray(v, float), np.asarray(f)
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    e = np.unique(e, axis=0)
    length = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
    curv = oracle(0.5 * (v[e[:, 0]] + v[e[:, 1]]))
    lo, hi = np.quantile(curv, [0.1, 0.9])
    return float(np.median(length[curv <= lo]) / np.median(length[curv >= hi]))


def neighbour_area_jumps(v, f) -> np.ndarray:
    """(k,) |log(area_a / area_b)| over all pairs of faces sharing an edge: size gradation."""
    f = np.asarray(f)
    area = face_areas(v, f)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(len(f)), 3)
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, owner = key[order], owner[order]
    same = np.all(key[1:] == key[:-1], axis=1)
    a, b = owner[:-1][same], owner[1:][same]
    return np.abs(np.log(area[a] / area[b]))


def bumpy_sphere(n_vertices: int = 6000, amplitude: float = 0.12, lobes: int = 3, seed: int = 0):
    """Sphere with a few smooth bumps: r = 1 + amplitude * cos(lobes theta) * sin(phi)^2-ish.

    Built from an independent Fibonacci sphere (scipy ConvexHull) so its curvature varies from
    nearly flat (bump flanks) to strongly curved (bump crests). Returns (n, 3) float64 and
    (m, 3) int32 outward-oriented faces.
    """
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(seed)
    i = np.arange(n_vertices) + 0.5
    z = 1 - 2 * i / n_vertices
    t = np.pi * (1 + 5**0.5) * i + rng.uniform(-0.05, 0.05, n_vertices)
    r = np.sqrt(1 - z * z)
    p = np.stack([r * np.cos(t), r * np.sin(t), z], 1)
    faces = ConvexHull(p).simplices.astype(np.int32)
    c = p[faces].mean(1)
    n = np.cross(p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]])
    flip = (n * c).sum(1) < 0
    faces[flip] = faces[flip][:, ::-1]
    # bumps: Gaussian blobs at fixed directions (the poles of a few axes), narrow enough to curve
    dirs = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]], float)
    dirs = dirs[: 2 * lobes]
    bump = sum(np.exp(-(1 - p @ d) / 0.03) for d in dirs)
    return np.ascontiguousarray(p * (1 + amplitude * bump)[:, None]), faces
