"""`remeshbench remesh` end to end: formats in and out, --json contents, typed failures."""

import json
import subprocess
import sys
import tempfile

import numpy as np
import pytest

from remeshbench.datasets import procedural
from remeshbench.io import read_mesh, write_mesh


def cli(*args):
    """The CLI in a child process that imports the same remeshbench as the tests (not a source
    tree that happens to be the working directory)."""
    from remeshbench.bench.isolation import child_environment

    return subprocess.run([sys.executable, "-m", "remeshbench", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=tempfile.gettempdir(),
                          env=child_environment())


@pytest.fixture(scope="module")
def knot_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "knot.ply"
    write_mesh(path, *procedural.torus_knot(4000, seed=5))
    return path


@pytest.mark.parametrize("out_ext", ["obj", "ply", "off", "stl"])
def test_remesh_writes_every_format(knot_file, tmp_path, out_ext):
    out = tmp_path / f"out.{out_ext}"
    r = cli("remesh", knot_file, out, "--method", "csf", "--target-vertices", 1500, "--json")
    assert r.returncode == 0, r.stderr
    record = json.loads(r.stdout)
    assert record["status"] == "ok" and abs(record["vertices"] - 1500) <= 75
    assert record["seconds"] > 0 and record["faces"] > 0
    mesh = read_mesh(out)
    # STL stores triangle soups: the reader merges the corners back into shared vertices
    assert len(mesh.vertices) == record["vertices"] and len(mesh.faces) == record["faces"]


def test_variant_scale_and_iterations_are_passed(knot_file, tmp_path):
    out = tmp_path / "a.obj"
    r = cli("remesh", knot_file, out, "--variant", "authors-code", "--scale", 1.5,
            "--iterations", 2, "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)["info"]
    assert info["variant"] == "authors-code" and info["scale"] == 1.5
    assert len(info["iterations"]) == 2


def test_bad_file_gives_typed_error_and_exit_code(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    r = cli("remesh", bad, tmp_path / "o.obj", "--json")
    assert r.returncode == 2
    record = json.loads(r.stdout)
    assert record["status"] == "error" and record["error_type"] in ("MeshFileError",
                                                                     "InvalidInputError")
    assert "bad.obj" in record["error"] or "index" in record["error"]
    assert not (tmp_path / "o.obj").exists()


def test_non_manifold_input_is_a_topology_error(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    path = tmp_path / "fin.off"
    write_mesh(path, v, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    r = cli("remesh", path, tmp_path / "o.off", "--json")
    record = json.loads(r.stdout)
    assert r.returncode == 2 and record["error_type"] == "TopologyError"
    assert "non-manifold edge" in record["error"]


def test_methods_lists_ours_as_available():
    r = cli("methods", "--json")
    assert r.returncode == 0
    rows = {row["name"]: row for row in json.loads(r.stdout)}
    assert rows["csf"]["available"] and rows["csf"]["paper_name"] == "csf"
    assert rows["adaptive-dunyach"]["paper_name"] == "adaptive"
