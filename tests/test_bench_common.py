"""benchmarks/_common.py: the environment line every benchmark prints first, with its CPU probe
(how fast one core is now, and how much of all cores the machine gives at once)."""

import os

import pytest

from _benchmark_modules import load_benchmark


@pytest.fixture(scope="module")
def common():
    return load_benchmark("_common.py", "bench_common")


def test_cpu_probe_sums_each_process_share_of_one_core(common, monkeypatch):
    parent = os.getpid()
    # this process runs the workload in 0.1 s, every forked one in 0.4 s: each does a quarter
    # of a core's work at once, so the machine gives cores / 4 of its cores
    monkeypatch.setattr(common, "_spin", lambda n: 0.1 if os.getpid() == parent else 0.4)
    probe = common.cpu_probe()
    assert probe["single_seconds"] == 0.1 and probe["cores"] == (os.cpu_count() or 1)
    assert probe["throughput"] == pytest.approx(probe["cores"] / 4)
    assert common.cpu_probe_text(probe) == (
        f"cpu probe: one core 100 ms, {probe['cores']} at once x{probe['cores'] / 4:.2f} of "
        f"{probe['cores']}")


def test_environment_line_carries_the_probe_and_the_commit(common):
    line = common.environment_line()
    assert "cpu probe: one core " in line and " at once x" in line and "(git " in line
    real = common.cpu_probe(100_000)
    assert real["single_seconds"] > 0 and 0 < real["throughput"] < 2 * real["cores"]
