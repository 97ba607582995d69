"""Curvature sensitivity (paper Sec. 5.3, Figure 12): does triangle area fall as curvature rises?

The curvature field is Eq. 1 computed ONCE on the original mesh (our own numpy code, independent
of any method's implementation) and read at each output face, so every method is judged on the
same field:

1. ``vertex_curvature``: per original vertex, ``s_i = max_{j in 1-ring(i)} arccos(N_i . N_j)``
   (radians), N the normalised area-weighted mean of the unit normals of the incident faces.
2. ``face_curvature``: for each output face, the closest point of its centroid on the original
   surface; the value there is the barycentric interpolation of the three vertex values
   (``mode="barycentric"``, the default: a continuous field) or the value of the nearest of the
   three vertices (``mode="nearest"``: exactly Eq. 1's values, piecewise constant).
3. ``sensitivity``: faces sorted by curvature into ``bins`` equal-count bins; output face areas
   normalised from [A_min, A_max] of the OUTPUT mesh to [0, 1]; the curve is the per-bin mean
   curvature, mean normalised area and its standard deviation. Numbers: Spearman rho between face
   curvature and face area (over faces; more negative = more curvature-sensitive) and the
   monotone share (share of consecutive bin pairs where the mean area strictly decreases; 1.0 =
   monotone decreasing).
"""

from __future__ import annotations

import numpy as np

from ..mesh.edges import unique_edges
from ..mesh.geometry import face_cross

__all__ = ["vertex_curvature", "face_curvature", "sensitivity", "DEFAULT_BINS"]

#: Default number of equal-count curvature bins of the curve.
DEFAULT_BINS = 20


def vertex_curvature(vertices, faces, *, edges=None):
    """Eq. 1 per vertex, in radians.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    edges : (e, 2) int, optional
        The mesh's unique edges (``remeshbench.mesh.unique_edges(faces)[0]``), when already
        computed.

    Returns
    -------
    (n,) float
        ``max_j arccos(N_i . N_j)`` over the 1-ring; 0 for a vertex without neighbours.
    """
    n = len(vertices)
    weighted = face_cross(vertices, faces)  # = 2 * area * unit normal
    normal = np.zeros((n, 3))
    corners = faces.ravel()
    for axis in range(3):  # three coordinates, not a loop over vertices
        normal[:, axis] = np.bincount(corners, np.repeat(weighted[:, axis], 3), minlength=n)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.divide(normal, length, out=np.zeros_like(normal), where=length > 0)
    if edges is None:
        edges = unique_edges(faces)[0]
    cosine = np.einsum("ij,ij->i", normal[edges[:, 0]], normal[edges[:, 1]])
    angle = np.arccos(np.clip(cosine, -1.0, 1.0))
    s = np.zeros(n)
    np.maximum.at(s, edges[:, 0], angle)
    np.maximum.at(s, edges[:, 1], angle)
    return s


def face_curvature(vertex_values, original_faces, face, bary, mode: str = "barycentric"):
    """Read a per-vertex field of the original at closest points.

    Parameters
    ----------
    vertex_values : (n,) float
        Field on the original's vertices (from :func:`vertex_curvature`).
    original_faces : (m, 3) int
    face : (k,) int
        Original triangle holding each closest point.
    bary : (k, 3) float
        Barycentric coordinates of each closest point.
    mode : {"barycentric", "nearest"}

    Returns
    -------
    (k,) float
    """
    values = vertex_values[original_faces[face]]
    if mode == "barycentric":
        return np.einsum("ij,ij->i", values, bary)
    if mode == "nearest":
        return values[np.arange(len(face)), np.argmax(bary, axis=1)]
    raise ValueError(f"mode must be 'barycentric' or 'nearest', got {mode!r}")


def sensitivity(curvature, areas, *, bins: int = DEFAULT_BINS, details: bool = False) -> dict:
    """Curvature-area relationship of the output faces.

    Parameters
    ----------
    curvature : (m,) float
        Curvature per output face (:func:`face_curvature`).
    areas : (m,) float
        Output face areas.
    bins : int
        Number of equal-count bins (reduced to m if there are fewer faces).

    Returns
    -------
    dict
        ``spearman_area_curvature``, ``monotone_share``; with ``details`` also ``curvature_curve``:
        {"curvature", "area_mean", "area_std", "count"} lists, one entry per bin.
    """
    from scipy.stats import spearmanr  # start-up cost (~1.5 s): only the rank correlation

    m = len(areas)
    out = {"spearman_area_curvature": float("nan"), "monotone_share": float("nan")}
    if m < 2:
        return out
    a_min, a_max = areas.min(), areas.max()
    span = a_max - a_min
    normalised = (areas - a_min) / span if span > 0 else np.zeros_like(areas)
    if span > 0 and np.ptp(curvature) > 0:
        out["spearman_area_curvature"] = float(spearmanr(curvature, areas)[0])
    bins = max(1, min(int(bins), m))
    order = np.argsort(curvature, kind="stable")
    which = np.empty(m, np.int64)
    which[order] = np.arange(m) * bins // m
    count = np.bincount(which, minlength=bins)
    mean_area = np.bincount(which, normalised, bins) / count
    mean_sq = np.bincount(which, normalised ** 2, bins) / count
    std_area = np.sqrt(np.maximum(mean_sq - mean_area ** 2, 0.0))
    if bins > 1:
        out["monotone_share"] = float(np.mean(np.diff(mean_area) < 0))
    if details:
        out["curvature_curve"] = {
            "curvature": (np.bincount(which, curvature, bins) / count).tolist(),
            "area_mean": mean_area.tolist(),
            "area_std": std_area.tolist(),
            "count": count.tolist(),
        }
    return out
