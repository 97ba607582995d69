"""Checksums of mesh files and arrays: what every loaded mesh, cached preparation and task key
is identified by."""

from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["file_sha256", "array_sha256"]


def file_sha256(path) -> str:
    """SHA-256 (hex) of a file's bytes, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def array_sha256(vertices, faces) -> str:
    """SHA-256 (hex) of a mesh's arrays: shapes, then little-endian float64 vertices, int64 faces.

    Identical for identical arrays on every platform, so a procedural mesh or a cleaned mesh can be
    compared across runs and machines.
    """
    V = np.ascontiguousarray(vertices, dtype="<f8")
    F = np.ascontiguousarray(faces, dtype="<i8")
    h = hashlib.sha256()
    h.update(f"V{V.shape}F{F.shape}".encode())
    h.update(V.tobytes())
    h.update(F.tobytes())
    return h.hexdigest()
