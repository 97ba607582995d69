"""Run directories for the report tests, written with store.RunWriter.

- :func:`handmade_run`: records with chosen numbers (a paper model, a failure, missing methods,
  timing repeats), so the tables' bold, Nan, footnotes and paper values can be checked exactly;
- :func:`real_run`: a small real run (actual ``run_isolated`` + ``evaluate(details=True)``
  results on two tiny procedural meshes, csf and isotropic-ours, and a timing group on two
  sizes), built once per test session.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

from remeshbench.results import RunWriter, task_key

_META = {"spec": {"name": "report-test"}, "started": "2026-12-16T12:00:00Z",
         "finished": "2026-12-16T12:05:00Z", "tasks_total": 0, "notes": [],
         "environment": {"python": "3.11", "cpu": "test cpu", "cores": 2,
                         "packages": {"remeshbench": "0.1.0"}}}


def _record(group, suite, mesh, method, status="ok", **values):
    record = {"group": group, "suite": suite, "mesh": mesh, "method": method,
              "method_version": "1", "params": {}, "repeat": values.pop("repeat", 0), "seed": 0,
              "status": status, "mesh_vertices": values.pop("mesh_vertices", 20000),
              "target_vertices": values.pop("target_vertices", 10000)}
    record["task_key"] = task_key(method, "1", {}, f"{suite}/{mesh}",
                                  record["target_vertices"], record["repeat"], 0)
    record.update(values)
    return record


def _quality(hd_abs, md_abs, q_avg, q_min, **extra):
    # the diagonal-relative and vertex columns get other numbers on purpose, so a table that
    # reads the wrong column shows the wrong number
    return {"Hd_abs": hd_abs, "Md_abs": md_abs, "Hd": hd_abs / 2.0, "Md": md_abs / 2.0,
            "Hd_vertex_abs": hd_abs / 10.0, "Md_vertex_abs": md_abs / 10.0,
            "Q_avg": q_avg, "Q_min": q_min, "vertices": 10000, **extra}


def handmade_run(path) -> Path:
    """A run with: ``hand`` (a paper SHREC model) and ``blob`` (not in the paper) in suite
    ``paper-shrec``; ``airplane_0001`` in ``modelnet-standin``; ``knot`` in suite ``builtin``
    marked stand-in in its meta; csf and adaptive-dunyach everywhere, particle crashing on hand
    and absent elsewhere, cvt-lloyd and delaunay-gpu never run; csf / csf-1thread timing
    repeats at 5k -> 1k."""
    path = Path(path)
    writer = RunWriter(path)
    meshes = {"hand": {"vertices": 20470}, "blob": {"vertices": 5000},
              "airplane_0001": {"vertices": 9000}, "knot": {"vertices": 3000, "standin": True}}
    writer.write_meta({**_META, "meshes": meshes, "mesh_failures": [
        {"id": "broken.obj", "reason": "truncated file"}]})
    q = "quality"
    rows = [
        _record(q, "paper-shrec", "hand", "csf", **_quality(0.005, 0.0003, 0.880, 0.500,
                                                              share_obtuse=0.01,
                                                              monotone_share=0.9)),
        _record(q, "paper-shrec", "hand", "adaptive-dunyach",
                **_quality(0.007, 0.0001, 0.850, 0.520, share_obtuse=0.03, monotone_share=0.7)),
        _record(q, "paper-shrec", "hand", "particle", status="crash",
                error="killed by signal 11 (SIGSEGV)"),
        _record(q, "paper-shrec", "blob", "delaunay-gpu", status="unavailable",
                error="no implementation here (needs a GPU)"),
        _record(q, "paper-shrec", "blob", "csf", **_quality(0.004, 0.0002, 0.870, 0.450,
                                                              share_obtuse=0.02,
                                                              monotone_share=0.8)),
        _record(q, "paper-shrec", "blob", "adaptive-dunyach",
                **_quality(0.003, 0.0004, 0.860, 0.400, share_obtuse=0.01,
                           monotone_share=0.6)),
        _record(q, "modelnet-standin", "airplane_0001", "csf",
                **_quality(0.010, 0.0010, 0.800, 0.300)),
        _record(q, "modelnet-standin", "airplane_0001", "adaptive-dunyach",
                status="target_not_reached", **_quality(0.020, 0.0020, 0.750, 0.200)),
        _record(q, "builtin", "knot", "csf", **_quality(0.002, 0.0001, 0.900, 0.600)),
    ]
    for repeat, seconds in enumerate((0.30, 0.20, 0.40)):
        rows.append(_record("timing", "scaling", "sphere-5k", "csf", seconds=seconds,
                            repeat=repeat, mesh_vertices=5002, target_vertices=1000))
        rows.append(_record("timing", "scaling", "sphere-5k", "csf-1thread",
                            seconds=seconds * 2, repeat=repeat, mesh_vertices=5002,
                            target_vertices=1000))
    rows.append(_record("timing", "scaling", "sphere-50k", "csf", status="timeout",
                        error="no result after 600 s; killed", mesh_vertices=50000,
                        target_vertices=1000))
    for row in rows:
        writer.append(row)
    return path


_REAL: dict = {}


def real_run() -> Path:
    """The small real run (built on first use, then shared by every test of the session)."""
    if "path" in _REAL:
        return _REAL["path"]
    from remeshbench.bench.isolation import run_isolated
    from remeshbench.datasets import procedural
    from remeshbench.metrics import Reference, evaluate

    base = Path(tempfile.mkdtemp(prefix="remeshbench-report-test-"))
    atexit.register(shutil.rmtree, base, True)  # shared by the session, removed at its end
    path = base / "run"
    writer = RunWriter(path)
    meshes = {"sphere": procedural.sphere(1200), "torus": procedural.torus(1200)}
    writer.write_meta({**_META, "meshes": {k: {"vertices": len(v), "faces": len(f),
                                               "source": "procedural"}
                                           for k, (v, f) in meshes.items()},
                       "mesh_failures": []})
    for mesh, (v, f) in meshes.items():
        reference = Reference((v, f))
        for method in ("csf", "isotropic-ours"):
            result = run_isolated(method, v, f, target_vertices=400, timeout=300)
            record = _record("quality", "builtin", mesh, method, status=result.status,
                             error=result.error, seconds=result.seconds, info=result.info,
                             method_version=result.method_version, mesh_vertices=len(v),
                             mesh_faces=len(f), target_vertices=400)
            if result.vertices is not None:
                row = evaluate(reference, (result.vertices, result.faces), target_vertices=400,
                               samples=5000, details=True)
                record["details"] = {key: row.pop(key) for key in
                                     ("angle_histogram", "valence_histogram", "curvature_curve")}
                record.update(row)
            writer.append(record)
    for n in (1000, 2000):
        v, f = procedural.sphere(n)
        for label, params in (("csf", {}), ("csf-1thread", {"threads": 1})):
            result = run_isolated("csf", v, f, params=params, target_vertices=500, timeout=300)
            writer.append(_record("timing", "scaling", f"sphere-{n}", label,
                                  status=result.status, error=result.error,
                                  seconds=result.seconds, mesh_vertices=len(v),
                                  target_vertices=500, params=params))
    _REAL["path"] = path
    return path


_PICTURES: dict = {}


def pictures_run() -> Path:
    """A real run made by the runner with kept meshes: a sphere and a box, csf, adaptive-dunyach
    and ``fin`` (its input with a fin: an ``invalid_output`` with a non-manifold edge); built on
    first use, shared by the session."""
    if "path" in _PICTURES:
        return _PICTURES["path"]
    import os

    from remeshbench.bench.runner import execute, plan_for_meshes
    from remeshbench.datasets import procedural

    base = Path(tempfile.mkdtemp(prefix="remeshbench-pictures-test-"))
    atexit.register(shutil.rmtree, base, True)
    meshes = [("sphere", *procedural.sphere(900)), ("box", *procedural.cad_box(900))]
    plan = plan_for_meshes(meshes, ["csf", "adaptive-dunyach",
                                    {"name": "_picture_methods:Fin", "label": "fin"}],
                           suite="builtin", targets=[400], samples=3000, max_target_ratio=1.0)
    before = os.environ.get("PYTHONPATH")
    # the child processes import _picture_methods from tests/ (as conftest's
    # child_sees_test_methods, for a run shared by the session)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(Path(__file__).resolve().parent)] + ([before] if before else []))
    try:
        with open(os.devnull, "w") as quiet:
            _PICTURES["path"] = execute(plan, base / "run", tty=False, progress_stream=quiet)
    finally:
        if before is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = before
    from remeshbench.results import load_run

    statuses = load_run(_PICTURES["path"]).records.set_index(["mesh", "method"])["status"]
    if set(statuses.xs("fin", level="method")) != {"invalid_output"}:
        raise RuntimeError(f"the picture run's fin tasks are not invalid_output: {statuses}")
    return _PICTURES["path"]
