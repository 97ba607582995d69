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


_RSS_CHILD = """
import json, numpy as np
from remeshbench.metrics.cost import measure

def touch():
    a = np.empty(50_000_000, dtype=np.uint8)  # 50 MB
    a[::4096] = 1  # touch every page
    return int(a[0])

_, cost = measure(touch, trace_python=False)
print(json.dumps(cost.as_dict("m_")))
"""


def test_rss_peak_delta_sees_touched_memory():
    # In a fresh interpreter: in this one, earlier tests may have raised the peak above what the
    # call touches, and without a permitted peak reset the delta would then be 0 (the old test
    # skipped its assert in that case). A fresh child's peak before the call is the interpreter
    # plus numpy (~30 MB), so the 50 MB touched show whether or not the reset is permitted.
    import json
    import subprocess
    import sys

    if np.isnan(peak_rss_bytes()):
        pytest.skip("/proc not available")
    out = subprocess.run([sys.executable, "-c", _RSS_CHILD], capture_output=True, text=True,
                         check=True)
    cost = json.loads(out.stdout.strip().splitlines()[-1])
    # 50 MB touched; 45 MB allows for pages the allocator had mapped already
    assert cost["m_rss_peak_delta_bytes"] >= 45_000_000, cost
    assert cost["m_wall_s"] > 0


def test_exceptions_propagate_and_tracing_stops():
    with pytest.raises(ZeroDivisionError):
        measure(lambda: 1 / 0)
    assert not tracemalloc.is_tracing()
