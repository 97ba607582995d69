"""CAD-like inputs (fan caps from a centre to a very dense rim, sliver strips): the remesher must
not balloon in its first iteration (docs/remesher.md, "Dense fans"). The bound is on operation
counts, not time: before the initial collapse and the no-worse collapse rule, iteration 1 of
cad_cylinder(3000) -> 1500 made 234k splits (78 x the input vertices), cad_box(3000) 84k."""

from __future__ import annotations

import numpy as np
import pytest

from remeshbench import _core
from remeshbench.datasets import procedural
from remeshbench.methods.csf import remesh
from remeshbench.methods.size_search import in_window

from _mesh_checks import assert_valid_like, summary
from _meshes_for_core import flipped_faces

SPLIT_BOUND = 5  # iteration-1 splits per input vertex


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("name,n", [("cad_cylinder", 3000), ("cad_box", 3000)])
def test_dense_fans_reach_the_target_without_ballooning(name, n, variant):
    v, f = getattr(procedural, name)(n)
    target = n // 2
    vo, fo, info = remesh(v, f, variant=variant, sizing="uniform", target_vertices=target)
    # the protocol's acceptance (docs/protocol.md): an aimed in-loop run inside the window is kept
    assert in_window(len(vo), target) and info["target_reached"], (len(vo), target)
    assert_valid_like(vo, fo, summary(v, f))
    for attempt_its in [info["iterations"]]:
        assert attempt_its[0]["splits"] < SPLIT_BOUND * len(v), attempt_its[0]
    if variant == "paper":  # authors-code never projects: only its validity is checked (docs)
        assert flipped_faces(v, f, vo, fo) == 0


def _core_run(v, f, variant, target, **kw):
    """One remesher run at the area-estimate scale for `target` vertices (no scale search)."""
    sub = _core.subremesh(v, f.astype(np.int32), variant=variant)
    sv, sf = sub["vertices"], sub["faces"]
    lengths = _core.uniform_sizing(sv, sf)
    tri = sv[sf]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    h = np.sqrt(2 * area / (np.sqrt(3) * target))
    return sv, sf, _core.Remesher(sv, sf, lengths, variant=variant, **kw).run(h / lengths[0])


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_dense_gear_first_iteration_is_bounded_and_valid(variant):
    # 500 teeth narrower than the target length: the vertex count is not a smooth function of
    # the scale there (docs: known limits), so this checks one run, not the target search.
    v, f = procedural.cad_gear(4000)
    sv, sf, out = _core_run(v, f, variant, 2000)
    assert out["iterations"][0]["splits"] < SPLIT_BOUND * len(v), out["iterations"][0]
    assert_valid_like(out["vertices"], out["faces"], summary(sv, sf))
    assert 1000 < len(out["vertices"]) < 2 * len(v)  # coarser than the input, not ballooned


@pytest.mark.parametrize("n,target,sizing", [(4000, 2000, None), (3000, 750, None),
                                             (4000, 1000, "uniform")])
def test_gear_faces_face_the_input_at_its_creases(n, target, sizing):
    """faces_input's crease branch (hints more than 60 degrees apart) takes the side of the test
    from the tree's normal cones where every face near enough is on one side, from the closest
    input face elsewhere (docs/remesher.md, "The crease test's side without its closest point").
    On cad_gear every tooth is a crease narrower than the target length. With the crease test
    answering "faces the input" unasked, 2 of csf's output faces of the first case point against
    the input (tried, 2026-12-24); with the tree's decided "no" taken as yes, 4 of each of the
    other two (tried, 2026-12-25). Not listed: cad_gear(6000) -> 1500, where 1 face ends turned
    with this test exact (the same before the cones): it spans a tooth tip narrower than its
    edges, its corners on both side walls (docs/remesher.md, known limits: no feature detection)."""
    v, f = procedural.cad_gear(n)
    vo, fo, _ = remesh(v, f, target_vertices=target, threads=1, sizing=sizing)
    assert_valid_like(vo, fo, summary(v, f))
    assert flipped_faces(v, f, vo, fo) == 0


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_literal_loop_still_available_and_valid(variant):
    """initial_collapse_ratio=0 and collapse_no_worse=0 give the literal loop (slow on fans):
    it still balloons on a small cylinder, which is what the defaults avoid."""
    v, f = procedural.cad_cylinder(600)
    # the binding exposes both knobs: a TypeError here is a failure, not a reason to skip
    sv, sf, lit = _core_run(v, f, variant, 300, initial_collapse_ratio=0.0, collapse_no_worse=0)
    sv, sf, new = _core_run(v, f, variant, 300)
    assert new["iterations"][0]["splits"] * 3 < lit["iterations"][0]["splits"]
    for out in (lit, new):
        assert_valid_like(out["vertices"], out["faces"], summary(sv, sf))


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("name,n,target", [("cad_gear", 3000, 1500), ("cad_box", 2000, 1000),
                                           ("cad_cylinder", 3000, 600)])
def test_kept_fan_sums_give_the_same_output(name, n, target, variant):
    """Inside a collapse pass the needle test keeps the face sums of vertices with many faces (a
    fan's centre) between the tests that read them, and a collapse drops the sums it changes
    (RemeshRun::ring_sums, `cache_ring_sums`, speed only). With 2 every kept sum is recomputed
    where it is read and must be equal (else the run raises): it fails when a collapse leaves
    the sums of its ring in place. The output is bit-identical without the kept sums (0)."""
    v, f = getattr(procedural, name)(n)
    outs = [_core_run(v, f, variant, target, cache_ring_sums=keep)[2] for keep in (2, 0)]
    for key in ("vertices", "faces"):
        assert np.asarray(outs[0][key]).tobytes() == np.asarray(outs[1][key]).tobytes(), key


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("name,n", [("cad_box", 1500), ("cad_gear", 3000), ("open_patch", 3000)])
@pytest.mark.parametrize("sizing", ["uniform", "dunyach", "csf"])
def test_guard_skips_only_still_faces_input_test(name, n, sizing, variant):
    """The move guard does not run the input-facing test on a face none of whose corners moves
    (bit for bit: a crease vertex the relaxation holds, a vertex the projection leaves in place):
    the test would see the same bits before and after. Running it on every face
    (`guard_skip_still=False`) must give the same outputs: it fails when a face with one or two
    still corners is taken for a still one (graded sizings at creases are where it shows)."""
    v, f = getattr(procedural, name)(n)
    sub = _core.subremesh(v, f.astype(np.int32), variant=variant)
    sv, sf = sub["vertices"], sub["faces"]
    lengths = {"uniform": lambda: _core.uniform_sizing(sv, sf),
               "dunyach": lambda: _core.dunyach_sizing(sv, sf),
               "csf": lambda: _core.csf_field(sv, sf, variant=variant)["target_length"]}[sizing]()
    outs = [_core.Remesher(sv, sf, lengths, variant=variant, guard_skip_still=skip).run(0.8, len(v) // 2, 2)
            for skip in (True, False)]
    for key in ("vertices", "faces"):
        assert np.asarray(outs[0][key]).tobytes() == np.asarray(outs[1][key]).tobytes(), key


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
@pytest.mark.parametrize("name,n,target", [("cad_gear", 3000, 1500), ("cad_cylinder", 3000, 600),
                                           ("open_patch", 3000, 1000), ("torus_knot", 4000, 1500)])
def test_collapse_passes_skip_only_edges_that_would_fail_again(name, n, target, variant):
    """A collapse pass after the first skips an edge when no collapse since it failed had either
    end in its kept vertex's one-ring (collapse_pass_loop: a rim collapse changes the fan
    centre's valence, which can only make others fail). Testing every candidate in every pass
    (`collapse_skip_unchanged=False`) must give the same bits: it fails when a collapse stamps
    only its kept vertex (tried, 2026-12-25)."""
    v, f = getattr(procedural, name)(n)
    outs = [_core_run(v, f, variant, target, collapse_skip_unchanged=skip)[2] for skip in (True, False)]
    for key in ("vertices", "faces"):
        assert np.asarray(outs[0][key]).tobytes() == np.asarray(outs[1][key]).tobytes(), key
    assert [it["collapses"] for it in outs[0]["iterations"]] == [it["collapses"] for it in outs[1]["iterations"]]
