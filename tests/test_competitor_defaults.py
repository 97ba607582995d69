"""The competitor adapters' defaults are what docs/competitors.md says and what the measurement
chose: each adapter passes the documented parameters, is not worse than the library's plain call
by Q_min on a small mesh, and does not depend on what ran before it in the process.

The plain calls are the ones of benchmarks/bench_competitor_uses.py (one definition), each run
in a fresh interpreter as there (pymeshlab remembers a filter's parameters between calls).
"""

import importlib
import math
import re
from pathlib import Path

import numpy as np
import pytest

from remeshbench.datasets import procedural
from remeshbench.methods import is_available, load
from remeshbench.methods.registry import COMPETITORS
from remeshbench.methods.size_search import in_window

from _benchmark_modules import load_benchmark

ROOT = Path(__file__).resolve().parents[1]
TARGET = 400
#: Draws of a plain call whose output changes from run to run (instant-meshes' threaded solver:
#: Q_min 0.35-0.67 over 13 runs on this sphere), compared by their median: one draw above the
#: adapter's 0.65 made a CI red.
PLAIN_DRAWS = 7


def q_min(vertices, faces) -> float:
    """Smallest Eq. 9 quality 6/sqrt(3) S / (p h), computed here independently of the metrics."""
    tri = np.asarray(vertices, float)[np.asarray(faces)]
    e = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    return float((6.0 / math.sqrt(3.0) * area / (0.5 * e.sum(1) * e.max(1))).min())


def need(name):
    ok, why = is_available(name)
    if not ok:
        pytest.skip(why)


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("bench_competitor_uses.py", "bench_competitor_uses")


@pytest.fixture(scope="module")
def sphere():
    return procedural.sphere(1200)


# --- pyacvd: enough points per cluster -------------------------------------------------------

def test_pyacvd_subdivisions_give_the_asked_points_per_cluster(sphere):
    need("pyacvd")
    import pyacvd
    import pyvista as pv

    from remeshbench.methods.acvd import subdivisions_for

    v, f = sphere
    for ratio in (10, 100):
        k = subdivisions_for(v, f, TARGET, ratio, 10**9)
        points = []
        for j in (k - 1, k):  # the fewest: k reaches the ratio, k - 1 does not
            if j < 0:
                points.append(0)
                continue
            clus = pyacvd.Clustering(pv.PolyData.from_regular_faces(v, f))
            if j:
                clus.subdivide(j)
            points.append(clus.mesh.n_points)
        assert points[1] >= ratio * TARGET > points[0], (ratio, k, points)
    # the memory cap wins over the ratio
    assert subdivisions_for(v, f, TARGET, 100, 10000) == 1  # 1200 -> 4.8k -> 19k -> 77k


def test_pyacvd_default_clusters_100_points_per_vertex(sphere):
    need("pyacvd")
    adapter = load("pyacvd")
    assert adapter.param("points_per_cluster") == 100 and adapter.param("subdivide") is None
    out = adapter.remesh(*sphere, target_vertices=TARGET)
    assert out.info["clustered_points"] >= 100 * TARGET and out.info["subdivide"] == 3
    assert len(out.vertices) == TARGET


def test_pyacvd_adapter_beats_the_plain_call(bench, sphere):
    """The plain call clusters 3 points per vertex here (Q_min about 0.3); the adapter's
    subdivision gives about 0.6. Reverting to the old default (>= 3 N points: no subdivision on
    this mesh) makes the two equal."""
    need("pyacvd")
    v, f = sphere
    plain = next(u for u in bench.pyacvd_uses() if u.label == "plain")
    _, pv_, pf, _, _, _ = bench.call_in_child(plain, v, f, TARGET)
    out = load("pyacvd").remesh(v, f, target_vertices=TARGET)
    assert q_min(out.vertices, out.faces) >= q_min(pv_, pf) + 0.15


# --- every adapter: not worse than its plain call on a small mesh ----------------------------

PLAIN = [m.name for m in COMPETITORS if not m.unavailable]


@pytest.mark.parametrize("name", PLAIN)
def test_adapter_not_worse_than_its_plain_call(bench, sphere, name):
    need(name)
    plain = [u for make in bench.USES for u in make() if u.method == name and u.label == "plain"]
    assert plain, f"{name}: no plain call in benchmarks/bench_competitor_uses.py"
    v, f = sphere
    status, pv_, pf, _, _, error = bench.call_in_child(plain[0], v, f, TARGET)
    assert pv_ is not None, error
    out = load(name).remesh(v, f, target_vertices=TARGET)
    assert in_window(len(out.vertices), TARGET), (name, len(out.vertices))
    if status == "target_not_reached":  # e.g. MMG's absolute hausd 0.01 stops it at ~1,100
        assert not in_window(len(pv_), TARGET)
        return
    if plain[0].repeatable:
        _, again_v, again_f, _, _, _ = bench.call_in_child(plain[0], v, f, TARGET)
        assert np.array_equal(again_v, pv_) and np.array_equal(again_f, pf), \
            f"{name}: the plain call changed between two runs; mark its Use repeatable=False"
        theirs = q_min(pv_, pf)
    else:
        theirs = float(np.median([q_min(pv_, pf)] + [
            q_min(*bench.call_in_child(plain[0], v, f, TARGET)[1:3])
            for _ in range(PLAIN_DRAWS - 1)]))
    assert q_min(out.vertices, out.faces) >= theirs - 0.01, (name, theirs)


# --- pymeshlab: a run does not depend on the previous call's parameters ----------------------

POLLUTE = {
    "meshlab-isotropic": ("meshing_isotropic_explicit_remeshing",
                          {"iterations": 1, "featuredeg": 5.0, "checksurfdist": False,
                           "splitflag": False, "collapseflag": False, "swapflag": False,
                           "smoothflag": False, "reprojectflag": False, "adaptive": True}),
    "qem-meshlab": ("meshing_decimation_quadric_edge_collapse",
                    {"targetfacenum": 500, "qualitythr": 1.0, "preserveboundary": True,
                     "boundaryweight": 3.0, "preservenormal": True, "optimalplacement": False,
                     "planarquadric": True, "planarweight": 0.5, "qualityweight": True}),
}


@pytest.mark.parametrize("name", sorted(POLLUTE))
def test_pymeshlab_adapters_pass_every_parameter(name, sphere):
    """pymeshlab keeps a filter's parameters from the previous call for those a call leaves out;
    the adapters pass them all, so a call with other values in between changes nothing."""
    need(name)
    import pymeshlab

    v, f = sphere
    first = load(name).remesh(v, f, target_vertices=TARGET)
    filter_name, other = POLLUTE[name]
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    getattr(ms, filter_name)(**other)
    again = load(name).remesh(v, f, target_vertices=TARGET)
    assert np.array_equal(first.faces, again.faces)
    assert np.allclose(first.vertices, again.vertices)


# --- the documented parameters reach the libraries --------------------------------------------

def test_mmg_scales_hausd_to_the_diagonal_and_skips_ridges(monkeypatch, sphere):
    need("mmg")
    from remeshbench.methods import mmg

    seen = []

    def fake_run(argv, cwd, **kw):
        seen.append([str(a) for a in argv])
        raise RuntimeError("stop")

    monkeypatch.setattr(mmg, "run_binary", fake_run)
    v, f = sphere
    with pytest.raises(RuntimeError):
        mmg.MMG(hmax=0.1).remesh(v * 3.0, f)
    argv = seen[0]
    diagonal = float(np.linalg.norm((v * 3.0).max(0) - (v * 3.0).min(0)))
    assert float(argv[argv.index("-hausd") + 1]) == pytest.approx(0.01 * diagonal, rel=1e-9)
    assert "-nr" in argv and argv[argv.index("-hgrad") + 1] == "1.3"


def test_cgal_runs_the_examples_ten_iterations(monkeypatch, sphere):
    need("cgal-isotropic")
    from CGAL import CGAL_Polygon_mesh_processing as pmp

    calls = []
    real = pmp.isotropic_remeshing

    def spy(*args):
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(pmp, "isotropic_remeshing", spy)
    load("cgal-isotropic", target_edge_length=0.2).remesh(*sphere)
    assert len(calls) == 1 and len(calls[0]) == 4 and calls[0][3] == 10


# --- docs/competitors.md states the defaults the adapters have --------------------------------

def adapters_table() -> dict:
    """``{method: {parameter: default text}}`` from the "The adapters" table of the docs."""
    text = (ROOT / "docs" / "competitors.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[0].startswith("`") and cells[1].endswith(".py"):
            rows[cells[0].strip("`")] = dict(re.findall(r"`(\w+)` \(([^)]*)\)", cells[4]))
    return rows


def test_docs_state_the_adapters_defaults():
    table = adapters_table()
    for info in COMPETITORS:
        if info.unavailable:
            continue
        assert info.name in table, f"{info.name} missing from docs/competitors.md"
        module, _, name = info.entry.partition(":")
        cls = getattr(importlib.import_module(module), name)  # light: heavy imports are lazy
        documented = table[info.name]
        for key, value in cls.defaults.items():
            if key == info.knob:
                continue
            assert key in documented, f"{info.name}: default {key} not documented"
            shown = re.match(r"(True|False|None|[-+]?[\d_]*\.?\d+)", documented[key])
            assert shown, (info.name, key, documented[key])
            if isinstance(value, bool) or value is None:
                assert shown.group(1) == str(value), (info.name, key, documented[key], value)
            else:
                assert float(shown.group(1).replace("_", "")) == pytest.approx(value), \
                    (info.name, key, documented[key], value)


# --- the changed defaults, each against the call it replaced (red when reverted) -------------

def plain_q_min(bench, name, label, v, f, target):
    use = next(u for make in bench.USES for u in make() if u.method == name and u.label == label)
    status, pv_, pf, _, _, error = bench.call_in_child(use, v, f, target)
    assert pv_ is not None and status == "ok", error
    return q_min(pv_, pf)


def test_acvd_subsamples_100_times_and_beats_the_binarys_default(bench, sphere):
    """ACVD's README ratio ``-s 100``: Q_min about 0.69 here, 0.48 with the binary's ``-s 10``."""
    need("acvd")
    v, f = sphere
    out = load("acvd").remesh(v, f, target_vertices=TARGET)
    assert q_min(out.vertices, out.faces) >= plain_q_min(bench, "acvd", "plain", v, f,
                                                         TARGET) + 0.1


def test_acvd_passes_its_subsample_ratio(monkeypatch, sphere):
    need("acvd")
    from remeshbench.methods import acvd

    seen = []

    def fake(vertices, faces, args):
        seen.append(list(args))
        raise RuntimeError("stop")

    monkeypatch.setattr(acvd, "run_acvd", fake)
    for name in ("acvd", "acvd-adaptive"):
        with pytest.raises(RuntimeError):
            load(name).remesh(*sphere, target_vertices=TARGET)
    assert seen[0] == [str(TARGET), "0", "-s", "100"]
    assert seen[1] == [str(TARGET), "0.5", "-s", "100"]


def test_meshlab_without_creases_beats_the_plain_call_on_a_noisy_surface(bench):
    """A scan's noise exceeds MeshLab's default crease angle (30 deg): the plain call pins
    slivers along the spurious creases (Q_min about 0.06 here), the adapter's 180 does not."""
    need("meshlab-isotropic")
    v, f = procedural.sphere(3000)
    v = v * (1 + 0.004 * np.random.default_rng(0).standard_normal((len(v), 1)))
    out = load("meshlab-isotropic").remesh(v, f, target_vertices=1000)
    assert q_min(out.vertices, out.faces) >= plain_q_min(
        bench, "meshlab-isotropic", "plain", v, f, 1000) + 0.2


def test_instant_meshes_botsch_and_qem_pass_their_documented_defaults(monkeypatch, sphere):
    calls = {}

    def spy(key, real):
        def wrapped(*args, **kwargs):
            calls[key] = (args, kwargs)
            return real(*args, **kwargs)

        return wrapped

    v, f = sphere
    if is_available("instant-meshes")[0]:
        import pynanoinstantmeshes

        monkeypatch.setattr(pynanoinstantmeshes, "remesh",
                            spy("instant", pynanoinstantmeshes.remesh))
        load("instant-meshes", vertex_count=TARGET).remesh(v, f)
        args, kwargs = calls["instant"]
        assert args[2] == TARGET and kwargs["rosy"] == 6 and kwargs["posy"] == 3
        assert kwargs["smooth_iter"] == 0 and kwargs["deterministic"] is True
        assert kwargs["creaseAngle"] == 0
    if is_available("botsch")[0]:
        import gpytoolbox

        monkeypatch.setattr(gpytoolbox, "remesh_botsch", spy("botsch", gpytoolbox.remesh_botsch))
        load("botsch", h=0.2).remesh(v, f)
        args, _ = calls["botsch"]
        assert args[2] == 10 and args[3] == 0.2 and args[4] is True  # i, h, project
    if is_available("qem-fast")[0]:
        import fast_simplification

        monkeypatch.setattr(fast_simplification, "simplify",
                            spy("fast", fast_simplification.simplify))
        load("qem-fast").remesh(v, f, target_vertices=TARGET)
        assert calls["fast"][1]["agg"] == 7


# --- the versions docs/competitors.md names are the ones pyproject.toml pins -----------------

def competitor_pins() -> dict:
    import tomllib

    extra = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]["competitors"]
    return dict(re.fullmatch(r"([\w.-]+)==(\S+)", pin).groups() for pin in extra)


def test_docs_name_the_pinned_competitor_versions():
    """Every "<distribution> <version>" of the adapters table is the pinned version (a prefix
    of it: "cgal 6.0.1" for 6.0.1.post...), and so is every "dist==version" of the text (the
    pyacvd explanation: "the pin stays pyacvd==0.4.0")."""
    pins = competitor_pins()
    text = (ROOT / "docs" / "competitors.md").read_text()
    table = "\n".join(line for line in text.splitlines()
                      if re.match(r"\| `[\w-]+` \| \w+\.py", line))
    named = re.findall(r"\b(" + "|".join(map(re.escape, pins)) + r") (\d[\w.]*)", table)
    assert {d for d, _ in named} >= {"pymeshlab", "pyacvd", "pyvista", "pymmg", "gpytoolbox"}
    for dist, version in named:
        assert pins[dist].startswith(version.rstrip(".")), (dist, version, pins[dist])
    for dist, version in re.findall(r"`([\w-]+)==(\S+?)`", text):
        assert pins.get(dist) == version, (dist, version, pins.get(dist))


# --- docs/competitors.md holds the measured plain-call-vs-adapter table for every adapter -----

SUMMARY_HEADER = "| method | mesh | plain Q_min | plain Hd | plain V | plain s | adapter Q_min |"
SUMMARY_MESHES = ("hand", "torus-knot-50k")


def summary_rows() -> dict:
    """``(method, mesh) -> {column: cell}`` of the summary table bench_competitor_uses.py prints,
    as pasted into docs/competitors.md (the first table whose header is SUMMARY_HEADER...)."""
    lines = (ROOT / "docs" / "competitors.md").read_text().splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith(SUMMARY_HEADER)), None)
    assert start is not None, "docs/competitors.md: no plain-call-vs-adapter summary table"
    columns = [c.strip() for c in lines[start].strip("|").split("|")]
    rows = {}
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        cells = dict(zip(columns, (c.strip() for c in line.strip("|").split("|"))))
        rows[cells["method"], cells["mesh"]] = cells
    return rows


def number(cell: str) -> float:
    """The leading number of a cell ("0.412 (0.40-0.45)" -> 0.412, "10,000" -> 10000)."""
    m = re.match(r"[\d,]+(\.\d+)?", cell)
    assert m, f"not a measured number: {cell!r}"
    return float(m.group().replace(",", ""))


def test_docs_table_the_plain_call_and_the_adapter_of_every_competitor(bench):
    """Every competitor adapter the benchmark knows (all of the registry's but the one that
    never runs) has, on hand.obj and the knot, the plain call's and the adapter's Q_min, Hd,
    vertices and seconds in docs/competitors.md, and the adapter is not worse than the plain
    call by Q_min (the benchmark's tolerance) on either mesh. Reads the doc only: no run."""
    adapters = {info.name for info in COMPETITORS if info.family != "unavailable"}
    assert {u.method for make in bench.USES for u in make()} == adapters
    rows = summary_rows()
    for name in sorted(adapters):
        for mesh in SUMMARY_MESHES:
            assert (name, mesh) in rows, f"docs/competitors.md: no summary row {name} / {mesh}"
            row = rows[name, mesh]
            for side in ("plain", "adapter"):
                for column in ("Q_min", "Hd", "V", "s"):
                    number(row[f"{side} {column}"])
            assert (number(row["adapter Q_min"])
                    >= number(row["plain Q_min"]) - bench.Q_MIN_TOL), (name, mesh, row)
            assert row["adapter not worse"] == "yes", (name, mesh, row)
