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
import os
import threading
import time

import numpy as np

from ..errors import (InvalidInputError, MethodUnavailableError, OutputSizeError, SolverError,
                      TopologyError)
from ..mesh.checks import validate_mesh
from ..io import renumber
from .output_guard import OutputGuard, checked_cap
from .size_search import TOLERANCE, one_try, search_size

__all__ = ["remesh", "csf_field", "check_input", "VARIANTS", "SIZINGS"]

VARIANTS = ("paper", "authors-code")
#: Zero-area faces: twice the area at most this times the longest edge squared (as
#: mesh.checks.clean_mesh's ``area_eps``).
CLEAN_AREA_EPS = 1e-14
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


def check_input(vertices, faces, timings, merge: str = "safe", threads: int = 0):
    """Validate, clean and check manifoldness, as every method built on our engine does.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    timings : dict
        Receives ``validate_clean`` (seconds: validation, cleaning and the manifold check).
    merge : {"safe", "all", "none"}
        Vertices of identical coordinates: "safe" merges them except where merging would make
        the mesh non-manifold or inconsistently oriented (a valid input stays valid); "all"
        merges every one (before: a manifold input could be pinched); "none" merges none.
    threads : int
        Threads of the core's cleaning (<= 0: all cores); the result does not depend on it.

    Returns
    -------
    vertices : (n', 3) float64
        The validated input itself when cleaning changes nothing (no copy).
    faces : (m', 3) int32
    report : dict
        What cleaning changed: ``duplicate_vertices`` (merged), ``coincident_vertices_kept``
        (left apart), ``repeated_index_faces``, ``zero_area_faces``, ``duplicate_faces``,
        ``unreferenced_vertices``, and ``vertex_map`` (n,) int64, the cleaned index of every
        input vertex (-1 if dropped).

    Raises
    ------
    InvalidInputError
        Bad arrays (:func:`remeshbench.mesh.checks.validate_mesh`), a bad ``merge``, or no face
        left.
    TopologyError
        Non-manifold or inconsistently oriented after cleaning.
    """
    t = time.perf_counter()
    v, f = validate_mesh(vertices, faces)
    # the core's one-pass cleaning (cpp/validate.cpp): the decisions of mesh.checks.clean_mesh
    # (tests/test_input_cleaning_core.py), in a fraction of its time
    out = dict(_core().clean_and_check(v, f, area_eps=CLEAN_AREA_EPS, merge=merge,
                                       threads=int(threads or 0)))
    if "topology_error" in out:
        raise TopologyError(_in_input_numbering(out))
    out.pop("face_origin", None)
    if out.pop("changed"):
        f = out.pop("faces")
        v = out.pop("vertices") if "vertices" in out else v
        if len(f) == 0:
            raise InvalidInputError(f"all {len(faces)} faces are degenerate (repeated vertices or "
                                    "zero area)")
    else:
        out["vertex_map"] = np.arange(len(v), dtype=np.int64)
    timings["validate_clean"] = time.perf_counter() - t
    return v, f, out


def _in_input_numbering(cleaned: dict) -> str:
    """The core's topology message about the cleaned mesh, naming the caller's own vertices and
    faces (a merged vertex by its first copy, a face by its index before others were dropped)."""
    message = cleaned["topology_error"]
    if not cleaned.get("changed"):
        return message
    vertex_map, face_origin = cleaned["vertex_map"], cleaned["face_origin"]
    kept = np.flatnonzero(vertex_map >= 0)
    out_index, at = np.unique(vertex_map[kept], return_index=True)  # first input of each
    first = np.full(int(vertex_map.max()) + 1, -1, np.int64)
    first[out_index] = kept[at]
    return renumber(message, lambda j: (str(int(first[j])), None),
                    lambda k: (str(int(face_origin[k])), None))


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
              max_iter: int = 100, threads: int | None = None, smoothing: bool = True,
              merge_vertices: str = "safe") -> dict:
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
    merge_vertices : {"safe", "all", "none"}
        Which vertices of identical coordinates the cleaning merges (:func:`check_input`).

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
    v, f, report = check_input(vertices, faces, timings, merge_vertices, threads or 0)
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


def _initial_scale(area_density, target, variant):
    """Scale whose predicted vertex count is ``target`` (area estimate, spec "Target control");
    ``area_density`` is sum(area_v / L_v^2) at scale 1 (the output guard's, computed once)."""
    return math.sqrt(_EQUILIBRIUM_DENSITY[variant] * 2.0 / math.sqrt(3.0) * area_density / target)


def remesh(vertices, faces, *, variant: str = "paper", sizing=None, target_vertices=None,
           scale=None, iterations: int = 5, k: int = 5, factors=DEFAULT_FACTORS,
           mu: float = 0.5, tol: float = 0.005, max_iter: int = 100, subremesh="auto",
           threads: int | None = None, target_tolerance: float = TOLERANCE,
           max_scale_runs: int | None = None, target_strategy: str = "inloop",
           smoothing: bool = True, window=None, merge_vertices: str = "safe",
           max_vertices: int | None = None):
    """Adaptively isotropic remeshing guided by the curvature smoothed field.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        A triangle mesh: edge- and vertex-manifold, consistently oriented; open boundaries and
        several components are fine. Duplicate vertices, degenerate and duplicate faces are
        cleaned (counts in ``info["cleaning"]``); a valid input stays valid (``merge_vertices``).
    variant : {"paper", "authors-code"}
    sizing : None, {"csf", "uniform", "dunyach"} or (n,) float
        Sizing field (module docstring). None is the CSF.
    target_vertices : int, optional
        Search ``scale`` for this many vertices with the shared size search
        (:func:`remeshbench.methods.size_search.search_size`, docs/protocol.md): accepted inside
        ``window``, aiming at ``target_tolerance``.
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
        What the search aims at: it stops once the count is within this relative distance of
        ``target_vertices`` (default 5 %, the protocol's).
    max_scale_runs : int, optional
        Cap on remeshing runs of the scale search (default the protocol's
        :data:`~remeshbench.methods.size_search.MAX_TRIES`, as for every searched method).
    target_strategy : {"inloop", "search"}
        How the search's first try is made. "inloop" (default): one run from the area estimate
        whose scale is corrected after every iteration but the last by sqrt(count / target), so
        the last iteration settles at the corrected density; it is kept when it lands inside the
        window, and fixed-scale runs follow only if it does not. "search": fixed-scale runs only,
        so the result is exactly ``remesh(scale=info["scale"])``.
    window : (float, float), optional
        Accepted counts as fractions of ``target_vertices`` (default: the window of
        :func:`~remeshbench.methods.size_search.search_window`, else the paper's [0.9, 1.3]).
    smoothing : bool
        CSF sizing only: False takes the classes on the raw Eq. 1 field (no Eqs. 2-4), see
        :func:`csf_field`. The ablation behind method ``csf-nosmooth``; other sizings ignore it.
    merge_vertices : {"safe", "all", "none"}
        Vertices of identical coordinates: "safe" (default) merges them except at the groups
        where merging would make the mesh non-manifold or inconsistently oriented, so a valid
        input is never pinched; "all" merges every one (the behaviour before); "none" merges
        none. Counts in ``info["cleaning"]`` (``duplicate_vertices`` merged,
        ``coincident_vertices_kept`` left apart).
    max_vertices : int, optional
        Cap on the run's size (:mod:`.output_guard`): a run whose vertex count, estimated from
        the sizing, exceeds it is refused before it starts, and the engine stops a run the moment
        its mesh passes it. Default max(200,000, 50 x the input's vertices). The estimate is in
        ``info["output_estimate"]``.

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int64
    info : dict
        ``seconds`` per stage and ``total``; ``cleaning``; ``subremesh`` (whether it ran and what
        it inserted); ``field`` (convergence ``trace``, ``thresholds``, ``class_counts``, ...);
        ``iterations`` (operation counts per iteration); ``scale`` (the scale the kept run
        ended at), ``scale_method`` and ``size_search`` (every try, as for every searched
        method; ``final_seconds`` is one run at the kept scale, the shared setup included);
        ``variant``, ``sizing``, ``threads``.

    Raises
    ------
    InvalidInputError
        Bad arrays or parameters (names the problem and where).
    TopologyError
        Non-manifold or inconsistently oriented input (names the edge or vertex).
    OutputSizeError
        The estimated output exceeds ``max_vertices``, or a run passed it (an
        :class:`InvalidInputError`; states the estimate and the cap).
    SolverError
        No run inside the window within ``max_scale_runs``; the closest result so far is
        attached as ``error.result`` = (vertices, faces, info), nothing computed is lost.
    """
    t_total = time.perf_counter()
    factors = _check_remesh_args(variant, k, factors, mu, tol, max_iter, iterations,
                                 target_vertices, scale, target_strategy, subremesh)
    threads, core, timings = int(threads or 0), _core(), {}
    info: dict = {"variant": variant, "sizing": sizing if isinstance(sizing, str) or sizing is None
                  else "array", "threads": threads, "smoothing": bool(smoothing),
                  "seconds": timings}
    v, f, report = check_input(vertices, faces, timings, merge_vertices, threads)
    info["cleaning"] = {key: val for key, val in report.items() if key != "vertex_map"}
    n_input = len(v)
    v, f = _subremeshed(core, v, f, sizing, subremesh, variant, threads, info, timings)

    lengths, remesher = _sizing_and_remesher(
        core, v, f, threads, timings,
        lambda: _sizing(core, v, f, sizing, variant, (k, factors, mu, tol, max_iter), threads,
                        info, smoothing=bool(smoothing)),
        dict(variant=variant, iterations=int(iterations), threads=threads,
             max_vertices=checked_cap(max_vertices, n_input)))
    t = time.perf_counter()
    guard = OutputGuard(v, f, lengths, _EQUILIBRIUM_DENSITY[variant] * 2.0 / math.sqrt(3.0),
                        max_vertices, n_input)
    run = _guarded_run(remesher, guard, target_vertices, info)
    timings["build"] += time.perf_counter() - t

    t = time.perf_counter()
    setup_seconds = t - t_total  # checks, sub-remeshing, field and sizing: shared by every try
    runs = _ScaleRuns(run, int(iterations), target_vertices)
    if target_vertices is None:
        found = runs.given(scale, setup_seconds)
    else:
        found = runs.search(_initial_scale(guard.area_density, int(target_vertices), variant),
                            target_strategy, target_tolerance, max_scale_runs, window,
                            setup_seconds)
    timings["remesh"] = time.perf_counter() - t
    return _finished(found, target_vertices, info, timings, t_total)


def _cores(threads: int) -> int:
    """The worker threads ``threads`` stands for (0: every core the process may use)."""
    if threads > 0:
        return threads
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        return os.cpu_count() or 1


def _sizing_and_remesher(core, v, f, threads, timings, sizing_fn, params):
    """The per-vertex sizing (``sizing_fn()``) and the engine built on (v, f) with ``params``.

    The engine's structures (halfedge mesh, AABB tree, face normals) do not depend on the sizing,
    so with two cores or more they are built while the sizing (the CSF field: most of it) is
    computed on a second thread -- both in the core with the GIL released -- and the sizing is
    set once both are done: the same engine, so the same results, as building it after the
    sizing (docs/remesher.md, "Pre-loop overlap"; there the AABB tree is built beside the first
    run instead, so its time is in ``remesh``). An error of the sizing is raised first, as when
    it ran first. ``timings``: ``sizing`` (the sizing's own seconds) and ``build`` (the
    engine's; the two overlap when parallel)."""
    if _cores(threads) < 2:
        t = time.perf_counter()
        lengths = sizing_fn()
        timings["sizing"] = time.perf_counter() - t
        t = time.perf_counter()
        remesher = core.Remesher(v, f, lengths, **params)
        timings["build"] = time.perf_counter() - t
        return lengths, remesher
    box: dict = {}

    def sizing_thread():
        t0 = time.perf_counter()
        try:
            box["lengths"] = sizing_fn()
        except BaseException as exc:  # re-raised in the caller's thread
            box["error"] = exc
        box["seconds"] = time.perf_counter() - t0

    worker = threading.Thread(target=sizing_thread, name="csf-sizing", daemon=True)
    worker.start()
    t = time.perf_counter()
    try:
        remesher = core.Remesher(v, f, None, **params)
    except BaseException:
        worker.join()
        if "error" in box:
            raise box["error"] from None
        raise
    timings["build"] = time.perf_counter() - t
    worker.join()
    timings["sizing"] = box["seconds"]
    if "error" in box:
        raise box["error"]
    lengths = box["lengths"]
    t = time.perf_counter()
    remesher.set_sizing(lengths)
    timings["build"] += time.perf_counter() - t
    return lengths, remesher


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
    info["subremesh"] = {"ran": False}
    if subremesh is not False and user_lengths:
        if subremesh is True or core.has_long_edges(v, f, 2.0):
            raise InvalidInputError("a per-vertex sizing array refers to the input vertices; "
                                    "pass subremesh=False to use it on a mesh with long edges")
    elif subremesh is not False:
        # "auto": the trigger (some edge > 2 x the mean edge) in the core's own walk over the
        # edges, so a mesh without long edges costs that walk alone
        sub = core.subremesh(v, f, variant=variant, ratio=2.0, max_passes=8,
                             only_if_longer=2.0 if subremesh == "auto" else 0.0)
        if sub["ran"]:
            v = np.ascontiguousarray(sub["vertices"], dtype=np.float64)
            f = np.ascontiguousarray(sub["faces"], dtype=np.int32)
            info["subremesh"] = {"ran": True, **{key: sub[key] for key in
                                 ("e_ave", "long_edges", "inserted_vertices", "passes")}}
    timings["subremesh"] = time.perf_counter() - t
    return v, f


class _ScaleRuns:
    """Runs of the built remesher at a global scale, in the shape the shared size search takes
    (``(vertices, faces, info)``, the core's result in ``info["result"]``)."""

    def __init__(self, run, iterations: int, target):
        # run: the remesher's run behind the output-size guard (_guarded_run)
        self.run, self.iterations, self.target = run, iterations, target

    def fixed(self, scale: float):
        """One run at ``scale`` throughout."""
        result = self.run(float(scale))
        return result["vertices"], result["faces"], {"result": result, "scale": float(scale),
                                                     "scale_method": "fixed"}

    def inloop(self, scale: float):
        """One run from ``scale`` corrected towards the target after every iteration but the
        last, which settles the mesh: the search's aimed first try (``settled``: the last
        iteration's scale)."""
        result = self.run(float(scale), target_vertices=int(self.target),
                          adjust_iterations=max(0, self.iterations - 1))
        settled = float(result["scale"])
        info = {"result": result, "scale": settled, "scale_trace": list(result["scale_trace"]),
                "scale_method": "in-loop: area estimate, rescaled towards the target after "
                                "every iteration but the last"}
        return result["vertices"], result["faces"], info, settled

    def given(self, scale, setup_seconds: float):
        """One run at the given scale (1 when none is given), recorded as a one-try search."""
        used = float(scale) if scale is not None else 1.0
        t = time.perf_counter()
        v, f, info = self.fixed(used)
        seconds = time.perf_counter() - t
        info["scale_method"] = "given" if scale is not None else "default (1.0)"
        info["size_search"] = {"knob": "scale", "tries": one_try(used, len(v), seconds),
                               "final": used, "final_seconds": setup_seconds + seconds,
                               "setup_seconds": setup_seconds,
                               "search_seconds": setup_seconds + seconds,
                               "stopped": info["scale_method"]}
        return v, f, info, True

    def search(self, start: float, strategy: str, tolerance: float, max_runs, window,
               setup_seconds: float):
        """The shared size search of ``scale`` (:func:`~.size_search.search_size`), csf's
        in-loop run as its first try unless ``strategy == "search"``."""
        try:
            v, f, info = search_size(
                self.fixed, knob="scale", start=start, target=int(self.target), slope=-2.0,
                max_tries=max_runs, tolerance=tolerance, window=window,
                first_run=self.inloop if strategy == "inloop" else None,
                setup_seconds=setup_seconds)
        except SolverError as err:
            if getattr(err, "result", None) is None:
                raise
            v, f, info = err.result
            info["target_error"] = str(err)
            return v, f, info, False
        return v, f, info, True


def _guarded_run(remesher, guard, target, info):
    """``remesher.run`` behind the output-size guard (:mod:`.output_guard`): a target past the
    cap is refused at once, every run first checks its scale's estimate (the last goes to
    ``info["output_estimate"]``), and a run the engine stops at the cap says the estimate too."""
    if target is not None:
        guard.check_target(int(target))

    def run(scale, *args, **kwargs):
        info["output_estimate"] = guard.check(scale)
        try:
            return remesher.run(scale, *args, **kwargs)
        except OutputSizeError as err:
            raise guard.stopped(err, scale) from None
    return run


def _finished(found, target_vertices, info, timings, t_total):
    """The output arrays and ``info`` of the run that answers; a count outside the window is a
    :class:`SolverError` carrying that result (nothing computed is lost)."""
    _, _, kept, reached = found
    result = kept["result"]
    info["scale"] = kept["scale"]
    info["scale_method"] = kept["scale_method"]
    if "scale_trace" in kept:
        info["scale_trace"] = kept["scale_trace"]
    info["size_search"] = kept["size_search"]
    info["iterations"] = list(result["iterations"])
    info["stage_seconds"] = dict(result["seconds"])
    timings["total"] = time.perf_counter() - t_total
    out_v = np.asarray(result["vertices"], dtype=np.float64)
    out_f = np.asarray(result["faces"], dtype=np.int64)
    info["target_vertices"] = target_vertices
    info["target_reached"] = reached
    if not reached:
        err = SolverError(f"target of {target_vertices} vertices: {kept['target_error']}")
        err.result = (out_v, out_f, info)
        raise err
    return out_v, out_f, info
