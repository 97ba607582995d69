"""`remeshbench show` (one picture of a mesh file or of a task of a run) and `report --methods`."""

import numpy as np
import pytest

from _report_runs import handmade_run, pictures_run
from remeshbench.cli import main
from remeshbench.datasets import procedural
from remeshbench.io import write_mesh
from remeshbench.reports.render import vtk_missing

needs_vtk = pytest.mark.skipif(bool(vtk_missing()), reason="VTK is not installed")


def _picture(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


@needs_vtk
def test_show_a_task_of_a_run_in_each_colour_map(tmp_path, capsys):
    run = pictures_run()
    shots = {}
    for color in ("plain", "quality"):
        out = tmp_path / f"{color}.png"
        assert main(["show", str(run), "--mesh", "box", "--method", "csf", "--color", color,
                     "-o", str(out), "--size", "300x300"]) == 0
        shots[color] = _picture(out)
        assert shots[color].shape == (300, 300, 3) and shots[color].std() > 20
    assert "csf · box" in capsys.readouterr().out
    assert np.abs(shots["plain"] - shots["quality"]).mean() > 5
    # the failed task's mesh is shown too (that is where a user looks for the defect)
    assert main(["show", str(run), "--mesh", "box", "--method", "fin", "-o",
                 str(tmp_path / "fin.png")]) == 0
    assert "invalid_output" in capsys.readouterr().out
    assert main(["show", str(run), "--mesh", "box", "--method", "original", "-o",
                 str(tmp_path / "original.png")]) == 0


@needs_vtk
def test_show_a_mesh_file(tmp_path, capsys):
    mesh = tmp_path / "sphere.ply"
    write_mesh(mesh, *procedural.sphere(500))
    out = tmp_path / "s.png"
    assert main(["show", str(mesh), "--color", "curvature", "-o", str(out)]) == 0
    assert _picture(out).std() > 10 and "sphere.ply · 500 v" in capsys.readouterr().out


def test_show_says_what_is_wrong(tmp_path, capsys):
    run = handmade_run(tmp_path / "run")  # records only: no kept mesh
    assert main(["show", str(run), "--mesh", "hand", "--method", "csf", "-o",
                 str(tmp_path / "x.png")]) == 2
    assert "holds no kept meshes" in capsys.readouterr().err
    assert main(["show", str(run), "--mesh", "nowhere", "--method", "csf", "-o",
                 str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "--mesh 'nowhere' is not one of the run" in err and "hand" in err
    assert main(["show", str(run), "-o", str(tmp_path / "x.png")]) == 2
    assert "needs --mesh and --method" in capsys.readouterr().err
    assert main(["show", str(run), "--mesh", "hand", "--method", "csf", "-o",
                 str(tmp_path / "x.jpg")]) == 2
    assert "PNG" in capsys.readouterr().err


def test_report_methods_chooses_what_is_shown(tmp_path, capsys):
    run = handmade_run(tmp_path / "run")
    out = tmp_path / "report"
    assert main(["report", str(run), "--out", str(out), "--methods", "csf,adaptive-dunyach",
                 "--no-pictures", "--quiet"]) == 0
    board = (out / "leaderboard.md").read_text()
    assert "| csf |" in board and "| adaptive-dunyach |" in board
    assert "particle" not in board
    # the paper's columns stay in Table 1, but particle's crash is no longer in it
    assert "SIGSEGV" not in (out / "table1.md").read_text()
    assert "SIGSEGV" in (tmp_path / "run" / "records.csv").read_text()
    assert "not asked for" in (out / "index.html").read_text()
    assert main(["report", str(run), "--out", str(out), "--methods", "csf,nope"]) == 2
    assert "nope not in this run" in capsys.readouterr().err
