"""Our CSF remesher: "Adaptively Isotropic Remeshing based on Curvature Smoothed Field".

The pipeline (docs/csf-method.md) is validate & clean -> sub-remeshing (Alg. 1) -> curvature field
(Eq. 1) -> smoothing into the CSF (Eqs. 2-4) -> histogram classes (Eqs. 5-6) -> sizing ->
edge reconnection loop. The compiled core (``remeshbench._core``) does the work; this module
validates input, chooses the sizing, searches the global ``scale`` for a target vertex count and
assembles the statistics.

Variants
--------
``"paper"`` (default)
    What the paper states.
``"authors-code"``
    What the authors' released code does (mean curvature per face, tan weights, rank thresholds,
    nearest-vertex sizing, no projection); see docs/csf-method.md for every difference.

Sizings (``sizing=``)
---------------------
``None`` / ``"csf"``
    The curvature smoothed field of the chosen variant.
``"uniform"``
    All factors 1: isotropic remeshing on the same engine.
``"dunyach"``
    Dunyach et al. 2013 (max |principal curvature|), the paper's "Adaptive remeshing [13]".
an array ``(n,)``
    Target lengths per input vertex, at scale 1 (requires ``subremesh=False`` or no long edges).

``smoothing=False`` (CSF sizing) takes the classes on the raw Eq. 1 field, skipping Eqs. 2-4: the
ablation registered as method ``csf-nosmooth``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import InvalidInputError, MethodUnavailableError, SolverError
from ..mesh.checks import clean_mesh, validate_mesh
from ..mesh.geometry import vertex_areas

__all__ = ["remesh", "csf_field", "check_input", "VARIANTS", "SIZINGS"]

VARIANTS = ("paper", "authors-code")
SIZINGS = ("csf", "uniform", "dunyach")
DEFAULT_FACTORS = (1.8, 1.4, 1.0, 0.8, 0.6)

# Vertices of an isotropic mesh per unit of (area / target_length^2) after five iterations,
# relative to an equilateral mesh with edge L (2 / (sqrt(3) L^2) vertices per unit area). paper's
# edges settle longer than L (between 4/5 L and 5/3 L), hence fewer vertices; authors-code's
# thresholds use min(La, Lb) on both sides, hence more. Measured over 12 meshes x 3 sizings
# (docs/csf-method.md, "Target vertex count"); it seeds the in-loop control, so its accuracy
# changes how often one run lands within the tolerance, never a fixed-scale result.
_EQUILIBRIUM_DENSITY = {"paper": 0.76, "authors-code": 1.08}


def _core():
    """The compiled extension, imported lazily (optional: a work tree without a build still
    imports remeshbench, and csf reports itself unavailable with this message)."""
    try:
        from .. import _core as core  # optional: the compiled core may not be built
    except ImportError as exc:
        raise MethodUnavailableError(
            "the compiled core remeshbench._core cannot be imported "
            f"({exc}); install the package with `pip install .` (or run ./scripts/dev-build.sh "
            "in a work tree). Python started in the repository root imports the source tree, "
            "which holds no compiled core: run from elsewhere or use `pytest`.") from exc
    return core


def _check_variant(variant: str) -> str:
    if variant not in VARIANTS:
        raise InvalidInputError(f"unknown variant {variant!r}; choose one of {', '.join(VARIANTS)}")
    return variant


def _check_field_params(k, factors, mu, tol, max_iter):
    if not isinstance(k, (int, np.integer)) or k < 1 or k % 2 == 0:
        raise InvalidInputError(f"k must be a positive odd integer, got {k!r}")
    factors = [float(x) for x in factors]
    if len(factors) != k:
        raise InvalidInputError(f"factors must have k = {k} entries, got {len(factors)}")
    if not all(math.isfinite(x) and x > 0 for x in factors):
        raise InvalidInputError(f"factors must be finite and positive, got {factors}")
    if not 0.0 < mu < 1.0:
        raise InvalidInputError(f"mu must lie in (0, 1), got {mu}")
    if not tol > 0:
        raise InvalidInputError(f"tol must be positive, got {tol}")
    if not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InvalidInputError(f"max_iter must be a positive integer, got {max_iter!r}")
    return factors


def check_input(vertices, faces, timings):
    """Validate, clean and check manifoldness, as every method built on our engine does.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    timings : dict
        Receives ``validate_clean`` and ``check_manifold`` (seconds).

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int32
    report : dict
        What cleaning changed (:func:`remeshbench.mesh.checks.clean_mesh`).

    Raises
    ------
    InvalidInputError
        Bad arrays (:func:`remeshbench.mesh.checks.validate_mesh`), or no face left.
    TopologyError
        Non-manifold or inconsistently oriented after cleaning.
    """
    t = time.perf_counter()
    v, f = validate_mesh(vertices, faces)
    v, f, report = clean_mesh(v, f)
    timings["validate_clean"] = time.perf_counter() - t
    t = time.perf_counter()
    _core().check_manifold(v, f)
    timings["check_manifold"] = time.perf_counter() - t
    return v, f, report


def _field(core, v, f, variant, k, factors, mu, tol, max_iter, threads, smoothing=True):
    if smoothing:
        return core.csf_field(v, f, variant=variant, k=k, factors=list(factors), mu=mu, tol=tol,
                              max_iter=max_iter, eta=1e-4, bins=40, threads=threads)
    return _raw_field(core, v, f, variant, k, factors, threads)


def _raw_field(core, v, f, variant, k, factors, threads):
    """The field without smoothing: the classes of Eqs. 5-6 taken on the raw Eq. 1 values.

    The same building blocks as the core's csf_field (the variant's Eq. 1, its mean edge l, its
    histogram classes), minus Eqs. 2-4, so a comparison with the smoothed field isolates what the
    smoothing contributes (method ``csf-nosmooth``). Same keys as the core's dict; ``smoothed`` is
    a copy of ``raw``, ``trace`` is empty and ``iterations`` is 0.
    """
    raw = np.asarray(core.curvature_eq1(v, f, variant=variant, threads=threads), dtype=np.float64)
    classes = dict(core.classify(raw, k=k, factors=list(factors), bins=40, variant=variant))
    mean_edge = float(core.mean_edge_length(v, f, variant=variant))
    field = {key: classes[key] for key in ("thresholds", "class_counts", "vertex_class", "factors",
                                           "histogram", "base_value", "base_bin", "base_rank")}
    field.update(raw=raw, smoothed=raw.copy(), intermediate=np.zeros(0), trace=np.zeros(0),
                 fixed_vertices=np.zeros(0, dtype=np.int32), mean_edge=mean_edge,
                 target_length=np.asarray(classes["factors"], dtype=np.float64) * mean_edge,
                 iterations=0, converged=False)
    return field


def csf_field(vertices, faces, *, variant: str = "paper", k: int = 5,
              factors=DEFAULT_FACTORS, mu: float = 0.5, tol: float = 0.005,
              max_iter: int = 100, threads: int | None = None, smoothing: bool = True) -> dict:
    """Compute the curvature smoothed field without remeshing.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    variant : {"paper", "authors-code"}
    k : int
        Number of histogram classes (odd).
    factors : sequence of k float
        Multiplication factors m_1..m_k, from low to high curvature.
    mu : float
        Update weight of Eq. 4, in (0, 1).
    tol : float
        Smoothing stops when the mean |ds| falls below it.
    max_iter : int
        Cap on smoothing iterations.
    threads : int, optional
        Worker threads (default: all cores). Results do not depend on it.
    smoothing : bool
        False skips Eqs. 2-4: the classes are taken on the raw Eq. 1 values (``smoothed`` is then
        a copy of ``raw``, ``trace`` is empty, ``iterations`` is 0; ``mu``, ``tol`` and
        ``max_iter`` are unused). An ablation, not the paper's method: method ``csf-nosmooth``.

    Returns
    -------
    dict
        ``raw`` (n,) Eq. 1 per vertex; ``smoothed`` (n,) the CSF; ``trace`` (iterations,) mean
        |ds| per iteration; ``thresholds`` (k-1,); ``class_counts`` (k,); ``vertex_class`` (n,);
        ``factors`` (n,) m per vertex; ``target_length`` (n,) m * l; ``mean_edge``;
        ``base_value``; ``histogram``; ``fixed_vertices``; ``iterations``; ``converged``; and
        ``cleaning`` (what cleaning changed) plus the cleaned ``vertices``/``faces`` the arrays
        refer to.
    """
    _check_variant(variant)
    factors = _check_field_params(k, factors, mu, tol, max_iter)
    timings: dict[str, float] = {}
    v, f, report = check_input(vertices, faces, timings)
    t = time.perf_counter()
    field = dict(_field(_core(), v, f, variant, k, factors, mu, tol, max_iter, threads or 0,
                        smoothing=bool(smoothing)))
    timings["field"] = time.perf_counter() - t
    field["cleaning"] = report
    field["vertices"], field["faces"] = v, f
    field["seconds"] = timings
    return field


def _sizing(core, v, f, sizing, variant, field_args, threads, info, smoothing=True):
    """Per-vertex target lengths at scale 1 on the (sub-remeshed) input."""
    if sizing is None or (isinstance(sizing, str) and sizing == "csf"):
        field = _field(core, v, f, variant, *field_args, threads, smoothing=smoothing)
        info["field"] = {key: field[key] for key in (
            "trace", "thresholds", "class_counts", "mean_edge", "base_value", "iterations",
            "converged", "fixed_vertices")}
        return np.asarray(field["target_length"], dtype=np.float64)
    if isinstance(sizing, str):
        if sizing == "uniform":
            return np.asarray(core.uniform_sizing(v, f), dtype=np.float64)
        if sizing == "dunyach":
            return np.asarray(core.dunyach_sizing(v, f, error=0.0, hmin=0.0, hmax=0.0,
                                                  smoothing=1, threads=threads), dtype=np.float64)
        raise InvalidInputError(f"unknown sizing {sizing!r}; choose one of {', '.join(SIZINGS)} "
                                "or pass per-vertex target lengths")
    lengths = np.asarray(sizing, dtype=np.float64)
    if lengths.shape != (len(v),):
        raise InvalidInputError(f"sizing array must have shape ({len(v)},) (one target length per "
                                f"cleaned input vertex), got {lengths.shape}")
    if not (np.isfinite(lengths).all() and (lengths > 0).all()):
        raise InvalidInputError("sizing array must be finite and positive")
    return np.ascontiguousarray(lengths)


def _initial_scale(v, f, lengths, target, variant):
    """Scale whose predicted vertex count is ``target`` (area estimate, spec "Target control")."""
    density = (vertex_areas(v, f) / lengths**2).sum()
    return math.sqrt(_EQUILIBRIUM_DENSITY[variant] * 2.0 / math.sqrt(3.0) * density / target)


def _search_scale(run, scale, target, tolerance, max_runs, attempts, best=None):
    """Secant search on log(count) vs log(scale) with fixed-scale runs, from ``scale``; returns
    ((scale, result) closest to target, reached)."""
    slope = -2.0  # count ~ scale^-2 for any sizing field
    prev = None
    for _ in range(max_runs):
        result = run(scale)
        count = len(result["vertices"])
        attempts.append({"scale": scale, "vertices": count})
        if best is None or abs(count - target) < abs(len(best[1]["vertices"]) - target):
            best = (scale, result)
        if abs(count - target) <= tolerance * target:
            return best, True
        if prev is not None and prev[1] != count and prev[0] != scale:
            measured = (math.log(count) - math.log(prev[1])) / (math.log(scale) - math.log(prev[0]))
            if -4.0 < measured < -0.5:  # keep the secant step sane on noisy counts
                slope = measured
        prev = (scale, count)
        scale = scale * math.exp((math.log(target) - math.log(count)) / slope)
    return best, False


def remesh(vertices, faces, *, variant: str = "paper", sizing=None, target_vertices=None,
           scale=None, iterations: int = 5, k: int = 5, factors=DEFAULT_FACTORS,
           mu: float = 0.5, tol: float = 0.005, max_iter: int = 100, subremesh="auto",
           threads: int | None = None, target_tolerance: float = 0.05, max_scale_runs: int = 8,
           target_strategy: str = "inloop", smoothing: bool = True):
    """Adaptively isotropic remeshing guided by the curvature smoothed field.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        A triangle mesh: edge- and vertex-manifold, consistently oriented; open boundaries and
        several components are fine. Duplicate vertices, degenerate and duplicate faces are
        cleaned (counts in ``info["cleaning"]``).
    variant : {"paper", "authors-code"}
    sizing : None, {"csf", "uniform", "dunyach"} or (n,) float
        Sizing field (module docstring). None is the CSF.
    target_vertices : int, optional
        Search ``scale`` until the output has this many vertices within ``target_tolerance``.
    scale : float, optional
        Global multiplier of the target edge lengths (default 1 when no target is given).
    iterations : int
        Edge-reconnection iterations (the paper gives none; the authors' code uses 5).
    k, factors, mu, tol, max_iter
        CSF parameters, see :func:`csf_field`.
    subremesh : {"auto", True, False}
        Sub-remeshing (Alg. 1): "auto" runs it when some edge exceeds 2 x the mean edge.
    threads : int, optional
        Worker threads (default: all cores); the output does not depend on it.
    target_tolerance : float
        Relative tolerance on ``target_vertices`` (default 5 %).
    max_scale_runs : int
        Cap on remeshing runs of the scale search.
    target_strategy : {"inloop", "search"}
        How ``target_vertices`` is reached. "inloop" (default): one run from the area estimate
        whose scale is corrected after iterations 1 and 2 by sqrt(count / target), so the last
        iterations settle at the corrected density; fixed-scale secant runs only if it misses.
        "search": fixed-scale runs only, so the result is exactly ``remesh(scale=info["scale"])``.
    smoothing : bool
        CSF sizing only: False takes the classes on the raw Eq. 1 field (no Eqs. 2-4), see
        :func:`csf_field`. The ablation behind method ``csf-nosmooth``; other sizings ignore it.

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int64
    info : dict
        ``seconds`` per stage and ``total``; ``cleaning``; ``subremesh`` (whether it ran and what
        it inserted); ``field`` (convergence ``trace``, ``thresholds``, ``class_counts``, ...);
        ``iterations`` (operation counts per iteration); ``scale`` and ``scale_search`` (how it
        was found: the attempts); ``variant``, ``sizing``, ``threads``.

    Raises
    ------
    InvalidInputError
        Bad arrays or parameters (names the problem and where).
    TopologyError
        Non-manifold or inconsistently oriented input (names the edge or vertex).
    SolverError
        ``target_vertices`` not reached within ``max_scale_runs``; the closest result so far is
        attached as ``error.result`` = (vertices, faces, info), nothing computed is lost.
    """
    t_total = time.perf_counter()
    factors = _check_remesh_args(variant, k, factors, mu, tol, max_iter, iterations,
                                 target_vertices, scale, target_strategy, subremesh)
    threads, core, timings = int(threads or 0), _core(), {}
    info: dict = {"variant": variant, "sizing": sizing if isinstance(sizing, str) or sizing is None
                  else "array", "threads": threads, "smoothing": bool(smoothing),
                  "seconds": timings}
    v, f, report = check_input(vertices, faces, timings)
    info["cleaning"] = {key: val for key, val in report.items() if key != "vertex_map"}
    v, f = _subremeshed(core, v, f, sizing, subremesh, variant, threads, info, timings)

    t = time.perf_counter()
    lengths = _sizing(core, v, f, sizing, variant, (k, factors, mu, tol, max_iter), threads, info,
                      smoothing=bool(smoothing))
    timings["sizing"] = time.perf_counter() - t

    t = time.perf_counter()
    remesher = core.Remesher(v, f, lengths, variant=variant, iterations=int(iterations),
                             threads=threads)
    timings["build"] = time.perf_counter() - t

    t = time.perf_counter()
    if target_vertices is None:
        (used_scale, result), reached = _run_at_scale(remesher.run, scale, info), True
    else:
        (used_scale, result), reached = _TargetSearch(
            remesher.run, int(target_vertices), target_tolerance, max_scale_runs, info).reach(
            _initial_scale(v, f, lengths, int(target_vertices), variant), target_strategy,
            int(iterations))
    timings["remesh"] = time.perf_counter() - t
    return _finished(result, used_scale, reached, target_vertices, target_tolerance, info,
                     timings, t_total)


def _check_remesh_args(variant, k, factors, mu, tol, max_iter, iterations, target_vertices,
                       scale, target_strategy, subremesh) -> list[float]:
    """Input checks of :func:`remesh`'s parameters (the arrays are checked by
    :func:`check_input`); returns the factors as floats.

    Raises
    ------
    InvalidInputError
        Names the bad parameter and its value.
    """
    _check_variant(variant)
    factors = _check_field_params(k, factors, mu, tol, max_iter)
    if not isinstance(iterations, (int, np.integer)) or iterations < 0:
        raise InvalidInputError(f"iterations must be a non-negative integer, got {iterations!r}")
    if target_vertices is not None and scale is not None:
        raise InvalidInputError("give either target_vertices or scale, not both")
    if target_vertices is not None and (not isinstance(target_vertices, (int, np.integer))
                                        or target_vertices < 4):
        raise InvalidInputError(f"target_vertices must be an integer >= 4, got {target_vertices!r}")
    if scale is not None and not (isinstance(scale, (int, float)) and math.isfinite(scale)
                                  and scale > 0):
        raise InvalidInputError(f"scale must be a finite positive number, got {scale!r}")
    if target_strategy not in ("inloop", "search"):
        raise InvalidInputError(f"target_strategy must be 'inloop' or 'search', got {target_strategy!r}")
    if subremesh not in ("auto", True, False):
        raise InvalidInputError(f"subremesh must be 'auto', True or False, got {subremesh!r}")
    return factors


def _subremeshed(core, v, f, sizing, subremesh, variant, threads, info, timings):
    """Sub-remeshing (Alg. 1) when asked or, with "auto", when some edge exceeds 2 x the mean
    edge; a per-vertex sizing array is checked first (sub-remeshing would renumber the vertices
    it refers to). Returns the mesh the sizing is computed on."""
    t = time.perf_counter()
    user_lengths = not (sizing is None or isinstance(sizing, str))
    if user_lengths:  # checked before sub-remeshing, which would renumber the vertices
        _sizing(core, v, f, sizing, variant, None, threads, info)
    run_sub = subremesh is True or (subremesh == "auto" and core.has_long_edges(v, f, 2.0))
    info["subremesh"] = {"ran": bool(run_sub)}
    if run_sub:
        if user_lengths:
            raise InvalidInputError("a per-vertex sizing array refers to the input vertices; "
                                    "pass subremesh=False to use it on a mesh with long edges")
        sub = core.subremesh(v, f, variant=variant, ratio=2.0, max_passes=8)
        v = np.ascontiguousarray(sub["vertices"], dtype=np.float64)
        f = np.ascontiguousarray(sub["faces"], dtype=np.int32)
        info["subremesh"].update({key: sub[key] for key in
                                  ("e_ave", "long_edges", "inserted_vertices", "passes")})
    timings["subremesh"] = time.perf_counter() - t
    return v, f


def _run_at_scale(run, scale, info):
    """One run at the given scale (1 when none is given): ``(scale, result)``."""
    used_scale = float(scale) if scale is not None else 1.0
    result = run(used_scale)
    info["scale_search"] = [{"scale": used_scale, "vertices": len(result["vertices"])}]
    info["scale_method"] = "given" if scale is not None else "default (1.0)"
    return used_scale, result


class _TargetSearch:
    """The scale that gives ``target`` vertices within ``tolerance``: an in-loop run from the
    area estimate, then (or only, ``strategy="search"``) fixed-scale secant runs, at most
    ``max_runs`` runs in all; every run is recorded in ``info["scale_search"]``."""

    def __init__(self, run, target: int, tolerance: float, max_runs: int, info: dict):
        self.run, self.target, self.tolerance, self.max_runs = run, target, tolerance, max_runs
        self.info = info
        self.attempts: list[dict] = []
        info["scale_search"] = self.attempts

    def reach(self, scale0: float, strategy: str, iterations: int):
        """``((scale, result), reached)``: the run closest to the target."""
        best = None
        if strategy == "inloop":
            best = self._inloop(scale0, iterations)
            if abs(len(best[1]["vertices"]) - self.target) <= self.tolerance * self.target:
                self.info["scale_method"] = ("in-loop: area estimate, rescaled towards the target "
                                             "after every iteration but the last")
                return best, True
            scale0 = best[0]
        found = _search_scale(self.run, scale0, self.target, self.tolerance,
                              self.max_runs - len(self.attempts), self.attempts, best)
        self.info["scale_method"] = ("secant search on log(vertices) vs log(scale) with "
                                     "fixed-scale runs" + (", after an in-loop run missed"
                                                           if strategy == "inloop" else ""))
        return found

    def _inloop(self, scale0: float, iterations: int):
        """One run whose scale is corrected towards the target after every iteration but the
        last, which settles the mesh: ``(scale, result)``."""
        result = self.run(scale0, target_vertices=self.target,
                          adjust_iterations=max(0, iterations - 1))
        self.attempts.append({"scale": float(result["scale"]),
                              "vertices": len(result["vertices"]), "inloop": True,
                              "scale_trace": list(result["scale_trace"])})
        return float(result["scale"]), result


def _finished(result, used_scale, reached, target_vertices, target_tolerance, info, timings,
              t_total):
    """The output arrays and ``info`` of the run that answers; a missed target is a
    :class:`SolverError` carrying that result (nothing computed is lost)."""
    info["scale"] = used_scale
    info["iterations"] = list(result["iterations"])
    info["stage_seconds"] = dict(result["seconds"])
    timings["total"] = time.perf_counter() - t_total
    out_v = np.asarray(result["vertices"], dtype=np.float64)
    out_f = np.asarray(result["faces"], dtype=np.int64)
    info["target_vertices"] = target_vertices
    info["target_reached"] = reached
    if not reached:
        err = SolverError(
            f"target of {target_vertices} vertices not reached within {target_tolerance:.0%} "
            f"after {len(info['scale_search'])} runs (closest: {len(out_v)} at scale "
            f"{used_scale:.4g})")
        err.result = (out_v, out_f, info)
        raise err
    return out_v, out_f, info
