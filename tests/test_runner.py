"""The runner end to end on hand-made meshes: a run directory with a record per task, unavailable
methods recorded without running, timing groups alone and last, resume, legacy results."""

import csv
import json
import os
from pathlib import Path

import pytest

from _legacy_results import write_legacy_results
from _runner_support import make_plan
from remeshbench.bench import runner
from remeshbench.bench.executors import LocalExecutor
from remeshbench.bench.plan import BenchMesh, build_tasks, resolve_methods
from remeshbench.bench.spec import parse_spec
from remeshbench.results import load_run
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError
from remeshbench.methods import registry
from remeshbench.methods.base import MethodInfo



pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


@pytest.fixture
def missing_method(monkeypatch):
    """A registered method whose requirement is not installed."""
    monkeypatch.setitem(registry.BUILTIN, "fake-missing", MethodInfo(
        "fake-missing", "no_such_module_xyz:Nope", "test", "needs a module that is not here",
        requires=("no_such_module_xyz",), extra="fake"))
    return "fake-missing"


@pytest.fixture(scope="module")
def meshes():
    return [("sphere", procedural.sphere(600)), ("torus", procedural.torus(700))]


def _rows(run_dir):
    return list(csv.DictReader(open(Path(run_dir) / "records.csv")))


def test_a_run_directory_holds_every_task(tmp_path, meshes, missing_method):
    plan = make_plan(meshes, ["csf", "_isolation_methods:Raises", missing_method],
                     targets=[300], samples=2000, seeds=[3])
    assert [(g, m.spec.name) for g, m in plan.unavailable()] == [("quality", missing_method)]
    out = runner.execute(plan, tmp_path / "run", tty=False, progress_stream=open(os.devnull, "w"))
    run = load_run(out)
    frame = run.records
    assert len(frame) == 6 and frame["task_key"].is_unique
    status = dict(zip(zip(frame["mesh"], frame["method"]), frame["status"]))
    assert status[("sphere", "csf")] == "ok" and status[("torus", "_isolation_methods:Raises")] == "exception"
    gone = frame[frame["method"] == missing_method]
    assert set(gone["status"]) == {"unavailable"} and gone["seconds"].isna().all()
    assert "no_such_module_xyz" in gone["error"].iloc[0] and (gone["tries"] == 0).all()
    assert set(frame["seed"]) == {3.0} and set(frame["group"]) == {"quality"}
    meta = run.meta
    assert meta["schema"] == "remeshbench.run/2" and meta["finished"] >= meta["started"]
    env = meta["environment"]
    assert env["packages"]["numpy"] and env["cores"] and env["python"] and "git" in env
    assert meta["seeds"] == [3] and meta["tasks_total"] == 6
    assert meta["meshes"]["sphere"]["sha256"] == frame[frame["mesh"] == "sphere"]["mesh_sha256"].iloc[0]
    assert meta["spec"]["groups"]["quality"]["targets"] == [300]
    assert any(missing_method in note and "unavailable" in note for note in meta["notes"])


def test_timing_groups_run_alone_after_the_others(tmp_path, meshes):
    spec = parse_spec({"groups": {
        "timing": {"suites": ["hand"], "methods": ["csf"], "targets": [300], "samples": 2000,
                   "timing": True, "repeats": 2},
        "quality": {"suites": ["hand"], "methods": ["csf", "isotropic-ours"], "targets": [300],
                    "samples": 2000}}}, "test")
    methods = resolve_methods(spec)
    members = [BenchMesh(i, "hand", v, f) for i, (v, f) in meshes[:1]]
    plan = runner.Plan(spec, methods, {}, meshes={("timing", "hand"): members,
                                                  ("quality", "hand"): members})
    plan.tasks = build_tasks(spec, methods, plan.meshes)
    calls = []

    class Spy(LocalExecutor):
        def run(self, tasks, on_record, concurrency=None):
            tasks = list(tasks)
            calls.append(({t.group for t in tasks}, concurrency))
            super().run(tasks, on_record, concurrency)

    spy = Spy({m.id: m for m in members}, 2)
    out = runner.execute(plan, tmp_path / "run", tty=False, executor=spy,
                         progress_stream=open(os.devnull, "w"))
    assert calls == [({"quality"}, None), ({"timing"}, 1)]
    groups = [r["group"] for r in _rows(out)]
    assert groups == ["quality"] * 2 + ["timing"] * 2  # listed first in the spec, run last
    assert sorted(int(r["repeat"]) for r in _rows(out) if r["group"] == "timing") == [0, 1]
    notes = load_run(out).meta["notes"]
    assert any("timing" in n and "one at a time" in n for n in notes)


def test_resume_runs_only_what_is_missing(tmp_path, meshes):
    plan = make_plan(meshes, ["csf", "_isolation_methods:Identity"], targets=[300], samples=2000,
                     max_target_ratio=1.0)
    out = runner.execute(plan, tmp_path / "run", tty=False, progress_stream=open(os.devnull, "w"))
    full = {r["task_key"]: r for r in _rows(out)}
    # what a SIGKILL leaves: two finished rows and half a row being written
    lines = (out / "records.csv").read_text().splitlines(keepends=True)
    (out / "records.csv").write_text("".join(lines[:3]) + lines[3][:40])
    with pytest.raises(InvalidInputError, match="--resume"):
        runner.check_out(out)
    runner.check_out(out, resume=True)
    plan2 = make_plan(meshes, ["csf", "_isolation_methods:Identity"], targets=[300],
                      samples=2000, max_target_ratio=1.0)
    runner.execute(plan2, out, resume=True, tty=False, progress_stream=open(os.devnull, "w"))
    again = _rows(out)
    assert len(again) == 4 and {r["task_key"] for r in again} == set(full)
    for r in again:
        for column in ("status", "vertices", "Q_min", "Hd", "mesh_sha256"):
            assert r[column] == full[r["task_key"]][column]
    meta = load_run(out).meta
    assert meta["tasks_skipped"] == 2 and len(meta["resumed"]) == 1


def test_check_out_leaves_nothing_behind(tmp_path):
    runner.check_out(tmp_path / "a" / "b")
    assert not (tmp_path / "a").exists()
    (tmp_path / "file").write_text("x")
    with pytest.raises(InvalidInputError, match="not a directory"):
        runner.check_out(tmp_path / "file")


def test_summary_counts_valid_results_and_takes_medians(tmp_path, meshes):
    plan = make_plan(meshes, ["csf", "_isolation_methods:Raises"], targets=[300], samples=2000)
    out = runner.execute(plan, tmp_path / "run", tty=False, progress_stream=open(os.devnull, "w"))
    frame = load_run(out).records
    summary = runner.summarize(out).set_index("method")
    assert summary.loc["csf", "valid"] == 2 and summary.loc["_isolation_methods:Raises", "valid"] == 0
    assert summary.loc["csf", "Q_min"] == pytest.approx(frame[frame.method == "csf"]["Q_min"].median())
    text = runner.format_summary(summary.reset_index())
    assert "2/2" in text and "0/2" in text and "median" in text


def test_legacy_results_json_still_loads(tmp_path):
    path = tmp_path / "results.json"
    write_legacy_results(path, {"environment": {}, "config": {"suite": "quick", "seed": 0},
                        "meshes": {"m": {"vertices": 10, "faces": 16, "sha256_arrays": "ab"}},
                        "rows": [{"mesh": "m", "method": "csf", "status": "ok",
                                  "target_vertices": 5, "seconds": 0.5,
                                  "metrics": {"Q_min": 0.5, "Hd": 0.01}}]})
    frame = load_run(tmp_path).records
    assert list(frame["method"]) == ["csf"] and frame["Q_min"].iloc[0] == 0.5


def test_load_results_rejects_other_files(tmp_path):
    path = tmp_path / "x.json"
    path.write_text(json.dumps({"rows": []}))
    with pytest.raises(InvalidInputError, match="not a remeshbench.results"):
        load_run(path)


def test_environment_names_the_commit_of_the_checkout():
    import re
    import subprocess

    from remeshbench.bench.environment import capture_environment

    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    if not head:
        pytest.skip("not run from a git checkout")
    git = capture_environment()["git"]
    assert re.fullmatch(r"[0-9a-f]{40}", git["commit"]) and git["source"] in ("package", "cwd")


def test_progress_is_a_bar_on_a_terminal_and_lines_otherwise():
    import io

    from remeshbench.bench.progress import Progress

    done = {"status": "ok", "seconds": 0.5, "group": "g", "mesh": "m", "method": "csf",
            "target_vertices": 9}
    failed = {**done, "status": "crash", "error": "killed by signal 11 (SIGSEGV)", "method": "x"}
    lines = io.StringIO()
    with Progress(2, stream=lines, tty=False) as p:
        p.update(done)
        p.update(failed)
    first, second = lines.getvalue().splitlines()
    assert first.startswith("[1/2] g m csf t=9 ok 0.50 s | no failures | eta ")
    assert second.startswith("[2/2] g m x t=9 crash") and "failures 1 (crash 1)" in second
    bar = io.StringIO()
    with Progress(2, stream=bar, tty=True) as p:
        p.update(done)
        p.update(failed)
    text = bar.getvalue()
    assert "2/2" in text and "failures 1 (crash 1)" in text and "SIGSEGV" in text
    assert "[1/2]" not in text


def test_the_results_format_doc_names_every_column_and_run_key():
    doc = Path(__file__).resolve().parents[1] / "docs" / "results-format.md"
    if not doc.exists():
        pytest.skip("docs not in this checkout")
    text = doc.read_text()
    from remeshbench.results import RUN_SCHEMA, record_columns

    assert RUN_SCHEMA in text
    missing = [c for c in record_columns() if f"`{c}`" not in text]
    assert not missing, f"undocumented columns: {missing}"
    for key in ("spec", "environment", "started", "finished", "meshes", "mesh_failures",
                "tasks_total", "notes", "seeds", "methods", "executor"):
        assert f"`{key}`" in text, key


def test_meshes_of_a_standin_suite_say_so_in_their_meta():
    from remeshbench.bench.plan import load_meshes
    from remeshbench.datasets import Suite, procedural_entry

    standin = Suite("paper-shrec", "d", [procedural_entry("sphere", 500, 0)])
    standin.standin_for, standin.note = "SHREC (paper Tables 1-2)", "ran on the stand-ins"
    plain = Suite("quick", "d", [procedural_entry("torus", 500, 0)])
    meshes, failures = load_meshes({("quality", "paper-shrec"): standin, ("quality", "quick"): plain})
    [m] = meshes[("quality", "paper-shrec")]
    assert m.meta["standin"] == "SHREC (paper Tables 1-2)" and m.meta["suite_note"] == "ran on the stand-ins"
    assert m.meta["sha256_arrays"] == m.sha256 and m.meta["vertices"] == len(m.vertices)
    assert meshes[("quality", "quick")][0].meta["standin"] is None and not failures
