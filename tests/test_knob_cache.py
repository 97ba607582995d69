"""Searches that learn: a size search starts from the knob an earlier task kept (this run, a
resumed run, or the machine's knob cache), needs one run when that lands in the window again,
and still records every try; --no-knob-cache searches from scratch."""

import json

import numpy as np
import pytest

from remeshbench.bench import runner
from remeshbench.bench.knob_cache import KnobTable, knob_key
from remeshbench.results import load_run
from remeshbench.datasets import procedural
from remeshbench.methods.size_search import learned_start, search_size

pytestmark = pytest.mark.usefixtures("child_sees_test_methods")

METRIC_COLUMNS = ("vertices", "faces", "Hd", "Md", "Q_min", "Q_avg", "Hd_vertex")


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(400)


def _fake(count_of):
    calls = []

    def run(x):
        calls.append(x)
        return np.zeros((count_of(x), 3)), np.zeros((1, 3), dtype=np.int64), {"x": x}

    return run, calls


def test_a_hint_in_the_window_is_one_run():
    count = lambda x: int(round(10000 / x**2))  # noqa: E731
    run, calls = _fake(count)
    v, _, info = search_size(run, knob="h", start=1.0, target=1000, slope=-2.0)
    first = info["size_search"]
    assert len(calls) >= 2 and first["start"] == {"value": 1.0, "from": "estimate"}
    run2, calls2 = _fake(count)
    seen = []
    with learned_start({"knob": "h", "value": first["final"], "target": 1000,
                        "source": "knob-cache"}, seen.append):
        v2, _, info2 = search_size(run2, knob="h", start=1.0, target=1000, slope=-2.0)
    assert calls2 == [first["final"]] and len(v2) == len(v)
    again = info2["size_search"]
    assert again["start"]["from"] == "knob-cache" and again["start"]["estimate"] == 1.0
    # each try reported as it finished, as recorded (a try may carry more keys, e.g. "aimed")
    keys = ("value", "vertices", "seconds")
    assert [{k: t[k] for k in keys} for t in again["tries"]] == [{k: t[k] for k in keys} for t in seen]
    assert seen[0]["knob"] == "h"


def test_a_hint_for_another_knob_or_target_is_ignored():
    run, calls = _fake(lambda x: int(round(10000 / x**2)))
    with learned_start({"knob": "other", "value": 3.16, "target": 1000}):
        search_size(run, knob="h", start=1.0, target=1000, slope=-2.0)
    assert calls[0] == 1.0
    run, calls = _fake(lambda x: int(round(10000 / x**2)))
    with learned_start({"knob": "h", "value": 3.16, "target": 999}):
        search_size(run, knob="h", start=1.0, target=1000, slope=-2.0)
    assert calls[0] == 1.0


def test_a_hint_outside_the_window_goes_on_searching():
    run, calls = _fake(lambda x: int(round(10000 / x**2)))
    with learned_start({"knob": "h", "value": 1.0, "target": 1000}):
        v, _, info = search_size(run, knob="h", start=5.0, target=1000, slope=-2.0)
    assert calls[0] == 1.0 and len(calls) >= 2 and abs(len(v) / 1000 - 1) <= 0.05


def _plan(mesh, methods, **keys):
    return runner.plan_for_meshes([("sphere", *mesh)], methods, targets=[150], samples=2000,
                                  **keys)


def _rows(out):
    return {r["method"]: r for r in load_run(out).records.to_dict("records")}


def test_a_rerun_with_the_knob_cache_needs_one_try_and_gives_the_same_numbers(
        tmp_path, mesh, knob_cache_of_the_test):
    methods = ["_size_methods:Monotone", "_isolation_methods:Identity"]
    first = _rows(runner.execute(_plan(mesh, methods), tmp_path / "first", tty=False))
    cached = [json.loads(line) for line in knob_cache_of_the_test.read_text().splitlines()]
    assert {e["method"] for e in cached} == set(methods)
    rerun_out = runner.execute(_plan(mesh, methods), tmp_path / "rerun", tty=False)
    rerun = _rows(rerun_out)
    a, b = first["_size_methods:Monotone"], rerun["_size_methods:Monotone"]
    assert a["status"] == b["status"] == "ok" and a["tries"] >= 2 and b["tries"] == 1
    assert b["info"]["size_search"]["start"]["from"] == "knob-cache"
    assert b["knob_tries"][0]["value"] == a["info"]["size_search"]["final"]
    for column in METRIC_COLUMNS:
        assert a[column] == b[column], column
    # every try is recorded, and `seconds` is the kept run alone in both runs, not the search
    assert len(a["knob_tries"]) == a["tries"] and len(b["knob_tries"]) == 1
    for r in (a, b):
        assert r["seconds"] == r["info"]["size_search"]["final_seconds"] <= r["search_seconds"]
    assert a["seconds"] < sum(t["seconds"] for t in a["knob_tries"])
    assert load_run(rerun_out).meta["knob_cache"]["hints"] == 1
    # opting out: the search starts from the estimate again, and nothing is read or written
    plan = _plan(mesh, methods)
    plan.spec.knob_cache = False
    size = knob_cache_of_the_test.stat().st_size
    fresh_out = runner.execute(plan, tmp_path / "fresh", tty=False)
    fresh = _rows(fresh_out)["_size_methods:Monotone"]
    assert fresh["tries"] == a["tries"] and fresh["info"]["size_search"]["start"]["from"] == "estimate"
    assert knob_cache_of_the_test.stat().st_size == size
    assert load_run(fresh_out).meta["knob_cache"] == {"path": None, "enabled": False,
                                                     "entries_loaded": 0, "hints": 0}


def test_later_tasks_of_a_run_learn_from_earlier_ones(tmp_path, mesh):
    plan = _plan(mesh, ["_size_methods:Monotone"], repeats=2, window=[0.9, 1.3])
    plan.spec.jobs = 1  # one at a time: repeat 1 starts after repeat 0 finished
    plan.spec.knob_cache = False  # only what this run learns
    out = runner.execute(plan, tmp_path / "run", tty=False)
    rows = sorted(load_run(out).records.to_dict("records"), key=lambda r: r["repeat"])
    assert rows[0]["tries"] >= 2 and rows[1]["tries"] == 1
    assert rows[1]["vertices"] == rows[0]["vertices"]


def test_a_resumed_run_starts_from_its_own_records(tmp_path, mesh):
    plan = _plan(mesh, ["_size_methods:Monotone"], repeats=2)
    plan.spec.knob_cache = False
    first_task = plan.tasks[0]
    half = runner.Plan(plan.spec, plan.methods, {}, meshes=plan.meshes, tasks=[first_task])
    runner.execute(half, tmp_path / "run", tty=False)
    out = runner.execute(plan, tmp_path / "run", tty=False, resume=True)
    rows = {r["repeat"]: r for r in load_run(out).records.to_dict("records")}
    assert rows[0]["tries"] >= 2 and rows[1]["tries"] == 1


class _Task:
    name, method_version, params, mesh_sha256, target = "m", "1", {}, "abc", 1000
    key, mesh_vertices = "k", 5000


def _searched(status, final, count):
    return {"status": status, "knob": "h", "target_vertices": 1000,
            "info": {"size_search": {"final": final, "window": [900.0, 1300.0],
                                     "tries": [{"value": 1.0, "vertices": 10000, "seconds": 9.0},
                                               {"value": final, "vertices": count,
                                                "seconds": 9.0}]}}}


def test_only_a_kept_knob_inside_the_window_is_learnt():
    table = KnobTable()
    table.learn(_Task, _searched("ok", 3.0, 1100))
    assert table.hint(_Task) == {"knob": "h", "value": 3.0, "target": 1000, "vertices": 1100,
                                 "source": "knob-cache"}
    for status, count in (("target_not_reached", 2000), ("ok", 2000), ("timeout", 1100),
                          ("crash", 1100)):
        table = KnobTable()
        record = _searched(status, 3.0, count)
        if status in ("timeout", "crash"):  # only the tries it finished, no kept run
            record = {"status": status, "knob": "h", "target_vertices": 1000, "info": {},
                      "knob_tries": record["info"]["size_search"]["tries"]}
        table.learn(_Task, record)
        assert table.hint(_Task) is None, status
    assert knob_key("m", "1", {}, "abc", 1000) != knob_key("m", "2", {}, "abc", 1000)


def test_a_timed_out_search_records_the_tries_it_finished(mesh):
    from remeshbench.bench.isolation import run_isolated

    r = run_isolated("_size_methods:SlowMonotone", *mesh, target_vertices=150, timeout=2.0,
                     wall_timeout=60)
    assert r.status == "timeout" and r.knob == "length"
    assert r.tries >= 1 and all(t["vertices"] for t in r.knob_tries)


def test_expected_costs_use_what_was_learnt():
    class T:
        def __init__(self, key, name, vertices):
            self.key, self.name, self.mesh_vertices = key, name, vertices
            self.method_version, self.params, self.mesh_sha256, self.target = "1", {}, key, 10

    table = KnobTable()
    slow = T("a", "slow", 1000)
    table.learn(slow, {"status": "ok", "wall_seconds": 50.0})
    costs = table.expected_costs([slow, T("b", "slow", 2000), T("c", "fast", 1000)])
    assert costs["a"] == 50.0 and costs["b"] == pytest.approx(100.0)
    assert costs["c"] == pytest.approx(50.0)  # a method never seen: the median rate
