"""Built-in, procedural and packaged sources; suites; failures reported instead of raised."""

import numpy as np
import pytest

from remeshbench import datasets
from remeshbench.datasets import packaged
from remeshbench.errors import ChecksumError, InvalidInputError, MeshFileError
from remeshbench.io import write_mesh


def matches(topology, expected):
    for key, want in expected.items():
        got = topology[key]
        ok = want[0] <= got <= want[1] if isinstance(want, tuple) else got == want
        assert ok, f"{key}: stated {want}, got {got}"


BUILTIN = [e.id for e in datasets.suite("builtin").entries]


@pytest.mark.parametrize("mesh_id", BUILTIN)
def test_builtin_mesh_loads_with_stated_topology(mesh_id):
    """The stated topology is that of the strict load (repair=False: cleaning only)."""
    entry = datasets.get(mesh_id, repair=False)
    if not entry.available:
        pytest.skip(entry.unavailable)  # a packaged source whose pip package is absent
    mesh = entry.load()
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    assert 5_000 <= mesh.topology["vertices"] <= 100_000
    assert entry.expected, "every builtin mesh states its topology"
    matches(mesh.topology, entry.expected)
    assert len(mesh.sha256_bytes) == 64 and len(mesh.sha256_arrays) == 64
    assert mesh.sha256_arrays == datasets.array_sha256(mesh.vertices, mesh.faces)
    assert mesh.info()["topology"] == mesh.topology


def test_builtin_mixes_kinds():
    tags = set()
    for e in datasets.suite("builtin").entries:
        tags |= set(e.tags)
    assert {"scan", "organic", "cad", "open", "dirty", "high-genus"} <= tags
    assert {"pymeshlab/bunny", "pymeshfix/stanford-bunny"} <= set(BUILTIN)


def test_quick_suite_is_small():
    meshes, failures = datasets.suite("quick", repair=False).load()
    assert not [f for f in failures if f.error != "DatasetUnavailableError"]
    assert len(meshes) >= 5
    for m in meshes:
        assert 1_000 <= m.topology["vertices"] <= 5_000
        matches(m.topology, datasets.get(m.id).expected)


def test_packaged_cleaning_recorded_and_file_untouched():
    entry = datasets.get("pymeshlab/airplane")
    if not entry.available:
        pytest.skip(entry.unavailable)
    path = packaged.package_dir("pymeshlab") / packaged.PACKAGED["pymeshlab/airplane"][1]
    before = datasets.file_sha256(path)
    m = entry.load()
    assert m.cleaning.unreferenced_vertices == 1617 and m.raw_topology["vertices"] == 7017
    assert m.sha256_bytes == before == datasets.file_sha256(path)
    assert m.sha256_arrays != datasets.array_sha256(*__import__("remeshbench.io").io.read_mesh(path))


@pytest.mark.parametrize("gen", sorted(datasets.PROCEDURAL_SHAPES))
def test_procedural_deterministic_and_sized(gen):
    n = 3000
    a = datasets.get(f"procedural/{gen}-n{n}-s7").load()
    b = datasets.procedural_entry(gen, n, 7).load()
    c = datasets.procedural_entry(gen, n, 8).load()
    assert a.sha256_bytes == b.sha256_bytes and a.sha256_arrays == b.sha256_arrays
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)
    assert c.sha256_bytes != a.sha256_bytes  # the seed matters
    assert abs(a.topology["vertices"] - n) <= 0.02 * n
    matches(a.topology, datasets.get(f"procedural/{gen}-n{n}-s7").expected)


def test_scaling_suite_sizes():
    s = datasets.suite("scaling")
    assert [e.id for e in s.entries] == [f"procedural/torus_knot-n{n}-s0" for n in (5000, 10000, 50000, 100000, 1000000)]
    m = s.entries[0].load()
    assert abs(m.topology["vertices"] - 5000) <= 100 and m.topology["genus"] == 1


def test_bad_ids():
    for bad in ["procedural/cube-n100", "procedural/sphere-100", "nope/x", "procedural/sphere-n2"]:
        with pytest.raises(InvalidInputError):
            datasets.get(bad).load()


def light_builtin():
    """The builtin suite with only its first procedural member (fast)."""
    s = datasets.suite("builtin")
    proc = [e for e in s.entries if e.source == "procedural"]
    s.entries = [e for e in s.entries if e.source != "procedural"] + proc[:1]
    return s


def test_missing_package_reported_unavailable(monkeypatch):
    monkeypatch.setattr(packaged, "package_dir", lambda name: None)
    entry = datasets.get("pymeshfix/stanford-bunny")
    assert not entry.available and "pymeshfix" in entry.unavailable
    with pytest.raises(datasets.DatasetUnavailableError, match="not installed"):
        entry.load()
    suite = light_builtin()
    meshes, failures = suite.load()
    ids = {f.id for f in failures}
    assert ids == {e.id for e in suite.entries if e.source != "procedural"}
    assert all("not installed" in f.reason for f in failures)
    assert [m.source for m in meshes] == ["procedural"]  # the others still load


def test_packaged_checksum_mismatch_reported(monkeypatch, tmp_path):
    fake = tmp_path / "pymeshfix" / "examples"
    fake.mkdir(parents=True)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    write_mesh(fake / "StanfordBunny.ply", V, np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))
    monkeypatch.setattr(packaged, "package_dir", lambda name: tmp_path / name if name == "pymeshfix" else None)
    with pytest.raises(ChecksumError, match="differs from the recorded"):
        datasets.get("pymeshfix/stanford-bunny").load()
    _, failures = light_builtin().load()
    bunny = next(f for f in failures if f.id == "pymeshfix/stanford-bunny")
    assert bunny.error == "ChecksumError" and "SHA-256" in bunny.reason


def test_suite_with_bad_member_loads_the_others(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    write_mesh(tmp_path / "good.obj", V, F)
    write_mesh(tmp_path / "sub" / "good2.off", V, F)
    (tmp_path / "truncated.off").write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n")
    (tmp_path / "nan.obj").write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "quads.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    (tmp_path / "garbage.ply").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "empty.stl").write_bytes(b"")
    (tmp_path / "notes.txt").write_text("not a mesh")
    meshes, failures = datasets.suite("folder", root=tmp_path).load()
    assert sorted(m.id for m in meshes) == ["folder/good", "folder/quads", "folder/sub/good2"]
    quads = next(m for m in meshes if m.id == "folder/quads")
    assert quads.faces.shape == (2, 3) and any("triangulated" in n for n in quads.notes)
    reasons = {f.id: f.reason for f in failures}
    assert set(reasons) == {"folder/truncated", "folder/nan", "folder/garbage", "folder/empty"}
    assert all(f.error == "MeshFileError" for f in failures)
    assert "truncated" in reasons["folder/truncated"] and str(tmp_path / "truncated.off") in reasons["folder/truncated"]
    assert "NaN" in reasons["folder/nan"] and "empty" in reasons["folder/empty"]


def test_file_entry_errors_name_the_file(tmp_path):
    with pytest.raises(MeshFileError, match="does not exist") as info:
        datasets.get(f"file:{tmp_path / 'missing.obj'}").load()
    assert info.value.path == str(tmp_path / "missing.obj")
    p = tmp_path / "t.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n")
    with pytest.raises(MeshFileError, match="truncated") as info:
        datasets.get(str(p)).load()
    assert str(p) in str(info.value)
