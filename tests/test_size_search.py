"""The one size-knob search: reaches the window on a monotone knob, records every try, and
raises SolverError with the closest result when the window cannot be reached; the worker and the
runner carry seconds / search_seconds / knob / knob_tries through."""

import math

import numpy as np
import pytest

from remeshbench.bench.isolation import run_isolated
from remeshbench.bench import runner
from remeshbench.results import load_run
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError, SolverError
from remeshbench.methods.size_search import in_window, search_size



pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


def _fake(count_of):
    calls = []

    def run(x):
        calls.append(x)
        n = count_of(x)
        return np.zeros((n, 3)), np.zeros((1, 3), dtype=np.int64), {"x": x}

    return run, calls


@pytest.mark.parametrize("exponent, factor", [(2.0, 1.0), (2.6, 3.0), (1.5, 0.2)])
def test_monotone_length_knob_lands_within_five_percent(exponent, factor):
    # the search assumes slope -2; the true exponent and scale differ
    run, calls = _fake(lambda x: max(1, int(round(factor * 10000 / x**exponent))))
    v, _, info = search_size(run, knob="h", start=1.0, target=500, slope=-2.0)
    s = info["size_search"]
    assert abs(len(v) / 500 - 1) <= 0.05
    assert len(s["tries"]) == len(calls) <= 6
    assert [t["value"] for t in s["tries"]] == calls
    assert s["final"] == calls[-1] and info["x"] == s["final"]
    assert s["search_seconds"] >= sum(t["seconds"] for t in s["tries"]) - 1e-9


def test_count_like_integer_knob():
    run, calls = _fake(lambda n: int(n * 0.8) + 7)
    v, _, info = search_size(run, knob="budget", start=1000, target=1000, slope=1.0, integer=True)
    assert abs(len(v) - 1000) <= 50 and all(isinstance(c, int) for c in calls)


def test_unreachable_window_raises_with_the_closest_result():
    # the count jumps from far below to far above the target: no value lands in the window
    run, calls = _fake(lambda x: 200 if x > 1.0 else 5000)
    with pytest.raises(SolverError, match="outside the window") as err:
        search_size(run, knob="h", start=0.7, target=1000, slope=-2.0, max_tries=5)
    v, f, info = err.value.result
    assert len(calls) == 5 and len(info["size_search"]["tries"]) == 5
    assert len(v) in (200, 5000) and not in_window(len(v), 1000)


def test_first_try_inside_tolerance_stops_at_once():
    run, calls = _fake(lambda x: 1010)
    search_size(run, knob="h", start=2.0, target=1000, slope=-2.0)
    assert calls == [2.0]


def test_bad_start_is_a_typed_error():
    run, _ = _fake(lambda x: 10)
    with pytest.raises(InvalidInputError, match="start"):
        search_size(run, knob="h", start=0.0, target=10, slope=-2.0)


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(300)


def test_worker_reports_final_run_seconds_and_every_try(mesh):
    r = run_isolated("_size_methods:Monotone", *mesh, target_vertices=300)
    assert r.status == "ok", r.error
    assert in_window(len(r.vertices), 300) and r.knob == "length"
    assert r.tries == len(r.knob_tries) >= 2
    assert r.knob_tries[-1]["vertices"] == len(r.vertices) or in_window(len(r.vertices), 300)
    final = r.info["size_search"]["final_seconds"]
    assert math.isclose(r.seconds, final) and r.search_seconds >= sum(
        t["seconds"] for t in r.knob_tries) >= r.seconds


def test_worker_keeps_the_mesh_when_the_window_is_missed(mesh):
    r = run_isolated("_size_methods:Stuck", *mesh, target_vertices=300)
    assert r.status == "target_not_reached" and "outside the window" in r.error
    assert len(r.vertices) == 900 and r.tries == 6 and r.knob == "length"


def test_runner_rows_carry_the_search(tmp_path, mesh):
    plan = runner.plan_for_meshes([("s", *mesh)], ["_size_methods:Monotone", "_size_methods:Stuck"],
                                  targets=[150], samples=2000)
    out = runner.execute(plan, tmp_path / "run", tty=False)
    rows = {r["method"]: r for r in load_run(out).records.to_dict("records")}
    ok, stuck = rows["_size_methods:Monotone"], rows["_size_methods:Stuck"]
    assert ok["status"] == "ok" and ok["knob"] == "length" and ok["tries"] >= 2
    assert ok["search_seconds"] >= ok["seconds"] and len(ok["knob_tries"]) == ok["tries"]
    assert stuck["status"] == "target_not_reached" and stuck["vertices"] == 900


def test_a_failing_later_try_keeps_the_best_so_far():
    def run(x):
        if x != 1.0:
            raise RuntimeError("binary rejects this value")
        return np.zeros((900, 3)), np.zeros((1, 3), dtype=np.int64), {}

    v, _, info = search_size(run, knob="h", start=1.0, target=1000, slope=-2.0)
    tries = info["size_search"]["tries"]
    assert len(v) == 900 and len(tries) == 2 and "rejects" in tries[1]["error"]
    with pytest.raises(RuntimeError, match="rejects"):
        search_size(run, knob="h", start=2.0, target=1000, slope=-2.0)
