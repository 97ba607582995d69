"""The runner end to end: rows for every (mesh, method), failures recorded, results + report."""

import json
import os
from pathlib import Path

import pytest

from remeshbench.bench.runner import BenchMesh, RunConfig, run_benchmark, target_for
from remeshbench.bench.store import load_results
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError
from remeshbench.reports.markdown import render_markdown

HERE = str(Path(__file__).resolve().parent)


@pytest.fixture(autouse=True)
def _child_sees_test_methods(monkeypatch):
    monkeypatch.setenv("PYTHONPATH", HERE + os.pathsep + os.environ.get("PYTHONPATH", ""))


def test_rows_statuses_and_report(tmp_path):
    meshes = [BenchMesh("sphere-2k", *procedural.sphere(2000), {"source": "procedural"}),
              BenchMesh("knot-3k", *procedural.torus_knot(3000), {"source": "procedural"})]
    config = RunConfig(methods=["csf", "_isolation_methods:Segfault",
                                "_isolation_methods:Duplicates"], target_vertices=800,
                       samples=20000, timeout=120)
    out = tmp_path / "results.json"
    document = run_benchmark(meshes, config, out, failures=[{"id": "gone", "reason": "missing"}])
    rows = document["rows"]
    assert len(rows) == 6
    by = {(r["mesh"], r["method"]): r for r in rows}
    ok = by[("sphere-2k", "csf")]
    assert ok["status"] == "ok" and abs(ok["metrics"]["vertices"] - 800) <= 40
    assert ok["metrics"]["Q_avg"] > 0.8 and ok["seconds"] > 0
    assert by[("knot-3k", "_isolation_methods:Segfault")]["status"] == "crash"
    dup = by[("knot-3k", "_isolation_methods:Duplicates")]
    assert dup["status"] == "invalid_output" and "duplicate" in dup["error"]
    stored = load_results(out)
    assert stored["environment"]["packages"]["numpy"]
    assert stored["meshes"]["knot-3k"]["vertices"] == len(meshes[1].vertices)
    assert stored["mesh_failures"][0]["id"] == "gone"
    text = render_markdown(stored)
    assert "## sphere-2k" in text and "| csf | ok |" in text and "crash" in text
    assert "gone: missing" in text


def test_target_is_capped_by_input_size():
    config = RunConfig(methods=[], target_vertices=10000, max_target_ratio=0.5)
    assert target_for(50000, config) == 10000 and target_for(5000, config) == 2500


def test_load_results_rejects_other_files(tmp_path):
    path = tmp_path / "x.json"
    path.write_text(json.dumps({"rows": []}))
    with pytest.raises(InvalidInputError, match="not a remeshbench.results"):
        load_results(path)


def test_run_command_writes_results_and_report(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "res"
    from remeshbench.bench.isolation import child_environment

    r = subprocess.run([sys.executable, "-m", "remeshbench", "run", "--suite", "quick", "--limit",
                        "2", "--methods", "csf,isotropic-ours", "--target-vertices", "600",
                        "--samples", "20000", "--out", str(out)],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path,
                       env=child_environment())
    assert r.returncode == 0, r.stderr
    document = load_results(out / "results.json")
    assert len(document["rows"]) == 4 and {row["status"] for row in document["rows"]} == {"ok"}
    assert document["config"]["methods"] == ["csf", "isotropic-ours"]
    report = (out / "report.md").read_text()
    assert report.count("| csf | ok |") == 2


def test_environment_names_the_commit_of_the_checkout():
    import re
    import subprocess

    from remeshbench.bench.environment import capture_environment

    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    if not head:
        pytest.skip("not run from a git checkout")
    git = capture_environment()["git"]
    assert re.fullmatch(r"[0-9a-f]{40}", git["commit"]) and git["source"] in ("package", "cwd")
