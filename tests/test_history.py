"""`remeshbench history` over three hand-made runs: ordered by version (numerically), filtered,
aggregated, plotted."""

import json

import pytest

from remeshbench.bench.history import load_history, render_table
from remeshbench.cli import main
from test_compare import _record, _write


@pytest.fixture()
def three_runs(tmp_path):
    # given out of order; 0.10.0 must come after 0.9.0 (not lexicographically before it)
    specs = [("r10", "0.10.0", "cccc", "2026-03-01", 0.30),
             ("r1", "0.1.0", "aaaa", "2026-01-01", 0.50),
             ("r9", "0.9.0", "bbbb", "2026-02-01", 0.40)]
    paths = []
    for name, version, commit, date, q in specs:
        records = [_record("m1", "A", Q_min=q, seconds=1.0), _record("m2", "A", Q_min=q + 0.1,
                                                                    seconds=4.0),
                   _record("m1", "B", Q_min=0.9), _record("m2", "B", Q_min=0.9)]
        if name == "r9":
            records.append(_record("m3", "A", status="crash", Q_min=0.0))  # not counted
        paths.append(_write(tmp_path / name, records, commit=commit, version=version,
                            date=date + "T00:00:00+00:00"))
    return paths


def test_ordered_by_version_and_averaged_over_meshes(three_runs):
    h = load_history(three_runs, "Q_min")
    assert [r["version"] for r in h.runs] == ["0.1.0", "0.9.0", "0.10.0"]
    # mean over m1, m2; m3 (a crash in r9, not run elsewhere) is no common mesh
    assert h.series["A"] == pytest.approx([0.55, 0.45, 0.35])
    assert h.counts["A"] == [2, 2, 2]
    assert h.failures["A"] == ["1 not run", "1 crash", "1 not run"]
    assert h.series["B"] == pytest.approx([0.9, 0.9, 0.9])
    assert "2 of 3 meshes where every method shown is ok in every run" in h.note


def test_a_mesh_failing_in_one_run_leaves_every_run(tmp_path):
    """Like with like: A fails on the hard mesh in v2 only; its mean must not jump up for it."""
    paths = []
    for name, version, hard in (("v1", "0.1.0", "ok"), ("v2", "0.2.0", "timeout")):
        records = [_record("easy", "A", Q_min=0.6), _record("hard", "A", Q_min=0.2, status=hard)]
        paths.append(_write(tmp_path / name, records, version=version))
    h = load_history(paths, "Q_min")
    assert h.series["A"] == pytest.approx([0.6, 0.6])  # over "easy" in both runs, not 0.4 -> 0.6
    assert h.counts["A"] == [1, 1] and h.failures["A"] == ["", "1 timeout"]
    table = render_table(h)
    assert "failed: 1 timeout" in table and "1 of 2 meshes" in table


def test_filters_per_mesh_and_times_use_the_geometric_mean(three_runs):
    h = load_history(three_runs, "Q_min", method="A", mesh="m2")
    assert list(h.series) == ["A"] and h.series["A"] == pytest.approx([0.6, 0.5, 0.4])
    h = load_history(three_runs, "Q_min", method="A", per_mesh=True)
    assert list(h.series) == ["A / m1", "A / m2"]
    assert load_history(three_runs, "seconds", method="A").series["A"] == pytest.approx([2.0] * 3)
    assert [r["commit"] for r in load_history(three_runs, "Q_min", order="given").runs] == [
        "cccc", "aaaa", "bbbb"]


def test_cli_table_and_plots(three_runs, tmp_path, capsys):
    png, svg = tmp_path / "q.png", tmp_path / "q.svg"
    args = ["history", *map(str, three_runs), "--metric", "Q_min", "--method", "A"]
    assert main(args + ["--plot", str(png)]) == 0
    lines = capsys.readouterr().out.splitlines()
    body = [line for line in lines if line.startswith("| r") and not line.startswith("| run")]
    assert [row.split("|")[2].strip() for row in body] == ["0.1.0", "0.9.0", "0.10.0"]
    assert "0.55" in body[0] and "0.35" in body[2]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(args + ["--plot", str(svg), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["series"]["A"] == pytest.approx([0.55, 0.45, 0.35])
    assert b"<svg" in svg.read_bytes()[:500]


def test_bad_metric_filter_and_plot_name_are_exit_2(three_runs, tmp_path, capsys):
    runs = list(map(str, three_runs))
    assert main(["history", *runs, "--metric", "nope"]) == 2
    assert main(["history", *runs, "--metric", "Q_min", "--method", "Z"]) == 2
    assert main(["history", *runs, "--metric", "Q_min", "--plot", str(tmp_path / "x.jpg")]) == 2
    assert capsys.readouterr().err.count("InvalidInputError") == 3
