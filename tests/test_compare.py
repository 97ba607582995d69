"""`remeshbench compare` on hand-made runs with known changes: each gets its mark, the exit code
says whether a CI must fail."""

import json

import pytest

from _legacy_results import write_legacy_results
from remeshbench.bench.compare import Threshold, compare_runs, parse_threshold, render_markdown
from remeshbench.results import RunWriter
from remeshbench.cli import main
from remeshbench.errors import InvalidInputError


def _record(mesh, method, repeat=0, **values):
    record = {"task_key": f"{mesh}-{method}-{repeat}", "group": "quality", "suite": "hand",
              "mesh": mesh, "mesh_sha256": "sha-" + mesh, "method": method,
              "method_version": "1.0", "params": {}, "target_vertices": 100, "repeat": repeat,
              "seed": 0, "status": "ok", "seconds": 1.0, "Q_min": 0.5, "Q_avg": 0.8,
              "Hd": 0.01, "vertices": 100, "edge_manifold": True}
    record.update(values)
    return record


def _write(path, records, commit="aaaa", version="0.1.0", date="2026-01-01T00:00:00+00:00"):
    writer = RunWriter(path)
    writer.write_meta({"environment": {"timestamp": date, "cpu": "x", "cores": 2,
                                       "packages": {"remeshbench": version},
                                       "git": {"commit": commit, "dirty": False}},
                       "spec": {}, "meshes": {}})
    for record in records:
        writer.append(record)
    return path


def _timed(mesh, method, times, **values):
    return [_record(mesh, method, repeat=i, seconds=t, **values) for i, t in enumerate(times)]


def make_runs(tmp_path):
    """BASE and NEW runs with one known change of each kind (also docs/track-regressions.md)."""
    base = [
        *_timed("m1", "A", [1.0]),                                   # regression in NEW
        *_timed("m2", "A", [1.0], status="exception", error="boom"),  # fixed in NEW
        *_timed("m1", "B", [1.0]),                                   # newly failing in NEW
        *_timed("m2", "B", [1.0]),                                   # version bump in NEW
        *_timed("m3", "A", [1.0, 1.3, 0.9]),                         # timing noise
        *_timed("m4", "A", [1.0, 1.02, 0.98]),                       # real slowdown
        *_timed("m3", "B", [1.0]),                                   # one sample each: noisy
        *_timed("m4", "B", [1.0]),                                   # better Hd
        *_timed("m5", "B", [1.0]),                                   # untouched
    ]
    new = [
        *_timed("m1", "A", [1.0], Q_min=0.4),
        *_timed("m2", "A", [1.0]),
        *_timed("m1", "B", [1.0], status="crash", error="killed by signal 11 (SIGSEGV)"),
        *_timed("m2", "B", [1.0], method_version="2.0", Q_min=0.1),
        *_timed("m3", "A", [1.2, 1.05, 1.4]),
        *_timed("m4", "A", [2.0, 2.1, 1.9]),
        *_timed("m3", "B", [3.0]),
        *_timed("m4", "B", [1.0], Hd=0.005),
        *_timed("m5", "B", [1.0]),
    ]
    return _write(tmp_path / "base", base), _write(tmp_path / "new", new, commit="bbbb")


@pytest.fixture()
def runs(tmp_path):
    return make_runs(tmp_path)


def _marks(comparison):
    return {(e.key["mesh"], e.key["method"]): e for e in comparison.entries}


def test_each_known_change_gets_its_mark(runs):
    marks = _marks(compare_runs(*runs))
    assert marks["m1", "A"].mark == "worse"
    assert [c.metric for c in marks["m1", "A"].changes] == ["Q_min"]
    assert marks["m2", "A"].mark == "fixed"
    assert marks["m1", "B"].mark == "newly failing" and "crash" in marks["m1", "B"].reason
    assert marks["m2", "B"].mark == "not comparable"
    assert "method version" in marks["m2", "B"].reason
    assert marks["m3", "A"].mark == "unchanged"  # the medians differ by > 10 %, inside the spread
    assert [c.mark for c in marks["m3", "A"].changes] == ["noisy"]
    assert marks["m4", "A"].mark == "worse"
    assert [(c.metric, c.mark) for c in marks["m4", "A"].changes] == [("seconds", "worse")]
    assert marks["m3", "B"].mark == "unchanged"  # x3 on one sample each: never judged
    assert marks["m3", "B"].changes[0].mark == "noisy"
    assert marks["m4", "B"].mark == "better"
    assert marks["m5", "B"].mark == "unchanged" and not marks["m5", "B"].changes


def test_exit_code_fails_on_regression_and_new_failure(runs, capsys):
    assert main(["compare", str(runs[0]), str(runs[1])]) == 1
    out = capsys.readouterr().out
    assert out.startswith("**remeshbench compare: FAIL**")
    # only changed rows in the table; unchanged ones counted
    assert "| m5 |" not in out and "3 unchanged task(s) not shown" in out
    assert len(out.splitlines()) < 25


def test_same_run_twice_passes(runs, capsys):
    assert main(["compare", str(runs[0]), str(runs[0])]) == 0
    assert "9 unchanged" in capsys.readouterr().out


def test_a_fix_and_an_improvement_alone_pass(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0], status="timeout")
                  + _timed("n", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0], Q_avg=0.9))
    c = compare_runs(base, new)
    assert [e.mark for e in c.entries] == ["fixed", "better"] and not c.failed
    assert main(["compare", str(base), str(new)]) == 0


def test_threshold_allows_a_small_loss(runs):
    c = compare_runs(*runs, thresholds={"Q_min": Threshold(absolute=0.2)})
    assert _marks(c)["m1", "A"].mark == "unchanged"
    c = compare_runs(*runs, thresholds={"Q_min": Threshold(relative=0.1)})  # 0.1 > 10 % of 0.5
    assert _marks(c)["m1", "A"].mark == "worse"


def test_threshold_on_a_directionless_metric_judges_drift(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0], vertices=120))
    assert compare_runs(base, new).entries[0].mark == "unchanged"  # no direction, not judged
    c = compare_runs(base, new, thresholds={"vertices": Threshold(relative=0.05)})
    assert c.entries[0].mark == "worse" and c.failed


def test_ignore_version_compares_across_a_bump(runs):
    c = compare_runs(*runs, ignore=("method_version",))
    assert _marks(c)["m2", "B"].mark == "worse"  # Q_min 0.5 -> 0.1 is now seen


def test_checksum_and_params_make_tasks_not_comparable(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0], mesh_sha256="other")
                 + _timed("n", "A", [1.0], params={"iterations": 3}))
    reasons = [e.reason for e in compare_runs(base, new).entries]
    assert "input checksum" in reasons[0] and "parameters" in reasons[1]


def test_a_task_in_one_run_only_is_not_comparable(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0]) + _timed("m", "C", [1.0]))
    c = compare_runs(base, new)
    assert [(e.key["method"], e.mark, e.reason) for e in c.entries] == [
        ("A", "unchanged", ""), ("C", "not comparable", "only in NEW")]


def test_per_method_aggregate_geomean_and_mean_difference(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [2.0], Q_avg=0.7)
                 + _timed("n", "A", [0.5], Q_avg=0.8))
    (agg,) = compare_runs(base, new).methods
    assert agg["time_ratio_geomean"] == pytest.approx(1.0)  # sqrt(2 * 0.5)
    assert agg["mean_diff"]["Q_avg"] == pytest.approx(-0.05)
    assert agg["worse"] == 1 and agg["tasks"] == 2


def test_json_and_html_formats(runs, capsys):
    assert main(["compare", str(runs[0]), str(runs[1]), "--format", "json"]) == 1
    document = json.loads(capsys.readouterr().out)
    assert document["failed"] and document["counts"]["newly failing"] == 1
    assert document["counts"]["not comparable"] == 1
    assert main(["compare", str(runs[0]), str(runs[1]), "--format", "html"]) == 1
    assert "<table>" in capsys.readouterr().out


def test_legacy_result_file_against_a_run_directory(tmp_path):
    legacy = write_legacy_results(tmp_path / "results.json", {
        "environment": {}, "config": {"suite": "hand", "seed": 0, "params": {}},
        "meshes": {"m": {"sha256_arrays": "sha-m"}}, "mesh_failures": [],
        "rows": [{"mesh": "m", "method": "A", "method_version": "1.0", "status": "ok",
                  "target_vertices": 100, "seconds": 1.0,
                  "metrics": {"Q_min": 0.5, "Q_avg": 0.8, "Hd": 0.01, "vertices": 100}}]})
    new = _write(tmp_path / "n", _timed("m", "A", [1.0], Q_min=0.3))
    (entry,) = compare_runs(legacy, new).entries  # no group in the legacy file: matched without
    assert entry.mark == "worse"


def test_bad_threshold_and_missing_run_are_exit_2(runs, tmp_path, capsys):
    assert main(["compare", str(runs[0]), str(runs[1]), "--threshold", "Qmin"]) == 2
    assert "InvalidInputError" in capsys.readouterr().err
    assert main(["compare", str(runs[0]), str(tmp_path / "nothing")]) == 2
    with pytest.raises(InvalidInputError):
        parse_threshold("no_such_metric=1")
    assert parse_threshold("Hd=10%") == ("Hd", Threshold(relative=0.1))


def test_markdown_names_both_runs(runs):
    text = render_markdown(compare_runs(*runs))
    assert "@ aaaa" in text and "@ bbbb" in text
