"""Cost helpers: wall time and the two memory figures see what they claim to see."""

import time
import tracemalloc

import numpy as np
import pytest

from remeshbench.metrics.cost import measure, peak_rss_bytes


def test_measure_returns_result_and_wall_time():
    result, cost = measure(lambda x: time.sleep(0.05) or x + 1, 41)
    assert result == 42 and 0.04 < cost.wall_s < 1.0


def test_tracemalloc_sees_numpy_buffers():
    def alloc():
        a = np.ones(4_000_000)  # 32 MB, freed on return
        return float(a[0])

    _, cost = measure(alloc)
    assert cost.tracemalloc_peak_bytes >= 32_000_000
    assert not tracemalloc.is_tracing()  # measure stops what it started
    _, off = measure(alloc, trace_python=False)
    assert off.tracemalloc_peak_bytes == -1


def test_rss_peak_delta_sees_touched_memory():
    if np.isnan(peak_rss_bytes()):
        pytest.skip("/proc not available")

    def touch():
        a = np.empty(50_000_000, dtype=np.uint8)  # 50 MB
        a[::4096] = 1  # touch every page
        return int(a[0])

    _, cost = measure(touch, trace_python=False)
    if cost.rss_reset:
        assert cost.rss_peak_delta_bytes >= 40_000_000
    assert cost.as_dict("m_")["m_wall_s"] == cost.wall_s


def test_exceptions_propagate_and_tracing_stops():
    with pytest.raises(ZeroDivisionError):
        measure(lambda: 1 / 0)
    assert not tracemalloc.is_tracing()
