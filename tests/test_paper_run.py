"""The paper's protocol end to end: the ``paper-small`` preset (the paper preset's groups,
methods and window on two stand-ins and a small timing grid) run through the ``remeshbench run``
CLI, then its files read back: sizes in Table 1, one Figure 16 line per timed method, claims
against the paper's comparison set. Plus the tables' layouts with 20 methods, honest labels and
the parquet file of mixed records. Skips the run without the CGAL data or pymeshlab."""

from __future__ import annotations

import csv
import io
import os
import re
import subprocess
import sys

import pytest

from remeshbench import datasets
from remeshbench.bench.isolation import child_environment
from remeshbench.reports.claims import paper_claims
from remeshbench.reports.html import table_html
from remeshbench.reports.tables import quality_table, to_latex, to_markdown
from remeshbench.results import RunWriter, load_run, task_key
from remeshbench.results.status import STATUSES

TIMED = ["adaptive-dunyach", "cvt-lloyd", "particle", "csf", "csf-1thread"]


def _available(mesh_id: str) -> bool:
    try:
        return datasets.get(mesh_id).available
    except Exception:  # noqa: BLE001 -- an uninstalled source is a reason to skip, not to fail
        return False


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    for mesh_id in ("cgal/hand", "pymeshlab/airplane"):
        if not _available(mesh_id):
            pytest.skip(f"{mesh_id} is not installed (remeshbench datasets install cgal; "
                        "pymeshlab)")
    out = tmp_path_factory.mktemp("paper-small") / "run"
    env = child_environment()
    for name in ("REMESHBENCH_SHREC", "REMESHBENCH_MODELNET"):  # the stand-ins, not a folder
        env.pop(name, None)
    result = subprocess.run([sys.executable, "-m", "remeshbench", "run", "--preset",
                             "paper-small", "--out", str(out), "--no-keep-outputs"],
                            capture_output=True, text=True, timeout=1800, env=env,
                            cwd=out.parent)
    assert result.returncode == 0, result.stderr[-3000:]
    return out, result.stdout


def _csv(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


def _md_row(table_md: str, model: str) -> dict[str, str]:
    """The cells of ``model``'s row of a Markdown table, by header."""
    lines = [line for line in table_md.splitlines() if line.startswith("| ")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    row = [line for line in lines if line.startswith(f"| {model} |")][0]
    return dict(zip(header, (c.strip() for c in row.strip("|").split("|"))))


@pytest.mark.slow
@pytest.mark.parametrize("table, model, inputs", [("table1", "cgal/hand", 1197),
                                                   ("table3", "pymeshlab/airplane", 5400)])
def test_every_quality_row_asks_10k_and_the_table_shows_the_sizes(small_run, table, model, inputs):
    """The paper's protocol: 10,000 vertices asked of every method on every model, no cap (with
    max_target_ratio = 0.5 back, the 1.2k hand is asked for 598 and this goes red)."""
    out, _ = small_run
    records = load_run(out).records
    quality = records[records["group"] == "quality"]
    assert set(quality["target_vertices"]) == {10000}
    ran = quality[quality["status"] != "unavailable"]
    assert set(ran["mesh"]) == {"cgal/hand", "pymeshlab/airplane"}
    assert set(ran["method"]) == {"adaptive-dunyach", "cvt-lloyd", "particle", "csf",
                                  "csf-authors-code"}
    ok = ran[ran["status"] == "ok"]
    assert len(ok) and all(9000 <= v <= 13000 for v in ok["vertices"])
    mine = ran[ran["mesh"] == model]
    md = (out / "report" / f"{table}.md").read_text()
    assert "Target: 10,000 vertices asked of every method on every model whatever" in md
    assert "Window: [0.9, 1.3] x target = 9,000-13,000 vertices" in md
    assert "docs/protocol.md" in md and "stand-in for the paper's" in md
    cells = _md_row(md, model)  # per model its input vertices, per method its output vertices
    assert cells["input v"] == f"{inputs:,}" and cells["data"] == "stand-in"
    for method, status, vertices in zip(mine["method"], mine["status"], mine["vertices"]):
        (v,) = [c for h, c in cells.items() if h.startswith(f"{method}: ") and h.endswith(" v")]
        if status == "ok":
            assert re.fullmatch(r"\d+\.\dk", v) and abs(float(v[:-1]) * 1000 - vertices) <= 50, v
        else:
            assert v.startswith("out"), (method, v)
    rows = [r for r in _csv(out / "report" / f"{table}.csv") if r["source"] == "ours"]
    assert {r["model"] for r in rows} == {model}
    for method, vertices in zip(mine["method"], mine["vertices"]):
        of_method = [r for r in rows if r["method"] == method]
        assert of_method, method
        for r in of_method:
            assert float(r["input_vertices"]) == inputs and float(r["target_vertices"]) == 10000
            assert float(r["output_vertices"]) == vertices, (method, r)
    for name in (f"{table}.tex", "index.html"):
        text = (out / "report" / name).read_text()
        assert "10,000 vertices asked" in text and f"{inputs:,}" in text, name


@pytest.mark.slow
def test_statuses_come_from_the_one_vocabulary(small_run):
    out, stdout = small_run
    records = load_run(out).records
    assert set(records["status"]) <= set(STATUSES)
    assert set(records[records["method"] == "delaunay-gpu"]["status"]) == {"unavailable"}
    for name in ("table1.csv", "table3.csv", "table_fig16.csv"):
        statuses = {r["status"] for r in _csv(out / "report" / name) if r["status"]}
        assert statuses and statuses <= set(STATUSES), (name, statuses - set(STATUSES))
    summary = [line.split() for line in stdout.splitlines() if line.startswith("quality ")]
    assert ["quality", "delaunay-gpu", "0/2", "2", "unavailable"] == summary[3][:5]


@pytest.mark.slow
def test_figure16_has_a_line_per_timed_method_and_delaunay_gpu_says_why(small_run):
    out, _ = small_run
    rows = _csv(out / "report" / "table_fig16.csv")  # the numbers the figure is drawn from
    assert {r["method"] for r in rows} == set(TIMED) | {"delaunay-gpu"}
    inputs = sorted({int(r["input"]) for r in rows})
    assert len(inputs) == 2  # two points per line: the 1k and 2k inputs
    svg = (out / "report" / "fig16.svg").read_text()
    for method in TIMED:
        seconds = [r for r in rows if r["method"] == method and r["metric"] == "seconds"]
        assert sorted(int(r["input"]) for r in seconds) == inputs, method
        assert all(r["status"] == "ok" and float(r["value"]) > 0 for r in seconds), method
        group = re.search(rf'<g id="fig16-{method}">\s*<path d="([^"]*)"', svg)
        assert group, method  # one line per timed method, through one point per input
        assert group.group(1).count("M ") + group.group(1).count("L ") == len(inputs), method
    assert 'id="fig16-delaunay-gpu"' not in svg
    gpu = [r for r in rows if r["method"] == "delaunay-gpu"]
    assert gpu and all(r["status"] == "unavailable" for r in gpu)
    table = (out / "report" / "table_fig16.md").read_text()
    assert "the paper: \"The Delaunay-GPU achieves the fastest speed" in table
    assert "seconds of the final run alone" in table
    table5 = (out / "report" / "table5.md").read_text()
    assert "csf: Ours-P, all cores" in table5 and "final run alone" in table5


@pytest.mark.slow
def test_claims_are_judged_against_the_papers_comparison_set(small_run):
    out, stdout = small_run
    claims = (out / "report" / "claims.md").read_text()
    paper, field = claims.split("### Ours among every method that ran")
    assert ("### Against the paper's comparison set (Adaptive [13], CVT [49], Particle [43], "
            "Delaunay-GPU [28]") in paper
    verdicts = [line for line in paper.splitlines() if line.startswith("- **")]
    assert len(verdicts) == 8
    assert all(re.match(r"- \*\*(holds|does not hold|no data)\*\* · ", v) for v in verdicts)
    assert all(re.search(r"\d+ of \d+|\d+/\d+", v) for v in verdicts)  # the counts behind each
    assert all("csf-authors-code" not in v for v in verdicts)  # the paper's set only
    geo = [line for line in verdicts if "· geometric consistency" in line][0]
    assert "against adaptive-dunyach, cvt-lloyd, particle;" in geo
    assert re.search(r"best on \d+ of 4 ", geo) and "on 2 stand-ins (not the paper's models)" in geo
    others = [line for line in field.splitlines() if line.startswith("- **information**")]
    assert others and all(re.search(r"\d+ of \d+|\d+/\d+", line) for line in others)
    assert "csf-authors-code" in field  # the second section places ours among everyone
    assert "claims, Against the paper's comparison set" in stdout  # `run` prints them


def _run_with_methods(path, n_methods):
    """A hand-made run: 2 meshes x ``n_methods`` methods (csf and csf-1thread among them)."""
    writer = RunWriter(path)
    writer.write_meta({"meshes": {"m1": {"vertices": 20000}, "m2": {"vertices": 30000}},
                       "environment": {}})
    methods = ["csf", "adaptive-dunyach"] + [f"other-{i}" for i in range(n_methods - 2)]
    for mesh in ("m1", "m2"):
        for i, method in enumerate(methods):
            writer.append({"task_key": task_key(method, "1", {}, mesh, 10000, 0, 0),
                           "group": "quality", "suite": "builtin", "mesh": mesh,
                           "method": method, "status": "ok", "Hd_abs": 0.01 + 0.001 * i,
                           "Md_abs": 0.001, "vertices": 10000 + i, "mesh_vertices": 20000,
                           "target_vertices": 10000})
    return load_run(path)


def test_tables_with_20_methods_have_methods_as_rows(tmp_path):
    run = _run_with_methods(tmp_path / "many", 20)
    table = quality_table(run, 1)
    assert table.lead_headers[-1] == "method" and table.groups[0][0] == "ours"
    assert len(table.rows) == 40  # one line per (model, method)
    # bold per model: csf (Hd 0.010) is the best of its block; ours highlighted
    assert table.cell("m1", "csf", "Hd").bold and not table.cell("m1", "other-3", "Hd").bold
    assert table.cell("m1", "csf", "Hd", source="paper") is None  # m1 is no paper model
    # the paper's order: its methods first, the others, ours last (highlighted)
    assert [r.highlight for r in table.rows[:20]] == [False] * 19 + [True]
    assert '<tr class="ours">' in table_html(table)
    md = to_markdown(table)
    assert md.count("\n| ") == 41 and "csf: Ours" in md  # header + 40 rows, honest labels
    few = quality_table(_run_with_methods(tmp_path / "few", 6), 1)
    assert few.lead_headers == ["input v", "data"] and len(few.rows) == 2  # the paper's layout
    assert "csf: Ours" in few.highlight and 'class="ours"' in table_html(few)
    forced = quality_table(run, 1, layout="wide")
    assert len(forced.rows) == 2 and r"\multicolumn{3}{c}{csf: Ours}" in to_latex(forced)


def test_labels_name_our_reimplementations_as_ours(tmp_path):
    table = quality_table(_run_with_methods(tmp_path / "labels", 4), 1)
    headers = [g for g, _ in table.groups]
    assert "adaptive-dunyach: Adaptive after [13], ours" in headers
    methods = [n for n in table.notes if n.startswith("Methods:")][0]
    assert "Adaptive remeshing after [13] (Dunyach et al. sizing), our implementation" in methods
    assert "other-0 (not in the paper)" in methods
    claims = paper_claims(load_run(tmp_path / "labels"))
    assert [c.section for c in claims].count("paper") == 8


def test_records_of_different_methods_go_to_parquet(tmp_path):
    pytest.importorskip("pyarrow")
    writer = RunWriter(tmp_path / "run")
    writer.write_meta({"meshes": {}, "environment": {}})
    # csf's info["iterations"] is a list, CVT's a number: one parquet column cannot hold both
    for i, (method, info) in enumerate((("csf", {"iterations": [{"split": 3}]}),
                                        ("cvt-lloyd", {"iterations": 8}))):
        writer.append({"task_key": str(i), "group": "quality", "mesh": "m", "method": method,
                       "status": "ok", "info": info})
    path = writer.write_parquet()
    import pandas as pd

    frame = pd.read_parquet(path)
    assert list(frame["method"]) == ["csf", "cvt-lloyd"] and '"iterations": 8' in frame["info"][1]


def test_the_run_keeps_each_standins_card(tmp_path):
    if not _available("cgal/hand"):
        pytest.skip("the CGAL demo data is not installed")
    from remeshbench.bench.plan import load_meshes, resolve_suites
    from remeshbench.bench.spec import parse_spec

    spec = parse_spec({"groups": {"q": {"suites": ["paper-shrec"], "meshes": ["cgal/hand"]}}})
    env = {k: os.environ.pop(k) for k in ("REMESHBENCH_SHREC",) if k in os.environ}
    try:
        meshes, _ = load_meshes(resolve_suites(spec))
    finally:
        os.environ.update(env)
    (hand,) = meshes[("q", "paper-shrec")]
    assert "stands in for the paper's 'hand'" in hand.meta["card"]
