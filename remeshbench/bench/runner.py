"""The benchmark runner: every method on every mesh, isolated, evaluated, stored row by row."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from .environment import capture_environment
from .isolation import run_isolated
from .store import save_results

__all__ = ["BenchMesh", "RunConfig", "run_benchmark", "target_for"]


@dataclasses.dataclass
class BenchMesh:
    """An input of the benchmark.

    Attributes
    ----------
    id : str
    vertices : (n, 3) float64
    faces : (m, 3) int64
    meta : dict
        Source, license, checksums, topology (recorded in the result file as given).
    """

    id: str
    vertices: np.ndarray
    faces: np.ndarray
    meta: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class RunConfig:
    """How a benchmark runs.

    Attributes
    ----------
    methods : list of str
    target_vertices : int
        Output size asked of every method (the paper compares at 9k-13k vertices)...
    max_target_ratio : float
        ...but at most this fraction of the input's vertices (a remesh is not an upsampling).
    timeout : float
        Seconds per run before it is recorded as ``timeout``.
    memory_mb : int or None
        Address-space limit per run.
    samples : int or None
        Samples per surface of the sampled distances (None: the metrics' default).
    seed : int
        Seed of the metrics' sampling.
    params : dict
        Per-method adapter parameters, by method name.
    """

    methods: list
    target_vertices: int = 10000
    max_target_ratio: float = 0.5
    timeout: float = 600.0
    memory_mb: int | None = None
    samples: int | None = None
    seed: int = 0
    params: dict = dataclasses.field(default_factory=dict)


def target_for(n_input: int, config: RunConfig) -> int:
    return int(max(4, min(config.target_vertices, round(config.max_target_ratio * n_input))))


def _valid(metrics: dict) -> tuple[bool, str]:
    problems = [name for name, bad in (
        ("non-manifold edges", not metrics.get("edge_manifold", False)),
        ("non-manifold vertices", not metrics.get("vertex_manifold", False)),
        (f"{metrics.get('duplicate_faces')} duplicate faces", (metrics.get("duplicate_faces") or 0) > 0),
        (f"{metrics.get('degenerate_faces')} zero-area faces", (metrics.get("degenerate_faces") or 0) > 0),
    ) if bad]
    return not problems, ", ".join(problems)


def run_benchmark(meshes: Iterable[BenchMesh], config: RunConfig, out_path, *,
                  failures: list | None = None,
                  progress: Callable[[str], None] | None = None) -> dict:
    """Run ``config.methods`` on ``meshes``; write and return the result document.

    Every (mesh, method) pair gets a row whatever happens: a method that raises, crashes, hangs
    or returns an invalid mesh is recorded with its status and reason, and the run goes on.
    ``failures`` lists meshes that could not be loaded (recorded too).
    """
    from ..metrics import Reference, evaluate

    say = progress or (lambda message: None)
    document = {
        "environment": capture_environment(),
        "config": dataclasses.asdict(config),
        "meshes": {},
        "mesh_failures": list(failures or []),
        "rows": [],
    }
    out_path = Path(out_path)
    for mesh in meshes:
        document["meshes"][mesh.id] = {**mesh.meta, "vertices": int(len(mesh.vertices)),
                                       "faces": int(len(mesh.faces))}
        reference = Reference((mesh.vertices, mesh.faces))
        target = target_for(len(mesh.vertices), config)
        for method in config.methods:
            t = time.perf_counter()
            run = run_isolated(method, mesh.vertices, mesh.faces,
                               params=config.params.get(method), target_vertices=target,
                               timeout=config.timeout, memory_mb=config.memory_mb)
            row = {"mesh": mesh.id, "method": method, "method_version": run.method_version,
                   "status": run.status, "error": run.error, "target_vertices": target,
                   "seconds": run.seconds, "search_seconds": run.search_seconds,
                   "knob": run.knob, "tries": run.tries, "knob_tries": run.knob_tries,
                   "wall_seconds": run.wall_seconds,
                   "peak_rss_mb": run.peak_rss_mb, "info": run.info, "metrics": {}}
            if run.vertices is not None:
                kwargs = {"seed": config.seed, "target_vertices": target}
                if config.samples:
                    kwargs["samples"] = config.samples
                row["metrics"] = evaluate(reference, (run.vertices, run.faces), **kwargs)
                ok, why = _valid(row["metrics"])
                if run.status == "ok" and not ok:
                    row.update(status="invalid_output", error=why)
            document["rows"].append(row)
            save_results(out_path, document)
            say(f"{mesh.id:24s} {method:18s} {row['status']:15s} "
                f"{row['metrics'].get('vertices', '-')!s:>7} v  {time.perf_counter() - t:6.1f} s")
    return document
