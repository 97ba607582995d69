"""records.parquet: written after every run, and loaded by load_run into the very frame the CSV
gives (nested columns stored as the CSV's JSON text, empty dicts included)."""

import math
import os

import pandas as pd
import pytest

from _runner_support import make_plan
from remeshbench.bench import runner
from remeshbench.datasets import procedural
from remeshbench.errors import ResultStoreError
from remeshbench.results import RunWriter, load_run, task_key


def _record(i, params, info):
    return {"task_key": task_key("m", "1", params, "sha", 10, i, 0), "mesh": f"mesh,{i}",
            "method": "m", "params": params, "status": "ok" if i else "exception",
            "error": "" if i else "two\nlines, \"quoted\"", "seconds": 0.25 * i,
            "Q_avg": math.nan if i == 2 else 0.5 + i / 100, "Q_min": math.inf if i == 3 else 0.1,
            "target_vertices": 10, "repeat": i, "seed": 0, "info": info,
            "knob_tries": [] if i % 2 else [{"knob": 0.5, "vertices": 9}]}


PARAMS_AND_INFO = [({}, {}), ({"k": 5, "factors": [1.8, 1.4, 1.0]}, {}),
                   ({}, {"seconds": {"total": 1.5}, "trace": [0.1, None], "ok": True}),
                   ({"variant": "authors-code"}, {"note": "é, ü and a \"quote\""})]


def test_parquet_round_trips_to_the_csv_frame(tmp_path):
    writer = RunWriter(tmp_path / "run")
    writer.write_meta({"spec": {}, "notes": []})
    for i, (params, info) in enumerate(PARAMS_AND_INFO):
        writer.append(_record(i, params, info))
    path = writer.write_parquet()
    assert path == tmp_path / "run" / "records.parquet" and path.exists()
    from_csv = load_run(tmp_path / "run")
    from_parquet = load_run(path)
    pd.testing.assert_frame_equal(from_parquet.records, from_csv.records)
    assert from_parquet.meta == from_csv.meta
    rows = from_parquet.records.to_dict("records")
    assert [r["params"] for r in rows] == [p for p, _ in PARAMS_AND_INFO]
    assert [r["info"] for r in rows] == [i for _, i in PARAMS_AND_INFO]
    assert math.isnan(rows[2]["Q_avg"]) and rows[3]["Q_min"] == math.inf
    # the file holds plain columns other tools read: nested values as JSON text, numbers as floats
    raw = pd.read_parquet(path)
    assert raw["params"].tolist()[:2] == ["{}", '{"factors": [1.8, 1.4, 1.0], "k": 5}']
    assert raw["seconds"].dtype == "float64"


def test_an_empty_run_writes_an_empty_parquet(tmp_path):
    writer = RunWriter(tmp_path / "run")
    path = writer.write_parquet()
    assert len(load_run(path).records) == 0
    assert list(load_run(path).records.columns) == list(load_run(tmp_path / "run").records.columns)


def test_every_run_leaves_a_parquet_equal_to_its_csv(tmp_path, child_sees_test_methods):
    plan = make_plan([("sphere", procedural.sphere(400))], ["csf", "_isolation_methods:Raises"],
                     targets=[200], samples=1000)
    out = runner.execute(plan, tmp_path / "run", tty=False, progress_stream=open(os.devnull, "w"))
    parquet = out / "records.parquet"
    assert parquet.exists()
    csv_frame = load_run(out).records
    pd.testing.assert_frame_equal(load_run(parquet).records, csv_frame)
    ok = csv_frame[csv_frame["status"] == "ok"].iloc[0]
    assert ok["info"] and ok["params"] == {}  # a real info dict and an empty params dict


def test_a_parquet_that_cannot_be_written_keeps_the_csv(tmp_path):
    writer = RunWriter(tmp_path / "run")
    writer.append(_record(1, {}, {}))
    (tmp_path / "run" / "records.parquet").mkdir()  # a directory where the file must go
    with pytest.raises(ResultStoreError, match="records.csv is intact"):
        writer.write_parquet()
    assert len(load_run(tmp_path / "run").records) == 1
    assert not (tmp_path / "run" / "records.parquet.tmp").exists()


def test_a_large_run_is_converted_in_a_child_process_to_the_same_file(tmp_path, monkeypatch):
    # past PARQUET_IN_CHILD_BYTES the conversion runs in a child (its pyarrow import and table
    # leave the runner's memory when it ends): the same frame, and its failure is the same error
    from remeshbench.results import store

    calls = []
    child = store._parquet_in_child
    monkeypatch.setattr(store, "_parquet_in_child", lambda *a: (calls.append(a), child(*a)))
    monkeypatch.setattr(store, "PARQUET_IN_CHILD_BYTES", 0)
    writer = RunWriter(tmp_path / "run")
    writer.write_meta({"spec": {}, "notes": []})
    for i, (params, info) in enumerate(PARAMS_AND_INFO):
        writer.append(_record(i, params, info))
    path = writer.write_parquet()
    assert len(calls) == 1
    pd.testing.assert_frame_equal(load_run(path).records, load_run(tmp_path / "run").records)
    os.remove(path)
    path.mkdir()
    with pytest.raises(ResultStoreError, match="records.csv is intact"):
        writer.write_parquet()
    assert not path.with_name("records.parquet.tmp").exists()
