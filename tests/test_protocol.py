"""One protocol for every method (docs/protocol.md), through the runner: every record has
``seconds <= search_seconds``, at least one try and the try list, for ours (csf's ``scale``),
a searched competitor and an exact-count one; a csf result at +8 % of N is ``ok``; a spec's
narrower window applies to every method."""

import pytest

from remeshbench.bench import runner
from remeshbench.datasets import procedural
from remeshbench.methods import is_available
from remeshbench.results import load_run

pytestmark = [pytest.mark.usefixtures("child_sees_test_methods"), pytest.mark.slow]

TARGET = 1000
COMPETITORS = ("meshlab-isotropic", "qem-open3d")  # a searched knob, and the count itself


@pytest.fixture(scope="module")
def mesh():
    return procedural.torus_knot(5000, seed=2)


def _run(tmp_path, mesh, methods, **keys):
    plan = runner.plan_for_meshes([("knot", *mesh)], methods, targets=[TARGET], samples=2000,
                                  **keys)
    out = runner.execute(plan, tmp_path / "run", tty=False)
    return {r["method"]: r for r in load_run(out).records.to_dict("records")}


def test_every_record_has_one_meaning_of_time_and_its_tries(tmp_path, mesh):
    missing = [m for m in COMPETITORS if not is_available(m)[0]]
    if missing:
        pytest.skip(f"not installed: {', '.join(missing)}")
    plus8 = {"name": "_size_methods:CSFBiased", "label": "csf-plus8", "params": {"iterations": 1}}
    rows = _run(tmp_path, mesh, ["csf", plus8, *COMPETITORS])
    assert set(rows) == {"csf", "csf-plus8", *COMPETITORS}
    for name, r in rows.items():
        assert r["status"] == "ok", (name, r["error"])
        assert 0 < r["seconds"] <= r["search_seconds"] <= r["wall_seconds"], name
        assert r["tries"] >= 1 and len(r["knob_tries"]) == r["tries"], name
        assert all({"value", "vertices", "seconds"} <= set(t) for t in r["knob_tries"]), name
        assert sum(t["seconds"] for t in r["knob_tries"]) <= r["search_seconds"], name
    csf = rows["csf"]
    search = csf["info"]["size_search"]
    assert csf["knob"] == "scale" and search["final"] in [t["value"] for t in csf["knob_tries"]]
    # csf's seconds: one run at the kept scale plus the setup every try shares (field, sizing)
    kept = [t for t in csf["knob_tries"] if t["value"] == search["final"]][0]
    assert csf["seconds"] == pytest.approx(search["setup_seconds"] + kept["seconds"])
    assert search["setup_seconds"] >= csf["info"]["seconds"]["sizing"]
    assert rows["meshlab-isotropic"]["knob"] == "targetlen"
    qem = rows["qem-open3d"]  # took the count itself: one try, the whole call
    assert qem["knob"] == "" and qem["tries"] == 1 and qem["knob_tries"][0]["value"] == TARGET
    assert qem["seconds"] == qem["search_seconds"]
    plus8 = rows["csf-plus8"]  # inside the paper's window, outside the search's 5 % aim
    assert 1.05 < plus8["vertices"] / TARGET < 1.3 and plus8["tries"] == 1


def test_a_spec_window_narrows_every_method_at_once(tmp_path, mesh):
    plus8 = {"name": "_size_methods:CSFBiased", "label": "csf-plus8", "params": {"iterations": 1}}
    rows = _run(tmp_path, mesh, [plus8, "_size_methods:Monotone"], window=[0.97, 1.03])
    for name, r in rows.items():
        assert r["status"] == "ok", (name, r["error"])
        assert 0.97 <= r["vertices"] / TARGET <= 1.03, name
        assert r["info"]["size_search"]["window"] == [970.0, 1030.0], name
    assert rows["csf-plus8"]["tries"] > 1  # its +8 % first run no longer accepted
