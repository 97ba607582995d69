"""Shared helpers of the benchmark scripts (timing, environment line)."""

from __future__ import annotations

import math
import platform
import resource
import subprocess
import time

import numpy as np

# A work tree with a built core (./scripts/dev-build.sh) benchmarks its own code; otherwise the
# installed package runs (a clean clone's source tree holds no compiled core).
_ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
if any((_ROOT / "remeshbench").glob("_core*.so")):
    import sys

    sys.path.insert(0, str(_ROOT))


def surface_area(vertices, faces) -> float:
    tri = vertices[faces]
    return float(0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                      axis=1).sum())


def isotropic_edge_for(vertices, faces, n_vertices: int) -> float:
    """Edge length of an equilateral mesh of the same area with n_vertices (2A / (sqrt3 l^2))."""
    return math.sqrt(2.0 * surface_area(vertices, faces) / (math.sqrt(3.0) * n_vertices))


def best_of(fn, repeat: int):
    """Run fn() repeat times; return (min seconds, last result)."""
    best, result = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def best_of_interleaved(tools: dict, repeat: int) -> dict:
    """One untimed warm-up of each tool, then ``repeat`` rounds that time every tool once in
    turn: {name: (min seconds, last result)}. On a VM whose speed drifts over minutes, timing one
    tool's N runs and then the other's lets the drift land on one side of a ratio; rounds spread
    it over both."""
    results = {name: fn() for name, fn in tools.items()}
    best = {name: math.inf for name in tools}
    for _ in range(repeat):
        for name, fn in tools.items():
            t = time.perf_counter()
            results[name] = fn()
            best[name] = min(best[name], time.perf_counter() - t)
    return {name: (best[name], results[name]) for name in tools}


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _spin(n: int) -> float:
    """A fixed pure-Python workload; returns its own seconds."""
    t = time.perf_counter()
    x = 0
    for i in range(n):
        x += i * i
    return time.perf_counter() - t


def _spin_child(n: int, conn) -> None:
    conn.send(_spin(n))
    conn.close()


def cpu_probe(n: int = 2_000_000) -> dict:
    """How fast one core is now, and how much of all cores' speed the machine gives at once.

    The same workload runs in this process (twice before and once after the rest; the best is
    ``single`` seconds), and in ``os.cpu_count()`` forked processes together, each timing
    itself. ``throughput`` is the sum
    of single / own seconds over them: the number of cores' worth of work done at once (about
    the core count on a quiet machine; this 2-core VM has shown 1.1-1.9 within the hour, and a
    single core's speed varying 2.6x). A multi-threaded time, and its ratio to a
    single-threaded tool, can only be read beside it.
    """
    import multiprocessing as mp
    import os

    single = min(_spin(n), _spin(n))
    cores = os.cpu_count() or 1
    ctx = mp.get_context("fork")
    pipes, procs = [], []
    for _ in range(cores):
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_spin_child, args=(n, child))
        pipes.append(parent)
        procs.append(proc)
    for proc in procs:
        proc.start()
    own = [pipe.recv() for pipe in pipes]
    for proc in procs:
        proc.join()
    single = min(single, _spin(n))  # the best of before and after: a drift lands on neither side
    return {"single_seconds": single, "cores": cores,
            "throughput": sum(single / max(t, 1e-9) for t in own)}


def cpu_probe_text(probe: dict | None = None) -> str:
    probe = probe or cpu_probe()
    return (f"cpu probe: one core {probe['single_seconds'] * 1000:.0f} ms, "
            f"{probe['cores']} at once x{probe['throughput']:.2f} of {probe['cores']}")


def environment_line() -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=False).stdout.strip() or "unknown"
    except OSError:
        commit = "unknown"
    from remeshbench import __version__

    import os

    try:  # the machine is often shared: say how busy it was when the timings were taken
        load = "load average %.1f / %.1f / %.1f (1 / 5 / 15 min)" % os.getloadavg()
    except OSError:
        load = "load average unknown"
    return (f"remeshbench {__version__} (git {commit}), Python {platform.python_version()}, "
            f"{platform.machine()}, {os.cpu_count()} cores, {load}, {cpu_probe_text()}, "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")


def quality(vertices, faces):
    """Q_avg, Q_min of Eq. 9 (independent of the metrics package so benchmarks stand alone)."""
    tri = vertices[faces]
    e = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    q = 6.0 / math.sqrt(3.0) * area / (0.5 * e.sum(1) * e.max(1))
    return float(q.mean()), float(q.min())


HAND = _ROOT.parent / "shared" / "data" / "hand.obj"


def meshes(which=("knot", "hand")):
    """The competitor benchmarks' meshes: ``(id, (vertices, faces))`` of the 50k torus knot,
    ``../shared/data/hand.obj`` (skipped, with a note, when absent) and, asked for, a 50k open
    patch."""
    from remeshbench.datasets import procedural
    from remeshbench.io import read_mesh

    for name in which:
        if name == "knot":
            yield "torus-knot-50k", procedural.torus_knot(50000)
        elif name == "hand":
            if HAND.exists():
                m = read_mesh(HAND)
                yield "hand", (m.vertices, m.faces)
            else:
                print(f"(skipped hand: {HAND} not found)")
        elif name == "patch":  # open: where the border handling of a method shows
            yield "open-patch-50k", procedural.open_patch(50000)
        else:
            raise SystemExit(f"unknown mesh {name!r}: knot, hand or patch")


def is_valid(metrics: dict) -> bool:
    """Edge- and vertex-manifold, no duplicate or zero-area faces, Euler number kept."""
    return bool(metrics.get("edge_manifold") and metrics.get("vertex_manifold")
                and not metrics.get("duplicate_faces") and not metrics.get("degenerate_faces")
                and metrics.get("euler_kept"))
