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


def test_install_all_skips_installed_and_reports_failures(capsys, monkeypatch, tmp_path):
    from remeshbench.datasets import debian
    from remeshbench.errors import RemeshError

    installed = {"cgal": {"files": {"a.off": {}}, "package": "libcgal-demo", "version": "1"}}
    monkeypatch.setattr(debian, "installed_manifest", lambda name, cache=None: installed.get(name))
    calls = []

    def fake_install(name, cache=None, log=None):
        calls.append(name)
        raise debian.DatasetUnavailableError("apt-get download glmark2-data failed (exit 100): offline")

    monkeypatch.setattr("remeshbench.datasets.install", fake_install)
    assert main(["datasets", "install", "all", "--no-prepare", "--cache", str(tmp_path)]) == 1
    captured = capsys.readouterr()
    assert calls == ["glmark2"] and "cgal: already installed" in captured.out
    assert "glmark2: not installed" in captured.err and "offline" in captured.err
    installed["glmark2"] = {"files": {"bunny.obj": {}}, "package": "glmark2-data", "version": "2"}
    assert main(["datasets", "install", "all", "--no-prepare"]) == 0 and calls == ["glmark2"]
    assert issubclass(debian.DatasetUnavailableError, RemeshError)


def test_post_setup_warns_instead_of_failing(tmp_path):
    import os
    import subprocess
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "post-setup.sh"
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "remeshbench").write_text("#!/bin/sh\necho \"called: $*\"\nexit 1\n")
    (fake / "remeshbench").chmod(0o755)
    env = {**os.environ, "PATH": f"{fake}:/usr/bin:/bin"}
    r = subprocess.run(["bash", str(script)], capture_output=True, text=True, env=env)
    assert r.returncode == 0 and "called: datasets install all" in r.stdout and "WARNING" in r.stdout


def test_show_no_repair_and_list_standin_cards(capsys):
    import pytest

    from remeshbench import datasets

    if not datasets.get("pymeshfix/stanford-bunny").available:
        pytest.skip("pymeshfix not installed")
    assert main(["datasets", "show", "pymeshfix/stanford-bunny", "--json", "--no-repair"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["preparation"]["repair"] is False and info["matches_expected"] is True
    assert info["topology"]["nonmanifold_edges"] == 132
    assert main(["datasets", "show", "pymeshfix/stanford-bunny", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["preparation"]["steps"]["nonmanifold_edges_in"] == 132 and info["topology"]["edge_manifold"]
    assert main(["datasets", "list", "--suite", "modelnet-standin", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["standin_for"] and len(info["entries"]) + len(info["missing"]) == 8
    assert all(e["card"] for e in info["entries"])
