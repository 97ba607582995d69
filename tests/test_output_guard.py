"""The output-size guard of our engine (methods/output_guard.py): the vertex count a run settles on
is estimated from the sizing before the run, for every sizing, and a run past the cap is refused
with an OutputSizeError stating the estimate and the cap; the engine holds the same cap during
the run, which stops the fuzz campaign's 62-vertex CAD box (150k vertices in minutes before)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError, OutputSizeError
from remeshbench.methods import csf
from remeshbench.methods.output_guard import DEFAULT_FLOOR, DEFAULT_GROWTH, default_cap

BLOWUP = Path(__file__).resolve().parent / "corpus" / "hang-6b137df9680f.npz"

REPLAY = r'''
import json, sys, time, numpy as np
from remeshbench.errors import OutputSizeError
from remeshbench.methods.csf import remesh
data = np.load(sys.argv[1], allow_pickle=False)
t = time.perf_counter()
try:
    remesh(data["vertices"], data["faces"], **json.loads(str(data["params"])))
except OutputSizeError as exc:
    print(json.dumps({"estimate": exc.estimate, "cap": exc.cap, "message": str(exc),
                      "seconds": time.perf_counter() - t}))
'''


def test_the_fuzz_blowup_stops_at_the_cap_with_the_estimate(tmp_path):
    """Replayed in a child, with a timeout far under the minutes the run used to take: the sizing
    settles on ~22k vertices, but the first split stage overshoots; the engine stops it at the
    default cap and the error says both numbers (the estimate uses the engine's equilibrium
    density, csf._EQUILIBRIUM_DENSITY: ~46k vertices for this authors-code run since the density
    was re-measured for issue 19, ~22k before)."""
    from remeshbench.bench.isolation import child_environment

    # run outside the checkout: `python -c` puts its working directory first on sys.path, where
    # a clean clone's source tree (no compiled core) would shadow the installed package
    res = subprocess.run([sys.executable, "-c", REPLAY, str(BLOWUP)], capture_output=True,
                         text=True, timeout=30, env=child_environment(), cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout)
    assert out["cap"] == DEFAULT_FLOOR and 30_000 < out["estimate"] < 60_000, out
    assert f"past the cap of {DEFAULT_FLOOR}" in out["message"]
    assert f"settle on {out['estimate']:,} vertices" in out["message"]
    assert "max_vertices" in out["message"]


def test_the_engine_holds_the_cap_itself():
    v, f = procedural.sphere(300)
    core = csf._core()
    lengths = np.full(len(v), 0.02)
    with pytest.raises(OutputSizeError, match="reached 1001 vertices .* past the cap of 1000"):
        core.Remesher(v.astype(float), f.astype(np.int32), lengths, max_vertices=1000).run(1.0)
    out = core.Remesher(v.astype(float), f.astype(np.int32), lengths, max_vertices=0).run(1.0)
    assert len(out["vertices"]) > 1000  # 0: no cap
    with pytest.raises(InvalidInputError, match="max_vertices must be >= 0"):
        core.Remesher(v.astype(float), f.astype(np.int32), lengths, max_vertices=-1)


@pytest.fixture(scope="module")
def sphere():
    return procedural.sphere(600)


@pytest.mark.parametrize("sizing", ["csf", "uniform", "dunyach", "array"])
def test_every_sizing_is_estimated_and_guarded(sphere, sizing):
    v, f = sphere
    kw = {"sizing": np.full(len(v), 0.05) if sizing == "array" else sizing, "subremesh": False}
    with pytest.raises(OutputSizeError) as err:
        csf.remesh(v, f, scale=0.2, max_vertices=2000, **kw)
    assert err.value.cap == 2000 and err.value.estimate > 2000
    assert (f"estimated output of {err.value.estimate:,} vertices at scale 0.2 exceeds the cap "
            "of 2,000 (max_vertices)") in str(err.value)
    for scale in (1.0, 0.6):
        out_v, _, info = csf.remesh(v, f, scale=scale, **kw)
        est = info["output_estimate"]
        assert est["cap"] == default_cap(len(v)) and est["scale"] == scale
        # measured on this sphere, paper variant, 5 iterations: output / estimate 0.97-0.99 for
        # every sizing at scales 1 and 0.6, since the equilibrium density was re-measured after
        # five iterations (issue 19; 1.35-1.44 with the old density)
        assert 0.8 < len(out_v) / est["settled"] < 1.25, (est, len(out_v))


def test_a_target_past_the_cap_is_refused_at_once(sphere):
    v, f = sphere
    with pytest.raises(OutputSizeError, match="target of 5,000 vertices exceeds the cap of 1,000"):
        csf.remesh(v, f, target_vertices=5000, max_vertices=1000)
    _, _, info = csf.remesh(v, f, target_vertices=300)
    assert info["output_estimate"]["settled"] < info["output_estimate"]["cap"]


def test_the_cap_is_checked(sphere):
    for bad in (0, -5, 2.5, True, "many"):
        with pytest.raises(InvalidInputError, match="max_vertices"):
            csf.remesh(*sphere, scale=1.0, max_vertices=bad)


def test_the_default_cap_grows_with_the_input():
    assert default_cap(62) == DEFAULT_FLOOR
    assert default_cap(100_000) == DEFAULT_GROWTH * 100_000
