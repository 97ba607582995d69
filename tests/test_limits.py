"""Limits that do not depend on the machine's load: time is judged on the CPU time of the
task's process group (children included) with a wall-clock backstop, memory on every process and
on the group; the default memory cap is a fraction of the machine's memory."""

import multiprocessing
import time

import pytest

from remeshbench.bench.isolation import run_isolated
from remeshbench.bench.limits import MEMORY_FRACTION, default_memory_mb, machine_memory_mb
from remeshbench.datasets import procedural

pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(200)


def _spin(stop):
    while not stop.is_set():
        pass


@pytest.fixture
def loaded_cores():
    """Two busy processes per core for the duration of the test."""
    ctx = multiprocessing.get_context("fork")
    stop = ctx.Event()
    procs = [ctx.Process(target=_spin, args=(stop,), daemon=True)
             for _ in range(2 * (multiprocessing.cpu_count() or 1))]
    for p in procs:
        p.start()
    yield len(procs)
    stop.set()
    for p in procs:
        p.join(10)
        if p.is_alive():
            p.kill()


def test_a_fixed_cpu_amount_is_ok_under_a_limit_above_it_on_loaded_cores(mesh, loaded_cores):
    start = time.monotonic()
    r = run_isolated("_isolation_methods:BurnCPU", *mesh, params={"cpu": 2.0}, timeout=5,
                     wall_timeout=300)
    wall = time.monotonic() - start
    assert r.status == "ok", r.error
    assert 2.0 <= r.cpu_seconds < 5.0
    # the cores were shared: the same CPU work took longer on the wall clock, status unchanged
    assert r.wall_seconds >= r.cpu_seconds * 0.9 and wall >= r.wall_seconds


def test_cpu_over_the_limit_is_a_timeout_with_both_times(mesh):
    r = run_isolated("_isolation_methods:BurnCPU", *mesh, params={"cpu": 30.0}, timeout=1.5,
                     wall_timeout=120)
    assert r.status == "timeout" and "CPU" in r.error and "1.5 s" in r.error
    assert 1.5 <= r.cpu_seconds < 10 and r.wall_seconds >= 1.0
    assert r.limits == {"cpu_seconds": 1.5, "wall_seconds": 120.0,
                        "memory_mb": default_memory_mb()}


def test_cpu_of_a_child_process_counts(mesh):
    r = run_isolated("_isolation_methods:BurnCPU", *mesh, params={"cpu": 30.0, "child": True},
                     timeout=1.5, wall_timeout=120)
    assert r.status == "timeout" and r.cpu_seconds >= 1.5


def test_a_hang_without_cpu_meets_the_wall_backstop(mesh):
    r = run_isolated("_isolation_methods:Hang", *mesh, timeout=0.5)  # backstop 10 x 0.5 s
    assert r.status == "timeout" and "backstop" in r.error
    assert 5.0 <= r.wall_seconds < 30 and r.cpu_seconds < 0.5


def test_memory_spread_over_child_processes_is_oom(mesh):
    # three children of 400 MB each: every one under the 1000 MB cap, together over it
    r = run_isolated("_isolation_methods:HogInChildren", *mesh,
                     params={"mb": 400, "children": 3}, memory_mb=1000, timeout=60)
    assert r.status == "oom" and "1000 MB" in r.error, r.error


def test_the_default_memory_cap_is_a_fraction_of_the_machine(mesh):
    total = machine_memory_mb()
    assert default_memory_mb() == int(total * MEMORY_FRACTION)
    r = run_isolated("_isolation_methods:Identity", *mesh)
    assert r.status == "ok" and r.limits["memory_mb"] == default_memory_mb()
    assert run_isolated("_isolation_methods:Identity", *mesh, memory_mb=0).limits["memory_mb"] is None


def test_runs_show_the_memory_cap_in_force_in_run_json(mesh, tmp_path):
    from remeshbench.bench import runner
    from remeshbench.results import load_run

    plan = runner.plan_for_meshes([("s", *mesh)], ["_isolation_methods:Identity"], targets=[100],
                                  samples=500, window=[], timeout=30)
    limits = load_run(runner.execute(plan, tmp_path / "a", tty=False)).meta["limits"]["groups"]
    assert limits["quality"]["memory_mb"] == default_memory_mb()
    assert limits["quality"]["memory_source"].startswith(f"default: {MEMORY_FRACTION:g} of")
    assert limits["quality"]["cpu_seconds"] == 30 and limits["quality"]["wall_seconds"] == 300
    assert {t.memory_mb for t in plan.tasks} == {default_memory_mb()}
    plan = runner.plan_for_meshes([("s", *mesh)], ["_isolation_methods:Identity"], targets=[100],
                                  samples=500, window=[], memory_mb=0)
    limits = load_run(runner.execute(plan, tmp_path / "b", tty=False)).meta["limits"]["groups"]
    assert limits["quality"]["memory_mb"] is None and plan.tasks[0].memory_mb == 0


def test_remesh_reports_its_limits_and_takes_memory_mb(tmp_path, capsys):
    import json

    from remeshbench.cli import main
    from remeshbench.io import write_mesh

    src = tmp_path / "in.obj"
    write_mesh(src, *procedural.sphere(300))
    for extra, cap in (([], default_memory_mb()), (["--memory-mb", "0"], None),
                       (["--memory-mb", "2500"], 2500)):
        code = main(["remesh", str(src), str(tmp_path / "out.obj"), "--method", "csf",
                     "--target-vertices", "150", "--timeout", "60", "--json", *extra])
        record = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert code == 0, record
        assert record["limits"] == {"cpu_seconds": 60.0, "wall_seconds": 600.0, "memory_mb": cap}
        assert record["cpu_seconds"] > 0
    assert main(["remesh", str(src), str(tmp_path / "out.obj"), "--memory-mb", "-1"]) == 2


def test_a_run_holds_every_method_to_one_cpu_limit_and_records_a_timeout_with_both_times(
        mesh, tmp_path):
    """The limit is the group's, the same for ours (csf) and for any other method; a task past it
    is `timeout` in records.csv with the CPU and wall seconds it used."""
    from remeshbench.bench import runner
    from remeshbench.results import load_run

    plan = runner.plan_for_meshes(
        [("s", *mesh)], ["csf", {"name": "_isolation_methods:BurnCPU", "label": "burn",
                                 "params": {"cpu": 30.0}}],
        targets=[100], samples=500, window=[], timeout=3)
    assert {t.timeout for t in plan.tasks} == {3} and {t.wall_timeout for t in plan.tasks} == {30}
    frame = load_run(runner.execute(plan, tmp_path / "run", tty=False)).records
    row = {m: r for m, r in zip(frame["method"], frame.to_dict("records"))}
    assert row["csf"]["status"] == "ok", row["csf"]["error"]
    burn = row["burn"]
    assert burn["status"] == "timeout" and "CPU" in burn["error"]
    assert 3.0 <= burn["cpu_seconds"] < 15 and burn["wall_seconds"] >= 1.0
    assert burn["wall_seconds"] < 30  # judged on CPU: ended long before the wall backstop
