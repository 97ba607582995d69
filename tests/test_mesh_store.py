"""Each original prepared once, meshes held only while they have tasks, tasks longest first:
a reused Reference gives bit-identical rows, the runner builds one per mesh and run, releases
meshes after their last task and reads released ones again (checking their checksum)."""

import math

import numpy as np
import pytest

from remeshbench.bench import runner
from remeshbench.bench.mesh_store import MeshStore
from remeshbench.bench.plan import BenchMesh, load_meshes
from remeshbench.bench.schedule import order_by_cost
from remeshbench.bench.spec import parse_spec
from remeshbench.results import load_run
from remeshbench.datasets import Suite, procedural, procedural_entry
from remeshbench.errors import ChecksumError
from remeshbench.metrics import Reference, evaluate


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple, np.ndarray)):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and bool(
            np.all((a == b) | ((a != a) & (b != b))) if a.dtype.kind == "f" else np.all(a == b))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b and type(a) is type(b)


def test_a_reused_reference_gives_bit_identical_rows():
    from remeshbench.methods import load

    original = procedural.torus_knot(3000)
    outputs = [load("qem-fast").remesh(*original, target_vertices=n) for n in (600, 1200)]
    shared = Reference(original)
    for seed in (0, 1):
        for out in outputs:
            cached = evaluate(shared, (out.vertices, out.faces), seed=seed, samples=5000,
                              details=True)
            fresh = evaluate(original, (out.vertices, out.faces), seed=seed, samples=5000,
                             details=True)
            assert _same(cached, fresh)


def test_evaluator_processes_give_the_in_process_numbers_and_survive_a_death():
    from remeshbench.bench.evaluator import EvaluatorPool
    from remeshbench.methods import load

    original = procedural.torus_knot(3000)
    out = load("qem-fast").remesh(*original, target_vertices=800)
    pool = EvaluatorPool(2)
    try:
        kwargs = {"seed": 3, "samples": 5000, "details": True, "target_vertices": 800}
        row, built = pool.evaluate("knot", lambda: original, out.vertices, out.faces, **kwargs)
        assert built > 0 and _same(row, evaluate(original, (out.vertices, out.faces), **kwargs))
        again, built = pool.evaluate("knot", lambda: original, out.vertices, out.faces, **kwargs)
        assert built == 0 and _same(again, row) and pool.references == 1
        index = pool._home["knot"]
        pool._evaluators[index].proc.kill()
        pool._evaluators[index].proc.wait()
        after, built = pool.evaluate("knot", lambda: original, out.vertices, out.faces, **kwargs)
        assert built > 0 and _same(after, row) and pool.started == 2
        pool.drop("knot")
        assert "knot" not in pool._home
    finally:
        pool.close()


def test_the_runner_builds_one_reference_per_mesh_across_groups(tmp_path):
    meshes = [("a", *procedural.sphere(300)), ("b", *procedural.torus(400))]
    spec = parse_spec({"groups": {
        "quality": {"suites": ["hand"], "methods": ["csf", "isotropic-ours"], "targets": [150],
                    "samples": 2000},
        "timing": {"suites": ["hand"], "methods": ["csf"], "targets": [150], "samples": 2000,
                   "timing": True}}}, "test")
    members = [BenchMesh(i, "hand", v, f) for i, v, f in meshes]
    plan = runner.Plan(spec, runner.resolve_methods(spec), {},
                       meshes={("quality", "hand"): members, ("timing", "hand"): members})
    plan.tasks = runner.build_tasks(spec, plan.methods, plan.meshes)
    out = runner.execute(plan, tmp_path / "run", tty=False)
    run = load_run(out)
    assert len(run.records) == 6 and set(run.records["status"]) == {"ok"}
    assert run.meta["phases"]["references_built"] == 2


def _suite(n):
    return Suite("gen", "generated", [procedural_entry("sphere", 200 + 10 * i, i) for i in range(n)])


def test_planning_releases_meshes_past_its_budget_and_reads_them_again():
    suites = {("quality", "gen"): _suite(5)}
    meshes, failures = load_meshes(suites, keep_mb=0.0)
    members = meshes[("quality", "gen")]
    assert not failures and len(members) == 5
    assert all(m.vertices is None for m in members)  # released, metadata kept
    assert all(m.n_vertices > 0 and m.sha256 for m in members)
    v, f = members[0].arrays()
    assert len(v) == members[0].n_vertices and len(f) == members[0].n_faces
    kept, _ = load_meshes(suites)  # within the default budget: kept
    assert all(m.vertices is not None for m in kept[("quality", "gen")])


def test_a_mesh_that_changed_since_planning_is_refused():
    v, f = procedural.sphere(200)
    mesh = BenchMesh("m", "s", v, f, loader=lambda: (v + 1.0, f))
    mesh.release()
    with pytest.raises(ChecksumError, match="differs from the one the run was planned with"):
        mesh.arrays()


def test_the_store_releases_a_mesh_after_its_last_task():
    class T:
        count = 0

        def __init__(self, mesh):
            T.count += 1
            self.mesh, self.key = mesh, f"t{T.count}"

    v, f = procedural.sphere(200)
    mesh = BenchMesh("m", "s", v, f, loader=lambda: (v, f))
    released = []
    store = MeshStore({"m": mesh}, on_release=released.append)
    tasks = [T("m"), T("m")]
    store.expect(tasks)
    store.expect(tasks)  # announced twice, counted once
    store.acquire("m")
    store.done("m")
    assert mesh.vertices is not None and not released
    store.done("m")
    assert mesh.vertices is None and released == ["m"]
    store.expect([T("m")])
    assert store.acquire("m")[0].shape == v.shape and store.loads == 1


def test_a_run_over_released_meshes_gives_the_same_records(tmp_path):
    spec = parse_spec({"groups": {"quality": {"suites": ["gen"], "methods": ["isotropic-ours"],
                                              "targets": [100], "samples": 1000}}}, "test")
    plan = runner.Plan(spec, runner.resolve_methods(spec), {("quality", "gen"): _suite(6)})
    kept = runner.Plan(spec, plan.methods, plan.suites)
    kept.meshes, _ = load_meshes(plan.suites)
    kept.tasks = runner.build_tasks(spec, plan.methods, kept.meshes)
    plan.meshes, _ = load_meshes(plan.suites, keep_mb=0.0)
    plan.tasks = runner.build_tasks(spec, plan.methods, plan.meshes)
    a = load_run(runner.execute(kept, tmp_path / "kept", tty=False))
    b = load_run(runner.execute(plan, tmp_path / "lazy", tty=False))
    assert b.meta["phases"]["reloads"] == 6 and a.meta["phases"]["reloads"] == 0
    cols = ["mesh", "status", "vertices", "Hd", "Q_min"]
    assert (a.records.sort_values("mesh")[cols].values.tolist()
            == b.records.sort_values("mesh")[cols].values.tolist())
    assert all(m.vertices is None for m in plan.meshes[("quality", "gen")])


class _T:
    def __init__(self, key, mesh, vertices=100):
        self.key, self.mesh, self.mesh_vertices = key, mesh, vertices


def test_tasks_run_longest_first_within_windows_of_meshes():
    tasks = [_T("a1", "a"), _T("a2", "a"), _T("b1", "b"), _T("c1", "c")]
    costs = {"a1": 1.0, "a2": 2.0, "b1": 10.0, "c1": 5.0}
    assert [t.key for t in order_by_cost(tasks, costs)] == ["b1", "c1", "a2", "a1"]
    # windows of two meshes: the two most expensive meshes first, each window sorted
    windowed = order_by_cost(tasks, costs, window_meshes=2)
    assert [t.key for t in windowed] == ["b1", "c1", "a2", "a1"]
    tasks = [_T(f"m{i}", f"m{i}") for i in range(6)]
    costs = {f"m{i}": float(i) for i in range(6)}
    windowed = order_by_cost(tasks, costs, window_meshes=4)
    assert [t.key for t in windowed] == ["m5", "m4", "m3", "m2", "m1", "m0"]
    assert [t.key for t in order_by_cost(tasks, {}, window_meshes=4)] == [t.key for t in tasks]
