"""Reports: the paper's tables on hand-made records (bold, Nan + footnote, not run, paper values
beside ours, conventions, stand-ins, Table 5), the claims, the CLI, and write_report on a small
real run (every table and figure written, figures drawn from the records)."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from _report_runs import handmade_run, real_run
from remeshbench.results import load_run
from remeshbench.errors import InvalidInputError
from remeshbench.reports import write_report
from remeshbench.reports.claims import claims_markdown, paper_claims
from remeshbench.reports.figures import figure12, figure13, figure15, figure16
from remeshbench.reports.paper_values import paper_model, paper_models, paper_values
from remeshbench.reports.selection import is_standin
from remeshbench.reports.tables import quality_table, table5, to_csv, to_latex, to_markdown


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return load_run(handmade_run(tmp_path_factory.mktemp("handmade") / "run"))


def _row(table, label):
    matches = [r for r in table.rows if r.label == label]
    assert matches, f"no row {label!r} in {[r.label for r in table.rows]}"
    return matches[0]


def _cell(table, label, method, metric):
    """The cell of (row label, method, metric), found by what the cell is, not where it sits."""
    matches = [c for c in _row(table, label).cells if c.method == method and c.metric == metric]
    assert matches, f"no {method} {metric} cell in row {label!r}"
    return matches[0]


def _methods(table):
    return list(dict.fromkeys(c.method for c in table.rows[0].cells))


def test_paper_values_are_the_shipped_transcription():
    frame = paper_values()
    assert len(frame) == 376
    hand = paper_values(1).set_index(["model", "method", "metric"])["value"]
    assert hand[("hand", "csf", "Hd")] == pytest.approx(0.0088)
    assert np.isnan(paper_values(1).set_index(["model", "method", "metric"])["value"][
        ("ant", "delaunay_gpu", "Hd")])
    assert paper_models(3)[:2] == ["bed", "bottle"]
    assert paper_model("shrec/hand.obj", {}, paper_models(1)) == "hand"
    assert paper_model("airplane_0627.off", {}, paper_models(3)) == "airplane"
    assert paper_model("x", {"paper_model": "Bed"}, paper_models(3)) == "bed"
    assert paper_model("handle", {}, paper_models(1)) is None


def test_best_per_row_is_bold(run):
    table = quality_table(run, 1)
    # hand: csf has the lower Hd (0.005 < 0.007), adaptive-dunyach the lower Md (1e-4 < 3e-4)
    assert _cell(table, "hand", "csf", "Hd").bold
    assert not _cell(table, "hand", "adaptive-dunyach", "Hd").bold
    assert _cell(table, "hand", "adaptive-dunyach", "Md").bold
    assert not _cell(table, "hand", "csf", "Md").bold
    quality = quality_table(run, 2)  # higher is better for Q
    assert _cell(quality, "hand", "csf", "Q_avg").bold
    assert _cell(quality, "hand", "adaptive-dunyach", "Q_min").bold
    assert not _cell(quality, "hand", "csf", "Q_min").bold
    md = to_markdown(table)
    # the model's input vertices and data kind lead, each method shows its output vertices
    assert "| hand | 20,000 | paper's | 0.007 | **0.0001** | 10.0k |" in md


def test_failure_is_nan_with_status_footnote(run):
    table = quality_table(run, 1)
    cell = _cell(table, "hand", "particle", "Hd")
    assert cell.text == "Nan" and cell.mark and not cell.bold
    notes = dict(table.footnotes)
    assert "crash" in notes[cell.mark] and "SIGSEGV" in notes[cell.mark]
    assert "particle on hand" in notes[cell.mark]
    md = to_markdown(table)
    assert f"Nan [{cell.mark}]" in md and f"[{cell.mark}] crash: killed by signal 11" in md
    tex = to_latex(table)
    assert rf"Nan$^{{\mathrm{{{cell.mark}}}}}$" in tex and r"\toprule" in tex


def test_missing_methods_say_not_run(run):
    table = quality_table(run, 1)
    methods = _methods(table)
    # the paper's columns are kept for methods this run never ran...
    assert "cvt-lloyd" in methods and "delaunay-gpu" in methods
    assert _cell(table, "hand", "cvt-lloyd", "Hd").text == "not run"
    # ...and a method that ran elsewhere but not on this mesh says so too
    assert _cell(table, "blob", "particle", "Md").text == "not run"
    # a method that cannot run here says unavailable (never a number), with the reason
    cell = _cell(table, "blob", "delaunay-gpu", "Hd")
    assert cell.text == "unavailable" and "needs a GPU" in dict(table.footnotes)[cell.mark]
    assert _cell(table, "hand", "delaunay-gpu", "Hd").text == "not run"
    # paper order: Adaptive, CVT, Particle, Delaunay-GPU, Ours last
    assert methods == ["adaptive-dunyach", "cvt-lloyd", "particle", "delaunay-gpu", "csf"]


def test_paper_values_beside_ours(run):
    table = quality_table(run, 1)
    labels = [r.label for r in table.rows]
    assert labels.index("hand (paper)") == labels.index("hand") + 1
    assert "blob (paper)" not in labels  # blob is no model of the paper
    assert _cell(table, "hand (paper)", "csf", "Hd").text == "0.0088"
    assert _cell(table, "hand (paper)", "delaunay-gpu", "Md").text == "0.00025"
    assert _cell(table, "hand (paper)", "delaunay-gpu", "Md").bold  # lowest Md of the paper row
    # the paper's own Nan (Table 2, hand, adaptive Q_min) is a Nan with its footnote
    quality = quality_table(run, 2)
    cell = _cell(quality, "hand (paper)", "adaptive-dunyach", "Q_min")
    assert cell.text == "Nan" and "Nan in the paper" in dict(quality.footnotes)[cell.mark]
    modelnet = quality_table(run, 3)
    label = "airplane_0001 (paper: airplane; ours is a stand-in)"
    assert _cell(modelnet, label, "csf", "Hd").text == "0.0147"


def test_distance_conventions_are_named_and_read_from_their_columns(run):
    sampled = quality_table(run, 1)
    assert _cell(sampled, "hand", "csf", "Hd").value == pytest.approx(0.005)  # Hd_abs
    assert any("sampled" in n and "absolute model units" in n for n in sampled.notes)
    assert sampled.title.endswith("[ours: sampled distances, absolute units]")
    assert any("docs/protocol.md" in line for line in sampled.protocol)
    diag = quality_table(run, 1, units="diag")
    assert _cell(diag, "hand", "csf", "Hd").value == pytest.approx(0.0025)  # Hd
    vertex = quality_table(run, 1, distance="vertex")
    assert _cell(vertex, "hand", "csf", "Hd").value == pytest.approx(0.0005)  # Hd_vertex_abs
    assert any("Eqs. 7-8" in n for n in vertex.notes)
    with pytest.raises(InvalidInputError):
        quality_table(run, 1, distance="metro")


def test_standins_are_flagged(run):
    assert any("STAND-INS" in n and "modelnet-standin" in n for n in quality_table(run, 3).notes)
    shrec = quality_table(run, 1)
    assert any("STAND-INS: 1 of 3 meshes" in n and "builtin" in n  # knot's meta marker
               for n in shrec.notes)
    assert not any("paper-shrec" in n for n in shrec.notes if "STAND-INS" in n)
    assert is_standin("shrec-standin", {}) and is_standin("real", {"stand_in": True})
    assert is_standin("x", {"role": "stand-in for SHREC"}) and not is_standin("paper-shrec", {})
    # paper-shrec run without a SHREC folder: the suite's standin_for (Suite.info()) or a mesh
    # from a source other than the paper's data set says so
    assert is_standin("paper-shrec", {}, {"paper-shrec": {"standin_for": "SHREC (Tables 1-2)"}})
    assert is_standin("paper-shrec", {"source": "cgal"})
    assert not is_standin("paper-shrec", {"source": "shrec"})
    assert not is_standin("builtin", {"source": "procedural"})
    assert is_standin("paper-modelnet", {"standin_for": "ModelNet"})


def test_standin_cards_name_their_paper_model(tmp_path):
    from remeshbench.results import RunWriter

    writer = RunWriter(tmp_path / "run")
    card = "quadruped, closed: stands in for 'crocodile' / 'ant' (long thin legs)"
    writer.write_meta({"meshes": {"cgal/camel": {"source": "cgal", "card": card}},
                       "environment": {}})
    writer.append({"task_key": "1", "group": "quality", "suite": "paper-shrec",
                   "mesh": "cgal/camel", "method": "csf", "status": "ok", "Hd_abs": 0.01,
                   "Md_abs": 0.001})
    table = quality_table(load_run(tmp_path / "run"), 1)
    assert [r.label for r in table.rows] == ["cgal/camel",
                                             "cgal/camel (paper: crocodile; ours is a stand-in)"]
    assert _cell(table, table.rows[1].label, "csf", "Hd").text == "0.0119"  # paper's crocodile
    assert any("STAND-INS" in n and "paper-shrec" in n for n in table.notes)


def test_target_not_reached_is_shown_with_a_footnote(run):
    table = quality_table(run, 3)
    cell = _cell(table, "airplane_0001", "adaptive-dunyach", "Hd")
    assert cell.text == "0.02" and cell.mark
    assert "target_not_reached" in dict(table.footnotes)[cell.mark]


def test_table5_median_or_best_beside_the_paper(run):
    table = table5(run)
    groups = [g for g, _ in table.groups]
    subs = table.groups[0][1]
    assert subs == ["csf: Ours-P, all cores", "csf-1thread: Ours, 1 thread", "paper"]
    subs = ["csf", "csf-1thread", "paper"]
    row = _row(table, "1k")
    at = lambda size, sub: row.cells[groups.index(size) * len(subs) + subs.index(sub)]  # noqa: E731
    assert at("5k", "csf").value == pytest.approx(0.30)  # median of 0.3, 0.2, 0.4 (5,002 v)
    assert at("5k", "csf-1thread").value == pytest.approx(0.60)
    assert at("5k", "paper").text == "26.2"
    assert at("50k", "csf").text == "Nan" and "timeout" in dict(table.footnotes)[
        at("50k", "csf").mark]
    assert at("10k", "csf").text == "not run"
    assert any("median" in n for n in table.notes)
    best = table5(run, statistic="best")
    assert _row(best, "1k").cells[0].value == pytest.approx(0.20)
    rows = list(csv.DictReader(io.StringIO(to_csv(table))))
    cell = [r for r in rows if r["source"] == "ours" and r["method"] == "csf"
            and r["input"] == "5000" and r["output"] == "1000"][0]
    assert cell["n"] == "3" and float(cell["min"]) == pytest.approx(0.2)


def test_every_caption_names_the_protocol_and_times_say_which_seconds(run):
    from remeshbench.reports.tables import all_tables

    for table in all_tables(run):
        # the caption is the title and its protocol sentences, printed together above the table
        caption = table.title + " " + " ".join(table.protocol + table.notes)
        assert "docs/protocol.md" in caption, table.name
        assert "docs/protocol.md" in to_markdown(table) and "docs/protocol.md" in to_latex(table)
    text = table5(run).title + " ".join(table5(run).notes)
    assert "the final run alone" in text and "search_seconds" in text


def test_csv_is_long_format_with_bold_flags(run):
    rows = list(csv.DictReader(io.StringIO(to_csv(quality_table(run, 1)))))
    hit = [r for r in rows if r["model"] == "hand" and r["method"] == "csf"
           and r["metric"] == "Hd_abs" and r["source"] == "ours"][0]
    assert float(hit["value"]) == pytest.approx(0.005) and hit["bold"] == "True"
    paper = [r for r in rows if r["source"] == "paper" and r["method"] == "csf"
             and r["metric"] == "Hd"][0]
    assert float(paper["value"]) == pytest.approx(0.0088)


def test_claims_are_computed_from_the_records(run):
    claims = paper_claims(run)
    paper = {c.topic: c for c in claims if c.section == "paper"}
    # against the paper's set over the common successful meshes: csf and adaptive-dunyach are
    # both ok on hand and blob only (adaptive-dunyach misses the window on airplane_0001, knot
    # has csf alone); particle (crash) and delaunay-gpu (unavailable) are not compared.
    # Hd: csf wins hand (0.005 < 0.007), loses blob; Md: loses hand, wins blob
    geo = paper["geometric consistency"]
    assert "2 of 4 (50%) model-measure pairs (Hd (sampled) 1/2, Md 1/2)" in geo.finding
    assert "against adaptive-dunyach;" in geo.finding
    assert "23 of 36 (64%)" in geo.finding and geo.verdict == "does not hold"
    assert any("particle (no ok result)" in d for d in geo.details)
    assert geo.data == "on 1 of the paper's models and 1 other mesh (not in the paper)"
    assert "Q_avg 2/2" in paper["mesh quality"].finding
    assert paper["mesh quality"].verdict == "holds"
    assert paper["CSF convergence"].verdict == "no data"
    assert paper["CSF convergence"].finding.startswith("No data")
    assert "median speed-up 2.00x" in paper["parallel speed-up"].finding
    assert "Delaunay-GPU [28]: no data" in paper["run time against the paper's methods"].finding
    # the second section places csf among every method; its verdicts are information
    field = [c for c in claims if c.section == "all"]
    assert field and all(c.verdict in ("information", "no data") for c in field)
    assert "Q_min 1/2" in [c for c in field if c.topic == "rank among all methods"][0].finding
    md = claims_markdown(claims)
    assert md.index("Against the paper's comparison set") < md.index("among every method")
    assert "<details>" in md  # the long lists are folded


def test_write_report_formats_and_errors(run, tmp_path):
    paths = write_report(run.path, tmp_path / "md-only", formats=("md",))
    names = {p.name for p in paths}
    assert {"table1.md", "table5.md", "claims.md", "fig12.png", "fig16.svg"} <= names
    assert not any(n.endswith((".tex", ".csv", ".html")) for n in names)
    with pytest.raises(InvalidInputError, match="pdf"):
        write_report(run.path, tmp_path / "x", formats=("pdf",))
    with pytest.raises(InvalidInputError):
        write_report(tmp_path / "nothing-here")


def test_cli_report(run, tmp_path, capsys):
    from remeshbench.cli import main

    assert main(["report", str(run.path), "--out", str(tmp_path / "r"), "--format", "md,csv",
                 "--quiet"]) == 0
    assert (tmp_path / "r" / "table3.csv").exists() and not (tmp_path / "r" / "table3.tex").exists()
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert "remeshbench report: InvalidInputError" in capsys.readouterr().err


EXPECTED = ([f"table{n}.{ext}" for n in range(1, 6) for ext in ("md", "tex", "csv")]
            + [f"table_fig16.{ext}" for ext in ("md", "tex", "csv")]
            + [f"table{n}_vertex.{ext}" for n in (1, 3) for ext in ("md", "tex", "csv")]
            + [f"{name}.{ext}" for name in ("fig12", "fig13_histograms", "fig15", "fig16",
                                             "leaderboard") for ext in ("png", "svg")]
            + [f"fig{n}.png" for n in (4, 9, 11, 13, 14, 17)]  # pictures of meshes: PNG only
            + ["index.html", "claims.md", "leaderboard.md"])


@pytest.mark.slow
def test_real_run_writes_every_table_and_figure(tmp_path):
    run_dir = real_run()
    paths = write_report(run_dir, tmp_path / "report")  # its time: benchmarks/bench_render.py
    assert sorted(p.name for p in paths) == sorted(EXPECTED)
    for path in paths:
        assert path.stat().st_size > 0, path
    # no ModelNet suite in this run: Tables 3-4 say so instead of inventing rows
    assert "Not computed: this run has no ModelNet suite" in (
        tmp_path / "report" / "table3.md").read_text()
    loaded = load_run(run_dir)
    assert set(loaded.records["status"]) == {"ok"}
    table1 = (tmp_path / "report" / "table1.md").read_text()
    for mesh in ("sphere", "torus"):
        assert f"| {mesh} |" in table1
    assert "No SHREC suite in this run" in table1
    table5_md = (tmp_path / "report" / "table5.md").read_text()
    assert "csf-1thread" in table5_md and "26.2" in table5_md


@pytest.mark.slow
def test_real_run_figures_are_drawn_from_the_records():
    run = load_run(real_run())
    fig = figure12(run)
    # pooled + 2 meshes; each mesh panel has one curve per method
    assert len(fig.axes) == 3 and all(len(ax.lines) == 2 for ax in fig.axes)
    curve = run.records["details"][0]["curvature_curve"]
    xs = fig.axes[1].lines[0].get_xdata()
    assert np.allclose(xs, curve["curvature"]) or np.allclose(
        fig.axes[1].lines[1].get_xdata(), curve["curvature"])
    fig13 = figure13(run)
    assert "adaptive-dunyach: no data" in fig13.get_suptitle()  # csf only in this run
    assert sum(len(ax.patches) for ax in fig13.axes) >= 2 * 3  # csf's stairs in every panel
    fig15 = figure15(run)
    csf = run.records[(run.records["method"] == "csf") & (run.records["group"] == "quality")]
    trace = csf["info"].iloc[0]["field"]["trace"]
    ys = [list(line.get_ydata()) for line in fig15.axes[0].lines]
    assert any(np.allclose(y, trace) for y in ys if len(y) == len(trace))
    assert any(np.allclose(y, 0.005) for y in ys)  # the paper's line
    fig16 = figure16(run)
    labels = [t.get_text() for t in fig16.axes[0].get_legend().get_texts()]
    assert any("csf: Ours-P" in t for t in labels) and any("csf-1thread: Ours," in t
                                                           for t in labels)


def test_figures_without_data_say_so(run):
    fig = figure15(run)  # the hand-made records have no smoothing trace
    texts = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    assert "No smoothing traces" in texts


def test_empty_run_writes_every_file_saying_what_is_missing(tmp_path):
    from remeshbench.results import RunWriter

    RunWriter(tmp_path / "empty").write_meta({"meshes": {}, "environment": {}})
    paths = write_report(tmp_path / "empty")
    assert sorted(p.name for p in paths) == sorted(EXPECTED)
    assert "Not computed" in (tmp_path / "empty" / "report" / "table1.md").read_text()
    claims = (tmp_path / "empty" / "report" / "claims.md").read_text()
    # every claim of both sections (8 of the paper's, 4 among all methods) says no data
    assert claims.count("- **no data** ·") == 12
    fig = figure12(load_run(tmp_path / "empty"))
    assert "No curvature curves" in " ".join(t.get_text() for ax in fig.axes for t in ax.texts)


def test_legacy_results_json_still_reports(tmp_path):
    from _legacy_results import write_legacy_results

    write_legacy_results(tmp_path / "results.json", {
        "environment": {"cores": 2}, "config": {"suite": "builtin"},
        "meshes": {"hand": {"vertices": 20470}}, "mesh_failures": [],
        "rows": [{"mesh": "hand", "method": "csf", "status": "ok", "seconds": 0.3,
                  "metrics": {"Hd_abs": 0.004, "Md_abs": 0.0002, "Q_avg": 0.88,
                              "Q_min": 0.51}}]})
    write_report(tmp_path / "results.json", tmp_path / "report", formats=("md",))
    table1 = (tmp_path / "report" / "table1.md").read_text()
    assert "| hand |" in table1 and "| *hand (paper)* |" in table1 and "0.004" in table1


def test_figure15_summarises_many_meshes(run):
    import copy

    big = copy.copy(run)
    rows = []
    for i in range(80):
        rows.append({"group": "quality", "suite": "modelnet", "mesh": f"m{i}", "method": "csf",
                     "status": "ok", "info": {"field": {"trace": [0.02, 0.01 + i * 1e-5]}}})
    import pandas as pd

    big.records = pd.DataFrame(rows)
    fig = figure15(big, max_lines=60)
    assert "median of 80 meshes" in fig.axes[0].get_title()
    median = [line for line in fig.axes[0].lines if line.get_label() == "median"][0]
    assert np.allclose(median.get_ydata(), [0.02, np.median([0.01 + i * 1e-5 for i in range(80)])])


def test_write_report_logs_to_a_callable_or_a_logger(run, tmp_path):
    import logging

    lines = []
    write_report(run.path, tmp_path / "a", formats=("csv",), log=lines.append)
    assert any(line.endswith("table5.csv") for line in lines)

    class Collect(logging.Handler):
        def emit(self, record):
            lines.append("logger: " + record.getMessage())

    logger = logging.getLogger("remeshbench-report-test")
    logger.setLevel(logging.INFO)
    logger.addHandler(Collect())
    write_report(run.path, tmp_path / "b", formats=("csv",), log=logger)
    assert any(line.startswith("logger: wrote") for line in lines)


def test_groups_named_otherwise_are_found(tmp_path):
    from remeshbench.results import RunWriter

    writer = RunWriter(tmp_path / "run")
    writer.write_meta({"meshes": {}, "environment": {}})
    writer.append({"task_key": "1", "group": "main", "suite": "builtin", "mesh": "hand",
                   "method": "csf", "status": "ok", "Q_avg": 0.9, "Q_min": 0.6})
    writer.append({"task_key": "2", "group": "speed-scaling", "suite": "scaling",
                   "mesh": "s10k", "method": "csf", "status": "ok", "seconds": 1.5,
                   "mesh_vertices": 10000, "target_vertices": 1000})
    run = load_run(tmp_path / "run")
    table = quality_table(run, 2)
    assert _cell(table, "hand", "csf", "Q_min").text == "0.600"
    assert any("group 'main'" in n for n in table.notes)
    grid = table5(run)
    assert grid.groups[1] == ("10k", ["csf: Ours-P, all cores", "paper"])
    assert _row(grid, "1k").cells[2].value == pytest.approx(1.5)  # 10k input, csf
    assert all(r.label != "s10k" for r in table.rows)  # timing records stay out of Table 2


def test_methods_as_rows_put_the_papers_value_beside_ours(run):
    table = quality_table(run, 1, layout="rows")
    assert table.lead_headers == ["input v", "data", "method"]
    # one line per method of hand: ours and the paper's csf value in the same line
    assert table.cell("hand", "csf", "Hd").text == "0.005"
    assert table.cell("hand", "csf", "Hd", source="paper").text == "0.0088"
    line = [r for r in table.rows if r.mesh == "hand" and r.highlight][0]
    assert [c.text for c in line.cells if c.metric == "Hd"] == ["0.005", "0.0088"]
    # bold per model block, ours and the paper's apart: csf has hand's lowest Hd of ours, and
    # the paper's csf (0.0088) the lowest of the paper's
    assert table.cell("hand", "csf", "Hd").bold
    assert table.cell("hand", "csf", "Hd", source="paper").bold
    assert not table.cell("hand", "adaptive-dunyach", "Hd").bold
    with pytest.raises(InvalidInputError, match="layout"):
        quality_table(run, 1, layout="sideways")


def test_comparison_set_is_in_the_papers_order_whatever_order_the_records_came_in():
    # records come in the order tasks finished, which moves between two runs of one spec; the
    # claims name the rivals, so their text must not move with it
    from remeshbench.reports.paper_values import comparison_set
    finished = ["particle", "csf", "bcvt", "cvt-lloyd", "adaptive-dunyach", "particle"]
    assert comparison_set(finished) == ["adaptive-dunyach", "cvt-lloyd", "particle"]
    assert comparison_set(reversed(finished)) == ["adaptive-dunyach", "cvt-lloyd", "particle"]
