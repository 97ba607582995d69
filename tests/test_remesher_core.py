"""The remesher engine (cpp/remesher.cpp) through its binding: valid output on closed, open,
high-genus and CAD-like inputs, determinism across thread counts, the sizing knob, the quality
bar, and typed errors. Validity is checked with independent numpy code (tests/_mesh_checks.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from remeshbench import _core
from remeshbench.errors import InvalidInputError, TopologyError

from _mesh_checks import assert_valid_like, summary
from _meshes_for_core import (PARALLEL_MIN_PER_THREAD, flipped_faces, grid, quality, random_sizing, shape,
                              tetrahedron, tube, two_spheres_and_a_stray_vertex, uniform_sizing)

SHARED = Path(__file__).resolve().parents[1].parent / "shared"

CASES = [("sphere", 2000), ("torus", 2000), ("torus_knot", 3000), ("open_patch", 2000),
         ("genus3", 4000), ("cad_cylinder", 300), ("cad_box", 300), ("cad_gear12", 0)]


def remesh(v, f, sizing, scale=1.0, **kw):
    return _core.Remesher(v, f, sizing, **kw).run(scale)


def varying_sizing(v, f, target):
    """Target length growing 3x from one end of the bounding box to the other."""
    x = (v[:, 0] - v[:, 0].min()) / np.ptp(v[:, 0])
    return uniform_sizing(v, f, target) * (0.5 + x)


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("name,n", CASES)
def test_output_is_valid_and_keeps_topology(name, n, variant):
    v, f = shape(name, n)
    out = remesh(v, f, varying_sizing(v, f, 1200), variant=variant)
    vo, fo = out["vertices"], out["faces"]
    assert vo.dtype == np.float64 and fo.dtype == np.int32 and vo.shape[1] == 3
    assert_valid_like(vo, fo, summary(v, f))
    assert flipped_faces(v, f, vo, fo) == 0
    assert out["target_length"].shape == (len(vo),) and (out["target_length"] > 0).all()
    its = out["iterations"]
    assert len(its) == 5 and its[-1]["vertices"] >= len(vo) - 10
    assert sum(i["splits"] + i["collapses"] for i in its) > 0
    assert set(out["seconds"]) >= {"split", "collapse", "flip", "relax", "project", "total"}


def test_identical_output_for_one_and_two_threads():
    # output of ~10k vertices: the per-vertex loops split over 2 threads too (cpp/parallel.h)
    v, f = shape("torus_knot", 20000)
    s = uniform_sizing(v, f, 14000)  # the equilibrium density gives ~0.7 x the estimate: ~10k
    a = remesh(v, f, s, threads=1)
    b = remesh(v, f, s, threads=2)
    assert len(a["vertices"]) >= 2 * PARALLEL_MIN_PER_THREAD, len(a["vertices"])
    np.testing.assert_array_equal(a["vertices"], b["vertices"])
    np.testing.assert_array_equal(a["faces"], b["faces"])
    np.testing.assert_array_equal(a["target_length"], b["target_length"])


def test_split_stage_reads_the_target_length_at_each_new_midpoint():
    """The split stage alone (no collapse, flip, relaxation or cleanup; one iteration) on a flat
    grid whose sizing falls linearly across it: the passes must go on until every edge passes
    the paper's split test against the target lengths of its ends, read where the ends are. Each
    pass reads its candidates' sizing before splitting (cpp/remesher.cpp, split_long_edges): a
    new vertex given another point's length (an end's instead of its midpoint's) stops the later
    passes early, and edges stay longer than the test allows. On 1 and 2 threads, identically
    (the queries run in parallel)."""
    v, f = grid(40)  # unit edges; thousands of them too long at the start: pass 0 over 2 threads
    x = v[:, 0] / v[:, 0].max()
    s = 0.3 * 10.0 ** x  # 0.3 .. 3 input edges, 6 % per edge: the ends' lengths differ from the midpoint's
    kw = dict(iterations=1, max_collapse_passes=0, max_flip_passes=0, relax_steps=0,
              final_cleanup=False, initial_collapse_ratio=0.0)
    outs = [remesh(v, f, s, threads=t, **kw) for t in (1, 2)]
    np.testing.assert_array_equal(outs[0]["vertices"], outs[1]["vertices"])
    out = outs[0]
    vo, fo, L = out["vertices"], out["faces"], out["target_length"]
    assert out["iterations"][0]["splits"] > len(f)
    # the paper variant's sizing: the input's per-vertex values interpolated on the closest face
    # (here, linearly between grid columns)
    columns = np.unique(v[:, 0])
    np.testing.assert_allclose(L, np.interp(vo[:, 0], columns, 0.3 * 10.0 ** (columns / columns[-1])), rtol=1e-9)
    e = np.unique(np.sort(np.concatenate([fo[:, [0, 1]], fo[:, [1, 2]], fo[:, [2, 0]]]), 1), axis=0)
    length = np.linalg.norm(vo[e[:, 0]] - vo[e[:, 1]], axis=1)
    allowed = 5.0 / 3.0 * np.minimum(L[e[:, 0]], L[e[:, 1]])
    assert (length <= allowed * (1 + 1e-9)).all(), (length / allowed).max()


@pytest.mark.parametrize("target", [990, 1500])
def test_feature_guard_keeps_the_tips_of_thin_features(target):
    """RemeshParams::collapse_max_deviation (paper default 0.25): a collapse may not leave either
    end farther than 0.25 x L from the new faces around the kept vertex. On open_patch (bumps
    about one output edge wide) the farthest input vertex from the output stays within 0.2 L;
    without the guard (0) the passes swallow bump tips and it is 1.5x farther or more."""
    v, f = shape("open_patch", 2000)
    s = uniform_sizing(v, f, target)

    def farthest_input_vertex(**kw):
        out = remesh(v, f, s, **kw)
        assert_valid_like(out["vertices"], out["faces"], summary(v, f))
        return np.sqrt(_core.closest_points(out["vertices"], out["faces"], v)[3]).max()

    guarded, unguarded = farthest_input_vertex(), farthest_input_vertex(collapse_max_deviation=0.0)
    assert guarded < 0.2 * s[0], (guarded, s[0])
    assert unguarded > 1.5 * guarded, (unguarded, guarded)
    # authors-code keeps the released code's collapses: off unless asked for
    params = _core.Remesher(v, f, s, variant="authors-code").params
    assert params["collapse_max_deviation"] == 0.0


def test_spatial_renumbering_changes_the_order_not_the_quality():
    """RemeshParams::spatial_renumbering renumbers the mesh along a Morton curve before every
    iteration but the first (speed: locality). On an input numbered at random, the output's
    neighbours must then have close indices (without it they keep the random input's numbers);
    the passes visit edges in index order, so the output differs, but it is valid and of the same
    size and quality."""
    v, f = shape("torus_knot", 20000)
    perm = np.random.default_rng(0).permutation(len(v))  # vertex k of the shuffled mesh is v[perm[k]]
    inv = np.argsort(perm)
    v, f = v[perm], inv[f].astype(np.int32)[np.random.default_rng(1).permutation(len(f))]
    s = uniform_sizing(v, f, 8000)
    on, off = (remesh(v, f, s, spatial_renumbering=flag) for flag in (True, False))
    assert not np.array_equal(on["faces"], off["faces"])
    ref = summary(v, f)
    for out in (on, off):
        assert_valid_like(out["vertices"], out["faces"], ref)
    assert abs(len(on["vertices"]) / len(off["vertices"]) - 1) < 0.02
    q_on, q_off = quality(on["vertices"], on["faces"]), quality(off["vertices"], off["faces"])
    assert abs(q_on.mean() - q_off.mean()) < 0.003 and q_on.min() > 0.5 * q_off.min()

    def index_gap(out):  # median |i - j| over the edges (i, j), as a share of the vertex count
        fo = out["faces"]
        return np.median(np.abs(fo - np.roll(fo, 1, axis=1))) / len(out["vertices"])

    assert index_gap(on) < 0.01 < 0.1 < index_gap(off), (index_gap(on), index_gap(off))


def test_smaller_scale_gives_more_vertices():
    v, f = shape("sphere", 3000)
    r = _core.Remesher(v, f, uniform_sizing(v, f, 1000))
    counts = [len(r.run(s)["vertices"]) for s in (2.0, 1.0, 0.5)]
    assert counts[0] < counts[1] < counts[2]
    assert 2.5 < counts[2] / counts[1] < 5.5  # ~4x for half the edge length


def test_edges_follow_the_sizing():
    v, f = shape("torus", 4000)
    s = varying_sizing(v, f, 2000)
    out = remesh(v, f, s)
    vo, fo = out["vertices"], out["faces"]
    e = np.unique(np.sort(fo[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), 1), axis=0)
    length = np.linalg.norm(vo[e[:, 0]] - vo[e[:, 1]], axis=1)
    target = 0.5 * (out["target_length"][e[:, 0]] + out["target_length"][e[:, 1]])
    ratio = length / target
    assert 0.75 < np.median(ratio) < 1.35
    x = vo[e].mean(1)[:, 0]
    assert length[x > np.quantile(x, 0.8)].mean() > 1.8 * length[x < np.quantile(x, 0.2)].mean()


def test_quality_bar_on_a_torus_knot():
    v, f = shape("torus_knot", 20000)
    out = remesh(v, f, uniform_sizing(v, f, 5000))
    q = quality(out["vertices"], out["faces"])
    assert q.mean() >= 0.87 and q.min() >= 0.5, (q.mean(), q.min())


def test_quality_bar_on_hand():
    path = SHARED / "data" / "hand.obj"
    if not path.exists():
        pytest.skip("shared hand.obj not available")
    import trimesh

    m = trimesh.load(path, process=False)
    v, f = np.asarray(m.vertices, float), np.asarray(m.faces, np.int32)
    out = remesh(v, f, uniform_sizing(v, f, 10000), scale=0.82)
    q = quality(out["vertices"], out["faces"])
    assert 8000 < len(out["vertices"]) < 13000
    assert q.mean() >= 0.87 and q.min() >= 0.5, (q.mean(), q.min())
    assert_valid_like(out["vertices"], out["faces"], summary(v, f))


def test_authors_code_keeps_every_input_boundary_vertex():
    v, f = shape("open_patch", 2000)
    out = remesh(v, f, uniform_sizing(v, f, 800), variant="authors-code")
    e, c = np.unique(np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), 1), axis=0, return_counts=True)
    bnd = v[np.unique(e[c == 1])]
    have = {tuple(p) for p in out["vertices"]}
    assert all(tuple(p) in have for p in bnd)


def test_paper_variant_moves_vertices_onto_the_input_surface():
    v, f = shape("sphere", 3000)
    out = remesh(v, f, uniform_sizing(v, f, 1000), final_cleanup=False)
    _, _, _, d2 = _core.closest_points(v, f, out["vertices"])
    assert np.sqrt(d2.max()) < 1e-9


def obtuse_share(v, f):
    t = v[f]
    d = [np.einsum("ij,ij->i", t[:, (k + 1) % 3] - t[:, k], t[:, (k + 2) % 3] - t[:, k]) for k in range(3)]
    return float(np.mean((d[0] < 0) | (d[1] < 0) | (d[2] < 0)))


def test_obtuse_flip_rule_refuses_flips():
    # The paper's rule refuses a flip that creates an angle wider than flip_max_angle (default
    # 120 degrees) and wider than the pair had. Measured on sphere(5000), CSF sizing, scale 1:
    # 2997 flips with the rule, 3811 without (ratio 0.79); with the literal 90 degrees, 1322
    # (0.35), and the output then has 12x the share of obtuse faces (0.0106 against 0.0009 at
    # 120): refusing the valence flips of a near-regular mesh, whose 100-110 degree angles the
    # relocation straightens, leaves more obtuse triangles, not fewer (docs/remesher.md, "Flip").
    v, f = shape("sphere", 5000)
    lengths = np.asarray(_core.csf_field(v, f)["target_length"])
    runs = {key: remesh(v, f, lengths, **kw) for key, kw in (
        ("on", {"reject_obtuse_flips": True}), ("off", {"reject_obtuse_flips": False}),
        ("90", {"reject_obtuse_flips": True, "flip_max_angle": 90.0}))}
    flips = {key: sum(it["flips"] for it in r["iterations"]) for key, r in runs.items()}
    assert flips["on"] < 0.9 * flips["off"], flips
    assert flips["90"] < 0.6 * flips["off"], flips
    share = {key: obtuse_share(r["vertices"], r["faces"]) for key, r in runs.items()}
    assert share["90"] > 5 * share["on"], share


def test_parameters_resolve_per_variant():
    v, f = grid(6)
    s = np.ones(len(v))
    p = _core.Remesher(v, f, s).params
    assert p["split_ratio"] == pytest.approx(5 / 3) and p["collapse_ratio"] == pytest.approx(0.8)
    assert p["project"] and p["reject_obtuse_flips"] and p["relax_lambda"] == 1.0
    assert p["relax_weighting"] == 4 and p["relax_steps"] == 3 and p["flip_max_angle"] == 120.0
    q = _core.Remesher(v, f, s, variant="authors-code").params
    assert q["split_ratio"] == pytest.approx(4 / 3) and not q["project"] and q["relax_lambda"] == 0.6
    assert q["relax_weighting"] == 1 and q["relax_steps"] == 1
    assert p["relax_turn_start"] == 45.0 and p["relax_turn_stop"] == 90.0 and p["relax_project_each"]
    assert q["relax_turn_start"] == 180.0 and q["relax_turn_stop"] == 180.0 and not q["relax_project_each"]
    assert p["collapse_max_deviation"] == 0.25 and q["collapse_max_deviation"] == 0.0


def test_parameters_are_the_bound_struct_fields():
    """Remesher(**kwargs) sets RemeshParams fields by name (cpp/bind_remesher.cpp): one list of
    names and defaults, so .params has exactly those fields and an unknown keyword is refused."""
    v, f = grid(4)
    s = np.ones(len(v))
    fields = _core.RemeshParams()
    assert fields.split_ratio is None and fields.project is None and fields.iterations == 5
    assert set(_core.Remesher(v, f, s).params) == {
        name for name in dir(_core.RemeshParams) if isinstance(getattr(_core.RemeshParams, name), property)}
    assert _core.Remesher(v, f, s, project=False, relax_steps=2).params["relax_steps"] == 2
    with pytest.raises(TypeError, match="'no_such_knob'"):
        _core.Remesher(v, f, s, no_such_knob=1)
    with pytest.raises(TypeError, match="'iterations'"):
        _core.Remesher(v, f, s, iterations=2.5)


def test_bad_parameters_raise_invalid_input():
    v, f = grid(4)
    s = np.ones(len(v))
    with pytest.raises(InvalidInputError, match="variant"):
        _core.Remesher(v, f, s, variant="nope")
    with pytest.raises(InvalidInputError, match="sizing has 3 values for 16 vertices"):
        _core.Remesher(v, f, np.ones(3))
    with pytest.raises(InvalidInputError, match="sizing at vertex 2"):
        _core.Remesher(v, f, np.where(np.arange(16) == 2, 0.0, 1.0))
    with pytest.raises(InvalidInputError, match="collapse_ratio"):
        _core.Remesher(v, f, s, split_ratio=1.0, collapse_ratio=1.2)
    with pytest.raises(InvalidInputError, match="iterations"):
        _core.Remesher(v, f, s, iterations=-1)
    for deviation in (-0.1, float("inf"), float("nan")):
        with pytest.raises(InvalidInputError, match="collapse_max_deviation"):
            _core.Remesher(v, f, s, collapse_max_deviation=deviation)
    with pytest.raises(InvalidInputError, match="scale"):
        _core.Remesher(v, f, s).run(0.0)
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InvalidInputError, match="vertex 3"):
        _core.Remesher(bad, f, s)


def test_bad_turn_angles_raise_invalid_input():
    v, f = grid(4)
    s = np.ones(len(v))
    with pytest.raises(InvalidInputError, match="relax_turn"):
        _core.Remesher(v, f, s, relax_turn_start=90.0, relax_turn_stop=45.0)
    with pytest.raises(InvalidInputError, match="relax_turn"):
        _core.Remesher(v, f, s, relax_turn_stop=200.0)


def test_bad_project_turn_raises_invalid_input():
    v, f = grid(4)
    s = np.ones(len(v))
    assert _core.Remesher(v, f, s).params["relax_project_turn"] == 45.0
    for bad in (-1.0, 181.0, float("nan")):
        with pytest.raises(InvalidInputError, match="relax_project_turn"):
            _core.Remesher(v, f, s, relax_project_turn=bad)


def test_bad_cache_ring_sums_raises_invalid_input():
    v, f = grid(4)
    s = np.ones(len(v))
    assert _core.Remesher(v, f, s).params["cache_ring_sums"] == 1
    for bad in (-1, 3):
        with pytest.raises(InvalidInputError, match="cache_ring_sums must be 0, 1 or 2"):
            _core.Remesher(v, f, s, cache_ring_sums=bad)


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_remesher_built_without_sizing_then_given_one_runs_the_same(variant):
    """Remesher(v, f, None) builds the structures only (methods/csf.py computes the sizing
    meanwhile); run() needs set_sizing() first, which checks the sizing and may replace one."""
    v, f = shape("torus_knot", 3000)
    s = varying_sizing(v, f, 1000)
    direct = _core.Remesher(v, f, s, variant=variant).run(1.0, 800, 2)
    r = _core.Remesher(v, f, None, variant=variant)
    with pytest.raises(InvalidInputError, match="set_sizing"):
        r.run(1.0)
    with pytest.raises(InvalidInputError, match="sizing has 3 values"):
        r.set_sizing(np.ones(3))
    bad = s.copy()
    bad[5] = 0.0
    with pytest.raises(InvalidInputError, match="sizing at vertex 5"):
        r.set_sizing(bad)
    r.set_sizing(2 * s)
    r.set_sizing(s)
    later = r.run(1.0, 800, 2)
    for key in ("vertices", "faces", "target_length"):
        assert np.array_equal(direct[key], later[key])


@pytest.mark.parametrize("name,n", [("open_patch", 2000), ("cad_box", 300)])
def test_later_runs_of_one_remesher_equal_fresh_ones(name, n):
    """The first run takes the engine's input mesh itself (no copy) and a later one rebuilds it
    from the input: every run of one Remesher, in any order and from two threads at once, gives
    what a fresh Remesher gives at that scale."""
    import threading

    v, f = shape(name, n)
    s = varying_sizing(v, f, max(len(v) // 2, 100))
    fresh = {scale: _core.Remesher(v, f, s).run(scale, 0, 0) for scale in (0.7, 1.0)}
    r = _core.Remesher(v, f, s)
    runs = [(1.0, r.run(1.0)), (0.7, r.run(0.7)), (1.0, r.run(1.0))]
    out = {}
    threads = [threading.Thread(target=lambda k=k: out.__setitem__(k, r.run(k))) for k in (0.7, 1.0)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    runs += sorted(out.items())
    for scale, got in runs:
        for key in ("vertices", "faces", "target_length"):
            assert np.array_equal(got[key], fresh[scale][key]), (scale, key)


def test_bad_cleanup_round_share_raises_invalid_input():
    v, f = grid(4)
    s = np.ones(len(v))
    assert _core.Remesher(v, f, s).params["cleanup_round_share"] == 1e-3
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(InvalidInputError, match="cleanup_round_share"):
            _core.Remesher(v, f, s, cleanup_round_share=bad)


def test_cleanup_rounds_after_the_first_relax_only_past_the_share():
    """cleanup_round_share (cpp/remesher.h): a cleanup round after the first relaxes and projects
    the whole mesh only when its flips + collapses changed at least that share of the faces. On
    a CAD box at Dunyach sizing the second round changes a few per cent of the faces: share 0
    (any change) runs its relaxation, share 1 never does, and the outputs differ; the default
    (1e-3) runs it here. Both stay valid."""
    from remeshbench.datasets import procedural

    v, f = procedural.cad_box(1000)
    sub = _core.subremesh(np.ascontiguousarray(v, float), np.ascontiguousarray(f, np.int32))
    v, f = sub["vertices"], sub["faces"]
    s = np.asarray(_core.dunyach_sizing(v, f))
    out = {share: _core.Remesher(v, f, s, cleanup_round_share=share).run(1.0) for share in (0.0, 1.0)}
    default = _core.Remesher(v, f, s).run(1.0)
    assert not np.array_equal(out[0.0]["vertices"], out[1.0]["vertices"])
    assert out[1.0]["cleanup_flips"] < out[0.0]["cleanup_flips"]
    assert np.array_equal(default["vertices"], out[0.0]["vertices"])
    for r in out.values():
        assert_valid_like(r["vertices"], r["faces"], summary(v, f))


def test_projection_between_relaxation_steps_takes_the_turned_vertices():
    """relax_project_turn (cpp/remesher.h): between the relaxation steps only the vertices whose
    1-ring turns by more than it, and those within two edges, are projected. Everything selected
    (a tiny angle) must give the bits of projecting every vertex (0, the path without the
    selection, the restricted guard and the local normals); nothing selected (180) must give what
    no projection in between gives on a smooth surface whose rings all turn by less than 45
    degrees, which the default (45) then matches too; and the projection in between must matter
    (0 and 180 differ), or the first two checks prove nothing."""
    v, f = shape("sphere", 2000)
    s = uniform_sizing(v, f, 1000)

    def run(**kw):
        out = _core.Remesher(v, f, s, threads=2, **kw).run(1.0)
        return np.asarray(out["vertices"]), np.asarray(out["faces"])

    every, tiny = run(relax_project_turn=0.0), run(relax_project_turn=1e-6)
    assert np.array_equal(every[1], tiny[1]) and np.array_equal(every[0], tiny[0])
    none, default = run(relax_project_turn=180.0), run()
    assert np.array_equal(none[1], default[1]) and np.array_equal(none[0], default[0])
    between_off = run(relax_project_each=False)
    assert np.array_equal(none[0], between_off[0])
    assert not (len(every[0]) == len(none[0]) and np.array_equal(every[0], none[0]))


def test_thin_tips_of_man_stay_covered():
    """Issue 19 item 3: uniform-sizing remeshing of cgal/man (thin fingers) at 5 iterations keeps
    its sampled Hausdorff distance (/ bbox diagonal) within the issue's 0.0069 (0.0066 before the
    uniform-centroid relaxation + 5 %), and since the collapses' feature guard within 0.0058 (the
    highest of its renumberings in docs/benchmarks.md; measured 0.00525). Its maximum sits at a
    finger or toe tip, input -> remeshed: without the turn-limited relaxation step
    (docs/remesher.md, "Tangential relaxation") the relocation slides tip vertices off and the
    distance is 0.0063 with the guard, 0.0069 without it (measured 2026-12-25; 0.0095 on
    2026-12-24, before the per-step projection changed)."""
    from remeshbench.datasets import suites
    from remeshbench.methods.csf import remesh as csf_remesh
    from remeshbench.metrics import evaluate

    entry = suites.get("cgal/man")
    if entry.unavailable:
        pytest.skip(f"cgal/man unavailable: {entry.unavailable}")
    m = entry.load()
    out_v, out_f, _ = csf_remesh(m.vertices, m.faces, target_vertices=min(10000, len(m.vertices) // 2),
                                 sizing="uniform", iterations=5)
    r = evaluate((m.vertices, m.faces), (out_v, out_f))
    assert r["Hd"] <= 0.0058, r["Hd"]
    assert r["Q_avg"] >= 0.917, r["Q_avg"]  # botsch at the same edge length: 0.917


def test_non_manifold_input_raises_topology_error():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], np.int32)
    with pytest.raises(TopologyError, match=r"non-manifold edge \(0, 1\)"):
        _core.Remesher(v, f, np.ones(5))


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("make", [tube, two_spheres_and_a_stray_vertex])
def test_boundary_loops_components_and_stray_vertices(make, variant):
    v, f = make()
    ref = summary(v, f)
    out = remesh(v, f, uniform_sizing(v, f, 600), variant=variant)
    vo, fo = out["vertices"], out["faces"]
    s = summary(vo, fo)
    assert s["unreferenced"] == 0 and len(out["target_length"]) == len(vo)
    assert s["edge_manifold"] and s["vertex_manifold"] and s["duplicate_faces"] == 0
    assert (s["boundary_loops"], s["components"], s["euler"]) == (ref["boundary_loops"], ref["components"], ref["euler"])
    assert flipped_faces(v, f, vo, fo) == 0


@pytest.mark.parametrize("length", [0.04, 0.3, 10.0])
def test_sharp_corners_of_a_tetrahedron(length):
    """Creases with a 125 degree normal turn: no face may end up facing away from the input."""
    v, f = tetrahedron()
    out = remesh(v, f, np.full(4, length))
    assert_valid_like(out["vertices"], out["faces"], summary(v, f))
    assert flipped_faces(v, f, out["vertices"], out["faces"]) == 0
    if length == 10.0:
        assert len(out["vertices"]) == 4  # nothing to collapse: a tetrahedron is minimal


def _hand_with_authors_sizing():
    path = SHARED / "data" / "hand.obj"
    sizing = SHARED / "data" / "authors-code" / "hand_sizing.txt"
    if not (path.exists() and sizing.exists()):
        pytest.skip("shared hand.obj / authors' sizing dump not available")
    import trimesh

    m = trimesh.load(path, process=False)
    v, f = np.asarray(m.vertices, float), np.asarray(m.faces, np.int32)
    lengths = np.loadtxt(sizing, skiprows=5)  # header: 5 lines, then one length per vertex
    assert len(lengths) == len(v)
    return v, f, lengths


def test_hand_with_a_real_csf_sizing_meets_the_quality_bar():
    """The authors' CSF target lengths on hand.obj (graded, 5 classes): valid, Q_avg >= 0.87 and
    Q_min >= 0.5 at ~10k vertices, despite the scan's folded slivers."""
    v, f, lengths = _hand_with_authors_sizing()
    out = remesh(v, f, lengths, scale=1.25)
    vo, fo = out["vertices"], out["faces"]
    assert 9000 < len(vo) < 11000
    assert_valid_like(vo, fo, summary(v, f))
    q = quality(vo, fo)
    assert q.mean() >= 0.87 and q.min() >= 0.5, (q.mean(), q.min())


def test_authors_code_variant_matches_the_released_code_vertex_count():
    """At scale 1 the released code gives 21,605 vertices on hand.obj (shared docs/csf-method.md)."""
    v, f, lengths = _hand_with_authors_sizing()
    out = remesh(v, f, lengths, variant="authors-code")
    assert abs(len(out["vertices"]) - 21605) < 0.02 * 21605  # measured 21,874 (+1.2 %)
    assert_valid_like(out["vertices"], out["faces"], summary(v, f))


SMALL = {name: shape(name, n) for name, n in
         [("sphere", 600), ("torus", 600), ("open_patch", 600), ("cad_box", 100), ("genus3", 1500)]}


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(SMALL)), variant=st.sampled_from(["paper", "authors-code"]),
       seed=st.integers(0, 2**31 - 1), spread=st.floats(0.0, 1.5), target=st.integers(300, 1500))
def test_random_sizing_fields_keep_the_output_valid(name, variant, seed, spread, target):
    """A random per-vertex sizing (up to 4.5x contrast between neighbours) must give a valid mesh
    with the input's topology. Not tested (known limits, docs/remesher.md): authors-code on raw
    CAD slivers (it needs sub-remeshing first), and target lengths wider than a CAD part's
    features."""
    if variant == "authors-code" and name.startswith("cad_"):
        name = "sphere"
    v, f = SMALL[name]
    s = random_sizing(v, f, target, spread, seed)
    out = remesh(v, f, s, variant=variant)
    assert_valid_like(out["vertices"], out["faces"], summary(v, f))
    if variant == "paper" and target >= 800:  # coarser: the genus-3 plate's bars are thinner than L
        assert flipped_faces(v, f, out["vertices"], out["faces"]) == 0


@pytest.mark.parametrize("seed, spread, target", [(3885415, 1.0625, 933), (1563888925, 1.2469, 1365)])
def test_collapse_at_a_crease_keeps_the_faces_facing_the_input(seed, spread, target):
    """Two random sizings that the property test above drew on cad_box (2026-12-24). A collapse
    near one of the box's edges took the looser test for needles and caps, whose reference is the
    ring's mean normal. At a crease that normal lies between the two sides, so the faces of the
    side with fewer faces counted as folded and turned over (2 and 3 faces, standing across the
    edge). Such a face, when it turns by more than 60 degrees, must keep facing the input if it
    did (docs/remesher.md, "Collapse")."""
    v, f = SMALL["cad_box"]
    s = random_sizing(v, f, target, spread, seed)
    out = remesh(v, f, s, variant="paper")
    assert_valid_like(out["vertices"], out["faces"], summary(v, f))
    assert flipped_faces(v, f, out["vertices"], out["faces"]) == 0


@pytest.mark.xfail(strict=True, reason="known limit (docs/remesher.md, Collapse): a midpoint collapse "
                   "across a crease leaves a vertex inside the box that the guarded projection cannot "
                   "bring back")
def test_a_coarse_random_sizing_on_a_box_keeps_its_vertices_on_the_surface():
    """One of the draws on cad_box that still fail (docs/remesher.md, Collapse: with the default
    feature guard, collapse_max_deviation 0.25, 4 of 601 draws leave a face turned and 14 a vertex
    off the surface; 3 and 9 without it): a target of 1330 and a nearly uniform sizing. A
    collapse across one of the box's edges leaves a vertex 0.03 inside the solid, with a face
    beside it turned; every projection of that vertex would turn a neighbour over, so guard_moves
    keeps it where it is. (The draw pinned here before, target 318 with a 3.8x spread, passes
    since the feature guard.) Strict: it goes red when the limit is fixed, so that the mark is
    removed."""
    v, f = SMALL["cad_box"]
    s = random_sizing(v, f, 1330, 0.030842912685389745, 1573644504)
    out = remesh(v, f, s, variant="paper")
    assert_valid_like(out["vertices"], out["faces"], summary(v, f))
    nearest = _core.closest_points(v, f, np.ascontiguousarray(out["vertices"]))[0]
    assert np.linalg.norm(nearest - out["vertices"], axis=1).max() < 1e-6
    assert flipped_faces(v, f, out["vertices"], out["faces"]) == 0
