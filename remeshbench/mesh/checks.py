"""Validation and cleaning of triangle-mesh input at the boundary of a method (our C++ core, and
our point-relaxation remeshers, which clean as the core does).

Validation raises :class:`~remeshbench.errors.InvalidInputError` naming the problem and where
(which face, which vertex); cleaning is explicit and returns a report of what it changed, so that
nothing is silently altered. Manifoldness is checked afterwards by the core (it needs the
halfedge structure) and raises :class:`~remeshbench.errors.TopologyError`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from .cleaning import clean

__all__ = ["validate_mesh", "clean_mesh"]

_INT32_MAX = np.iinfo(np.int32).max


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


# Squared edge lengths and cross products of coordinates beyond this overflow float64 (1e308)
# long before a mesh this large means anything; such input is rejected, not silently degenerate.
MAX_COORDINATE = 1e100


def validate_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """Check shapes, dtypes, finiteness and index range; return contiguous core arrays.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions; any real dtype.
    faces : (m, 3) int
        Triangle vertex indices; any integer dtype (or integral floats).

    Returns
    -------
    vertices : (n, 3) float64, C-contiguous
    faces : (m, 3) int32, C-contiguous

    Raises
    ------
    InvalidInputError
        Empty mesh, wrong shape (including polygons), non-finite coordinates or coordinates
        beyond :data:`MAX_COORDINATE`, non-integer,
        negative or out-of-range indices, too many vertices for 32-bit indices.
    """
    try:
        v = np.asarray(vertices)
    except Exception as exc:  # ragged nested lists and the like
        raise InvalidInputError(f"vertices cannot be read as an array: {exc}") from None
    try:
        f = np.asarray(faces)
    except Exception as exc:
        raise InvalidInputError(
            f"faces cannot be read as an array ({exc}); polygons of mixed sizes must be "
            "triangulated first") from None
    if v.dtype == object or f.dtype == object:
        raise InvalidInputError("vertices and faces must be numeric arrays (got ragged/object "
                                "data; polygons of mixed sizes must be triangulated first)")
    if v.size == 0 or v.shape[0] == 0:
        raise InvalidInputError("empty mesh: no vertices")
    if v.ndim != 2 or v.shape[1] != 3:
        raise InvalidInputError(f"vertices must have shape (n, 3), got {v.shape}")
    if f.size == 0:
        raise InvalidInputError("empty mesh: no faces")
    if f.ndim != 2 or f.shape[1] != 3:
        hint = "; polygons must be triangulated first" if f.ndim == 2 and f.shape[1] > 3 else ""
        raise InvalidInputError(f"faces must have shape (m, 3) (triangles), got {f.shape}{hint}")
    if not np.issubdtype(v.dtype, np.number) or np.issubdtype(v.dtype, np.complexfloating):
        raise InvalidInputError(f"vertices must be real numbers, got dtype {v.dtype}")
    v = np.ascontiguousarray(v, dtype=np.float64)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = _first(bad)
        raise InvalidInputError(
            f"{int(bad.sum())} vertices have NaN or infinite coordinates (first: vertex {i} = "
            f"{v[i].tolist()})")
    huge = (np.abs(v) > MAX_COORDINATE).any(axis=1)
    if huge.any():
        i = _first(huge)
        raise InvalidInputError(
            f"{int(huge.sum())} vertices have coordinates beyond {MAX_COORDINATE:g} (first: vertex "
            f"{i} = {v[i].tolist()}): squared lengths and areas would overflow; rescale the mesh")
    if np.issubdtype(f.dtype, np.floating):
        if not np.isfinite(f).all() or not (f == np.round(f)).all():
            raise InvalidInputError("face indices must be integers (got non-integral values)")
    elif not np.issubdtype(f.dtype, np.integer) or f.dtype == np.bool_:
        raise InvalidInputError(f"face indices must be integers, got dtype {f.dtype}")
    n = v.shape[0]
    if n > _INT32_MAX:
        raise InvalidInputError(f"{n} vertices exceed the core's 32-bit index range")
    fi = f.astype(np.int64)
    neg = (fi < 0).any(axis=1)
    if neg.any():
        i = _first(neg)
        raise InvalidInputError(f"face {i} has a negative vertex index: {fi[i].tolist()}")
    big = (fi >= n).any(axis=1)
    if big.any():
        i = _first(big)
        raise InvalidInputError(
            f"face {i} has vertex index {int(fi[i].max())} out of range for {n} vertices")
    return v, np.ascontiguousarray(fi, dtype=np.int32)


def clean_mesh(vertices: np.ndarray, faces: np.ndarray, *, area_eps: float = 1e-14):
    """Merge duplicate vertices, drop degenerate and duplicate faces and unreferenced vertices.

    :func:`remeshbench.mesh.cleaning.clean` with zero-area faces dropped (the core cannot
    orient them), reported in the remesher's ``info["cleaning"]`` vocabulary.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int32
        As returned by :func:`validate_mesh`.
    area_eps : float
        A face is zero-area when twice its area is at most ``area_eps`` times its longest edge
        squared (scale-free: a sliver that is merely thin is kept).

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int32
    report : dict
        ``duplicate_vertices``, ``repeated_index_faces``, ``zero_area_faces``,
        ``duplicate_faces``, ``unreferenced_vertices`` (counts), and ``vertex_map`` : (n,) int64,
        the cleaned index of every input vertex (-1 if dropped).

    Raises
    ------
    InvalidInputError
        When no face survives cleaning (all degenerate).
    """
    v, f, rep = clean(vertices, faces, drop_zero_area=True, zero_area_eps=area_eps)
    if len(f) == 0:
        raise InvalidInputError(f"all {len(faces)} faces are degenerate (repeated vertices or "
                                "zero area)")
    report = {
        "duplicate_vertices": rep.merged_vertices,
        "repeated_index_faces": rep.degenerate_faces,
        "zero_area_faces": rep.zero_area_faces_dropped,
        "duplicate_faces": rep.duplicate_faces,
        "unreferenced_vertices": rep.unreferenced_vertices,
        "vertex_map": rep.vertex_map,
    }
    return np.ascontiguousarray(v), np.ascontiguousarray(f, dtype=np.int32), report

