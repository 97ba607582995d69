"""User collections: SHREC, ModelNet (with its broken OFF header), Thingi10K, folders and globs."""

from pathlib import Path

import numpy as np
import pytest

from remeshbench import datasets
from remeshbench.errors import InvalidInputError
from remeshbench.io import write_mesh

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
MODELNET_OFF = "OFF4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"


def modelnet_tree(tmp_path):
    root = tmp_path / "ModelNet40"
    for rel in ["airplane/test/airplane_0628.off", "airplane/test/airplane_0627.off",
                "airplane/train/airplane_0001.off", "bed/test/bed_0516.off", "chair/test/chair_0890.off"]:
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(MODELNET_OFF)
    return root


def test_modelnet_loader_and_header_quirk(tmp_path):
    root = modelnet_tree(tmp_path)
    entries = datasets.modelnet_entries(tmp_path)  # the parent of ModelNet40 works too
    assert [e.id for e in entries] == [
        "modelnet/airplane/train/airplane_0001", "modelnet/airplane/test/airplane_0627",
        "modelnet/airplane/test/airplane_0628", "modelnet/bed/test/bed_0516", "modelnet/chair/test/chair_0890",
    ]  # fmt: skip
    m = entries[0].load()
    assert m.topology["genus"] == 0 and any("ModelNet" in n for n in m.notes)
    assert [e.id for e in datasets.modelnet_entries(root, classes=["bed"], splits=("test",))] == ["modelnet/bed/test/bed_0516"]
    got = datasets.get("modelnet/bed/test/bed_0516", root=root).load()
    assert got.path == str(root / "bed" / "test" / "bed_0516.off")


def test_paper_modelnet_reports_each_missing_class(tmp_path, monkeypatch):
    modelnet_tree(tmp_path)
    monkeypatch.setenv("REMESHBENCH_MODELNET", str(tmp_path))
    suite = datasets.suite("paper-modelnet")
    assert suite.ids() == ["modelnet/airplane/test/airplane_0627", "modelnet/bed/test/bed_0516"]
    missing = {m.id for m in suite.missing}
    assert missing == {f"modelnet/{c}" for c in datasets.PAPER_MODELNET_CLASSES} - {"modelnet/airplane", "modelnet/bed"}
    meshes, failures = suite.load()
    assert len(meshes) == 2 and len(failures) == 6 and all("not" in f.reason or "no " in f.reason for f in failures)
    pinned = datasets.suite("paper-modelnet", instances={"airplane": "airplane_0628", "bed": "bed_9999"})
    assert pinned.ids() == ["modelnet/airplane/test/airplane_0628"]
    assert any(m.id == "modelnet/bed" and "bed_9999" in m.reason for m in pinned.missing)


def test_paper_constants_match_the_paper_tables():
    tables = SHARED / "paper" / "tables.csv"
    if not tables.exists():
        pytest.skip("shared paper tables absent")
    import csv

    rows = list(csv.DictReader(tables.open()))
    assert set(datasets.PAPER_SHREC_MODELS) == {r["model"] for r in rows if r["dataset"] == "shrec"}
    assert set(datasets.PAPER_MODELNET_CLASSES) == {r["model"] for r in rows if r["dataset"] == "modelnet"}


def test_paper_suites_without_folder_are_the_standins_and_say_so(monkeypatch):
    monkeypatch.delenv("REMESHBENCH_SHREC", raising=False)
    monkeypatch.delenv("REMESHBENCH_MODELNET", raising=False)
    for paper, standin, env in (("paper-shrec", "shrec-standin", "REMESHBENCH_SHREC"),
                                ("paper-modelnet", "modelnet-standin", "REMESHBENCH_MODELNET")):
        s, ref = datasets.suite(paper), datasets.suite(standin)
        assert s.name == paper and s.standin_for == ref.standin_for and s.standin_for
        assert env in s.note and standin in s.note and "not comparable" in s.note
        assert s.ids() + [m.id for m in s.missing] == ref.ids() + [m.id for m in ref.missing]
        assert len(s) == (10 if paper == "paper-shrec" else 8)
        assert s.info()["note"] == s.note


def test_paper_shrec_with_a_missing_folder_lists_all_missing(tmp_path):
    s = datasets.suite("paper-shrec", root=tmp_path / "nope")  # asked for: no silent fallback
    assert s.entries == [] and len(s.missing) == 10 and s.standin_for is None


def test_paper_shrec_resolves_names(tmp_path):
    write_mesh(tmp_path / "a" / "Ant.off", V, F)  # case-insensitive
    write_mesh(tmp_path / "b" / "spider_2.ply", V, F)  # loose match
    write_mesh(tmp_path / "antelope.obj", V, F)  # must not match "ant"
    suite = datasets.suite("paper-shrec", root=tmp_path)
    assert suite.ids() == ["shrec/ant", "shrec/spider"]
    assert suite.entries[0].load().path == str(tmp_path / "a" / "Ant.off")
    assert len(suite.missing) == 8
    write_mesh(tmp_path / "shrec07" / "81.off", V, F)  # numbered collections: pin by path
    pinned = datasets.suite("paper-shrec", root=tmp_path, instances={"ant": "shrec07/81.off", "bird": "nope.off"})
    assert pinned.entries[0].load().path == str(tmp_path / "shrec07" / "81.off")
    assert any(m.id == "shrec/bird" and "nope.off does not exist" in m.reason for m in pinned.missing)


def test_paper_shrec_hand_from_shared_data():
    if not (SHARED / "data" / "hand.obj").exists():
        pytest.skip("shared data absent")
    meshes, failures = datasets.suite("paper-shrec", root=SHARED / "data").load()
    assert [m.id for m in meshes] == ["shrec/hand"] and len(failures) == 9
    assert meshes[0].topology["vertices"] == 20470 and meshes[0].topology["genus"] == 0


def test_loaded_info_is_json(tmp_path):
    import json

    write_mesh(tmp_path / "m.obj", V, F)
    m = datasets.get(f"file:{tmp_path / 'm.obj'}").load()
    assert json.loads(json.dumps(m.info()))["topology"]["genus"] == 0
    assert json.loads(json.dumps(datasets.suite("quick").info()))["name"] == "quick"


def test_thingi10k_and_shrec_collections(tmp_path):
    raw = tmp_path / "Thingi10K" / "raw_meshes"
    write_mesh(raw / "32770.stl", V, F)
    write_mesh(raw / "100349.obj", V, F)
    e = datasets.thingi10k_entries(tmp_path / "Thingi10K")
    assert [x.id for x in e] == ["thingi10k/100349", "thingi10k/32770"]
    assert e[1].load().topology["closed"]
    assert "Thingiverse" in e[0].license
    assert [x.id for x in datasets.shrec_entries(raw)] == ["shrec/100349", "shrec/32770"]
    assert datasets.get("thingi10k/32770", root=tmp_path / "Thingi10K").load().faces.shape == (4, 3)


def test_folder_and_glob(tmp_path):
    write_mesh(tmp_path / "x" / "m.obj", V, F)
    write_mesh(tmp_path / "x" / "m.ply", V, F)
    write_mesh(tmp_path / "y" / "n.off", V, F)
    ids = [e.id for e in datasets.folder_entries(tmp_path)]
    assert ids == ["folder/x/m.obj", "folder/x/m.ply", "folder/y/n"]
    globbed = datasets.suite("folder", root=str(tmp_path / "**" / "*.off"))
    assert globbed.ids() == ["folder/y/n"]
    with pytest.raises(InvalidInputError, match="no such directory"):
        datasets.folder_entries(tmp_path / "nope")
    with pytest.raises(InvalidInputError, match="matches no mesh"):
        datasets.folder_entries(str(tmp_path / "*.stl"))
    with pytest.raises(InvalidInputError, match="needs root"):
        datasets.suite("folder")


def test_a_non_file_named_like_a_mesh_is_listed_and_refused_by_the_reader(tmp_path):
    """A FIFO, a dangling link or an empty directory called x.obj is listed (its load then fails
    by name), not silently left out of the run; a directory of meshes called x.obj is a folder."""
    import os

    from remeshbench.datasets import procedural
    from remeshbench.errors import MeshFileError

    os.mkfifo(tmp_path / "pipe.obj")
    (tmp_path / "gone.obj").symlink_to(tmp_path / "missing.obj")
    (tmp_path / "empty.obj").mkdir()
    (tmp_path / "holder.obj").mkdir()
    write_mesh(tmp_path / "holder.obj" / "inner.obj", *procedural.sphere(50))
    entries = {e.id: e for e in datasets.folder_entries(tmp_path)}
    assert set(entries) == {"folder/pipe", "folder/gone", "folder/empty", "folder/holder.obj/inner"}
    for name, words in (("pipe", "fifo"), ("gone", "does not exist"), ("empty", "directory")):
        with pytest.raises(MeshFileError, match=f"(?i){words}"):
            entries[f"folder/{name}"].reader()
