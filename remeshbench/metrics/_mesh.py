"""Coercion and checking of the meshes the metrics receive.

Every metric module takes ``(vertices, faces)`` arrays that went through :func:`as_arrays`; this is
the one place that knows about trimesh objects and the one place that decides what a broken mesh
is (:func:`problems`). Geometry and edges come from :mod:`remeshbench.mesh`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..mesh.geometry import face_areas

__all__ = ["as_arrays", "problems", "bad_vertices", "MAX_COORDINATE", "check_original"]


def as_arrays(mesh, *, what: str = "mesh"):
    """Return ``(vertices (n, 3) float64, faces (m, 3) int64)`` from a mesh-like object.

    Accepts a ``(vertices, faces)`` tuple/list, a :class:`trimesh.Trimesh`, or any object with
    ``.vertices`` and ``.faces``. Only shapes are checked here (a wrong shape cannot be
    interpreted at all); content problems (NaN, index range) are reported by :func:`problems`.

    Raises
    ------
    InvalidInputError
        The object is not mesh-like or its arrays do not have shape (n, 3) / (m, 3).
    """
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        vertices, faces = mesh.vertices, mesh.faces
    elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        vertices, faces = mesh
    else:
        raise InvalidInputError(f"{what}: expected a (vertices, faces) tuple or an object with "
                                f".vertices and .faces, got {type(mesh).__name__}")
    try:
        vertices = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what}: vertices are not numeric ({exc})") from None
    try:
        faces = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what}: faces are not a regular (m, 3) array ({exc})") from None
    if vertices.size == 0:
        vertices = vertices.reshape(0, 3)
    if faces.size == 0:
        faces = faces.reshape(0, 3)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise InvalidInputError(f"{what}: vertices must have shape (n, 3), got {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise InvalidInputError(f"{what}: faces must have shape (m, 3), got {faces.shape}")
    if faces.dtype.kind == "f":
        if not np.all(np.isfinite(faces)) or np.any(faces != np.round(faces)):
            raise InvalidInputError(f"{what}: face indices are not integers")
    elif faces.dtype.kind not in "iu":
        raise InvalidInputError(f"{what}: face indices have dtype {faces.dtype}, not integer")
    return vertices, faces.astype(np.int64, copy=False)


#: Largest coordinate magnitude the metrics accept: the closest-point search runs in float32,
#: where squared distances of larger values overflow.
MAX_COORDINATE = 1e18


def bad_vertices(vertices):
    """(n,) bool: vertices with a non-finite coordinate or one beyond :data:`MAX_COORDINATE`."""
    with np.errstate(invalid="ignore"):
        return ~np.all(np.abs(vertices) <= MAX_COORDINATE, axis=1)


def problems(vertices, faces) -> list[str]:
    """Content problems that make geometric metrics meaningless, as human-readable strings.

    Empty mesh, non-finite or huge coordinates (naming the first vertex), face indices out of range
    (naming the first face). An empty list means the mesh can be measured.
    """
    out = []
    if len(vertices) == 0 or len(faces) == 0:
        out.append(f"empty mesh ({len(vertices)} vertices, {len(faces)} faces)")
    bad_v = bad_vertices(vertices)
    if bad_v.any():
        out.append(f"{int(bad_v.sum())} vertices with non-finite or huge (> 1e18) coordinates "
                   f"(first: vertex {int(np.argmax(bad_v))})")
    if len(faces):
        bad_f = np.any((faces < 0) | (faces >= len(vertices)), axis=1)
        if bad_f.any():
            out.append(f"{int(bad_f.sum())} faces with indices outside [0, {len(vertices)}) "
                       f"(first: face {int(np.argmax(bad_f))})")
    return out


def check_original(mesh):
    """Coerce the ORIGINAL mesh and raise if it cannot serve as the reference.

    Raises
    ------
    InvalidInputError
        Not mesh-like, empty, non-finite coordinates, indices out of range, or zero total area.
    """
    vertices, faces = as_arrays(mesh, what="original")
    found = problems(vertices, faces)
    if found:
        raise InvalidInputError("original mesh: " + "; ".join(found))
    if not face_areas(vertices, faces).sum() > 0:
        raise InvalidInputError("original mesh: total surface area is zero")
    return vertices, faces
