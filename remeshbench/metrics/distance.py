"""Geometric consistency: Hausdorff and mean distances (paper Eqs. 7-8), vertex-only and sampled.

Point-to-surface distances are exact point-to-triangle distances. The closest triangle is found by
open3d's Embree-backed :class:`open3d.t.geometry.RaycastingScene` (float32, fast); the distance to
that triangle is then recomputed in float64 from the float64 vertices
(:func:`closest_on_triangles`), so identical meshes give exactly 0 and the float32 search only
matters at near-ties between triangles (error < ~1e-7 of the mesh size).

Every value is returned absolute (``*_abs``) and divided by the ORIGINAL's bounding-box diagonal.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError

from ..mesh.geometry import bbox_diagonal, face_areas

__all__ = ["Surface", "closest_on_triangles", "sample_surface", "distances", "DEFAULT_SAMPLES"]

#: Faces per direction densified by a barycentric grid for the sampled Hausdorff distance, and
#: the grid's subdivisions (91 points per face).
DEFAULT_REFINE_FACES, DEFAULT_REFINE_GRID = 256, 12

#: Default number of area-uniform samples per surface. On a 10k-vertex remesh of a 100k-vertex
#: original, the sampled Hd and Md vary in the 3rd significant digit by < 1 unit across seeds
#: (see docs/metrics.md), and the whole evaluation stays under 2 s.
DEFAULT_SAMPLES = 100_000


class Surface:
    """A triangle mesh with its closest-point query structure, built once and reused.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    """

    def __init__(self, vertices, faces):
        import open3d as o3d  # start-up cost (~1.5 s): only the closest-point structure needs it

        self.vertices = np.asarray(vertices, dtype=np.float64)
        self.faces = np.asarray(faces, dtype=np.int64)
        self._o3c = o3d.core
        self._cdf = None
        self._corners = None  # (a, b, c): each face's corners, contiguous, built on first query
        self._samples: dict = {}  # (count, seed) -> samples of distances(); see own_samples
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(o3d.core.Tensor(self.vertices.astype(np.float32)),
                                 o3d.core.Tensor(self.faces.astype(np.uint32)))

    def closest(self, points):
        """Closest points on the surface.

        Parameters
        ----------
        points : (k, 3) float

        Returns
        -------
        distance : (k,) float64
            Euclidean distance to the surface.
        face : (k,) int64
            Index of the triangle holding the closest point.
        bary : (k, 3) float64
            Barycentric coordinates of the closest point in that triangle.
        """
        points = np.asarray(points, dtype=np.float64)
        if len(points) == 0:
            return np.zeros(0), np.zeros(0, np.int64), np.zeros((0, 3))
        result = self.scene.compute_closest_points(
            self._o3c.Tensor(points.astype(np.float32)))
        face = result["primitive_ids"].numpy().astype(np.int64)
        missed = face >= len(self.faces)  # Embree's invalid id: no triangle found
        if missed.any():
            raise SolverError(f"closest-point search found no triangle for {int(missed.sum())} "
                              f"points (first: point {int(np.argmax(missed))})")
        a, b, c = (corner[face] for corner in self.corners())
        closest, bary = closest_on_triangles(points, a, b, c)
        return np.linalg.norm(points - closest, axis=1), face, bary

    def sample(self, count: int, rng, *, return_faces: bool = False):
        """``count`` area-uniform points (see :func:`sample_surface`); the area table is cached."""
        if self._cdf is None:
            self._cdf = np.cumsum(face_areas(self.vertices, self.faces))
        return sample_surface(self.vertices, self.faces, count, rng, cdf=self._cdf,
                              return_faces=return_faces, corners=self.corners())

    def corners(self):
        """``(a, b, c)``: each face's three corners as contiguous (m, 3) arrays (kept)."""
        if self._corners is None:
            self._corners = tuple(self.vertices[self.faces[:, k]] for k in range(3))
        return self._corners

    def own_samples(self, count: int, seed: int, rng):
        """This surface's samples in :func:`distances` with ``seed``, with the query points of
        its direction (its vertices, then the samples), drawn from ``rng`` on the first call
        and kept: the original of many evaluations draws the same samples for each remesh
        with the same seed (the remesh's stream is independent of it). A few kept at a time."""
        if not isinstance(seed, (int, np.integer)):  # a seed sequence: drawn, not kept
            points, face = self.sample(count, rng, return_faces=True)
            return points, face, np.concatenate([self.vertices, points])
        key = (int(count), int(seed))
        if key not in self._samples:
            if len(self._samples) >= 4:
                self._samples.pop(next(iter(self._samples)))
            points, face = self.sample(count, rng, return_faces=True)
            self._samples[key] = points, face, np.concatenate([self.vertices, points])
        return self._samples[key]


def closest_on_triangles(p, a, b, c):
    """Closest point of each triangle ``(a[i], b[i], c[i])`` to ``p[i]``, in float64.

    Vectorised region test (vertex, edge or interior Voronoi region of the triangle).

    Parameters
    ----------
    p, a, b, c : (k, 3) float

    Returns
    -------
    closest : (k, 3) float
    bary : (k, 3) float
        Barycentric coordinates ``(wa, wb, wc)`` of ``closest``.
    """
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    bp = p - b
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    cp = p - c
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2

    # the first region that holds, in this order: vertex a, b, c, edge ab, ac, bc, interior;
    # each region's weights are computed on its own points only (the same elementwise
    # arithmetic as over all points, so the same bits, without 7 full-length passes)
    with np.errstate(divide="ignore", invalid="ignore"):
        region = np.select(
            [(d1 <= 0) & (d2 <= 0), (d3 >= 0) & (d4 <= d3), (d6 >= 0) & (d5 <= d6),
             (vc <= 0) & (d1 >= 0) & (d3 <= 0), (vb <= 0) & (d2 >= 0) & (d6 <= 0),
             (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)],
            [0, 1, 2, 3, 4, 5], 6)
        w = np.zeros((len(p), 3))  # weights of (a, b, c)
        for corner in range(3):                                           # vertices a, b, c
            w[region == corner, corner] = 1.0
        i = np.flatnonzero(region == 3)                                   # edge ab
        t = d1[i] / (d1[i] - d3[i])
        w[i, 0], w[i, 1] = 1 - t, t
        i = np.flatnonzero(region == 4)                                   # edge ac
        t = d2[i] / (d2[i] - d6[i])
        w[i, 0], w[i, 2] = 1 - t, t
        i = np.flatnonzero(region == 5)                                   # edge bc
        t = (d4[i] - d3[i]) / ((d4[i] - d3[i]) + (d5[i] - d6[i]))
        w[i, 1], w[i, 2] = 1 - t, t
        i = np.flatnonzero(region == 6)                                   # interior
        denom = va[i] + vb[i] + vc[i]
        v, u = vb[i] / denom, vc[i] / denom
        w[i, 0], w[i, 1], w[i, 2] = 1 - v - u, v, u
    # A degenerate (zero-area) triangle can leave NaN weights: fall back to its nearest vertex.
    bad = ~np.all(np.isfinite(w), axis=1)
    if bad.any():
        dist = np.stack([np.linalg.norm(p[bad] - q[bad], axis=1) for q in (a, b, c)], axis=1)
        w[bad] = np.eye(3)[np.argmin(dist, axis=1)]
    closest = w[:, :1] * a + w[:, 1:2] * b + w[:, 2:] * c
    return closest, w


def _dot(x, y):
    return np.einsum("ij,ij->i", x, y)


def sample_surface(vertices, faces, count: int, rng, *, cdf=None, return_faces: bool = False,
                   corners=None):
    """``count`` points uniformly distributed by area on the surface.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    count : int
    rng : numpy.random.Generator
    cdf : (m,) float, optional
        Cumulative face areas, when already computed.
    return_faces : bool
        Also return the face of each sample.
    corners : tuple of three (m, 3) float, optional
        ``vertices[faces[:, k]]`` for k = 0, 1, 2, when already computed (the same points).

    Returns
    -------
    points : (count, 3) float
    face : (count,) int, only with ``return_faces``
    """
    if count <= 0:
        return (np.zeros((0, 3)), np.zeros(0, np.int64)) if return_faces else np.zeros((0, 3))
    if cdf is None:
        cdf = np.cumsum(face_areas(vertices, faces))
    # stratified along the area table: sample k falls in [k, k + 1) / count of the total area, so
    # every face gets its area share up to one sample (less variance than independent draws)
    face = np.searchsorted(cdf, (np.arange(count) + rng.random(count)) * (cdf[-1] / count),
                           side="right")
    face = np.minimum(face, len(faces) - 1)
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    wa, wb, wc = 1 - s, s * (1 - r2), s * r2
    if corners is None:
        tri = vertices[faces[face]]
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    else:
        a, b, c = (corner[face] for corner in corners)
    points = wa[:, None] * a + wb[:, None] * b + wc[:, None] * c
    return (points, face) if return_faces else points


def _refined_max(source: Surface, target: Surface, d_vertices, d_samples, sample_faces,
                 faces: int, grid: int) -> float:
    """Max distance from ``source`` to ``target`` after densifying the most distant faces.

    A sampled maximum converges from below and depends on the seed. The ``faces`` source faces with
    the largest distance seen so far (at their vertices or samples) are covered by a regular
    barycentric grid of ``grid`` subdivisions ((grid + 1)(grid + 2)/2 points each) and queried
    again; the result is the max over everything.
    """
    m = len(source.faces)
    seen = d_vertices[source.faces].max(axis=1)
    np.maximum.at(seen, sample_faces, d_samples)
    best = max(float(d_vertices.max()), float(d_samples.max()) if len(d_samples) else 0.0)
    k = min(int(faces), m)
    if k <= 0 or grid <= 0:
        return best
    top = np.argpartition(seen, m - k)[m - k:]
    i, j = np.nonzero(np.add.outer(np.arange(grid + 1), np.arange(grid + 1)) <= grid)
    w = np.stack([i, j, grid - i - j], axis=1) / grid  # (P, 3) barycentric grid
    tri = source.vertices[source.faces[top]]            # (k, 3, 3)
    points = np.einsum("pc,kcd->kpd", w, tri).reshape(-1, 3)
    return max(best, float(target.closest(points)[0].max()))


def distances(original: Surface, remeshed: Surface, *, samples: int = DEFAULT_SAMPLES,
              seed: int = 0, diagonal: float | None = None,
              refine_faces: int = DEFAULT_REFINE_FACES, refine_grid: int = DEFAULT_REFINE_GRID
              ) -> dict:
    """All distance metrics between two surfaces.

    Vertex version (paper Eqs. 7-8): ``Hd_vertex`` = max of original vertices -> remeshed surface
    and remeshed vertices -> original surface; ``Md_vertex`` = mean of remeshed vertices ->
    original surface (one direction, as Eq. 8).

    Sampled version (Metro-style, the headline): ``samples`` area-uniform points on each surface
    (seeded by ``seed``, original and remeshed from independent streams). ``Hd`` = max over samples
    AND vertices, both directions. ``Md`` = mean over the remeshed surface samples -> original
    (Eq. 8's direction, as a surface integral instead of a vertex average). ``Md_sym`` /
    ``RMS_sym`` = mean / root-mean-square over the samples of both directions pooled (equal
    counts, so each direction weighs half). The maxima are then refined: on each side, the
    ``refine_faces`` faces with the largest distance seen are covered by a barycentric grid of
    ``refine_grid`` subdivisions and queried again (a sampled max converges from below; this makes
    it stable across seeds).

    Parameters
    ----------
    original, remeshed : Surface
    samples : int
        Area-uniform samples per surface.
    refine_faces, refine_grid : int
        Refinement of the maxima (0 disables it; with ``samples=0`` too, the sampled keys are the
        vertex-only ones).
    seed : int
    diagonal : float, optional
        Normaliser; defaults to the original's bounding-box diagonal.

    Returns
    -------
    dict
        ``Hd, Md, Md_sym, RMS_sym, Hd_o2r, Hd_r2o, Hd_vertex, Md_vertex`` each relative, plus the
        same names with ``_abs``.
    """
    if diagonal is None:
        diagonal = bbox_diagonal(original.vertices)
    rng_o, rng_r = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    so, fo, queries_o = original.own_samples(samples, seed, rng_o)
    sr, fr = remeshed.sample(samples, rng_r, return_faces=True)
    no, nr = len(original.vertices), len(remeshed.vertices)
    # one query per direction: vertices first, then samples
    d_o2r = remeshed.closest(queries_o)[0]
    d_r2o = original.closest(np.concatenate([remeshed.vertices, sr]))[0]
    dv_o2r, ds_o2r = d_o2r[:no], d_o2r[no:]
    dv_r2o, ds_r2o = d_r2o[:nr], d_r2o[nr:]

    absolute = {
        "Hd_vertex": max(dv_o2r.max(), dv_r2o.max()),
        "Md_vertex": dv_r2o.mean(),
        "Hd_o2r": _refined_max(original, remeshed, dv_o2r, ds_o2r, fo, refine_faces, refine_grid),
        "Hd_r2o": _refined_max(remeshed, original, dv_r2o, ds_r2o, fr, refine_faces, refine_grid),
    }
    absolute["Hd"] = max(absolute["Hd_o2r"], absolute["Hd_r2o"])
    if samples > 0:
        pooled = np.concatenate([ds_o2r, ds_r2o])
        absolute["Md"] = ds_r2o.mean()
        absolute["Md_sym"] = pooled.mean()
        absolute["RMS_sym"] = np.sqrt(np.mean(pooled ** 2))
    else:
        pooled = np.concatenate([dv_o2r, dv_r2o])
        absolute["Md"] = absolute["Md_vertex"]
        absolute["Md_sym"] = pooled.mean()
        absolute["RMS_sym"] = np.sqrt(np.mean(pooled ** 2))
    out = {}
    for key, value in absolute.items():
        out[key] = float(value) / diagonal
        out[key + "_abs"] = float(value)
    return out
