"""The bad-input corpus (tests/bad_inputs.py) through every entry point a user has.

For each case: the reader raises a typed error naming the problem or returns arrays; `remesh`,
`evaluate` and `datasets show` exit with a status and a one-line message, never a traceback, a
signal or a hang; a `run` over a folder holding the whole corpus records every file (a load
failure or a row) and finishes. docs/reliability.md tables the outcomes.
"""

import contextlib
import io
import os
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bad_inputs
from remeshbench.cli import main
from remeshbench.errors import RemeshError
from remeshbench.io import read_mesh, write_mesh

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("corpus")
    cases = bad_inputs.generate(folder)
    yield cases
    bad_inputs.make_readable(folder)


@pytest.fixture(scope="module")
def good_mesh(tmp_path_factory):
    from remeshbench.datasets import procedural

    path = tmp_path_factory.mktemp("good") / "sphere.obj"
    write_mesh(path, *procedural.sphere(500))
    return path


def _cli(argv):
    """Run the CLI in-process; (exit code, stdout, stderr). An exception escaping is a failure."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _ids(cases):
    return [case.name for case, _ in cases]


def test_corpus_covers_the_issue_list():
    names = {case.name for case in bad_inputs.CASES}
    for wanted in ("empty", "truncated-ply", "garbage", "off-wrong-counts", "nan-coords",
                   "inf-coords", "huge-coords", "index-out-of-range", "index-negative-bad",
                   "quads", "polygons", "isolated-vertices", "bowtie", "three-faces-on-edge",
                   "duplicated-faces", "inconsistent-winding", "zero-area-faces",
                   "single-triangle", "disjoint-components", "huge-declared-faces",
                   "sparse-2gb", "directory", "unreadable"):
        assert wanted in names


def test_reader_on_every_case(corpus):
    for case, path in corpus:
        try:
            mesh = read_mesh(path)
        except RemeshError as exc:
            assert case.expect in ("error", "either"), f"{case.name}: {exc}"
            message = str(exc).lower()
            if case.words:
                assert any(w in message for w in case.words), f"{case.name}: {exc}"
            assert str(path) in str(exc), f"{case.name}: the error must name the file"
            continue
        assert case.expect in ("loads", "either"), f"{case.name} loaded but should not"
        assert mesh.vertices.shape[1] == 3 and mesh.faces.shape[1] == 3


def test_huge_declared_counts_and_sparse_file_stay_small(corpus):
    """Memory stays bounded: read in a child whose address space is capped at 1.5 GB."""
    paths = [str(p) for c, p in corpus if c.name in ("huge-declared-faces", "huge-declared-ply",
                                                     "sparse-2gb")]
    code = ("import sys, resource\n"
            "resource.setrlimit(resource.RLIMIT_AS, (1536 * 2**20, 1536 * 2**20))\n"
            "from remeshbench.io import read_mesh\n"
            "from remeshbench.errors import MeshFileError\n"
            "for p in sys.argv[1:]:\n"
            "    try:\n"
            "        read_mesh(p)\n"
            "    except MeshFileError as e:\n"
            "        print('ok', e)\n")
    from remeshbench.bench.isolation import child_environment

    res = subprocess.run([sys.executable, "-c", code, *paths], capture_output=True, text=True,
                         timeout=120, env=child_environment())
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.count("ok ") == len(paths), res.stdout


@pytest.mark.parametrize("command", ["remesh", "evaluate-remeshed", "evaluate-original",
                                     "datasets-show"])
def test_cli_on_every_case(corpus, good_mesh, tmp_path, command):
    for case, path in corpus:
        if case.name == "sparse-2gb" and command != "datasets-show":
            continue  # same reader path as datasets-show; keeps the test quick
        argv = {"remesh": ["remesh", str(path), str(tmp_path / "out.obj"), "--target-vertices", "40"],
                "evaluate-remeshed": ["evaluate", str(good_mesh), str(path), "--samples", "2000"],
                "evaluate-original": ["evaluate", str(path), str(good_mesh), "--samples", "2000"],
                "datasets-show": ["datasets", "show", str(path)]}[command]
        code, out, err = _cli(argv)
        assert "Traceback" not in out + err, f"{case.name}: {err[-1500:]}"
        assert isinstance(code, int) and code >= 0, f"{case.name}: exit {code!r}"
        if case.expect == "error":
            assert code != 0, f"{command} on {case.name} exited 0: {out[-300:]}"
            assert str(path) in err or case.name in err, f"{case.name}: {err}"


def test_run_over_the_corpus_records_every_file(corpus, tmp_path):
    folder = corpus[0][1].parent
    out = tmp_path / "run"
    code, stdout, stderr = _cli(["run", "--suite", "folder", "--root", str(folder), "--methods",
                                 "csf", "--samples", "2000", "--out", str(out)])
    assert "Traceback" not in stdout + stderr, stderr[-2000:]
    assert code == 0, stderr[-2000:]
    from remeshbench.results import load_run

    run = load_run(out)
    seen = set(run.records["mesh"]) | {f.get("id") for f in run.meta.get("mesh_failures", [])}
    files = [p for c, p in corpus if p.is_file()]
    assert len(seen) >= len(files), (sorted(seen), [p.name for p in files])
    failed = run.records[run.records["status"] != "ok"]
    for _, row in failed.iterrows():
        assert row["error"], f"{row['mesh']}: a failure without a reason"
