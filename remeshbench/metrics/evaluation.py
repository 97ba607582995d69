"""One entry point: every metric of a remeshed mesh against its original, as one flat row."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..mesh.edges import unique_edges
from ..mesh.geometry import bbox_diagonal, face_areas, face_normals
from ._mesh import as_arrays, bad_vertices, check_original
from .curvature import DEFAULT_BINS, face_curvature, sensitivity, vertex_curvature
from .distance import DEFAULT_SAMPLES, Surface, distances
from .quality import quality
from ..results.metric_catalogue import METRICS
from .validity import DEFAULT_AREA_TOL, validity

__all__ = ["Reference", "evaluate"]


class Reference:
    """An original mesh prepared once for many evaluations: its closest-point structure, its
    Eq. 1 curvature field, unit face normals, bbox diagonal and Euler characteristic.

    Parameters
    ----------
    original : (vertices, faces) tuple, trimesh.Trimesh or object with .vertices/.faces

    Raises
    ------
    InvalidInputError
        The original is empty, has non-finite coordinates, indices out of range or zero area.
    """

    def __init__(self, original):
        self.vertices, self.faces = check_original(original)
        self.surface = Surface(self.vertices, self.faces)
        self.diagonal = bbox_diagonal(self.vertices)
        edges = unique_edges(self.faces)[0]
        self.curvature = vertex_curvature(self.vertices, self.faces, edges=edges)
        self.normals = face_normals(self.vertices, self.faces)
        used = np.zeros(len(self.vertices), bool)
        used[self.faces.ravel()] = True
        self.euler = int(used.sum() - len(edges) + len(self.faces))


def evaluate(original, remeshed, *, samples: int = DEFAULT_SAMPLES, seed: int = 0,
             target_vertices: int | None = None, bins: int = DEFAULT_BINS,
             curvature_mode: str = "barycentric", area_tol: float = DEFAULT_AREA_TOL,
             details: bool = False) -> dict:
    """All metrics of ``remeshed`` against ``original``, as a flat dict (one table row).

    Parameters
    ----------
    original : mesh-like or Reference
        ``(vertices (n, 3), faces (m, 3))``, a trimesh.Trimesh, an object with ``.vertices`` and
        ``.faces``, or a :class:`Reference` built once for many evaluations.
    remeshed : mesh-like
    samples : int
        Area-uniform samples per surface for the sampled distances (headline ``Hd``/``Md``).
    seed : int
        Seed of the samples; the same seed gives the same row.
    target_vertices : int, optional
        Vertex count that was asked for.
    bins : int
        Equal-count curvature bins of the curvature-sensitivity curve.
    curvature_mode : {"barycentric", "nearest"}
        How the original's per-vertex curvature is read at a closest point.
    area_tol : float
        Relative area under which a face counts as degenerate.
    details : bool
        Also return the non-scalar entries ``angle_histogram``, ``valence_histogram`` and
        ``curvature_curve``.

    Returns
    -------
    dict
        Every key of :data:`remeshbench.metrics.METRICS`. A broken remesh (empty, non-finite
        coordinates, indices out of range) still gets a row: the validity fields say what is wrong,
        the fields that cannot be computed are NaN and ``reason`` says why. Never raises for a bad
        remesh.

    Raises
    ------
    InvalidInputError
        The ORIGINAL is unusable (see :class:`Reference`).
    """
    ref = original if isinstance(original, Reference) else Reference(original)
    row = {name: float("nan") for name in METRICS}
    row["euler_original"] = ref.euler
    row["target_vertices"] = float("nan") if target_vertices is None else int(target_vertices)
    reasons = []

    try:
        vertices, faces = as_arrays(remeshed, what="remeshed")
    except InvalidInputError as exc:
        row["reason"] = str(exc)
        return row
    topology_ok, geometry_ok = _measurable(vertices, faces, row, reasons)
    hit = None
    if geometry_ok:
        _guarded(reasons, "distance", lambda: row.update(distances(
            ref.surface, Surface(vertices, faces), samples=samples, seed=seed,
            diagonal=ref.diagonal)))
        _guarded(reasons, "quality", lambda: row.update(quality(vertices, faces,
                                                                details=details)))

        def closest_of_centroids():
            nonlocal hit
            _, face, bary = ref.surface.closest(vertices[faces].mean(axis=1))
            hit = face, bary
            curv = face_curvature(ref.curvature, ref.faces, face, bary, curvature_mode)
            row.update(sensitivity(curv, face_areas(vertices, faces), bins=bins,
                                   details=details))

        _guarded(reasons, "curvature", closest_of_centroids)
    if topology_ok:
        normals = ref.normals[hit[0]] if hit is not None else None
        _guarded(reasons, "validity", lambda: row.update(validity(
            vertices, faces, reference_normals=normals, target_vertices=target_vertices,
            area_tol=area_tol)))
        if not np.isnan(row["euler"]):
            row["euler_kept"] = bool(row["euler"] == ref.euler)
    row["reason"] = "; ".join(reasons)
    return row


def _measurable(vertices, faces, row, reasons) -> tuple[bool, bool]:
    """Whether the topology and the geometry of a remeshed mesh can be measured; fills the
    counts of what is broken (``vertices``, ``faces``, ``nan_vertices``, ``bad_index_faces``)
    into ``row`` and says why in ``reasons``."""
    row["vertices"], row["faces"] = len(vertices), len(faces)
    nan_v = bad_vertices(vertices)
    bad_f = np.any((faces < 0) | (faces >= len(vertices)), axis=1)
    row["nan_vertices"], row["bad_index_faces"] = int(nan_v.sum()), int(bad_f.sum())
    if len(vertices) == 0 or len(faces) == 0:
        reasons.append(f"empty mesh ({len(vertices)} vertices, {len(faces)} faces)")
    if bad_f.any():
        reasons.append(f"{int(bad_f.sum())} faces with indices outside [0, {len(vertices)}) "
                       f"(first: face {int(np.argmax(bad_f))}); topology not computed")
    if nan_v.any():
        reasons.append(f"{int(nan_v.sum())} vertices with non-finite or huge (> 1e18) coordinates "
                       f"(first: vertex {int(np.argmax(nan_v))}); geometry not computed")
    topology_ok = len(faces) > 0 and not bad_f.any()
    geometry_ok = topology_ok and not nan_v.any()
    if geometry_ok and not face_areas(vertices, faces).sum() > 0:
        reasons.append("total surface area is zero; geometry not computed")
        geometry_ok = False
    return topology_ok, geometry_ok


def _guarded(reasons, family, fn):
    """Run one metric family; a failure becomes a ``reason`` entry instead of an exception."""
    try:
        fn()
    except Exception as exc:  # noqa: BLE001 -- a bad remesh must still produce a row
        reasons.append(f"{family} failed: {type(exc).__name__}: {exc}")
