"""`remeshbench evaluate`: a missing or unreadable remeshed file is a failure a script notices
(non-zero exit) and still gets its row of NaN metrics with the reason under --json."""

import json
import re

import pytest

from remeshbench.cli import main
from remeshbench.datasets import procedural
from remeshbench.io import write_mesh

SAMPLES = ["--samples", "500"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("evaluate")
    original, remeshed = folder / "original.obj", folder / "remeshed.ply"
    write_mesh(original, *procedural.sphere(600))
    write_mesh(remeshed, *procedural.sphere(200))
    return original, remeshed


def evaluate(capsys, *args):
    code = main(["evaluate", *map(str, args)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_readable_remesh_exits_0(files, capsys):
    code, out, _ = evaluate(capsys, *files, "--json", *SAMPLES)
    row = json.loads(out)
    assert code == 0 and row["vertices"] > 0 and row["Hd"] > 0 and not row["reason"]


def test_missing_remesh_exits_1_with_the_nan_row(files, tmp_path, capsys):
    missing = tmp_path / "never-written.obj"
    code, out, err = evaluate(capsys, files[0], missing, "--json", *SAMPLES)
    assert code == 1
    row = json.loads(out)  # strict JSON: NaN metrics are null
    assert row["Hd"] is None and row["Q_avg"] is None and row["vertices"] == 0
    assert "never-written.obj: file does not exist" in row["reason"]
    assert "never-written.obj" in err and "Traceback" not in err


def test_unreadable_remesh_exits_1_in_the_table_too(files, tmp_path, capsys):
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")
    code, out, err = evaluate(capsys, files[0], broken, *SAMPLES)
    assert code == 1
    assert re.search(r"^reason\s+.*line 6: face 0 has vertex index 9", out, re.M)
    assert "MeshFileError" in err


def test_unreadable_original_exits_2_and_prints_no_row(files, tmp_path, capsys):
    code, out, err = evaluate(capsys, tmp_path / "nope.obj", files[1], "--json", *SAMPLES)
    assert code == 2 and out == "" and "nope.obj: file does not exist" in err
