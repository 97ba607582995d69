"""Executors: every failure is a status in the record, and the local pool and Dask agree."""

import os
from pathlib import Path

import numpy as np
import pytest

from _runner_support import make_plan
from remeshbench.bench.executors import DaskExecutor, LocalExecutor, run_task
from remeshbench.results import record_columns
from remeshbench.results.outputs import INPUT_MESH, OUTPUT_MESH
from remeshbench.datasets import procedural

HERE = str(Path(__file__).resolve().parent)
METHODS = ["csf", "_isolation_methods:Raises", "_isolation_methods:Segfault",
           "_isolation_methods:Duplicates"]


pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


@pytest.fixture(scope="module")
def meshes():
    return [("sphere", procedural.sphere(600)), ("knot", procedural.torus_knot(900))]


def _run(executor, plan):
    records = []
    try:
        executor.run(plan.tasks, records.append)
    finally:
        executor.close()
    return {r["task_key"]: r for r in records}


def _by_mesh_method(records):
    return {(r["mesh"], r["method"]): r for r in records.values()}


@pytest.fixture(scope="module")
def local_records(meshes):
    with pytest.MonkeyPatch.context() as mp:  # the module-scoped run also sees the test methods
        mp.setenv("PYTHONPATH", HERE + os.pathsep + os.environ.get("PYTHONPATH", ""))
        plan = make_plan(meshes, METHODS, targets=[300], samples=2000, timeout=120)
        by_id = {m.id: m for m in plan.meshes[("quality", "hand")]}
        yield plan, _run(LocalExecutor(by_id, 2), plan)


def test_every_task_gets_a_record_with_its_status(local_records):
    plan, records = local_records
    assert set(records) == {t.key for t in plan.tasks} and len(records) == 8
    by = _by_mesh_method(records)
    for mesh in ("sphere", "knot"):
        ok = by[(mesh, "csf")]
        assert ok["status"] == "ok", ok["error"]
        assert 0.9 * 300 <= ok["vertices"] <= 1.3 * 300 and ok["Q_min"] > 0.2 and ok["seconds"] > 0
        assert set(ok["details"]) == {"angle_histogram", "valence_histogram", "curvature_curve"}
        assert ok["info"]["field"]["trace"], "csf's smoothing trace (Figure 15) is kept"
        assert by[(mesh, "_isolation_methods:Raises")]["status"] == "exception"
        assert "boom at face 7" in by[(mesh, "_isolation_methods:Raises")]["error"]
        assert by[(mesh, "_isolation_methods:Segfault")]["status"] == "crash"
        dup = by[(mesh, "_isolation_methods:Duplicates")]
        assert dup["status"] == "invalid_output" and "duplicate faces" in dup["error"]
    # columns, and the meshes the writer keeps (results.outputs) and takes out before writing
    assert all(set(r) - {OUTPUT_MESH, INPUT_MESH} <= set(record_columns())
               for r in records.values())
    csf = by[("sphere", "csf")]
    assert len(csf[OUTPUT_MESH][0]) == csf["vertices"] and len(csf[INPUT_MESH][0]) == 600
    assert OUTPUT_MESH not in by[("sphere", "_isolation_methods:Raises")]


def test_dask_local_cluster_gives_the_same_records(local_records):
    pytest.importorskip("dask.distributed")
    plan, local = local_records
    by_id = {m.id: m for m in plan.meshes[("quality", "hand")]}
    dask = _run(DaskExecutor(by_id, 2), plan)
    assert set(dask) == set(local)
    for key, a in local.items():
        b = dask[key]
        for column in ("mesh", "method", "status", "target_vertices", "vertices", "faces",
                       "Q_min", "Q_avg", "Hd", "Md", "Hd_vertex", "duplicate_faces"):
            assert a.get(column) == b.get(column) or (a.get(column) != a.get(column)
                                                     and b.get(column) != b.get(column)), (key, column)
        assert a["error"].split(";")[0] == b["error"].split(";")[0]


def test_a_result_outside_the_window_is_target_not_reached(meshes):
    plan = make_plan(meshes[:1], ["_isolation_methods:Identity"], targets=[100], samples=2000,
                     max_target_ratio=1.0)
    [task] = plan.tasks
    record = run_task(task, *meshes[0][1])
    assert record["status"] == "target_not_reached" and "outside the window" in record["error"]
    assert record["vertices"] == len(meshes[0][1][0]) and np.isfinite(record["Hd"])
    no_window = make_plan(meshes[:1], ["_isolation_methods:Identity"], targets=[100],
                          samples=2000, max_target_ratio=1.0, window=[]).tasks[0]
    assert run_task(no_window, *meshes[0][1])["status"] == "ok"


def test_dask_on_an_existing_scheduler(local_records):
    distributed = pytest.importorskip("dask.distributed")
    plan, local = local_records
    by_id = {m.id: m for m in plan.meshes[("quality", "hand")]}
    csf = [t for t in plan.tasks if t.name == "csf"][:1]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None,
                                  processes=True) as cluster:
        executor = DaskExecutor(by_id, 1, scheduler=cluster.scheduler_address)
        assert executor.describe()["scheduler"] == cluster.scheduler_address
        records = []
        try:
            executor.run(csf, records.append)
        finally:
            executor.close()
    assert {r["task_key"] for r in records} == {t.key for t in csf}
    for r in records:
        assert (r["status"], r["vertices"], r["Q_min"], r["Hd"]) == tuple(
            local[r["task_key"]][c] for c in ("status", "vertices", "Q_min", "Hd"))
