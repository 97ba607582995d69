"""``remeshbench datasets list|show|install``."""

import json

import numpy as np

from remeshbench.cli import main
from remeshbench.io import write_mesh


def test_list_suites_json(capsys):
    assert main(["datasets", "list", "--json"]) == 0
    suites = {s["name"]: s for s in json.loads(capsys.readouterr().out)["suites"]}
    assert {"builtin", "quick", "scaling", "paper-shrec", "paper-modelnet"} <= set(suites)
    assert suites["scaling"]["members"] == 5 and suites["paper-shrec"]["members"] == 10


def test_list_suite_members(capsys):
    assert main(["datasets", "list", "--suite", "quick"]) == 0
    out = capsys.readouterr().out
    assert "procedural/sphere-n2000-s0" in out and "pymeshlab/bone" in out
    assert main(["datasets", "list", "--suite", "paper-shrec", "--root", "/nonexistent", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["entries"] == [] and len(info["missing"]) == 10


def test_show_json_and_text(capsys, tmp_path):
    assert main(["datasets", "show", "procedural/torus-n2000-s1", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["topology"]["genus"] == 1 and info["matches_expected"] is True
    assert len(info["sha256_bytes"]) == 64 and info["cleaning"]["changed"] is False
    p = write_mesh(tmp_path / "t.obj", np.eye(3), np.array([[0, 1, 2]]))
    assert main(["datasets", "show", str(p)]) == 0
    out = capsys.readouterr().out
    assert "1 boundary loop" in out and "sha256" in out


def test_errors_exit_2_with_typed_message(capsys, tmp_path):
    assert main(["datasets", "show", str(tmp_path / "missing.off")]) == 2
    err = capsys.readouterr().err
    assert "MeshFileError" in err and "missing.off" in err and "does not exist" in err
    assert main(["datasets", "show", "bogus/id"]) == 2
    assert "unknown dataset id" in capsys.readouterr().err
    assert main(["datasets", "install", "nothing"]) == 2
    assert "unknown installable source" in capsys.readouterr().err
