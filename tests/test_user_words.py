"""Messages in the user's words: the CLI's spellings (--root, --classes, --splits) in every
`datasets` message and listing and in `run`'s; our engine's errors about a file named in the
file's numbering (OBJ from 1, OFF from 0, with the line)."""

import contextlib
import io
import json
import re

import pytest

from remeshbench.cli import main
from remeshbench.datasets.suites import SUITES
from remeshbench.io import write_mesh

API_WORDS = re.compile(r"(?<![\w-])(root|classes|splits)=")
ENV = ("REMESHBENCH_SHREC", "REMESHBENCH_MODELNET", "REMESHBENCH_THINGI10K")


def _cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue() + err.getvalue()


@pytest.fixture
def no_collections(monkeypatch):
    for name in ENV:
        monkeypatch.delenv(name, raising=False)


@pytest.mark.parametrize("argv", [["datasets", "list"], ["datasets", "list", "--json"]])
def test_the_suite_listing_says_the_flags(no_collections, argv):
    code, text = _cli(argv)
    assert code == 0
    assert not API_WORDS.search(text), API_WORDS.findall(text)
    assert "--classes" in text and "--splits" in text and "--root" in text


@pytest.mark.parametrize("name", [n for n in SUITES if n not in ("real", "cgal", "glmark2",
                                                                 "shrec-standin",
                                                                 "modelnet-standin")])
def test_every_suite_message_says_the_flags(no_collections, name):
    for argv in (["datasets", "list", "--suite", name],
                 ["datasets", "list", "--suite", name, "--json"]):
        code, text = _cli(argv)
        assert "Traceback" not in text
        assert not API_WORDS.search(text), (argv, text[-500:])
    if name in ("shrec", "modelnet", "thingi10k", "folder"):  # no folder given: the message
        assert code == 2 and "--root" in text, text


@pytest.mark.parametrize("mesh_id", ["shrec/ant", "modelnet/chair/test/chair_0001",
                                     "thingi10k/42"])
def test_datasets_show_says_the_flags(no_collections, mesh_id):
    code, text = _cli(["datasets", "show", mesh_id])
    assert code == 2 and "--root" in text and not API_WORDS.search(text), text


def test_run_says_the_flags(no_collections, tmp_path):
    for suite in ("shrec", "folder"):
        code, text = _cli(["run", "--suite", suite, "--methods", "csf", "--out",
                           str(tmp_path / suite)])
        assert code == 2 and "--root" in text and not API_WORDS.search(text), text


def _modelnet(tmp_path):
    from remeshbench.datasets import procedural

    v, f = procedural.sphere(100)
    for cls, split, name in (("chair", "train", "a"), ("chair", "test", "b"),
                             ("table", "test", "c")):
        (tmp_path / cls / split).mkdir(parents=True, exist_ok=True)
        write_mesh(tmp_path / cls / split / f"{name}.off", v, f)
    return tmp_path


def test_classes_and_splits_are_flags_of_the_listing_and_of_run(no_collections, tmp_path):
    root = _modelnet(tmp_path / "mn")
    code, text = _cli(["datasets", "list", "--suite", "modelnet", "--root", str(root),
                       "--classes", "chair", "--splits", "test", "--json"])
    assert code == 0
    assert [m["id"] for m in json.loads(text)["entries"]] == ["modelnet/chair/test/b"]
    from remeshbench.cli.run import build_spec, register

    import argparse

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    spec = build_spec(parser.parse_args(["run", "--suite", "modelnet", "--root", str(root),
                                         "--classes", "chair,table", "--splits", "test"]))
    assert spec.groups[0].suite_options == {"classes": ["chair", "table"], "splits": ["test"]}


# -- our engine's errors about a file, in the file's numbering

BOWTIE_V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
TET_V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]


def _write(path, text):
    path.write_text(text)
    return str(path)


def _remesh_error(path, tmp_path):
    code, text = _cli(["remesh", path, str(tmp_path / "out.obj"), "--target-vertices", "40"])
    assert code == 1, text
    return text


def test_engine_errors_on_an_obj_count_from_one_with_lines(tmp_path):
    obj = "# a bowtie: two triangles sharing vertex 1 only\n" + "".join(
        f"v {x} {y} {z}\n" for x, y, z in BOWTIE_V) + "f 1 2 3\nf 1 4 5\n"
    text = _remesh_error(_write(tmp_path / "bowtie.obj", obj), tmp_path)
    assert "non-manifold vertex 1 (line 2) (2 fans)" in text, text
    three = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    edge = "".join(f"v {x} {y} {z}\n" for x, y, z in three) + "f 1 2 3\nf 2 1 4\nf 1 2 5\n"
    text = _remesh_error(_write(tmp_path / "three.obj", edge), tmp_path)
    assert "non-manifold edge (1, 2) (vertices at lines 1 and 2) shared by 3 faces" in text, text
    flip = "".join(f"v {x} {y} {z}\n" for x, y, z in TET_V) + "f 1 3 2\nf 2 1 4\nf 1 4 3\nf 2 3 4\n"
    text = _remesh_error(_write(tmp_path / "flip.obj", flip), tmp_path)
    assert re.search(r"inconsistent orientation at edge \(1, 2\) \(vertices at lines 1 and 2\) "
                     r"\(faces 1 and 2 \(lines 5 and 6\)\)", text), text


def test_engine_errors_on_an_off_count_from_zero_with_lines(tmp_path):
    off = ("OFF\n5 2 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in BOWTIE_V)
           + "3 0 1 2\n3 0 3 4\n")
    text = _remesh_error(_write(tmp_path / "bowtie.off", off), tmp_path)
    assert "non-manifold vertex 0 (line 3) (2 fans)" in text, text


def test_a_polygon_is_named_as_the_file_s_face(tmp_path):
    # a quad then a triangle that runs edge (1, 2) the same way as the quad's first triangle
    obj = "".join(f"v {x} {y} {z}\n" for x, y, z in
                  [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, -1, 0]]) + (
        "f 1 2 3 4\nf 1 2 5\n")
    text = _remesh_error(_write(tmp_path / "quad.obj", obj), tmp_path)
    assert "faces 1 and 2 (lines 6 and 7)" in text, text
