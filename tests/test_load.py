"""Load at a CI budget: benchmarks/load_test.py's checks on a few dozen tasks per executor
(every record present once, runner memory flat, no leftover process or job folder). The 500-task
run is the benchmark script's (docs/reliability.md)."""

import os
import tempfile

import pytest

from _benchmark_modules import load_benchmark


@pytest.fixture(scope="module")
def load_test():
    return load_benchmark("load_test.py", "load_test")


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_many_small_tasks(load_test, executor, tmp_path, monkeypatch):
    private = tmp_path / "tmp"
    private.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(private))
    monkeypatch.setenv("TMPDIR", str(private))
    r = load_test.run_load(24, executor, 2, tmp_path / "run")
    assert r["records"] == r["tasks"] == r["unique"] == 24
    assert r["ok"] == 24
    assert r["rss_growth"] < 0.25, r  # looser than the script's 10 %: a short run has few samples
    assert not r["leaked_processes"], [load_test.cmdline(p) for p in r["leaked_processes"]]
    assert not r["leaked_dirs"]


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_a_folder_of_meshes_is_read_lazily_in_bounded_memory(load_test, executor, tmp_path,
                                                             monkeypatch):
    """The --folder mode at a CI budget: every mesh released after planning (no arrays kept),
    read again at its first task, released after its last; records complete, memory flat."""
    from remeshbench.bench import plan

    private = tmp_path / "tmp"
    private.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(private))
    monkeypatch.setenv("TMPDIR", str(private))
    monkeypatch.setenv("REMESHBENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(plan, "KEEP_LOADED_MB", 0.0)
    r = load_test.run_load(60, executor, 2, tmp_path / "run", folder=True)
    assert r["records"] == r["tasks"] == r["unique"] == 60 and r["ok"] == 60
    # the local pool holds the meshes of the tasks in flight, Dask those of the tasks submitted
    assert 1 <= r["peak_meshes_loaded"] <= 8, r["peak_meshes_loaded"]
    assert r["rss_growth"] < 0.25, r
    assert not r["leaked_processes"] and not r["leaked_dirs"]
