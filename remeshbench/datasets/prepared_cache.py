"""A cache of prepared meshes, keyed by the checksum of the file's bytes and the preparation options.

Preparing the ``real`` suite parses and repairs ~60 files; the second time, each mesh is one file
hash plus one ``.npz`` read. Layout: ``<cache_dir>/prepared/<key>.npz`` (arrays: ``vertices``,
``faces``, ``vertex_map``) and ``<key>.json`` (cleaning report, topologies, preparation record),
where ``key`` = SHA-256 of (bytes checksum, preparation options, :data:`~.prepare.PREPARE_VERSION`).
A cached mesh whose arrays no longer hash to the recorded ``sha256_after`` is ignored and rebuilt.
Bytes that are no surface mesh (a point cloud) get a ``{"failure": ...}`` record instead.
Set ``REMESHBENCH_NO_PREPARED_CACHE=1`` (or pass ``cache=False`` to ``MeshEntry.load``) to bypass it.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .cache import cache_dir
from .checksums import array_sha256
from .prepare import PREPARE_VERSION

__all__ = ["prepared_dir", "cache_key", "read", "read_meta", "write", "write_failure", "enabled"]


def enabled() -> bool:
    return os.environ.get("REMESHBENCH_NO_PREPARED_CACHE", "") in ("", "0")


def prepared_dir() -> Path:
    return cache_dir() / "prepared"


def cache_key(sha256_bytes: str, options: dict) -> str:
    text = json.dumps({"sha256_bytes": sha256_bytes, "options": options, "version": PREPARE_VERSION},
                      sort_keys=True, default=str)  # fmt: skip
    return hashlib.sha256(text.encode()).hexdigest()


def read_meta(key: str):
    """The JSON record of a cached mesh, or None."""
    p = prepared_dir() / f"{key}.json"
    try:
        return json.loads(p.read_text())
    except (OSError, ValueError):
        return None


def write_failure(key: str, problem: str) -> bool:
    """Record that these bytes are not a loadable surface mesh (``{"failure": problem}``), so that a
    suite's rules need not parse them again; :func:`read` ignores such records."""
    d = prepared_dir()
    try:
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f".{key}.{os.getpid()}.json"
        tmp.write_text(json.dumps({"failure": problem}))
        os.replace(tmp, d / f"{key}.json")
        return True
    except OSError:
        return False


def read(key: str):
    """(vertices, faces, vertex_map, meta) of a cached prepared mesh, or None (absent or corrupt)."""
    meta = read_meta(key)
    if meta is None or "failure" in meta:
        return None
    try:
        with np.load(prepared_dir() / f"{key}.npz") as data:
            V, F, vmap = data["vertices"], data["faces"], data["vertex_map"]
    except (OSError, ValueError, KeyError):
        return None
    if array_sha256(V, F) != meta.get("preparation", {}).get("sha256_after"):
        return None  # corrupted or edited: rebuild
    return V, F, vmap, meta


def write(key: str, vertices, faces, vertex_map, meta: dict) -> bool:
    """Store a prepared mesh; False when the cache cannot be written (the caller goes on without)."""
    d = prepared_dir()
    try:
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f".{key}.{os.getpid()}.npz"
        np.savez(tmp, vertices=vertices, faces=faces, vertex_map=vertex_map)
        os.replace(tmp, d / f"{key}.npz")
        tmpj = d / f".{key}.{os.getpid()}.json"
        tmpj.write_text(json.dumps(meta, default=str))
        os.replace(tmpj, d / f"{key}.json")  # written last: a record means the arrays are there
        return True
    except OSError:
        return False
