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
  (:data:`VALIDITY`, from :func:`remeshbench.metrics.evaluate`: manifold, consistently oriented,
  no degenerate or duplicate face) and, optional, ``topology kept``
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
            ("degenerate_faces", 0, "degenerate faces"), ("duplicate_faces", 0, "duplicate faces"),
            # a plug-in's output is used as a surface: faces wound against their neighbours
            # break normals, shading and every consumer that walks the half-edges
            ("orientation_errors", 0, "edges whose two faces are wound against each other"))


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
    check = _Checklist(ref, params, timeout, memory_mb, progress)
    names = list(meshes) if meshes is not None else list(MESHES)
    later = ([f"{what} on {m}" for m in names for what in ("runs", "target window", "valid output")]
             + ["deterministic", "rejects NaN vertices", "rejects out-of-range faces"])
    why_not = check.identity()
    if why_not:
        for name in later:
            check.add(name, "skip", why_not)
        return check.items
    first = None
    for label in names:
        mesh_run = check.on_mesh(label)
        first = first or mesh_run
    if first is None:  # no mesh asked for: the bad inputs are made from the sphere
        vertices, faces = procedural.make(*MESHES["sphere"])
        first = (vertices, faces, len(vertices) // 2, None)
    check.determinism(*first, names[0] if names else "")
    for name, bad_v, bad_f in _bad_inputs(first[0], first[1]):
        check.bad_input(name, bad_v, bad_f, first[2])
    return check.items


class _Checklist:
    """The items of one :func:`check_method` call, and the isolated runs behind them."""

    def __init__(self, ref, params, timeout, memory_mb, progress):
        self.ref, self.params, self.timeout, self.memory_mb = ref, params, timeout, memory_mb
        self.progress = progress
        self.items: list[CheckItem] = []

    def add(self, name, status, detail="", required=True) -> CheckItem:
        item = CheckItem(name, status, detail, required)
        self.items.append(item)
        if self.progress:
            self.progress(item)
        return item

    def run(self, vertices, faces, target):
        return run_isolated(self.ref, vertices, faces, params=self.params,
                            target_vertices=target, timeout=self.timeout,
                            memory_mb=self.memory_mb)

    def identity(self) -> str:
        """``found``, ``available`` and ``version``; "" when the runs can follow, else why not."""
        try:
            info, cls = resolve(self.ref)
        except Exception as exc:  # anything an import can raise: reported, not a traceback
            self.add("found", "fail", f"{type(exc).__name__}: {exc}")
            self.add("available", "skip", "not found")
            return "not found"
        self.add("found", "pass", f"{info.entry} ({info.family})")
        try:
            ok, why = is_available(self.ref)  # reads the class's own available(), as a run does
        except Exception as exc:
            ok, why = False, f"available() raised {type(exc).__name__}: {exc}"
        self.add("available", "pass" if ok else "fail", why or "yes")
        try:
            version = _call_or_value(cls, "version")
        except Exception as exc:
            version = None
            why_version = f"version() raised {type(exc).__name__}: {exc}"
        else:
            why_version = ("no version attribute (a run records the version of the installed "
                           "distribution instead, if any)")
        self.add("version", "pass" if isinstance(version, str) and version else "fail",
                 str(version) if isinstance(version, str) and version else why_version,
                 required=False)
        return "" if ok else "unavailable"

    def on_mesh(self, label):
        """``runs``, ``target window``, ``valid output`` and ``topology kept`` on one mesh of
        :data:`MESHES`; returns ``(vertices, faces, target, run)``."""
        generator, size = MESHES[label]
        vertices, faces = procedural.make(generator, size)
        target = len(vertices) // 2
        run = self.run(vertices, faces, target)
        has_mesh = run.vertices is not None
        if run.status == Status.INVALID_OUTPUT:  # the worker checked the output and refused it
            self.add(f"runs on {label}", "pass", "ran; returned an invalid mesh")
            self.add(f"target window on {label}", "skip", "no usable output")
            self.add(f"valid output on {label}", "fail", _run_detail(run))
            return vertices, faces, target, run
        self.add(f"runs on {label}", "pass" if run.status in VALUE_STATUSES else "fail",
                 f"{_run_detail(run)} in {run.seconds:.2f} s" if has_mesh else _run_detail(run))
        if not has_mesh:
            self.add(f"target window on {label}", "skip", "no output")
            self.add(f"valid output on {label}", "skip", "no output")
            return vertices, faces, target, run
        problems, row = _validity_problems(Reference((vertices, faces)), run.vertices,
                                           run.faces, target)
        n = len(run.vertices)
        lo, hi = WINDOW
        self.add(f"target window on {label}", "pass" if lo * target <= n <= hi * target else "fail",
                 f"{n} vertices for {target} asked (window {int(lo * target)}-{int(hi * target)})")
        self.add(f"valid output on {label}", "fail" if problems else "pass",
                 ", ".join(problems) or f"{len(run.faces)} faces, manifold, finite")
        if row:
            kept = row.get("euler_kept")
            self.add(f"topology kept on {label}", "pass" if kept else "fail",
                     f"Euler characteristic {row.get('euler'):.0f} "
                     f"(input {row.get('euler_original'):.0f})", required=False)
        return vertices, faces, target, run

    def determinism(self, vertices, faces, target, run, label) -> None:
        """``deterministic``: a second run on the first mesh gives the same mesh."""
        if run is None or run.vertices is None:
            self.add("deterministic", "skip", "no output to repeat")
            return
        second = self.run(vertices, faces, target)
        same, why = _same_output(run, second) if second.vertices is not None else (
            False, f"second run: {_run_detail(second)}")
        self.add("deterministic", "pass" if same else "fail", f"{why} (second run on {label})")

    def bad_input(self, name, bad_v, bad_f, target) -> None:
        """``rejects ...``: a clean error, or a finite, indexable mesh; never garbage or a crash."""
        t = time.perf_counter()
        run = self.run(bad_v, bad_f, target)
        if run.status == Status.EXCEPTION and run.error.strip():
            self.add(name, "pass", "clean error: " + run.error.strip().splitlines()[0][:160])
        elif run.status in VALUE_STATUSES:
            problem = _garbage(run.vertices, run.faces)
            self.add(name, "fail" if problem else "pass",
                     f"accepted the bad input and returned garbage: {problem}" if problem
                     else "accepted the bad input and returned a finite, indexable mesh")
        elif run.status == Status.INVALID_OUTPUT:
            self.add(name, "fail", f"accepted the bad input and returned garbage: {run.error}")
        else:
            self.add(name, "fail", f"{_run_detail(run)} after {time.perf_counter() - t:.1f} s "
                                   "(expected a clean error)")


def _garbage(vertices, faces) -> str:
    """Why an output is not a finite, indexable mesh ("" when it is)."""
    problem = _shape_problem(vertices, faces)
    if problem:
        return problem
    if not np.isfinite(vertices).all():
        return "non-finite vertices in the output"
    if faces.min() < 0 or faces.max() >= len(vertices):
        return "face indices out of range in the output"
    return ""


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
