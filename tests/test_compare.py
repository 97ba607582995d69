"""`remeshbench compare` on hand-made runs with known changes: each gets its mark, and the exit
code is what a CI gate needs (0 clean, 1 a regression, 2 could not compare). The runs a gate
must fail -- a missing task, an empty or unfinished NEW, a version bump that halves Q_min --
fail it; a change inside a metric's declared noise does not."""

import json
import math

import pytest

from _legacy_results import write_legacy_results
from remeshbench.bench.compare import Threshold, compare_runs, default_thresholds, parse_threshold
from remeshbench.bench.compare_report import render_markdown, summary_line
from remeshbench.bench.compare_stats import ALPHA, MIN_REPEATS, judge_times
from remeshbench.cli import main
from remeshbench.errors import InvalidInputError
from remeshbench.results import METRICS, RunWriter


def _record(mesh, method, repeat=0, **values):
    record = {"task_key": f"{mesh}-{method}-{repeat}", "group": "quality", "suite": "hand",
              "mesh": mesh, "mesh_sha256": "sha-" + mesh, "method": method,
              "method_version": "1.0", "params": {}, "target_vertices": 100, "repeat": repeat,
              "seed": 0, "status": "ok", "seconds": 1.0, "Q_min": 0.5, "Q_avg": 0.8,
              "Hd": 0.01, "vertices": 100, "edge_manifold": True}
    record.update(values)
    return record


def _write(path, records, commit="aaaa", version="0.1.0", date="2026-01-01T00:00:00+00:00",
           **meta):
    writer = RunWriter(path)
    writer.write_meta({"environment": {"timestamp": date, "cpu": "x", "cores": 2,
                                       "packages": {"remeshbench": version},
                                       "git": {"commit": commit, "dirty": False}},
                       "spec": {}, "meshes": {}, **meta})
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
        *_timed("m2", "B", [1.0]),                                   # version bump, Q_min down
        *_timed("m3", "A", [1.0, 1.3, 0.9]),                         # timing noise
        *_timed("m4", "A", [1.0, 1.02, 0.98]),                       # real slowdown
        *_timed("m3", "B", [1.0]),                                   # one sample each: noisy
        *_timed("m4", "B", [1.0]),                                   # better Hd
        *_timed("m5", "B", [1.0]),                                   # untouched
        *_timed("m6", "B", [1.0]),                                   # missing from NEW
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
        *_timed("m5", "B", [1.0], Q_min=0.505, Hd=0.0104),            # inside the noise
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
    # a version bump is compared, and says so: "I changed my remesher" must fail the gate
    assert marks["m2", "B"].mark == "worse"
    assert marks["m2", "B"].changed == ["version changed: 1.0 -> 2.0"]
    assert marks["m2", "B"].summary().startswith("version changed: 1.0 -> 2.0; Q_min 0.5 -> 0.1")
    assert marks["m3", "A"].mark == "unchanged"  # the medians differ by > 10 %, not significant
    assert [c.mark for c in marks["m3", "A"].changes] == ["noisy"]
    assert marks["m4", "A"].mark == "worse"
    assert [(c.metric, c.mark) for c in marks["m4", "A"].changes] == [("seconds", "worse")]
    assert marks["m4", "A"].changes[0].describe().startswith("seconds x2.00 [95% CI 1.")
    assert marks["m3", "B"].mark == "unchanged"  # x3 on one sample each: never judged
    assert marks["m3", "B"].changes[0].mark == "noisy"
    assert "3 a side needed" in marks["m3", "B"].changes[0].note
    assert marks["m4", "B"].mark == "better"
    assert marks["m5", "B"].mark == "unchanged" and not marks["m5", "B"].changes
    assert marks["m6", "B"].mark == "missing"


def test_exit_code_and_the_summary_line(runs, capsys):
    assert main(["compare", str(runs[0]), str(runs[1])]) == 1
    captured = capsys.readouterr()
    assert captured.out.startswith("**remeshbench compare: FAIL**")
    # only changed rows in the table; unchanged ones counted
    assert "| m5 |" not in captured.out and "3 unchanged task(s) not shown" in captured.out
    assert captured.err.strip().splitlines()[-1] == (
        "remeshbench compare: FAIL: 3 worse, 1 missing, 1 newly failing, 3 unchanged; 1 fixed, "
        "1 better; 1 changed pair (version, parameters, input or seed)")


def test_same_run_twice_passes(runs, capsys):
    assert main(["compare", str(runs[0]), str(runs[0])]) == 0
    assert "0 worse, 0 missing, 0 newly failing, 10 unchanged" in capsys.readouterr().err


def test_a_missing_task_fails_and_is_allowed_on_purpose(tmp_path, capsys):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0]))
    c = compare_runs(base, new)
    assert [(e.key["mesh"], e.mark) for e in c.entries] == [("m", "unchanged"), ("n", "missing")]
    assert c.failed and c.exit_code == 1
    assert any("different meshes: only in BASE ['n']" in w for w in c.warnings)
    assert main(["compare", str(base), str(new)]) == 1
    assert main(["compare", str(base), str(new), "--allow-missing"]) == 0
    assert "1 missing" in capsys.readouterr().err


def test_a_task_only_in_new_is_a_different_set_of_methods(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0]) + _timed("m", "C", [1.0]))
    c = compare_runs(base, new)
    assert [(e.key["method"], e.mark) for e in c.entries] == [("A", "unchanged"), ("C", "new")]
    assert c.exit_code == 1 and compare_runs(base, new, allow_missing=True).exit_code == 0


def test_an_empty_new_run_cannot_pass(tmp_path, capsys):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    empty = _write(tmp_path / "n", [])
    c = compare_runs(base, empty)
    assert c.fatal and c.exit_code == 2 and c.verdict == "could not compare"
    assert main(["compare", str(base), str(empty)]) == 2
    assert main(["compare", str(base), str(empty), "--allow-missing"]) == 2
    assert "has no records" in capsys.readouterr().err


def test_an_unfinished_run_fails(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0]),
                  finished="2026-01-01T01:00:00+00:00", tasks_total=2)
    cut = _write(tmp_path / "n", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0]),
                 finished=None, tasks_total=3)  # killed before the end (and before a task)
    c = compare_runs(base, cut)
    assert c.exit_code == 1 and "NEW run did not finish" in c.problems[0]
    assert "2 of 3 tasks recorded" in c.problems[0]
    allowed = compare_runs(base, cut, allow_missing=True)
    assert allowed.exit_code == 0 and "NEW run did not finish" in allowed.warnings[0]
    short = _write(tmp_path / "s", _timed("m", "A", [1.0]), finished="2026", tasks_total=2)
    assert "1 of 2 tasks recorded" in compare_runs(base, short).problems[0]


def test_a_version_bump_halving_q_min_fails_the_cli(tmp_path, capsys):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0], method_version="0.2.0", Q_min=0.25))
    assert main(["compare", str(base), str(new)]) == 1
    assert "version changed: 1.0 -> 0.2.0" in capsys.readouterr().out
    assert main(["compare", str(base), str(new), "--skip-changed"]) == 0
    (entry,) = compare_runs(base, new, skip_changed=True).entries
    assert entry.mark == "skipped" and entry.changed


def test_checksum_params_and_seed_changes_are_compared_and_marked(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0])
                  + _timed("o", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0], mesh_sha256="other")
                 + _timed("n", "A", [1.0], params={"iterations": 3}, Q_avg=0.7)
                 + _timed("o", "A", [1.0], seed=1))
    marks = _marks(compare_runs(base, new))
    assert marks["m", "A"].mark == "unchanged" and marks["m", "A"].changed == [
        "input changed: sha-m -> other"]
    assert marks["n", "A"].mark == "worse"
    assert marks["n", "A"].changed == ['parameters changed: {} -> {"iterations": 3}']
    assert marks["o", "A"].changed == ["seed changed: 0.0 -> 1.0"]


def test_default_thresholds_are_the_declared_noise(tmp_path):
    thresholds = default_thresholds()
    assert thresholds["Q_min"] == Threshold(absolute=0.01)
    assert thresholds["Q_avg"] == Threshold(absolute=0.002)
    assert thresholds["Hd"] == thresholds["Md"] == Threshold(absolute=1e-9, relative=0.05)
    assert Threshold.from_text(str(thresholds["Hd"])) == thresholds["Hd"]
    assert thresholds["nonmanifold_edges"] == Threshold(absolute=0.0)
    assert all(info.noise for info in METRICS.values())
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))

    def verdict(**values):
        new = _write(tmp_path / f"n{len(list(tmp_path.iterdir()))}", _timed("m", "A", [1.0],
                                                                          **values))
        return compare_runs(base, new).entries[0].mark

    assert verdict(Q_min=0.492) == "unchanged" and verdict(Q_min=0.488) == "worse"
    assert verdict(Q_avg=0.7985) == "unchanged" and verdict(Q_avg=0.797) == "worse"
    assert verdict(Hd=0.0104) == "unchanged" and verdict(Hd=0.0106) == "worse"
    assert verdict(edge_manifold=False) == "worse"  # validity: no noise
    # a distance at rounding level (a vertex on the input surface): +10 % of 1e-17 is nothing
    base0 = _write(tmp_path / "b0", _timed("m", "A", [1.0], Md_vertex=1.5e-17))
    new0 = _write(tmp_path / "n0", _timed("m", "A", [1.0], Md_vertex=1.7e-17))
    assert compare_runs(base0, new0).entries[0].mark == "unchanged"


def test_threshold_overrides_the_noise(runs):
    c = compare_runs(*runs, thresholds={"Q_min": Threshold(absolute=0.2)})
    assert _marks(c)["m1", "A"].mark == "unchanged"
    c = compare_runs(*runs, thresholds={"Q_min": Threshold(relative=0.1)})  # 0.1 > 10 % of 0.5
    assert _marks(c)["m1", "A"].mark == "worse"
    assert c.thresholds["Q_min"] == "10%" and c.thresholds["Q_avg"] == "0.002"


def test_threshold_on_a_directionless_metric_judges_drift(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0], vertices=120))
    assert compare_runs(base, new).entries[0].mark == "unchanged"  # no direction, not judged
    c = compare_runs(base, new, thresholds={"vertices": Threshold(relative=0.05)})
    assert c.entries[0].mark == "worse" and c.failed


def test_strict_is_bit_level(tmp_path, runs):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0]))
    tiny = _write(tmp_path / "n", _timed("m", "A", [5.0], Q_avg=0.8 + 1e-12, vertices=100))
    assert compare_runs(base, tiny).exit_code == 0  # inside the noise, times not judged (1 each)
    strict = compare_runs(base, tiny, strict=True)
    assert strict.exit_code == 1 and [c.metric for c in strict.entries[0].changes] == ["Q_avg"]
    better = _write(tmp_path / "b2", _timed("m", "A", [1.0], Q_avg=0.9))
    assert compare_runs(base, better, strict=True).exit_code == 1  # any difference
    assert main(["compare", str(runs[0]), str(runs[0]), "--strict"]) == 0


def test_times_are_judged_by_a_test_on_the_repeats():
    slower = judge_times([1.0, 1.02, 0.98], [2.0, 2.1, 1.9], 0.1)
    assert slower.mark == "worse" and slower.factor == pytest.approx(2.0)
    assert slower.p == pytest.approx(0.05) and 1.0 < slower.low <= 2.0 <= slower.high
    assert "95% CI" in slower.note() and "Mann-Whitney p=0.05" in slower.note()
    assert judge_times([2.0, 2.1, 1.9], [1.0, 1.02, 0.98], 0.1).mark == "better"
    overlapping = judge_times([1.0, 1.3, 0.9], [1.2, 1.05, 1.4], 0.1)
    assert overlapping.mark == "noisy" and overlapping.p > ALPHA
    few = judge_times([1.0, 1.0], [2.0, 2.0], 0.1)
    assert few.mark == "noisy" and math.isnan(few.p) and MIN_REPEATS == 3
    assert judge_times([1.0, 1.0, 1.0], [1.05, 1.05, 1.05], 0.1) is None  # inside the factor
    again = judge_times([1.0, 1.02, 0.98], [2.0, 2.1, 1.9], 0.1)
    assert (again.low, again.high) == (slower.low, slower.high)  # seeded: repeats exactly


def test_help_shows_the_default_thresholds(capsys):
    with pytest.raises(SystemExit):
        main(["compare", "--help"])
    text = capsys.readouterr().out
    assert "0.01  Q_min" in text and "0.002  Q_avg" in text and "1e-9+5%  Hd, Md" in text
    assert f"p <= {ALPHA:g}" in text and f"fewer than {MIN_REPEATS} repeats" in text
    for flag in ("--allow-missing", "--skip-changed", "--strict"):
        assert flag in text


def test_the_report_shows_the_thresholds(runs):
    text = render_markdown(compare_runs(*runs))
    assert "Q_min 0.01" in text and "Q_avg 0.002" in text and "1e-09+5%: Hd, Md" in text
    assert "Mann-Whitney" in text


def test_a_fix_and_an_improvement_alone_pass(tmp_path):
    base = _write(tmp_path / "b", _timed("m", "A", [1.0], status="timeout")
                  + _timed("n", "A", [1.0]))
    new = _write(tmp_path / "n", _timed("m", "A", [1.0]) + _timed("n", "A", [1.0], Q_avg=0.9))
    c = compare_runs(base, new)
    assert [e.mark for e in c.entries] == ["fixed", "better"] and not c.failed
    assert main(["compare", str(base), str(new)]) == 0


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
    assert document["failed"] and document["exit_code"] == 1
    assert document["counts"]["newly failing"] == 1 and document["counts"]["missing"] == 1
    assert document["summary"].startswith("3 worse, 1 missing")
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
    comparison = compare_runs(*runs)
    text = render_markdown(comparison)
    assert "@ aaaa" in text and "@ bbbb" in text
    assert text.splitlines()[0].endswith(summary_line(comparison))


_LIMITS = {"limits": {"groups": {"quality": {"cpu_seconds": 16.0, "wall_seconds": 160.0}}}}


def test_a_flip_at_the_cpu_limit_is_marked_not_a_regression(tmp_path):
    # The same work's CPU time moved by up to 1.7x between two runs on the development VM: a task
    # that finished in 11.7 CPU s may time out at 16 s on a rerun. That flip is "at the limit"
    # (it fails only --strict); far below the limit, or at another limit, it stays a regression.
    timeout = {"status": "timeout", "error": "used 16.5 s of CPU, over the limit of 16 s"}
    base = _write(tmp_path / "b", [
        _record("near", "A", cpu_seconds=11.7),       # ok at 11.7 of 16: within x2
        _record("far", "A", cpu_seconds=3.0),         # ok at 3 of 16: a real regression
        _record("hang", "A", cpu_seconds=11.7),       # NEW ended by the wall backstop, 0.1 CPU s
        _record("fixed", "A", **timeout, cpu_seconds=16.4),
    ], **_LIMITS)
    new = _write(tmp_path / "n", [
        _record("near", "A", **timeout, cpu_seconds=16.5),
        _record("far", "A", **timeout, cpu_seconds=16.3),
        _record("hang", "A", status="timeout", error="wall backstop", cpu_seconds=0.1),
        _record("fixed", "A", cpu_seconds=12.0),
    ], **_LIMITS)
    c = compare_runs(base, new)
    marks = {e.key["mesh"]: e for e in c.entries}
    assert marks["near"].mark == "at the limit" and "11.7 CPU s" in marks["near"].reason
    assert marks["fixed"].mark == "at the limit"
    assert marks["far"].mark == "newly failing" and marks["hang"].mark == "newly failing"
    assert c.exit_code == 1 and "2 at the limit" in summary_line(c)
    # only the flips: passes by default, fails strict, and limit_noise=1 turns the mark off
    only = _write(tmp_path / "b2", [_record("near", "A", cpu_seconds=11.7)], **_LIMITS)
    flip = _write(tmp_path / "n2", [_record("near", "A", **timeout, cpu_seconds=16.5)],
                  **_LIMITS)
    assert compare_runs(only, flip).exit_code == 0
    assert compare_runs(only, flip, strict=True).exit_code == 1
    assert compare_runs(only, flip, limit_noise=1.0).entries[0].mark == "newly failing"
    assert main(["compare", str(only), str(flip), "--limit-noise", "1"]) == 1
    # another limit in NEW (--timeout 600): the flip is the limit's doing, judged as usual
    other = _write(tmp_path / "n3", [_record("near", "A", **timeout, cpu_seconds=8.1)],
                   limits={"groups": {"quality": {"cpu_seconds": 8.0}}})
    assert compare_runs(only, other).entries[0].mark == "newly failing"
