"""The core's one-pass input cleaning (cpp/validate.cpp, methods.csf.check_input) against the
reference it replaced: remeshbench.mesh.checks.clean_mesh (numpy) then the core's halfedge
check_manifold. With merge="all" both must take the same decisions -- the same arrays, the same
counts, the same error class and message -- on valid and broken meshes alike; the default
"safe" differs only where merging would have pinched a valid mesh (issue 9's nudged cases)."""

import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _mesh_checks import summary
from fuzz_strategies import meshes
from remeshbench import datasets
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError, RemeshError, TopologyError
from remeshbench.mesh.checks import clean_mesh, validate_mesh
from remeshbench.methods import csf

core = csf._core()
COUNTS = ("duplicate_vertices", "repeated_index_faces", "zero_area_faces", "duplicate_faces",
          "unreferenced_vertices")


def reference(vertices, faces):
    """What check_input did before: numpy cleaning, then the halfedge check."""
    v, f = validate_mesh(vertices, faces)
    v, f, report = clean_mesh(v, f)
    core.check_manifold(v, f)
    return v, f, report


def outcome(fn, vertices, faces):
    try:
        v, f, report = fn(vertices, faces)
    except RemeshError as exc:
        return ("error", type(exc).__name__, str(exc))
    return ("mesh", v, f, {k: report[k] for k in COUNTS}, np.asarray(report["vertex_map"]))


def assert_same(a, b, renumbered=False):
    """Same outcome; with ``renumbered`` (the input needed cleaning) a topology message names the
    caller's elements where the reference named the cleaned mesh's: same words, other numbers."""
    assert a[0] == b[0], (a[:3], b[:3])
    if a[0] == "error":
        if renumbered and a[1] == "TopologyError":
            assert a[1] == b[1] and re.sub(r"\d+", "#", a[2]) == re.sub(r"\d+", "#", b[2]), (a, b)
        else:
            assert a[1:] == b[1:]
        return
    assert np.array_equal(a[1], b[1]) and a[1].dtype == b[1].dtype == np.float64
    assert np.array_equal(a[2], b[2]) and a[2].dtype == b[2].dtype == np.int32
    assert a[3] == b[3]
    assert np.array_equal(a[4], b[4])


def core_all(vertices, faces):
    return csf.check_input(vertices, faces, {}, merge="all")


def _tetra():
    return (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float),
            np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))


def _cases():
    v, f = _tetra()
    sv, sf = procedural.sphere(300)
    gv, gf = procedural.make("cad_box", 200, seed=1)
    yield "tetra", v, f
    yield "sphere", sv, sf
    yield "cad_box", gv, gf
    yield "duplicate faces, same way round", sv, np.vstack([sf, sf[:5]])
    yield "duplicate face, reversed", sv, np.vstack([sf, sf[:1, ::-1]])
    yield "negative zero is zero", np.vstack([v, [[-0.0, 0.0, 0.0]]]), np.vstack([f[:3], [[4, 1, 2]]])
    yield "unreferenced vertices", np.vstack([sv, [[9, 9, 9], [8, 8, 8]]]), sf
    yield "repeated index", sv, np.vstack([sf, [[0, 0, 1]]])
    near = sv.copy()
    near[sf[0, 2]] = (near[sf[0, 0]] + near[sf[0, 1]]) / 2  # a zero-area face, up to rounding
    yield "collinear corners", near, sf
    yield "all degenerate", v[:3] * [1, 0, 0], [[0, 1, 2]]
    yield "three faces on an edge", np.vstack([v, [[1, 1, 1]]]), np.vstack([f, [[0, 1, 4]]])
    yield "inconsistent orientation", v, np.vstack([f[:1, ::-1], f[1:]])
    bow = np.vstack([sv, sv + [3.0, 0, 0]])
    bow[len(sv)] = bow[0]
    yield "two spheres touching at a coincident vertex", bow, np.vstack([sf, sf + len(sv)])
    glued = np.vstack([sf, np.where(sf == 0, -len(sv), sf) + len(sv)])
    yield "two spheres sharing a vertex", bow, glued
    yield "a disk whose centre is stored twice", *_split_fan()


def _split_fan():
    """A disk whose centre is stored twice (half the fan on each copy): merging glues it."""
    ring = np.c_[np.cos(np.linspace(0, 2 * np.pi, 9)[:-1]), np.sin(np.linspace(0, 2 * np.pi, 9)[:-1]),
                 np.zeros(8)]
    v = np.vstack([[0, 0, 0], [0, 0, 0], ring])
    f = [[0 if i < 4 else 1, 2 + i, 2 + (i + 1) % 8] for i in range(8)]
    return v, np.array(f)


def needs_cleaning(vertices, faces) -> bool:
    try:
        _, _, report = clean_mesh(*validate_mesh(vertices, faces))
    except RemeshError:
        return True
    return any(report[k] for k in COUNTS)


@pytest.mark.parametrize("name, vertices, faces", list(_cases()), ids=[c[0] for c in _cases()])
def test_merge_all_decides_as_the_reference(name, vertices, faces):
    assert_same(outcome(core_all, vertices, faces), outcome(reference, vertices, faces),
                needs_cleaning(vertices, faces))


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(mesh=meshes(), shuffle=st.booleans())
def test_merge_all_decides_as_the_reference_on_fuzzed_meshes(mesh, shuffle):
    v, f, _ = mesh
    if shuffle and len(f) > 1:  # face order decides which duplicate is kept
        f = f[np.random.default_rng(len(f)).permutation(len(f))]
    assert_same(outcome(core_all, v, f), outcome(reference, v, f), needs_cleaning(v, f))


def test_safe_merge_equals_all_wherever_all_gives_a_valid_mesh():
    for name, v, f in _cases():
        a = outcome(core_all, v, f)
        if a[0] == "mesh":
            assert_same(outcome(lambda v, f: csf.check_input(v, f, {}), v, f), a)


def test_a_mesh_that_needs_nothing_is_not_copied():
    v, f = procedural.sphere(400)
    v, f = np.ascontiguousarray(v, np.float64), np.ascontiguousarray(f, np.int32)
    out_v, out_f, report = csf.check_input(v, f, {})
    assert out_v is v and out_f is f
    assert all(report[k] == 0 for k in COUNTS) and report["coincident_vertices_kept"] == 0


def test_faces_dropped_keep_the_vertex_array():
    v, f = procedural.sphere(400)
    v = np.ascontiguousarray(v, np.float64)
    out_v, out_f, report = csf.check_input(v, np.vstack([f, f[:3]]), {})
    assert out_v is v and report["duplicate_faces"] == 3 and np.array_equal(out_f, f)


@pytest.mark.parametrize("name, build", [
    ("bowtie", lambda: datasets.repair(*_bowtie(), min_component_faces=1,
                                       min_component_fraction=0.0, split_offset=0.0)),
    ("flap", lambda: datasets.repair(*_flap(), min_component_faces=1,
                                     min_component_fraction=0.0, split_offset=0.0)),
])
def test_safe_merge_keeps_a_valid_input_valid(name, build):
    """Issue 9's cases without their nudge: the preparation's split copies left at the position
    of the vertex they were cut from. Valid meshes; merging their coincident vertices pinches
    them, so "all" rejects them and "safe" keeps them apart."""
    v, f, _ = build()
    assert summary(v, f)["vertex_manifold"] and summary(v, f)["edge_manifold"]
    with pytest.raises(TopologyError):
        csf.check_input(v, f, {}, merge="all")
    cv, cf, report = csf.check_input(v, f, {})
    assert report["coincident_vertices_kept"] >= 1
    t = summary(cv, cf)
    assert t["vertex_manifold"] and t["edge_manifold"] and t["oriented"]
    assert t["euler"] == summary(v, f)["euler"]  # the topology of the input, not a pinched one
    nv, nf, _ = csf.check_input(v, f, {}, merge="none")
    assert np.array_equal(nv, cv) and np.array_equal(nf, cf)


def test_safe_merge_merges_what_makes_the_mesh_valid():
    """A disk stored with its centre twice (half the fan on each copy) is pinched at the ring
    vertices where the halves meet; merging the centre makes it a disk, so "safe" merges it and
    "none" rejects it."""
    v, f = _split_fan()
    cv, cf, report = csf.check_input(v, f, {})
    assert report["duplicate_vertices"] == 1 and report["coincident_vertices_kept"] == 0
    t = summary(cv, cf)
    assert t["vertex_manifold"] and t["boundary_loops"] == 1 and t["euler"] == 1
    with pytest.raises(TopologyError, match="non-manifold vertex"):
        csf.check_input(v, f, {}, merge="none")


def _bowtie():
    return (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float),
            np.array([[0, 1, 2], [0, 3, 4]]))


def _flap():
    octa_v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    octa_f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5],
                       [3, 1, 5], [0, 3, 5]])
    return np.vstack([octa_v, [[2, 2, 0]]]), np.vstack([octa_f, [[0, 2, 6]]])


def test_safe_merge_keeps_apart_only_what_it_must():
    """A sphere stored as a soup of two halves (its seam vertices duplicated) plus a coincident
    vertex that would pinch: the seam is merged (the sphere stays closed), the pinch is not."""
    v, f = procedural.sphere(300)
    top = v[f].mean(axis=1)[:, 2] > 0
    seam = np.unique(f[top])
    copy = {int(i): len(v) + k for k, i in enumerate(seam)}
    v2 = np.vstack([v, v[seam]])
    f2 = np.array([[copy[int(i)] for i in face] if t else face for face, t in zip(f, top)])
    other_v, other_f = procedural.sphere(50)
    other_v = other_v + (v[0] - other_v[0])  # touches the first sphere at its vertex 0
    other_v[0] = v[0]  # bit for bit
    v3 = np.vstack([v2, other_v])
    f3 = np.vstack([f2, other_f + len(v2)])
    cv, cf, report = csf.check_input(v3, f3, {})
    t = summary(cv, cf)
    assert t["vertex_manifold"] and t["components"] == 2 and t["boundary_loops"] == 0
    assert report["coincident_vertices_kept"] >= 1
    assert report["duplicate_vertices"] >= len(seam) - 1


def test_the_default_remesh_works_on_a_nudge_free_prepared_real_mesh():
    """pymeshlab's cow: its preparation without the nudge used to be pinched back by csf."""
    try:
        entry = datasets.get("pymeshlab/cow", repair=False)
        raw = entry.load()
    except RemeshError as exc:
        pytest.skip(f"pymeshlab/cow not available here: {exc}")
    v, f, _ = datasets.repair(raw.vertices, raw.faces, split_offset=0.0)
    out_v, out_f, info = csf.remesh(v, f, target_vertices=max(300, len(v) // 4))
    assert info["cleaning"]["coincident_vertices_kept"] >= 1
    t = summary(out_v, out_f)
    assert t["vertex_manifold"] and t["edge_manifold"]


def test_the_binding_checks_its_arguments():
    v, f = validate_mesh(*_tetra())
    with pytest.raises(InvalidInputError, match="merge must be"):
        core.clean_and_check(v, f, area_eps=1e-14, merge="some")
    with pytest.raises(InvalidInputError, match="area_eps"):
        core.clean_and_check(v, f, area_eps=float("nan"), merge="all")
    with pytest.raises(InvalidInputError, match="outside"):
        core.clean_and_check(v, np.array([[0, 1, 7]], np.int32), area_eps=0.0, merge="all")
    with pytest.raises(InvalidInputError, match="merge must be"):
        csf.remesh(*_tetra(), merge_vertices="maybe")


def test_a_topology_error_names_the_callers_own_elements():
    """An unreferenced vertex in front and a degenerate face shift the cleaned numbering; the
    message names the input's vertices 1 and 2 (the edge of three faces) and its faces."""
    v = np.array([[9, 9, 9], [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    f = np.array([[1, 1, 2], [1, 2, 3], [2, 1, 4], [1, 2, 5]])
    with pytest.raises(TopologyError, match=r"^non-manifold edge \(1, 2\) shared by 3 faces$"):
        csf.check_input(v, f, {})
    flipped = np.array([[1, 1, 2], [1, 2, 3], [1, 2, 4]])  # faces 1 and 2 run the edge one way
    with pytest.raises(TopologyError, match=r"edge \(1, 2\) \(faces 1 and 2\)"):
        csf.check_input(v, flipped, {})


def _large_broken(rng):
    """A 20k-vertex sphere with what cleaning must find spread over the whole numbering (so that
    every parallel chunk meets some): duplicate faces both ways round, repeated-index and
    zero-area faces, unreferenced vertices, coincident copies of vertices; the sphere's faces
    shuffled, the extra ones after them (so the kept copy of a duplicate is the original)."""
    v, f = procedural.sphere(20000)
    v, f = np.asarray(v, float), np.asarray(f, np.int64)
    picks = rng.choice(len(f), 40, replace=False)
    extra = [f[picks[:10]], f[picks[10:20], ::-1]]                          # duplicates
    extra.append(np.c_[f[picks[20:25], 0], f[picks[20:25], 0], f[picks[20:25], 1]])  # repeated index
    mids = (v[f[picks[25:30], 0]] + v[f[picks[25:30], 1]]) / 2               # zero-area faces
    mid_idx = len(v) + np.arange(5)
    extra.append(np.c_[f[picks[25:30], 0], f[picks[25:30], 1], mid_idx])
    copies = v[f[picks[30:35], 2]]                                           # coincident copies
    copy_idx = len(v) + 5 + np.arange(5)
    g = f.copy()
    g[picks[30:35], 2] = copy_idx
    v = np.vstack([v, mids, copies, rng.normal(size=(7, 3)) + 9])            # 7 unreferenced
    return v, np.vstack([g[rng.permutation(len(g))]] + extra)


@pytest.mark.parametrize("merge", ["safe", "all", "none"])
def test_cleaning_does_not_depend_on_the_thread_count(merge):
    """The per-face and per-vertex stages run in parallel (cpp/validate.cpp): a face is decided
    at its smallest vertex only, the fans are checked once every face is decided, the numbering
    and the problems follow the vertex order. Every output, for 1, 2 and 3 threads, on a large
    mesh with every kind of defect (and the same with a non-manifold edge added, which names its
    vertices), equals the one-thread result; merge="all" also equals the numpy reference."""
    rng = np.random.default_rng(3)
    v, f = _large_broken(rng)
    assert len(v) > 3 * 4096  # the parallel loops split it (parallel_for's grain)
    broken = np.vstack([f, [[f[7, 0], f[7, 1], len(v) - 1]]])  # a third face on an edge
    for faces in (f, broken):
        vv, ff = validate_mesh(v, faces)
        outs = [core.clean_and_check(vv, ff, area_eps=csf.CLEAN_AREA_EPS, merge=merge, threads=t)
                for t in (1, 2, 3)]
        for other in outs[1:]:
            assert other.keys() == outs[0].keys()
            for key, val in outs[0].items():
                assert np.array_equal(np.asarray(other[key]), np.asarray(val)), key
        assert ("topology_error" in outs[0]) == (faces is broken)
        counts = {k: outs[0][k] for k in COUNTS}
        assert counts["duplicate_faces"] == 20 and counts["repeated_index_faces"] == 5
        assert counts["zero_area_faces"] >= 5 and counts["unreferenced_vertices"] >= 7
    if merge == "all":
        assert_same(outcome(core_all, v, f), outcome(reference, v, f), True)
        assert_same(outcome(core_all, v, broken), outcome(reference, v, broken), True)
