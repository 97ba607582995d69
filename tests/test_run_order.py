"""A loaded run's records are in the spec's order, whatever order its tasks finished in."""

import pandas as pd

from remeshbench.results import RunWriter, load_run, task_key

METHODS = ["csf", "qem-fast", "botsch"]  # the spec's order, not alphabetical
MESHES = ["m2", "m1"]


def _write(path, order):
    writer = RunWriter(path)
    writer.write_meta({"meshes": {m: {"vertices": 100} for m in MESHES},
                       "methods": {"quality": [{"label": m} for m in METHODS]},
                       "environment": {}})
    for method, mesh in order:
        writer.append({"task_key": task_key(method, "1", {}, mesh, 50, 0, 0), "group": "quality",
                       "suite": "s", "mesh": mesh, "method": method, "status": "ok",
                       "target_vertices": 50, "Q_min": len(method) + len(mesh)})
    writer.write_parquet()
    return path


def test_records_load_in_spec_order_whatever_order_the_tasks_finished(tmp_path):
    tasks = [(method, mesh) for method in METHODS for mesh in MESHES]
    first = load_run(_write(tmp_path / "a", tasks)).records
    shuffled = load_run(_write(tmp_path / "b", tasks[::-1][1:] + tasks[-1:])).records
    assert list(zip(first["method"], first["mesh"])) == tasks  # methods, then meshes, as in run.json
    times = [c for c in ("finished_at",) if c in first.columns]  # when each was written
    pd.testing.assert_frame_equal(first.drop(columns=times), shuffled.drop(columns=times))
    parquet = load_run(tmp_path / "b" / "records.parquet").records
    assert list(zip(parquet["method"], parquet["mesh"])) == tasks
