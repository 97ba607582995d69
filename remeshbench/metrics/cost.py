"""Cost of a call: wall time and peak memory.

Two memory figures, because neither alone is right:

- ``tracemalloc_peak_bytes``: peak of memory allocated THROUGH PYTHON's allocators during the call
  (numpy arrays included, since numpy reports its buffers to tracemalloc). Blind to C/C++
  libraries that allocate with plain ``malloc``/``new`` (our C++ core, open3d, pymeshlab).
- ``rss_peak_delta_bytes``: growth of the process's peak resident set size (``VmHWM`` in
  ``/proc/self/status``) during the call. Sees every allocation of the process that touched
  memory, native ones included, but also other threads' and page-cache effects. Before the call
  the peak is reset by writing ``5`` to ``/proc/self/clear_refs`` (Linux >= 4.0); when that is not
  permitted, the delta is only the amount by which the call exceeded the process's earlier peak
  (``rss_reset`` tells which). NaN where /proc is unavailable.

Wall time is ``time.perf_counter`` around the call alone. Run a method in a subprocess (the
runner's isolation) for a clean RSS figure.
"""

from __future__ import annotations

import time
import tracemalloc
from dataclasses import dataclass

__all__ = ["Cost", "measure", "peak_rss_bytes"]


@dataclass(frozen=True)
class Cost:
    """What :func:`measure` records about one call."""

    wall_s: float
    tracemalloc_peak_bytes: int
    rss_peak_delta_bytes: float
    rss_reset: bool

    def as_dict(self, prefix: str = "") -> dict:
        return {f"{prefix}{k}": v for k, v in self.__dict__.items()}


def peak_rss_bytes() -> float:
    """The process's peak resident set size (VmHWM) in bytes, NaN if /proc is unavailable."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return float("nan")


def _reset_peak_rss() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def measure(fn, *args, trace_python: bool = True, **kwargs):
    """Call ``fn(*args, **kwargs)`` and measure it.

    Parameters
    ----------
    fn : callable
    trace_python : bool
        Run tracemalloc during the call (slows allocation-heavy Python code by ~1.5-3x, so the
        wall time is then pessimistic); False records ``tracemalloc_peak_bytes = -1``.

    Returns
    -------
    result
        What ``fn`` returned (exceptions propagate; nothing is measured then).
    cost : Cost
    """
    reset = _reset_peak_rss()
    rss_before = peak_rss_bytes()
    started_tracing = False
    if trace_python:
        if not tracemalloc.is_tracing():
            tracemalloc.start()
            started_tracing = True
        tracemalloc.reset_peak()
        py_before = tracemalloc.get_traced_memory()[0]
    try:
        t0 = time.perf_counter()
        result = fn(*args, **kwargs)
        wall = time.perf_counter() - t0
        py_peak = tracemalloc.get_traced_memory()[1] - py_before if trace_python else -1
    finally:
        if started_tracing:
            tracemalloc.stop()
    rss_delta = peak_rss_bytes() - rss_before
    return result, Cost(wall, int(py_peak), rss_delta, reset)
