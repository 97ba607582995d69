"""`remeshbench check-method`: a good method passes every required item; each deliberately
broken method (tests/_broken_methods.py) fails exactly the item it breaks."""

import json
import os
from pathlib import Path

import pytest

from remeshbench.cli import main
from remeshbench.bench.conformance import check_method, passed, render_checklist

HERE = str(Path(__file__).resolve().parent)


@pytest.fixture(autouse=True)
def _tests_importable(child_sees_test_methods, monkeypatch):
    monkeypatch.syspath_prepend(HERE)


def _failed(items):
    return {i.name for i in items if i.status == "fail" and i.required}


def test_good_method_subclass_passes_everything(capsys):
    assert main(["check-method", "_broken_methods:Good"]) == 0
    out = capsys.readouterr().out
    for mesh in ("sphere", "open patch", "genus-3", "CAD part"):
        assert f"valid output on {mesh}" in out and f"target window on {mesh}" in out
    assert "FAIL" not in out and out.rstrip().splitlines()[-1].startswith("PASS")


def test_builtin_found_by_registry_name():
    items = check_method("isotropic-ours", meshes=["sphere"])
    assert passed(items) and items[0].detail.startswith("remeshbench.methods.ours:IsotropicOurs")
    assert next(i for i in items if i.name == "version").detail  # a version is reported


def test_duck_typed_plugin():
    items = check_method("_broken_methods:DuckGood", meshes=["sphere"])
    run = next(i for i in items if i.name == "runs on sphere")
    old_worker = ("object is not callable", "attribute 'version'", "attribute 'vertices'")
    if run.status == "fail" and any(text in run.detail for text in old_worker):
        pytest.skip("this worker predates duck-typed plug-ins (competitors branch)")
    assert passed(items), render_checklist("DuckGood", items)
    assert next(i for i in items if i.name == "version").detail == "9.9.9"


@pytest.mark.parametrize("cls, broken", [
    ("WrongShape", {"valid output on sphere"}),
    ("NaNOutput", {"valid output on sphere"}),
    ("MisWound", {"valid output on sphere"}),
    ("Nondeterministic", {"deterministic"}),
    ("MissesTarget", {"target window on sphere"}),
    ("Unvalidated", {"rejects NaN vertices", "rejects out-of-range faces"}),
    ("Crash", {"runs on sphere", "rejects NaN vertices", "rejects out-of-range faces"}),
])
def test_each_broken_method_fails_its_item(cls, broken):
    items = check_method(f"_broken_methods:{cls}", meshes=["sphere"])
    assert _failed(items) == broken, render_checklist(cls, items)
    assert not passed(items)


def test_wrong_shape_and_crash_say_why():
    items = {i.name: i for i in check_method("_broken_methods:WrongShape", meshes=["sphere"])}
    assert "shape (" in items["valid output on sphere"].detail
    items = {i.name: i for i in check_method("_broken_methods:Crash", meshes=["sphere"])}
    assert "SIGSEGV" in items["runs on sphere"].detail
    assert items["valid output on sphere"].status == "skip"
    assert items["deterministic"].status == "skip"


def test_unavailable_and_not_found_skip_the_runs(capsys):
    items = check_method("_broken_methods:Unavailable")
    assert _failed(items) == {"available"} and "libfoo" in items[1].detail
    assert all(i.status == "skip" for i in items[3:])
    assert main(["check-method", "no_such_module:Nothing", "--json"]) == 1
    document = json.loads(capsys.readouterr().out)
    assert not document["passed"] and document["items"][0]["status"] == "fail"
    assert "ModuleNotFoundError" in document["items"][0]["detail"]
    assert main(["check-method", "no-such-method"]) == 1
    assert "unknown method" in capsys.readouterr().out


def test_bad_arguments_are_exit_2(capsys):
    assert main(["check-method", "csf", "--params", "[1]"]) == 2
    assert main(["check-method", "csf", "--mesh", "teapot"]) == 2
    assert "InvalidInputError" in capsys.readouterr().err


def test_found_by_entry_point_name(tmp_path, monkeypatch):
    # an installed plug-in distribution, as pip would leave it (metadata + entry points)
    dist = tmp_path / "site" / "demo_remesher-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: demo-remesher\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[remeshbench.methods]\ndemo-good = _broken_methods:Good\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.setenv("PYTHONPATH", str(tmp_path / "site") + os.pathsep + os.environ["PYTHONPATH"])
    items = check_method("demo-good", meshes=["sphere"])
    assert items[0].detail == "_broken_methods:Good (third-party)"
    assert passed(items), render_checklist("demo-good", items)
