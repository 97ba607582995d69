"""What a picture of a mesh is coloured by: one scalar per face, on one scale per model.

- ``plain``: no colour map;
- ``quality``: triangle quality Q (paper Eq. 9) per face, on [0, 1] (red = sliver);
- ``area``: face area over the mesh's mean face area, log scale [1/10, 10] (how adaptive the
  sizing is: small faces where the surface bends);
- ``curvature``: the original's Eq. 1 field (the largest normal angle in a vertex's 1-ring,
  radians) read at each face's centroid's closest point on the original, as the curvature
  sensitivity metric (Figure 12) reads it, so every method is shown the same field (beside the
  ``area`` map it shows whether small faces sit where the surface bends); on a scale from 0 to
  the original's 98th percentile. Without an original (``remeshbench show`` of a lone file) it
  is the mesh's own Eq. 1, the mean of a face's three vertices.

The same values as the metrics (``remeshbench.metrics``): the maps never compute quality or
curvature their own way.
"""

from __future__ import annotations

import numpy as np

from ..mesh.geometry import face_areas
from ..metrics.curvature import face_curvature, vertex_curvature
from ..metrics.quality import triangle_quality
from .render import ColorMap

__all__ = ["MAPS", "MAP_TITLES", "face_values", "colormap", "model_scale"]

#: The colour maps of the gallery, in toggle order.
MAPS = ("plain", "quality", "area", "curvature")
MAP_TITLES = {"plain": "plain", "quality": "quality Q", "area": "face area",
              "curvature": "curvature (Eq. 1)"}


def face_values(kind: str, vertices, faces, reference=None):
    """``(m,)`` float per face for map ``kind`` (None for ``plain``).

    Parameters
    ----------
    kind : str
        One of :data:`MAPS`.
    vertices : (n, 3) float
    faces : (m, 3) int
    reference : remeshbench.metrics.Reference, optional
        The original (``curvature`` reads its field; without it, the mesh's own).

    Raises
    ------
    ValueError
        Unknown ``kind``.
    """
    faces = np.asarray(faces, dtype=np.int64)
    if kind == "plain":
        return None
    if kind == "quality":
        return triangle_quality(vertices, faces)
    if kind == "area":
        area = face_areas(vertices, faces)
        mean = area.mean() if len(area) else 0.0
        return area / mean if mean > 0 else np.ones_like(area)
    if kind == "curvature":
        if reference is None:
            return vertex_curvature(vertices, faces)[faces].mean(axis=1)
        _, face, bary = reference.surface.closest(np.asarray(vertices)[faces].mean(axis=1))
        return face_curvature(reference.curvature, reference.faces, face, bary)
    raise ValueError(f"unknown colour map {kind!r}; known: {', '.join(MAPS)}")


def model_scale(reference) -> float:
    """The top of a model's curvature scale: the 98th percentile of its original's field over
    its faces (a few sharp corners would otherwise wash out every other colour).

    Parameters
    ----------
    reference : remeshbench.metrics.Reference
        The original.
    """
    values = reference.curvature[reference.faces].mean(axis=1)
    top = float(np.percentile(values, 98)) if len(values) else 0.0
    return top if top > 1e-6 else float(np.pi)


def colormap(kind: str, curvature_top: float = np.pi) -> ColorMap | None:
    """The colour map of ``kind`` (None for ``plain``); ``curvature_top`` from
    :func:`model_scale`."""
    if kind == "plain":
        return None
    if kind == "quality":
        return ColorMap("RdYlGn", 0.0, 1.0, title="triangle quality Q")
    if kind == "area":
        return ColorMap("PuOr_r", 0.1, 10.0, log=True, title="face area / mean face area")
    if kind == "curvature":
        return ColorMap("YlOrRd", 0.0, curvature_top, title="curvature, Eq. 1 (rad)")
    raise ValueError(f"unknown colour map {kind!r}; known: {', '.join(MAPS)}")
