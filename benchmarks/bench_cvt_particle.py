"""Our CVT [49] and Particle [43] baselines: speed on the 50k torus knot and quality on smooth
closed meshes, each method through its registry adapter.

    nice python benchmarks/bench_cvt_particle.py              # everything, best of 3
    nice python benchmarks/bench_cvt_particle.py --repeat 1   # quicker
    nice python benchmarks/bench_cvt_particle.py --meshes knot --methods cvt-lloyd,particle

Targets (docs/cvt-particle.md): 50k torus knot -> 10k under 10 s for cvt-lloyd and particle;
on sphere, torus, torus knot and ../shared/data/hand.obj (when present) valid output
(edge- and vertex-manifold, no duplicate or zero-area faces, Euler number kept) with
Q_avg >= 0.85; the adaptive variants with a negative Spearman rho(area, curvature).
Timings on a shared machine are indicative.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment_line  # noqa: E402

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.methods import registry  # noqa: E402

METHODS = ("cvt-lloyd", "particle", "cvt-lloyd-adaptive", "particle-adaptive")
UNIFORM = ("cvt-lloyd", "particle")
HAND = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "hand.obj"


def _meshes(which, hand):
    makers = {"sphere": lambda: ("sphere 20k", *procedural.sphere(20000), 5000),
              "torus": lambda: ("torus 20k", *procedural.torus(20000), 5000),
              "knot": lambda: ("torus knot 50k", *procedural.torus_knot(50000), 10000)}
    meshes = [makers[name]() for name in which if name in makers]
    if "hand" in which and hand.exists():
        from remeshbench.io import read_mesh

        mesh = read_mesh(hand)
        meshes.append(("hand.obj", mesh.vertices, mesh.faces, 10000))
    elif "hand" in which:
        print(f"({hand} absent: hand skipped)")
    return meshes


def _best_of(fn, repeat):
    """(min wall seconds, CPU seconds of that run, last result): on a machine shared by many
    jobs the wall time mostly measures waiting; the CPU time is what the method costs."""
    best, cpu, result = math.inf, math.nan, None
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        result = fn()
        wall, used = time.perf_counter() - w, time.process_time() - c
        if wall < best:
            best, cpu = wall, used
    return best, cpu, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument("--meshes", default="sphere,torus,knot,hand",
                        help="comma-separated subset of sphere, torus, knot, hand")
    parser.add_argument("--hand", type=Path, default=HAND,
                        help="hand.obj (default: ../shared/data/hand.obj from the repo root)")
    args = parser.parse_args()
    methods = args.methods.split(",")

    from remeshbench.metrics import evaluate
    from remeshbench.metrics.evaluation import Reference

    print(environment_line())
    print(f"best of {args.repeat} (wall seconds; 'cpu s' = CPU seconds of that run, all "
          "threads); timings on a shared machine are indicative")
    print(f"load average at start: {' '.join(f'{x:.1f}' for x in os.getloadavg())}\n")
    header = (f"{'mesh':16} {'method':19} {'seconds':>8} {'cpu s':>6} {'V':>6} {'Q_avg':>6} "
              f"{'Q_min':>6} "
              f"{'rho':>6} {'Hd':>8} {'valid':>5}  target")
    print(header)
    print("-" * len(header))
    failures = []
    for name, v, f, target in _meshes(args.meshes.split(","), args.hand):
        ref = Reference((v, f))
        for method in methods:
            adapter = registry.load(method)
            seconds, cpu, out = _best_of(lambda: adapter.remesh(v, f, target_vertices=target),
                                         args.repeat)
            row = evaluate(ref, (out.vertices, out.faces), target_vertices=target)
            valid = bool(row["edge_manifold"] and row["vertex_manifold"] and row["euler_kept"]
                         and row["duplicate_faces"] == 0 and row["degenerate_faces"] == 0)
            notes = []
            if not valid:
                notes.append("INVALID")
            if not 0.9 * target <= row["vertices"] <= 1.3 * target:
                notes.append("count outside [0.9N, 1.3N]")
            if method in UNIFORM and row["Q_avg"] < 0.85:
                notes.append("Q_avg < 0.85")
            if method not in UNIFORM and not row["spearman_area_curvature"] < 0:
                notes.append("rho not negative")
            if name.startswith("torus knot") and method in UNIFORM and seconds >= 10.0:
                notes.append("over 10 s")
            failures += [f"{name} {method}: {n}" for n in notes]
            print(f"{name:16} {method:19} {seconds:8.2f} {cpu:6.2f} {int(row['vertices']):6d} "
                  f"{row['Q_avg']:6.3f} {row['Q_min']:6.3f} {row['spearman_area_curvature']:6.2f} "
                  f"{row['Hd']:8.5f} {'yes' if valid else 'NO':>5}  "
                  f"{'ok' if not notes else '; '.join(notes)}", flush=True)
            stages = out.info["seconds"]
            print(f"{'':36} stages: " + ", ".join(
                f"{k} {s:.2f}" for k, s in stages.items() if k != "total" and s >= 0.05))
    print(f"load average at end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print("\nall targets met" if not failures else "\nmissed:\n  " + "\n  ".join(failures))


if __name__ == "__main__":
    main()
