"""Third-party methods by duck typing: what the worker needs from any adapter object.

A plug-in registered under the entry-point group ``remeshbench.methods`` may be a plain class
that never imports remeshbench (docs/plugins.md): ``Class(**params)`` has
``remesh(vertices, faces, target_vertices=...)`` returning ``(vertices, faces, info)`` (or
``(vertices, faces)``) or an object with ``.vertices``, ``.faces`` and optionally ``.info``;
optionally ``version`` (a string or a callable) and ``available()``. These helpers read that
contract and check what comes back, so that garbage becomes an ``invalid_output`` status with a
clear message instead of a traceback in the runner.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError, InvalidOutputError
from ..mesh.checks import validate_mesh
from ._tools import distribution_version
from .base import MethodInfo

__all__ = ["method_version", "remesh_output", "checked_mesh"]


def method_version(method, info: MethodInfo | None = None) -> str:
    """Version of what runs: the adapter's ``version`` (callable or string), else the version of
    ``info.distribution`` (for a plug-in: the distribution that registered the entry point)."""
    version = getattr(method, "version", None)
    try:
        value = version() if callable(version) else version
    except Exception as exc:  # a broken version() must not lose the run
        value = f"unknown ({type(exc).__name__})"
    if value:
        return str(value)
    if info is not None and info.distribution:
        return distribution_version(info.distribution)
    return ""


def checked_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices (n, 3) float64, faces (m, 3) int64)`` of a method's output, or
    :class:`~remeshbench.errors.InvalidOutputError` naming what is wrong (shape, dtype, NaN,
    index range, empty)."""
    try:
        v, f = validate_mesh(vertices, faces)
    except InvalidInputError as exc:
        raise InvalidOutputError(f"the method returned an invalid mesh: {exc}") from None
    return v, f.astype(np.int64)


def remesh_output(result) -> tuple[np.ndarray, np.ndarray, dict]:
    """Read a ``remesh`` return value (tuple or object) into checked arrays and an info dict.

    Raises
    ------
    InvalidOutputError
        Not a ``(vertices, faces[, info])`` tuple nor an object with ``vertices`` and
        ``faces``; or the mesh fails :func:`checked_mesh`; or ``info`` is not a dict.
    """
    if isinstance(result, (tuple, list)) and len(result) in (2, 3):
        vertices, faces = result[0], result[1]
        info = result[2] if len(result) == 3 else {}
    elif hasattr(result, "vertices") and hasattr(result, "faces"):
        vertices, faces = result.vertices, result.faces
        info = getattr(result, "info", None) or {}
    else:
        raise InvalidOutputError(
            f"the method returned {type(result).__name__}; expected (vertices, faces, info) or "
            "an object with .vertices and .faces")
    if info is None:
        info = {}
    if not isinstance(info, dict):
        raise InvalidOutputError(f"the method's info is a {type(info).__name__}, not a dict")
    v, f = checked_mesh(vertices, faces)
    return v, f, info
