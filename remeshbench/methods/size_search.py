"""Matched sizes: the one search of a method's size knob, for every method that has one (csf's
``scale`` included). The rules are the comparison protocol's (docs/protocol.md).

The paper compares methods at 9k-13k vertices for a 10k target: a result is accepted when its
vertex count lies in the run's *window* (default the paper's ``[0.9 N, 1.3 N]``; a spec may
narrow it for all methods at once, and the benchmark worker passes it in with
:func:`search_window`). A method whose size is set by a knob (a target edge length, an ``hmax``,
a vertex budget it does not meet exactly, csf's global ``scale``) is searched:

- the first try is the method's own estimate: the area estimate of the knob, or a run that aims
  at N by itself (``first_run``: csf's in-loop rescale), or the knob an earlier run of the same
  task kept (:func:`learned_start`, the harness's knob cache). Such an *aimed* first try that
  lands inside the window is kept after that one run, as the single run of a method that takes
  N directly would be;
- the count is modelled as ``log n = a + b log x`` (``b`` is ``slope``: -2 for a length, +1 for
  a count-like knob), so one step is ``log x += (log N - log n) / b``; after two tries ``b`` is
  re-estimated from them (a secant) when it has the expected sign and a sane size; once tries lie
  on both sides of N the step is a secant inside that bracket, falling back to bisection (in
  log x) when the secant leaves it. A ``first_run`` try (the in-loop run) only says where the
  steps start (the knob it settled at): it is no point of that model, because a fixed run at
  the settled knob gives another count (csf on open_patch -> 3000: in-loop 2836 at scale 1.381,
  fixed 3191 at 1.380; as a bracket end it held the search at 3191);
- it aims at ``tolerance`` (±5 %) of N (and inside the window, when that is narrower) and
  stops there, or after ``max_tries`` (6) runs, or when
  no new knob value is left; a try that raises after a successful one ends the search (recorded
  with its ``error``; the best run so far is kept), a first try that raises is the method's
  failure.

Every try is recorded (knob value, count, seconds). The kept result is the try inside the window
closest to N (else the closest one); outside the window it is raised as
:class:`~remeshbench.errors.SolverError` with ``.result = (vertices, faces, info)``, which the
worker records as ``target_not_reached`` with the mesh kept.

Time has one meaning for every method: ``final_seconds`` (the record's ``seconds``) is what one
run at the kept knob costs -- the kept try plus the setup every try shares (``setup_seconds``:
csf's input checks, field and sizing, computed once) -- and ``search_seconds`` is everything.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import time
from typing import Callable

import numpy as np

from ..errors import InvalidInputError, SolverError
from ._tools import mesh_arrays
from .base import Competitor, RemeshOutput

__all__ = ["WINDOW", "TOLERANCE", "MAX_TRIES", "search_size", "in_window", "search_window",
           "current_window", "learned_start", "one_try", "KnobMethod"]

#: The paper's acceptance window for a target of N vertices, as fractions of N.
WINDOW = (0.9, 1.3)
#: What the search aims at: |n / N - 1| <= TOLERANCE stops it.
TOLERANCE = 0.05
#: Cap on the runs of one search, every method alike.
MAX_TRIES = 6

_WINDOW = contextvars.ContextVar("size_search_window", default=None)
_START_HINT = contextvars.ContextVar("size_search_start_hint", default=None)
_ON_TRY = contextvars.ContextVar("size_search_on_try", default=None)


@contextlib.contextmanager
def search_window(window):
    """Within the block, searches accept counts in ``window`` (fractions of N, e.g.
    ``(0.95, 1.05)``) instead of :data:`WINDOW`; ``None`` keeps the default. The benchmark
    worker sets the task's window (the spec's ``window``) here, so that a spec narrows the
    window of every method at once."""
    token = _WINDOW.set(None if window is None else _checked_window(window))
    try:
        yield
    finally:
        _WINDOW.reset(token)


@contextlib.contextmanager
def learned_start(hint: dict | None = None, on_try: Callable[[dict], None] | None = None):
    """Within the block, :func:`search_size` starts from ``hint`` and reports each try.

    The benchmark worker sets it from the runner's knob cache (what an earlier run of the same
    task kept): a first try from a learnt knob is aimed, as csf's in-loop run is -- kept when it
    lands inside the window -- so a rerun of an unchanged task repeats its result in one run.

    Parameters
    ----------
    hint : dict, optional
        ``{"knob", "value", "target", "source"}``: used by a search of that knob for that target
        (other searches ignore it); ``source`` is recorded in ``info["size_search"]["start"]``.
    on_try : callable, optional
        Called with each finished try (``{"value", "vertices", "seconds", "knob"}``), e.g. to
        log the tries of a task that its time limit may kill.
    """
    tokens = (_START_HINT.set(hint), _ON_TRY.set(on_try))
    try:
        yield
    finally:
        _START_HINT.reset(tokens[0])
        _ON_TRY.reset(tokens[1])


def _hinted_start(knob: str, target: int, integer: bool, bounds) -> tuple:
    """(start value, hint) from :func:`learned_start`, or (None, None) when none applies."""
    hint = _START_HINT.get()
    if not isinstance(hint, dict) or hint.get("knob") != knob:
        return None, None
    try:
        value, hinted_target = float(hint["value"]), int(hint["target"])
    except (KeyError, TypeError, ValueError):
        return None, None
    if hinted_target != target or not (math.isfinite(value) and value > 0):
        return None, None
    value = min(max(value, bounds[0]), bounds[1])
    return (float(round(value)) if integer else value), hint


def current_window() -> tuple[float, float]:
    """The window searches use now: the one of :func:`search_window`, else :data:`WINDOW`."""
    return _WINDOW.get() or WINDOW


def _checked_window(window) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in window)
    except (TypeError, ValueError):
        raise InvalidInputError(f"window must be [low, high] fractions of N, got {window!r}") \
            from None
    if not (0 < lo <= 1 <= hi and math.isfinite(hi)):
        raise InvalidInputError(f"window must satisfy 0 < low <= 1 <= high, got {window!r}")
    return lo, hi


def in_window(count: int, target: int, window=None) -> bool:
    """Whether ``count`` lies in ``[window[0] N, window[1] N]`` (default :func:`current_window`)."""
    lo, hi = window or current_window()
    return lo * target <= count <= hi * target


def one_try(value, vertices: int, seconds: float) -> list[dict]:
    """The try list of a method that ran once (no search): ``[{"value", "vertices",
    "seconds"}]``, the shape every record's ``knob_tries`` has."""
    return [{"value": value, "vertices": int(vertices), "seconds": float(seconds)}]


def search_size(run: Callable[[float], tuple], *, knob: str, start: float, target: int,
                slope: float, max_tries: int | None = None, tolerance: float = TOLERANCE,
                window: tuple[float, float] | None = None, integer: bool = False,
                bounds: tuple[float, float] = (1e-300, 1e300),
                first_run: Callable[[float], tuple] | None = None, setup_seconds: float = 0.0):
    """Search ``knob`` so that ``run(value)`` gives about ``target`` vertices.

    Parameters
    ----------
    run : callable
        ``run(value) -> (vertices (n, 3), faces (m, 3), info dict)``: one run at a fixed knob.
    knob : str
        The knob's name (recorded).
    start : float
        First value tried (the area estimate); must be > 0.
    target : int
        Asked vertex count N.
    slope : float
        Expected d log(count) / d log(knob): -2 for an edge length, +1 for a vertex budget.
    max_tries : int, optional
        Cap on the number of runs (default :data:`MAX_TRIES`).
    tolerance : float
        Stop once ``|count / N - 1| <= tolerance`` inside the window (default
        :data:`TOLERANCE`).
    window : (float, float), optional
        Accepted count range as fractions of N (default :func:`current_window`).
    integer : bool
        Round the knob to integers (a vertex budget); a repeated value ends the search.
    bounds : (float, float)
        Clamp of the knob.
    first_run : callable, optional
        ``first_run(value) -> (vertices, faces, info, settled)``: a run from ``value`` that aims
        at ``target`` by itself (csf's in-loop rescale), used for the first try when it starts
        from ``start``; ``settled`` is the knob value it ended at (where the next step starts).
        Kept after that one run when its count is inside the window. A learnt start
        (:func:`learned_start`) equal to ``start`` is that run again; any other learnt start is
        a fixed run of ``run``, also kept when inside the window.
    setup_seconds : float
        Seconds of the work every try shares, done before the search (added to
        ``final_seconds`` and ``search_seconds``).

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    info : dict
        The kept run's info plus ``info["size_search"] = {"knob", "tries": [{"value",
        "vertices", "seconds"[, "aimed", "settled"]}, ...], "final", "final_seconds",
        "setup_seconds", "search_seconds", "target", "window", "tolerance", "max_tries",
        "stopped", "start"}`` (``start``: the first value and where it came from).

    Raises
    ------
    SolverError
        The kept count is outside the window; ``.result = (vertices, faces, info)``.
    InvalidInputError
        ``start`` is not a positive finite number, ``max_tries < 1`` or a bad window.
    """
    max_tries = MAX_TRIES if max_tries is None else int(max_tries)
    window = current_window() if window is None else _checked_window(window)
    if not (math.isfinite(start) and start > 0):
        raise InvalidInputError(f"size search of {knob!r}: start value must be > 0, got {start}")
    if max_tries < 1:
        raise InvalidInputError(f"size search of {knob!r}: max_tries must be >= 1")
    search = _Search(run, knob, int(target), slope, tolerance, window, integer, bounds)
    t_total = time.perf_counter()
    estimate = float(round(start)) if integer else float(start)
    x, origin = _first_value(knob, int(target), integer, bounds, estimate)
    stopped = "try cap"
    for _ in range(max_tries):
        first = not search.tries
        own = first and first_run is not None and x == estimate
        aimed = own or (first and origin["from"] != "estimate")
        outcome = search.attempt(first_run if own else run, x, aimed, settles=own)
        if outcome:
            stopped = outcome
            break
        nxt = search.next_value()
        if nxt is None:
            stopped = "no new knob value"
            break
        x = nxt
    v, f, info = search.kept(stopped, setup_seconds,
                             setup_seconds + time.perf_counter() - t_total, max_tries, origin)
    return v, f, info


def _first_value(knob: str, target: int, integer: bool, bounds, estimate: float):
    """The first knob value (a learnt one when :func:`learned_start` gives one) and where it
    came from: ``(value, {"value", "from"[, "estimate"]})``."""
    learnt, hint = _hinted_start(knob, target, integer, bounds)
    if hint is None:
        return estimate, {"value": int(estimate) if integer else estimate, "from": "estimate"}
    return learnt, {"value": int(learnt) if integer else learnt,
                    "from": str(hint.get("source", "hint")),
                    "estimate": int(estimate) if integer else estimate}


class _Search:
    """The state of one search: its tries, the (log knob, log count) points of the model and the
    best run so far."""

    def __init__(self, run, knob, target, slope, tolerance, window, integer, bounds):
        self.run, self.knob, self.target, self.slope = run, knob, target, slope
        self.tolerance, self.window, self.integer = tolerance, window, integer
        self.log_bounds = tuple(math.log(b) for b in bounds)
        self.tries: list[dict] = []
        # (log x, log count) of every fixed-knob try: the model of the count
        self.points: list[tuple[float, float]] = []
        # a first_run's (log settled, log count): where the steps start until a fixed try exists
        # (it is not on the fixed-knob curve: the in-loop run changes the knob while it meshes)
        self.settled_point: tuple[float, float] | None = None
        self.best = None  # (score, try index, (v, f, info))

    def attempt(self, run, x: float, aimed: bool, settles: bool = False) -> str:
        """One try at ``x`` (``aimed``: kept when inside the window; ``settles``: ``run`` is a
        ``first_run`` that also says where it settled); returns why the search stops after it
        ("" to go on)."""
        value = int(x) if self.integer else x
        t = time.perf_counter()
        try:
            out = run(value)
        except Exception as exc:
            if self.best is None:
                raise
            # a later try failed (e.g. a binary rejects an extreme knob): keep the best so far
            self.tries.append({"value": value, "vertices": None,
                               "seconds": time.perf_counter() - t,
                               "error": f"{type(exc).__name__}: {exc}"[:300]})
            self._report(self.tries[-1])
            return "a try failed"
        seconds = time.perf_counter() - t
        v, f, info = out[:3]
        n = int(len(v))
        entry = {"value": value, "vertices": n, "seconds": seconds}
        settled = float(out[3]) if settles else x
        if aimed:
            entry.update(aimed=True, settled=settled)
        self.tries.append(entry)
        self._report(entry)
        inside = in_window(n, self.target, self.window)
        # inside the window beats outside; then closeness to N in log space
        score = (not inside, abs(math.log(max(n, 1)) - math.log(self.target)))
        if self.best is None or score < self.best[0]:
            self.best = (score, len(self.tries) - 1, (v, f, info))
        if inside and abs(n / self.target - 1.0) <= self.tolerance:
            return "within tolerance"  # (a window narrower than the aim: inside it as well)
        if aimed and inside:
            return "aimed first run inside the window"
        point = (math.log(settled), math.log(max(n, 1)))
        if settles:
            self.settled_point = point
        else:
            self.points.append(point)
        return ""

    def _report(self, entry: dict) -> None:
        """Hand a finished try to the ``on_try`` of :func:`learned_start`, if any."""
        on_try = _ON_TRY.get()
        if on_try is not None:
            on_try({**entry, "knob": self.knob})

    def next_value(self) -> float | None:
        """The next knob value, or None when it would repeat one already tried."""
        lx = _next_log_knob(self.points or [self.settled_point], math.log(self.target),
                            self.slope)
        lx = min(max(lx, self.log_bounds[0]), self.log_bounds[1])
        nxt = math.exp(lx)
        if self.integer:
            nxt = float(max(1, round(nxt)))
        if any(abs(p[0] - math.log(nxt)) < 1e-12 for p in self.points):
            return None  # nothing new to try (integer knob, or clamped at a bound)
        return nxt

    def kept(self, stopped: str, setup_seconds: float, search_seconds: float, max_tries: int,
             origin: dict):
        """The best try's ``(vertices, faces, info)`` with ``info["size_search"]`` filled; a
        :class:`SolverError` carrying it when it is outside the window."""
        _, index, (v, f, info) = self.best
        info = dict(info or {})
        target, window = self.target, self.window
        info["size_search"] = {
            "knob": self.knob, "tries": self.tries, "final": self.tries[index]["value"],
            "final_seconds": setup_seconds + self.tries[index]["seconds"],
            "setup_seconds": setup_seconds, "search_seconds": search_seconds, "target": target,
            "window": [window[0] * target, window[1] * target], "tolerance": self.tolerance,
            "max_tries": max_tries, "stopped": stopped, "start": origin}
        n = int(len(v))
        if not in_window(n, target, window):
            tried = ", ".join(f"{t['value']:.4g}->{t['vertices']}" for t in self.tries)
            err = SolverError(
                f"{self.knob} search: {n} vertices after {len(self.tries)} tries, outside the "
                f"window [{window[0] * target:.0f}, {window[1] * target:.0f}] of the target "
                f"{target} (tried {tried})")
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
    no search happens (one try recorded); ``max_tries`` (default :data:`MAX_TRIES`) caps the
    search. With ``target_vertices=None`` the target is the input's vertex count (remesh at the
    same resolution).
    """

    knob: str = ""
    slope: float = -2.0
    integer_knob: bool = False

    def start(self, vertices: np.ndarray, faces: np.ndarray, target: int) -> float:
        raise NotImplementedError

    def run_once(self, vertices: np.ndarray, faces: np.ndarray, value: float) -> tuple:
        """One run with the knob at ``value``: ``(vertices, faces, info)``."""
        raise NotImplementedError

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        vertices, faces = mesh_arrays(vertices, faces)
        if self.params.get(self.knob) is not None:
            value = float(self.params[self.knob])
            t = time.perf_counter()
            v, f, info = self.run_once(vertices, faces, value)
            seconds = time.perf_counter() - t
            info = dict(info or {})
            info["size_search"] = {"knob": self.knob, "tries": one_try(value, len(v), seconds),
                                   "final": value, "final_seconds": seconds,
                                   "setup_seconds": 0.0, "search_seconds": seconds,
                                   "stopped": "knob given"}
            return RemeshOutput(*mesh_arrays(v, f), info)
        target = int(target_vertices) if target_vertices else len(vertices)
        v, f, info = search_size(
            lambda value: self.run_once(vertices, faces, value), knob=self.knob,
            start=self.start(vertices, faces, target), target=target, slope=self.slope,
            max_tries=self.params.get("max_tries"), integer=self.integer_knob)
        return RemeshOutput(*mesh_arrays(v, f), info)
