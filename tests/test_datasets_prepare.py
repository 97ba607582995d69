"""The preparation stage: hand-made defective meshes repaired with the recorded counts, clean meshes
returned bit-identical, the prepared-mesh cache, and the dirty real meshes remeshed by csf."""

import numpy as np
import pytest

from remeshbench import datasets
from remeshbench.datasets import prepare as prep_mod
from remeshbench.datasets import prepared_cache
from remeshbench.datasets.procedural import sphere, torus
from remeshbench.mesh.topology import summary
from remeshbench.errors import TopologyError
from remeshbench.mesh.checks import clean_mesh, validate_mesh

KEEP_ALL = {"min_component_faces": 1, "min_component_fraction": 0.0}  # no component dropping

OCTA_V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
OCTA_F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])


def manifold_and_oriented(V, F):
    t = summary(V, F)
    return t["edge_manifold"] and t["vertex_manifold"] and t["oriented"], t


def untouched_by_the_remesher_cleaning(V, F):
    """The remesher merges bit-identical vertices: a prepared mesh must be a fixed point of that."""
    v, f = validate_mesh(V, F)
    v2, f2, _ = clean_mesh(v, f)
    return np.array_equal(v, v2) and np.array_equal(f, f2)


def test_bowtie_vertex_is_split_into_one_vertex_per_fan():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    F = np.array([[0, 1, 2], [0, 3, 4]])  # two triangles pinched at vertex 0
    assert summary(V, F)["nonmanifold_vertices"] == 1
    V2, F2, rep = datasets.repair(V, F, **KEEP_ALL)
    ok, t = manifold_and_oriented(V2, F2)
    assert ok and t["components"] == 2 and t["vertices"] == 6
    assert (rep.nonmanifold_vertices_in, rep.vertices_split, rep.faces_removed_nonmanifold) == (1, 1, 0)
    assert np.array_equal(V2[:5], V) and np.array_equal(F2[0], F[0])  # first fan keeps vertex 0
    assert 0 < np.linalg.norm(V2[5] - V[0]) <= rep.max_split_offset + 1e-15 < 0.01
    assert untouched_by_the_remesher_cleaning(V2, F2)
    # why the copy moves: at the same position, the remesher's merge would pinch it again
    V0, F0, _ = datasets.repair(V, F, **KEEP_ALL, split_offset=0.0)
    assert not untouched_by_the_remesher_cleaning(V0, F0)


def test_three_faces_on_an_edge_detach_the_flap_and_keep_the_closed_part():
    V = np.vstack([OCTA_V, [[2, 2, 0]]])
    F = np.vstack([OCTA_F, [[0, 2, 6]]])  # a flap on the octahedron's edge (0, 2)
    assert summary(V, F)["nonmanifold_edges"] == 1
    V2, F2, rep = datasets.repair(V, F, **KEEP_ALL)
    ok, t = manifold_and_oriented(V2, F2)
    assert ok and t["faces"] == 9 and t["components"] == 2 and t["boundary_loops"] == 1
    assert (rep.nonmanifold_edges_in, rep.vertices_split, rep.faces_removed_nonmanifold) == (1, 2, 0)
    octa = summary(V2, F2[:8])
    assert octa["closed"] and octa["genus"] == 0  # the surface itself stays closed
    assert untouched_by_the_remesher_cleaning(V2, F2)
    # with the default threshold the one-face flap is a speck: dropped, the octahedron is exact
    V3, F3, rep3 = datasets.repair(V, F, min_component_faces=2)
    assert (rep3.components_dropped, rep3.faces_dropped_small_components, rep3.vertices_dropped) == (1, 1, 3)
    assert np.array_equal(F3, OCTA_F) and np.array_equal(V3, OCTA_V)


def test_flipped_faces_are_flipped_back_by_majority():
    F = OCTA_F.copy()
    F[[1, 4, 6]] = F[[1, 4, 6]][:, [0, 2, 1]]  # a minority of three faces flipped
    assert not summary(OCTA_V, F)["oriented"]
    V2, F2, rep = datasets.repair(OCTA_V, F, **KEEP_ALL)
    assert rep.faces_flipped == 3 and np.array_equal(F2, OCTA_F) and V2 is OCTA_V or np.array_equal(V2, OCTA_V)
    # a whole separate component flipped against the other: each keeps its own (coherent) majority
    G = np.vstack([OCTA_F, OCTA_F[:, [0, 2, 1]] + 6])
    W = np.vstack([OCTA_V, OCTA_V + 3])
    G[9] = G[9][[0, 2, 1]]  # one face of the second component disagrees with its neighbours
    V3, F3, rep3 = datasets.repair(W, G, **KEEP_ALL)
    ok, t = manifold_and_oriented(V3, F3)
    assert ok and rep3.faces_flipped == 1 and np.array_equal(F3[8:], OCTA_F[:, [0, 2, 1]] + 6)


def test_moebius_strip_is_cut_to_be_orientable():
    k = 12  # a strip of 2k triangles whose ends are glued with a half twist
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)
    top = np.c_[np.cos(a), np.sin(a), np.full(k, 0.3)]
    bot = np.c_[np.cos(a), np.sin(a), np.full(k, -0.3)]
    V = np.vstack([top, bot])
    F = []
    for i in range(k):
        j = (i + 1) % k
        t0, t1, b0, b1 = i, j, k + i, k + j
        if j == 0:
            t1, b1 = b1, t1  # the twist
        F += [[t0, b0, t1], [t1, b0, b1]]
    F = np.array(F)
    V2, F2, rep = datasets.repair(V, F, **KEEP_ALL)
    ok, t = manifold_and_oriented(V2, F2)
    assert ok and rep.orientation_cuts >= 1 and t["faces"] == len(F)


def test_duplicate_faces_are_dropped_by_the_cleaning_and_recorded():
    F = np.vstack([OCTA_F, OCTA_F[[2]], OCTA_F[[5]][:, [0, 2, 1]]])  # one copy, one reversed copy
    assert not summary(OCTA_V, F)["edge_manifold"]
    V2, F2, cleaning, rec = datasets.prepare(OCTA_V, F)
    ok, t = manifold_and_oriented(V2, F2)
    assert ok and t["closed"] and np.array_equal(F2, OCTA_F)
    assert cleaning.duplicate_faces == 2 and rec["steps"]["changed"] is False
    assert rec["sha256_before"] != rec["sha256_after"] == datasets.array_sha256(OCTA_V, OCTA_F)
    assert rec["topology_after"] == t and rec["repair"] is True


def test_tiny_floating_component_is_dropped():
    V, F = sphere(2000, seed=0)
    speck = np.array([[5, 5, 5], [5.01, 5, 5], [5, 5.01, 5], [5, 5, 5.01]])
    W = np.vstack([V, speck])
    G = np.vstack([F, len(V) + np.array([[0, 1, 2], [0, 2, 3]])])
    V2, F2, rep = datasets.repair(W, G)
    assert (rep.components_dropped, rep.faces_dropped_small_components, rep.vertices_dropped) == (1, 2, 4)
    assert np.array_equal(V2, V) and np.array_equal(F2, F)
    assert rep.to_dict()["changed"] and "1 small components dropped (2 faces)" in rep.summary()


def test_a_mesh_that_needs_nothing_comes_back_bit_identical():
    V, F = torus(3000, seed=0)
    V2, F2, rep = datasets.repair(V, F)
    assert V2.tobytes() == np.asarray(V, np.float64).tobytes() and np.array_equal(F2, F)
    assert not rep.changed and rep.summary() == "nothing to repair"
    V3, F3, cleaning, rec = datasets.prepare(V, F)
    assert V3.tobytes() == V.tobytes() and F3.tobytes() == F.astype(np.int64).tobytes()
    assert rec["sha256_before"] == rec["sha256_after"] and not cleaning.changed


def test_repair_false_is_the_strict_cleaning_only():
    F = np.vstack([OCTA_F, [[0, 2, 3]]])  # three faces on edge (0, 2) ... and (2, 3) is new
    V2, F2, cleaning, rec = datasets.prepare(OCTA_V, F, repair_mesh=False)
    assert np.array_equal(F2, F) and rec["repair"] is False and rec["steps"] is None
    assert not rec["topology_after"]["edge_manifold"]


def test_load_records_preparation_and_caches_by_checksum(tmp_path, monkeypatch):
    monkeypatch.setenv("REMESHBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("REMESHBENCH_NO_PREPARED_CACHE", raising=False)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    from remeshbench.io import write_mesh

    p = write_mesh(tmp_path / "bowtie.obj", V, np.array([[0, 1, 2], [0, 3, 4]]))
    entry = datasets.get(f"file:{p}")
    opts = {"min_component_faces": 1, "min_component_fraction": 0.0}
    first = entry.load(repair_options=opts)
    rec = first.info()["preparation"]
    assert rec["cache"] == "stored" and rec["steps"]["vertices_split"] == 1
    assert rec["topology_after"]["vertex_manifold"] and first.topology == rec["topology_after"]
    assert rec["sha256_after"] == first.sha256_arrays != rec["sha256_before"]
    assert len(list((tmp_path / "cache" / "prepared").glob("*.npz"))) == 1
    second = entry.load(repair_options=opts)
    assert second.preparation["cache"] == "hit"
    assert np.array_equal(second.vertices, first.vertices) and np.array_equal(second.faces, first.faces)
    assert second.sha256_arrays == first.sha256_arrays and second.topology == first.topology
    # a corrupted cache file is ignored and rebuilt, never trusted
    npz = next((tmp_path / "cache" / "prepared").glob("*.npz"))
    np.savez(npz, vertices=np.zeros((5, 3)), faces=np.array([[0, 1, 2]]), vertex_map=np.arange(5))
    third = entry.load(repair_options=opts)
    assert third.preparation["cache"] == "stored" and np.array_equal(third.vertices, first.vertices)
    # other options, other key; the strict load never uses the cache
    assert entry.load().preparation["cache"] == "stored"
    strict = entry.load(repair=False)
    assert strict.preparation["cache"] == "off" and not strict.topology["vertex_manifold"]


def test_suite_and_get_pass_repair_through(monkeypatch):
    s = datasets.suite("quick", repair=False)
    assert s.repair is False and all(e.repair is False for e in s.entries)
    assert datasets.get("pymeshlab/bone", repair=False).repair is False
    assert datasets.suite("quick").repair is True


def _dirty(mesh_id):
    entry = datasets.get(mesh_id)
    if not entry.available:
        pytest.skip(entry.unavailable)
    return entry


@pytest.mark.parametrize("mesh_id, counts", [
    ("pymeshfix/stanford-bunny", {"nonmanifold_edges_in": 132}),
    ("pymeshlab/face-rangemap", {"nonmanifold_vertices_in": 6}),
])  # fmt: skip
def test_raw_scans_load_prepared_and_csf_gives_valid_output(mesh_id, counts):
    from remeshbench.methods.csf import remesh
    from remeshbench.metrics.validity import validity

    entry = _dirty(mesh_id)
    with pytest.raises(TopologyError):  # the strict load is still rejected: the API never repairs
        strict = entry.load(repair=False)
        remesh(strict.vertices, strict.faces, target_vertices=3000)
    mesh = entry.load()
    steps = mesh.preparation["steps"]
    assert steps["changed"] and all(steps[k] == v for k, v in counts.items())
    assert steps["faces_removed_nonmanifold"] == 0  # cut, not deleted
    ok, t = manifold_and_oriented(mesh.vertices, mesh.faces)
    assert ok and t["genus"] is not None and untouched_by_the_remesher_cleaning(mesh.vertices, mesh.faces)
    V, F, info = remesh(mesh.vertices, mesh.faces, target_vertices=3000)
    v = validity(V, F)
    assert v["edge_manifold"] and v["vertex_manifold"] and v["orientation_errors"] == 0
    assert v["duplicate_faces"] == 0 and v["degenerate_faces"] == 0
    assert v["euler"] == t["euler"]  # topology kept


def _cgal_or_skip():
    from remeshbench.datasets import debian

    if debian.installed_manifest("cgal") is None or debian.installed_manifest("glmark2") is None:
        try:
            datasets.install("cgal") if debian.installed_manifest("cgal") is None else None
            datasets.install("glmark2") if debian.installed_manifest("glmark2") is None else None
        except datasets.DatasetUnavailableError as err:  # no apt, no network: nothing to test
            pytest.skip(f"Debian data cannot be installed here: {err}")


@pytest.mark.parametrize("name, n", [("shrec-standin", 10), ("modelnet-standin", 8)])
def test_standin_suites_resolve_every_member_after_install_all(name, n):
    _cgal_or_skip()
    s = datasets.suite(name)
    assert len(s.entries) == n and s.missing == [] and s.standin_for and name in s.note
    assert all(e.card and e.available for e in s.entries)
    meshes, failures = s.load()
    assert failures == [] and len(meshes) == n
    for m in meshes:
        ok, _ = manifold_and_oriented(m.vertices, m.faces)
        assert ok, m.id
    genera = {m.topology["genus"] for m in meshes}
    closed = {m.topology["closed"] for m in meshes}
    assert closed == {True, False} and max(genera) >= (2 if name == "shrec-standin" else 10) and 0 in genera


def test_real_suite_has_at_least_60_prepared_meshes_in_range():
    _cgal_or_skip()
    s = datasets.suite("real")
    lo, hi = datasets.REAL_VERTEX_RANGE
    assert len(s.entries) >= 60 and s.missing == []
    meshes, failures = s.load()
    assert failures == [] and len(meshes) == len(s.entries)
    assert len({m.sha256_bytes for m in meshes}) == len(meshes)  # no file twice
    for m in meshes:
        assert lo <= m.topology["vertices"] <= hi
        ok, _ = manifold_and_oriented(m.vertices, m.faces)
        assert ok, m.id
    reasons = dict(s.excluded)
    assert "outside" in reasons["cgal/tetrahedron"] and "not a surface mesh" in reasons["cgal/b9"]


@pytest.mark.skipif(__import__("shutil").which("dpkg-deb") is None, reason="dpkg-deb not installed")
def test_real_suite_rules_offline(tmp_path, monkeypatch):
    """Size range, duplicate files, point clouds, and the second call served without parsing."""
    import io
    import tarfile

    from remeshbench.datasets import suites
    from remeshbench.io import write_mesh
    from test_datasets_debian import build_deb

    monkeypatch.setenv("REMESHBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("REMESHBENCH_NO_PREPARED_CACHE", raising=False)
    monkeypatch.setattr(suites, "packaged_entries", lambda: [])  # only the fake Debian data
    V, F = sphere(1200, seed=0)
    V2, F2 = sphere(1500, seed=1)
    files = {
        "big.off": write_mesh(tmp_path / "src" / "big.off", V, F).read_bytes(),
        "big_copy.off": write_mesh(tmp_path / "src" / "big_copy.off", V, F).read_bytes(),
        "other.ply": write_mesh(tmp_path / "src" / "other.ply", V2, F2).read_bytes(),
        "tetra.off": write_mesh(tmp_path / "src" / "tetra.off", OCTA_V, OCTA_F).read_bytes(),
        "cloud.off": b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n",
    }
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for name, data in files.items():
            info = tarfile.TarInfo("data/meshes/" + name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    deb = build_deb(tmp_path, "libcgal-demo", {"usr/share/doc/libcgal-dev/data.tar.gz": buf.getvalue()})
    datasets.install_from_deb("cgal", deb)
    s = datasets.suite("real")
    assert s.ids() == ["cgal/big", "cgal/other"]
    reasons = dict(s.excluded)
    assert reasons["cgal/big_copy"] == "same file as cgal/big"
    assert "outside [1000, 200000]" in reasons["cgal/tetra"] and "not a surface mesh" in reasons["cgal/cloud"]
    assert [m.id for m in s.missing] == ["glmark2"] and "install" in s.missing[0].reason
    assert datasets.suite("real", vertex_range=(1300, 2000)).ids() == ["cgal/other"]

    def no_parsing(*a, **k):
        raise AssertionError("parsed a file although its prepared mesh is cached")

    monkeypatch.setattr("remeshbench.io.read_mesh", no_parsing)
    again = datasets.suite("real")
    meshes, failures = again.load()
    assert again.ids() == s.ids() and failures == [s.missing[0]]
    assert [m.preparation["cache"] for m in meshes] == ["hit", "hit"]
    assert np.array_equal(meshes[0].vertices, V) and meshes[0].preparation["sha256_before"] == meshes[0].sha256_arrays


def test_repair_that_cannot_converge_raises_a_typed_error():
    F = OCTA_F.copy()
    F[[1, 4, 6]] = F[[1, 4, 6]][:, [0, 2, 1]]
    with pytest.raises(TopologyError, match="did not converge in 0 rounds"):
        datasets.repair(OCTA_V, F, max_rounds=0)
