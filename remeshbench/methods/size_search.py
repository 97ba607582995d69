"""Matched sizes: the one search of a method's size knob, shared by every adapter that has one.

The paper compares methods at 9k-13k vertices for a 10k target. A method whose size is set by a
knob (a target edge length, an ``hmax``, a vertex budget it does not meet exactly) is run from
the area estimate of the knob, then the knob is corrected on the log of the vertex count:

- the count is modelled as ``log n = a + b log x`` (``b`` is ``slope``: -2 for a length,
  +1 for a count-like knob), so one step is ``log x += (log N - log n) / b``;
- after two tries ``b`` is re-estimated from them (a secant) when it has the expected sign and a
  sane size; once tries lie on both sides of N the step is a secant inside that bracket,
  falling back to bisection (in log x) when the secant leaves it;
- it stops when the count is within ``tolerance`` (±5 %) of N or after ``max_tries`` runs; a
  try that raises after a successful one ends the search (recorded with its ``error``; the best
  run so far is kept), a first try that raises is the method's failure.

Every try is recorded (knob value, count, seconds). The kept result is the try inside the
paper's window ``[0.9 N, 1.3 N]`` closest to N (else the closest one); outside the window it is
raised as :class:`~remeshbench.errors.SolverError` with ``.result = (vertices, faces, info)``,
which the worker records as ``target_not_reached`` with the mesh kept (the contract in
docs/competitors.md).
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from ..errors import InvalidInputError, SolverError
from ._tools import mesh_arrays
from .base import Competitor, RemeshOutput

__all__ = ["WINDOW", "search_size", "in_window", "KnobMethod"]

#: The paper's acceptance window for a target of N vertices, as fractions of N.
WINDOW = (0.9, 1.3)


def in_window(count: int, target: int, window=WINDOW) -> bool:
    """Whether ``count`` lies in ``[window[0] N, window[1] N]``."""
    return window[0] * target <= count <= window[1] * target


def _count(vertices) -> int:
    return int(len(vertices))


def search_size(run: Callable[[float], tuple], *, knob: str, start: float, target: int,
                slope: float, max_tries: int = 6, tolerance: float = 0.05,
                window: tuple[float, float] = WINDOW, integer: bool = False,
                bounds: tuple[float, float] = (1e-300, 1e300)):
    """Search ``knob`` so that ``run(value)`` gives about ``target`` vertices.

    Parameters
    ----------
    run : callable
        ``run(value) -> (vertices (n, 3), faces (m, 3), info dict)``.
    knob : str
        The knob's name (recorded).
    start : float
        First value tried (the area estimate); must be > 0.
    target : int
        Asked vertex count N.
    slope : float
        Expected d log(count) / d log(knob): -2 for an edge length, +1 for a vertex budget.
    max_tries : int
        Cap on the number of runs.
    tolerance : float
        Stop once ``|count / N - 1| <= tolerance``.
    window : (float, float)
        Accepted count range as fractions of N.
    integer : bool
        Round the knob to integers (a vertex budget); a repeated value ends the search.
    bounds : (float, float)
        Clamp of the knob.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    info : dict
        The kept run's info plus ``info["size_search"] = {"knob", "tries": [{"value",
        "vertices", "seconds"}, ...], "final", "final_seconds", "search_seconds", "target",
        "window"}``.

    Raises
    ------
    SolverError
        The kept count is outside the window; ``.result = (vertices, faces, info)``.
    InvalidInputError
        ``start`` is not a positive finite number or ``max_tries < 1``.
    """
    if not (math.isfinite(start) and start > 0):
        raise InvalidInputError(f"size search of {knob!r}: start value must be > 0, got {start}")
    if max_tries < 1:
        raise InvalidInputError(f"size search of {knob!r}: max_tries must be >= 1")
    target = int(target)
    log_n = math.log(target)
    lo_b, hi_b = (math.log(b) for b in bounds)
    t_total = time.perf_counter()
    tries: list[dict] = []
    points: list[tuple[float, float]] = []  # (log x, log count) of every try
    best = None  # (score, try index, (v, f, info))
    x = float(round(start)) if integer else float(start)
    for _ in range(max_tries):
        t = time.perf_counter()
        try:
            v, f, info = run(int(x) if integer else x)
        except Exception as exc:
            if best is None:
                raise
            # a later try failed (e.g. a binary rejects an extreme knob): keep the best so far
            tries.append({"value": int(x) if integer else x, "vertices": None,
                          "seconds": time.perf_counter() - t,
                          "error": f"{type(exc).__name__}: {exc}"[:300]})
            break
        seconds = time.perf_counter() - t
        n = _count(v)
        tries.append({"value": int(x) if integer else x, "vertices": n, "seconds": seconds})
        # inside the window beats outside; then closeness to N in log space
        score = (not in_window(n, target, window), abs(math.log(max(n, 1)) - log_n))
        if best is None or score < best[0]:
            best = (score, len(tries) - 1, (v, f, info))
        if abs(n / target - 1.0) <= tolerance:
            break
        points.append((math.log(x), math.log(max(n, 1))))
        lx = _next_log_knob(points, log_n, slope)
        lx = min(max(lx, lo_b), hi_b)
        nxt = math.exp(lx)
        if integer:
            nxt = float(max(1, round(nxt)))
        if any(abs(p[0] - math.log(nxt)) < 1e-12 for p in points):
            break  # nothing new to try (integer knob, or clamped at a bound)
        x = nxt
    return _kept(best, tries, knob, target, window, time.perf_counter() - t_total)


def _kept(best, tries, knob, target, window, search_seconds):
    """The best try's ``(vertices, faces, info)`` with ``info["size_search"]`` filled; a
    :class:`SolverError` carrying it when it is outside the window."""
    _, index, (v, f, info) = best
    info = dict(info or {})
    info["size_search"] = {
        "knob": knob, "tries": tries, "final": tries[index]["value"],
        "final_seconds": tries[index]["seconds"],
        "search_seconds": search_seconds, "target": target,
        "window": [window[0] * target, window[1] * target]}
    n = _count(v)
    if not in_window(n, target, window):
        tried = ", ".join(f"{t_['value']:.4g}->{t_['vertices']}" for t_ in tries)
        err = SolverError(
            f"{knob} search: {n} vertices after {len(tries)} tries, outside the window "
            f"[{window[0] * target:.0f}, {window[1] * target:.0f}] of the target {target} "
            f"(tried {tried})")
        err.result = (v, f, info)
        raise err
    return v, f, info


def _next_log_knob(points, log_n, slope) -> float:
    """Next log knob value from the tries so far (secant / bisection in log-log)."""
    lx, ln = points[-1]
    # brackets: neighbours in knob order whose counts lie on either side of N; the narrowest
    ordered = sorted(points)
    brackets = [(a, b) for a, b in zip(ordered, ordered[1:])
                if (a[1] - log_n) * (b[1] - log_n) < 0]
    if brackets:
        a, b = min(brackets, key=lambda ab: ab[1][0] - ab[0][0])
        guess = a[0] + (log_n - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        margin = 0.05 * (b[0] - a[0])
        if a[0] + margin < guess < b[0] - margin:
            return guess
        return 0.5 * (a[0] + b[0])
    b_est = slope
    if len(points) >= 2:
        (x0, n0), (x1, n1) = points[-2], points[-1]
        if x1 != x0:
            s = (n1 - n0) / (x1 - x0)
            # trust the measured slope only when it agrees in sign and roughly in size
            if s * slope > 0 and 0.2 <= s / slope <= 5.0:
                b_est = s
    return lx + (log_n - ln) / b_est


class KnobMethod(Competitor):
    """Adapter base of a method whose size is set by a knob, searched by :func:`search_size`.

    Subclasses set ``knob`` (the parameter name), ``slope`` (see :func:`search_size`) and
    implement :meth:`start` (area estimate of the knob for N vertices) and :meth:`run_once`.
    If the user passes the knob explicitly (``params[knob]``), the method runs once with it and
    no search happens; ``max_tries`` (default 6) caps the search. With ``target_vertices=None``
    the target is the input's vertex count (remesh at the same resolution).
    """

    knob: str = ""
    slope: float = -2.0
    integer_knob: bool = False
    max_tries: int = 6

    def start(self, vertices: np.ndarray, faces: np.ndarray, target: int) -> float:
        raise NotImplementedError

    def run_once(self, vertices: np.ndarray, faces: np.ndarray, value: float) -> tuple:
        """One run with the knob at ``value``: ``(vertices, faces, info)``."""
        raise NotImplementedError

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        vertices, faces = mesh_arrays(vertices, faces)
        if self.params.get(self.knob) is not None:
            v, f, info = self.run_once(vertices, faces, float(self.params[self.knob]))
            return RemeshOutput(*mesh_arrays(v, f), info)
        target = int(target_vertices) if target_vertices else len(vertices)
        v, f, info = search_size(
            lambda value: self.run_once(vertices, faces, value), knob=self.knob,
            start=self.start(vertices, faces, target), target=target, slope=self.slope,
            max_tries=int(self.params.get("max_tries", self.max_tries)),
            integer=self.integer_knob)
        return RemeshOutput(*mesh_arrays(v, f), info)
