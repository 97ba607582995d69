"""evaluate(): the row's keys, inputs it accepts, bad remeshes (a row, never an exception), bad
originals (typed error), the authors' hand remesh, the CLI, and metrics' independence of methods."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from remeshbench.errors import InvalidInputError
from remeshbench.metrics import METRICS, MetricInfo, Reference, evaluate

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
REQUIRED = ["Hd", "Md", "Hd_abs", "Md_abs", "Hd_vertex", "Md_vertex", "Q_avg", "Q_min",
            "min_angle_deg", "share_angle_lt30", "share_obtuse", "spearman_area_curvature",
            "monotone_share", "edge_manifold", "vertex_manifold", "watertight", "duplicate_faces",
            "degenerate_faces", "boundary_loops", "components", "euler", "flipped_faces",
            "vertices", "faces", "reason"]
GEOMETRIC = ["Hd", "Md", "Hd_vertex", "Md_vertex", "Q_avg", "Q_min", "spearman_area_curvature"]


def _ico(sub=3):
    m = trimesh.creation.icosphere(subdivisions=sub)
    return np.asarray(m.vertices), np.asarray(m.faces)


def _same(a, b):
    """Rows equal, NaN equal to NaN."""
    return a.keys() == b.keys() and all(
        a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k]) and math.isnan(b[k]))
        for k in a)


ORIGINAL = _ico(4)
REMESH = _ico(2)


def test_row_has_every_required_key_and_registry_covers_it():
    row = evaluate(ORIGINAL, REMESH, samples=2000)
    assert set(REQUIRED) <= set(row)
    assert set(row) == set(METRICS)
    for name, info in METRICS.items():
        assert isinstance(info, MetricInfo) and info.name == name
        assert info.direction in ("higher", "lower", None) and info.unit and info.description
    assert METRICS["Hd"].direction == "lower" and METRICS["Q_avg"].direction == "higher"
    assert row["reason"] == "" and row["watertight"] and row["euler_kept"]
    assert row["flipped_faces"] == 0 and row["vertices"] == len(REMESH[0])


def test_same_seed_same_row_and_accepted_input_types():
    a = evaluate(ORIGINAL, REMESH, samples=2000, seed=3)
    b = evaluate(trimesh.Trimesh(*ORIGINAL, process=False),
                 type("M", (), {"vertices": REMESH[0], "faces": REMESH[1]})(), samples=2000, seed=3)
    c = evaluate(Reference(list(ORIGINAL)), [REMESH[0].tolist(), REMESH[1].tolist()],
                 samples=2000, seed=3)
    assert _same(a, b) and _same(a, c)
    d = evaluate(ORIGINAL, REMESH, samples=2000, seed=4)
    assert d["Hd_vertex"] == a["Hd_vertex"] and d["Md"] != a["Md"]


def test_target_vertices_and_details():
    row = evaluate(ORIGINAL, REMESH, samples=1000, target_vertices=200, details=True, bins=7)
    assert row["vertex_ratio"] == len(REMESH[0]) / 200
    assert len(row["curvature_curve"]["area_mean"]) == 7
    assert sum(row["angle_histogram"]["share"]) == pytest.approx(1)


@pytest.mark.parametrize("case", ["empty", "no_faces", "nan", "huge", "bad_index",
                                  "negative_index", "zero_area", "wrong_shape", "ragged",
                                  "float_index", "not_a_mesh"])
def test_bad_remesh_still_gets_a_row(case):
    v, f = REMESH[0].copy(), REMESH[1].copy()
    if case == "empty":
        remeshed = (np.zeros((0, 3)), np.zeros((0, 3), int))
    elif case == "no_faces":
        remeshed = (v, np.zeros((0, 3), int))
    elif case == "nan":
        v[5] = np.nan
        remeshed = (v, f)
    elif case == "huge":  # beyond what the float32 closest-point search can take
        v[5] = 1e39
        remeshed = (v, f)
    elif case == "bad_index":
        f[9, 1] = len(v) + 3
        remeshed = (v, f)
    elif case == "ragged":
        remeshed = (v, [[0, 1, 2], [1, 2]])
    elif case == "float_index":
        remeshed = (v, f + 0.5)
    elif case == "negative_index":
        f[0, 0] = -1
        remeshed = (v, f)
    elif case == "zero_area":
        remeshed = (np.zeros_like(v), f)
    elif case == "wrong_shape":
        remeshed = (v[:, :2], f)
    else:
        remeshed = "not a mesh"
    row = evaluate(ORIGINAL, remeshed, samples=1000)
    assert set(row) == set(METRICS)
    assert row["reason"]
    for key in GEOMETRIC:
        assert math.isnan(row[key]), key
    if case in ("nan", "huge"):
        assert row["nan_vertices"] == 1 and "vertex 5" in row["reason"]
        assert row["watertight"] is True  # topology is still measured
    if case in ("bad_index", "negative_index"):
        assert row["bad_index_faces"] == 1 and "face" in row["reason"]
        assert math.isnan(row["watertight"])
    if case == "empty":
        assert row["vertices"] == 0 and row["faces"] == 0 and "empty" in row["reason"]
    if case == "zero_area":
        assert "area" in row["reason"] and row["degenerate_faces"] == len(f)


@pytest.mark.parametrize("case", ["empty", "nan", "bad_index", "zero_area", "not_a_mesh",
                                  "wrong_shape"])
def test_bad_original_raises_typed_error(case):
    v, f = ORIGINAL[0].copy(), ORIGINAL[1].copy()
    if case == "empty":
        original = (np.zeros((0, 3)), np.zeros((0, 3), int))
    elif case == "nan":
        v[2] = np.inf
        original = (v, f)
    elif case == "bad_index":
        f[4, 2] = len(v)
        original = (v, f)
    elif case == "zero_area":
        original = (np.ones_like(v), f)
    elif case == "wrong_shape":
        original = (v, f[:, :2])
    else:
        original = 42
    with pytest.raises(InvalidInputError, match="original"):
        evaluate(original, REMESH, samples=100)


def test_a_failing_family_becomes_a_reason(monkeypatch):
    import remeshbench.metrics.evaluation as ev

    def boom(*a, **k):
        raise RuntimeError("kaput")

    monkeypatch.setattr(ev, "quality", boom)
    row = evaluate(ORIGINAL, REMESH, samples=500)
    assert "quality failed: RuntimeError: kaput" in row["reason"]
    assert math.isnan(row["Q_avg"]) and row["Hd"] >= 0


def test_authors_hand_remesh():
    orig, rem = SHARED / "data" / "hand.obj", SHARED / "data" / "hand_authors_remesh.obj"
    if not (orig.exists() and rem.exists()):
        pytest.skip("shared hand meshes not available")
    load = lambda p: trimesh.load(p, process=False, force="mesh")  # noqa: E731
    row = evaluate(load(orig), load(rem), samples=20000)
    assert row["vertices"] == 21605
    assert row["duplicate_faces"] == 39
    assert row["Q_min"] == 0
    assert row["watertight"] is False and row["edge_manifold"] is False
    assert row["euler_original"] == 2
    assert 0 < row["Hd"] < 0.02 and 0 < row["Md"] < 1e-3  # a faithful remesh otherwise
    assert 0.8 < row["Q_avg"] < 0.95


def test_cli_evaluate_json(tmp_path, capsys):
    from remeshbench.cli import main

    a, b = tmp_path / "a.obj", tmp_path / "b.obj"
    trimesh.Trimesh(*ORIGINAL, process=False).export(a)
    trimesh.Trimesh(*REMESH, process=False).export(b)
    assert main(["evaluate", str(a), str(b), "--json", "--samples", "500"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["vertices"] == len(REMESH[0]) and row["watertight"] is True and row["Hd"] > 0
    assert main(["evaluate", str(a), str(b), "--samples", "500"]) == 0
    assert re.search(r"^Q_avg\s+0\.\d+", capsys.readouterr().out, re.M)
    assert main(["evaluate", str(tmp_path / "missing.obj"), str(b)]) == 2
    assert "missing.obj" in capsys.readouterr().err


def test_cli_evaluate_gives_a_row_for_a_broken_remesh_file(tmp_path, capsys):
    from remeshbench.cli import main

    a, empty = tmp_path / "a.obj", tmp_path / "empty.obj"
    trimesh.Trimesh(*ORIGINAL, process=False).export(a)
    empty.write_text("")
    # exit 1: a script notices the unreadable file; the row is still printed
    assert main(["evaluate", str(a), str(empty), "--json", "--samples", "500"]) == 1
    row = json.loads(capsys.readouterr().out)
    assert row["vertices"] == 0 and row["Hd"] is None
    assert "empty.obj" in row["reason"]


def test_metrics_share_no_code_with_methods():
    root = Path(__file__).resolve().parents[1] / "remeshbench" / "metrics"
    for path in root.glob("*.py"):
        text = path.read_text()
        assert not re.search(r"(import|from)\s+[.\w]*(methods|_core)\b", text), path.name
