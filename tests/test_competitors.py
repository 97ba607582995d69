"""Every available competitor adapter on a small sphere and an open patch: valid output with the
input's topology, a count inside the paper's window, the wrapped distribution's version; plus
the registry metadata of the competitors and the quiet binaries."""

import json
import subprocess
import sys
from importlib.metadata import version

import pytest

from _mesh_checks import assert_valid_like, summary
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError, MethodUnavailableError
from remeshbench.methods import get_info, is_available, list_methods, load
from remeshbench.methods.registry import COMPETITORS
from remeshbench.reports.paper_values import paper_method
from remeshbench.methods.size_search import in_window

RUNNABLE = [m.name for m in COMPETITORS if not m.unavailable]
TARGET = 400


@pytest.fixture(scope="module")
def meshes():
    return {"sphere": procedural.sphere(1200), "patch": procedural.open_patch(1200)}


@pytest.mark.parametrize("name", RUNNABLE)
@pytest.mark.parametrize("which", ["sphere", "patch"])
def test_adapter_gives_a_valid_mesh_in_the_window(name, which, meshes):
    ok, why = is_available(name)
    if not ok:
        pytest.skip(why)
    v, f = meshes[which]
    method = load(name)
    out = method.remesh(v, f, target_vertices=TARGET)
    assert out.vertices.dtype.name == "float64" and out.faces.dtype.name == "int64"
    assert out.vertices.shape[1] == 3 and out.faces.shape[1] == 3
    assert_valid_like(out.vertices, out.faces, summary(v, f))
    assert in_window(len(out.vertices), TARGET), len(out.vertices)
    info = get_info(name)
    if info.knob:  # searched: every try recorded, the kept one among them
        search = out.info["size_search"]
        assert search["knob"] == info.knob and 1 <= len(search["tries"]) <= 6
        assert search["final"] in [t["value"] for t in search["tries"]]
    json.dumps(out.info)  # the info must be storable


@pytest.mark.parametrize("name", RUNNABLE)
def test_version_is_the_wrapped_distribution(name):
    info = get_info(name)
    cls = type(load(name)) if is_available(name)[0] else None
    if cls is None:
        pytest.skip("unavailable")
    expected = version(info.distribution)
    assert cls.version() == expected


def test_explicit_knob_runs_once(meshes):
    if not is_available("botsch")[0]:
        pytest.skip("botsch unavailable")
    out = load("botsch", h=0.2).remesh(*meshes["sphere"], target_vertices=TARGET)
    assert "size_search" not in out.info and out.info["h"] == 0.2


def test_unknown_parameter_is_a_typed_error():
    with pytest.raises(InvalidInputError, match="unknown parameter.*hmaxx"):
        load("mmg", hmaxx=0.1)


def test_binaries_do_not_print(capfd, meshes):
    """ACVD prints every clustering loop and Instant Meshes every stage: nothing may reach the
    caller's stdout/stderr."""
    for name in ("acvd", "instant-meshes", "mmg"):
        if is_available(name)[0]:
            load(name).remesh(*meshes["sphere"], target_vertices=TARGET)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_delaunay_gpu_is_listed_unavailable_with_its_reason():
    ok, why = is_available("delaunay-gpu")
    assert not ok and "no implementation" in why
    assert paper_method("delaunay-gpu") == "delaunay_gpu"
    with pytest.raises(MethodUnavailableError, match="no implementation"):
        load("delaunay-gpu")


def test_missing_module_names_the_install_command(monkeypatch):
    import dataclasses

    from remeshbench.methods import registry

    fake = dataclasses.replace(get_info("botsch"), name="botsch-x",
                               requires=("no_such_module_xyz",))
    monkeypatch.setitem(registry.BUILTIN, "botsch-x", fake)
    ok, why = is_available("botsch-x")
    assert not ok and "no_such_module_xyz" in why
    assert 'pip install "remeshbench[competitors]"' in why and "gpytoolbox==0.3.8" in why


def test_methods_cli_lists_versions_knobs_and_reasons():
    proc = subprocess.run([sys.executable, "-m", "remeshbench", "methods", "--json"],
                          capture_output=True, text=True, check=True)
    rows = {r["name"]: r for r in json.loads(proc.stdout)}
    assert set(rows) >= set(list_methods()) and len(rows) >= 16
    assert rows["mmg"]["knob"] == "hmax" and rows["mmg"]["install"].startswith("pip install")
    assert rows["qem-fast"]["version"] == version("fast-simplification")
    assert not rows["delaunay-gpu"]["available"] and rows["delaunay-gpu"]["why"]
    import importlib.util

    for info in COMPETITORS:  # installed requirements => available (the extra checks agree)
        if not info.unavailable and all(importlib.util.find_spec(m) for m in info.requires):
            assert rows[info.name]["available"], rows[info.name]["why"]


def test_mmg_ridge_detection_is_a_parameter(monkeypatch, meshes):
    from remeshbench.methods import mmg

    seen = []

    def fake_run(argv, cwd, **kw):
        seen.append([str(a) for a in argv])
        raise RuntimeError("stop")

    monkeypatch.setattr(mmg, "run_binary", fake_run)
    for ridges in (False, True):
        with pytest.raises(RuntimeError):
            mmg.MMG(ridges=ridges, hmax=0.1).remesh(*meshes["sphere"])
    assert "-nr" in seen[0] and "-nr" not in seen[1]
    assert seen[0][seen[0].index("-hmax") + 1] == "0.1"
