"""Per-face and per-vertex geometry of a triangle mesh: cross products, areas, normals, the
bounding box, the triangle quality Q of the paper's Eq. 9.

Arrays in, arrays out: ``vertices (n, 3) float``, ``faces (m, 3) int`` with indices in range
(checked by the caller: :mod:`remeshbench.mesh.checks` for methods, the metrics' own coercion for
metrics). Results are bit-for-bit what the callers computed before they shared this module; the
one exception to "one formula" is :func:`vertex_areas`, which keeps the component arithmetic the
CSF scale estimate was tuned on (its last bits differ from :func:`face_areas`, and csf's result
depends on them).
"""

from __future__ import annotations

import numpy as np

__all__ = ["face_cross", "face_areas", "face_normals", "vertex_areas", "bbox_diagonal",
           "edge_lengths", "triangle_quality"]


def face_cross(vertices, faces):
    """(m, 3) float: ``(b - a) x (c - a)`` per face: twice the area times the unit normal."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


def face_areas(vertices, faces, *, cross=None):
    """(m,) float: triangle areas (``cross``: :func:`face_cross`, when already computed)."""
    cross = face_cross(vertices, faces) if cross is None else cross
    return 0.5 * np.sqrt(np.einsum("ij,ij->i", cross, cross))


def face_normals(vertices, faces, *, cross=None):
    """(m, 3) float: unit face normals (right-hand rule); zero rows for zero-area faces."""
    c = face_cross(vertices, faces) if cross is None else cross
    n = np.sqrt(np.einsum("ij,ij->i", c, c))[:, None]
    return np.divide(c, n, out=np.zeros_like(c), where=n > 0)


def vertex_areas(vertices, faces):
    """(n,) float: one third of the incident faces' areas per vertex (barycentric areas).

    Components instead of np.cross / np.linalg.norm / np.add.at: the same arithmetic in the same
    order (identical bits), 40 % less time on a 100k-face mesh.
    """
    v, f = vertices, faces
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    u, w = p1 - p0, p2 - p0
    c0 = u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1]
    c1 = u[:, 2] * w[:, 0] - u[:, 0] * w[:, 2]
    c2 = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    area = 0.5 * np.sqrt((c0 * c0 + c1 * c1) + c2 * c2)
    return np.bincount(f.ravel(), weights=np.repeat(area / 3.0, 3), minlength=len(v))


def bbox_diagonal(vertices) -> float:
    """Length of the axis-aligned bounding-box diagonal."""
    return float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))


def edge_lengths(vertices, faces):
    """(m, 3) float: length of edge (f[k], f[k+1])."""
    v = vertices[faces]
    return np.linalg.norm(v - np.roll(v, -1, axis=1), axis=2)


def triangle_quality(vertices, faces):
    """Q per face, Eq. 9: ``Q = 6/sqrt(3) * S / (p * h)``.

    S is the area, p the HALF perimeter, h the longest edge. 1 for an equilateral triangle, 0 for a
    degenerate one (a face whose longest edge is 0 gets Q = 0).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    (m,) float in [0, 1]
    """
    lengths = edge_lengths(vertices, faces)
    p = 0.5 * lengths.sum(axis=1)
    h = lengths.max(axis=1)
    s = face_areas(vertices, faces)
    denom = p * h
    q = np.divide(6.0 / np.sqrt(3.0) * s, denom, out=np.zeros_like(s), where=denom > 0)
    return np.clip(q, 0.0, 1.0)
