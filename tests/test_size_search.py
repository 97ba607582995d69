"""The one size-knob search: reaches the window on a monotone knob, records every try, and
raises SolverError with the closest result when the window cannot be reached; the worker and the
runner carry seconds / search_seconds / knob / knob_tries through."""

import math

import numpy as np
import pytest

from _size_methods import bias_estimate

from remeshbench.bench.isolation import run_isolated
from remeshbench.bench import runner
from remeshbench.results import load_run
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError, SolverError
from remeshbench.methods.size_search import (MAX_TRIES, WINDOW, current_window, in_window,
                                             learned_start, search_size, search_window)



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


def _aimed(count):
    """A ``first_run`` that aims by itself and lands at ``count`` (settling at knob 1.0)."""
    calls = []

    def first(x):
        calls.append(x)
        return np.zeros((count, 3)), np.zeros((1, 3), dtype=np.int64), {"aimed": True}, 1.0

    return first, calls


def test_an_aimed_first_run_inside_the_window_is_kept_after_one_run():
    # +8 %: outside the search's aim (5 %), inside the paper's window: accepted, as the single
    # run of a method that takes the count itself would be
    first, first_calls = _aimed(1080)
    run, calls = _fake(lambda x: 1000)
    v, _, info = search_size(run, knob="scale", start=2.0, target=1000, slope=-2.0,
                             first_run=first)
    s = info["size_search"]
    assert len(v) == 1080 and first_calls == [2.0] and calls == []
    assert s["stopped"] == "aimed first run inside the window" and s["tries"][0]["aimed"]
    assert s["final"] == 2.0 and s["tries"][0]["settled"] == 1.0


def test_an_aimed_first_run_outside_the_window_goes_on_from_where_it_settled():
    first, _ = _aimed(1500)  # settled at knob 1.0 with 1500 vertices; count ~ 1500 / x^2
    run, calls = _fake(lambda x: int(round(1500 / x**2)))
    v, _, info = search_size(run, knob="scale", start=2.0, target=1000, slope=-2.0,
                             first_run=first)
    assert abs(len(v) / 1000 - 1) <= 0.05 and calls[0] == pytest.approx(math.sqrt(1.5))
    assert len(info["size_search"]["tries"]) == 1 + len(calls)


def test_an_aimed_run_off_the_fixed_curve_is_no_bracket_end():
    # measured (csf, open_patch -> 3000 in a [0.95, 1.05] window): the in-loop run settled at
    # scale 1.381 with 2836 vertices while a fixed run there gives 3191 (count ~ 6097 / s^2);
    # as a bracket end the search crept towards 1.381 and stopped at 3191 after the cap
    def fixed(s):
        return int(round(6097 / s**2))

    def first(x):
        return np.zeros((2836, 3)), np.zeros((1, 3), dtype=np.int64), {}, 1.381

    run, calls = _fake(fixed)
    with search_window((0.95, 1.05)):
        v, _, info = search_size(run, knob="scale", start=1.183, target=3000, slope=-2.0,
                                 first_run=first)
    assert abs(len(v) / 3000 - 1) <= 0.05 and len(calls) <= 2
    assert calls[0] == pytest.approx(1.381 * math.sqrt(2836 / 3000))  # stepped from settled


def test_a_narrower_window_applies_to_every_search_and_is_recorded():
    first, _ = _aimed(1080)
    run, calls = _fake(lambda x: 1000 if x != 2.0 else 1080)
    with search_window((0.95, 1.05)):
        assert current_window() == (0.95, 1.05)
        v, _, info = search_size(run, knob="scale", start=2.0, target=1000, slope=-2.0,
                                 first_run=first)
        assert in_window(1040, 1000) and not in_window(1080, 1000)
    assert current_window() == WINDOW
    assert len(v) == 1000 and len(calls) == 1  # +8 % is outside it: the search went on
    assert info["size_search"]["window"] == [950.0, 1050.0]


def test_the_try_cap_is_shared_and_a_window_is_checked():
    run, calls = _fake(lambda x: 5000)
    with pytest.raises(SolverError):
        search_size(run, knob="h", start=1.0, target=1000, slope=-2.0)
    assert len(calls) == MAX_TRIES
    with pytest.raises(InvalidInputError, match="window"):
        search_size(run, knob="h", start=1.0, target=1000, slope=-2.0, window=(1.1, 1.3))


def test_final_seconds_is_one_run_with_the_shared_setup():
    run, _ = _fake(lambda x: max(1, int(round(1000 / x**2))))
    _, _, info = search_size(run, knob="h", start=0.5, target=1000, slope=-2.0,
                             setup_seconds=3.0)
    s = info["size_search"]
    kept = [t for t in s["tries"] if t["value"] == s["final"]][0]
    assert s["final_seconds"] == pytest.approx(3.0 + kept["seconds"])
    assert s["search_seconds"] >= 3.0 + sum(t["seconds"] for t in s["tries"]) - 1e-9


def _csf_at(monkeypatch, ratio):
    """csf whose area estimate is off so that a plain run from it lands near ``ratio`` x N."""
    from remeshbench.methods import csf

    v, f = procedural.torus_knot(6000, seed=3)
    monkeypatch.setitem(csf._EQUILIBRIUM_DENSITY, "paper", csf._EQUILIBRIUM_DENSITY["paper"])
    bias_estimate(v, f, 1500, ratio, iterations=1)
    return csf, v, f


@pytest.mark.slow
def test_csf_at_plus_eight_percent_is_ok_after_one_run(monkeypatch):
    csf, v, f = _csf_at(monkeypatch, 1.08)
    # iterations=1: the aimed first run has no iteration to rescale in, so it lands where the
    # (biased) estimate puts it
    out, _, info = csf.remesh(v, f, target_vertices=1500, iterations=1)
    assert 1.05 < len(out) / 1500 < 1.3, len(out)
    s = info["size_search"]
    assert info["target_reached"] and len(s["tries"]) == 1 and s["tries"][0]["aimed"]
    with search_window((0.9, 1.05)):  # the same run is not accepted in a narrower window
        out, _, info = csf.remesh(v, f, target_vertices=1500, iterations=1)
    assert len(info["size_search"]["tries"]) > 1 and abs(len(out) / 1500 - 1) <= 0.05


def test_a_learnt_start_is_aimed_and_reported():
    run, calls = _fake(lambda x: int(round(1000 * 1.08 / x**2)))  # +8 % at x = 1
    seen = []
    hint = {"knob": "h", "value": 1.0, "target": 1000, "source": "knob-cache"}
    with learned_start(hint, seen.append):
        v, _, info = search_size(run, knob="h", start=0.5, target=1000, slope=-2.0)
    s = info["size_search"]
    assert calls == [1.0] and len(v) == 1080 and s["stopped"] == "aimed first run inside the window"
    assert s["start"] == {"value": 1.0, "from": "knob-cache", "estimate": 0.5}
    assert seen == [{**s["tries"][0], "knob": "h"}]
    for other in ({**hint, "knob": "hmax"}, {**hint, "target": 999}):  # not this search's
        run, calls = _fake(lambda x: int(round(1000 / x**2)))
        with learned_start(other):
            search_size(run, knob="h", start=0.5, target=1000, slope=-2.0)
        assert calls[0] == 0.5


@pytest.mark.slow
@pytest.mark.parametrize("strategy", ["inloop", "search"])
def test_csf_repeats_its_result_in_one_run_from_the_knob_it_kept(strategy):
    # what the knob cache does on a rerun: the kept scale as the start, one run, same mesh
    from remeshbench.methods import csf

    v, f = procedural.torus_knot(6000, seed=5)
    a_v, a_f, a = csf.remesh(v, f, target_vertices=1500, target_strategy=strategy,
                             target_tolerance=0.01, window=(0.99, 1.01))
    hint = {"knob": "scale", "value": a["size_search"]["final"], "target": 1500,
            "source": "knob-cache"}
    with learned_start(hint):
        b_v, b_f, b = csf.remesh(v, f, target_vertices=1500, target_strategy=strategy,
                                 target_tolerance=0.01, window=(0.99, 1.01))
    assert len(b["size_search"]["tries"]) == 1 and b["size_search"]["start"]["from"] == "knob-cache"
    assert np.array_equal(a_v, b_v) and np.array_equal(a_f, b_f)
