"""Loaders for mesh collections a user already has on disk: SHREC, ModelNet, Thingi10K, any folder.

Nothing is copied or modified; entries read the files in place and hash their bytes at load time.
Folders come from an argument or an environment variable: ``REMESHBENCH_SHREC``,
``REMESHBENCH_MODELNET`` (the ``ModelNet40`` folder or its parent), ``REMESHBENCH_THINGI10K``.
"""

from __future__ import annotations

import glob as _glob
import os
from pathlib import Path

from ..errors import InvalidInputError
from ..io import SUPPORTED_FORMATS
from .entries import MeshEntry, file_reader

__all__ = [
    "COLLECTION_ENV",
    "collection_root",
    "folder_entries",
    "shrec_entries",
    "modelnet_entries",
    "modelnet_root",
    "thingi10k_entries",
    "file_entry",
]

COLLECTION_ENV = {
    "shrec": "REMESHBENCH_SHREC",
    "modelnet": "REMESHBENCH_MODELNET",
    "thingi10k": "REMESHBENCH_THINGI10K",
}

LICENSES = {
    "shrec": "SHREC benchmark model (research use; see the SHREC track's terms)",
    "modelnet": "Princeton ModelNet (academic research use only; see modelnet.cs.princeton.edu)",
    "thingi10k": "Thingi10K file: its Thingiverse author's license (see Thingi10K metadata)",
    "folder": "user-supplied file (license unknown)",
}


def collection_root(kind: str, root=None):
    """The folder of collection ``kind``: ``root`` if given, else its environment variable, else None."""
    if root is not None:
        return Path(root).expanduser()
    env = os.environ.get(COLLECTION_ENV[kind])
    return Path(env).expanduser() if env else None


def _named_like_a_mesh(p: Path) -> bool:
    """``p`` has a mesh extension and is not a folder of meshes: a FIFO, socket, dangling link or
    empty directory named like a mesh is listed, so that the reader refuses it by name in the
    run's load failures instead of the file silently missing from the run."""
    if p.suffix.lower().lstrip(".") not in SUPPORTED_FORMATS:
        return False
    try:
        return not p.is_dir() or not any(q.is_file() for q in p.rglob("*"))
    except OSError:
        return True


def _mesh_files(root: Path):
    return sorted(p for p in root.rglob("*") if _named_like_a_mesh(p))


def file_entry(path, *, source="folder", mesh_id=None, description="") -> MeshEntry:
    path = Path(path)
    return MeshEntry(
        id=mesh_id or f"file:{path}", source=source, license=LICENSES.get(source, LICENSES["folder"]),
        reader=file_reader(path), description=description or str(path), tags=(source,), path=str(path),
    )  # fmt: skip


def folder_entries(path_or_glob, *, source: str = "folder") -> list:
    """Entries for every mesh file (obj/ply/off/stl) under a directory (recursively) or matching a glob.

    Ids are ``<source>/<path relative to the folder, without extension>`` (glob: relative to the
    glob's fixed leading directory), with the extension kept where two files would collide.

    Raises
    ------
    InvalidInputError
        The directory does not exist / the glob matches nothing.
    """
    text = str(path_or_glob)
    if any(c in text for c in "*?["):
        base = Path(text.split("*")[0].split("?")[0].split("[")[0])
        base = base if text.endswith(os.sep) or base.is_dir() else base.parent
        files = sorted(
            Path(p) for p in _glob.glob(os.path.expanduser(text), recursive=True)
            if _named_like_a_mesh(Path(p))
        )  # fmt: skip
        if not files:
            raise InvalidInputError(f"{text}: the glob matches no mesh files ({', '.join(SUPPORTED_FORMATS)})")
    else:
        base = Path(text).expanduser()
        if base.is_file():
            return [file_entry(base, source=source, mesh_id=f"{source}/{base.stem}")]
        if not base.is_dir():
            raise InvalidInputError(f"{base}: no such directory")
        files = _mesh_files(base)
    stems = {}
    for p in files:
        rel = p.relative_to(base) if p.is_relative_to(base) else Path(p.name)
        stems.setdefault(rel.with_suffix("").as_posix(), []).append((p, rel))
    entries = []
    for stem, items in stems.items():
        for p, rel in items:
            name = stem if len(items) == 1 else rel.as_posix()
            entries.append(file_entry(p, source=source, mesh_id=f"{source}/{name}"))
    return entries


def shrec_entries(root=None) -> list:
    """Every mesh file of a SHREC folder (OFF/OBJ/PLY, any layout); ids ``shrec/<relative stem>``."""
    r = collection_root("shrec", root)
    if r is None:
        raise InvalidInputError("no SHREC folder: pass root= or set REMESHBENCH_SHREC")
    return folder_entries(r, source="shrec")


def modelnet_root(root=None):
    """The ``ModelNet40``-like folder (holding ``<class>/<split>/``): ``root`` itself or its child."""
    r = collection_root("modelnet", root)
    if r is None:
        return None
    for cand in (r, r / "ModelNet40", r / "ModelNet10"):
        if cand.is_dir() and any((d / "test").is_dir() or (d / "train").is_dir() for d in cand.iterdir() if d.is_dir()):
            return cand
    return r


def modelnet_entries(root=None, *, classes=None, splits=("train", "test")) -> list:
    """ModelNet OFF files, ``<root>/<class>/<split>/<name>.off``; ids ``modelnet/<class>/<split>/<name>``.

    ModelNet's OFF files often have the counts on the header line (``OFF490 518 0``);
    :func:`remeshbench.io.read_mesh` accepts that and says so in the notes.
    """
    r = modelnet_root(root)
    if r is None:
        raise InvalidInputError("no ModelNet folder: pass root= or set REMESHBENCH_MODELNET")
    if not r.is_dir():
        raise InvalidInputError(f"{r}: no such directory")
    wanted = None if classes is None else set(classes)
    entries = []
    for cdir in sorted(d for d in r.iterdir() if d.is_dir()):
        if wanted is not None and cdir.name not in wanted:
            continue
        for split in splits:
            for p in sorted((cdir / split).glob("*.off")) if (cdir / split).is_dir() else []:
                entries.append(
                    file_entry(p, source="modelnet", mesh_id=f"modelnet/{cdir.name}/{split}/{p.stem}")
                )
    return entries


def thingi10k_entries(root=None) -> list:
    """Thingi10K raw files (``raw_meshes/<file id>.stl`` etc., any layout); ids ``thingi10k/<stem>``."""
    r = collection_root("thingi10k", root)
    if r is None:
        raise InvalidInputError("no Thingi10K folder: pass root= or set REMESHBENCH_THINGI10K")
    if (r / "raw_meshes").is_dir():
        r = r / "raw_meshes"
    return folder_entries(r, source="thingi10k")
