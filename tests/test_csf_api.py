"""The public CSF API (remeshbench.methods.csf): outputs valid on the shape zoo, target control,
determinism across thread counts, info contents, and typed errors for bad input."""

from pathlib import Path

import numpy as np
import pytest

from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError, RemeshError, SolverError, TopologyError
from remeshbench.methods.csf import csf_field, remesh

from _mesh_checks import assert_valid_like, flipped_against, summary
from _meshes_for_core import PARALLEL_MIN_PER_THREAD

SHARED = Path(__file__).resolve().parents[1].parent / "shared"

ZOO = {
    "sphere": lambda: procedural.sphere(3000, seed=1),
    "torus": lambda: procedural.torus(3000, seed=1),
    "torus_knot": lambda: procedural.torus_knot(4000, seed=1),
    "open_patch": lambda: procedural.open_patch(3000, seed=1),
    "genus3": lambda: procedural.genus3(4000, seed=1),
    "cad_cylinder": lambda: procedural.cad_cylinder(400, seed=1),
}


@pytest.mark.parametrize("name", sorted(ZOO))
@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_output_is_valid_and_keeps_topology(name, variant):
    v, f = ZOO[name]()
    ref = summary(v, f)
    out_v, out_f, info = remesh(v, f, variant=variant, target_vertices=1500)
    assert_valid_like(out_v, out_f, ref)
    if variant == "paper":  # the released code never projects, so it may drift; ours may not
        # measured 0 flipped faces on every shape of the zoo (was: <= 0.2 % allowed)
        assert flipped_against(v, f, out_v, out_f) == 0
    if name == "cad_cylinder":  # its side slivers are 2x longer than the mean edge
        assert info["subremesh"]["ran"] and info["subremesh"]["inserted_vertices"] > 0


def test_subremesh_auto_runs_exactly_where_an_edge_is_over_twice_the_mean():
    # "auto" asks the core to decide in its own walk over the edges (only_if_longer): the same
    # decision as has_long_edges(v, f, 2), True and False alike, and True and False modes are kept
    from remeshbench import _core

    expects = []
    for v, f in (procedural.genus3(1500), procedural.cad_cylinder(1500), procedural.sphere(800)):
        expect = _core.has_long_edges(np.ascontiguousarray(v, float), np.ascontiguousarray(f, np.int32))
        expects.append(expect)
        for mode, ran in (("auto", expect), (True, True), (False, False)):
            _, _, info = remesh(v, f, scale=1.0, iterations=1, subremesh=mode)
            assert info["subremesh"]["ran"] == ran, (mode, expect)
            assert ("inserted_vertices" in info["subremesh"]) == ran
    assert set(expects) == {True, False}  # both decisions were exercised
    v, f = procedural.cad_cylinder(1500)
    with pytest.raises(InvalidInputError, match="refers to the input vertices"):
        remesh(v, f, scale=1.0, iterations=1, sizing=np.full(len(v), 0.3))


@pytest.mark.parametrize("target", [800, 2500])
def test_target_vertices_within_five_percent(target):
    v, f = procedural.torus_knot(8000, seed=2)
    out_v, _, info = remesh(v, f, target_vertices=target)
    assert abs(len(out_v) - target) <= 0.05 * target
    tries = info["size_search"]["tries"]
    assert info["target_reached"] and len(out_v) in [t["vertices"] for t in tries]
    assert info["size_search"]["knob"] == "scale" and tries[0]["aimed"]


def test_smaller_scale_gives_more_vertices():
    v, f = procedural.torus(3000, seed=0)
    counts = [len(remesh(v, f, scale=s)[0]) for s in (2.0, 1.0, 0.5)]
    assert counts[0] < counts[1] < counts[2]


def test_identical_output_for_any_thread_count():
    # input and output both large enough that every per-vertex and per-face loop splits over
    # 2 threads (cpp/parallel.h: 4096 items per thread); smaller meshes would run serially
    v, f = procedural.torus_knot(20000, seed=4)
    target = 10000
    assert target >= 2 * PARALLEL_MIN_PER_THREAD
    a = remesh(v, f, target_vertices=target, threads=1)
    b = remesh(v, f, target_vertices=target, threads=2)
    assert len(a[0]) >= 2 * PARALLEL_MIN_PER_THREAD
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_sizing_is_computed_on_a_second_thread_while_the_engine_is_built(monkeypatch):
    """With two threads the engine is built without a sizing while the sizing is computed on a
    second thread (methods/csf.py, _sizing_and_remesher); one thread keeps the sequence. Same
    outputs either way, and an error of the sizing still comes out as itself."""
    import threading

    import remeshbench.methods.csf as csf_module

    ran_on = []
    real = csf_module._sizing

    def spy(*args, **kwargs):
        ran_on.append(threading.current_thread().name)
        return real(*args, **kwargs)

    monkeypatch.setattr(csf_module, "_sizing", spy)
    v, f = procedural.torus_knot(3000)
    a = remesh(v, f, target_vertices=1000, threads=1)
    b = remesh(v, f, target_vertices=1000, threads=2)
    assert ran_on == ["MainThread", "csf-sizing"]
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    with pytest.raises(InvalidInputError, match="curvy"):
        remesh(v, f, target_vertices=1000, threads=2, sizing="curvy")


def test_info_reports_stages_field_and_operations():
    v, f = procedural.sphere(2000)
    _, _, info = remesh(v, f, scale=1.0, iterations=3, subremesh=False)
    assert {"validate_clean", "sizing", "build", "remesh", "total"} <= set(info["seconds"])
    assert len(info["iterations"]) == 3
    first = info["iterations"][0]
    assert {"splits", "collapses", "flips", "vertices", "faces"} <= set(first)
    assert len(info["field"]["trace"]) == info["field"]["iterations"] >= 1
    assert len(info["field"]["class_counts"]) == 5
    assert sum(info["field"]["class_counts"]) == 2000
    assert info["scale"] == 1.0 and info["scale_method"] == "given"


def test_every_sizing_reaches_the_target():
    # (whether the sizings follow curvature is tests/test_adaptivity.py's job)
    v, f = procedural.torus_knot(8000, seed=0)
    for sizing in (None, "uniform", "dunyach"):
        out_v, out_f, _ = remesh(v, f, sizing=sizing, target_vertices=2000)
        assert abs(len(out_v) - 2000) <= 100


def test_cleaning_is_reported():
    v, f = procedural.sphere(1000)
    v2 = np.vstack([v, v[:1]])  # vertex 1000 duplicates vertex 0
    f2 = f.copy()
    row = np.flatnonzero((f2 == 0).any(1))[0]
    f2[row][f2[row] == 0] = len(v)
    f2 = np.vstack([f2, f2[5:6], [[1, 1, 2]]])  # one duplicate face, one repeated-index face
    _, _, info = remesh(v2, f2, scale=1.0, iterations=1)
    c = info["cleaning"]
    assert c["duplicate_vertices"] == 1 and c["duplicate_faces"] == 1
    assert c["repeated_index_faces"] == 1


@pytest.mark.parametrize(
    "vertices, faces, error, message",
    [
        (np.zeros((0, 3)), np.zeros((0, 3), int), InvalidInputError, "empty"),
        (np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]], InvalidInputError, "NaN"),
        (np.eye(3), [[0, 1, 3]], InvalidInputError, "out of range"),
        (np.eye(3), [[0, -1, 2]], InvalidInputError, "negative"),
        (np.eye(4)[:, :3], [[0, 1, 2, 3]], InvalidInputError, "triangulated"),
        (np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]]), [[0, 1, 2]], InvalidInputError, "degenerate"),
    ],
)
def test_bad_input_raises_typed_errors(vertices, faces, error, message):
    with pytest.raises(error, match=message) as info:
        remesh(vertices, faces)
    assert isinstance(info.value, RemeshError)


def test_non_manifold_edge_and_vertex_raise_topology_error():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    fin = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])  # edge (0, 1) in three faces
    with pytest.raises(TopologyError, match="non-manifold edge"):
        remesh(v, fin)
    tv, tf = procedural.sphere(50)
    bow = np.vstack([tv, tv + [3.0, 0, 0]])
    glued = np.vstack([tf, np.where(tf == 0, -len(tv), tf) + len(tv)])  # one vertex shared
    with pytest.raises(TopologyError, match="non-manifold vertex"):
        remesh(bow, glued)
    # two spheres with one coincident vertex each: merging them would pinch a valid mesh, so
    # the default cleaning keeps them apart; "all" merges them as the cleaning once did
    bow[len(tv)] = bow[0]
    two = np.vstack([tf, tf + len(tv)])
    with pytest.raises(TopologyError, match="non-manifold vertex"):
        remesh(bow, two, merge_vertices="all")
    out_v, out_f, info = remesh(bow, two, scale=2.0)
    assert info["cleaning"]["coincident_vertices_kept"] == 1
    assert info["cleaning"]["duplicate_vertices"] == 0
    assert summary(out_v, out_f)["vertex_manifold"] and summary(out_v, out_f)["components"] == 2


def test_bad_parameters_raise():
    v, f = procedural.sphere(200)
    for kwargs, message in [({"variant": "nope"}, "variant"), ({"k": 4}, "odd"),
                            ({"factors": (1, 2)}, "factors"), ({"mu": 1.5}, "mu"),
                            ({"scale": -1.0}, "scale"), ({"target_vertices": 2}, "target"),
                            ({"scale": 1.0, "target_vertices": 100}, "either"),
                            ({"sizing": "curvy"}, "sizing"), ({"subremesh": "yes"}, "subremesh"),
                            ({"sizing": np.ones(3)}, "shape")]:
        with pytest.raises(InvalidInputError, match=message):
            remesh(v, f, **kwargs)


def test_unreachable_target_keeps_the_closest_result():
    v, f = procedural.sphere(500)
    with pytest.raises(SolverError, match="outside the window") as info:
        remesh(v, f, target_vertices=401, max_scale_runs=1, target_strategy="search",
               window=(1.0, 1.0))
    out_v, out_f, out_info = info.value.result
    assert len(out_v) > 0 and len(out_v) != 401 and not out_info["target_reached"]
    assert len(out_info["size_search"]["tries"]) == 1


def test_csf_field_api_shapes():
    v, f = procedural.torus(2000)
    field = csf_field(v, f)
    n = len(field["vertices"])
    for key in ("raw", "smoothed", "factors", "target_length", "vertex_class"):
        assert np.asarray(field[key]).shape == (n,), key
    assert len(field["thresholds"]) == 4
    trace = np.asarray(field["trace"])
    # the Jacobi smoothing's mean |ds| never grows on this mesh (measured: strictly decreasing
    # over all its iterations); converged means exactly "stopped below tol"
    assert len(trace) == field["iterations"] >= 2
    assert np.all(np.diff(trace) < 0), trace
    assert field["converged"] == (trace[-1] < 0.005) and field["converged"]


@pytest.mark.skipif(not (SHARED / "data" / "hand.obj").exists(), reason="../shared absent")
def test_authors_code_field_matches_reference_through_the_api():
    from remeshbench.io import read_mesh

    mesh = read_mesh(SHARED / "data" / "hand.obj")
    field = csf_field(mesh.vertices, mesh.faces, variant="authors-code")
    assert len(field["vertices"]) == 20470  # the file is clean: order kept
    lines = (SHARED / "data" / "authors-code" / "hand_sizing.txt").read_text().splitlines()
    reference = np.array([float(x) for x in lines[5:]])
    assert np.abs(field["target_length"] - reference).max() < 1e-9


def test_search_strategy_result_is_a_fixed_scale_run():
    v, f = procedural.torus(4000, seed=3)
    a_v, a_f, info = remesh(v, f, target_vertices=1200, target_strategy="search")
    tries = info["size_search"]["tries"]
    assert abs(len(a_v) - 1200) <= 60 and not any(x.get("aimed") for x in tries)
    b_v, b_f, _ = remesh(v, f, scale=info["scale"])
    assert np.array_equal(a_v, b_v) and np.array_equal(a_f, b_f)


def test_inloop_strategy_records_its_scale_trace():
    v, f = procedural.torus_knot(8000, seed=1)
    out_v, _, info = remesh(v, f, target_vertices=2000, iterations=5)
    first = info["size_search"]["tries"][0]
    assert first["aimed"] and info["size_search"]["final"] == first["value"]  # kept: in window
    assert len(info["scale_trace"]) == 5 and info["scale_trace"][0] == first["value"]
    # the scale moves only between iterations and stays put for the last one
    assert info["scale_trace"][-1] == pytest.approx(first["settled"]) == info["scale"]
    with pytest.raises(InvalidInputError, match="target_strategy"):
        remesh(v, f, target_vertices=2000, target_strategy="guess")
