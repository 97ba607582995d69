"""Cross-mesh summaries compare like with like (issue 17 item 5): medians over the meshes where
every compared method is ok, failures beside, in the terminal summary and the leaderboard."""

import pandas as pd
import pytest

from remeshbench.bench.summary import NOT_RUN, common_medians, common_meshes, failures_text
from remeshbench.reports.leaderboard import leaderboard, pareto_front


def _records(rows):
    base = {"group": "quality", "target_vertices": 100.0, "repeat": 0}
    return pd.DataFrame([{**base, **r} for r in rows])


@pytest.fixture()
def records():
    # A is good on the easy meshes and poor on the hard one; B fails the hard one, so over "its
    # own" meshes B would look better than A when it is not
    rows = []
    for mesh, a, b in (("easy1", 0.6, 0.5), ("easy2", 0.6, 0.5), ("hard", 0.1, None)):
        rows.append({"mesh": mesh, "method": "A", "status": "ok", "Q_min": a, "Hd": 0.01})
        rows.append({"mesh": mesh, "method": "B", "status": "ok" if b else "timeout",
                     "Q_min": b, "Hd": 0.02})
        rows.append({"mesh": mesh, "method": "C", "status": "unavailable"})
    return _records(rows)


def test_common_meshes_and_failures(records):
    sel = common_meshes(records)
    assert sel.methods == ["A", "B"] and sel.not_compared == {"C": "unavailable"}
    assert {key[1] for key in sel.cases} == {"easy1", "easy2"} and sel.total == 3
    assert sel.failures["B"] == {"timeout": 1} and not sel.failures["A"]
    assert "2 of 3 meshes where all 2 compared methods are ok" in sel.note()
    assert "C (unavailable)" in sel.note()


def test_medians_are_over_the_common_meshes(records):
    table, _ = common_medians(records, ["Q_min"])
    table = table.set_index("method")
    assert table.loc["A", "Q_min"] == pytest.approx(0.6)  # not 0.6 over 3 meshes with the 0.1
    assert table.loc["B", "Q_min"] == pytest.approx(0.5)
    assert table.loc["B", "failed"] == 1 and table.loc["B", "ok"] == 2
    assert not table.loc["C", "compared"] and table.loc["C", "Q_min"] != table.loc["C", "Q_min"]
    assert failures_text(table.loc["B", "failures"]) == "1 timeout"


def test_a_failed_repeat_or_a_missing_task_leaves_the_mesh_out():
    records = _records([
        {"mesh": "m1", "method": "A", "status": "ok", "Q_min": 0.5},
        {"mesh": "m1", "method": "B", "status": "ok", "Q_min": 0.4},
        {"mesh": "m2", "method": "A", "status": "ok", "Q_min": 0.9},
        {"mesh": "m2", "method": "A", "status": "crash", "repeat": 1},
        {"mesh": "m2", "method": "B", "status": "ok", "Q_min": 0.9},
        {"mesh": "m3", "method": "A", "status": "ok", "Q_min": 0.9},  # B has no record here
    ])
    sel = common_meshes(records)
    assert [key[1] for key in sel.cases] == ["m1"]
    assert sel.failures["A"] == {"crash": 1} and sel.failures["B"] == {NOT_RUN: 1}


def test_pareto_front():
    points = [(0.01, 0.5), (0.02, 0.7), (0.03, 0.6), (0.005, 0.1), (float("nan"), 0.9)]
    assert pareto_front(points) == [3, 0, 1]  # (0.03, 0.6) is beaten by (0.02, 0.7)


def test_leaderboard_and_terminal_summary_use_the_common_meshes(tmp_path):
    from remeshbench.bench import runner
    from remeshbench.results import RunWriter, load_run

    writer = RunWriter(tmp_path / "run")
    writer.write_meta({"spec": {}, "methods": {"quality": [{"label": "A"}, {"label": "B"}]}})
    for mesh, a, b in (("easy1", 0.6, 0.5), ("easy2", 0.6, 0.5), ("hard", 0.1, None)):
        for method, q in (("A", a), ("B", b)):
            writer.append({"task_key": f"{mesh}-{method}", "group": "quality", "mesh": mesh,
                           "method": method, "target_vertices": 100,
                           "status": "ok" if q else "timeout", "Q_min": q, "Hd": 0.01,
                           "seconds": 1.0})
    text = runner.format_summary(runner.summarize(tmp_path / "run"))
    assert "2 of 3 meshes where all 2 compared methods are ok" in text
    assert "1 timeout" in text and "0.600" in text  # A over the easy meshes, not 0.433
    board = leaderboard(load_run(tmp_path / "run"))
    rows = board.table.set_index("method")
    assert rows.loc["A", "Q_min"] == pytest.approx(0.6) and rows.loc["A", "front"]
    assert "2 of 3 meshes" in board.caption()


def test_terminal_summary_counts_the_tasks_a_rerun_may_flip(tmp_path):
    # ok tasks above limit / LIMIT_NOISE and the timeouts are named (their status may change on
    # a rerun of the same work on this machine); tasks far below the limit are not
    from remeshbench.bench import runner
    from remeshbench.results import RunWriter

    writer = RunWriter(tmp_path / "run")
    writer.write_meta({"spec": {}, "methods": {"quality": [{"label": "A"}]},
                       "limits": {"groups": {"quality": {"cpu_seconds": 16.0}}}})
    for mesh, status, cpu in (("a", "ok", 2.0), ("b", "ok", 9.0), ("c", "ok", 12.0),
                              ("d", "timeout", 16.2)):
        writer.append({"task_key": mesh, "group": "quality", "mesh": mesh, "method": "A",
                       "target_vertices": 100, "status": status, "Q_min": 0.5, "Hd": 0.01,
                       "seconds": 1.0, "cpu_seconds": cpu})
    text = runner.format_summary(runner.summarize(tmp_path / "run"))
    assert "2 ok tasks used more than 8 of the 16 CPU s limit and 1 timed out" in text
    writer.write_meta({"spec": {}, "methods": {"quality": [{"label": "A"}]},
                       "limits": {"groups": {"quality": {"cpu_seconds": 600.0}}}})
    text = runner.format_summary(runner.summarize(tmp_path / "run"))
    assert "0 ok tasks used more than 300 of the 600 CPU s limit and 1 timed out" in text
