"""Conformance check of a method (``remeshbench check-method``): is it wired correctly?

A harness tool: it runs the method as the runner does (isolated, evaluated by the metrics), so
it lives with the harness, above the methods it checks.

A checklist, each item ``pass``, ``fail`` or ``skip`` (an earlier item it depends on failed):

- ``found``: the name resolves (built-in, entry point of group ``remeshbench.methods``, or a direct
  ``module:Class`` reference) and the class imports;
- ``available``: its declared requirements import (and its ``available()`` says yes, if it has one);
- ``version`` (optional): it reports a version, which every stored result names;
- per mesh of :data:`MESHES` (sphere, open patch, genus 3, CAD part), each run isolated
  (:func:`remeshbench.bench.isolation.run_isolated`): ``runs`` (no exception, crash, timeout),
  ``target window`` ([0.9 N, 1.3 N] vertices for N asked, the paper's window), ``valid output``
  (:data:`VALIDITY`, from :func:`remeshbench.metrics.evaluate`) and, optional, ``topology kept``
  (same Euler characteristic as the input);
- ``deterministic``: a second run on the first mesh (the sphere) with the same parameters (and so the same seed)
  gives the same mesh (vertices within 1e-9 of the bounding-box diagonal, identical faces);
- ``rejects NaN vertices`` / ``rejects out-of-range faces``: a bad input gives a clean error (the
  method raises, with a message) or a valid mesh, never a crash, a hang or garbage.

Every item is required unless marked optional; the check passes when every required item passes.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..datasets import procedural
from ..methods.registry import adapter_class, get_info, is_available
from ..methods.size_search import WINDOW
from ..metrics import Reference, evaluate
from ..results import VALUE_STATUSES, Status
from .isolation import run_isolated

__all__ = ["CheckItem", "MESHES", "VALIDITY", "check_method", "resolve", "render_checklist",
           "passed", "WINDOW"]

#: Checklist label -> (procedural generator, input vertices). Targets are half the input.
MESHES = {"sphere": ("sphere", 2000), "open patch": ("open_patch", 2000),
          "genus-3": ("genus3", 3000), "CAD part": ("cad_gear", 2000)}
#: (metric, what it must be, description): the validity fields a usable remesh must satisfy.
VALIDITY = (("nan_vertices", 0, "non-finite vertices"), ("bad_index_faces", 0, "faces out of range"),
            ("nonmanifold_edges", 0, "non-manifold edges"),
            ("nonmanifold_vertices", 0, "non-manifold vertices"),
            ("degenerate_faces", 0, "degenerate faces"), ("duplicate_faces", 0, "duplicate faces"))


@dataclasses.dataclass
class CheckItem:
    """One line of the checklist."""

    name: str
    status: str  # pass / fail / skip
    detail: str = ""
    required: bool = True


def _call_or_value(obj, attribute):
    value = getattr(obj, attribute, None)
    if callable(value):
        try:
            return value()
        except TypeError:  # an instance method: needs an instance
            return getattr(obj(), attribute)()
    return value


def resolve(ref: str):
    """``(MethodInfo, class)`` of a registry name, entry-point name or ``module:Class``.

    Raises
    ------
    InvalidInputError
        Unknown name.
    ImportError, AttributeError
        The module or class does not import.
    """
    info = get_info(ref)
    return info, adapter_class(info)


def _shape_problem(vertices, faces) -> str:
    if vertices is None or faces is None:
        return "no output mesh"
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        return f"vertices have shape {vertices.shape}, expected (n, 3)"
    if faces.ndim != 2 or faces.shape[1] != 3:
        return f"faces have shape {faces.shape}, expected (m, 3)"
    if len(faces) == 0:
        return "no faces"
    return ""


def _validity_problems(reference, vertices, faces, target) -> tuple[list[str], dict]:
    problem = _shape_problem(vertices, faces)
    if problem:
        return [problem], {}
    row = evaluate(reference, (vertices, faces), samples=2000, target_vertices=target)
    problems = [f"{row.get(name)} {what}" for name, limit, what in VALIDITY
                if not (row.get(name) is not None and row.get(name) <= limit)]
    return problems, row


def _same_output(a, b) -> tuple[bool, str]:
    if a.vertices is None or b.vertices is None:
        return False, "no output to compare"
    if a.vertices.shape != b.vertices.shape or a.faces.shape != b.faces.shape:
        return False, (f"{len(a.vertices)} vs {len(b.vertices)} vertices, "
                       f"{len(a.faces)} vs {len(b.faces)} faces")
    if not np.array_equal(a.faces, b.faces):
        return False, f"{int((a.faces != b.faces).any(axis=1).sum())} faces differ"
    finite = np.isfinite(a.vertices).all() and np.isfinite(b.vertices).all()
    diag = float(np.linalg.norm(np.ptp(a.vertices, axis=0))) if finite and len(a.vertices) else 1.0
    gap = float(np.abs(a.vertices - b.vertices).max()) if finite and len(a.vertices) else 0.0
    if not finite and not np.array_equal(a.vertices, b.vertices, equal_nan=True):
        return False, "non-finite vertices differ"
    if gap > 1e-9 * diag:
        return False, f"vertices differ by up to {gap:.3g} ({gap / diag:.3g} of the diagonal)"
    return True, "identical" if gap == 0 else f"vertices within {gap:.2g}"


def _bad_inputs(vertices, faces):
    nan_v = np.array(vertices, dtype=np.float64, copy=True)
    nan_v[len(nan_v) // 3] = np.nan
    bad_f = np.array(faces, dtype=np.int64, copy=True)
    bad_f[len(bad_f) // 2, 1] = len(vertices) + 1000
    return (("rejects NaN vertices", nan_v, faces), ("rejects out-of-range faces", vertices, bad_f))


def _run_detail(run) -> str:
    return f"{run.status}: {(run.error or '').strip().splitlines()[0][:160]}" if run.error else run.status


def check_method(ref: str, *, params: dict | None = None, meshes=None, timeout: float = 120.0,
                 memory_mb: int | None = None, progress=None) -> list[CheckItem]:
    """Run the conformance checklist on method ``ref``.

    Parameters
    ----------
    ref : str
        Registry name, entry-point name or ``"module:Class"``.
    params : dict, optional
        Adapter parameters for every run (e.g. ``{"seed": 1}``).
    meshes : iterable of str, optional
        Keys of :data:`MESHES` to run on (default: all four).
    timeout, memory_mb
        Limits per isolated run.
    progress : callable, optional
        Called with each finished item.

    Returns
    -------
    list of CheckItem
    """
    items: list[CheckItem] = []

    def add(name, status, detail="", required=True):
        item = CheckItem(name, status, detail, required)
        items.append(item)
        if progress:
            progress(item)
        return item

    names = list(meshes) if meshes is not None else list(MESHES)
    later = ([f"{what} on {m}" for m in names for what in ("runs", "target window", "valid output")]
             + ["deterministic", "rejects NaN vertices", "rejects out-of-range faces"])
    try:
        info, cls = resolve(ref)
    except Exception as exc:  # anything an import can raise: reported, not a traceback
        add("found", "fail", f"{type(exc).__name__}: {exc}")
        add("available", "skip", "not found")
        for name in later:
            add(name, "skip", "not found")
        return items
    add("found", "pass", f"{info.entry} ({info.family})")
    try:
        ok, why = is_available(ref)  # also reads the class's own available(), as a run does
    except Exception as exc:
        ok, why = False, f"available() raised {type(exc).__name__}: {exc}"
    add("available", "pass" if ok else "fail", why or "yes")
    try:
        version = _call_or_value(cls, "version")
    except Exception as exc:
        version = None
        why_version = f"version() raised {type(exc).__name__}: {exc}"
    else:
        why_version = ("no version attribute (a run records the version of the installed "
                       "distribution instead, if any)")
    add("version", "pass" if isinstance(version, str) and version else "fail",
        str(version) if isinstance(version, str) and version else why_version, required=False)
    if not ok:
        for name in later:
            add(name, "skip", "unavailable")
        return items

    first = None
    for label in names:
        generator, size = MESHES[label]
        vertices, faces = procedural.make(generator, size)
        target = len(vertices) // 2
        run = run_isolated(ref, vertices, faces, params=params, target_vertices=target,
                           timeout=timeout, memory_mb=memory_mb)
        if first is None:
            first = (vertices, faces, target, run)
        has_mesh = run.vertices is not None
        if run.status == Status.INVALID_OUTPUT:  # the worker checked the output and refused it
            add(f"runs on {label}", "pass", "ran; returned an invalid mesh")
            add(f"target window on {label}", "skip", "no usable output")
            add(f"valid output on {label}", "fail", _run_detail(run))
            continue
        add(f"runs on {label}", "pass" if run.status in VALUE_STATUSES else "fail",
            f"{_run_detail(run)} in {run.seconds:.2f} s" if has_mesh else _run_detail(run))
        if not has_mesh:
            add(f"target window on {label}", "skip", "no output")
            add(f"valid output on {label}", "skip", "no output")
            continue
        problems, row = _validity_problems(Reference((vertices, faces)), run.vertices, run.faces,
                                           target)
        n = len(run.vertices)
        lo, hi = WINDOW
        add(f"target window on {label}", "pass" if lo * target <= n <= hi * target else "fail",
            f"{n} vertices for {target} asked (window {int(lo * target)}-{int(hi * target)})")
        add(f"valid output on {label}", "fail" if problems else "pass",
            ", ".join(problems) or f"{len(run.faces)} faces, manifold, finite")
        if row:
            kept = row.get("euler_kept")
            add(f"topology kept on {label}", "pass" if kept else "fail",
                f"Euler characteristic {row.get('euler'):.0f} (input {row.get('euler_original'):.0f})",
                required=False)

    if first is None:  # no mesh asked for: the bad inputs are made from the sphere
        vertices, faces = procedural.make(*MESHES["sphere"])
        target = len(vertices) // 2
    else:
        vertices, faces, target, run = first
    if first is None or run.vertices is None:
        add("deterministic", "skip", "no output to repeat")
    else:
        second = run_isolated(ref, vertices, faces, params=params, target_vertices=target,
                              timeout=timeout, memory_mb=memory_mb)
        same, why = _same_output(run, second) if second.vertices is not None else (
            False, f"second run: {_run_detail(second)}")
        add("deterministic", "pass" if same else "fail", f"{why} (second run on {names[0]})")

    for name, bad_v, bad_f in _bad_inputs(vertices, faces):
        t = time.perf_counter()
        run = run_isolated(ref, bad_v, bad_f, params=params, target_vertices=target,
                           timeout=timeout, memory_mb=memory_mb)
        if run.status == Status.EXCEPTION and run.error.strip():
            add(name, "pass", "clean error: " + run.error.strip().splitlines()[0][:160])
        elif run.status in VALUE_STATUSES:
            problem = _shape_problem(run.vertices, run.faces)
            if not problem:
                v, f = run.vertices, run.faces
                if not np.isfinite(v).all():
                    problem = "non-finite vertices in the output"
                elif f.min() < 0 or f.max() >= len(v):
                    problem = "face indices out of range in the output"
            add(name, "fail" if problem else "pass",
                f"accepted the bad input and returned garbage: {problem}" if problem
                else "accepted the bad input and returned a finite, indexable mesh")
        elif run.status == Status.INVALID_OUTPUT:
            add(name, "fail", f"accepted the bad input and returned garbage: {run.error}")
        else:
            add(name, "fail", f"{_run_detail(run)} after {time.perf_counter() - t:.1f} s "
                              "(expected a clean error)")
    return items


def passed(items) -> bool:
    """True when every required item passes."""
    return all(item.status == "pass" for item in items if item.required)


def render_checklist(ref: str, items) -> str:
    """The checklist as text: one line per item, then the verdict."""
    width = max(len(i.name) for i in items) + 2
    lines = [f"check-method {ref}"]
    for item in items:
        tag = item.status + ("" if item.required else ", optional")
        lines.append(f"  [{tag:>14s}] {item.name:{width}s}{item.detail}")
    required = [i for i in items if i.required]
    counts = {s: sum(i.status == s for i in required) for s in ("pass", "fail", "skip")}
    verdict = "PASS" if passed(items) else "FAIL"
    lines.append(f"{verdict}: {counts['pass']} of {len(required)} required items pass, "
                 f"{counts['fail']} fail, {counts['skip']} skipped")
    return "\n".join(lines) + "\n"
