"""Mesh quality: triangle quality Q (paper Eq. 9), angles (Figure 13's histogram) and valence."""

from __future__ import annotations

import numpy as np

from ..mesh.edges import unique_edges
from ..mesh.geometry import triangle_quality

__all__ = ["triangle_quality", "face_angles", "angle_histogram", "valence", "quality"]

_DEG = 180.0 / np.pi


def face_angles(vertices, faces):
    """Interior angles in degrees, ``(m, 3)``: column k is the angle at corner ``faces[:, k]``.

    Computed as ``atan2(|u x v|, u . v)`` (accurate for tiny and near-180 degree angles); a corner
    with a zero-length side gets 0.
    """
    out = np.empty(faces.shape, dtype=np.float64)
    for k in range(3):  # three corners, not a loop over faces
        p = vertices[faces[:, k]]
        u = vertices[faces[:, (k + 1) % 3]] - p
        v = vertices[faces[:, (k + 2) % 3]] - p
        out[:, k] = np.arctan2(np.linalg.norm(np.cross(u, v), axis=1),
                               np.einsum("ij,ij->i", u, v))
    return out * _DEG


def angle_histogram(angles, bin_width: float = 5.0):
    """Histogram of interior angles over [0, 180] degrees (the paper's Figure 13).

    Returns
    -------
    edges : (b + 1,) float
        Bin edges in degrees.
    share : (b,) float
        Share of all interior angles in each bin (sums to 1).
    """
    edges = np.arange(0.0, 180.0 + bin_width / 2, bin_width)
    counts, _ = np.histogram(np.ravel(angles), bins=edges)
    total = counts.sum()
    return edges, counts / total if total else counts.astype(float)


def valence(faces, n_vertices: int):
    """Valence (number of distinct incident edges) per vertex and the interior-vertex mask.

    Returns
    -------
    valence : (n,) int
    interior : (n,) bool
        Vertex used by a face and on no boundary edge (an edge with a single face).
    """
    edges, _, counts = unique_edges(faces)
    val = np.bincount(edges.ravel(), minlength=n_vertices)
    on_boundary = np.zeros(n_vertices, bool)
    on_boundary[edges[counts == 1].ravel()] = True
    return val, (val > 0) & ~on_boundary


def quality(vertices, faces, *, angle_bin_width: float = 5.0, details: bool = False) -> dict:
    """All quality metrics of a mesh as a flat dict.

    Keys: ``Q_avg``, ``Q_min``, ``min_angle_deg`` (smallest angle of the mesh),
    ``mean_min_angle_deg`` (mean over faces of each face's smallest angle), ``max_angle_deg``,
    ``share_angle_lt30`` (share of faces with an angle < 30 degrees), ``share_obtuse`` (share of
    faces with an angle > 90 degrees), ``share_valence6`` (share of interior vertices of valence 6).
    With ``details``: ``angle_histogram`` ({"edges", "share"}) and ``valence_histogram`` (list,
    entry k = number of used vertices of valence k).
    """
    q = triangle_quality(vertices, faces)
    ang = face_angles(vertices, faces)
    amin, amax = ang.min(axis=1), ang.max(axis=1)
    val, interior = valence(faces, len(vertices))
    out = {
        "Q_avg": float(q.mean()),
        "Q_min": float(q.min()),
        "min_angle_deg": float(amin.min()),
        "mean_min_angle_deg": float(amin.mean()),
        "max_angle_deg": float(amax.max()),
        "share_angle_lt30": float(np.mean(amin < 30.0)),
        "share_obtuse": float(np.mean(amax > 90.0)),
        "share_valence6": float(np.mean(val[interior] == 6)) if interior.any() else float("nan"),
    }
    if details:
        edges, share = angle_histogram(ang, angle_bin_width)
        out["angle_histogram"] = {"edges": edges.tolist(), "share": share.tolist()}
        out["valence_histogram"] = np.bincount(val[val > 0]).tolist()
    return out
