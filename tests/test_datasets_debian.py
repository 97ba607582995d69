"""Debian data sources, offline: a small .deb built here with ``dpkg-deb -b`` stands in for the real one."""

import io
import json
import shutil
import subprocess
import tarfile

import numpy as np
import pytest

from remeshbench import datasets
from remeshbench.datasets import debian
from remeshbench.errors import ChecksumError, MeshFileError
from remeshbench.io import write_mesh

pytestmark = pytest.mark.skipif(shutil.which("dpkg-deb") is None, reason="dpkg-deb not installed")

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def build_deb(tmp_path, package, files: dict):
    """files: path inside the package -> bytes. Returns the .deb path."""
    root = tmp_path / f"{package}-src"
    (root / "DEBIAN").mkdir(parents=True)
    (root / "DEBIAN" / "control").write_text(
        f"Package: {package}\nVersion: 9.9-1\nArchitecture: all\nMaintainer: test <t@example.org>\n"
        "Description: test package\n"
    )
    for rel, data in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
    deb = tmp_path / f"{package}_9.9-1_all.deb"
    subprocess.run(["dpkg-deb", "--root-owner-group", "-b", str(root), str(deb)], check=True, capture_output=True)
    return deb


def mesh_bytes(tmp_path, name):
    p = write_mesh(tmp_path / "src" / name, V, F)
    return p.read_bytes()


def cgal_deb(tmp_path):
    buf = io.BytesIO()
    members = {
        "data/meshes/tetra.off": mesh_bytes(tmp_path, "tetra.off"),
        "data/meshes/sphere.off": mesh_bytes(tmp_path, "sphere.off"),
        "data/meshes/sphere.stl": mesh_bytes(tmp_path, "sphere.stl"),
        "data/meshes/README.txt": b"not a mesh",
        "data/points/cloud.off": mesh_bytes(tmp_path, "cloud.off"),  # outside the prefix
        "data/meshes/../../evil.off": b"OFF\n",  # must never be written outside the cache
    }
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for name, data in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return build_deb(tmp_path, "libcgal-demo", {"usr/share/doc/libcgal-dev/data.tar.gz": buf.getvalue()})


def test_install_cgal_from_deb_writes_manifest_and_loads(tmp_path):
    cache = tmp_path / "cache"
    manifest = datasets.install_from_deb("cgal", cgal_deb(tmp_path), cache=cache)
    assert set(manifest["files"]) == {"tetra.off", "sphere.off", "sphere.stl"}
    assert manifest["version"] == "9.9-1" and manifest["package"] == "libcgal-demo"
    on_disk = json.loads((cache / "debian" / "cgal" / "manifest.json").read_text())
    assert on_disk["files"]["tetra.off"]["sha256"] == datasets.file_sha256(cache / "debian" / "cgal" / "files" / "tetra.off")
    assert not (tmp_path / "evil.off").exists() and not list(cache.rglob("evil.off"))
    suite = datasets.suite("cgal", cache=cache)
    assert suite.ids() == ["cgal/sphere.off", "cgal/sphere.stl", "cgal/tetra"]  # colliding stems keep the extension
    meshes, failures = suite.load()
    assert not failures and all(m.topology["genus"] == 0 for m in meshes)
    assert any("verified against the install manifest" in n for n in meshes[0].notes)
    assert datasets.get("cgal/tetra", cache=cache).load().topology["vertices"] == 4


def test_checksum_mismatch_reported(tmp_path):
    cache = tmp_path / "cache"
    datasets.install_from_deb("cgal", cgal_deb(tmp_path), cache=cache)
    target = cache / "debian" / "cgal" / "files" / "tetra.off"
    target.write_text(target.read_text().replace("0.0", "0.5", 1))
    with pytest.raises(ChecksumError, match="tetra.off.*differs from the install manifest"):
        datasets.get("cgal/tetra", cache=cache).load()
    meshes, failures = datasets.suite("cgal", cache=cache).load()
    assert [f.id for f in failures] == ["cgal/tetra"] and failures[0].error == "ChecksumError"
    assert len(meshes) == 2
    target.unlink()
    with pytest.raises(MeshFileError, match="missing"):
        datasets.get("cgal/tetra", cache=cache).load()


def test_install_glmark2_from_deb_and_reinstall_replaces(tmp_path):
    cache = tmp_path / "cache"
    deb = build_deb(tmp_path, "glmark2-data", {
        "usr/share/glmark2/models/bunny.obj": mesh_bytes(tmp_path, "bunny.obj"),
        "usr/share/glmark2/models/cat.3ds": b"\x00\x01",
    })  # fmt: skip
    m1 = datasets.install_from_deb("glmark2", deb, cache=cache)
    assert list(m1["files"]) == ["bunny.obj"]
    m2 = datasets.install_from_deb("glmark2", deb, cache=cache)
    assert m2["files"] == m1["files"]
    assert [e.id for e in datasets.suite("glmark2", cache=cache).entries] == ["glmark2/bunny"]


def test_not_installed_is_reported(tmp_path):
    cache = tmp_path / "empty-cache"
    suite = datasets.suite("cgal", cache=cache)
    meshes, failures = suite.load()
    assert meshes == [] and "datasets install cgal" in failures[0].reason
    entry = datasets.get("cgal/elephant", cache=cache)
    assert not entry.available and "not installed" in entry.unavailable


def test_wrong_deb_and_env_cache(tmp_path, monkeypatch):
    deb = build_deb(tmp_path, "libcgal-demo", {"usr/share/doc/other.txt": b"x"})
    with pytest.raises(datasets.DatasetUnavailableError, match="does not contain"):
        datasets.install_from_deb("cgal", deb, cache=tmp_path / "c")
    assert not (tmp_path / "c" / "debian" / "cgal").exists()  # nothing half-installed
    monkeypatch.setenv("REMESHBENCH_CACHE", str(tmp_path / "envcache"))
    assert debian.cache_dir() == tmp_path / "envcache"


@pytest.mark.slow
def test_real_installed_sources_load_if_present():
    """When `remeshbench datasets install cgal/glmark2` was run on this machine, every file loads
    (CGAL's b9.ply is a point cloud: reported, not raised)."""
    if debian.installed_manifest("cgal") is None and debian.installed_manifest("glmark2") is None:
        pytest.skip("no Debian source installed in the default cache")
    if debian.installed_manifest("cgal") is not None:
        meshes, failures = datasets.suite("cgal").load()
        assert len(meshes) + len(failures) == 143
        assert [(f.id, f.error) for f in failures] == [("cgal/b9", "MeshFileError")]
    if debian.installed_manifest("glmark2") is not None:
        t = datasets.get("glmark2/bunny").load().topology
        assert (t["vertices"], t["genus"], t["closed"]) == (34835, 0, True)
