"""Meshes from Debian packages, installed on request into a user cache (no system change).

``install("cgal")`` runs ``apt-get download libcgal-demo`` into the cache, unpacks the .deb with
``dpkg-deb -x`` inside the cache, extracts the meshes it wants (CGAL: ``data/meshes/*`` from
``usr/share/doc/libcgal-dev/data.tar.gz``; glmark2: ``models/bunny.obj``), and writes a
``manifest.json`` with the SHA-256 of every extracted file. Loading an installed mesh verifies its
bytes against that manifest (:class:`~remeshbench.errors.ChecksumError` on a mismatch).

The cache is ``$REMESHBENCH_CACHE`` or ``~/.cache/remeshbench``; a source lives in
``<cache>/debian/<name>/`` (``manifest.json``, ``files/``).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import shutil
import subprocess
import tarfile
import tempfile
from pathlib import Path, PurePosixPath

from ..errors import ChecksumError, InvalidInputError, MeshFileError
from ..io import SUPPORTED_FORMATS, read_mesh
from .cache import cache_dir
from .checksums import file_sha256
from .entries import DatasetUnavailableError, MeshEntry, RawMesh

__all__ = [
    "DEBIAN_SOURCES",
    "install",
    "install_from_deb",
    "installed_manifest",
    "debian_entries",
    "source_dir",
]

DEBIAN_SOURCES = {
    "cgal": {
        "package": "libcgal-demo",
        "archive": "usr/share/doc/libcgal-dev/data.tar.gz",  # a tarball inside the .deb
        "prefix": "data/meshes/",  # members of that tarball to keep
        "license": "CGAL demo data from Debian's libcgal-demo (CC0 unless a file says otherwise)",
        "description": "CGAL's test meshes: organic scans, CAD parts with creases and slivers, open "
        "and high-genus ones",
    },
    "glmark2": {
        "package": "glmark2-data",
        "files": {"usr/share/glmark2/models/bunny.obj": "bunny.obj"},  # path in the .deb -> name
        "license": "Stanford bunny as shipped in Debian's glmark2-data (GPL-3+ per its copyright)",
        "description": "glmark2's closed Stanford bunny",
    },
}


def source_dir(name: str, cache=None) -> Path:
    return (Path(cache) if cache is not None else cache_dir()) / "debian" / name


def _spec(name: str) -> dict:
    if name not in DEBIAN_SOURCES:
        raise InvalidInputError(f"unknown installable source {name!r} (known: {', '.join(DEBIAN_SOURCES)})")
    return DEBIAN_SOURCES[name]


def _run(cmd, cwd=None, timeout=600):
    if shutil.which(cmd[0]) is None:
        raise DatasetUnavailableError(f"'{cmd[0]}' not found: installing Debian data needs apt/dpkg")
    try:
        res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise DatasetUnavailableError(f"{' '.join(cmd)} timed out after {timeout} s")
    if res.returncode != 0:
        raise DatasetUnavailableError(
            f"{' '.join(cmd)} failed (exit {res.returncode}): {(res.stderr or res.stdout).strip()[-400:]}"
        )
    return res.stdout


def install(name: str, *, cache=None, log=None) -> dict:
    """Download the Debian package of source ``name`` and install its meshes into the cache.

    Parameters
    ----------
    name : {"cgal", "glmark2"}
    cache : path, optional
        Defaults to :func:`cache_dir`.
    log : callable(str), optional
        Progress messages.

    Returns
    -------
    dict
        The manifest written (``files``: relative path -> ``{"sha256", "bytes"}``).

    Raises
    ------
    DatasetUnavailableError
        apt-get/dpkg-deb missing or failing (e.g. no network).
    """
    spec = _spec(name)
    root = Path(cache) if cache is not None else cache_dir()
    dl = root / "debian" / "_downloads"
    dl.mkdir(parents=True, exist_ok=True)
    if log:
        log(f"apt-get download {spec['package']} into {dl}")
    before = set(dl.glob("*.deb"))
    _run(["apt-get", "download", spec["package"]], cwd=dl)
    debs = sorted(set(dl.glob(f"{spec['package']}_*.deb")) - before) or sorted(
        dl.glob(f"{spec['package']}_*.deb"), key=lambda p: p.stat().st_mtime
    )
    if not debs:
        raise DatasetUnavailableError(f"apt-get download {spec['package']} produced no .deb in {dl}")
    manifest = install_from_deb(name, debs[-1], cache=root, log=log)
    debs[-1].unlink()  # the extracted files and their checksums are what we keep
    return manifest


def install_from_deb(name: str, deb, *, cache=None, log=None) -> dict:
    """Install source ``name`` from an already downloaded .deb (what :func:`install` does offline).

    Unpacks into a temporary directory inside the cache, copies only the wanted mesh files into
    ``<cache>/debian/<name>/files``, records their SHA-256 in ``manifest.json`` and replaces any
    previous install only when everything succeeded.
    """
    spec = _spec(name)
    deb = Path(deb)
    if not deb.is_file():
        raise DatasetUnavailableError(f"{deb}: no such .deb")
    dest = source_dir(name, cache)
    dest.parent.mkdir(parents=True, exist_ok=True)
    version = _run(["dpkg-deb", "-f", str(deb), "Version"]).strip()
    with tempfile.TemporaryDirectory(dir=dest.parent, prefix=f".{name}-") as tmp:
        tmp = Path(tmp)
        _run(["dpkg-deb", "-x", str(deb), str(tmp / "root")])
        out = tmp / "new" / "files"
        out.mkdir(parents=True)
        if "archive" in spec:
            _extract_tar_members(tmp / "root" / spec["archive"], spec["prefix"], out, deb)
        for src, target in spec.get("files", {}).items():
            p = tmp / "root" / src
            if not p.is_file():
                raise DatasetUnavailableError(f"{deb}: does not contain {src}")
            shutil.copyfile(p, out / target)
        files = {
            p.relative_to(out).as_posix(): {"sha256": file_sha256(p), "bytes": p.stat().st_size}
            for p in sorted(out.rglob("*"))
            if p.is_file()
        }
        if not files:
            raise DatasetUnavailableError(f"{deb}: no mesh files found for source {name!r}")
        manifest = {
            "source": name,
            "package": spec["package"],
            "version": version,
            "deb": deb.name,
            "deb_sha256": file_sha256(deb),
            "installed_at": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "license": spec["license"],
            "files": files,
        }
        (tmp / "new" / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True))
        if dest.exists():
            shutil.rmtree(dest)
        os.replace(tmp / "new", dest)
    if log:
        log(f"installed {len(files)} files of {spec['package']} {version} into {dest}")
    return manifest


def _extract_tar_members(archive: Path, prefix: str, out: Path, deb: Path) -> None:
    if not archive.is_file():
        raise DatasetUnavailableError(f"{deb}: does not contain {archive.name}")
    try:
        with tarfile.open(archive) as tar:
            for member in tar:
                name = PurePosixPath(member.name)
                if not member.isfile() or not member.name.startswith(prefix):
                    continue
                rel = PurePosixPath(member.name[len(prefix) :])
                if name.is_absolute() or ".." in name.parts or not rel.parts:
                    continue  # never write outside the cache
                if rel.suffix.lower().lstrip(".") not in SUPPORTED_FORMATS:
                    continue
                target = out.joinpath(*rel.parts)
                target.parent.mkdir(parents=True, exist_ok=True)
                with tar.extractfile(member) as src, open(target, "wb") as dst:
                    shutil.copyfileobj(src, dst)
    except tarfile.TarError as exc:
        raise DatasetUnavailableError(f"{archive}: unreadable tarball: {exc}") from exc


def installed_manifest(name: str, cache=None):
    """The manifest of an installed source, or None when it is not installed."""
    p = source_dir(name, cache) / "manifest.json"
    if not p.is_file():
        return None
    try:
        return json.loads(p.read_text())
    except (OSError, ValueError):
        return None


def _verified_reader(path: Path, sha256: str, mesh_id: str):
    def read() -> RawMesh:
        if not path.is_file():
            raise MeshFileError(path, "installed file is missing (reinstall the source)")
        actual = file_sha256(path)
        if actual != sha256:
            raise ChecksumError(
                f"{mesh_id}: {path}: SHA-256 {actual} differs from the install manifest's {sha256} "
                "(file changed after install; reinstall the source)"
            )
        m = read_mesh(path)
        return RawMesh(m.vertices, m.faces, actual, str(path), m.notes + ["SHA-256 verified against the install manifest"])

    return read


def _ids_for(paths) -> dict:
    """rel path -> id suffix: the path without extension, with it where two files would collide."""
    stems = {}
    for rel in paths:
        stems.setdefault(str(PurePosixPath(rel).with_suffix("")), []).append(rel)
    out = {}
    for stem, rels in stems.items():
        for rel in rels:
            out[rel] = stem if len(rels) == 1 else rel
    return out


def debian_entries(name: str, cache=None) -> list:
    """Entries for every file of an installed source; [] when it is not installed."""
    spec = _spec(name)
    manifest = installed_manifest(name, cache)
    if manifest is None:
        return []
    base = source_dir(name, cache) / "files"
    ids = _ids_for(manifest["files"])
    entries = []
    for rel, meta in sorted(manifest["files"].items()):
        mesh_id = f"{name}/{ids[rel]}"
        entries.append(
            MeshEntry(
                id=mesh_id, source=name, license=spec["license"],
                reader=_verified_reader(base / rel, meta["sha256"], mesh_id),
                description=f"{rel} from {manifest['package']} {manifest['version']}",
                tags=("debian",), expected_sha256=meta["sha256"], path=str(base / rel),
                checksum_origin="the install manifest",
            )  # fmt: skip
        )
    return entries


def not_installed_reason(name: str) -> str:
    return f"source {name!r} is not installed: run `remeshbench datasets install {name}`"
