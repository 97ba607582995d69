"""A run keeps each task's output mesh and each model's prepared original (results.outputs), so a
report can be redone from them; --no-keep-outputs keeps none and the report says why."""

import os

import numpy as np
import pytest

from _runner_support import make_plan
from remeshbench.bench import runner
from remeshbench.results.outputs import (OUTPUT_MESH, OutputKeeper, load_original, load_output,
                                       missing_reason)
from remeshbench.bench.spec import SpecError, parse_spec
from remeshbench.results import RunWriter, load_run
from remeshbench.cli.run import build_spec, register
from remeshbench.datasets import procedural


@pytest.fixture(scope="module")
def meshes():
    return [("sphere", procedural.sphere(500)), ("box", procedural.cad_box(500))]


def _run(tmp_path, meshes, keep=True):
    plan = make_plan(meshes, ["isotropic-ours", "_isolation_methods:Raises"], targets=[200],
                     samples=1000)
    plan.spec.keep_outputs = keep
    with open(os.devnull, "w") as quiet:
        return runner.execute(plan, tmp_path / "run", tty=False, progress_stream=quiet)


def test_outputs_are_kept_by_task_and_originals_once(tmp_path, meshes, child_sees_test_methods):
    out = _run(tmp_path, meshes)
    run = load_run(out)
    inputs = dict(meshes)
    for r in run.records.itertuples(index=False):
        kept = load_output(run, r.task_key)
        if r.status == "exception":  # Raises: no mesh, nothing kept
            assert kept is None
            continue
        vertices, faces = kept
        assert len(vertices) == r.vertices and len(faces) == r.faces  # what was measured
        assert vertices.dtype == np.float64 and faces.dtype == np.int64
        original = load_original(run, r.mesh_sha256)
        assert np.array_equal(original[0], inputs[r.mesh][0])
        assert np.array_equal(original[1], inputs[r.mesh][1])
    assert len(list((out / "originals").iterdir())) == 2  # once per model, not per task
    assert len(list((out / "outputs").iterdir())) == 2
    assert not list(out.rglob("*.tmp*"))  # no half-written file left
    assert missing_reason(run) == ""
    assert OUTPUT_MESH not in open(out / "records.csv").readline()


def test_no_keep_outputs_keeps_nothing_and_says_why(tmp_path, meshes, child_sees_test_methods):
    out = _run(tmp_path, meshes, keep=False)
    assert not (out / "outputs").exists() and not (out / "originals").exists()
    run = load_run(out)
    assert run.meta["spec"]["keep_outputs"] is False
    assert "--no-keep-outputs" in missing_reason(run)
    assert len(run.records) == 4  # the records are all there


def test_spec_key_and_cli_flag():
    assert parse_spec({"groups": {"q": {"suites": ["quick"]}}}).keep_outputs is True
    spec = parse_spec({"keep_outputs": False, "groups": {"q": {"suites": ["quick"]}}})
    assert spec.keep_outputs is False and spec.to_dict()["keep_outputs"] is False
    with pytest.raises(SpecError, match="keep_outputs"):
        parse_spec({"keep_outputs": "no", "groups": {"q": {"suites": ["quick"]}}})
    import argparse

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["run", "--suite", "quick", "--no-keep-outputs"])
    assert build_spec(args).keep_outputs is False
    assert build_spec(parser.parse_args(["run", "--suite", "quick"])).keep_outputs is True


def test_a_full_disk_stops_the_keeping_not_the_records(tmp_path):
    writer = RunWriter(tmp_path / "run", min_free_mb=0)
    blocker = tmp_path / "run" / "outputs"
    blocker.write_text("a file where the folder should be")  # mkdir fails like a full disk
    v, f = procedural.sphere(200)
    record = {"task_key": "k1", "mesh": "m", "mesh_sha256": "s", "method": "x", "status": "ok",
              OUTPUT_MESH: (v, f)}
    with pytest.warns(RuntimeWarning, match="no longer kept"):
        writer.append(record)
    writer.append({"task_key": "k2", "mesh": "m", "method": "x", "status": "ok",
                   OUTPUT_MESH: (v, f)})
    assert list(load_run(tmp_path / "run").records["task_key"]) == ["k1", "k2"]
    assert isinstance(writer.outputs, OutputKeeper) and not writer.outputs.keep


def test_an_unreadable_kept_mesh_is_a_typed_error_and_costs_one_picture(tmp_path):
    import shutil

    from _report_runs import pictures_run
    from remeshbench.errors import ResultStoreError
    from remeshbench.reports import write_report
    from remeshbench.reports.render import vtk_missing

    run_dir = tmp_path / "run"
    shutil.copytree(pictures_run(), run_dir)
    record = load_run(run_dir).records.query("method == 'csf' and mesh == 'box'").iloc[0]
    (run_dir / "outputs" / f"{record.task_key}.npz").write_bytes(b"not a zip")
    with pytest.raises(ResultStoreError, match="not a readable kept mesh"):
        load_output(run_dir, record.task_key)
    if vtk_missing():
        return
    write_report(run_dir, tmp_path / "report", formats=("html",))
    html = (tmp_path / "report" / "index.html").read_text()
    assert "1 kept meshes could not be read" in html
    assert (tmp_path / "report" / "pictures" / "box" / "adaptive-dunyach-plain.png").is_file()
    assert not (tmp_path / "report" / "pictures" / "box" / "csf-plain.png").exists()
