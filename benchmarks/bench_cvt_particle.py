"""Our CVT [49] and Particle [43] baselines: speed on the 50k torus knot and quality on smooth
closed meshes, each method through its registry adapter.

    nice python benchmarks/bench_cvt_particle.py              # everything, best of 3
    nice python benchmarks/bench_cvt_particle.py --repeat 1   # quicker
    nice python benchmarks/bench_cvt_particle.py --meshes knot --methods cvt-lloyd,particle

Bit-identity check of a speed-up (docs/benchmarks.md, branch cvt-speed): ``--record PATH`` saves
every output (vertices, faces) of the four methods on the IDENTITY cases to an .npz and prints
their CPU seconds; ``--compare PATH`` runs them again and fails (exit 1) on any array that
differs; ``--ab DIR`` times the code under DIR (a checkout of the old commit) against this one,
interleaved per mesh in subprocesses, over ``--repeat`` rounds, and checks both give the same
arrays:

    python benchmarks/bench_cvt_particle.py --record /tmp/cvt-ref.npz
    python benchmarks/bench_cvt_particle.py --compare /tmp/cvt-ref.npz
    python benchmarks/bench_cvt_particle.py --ab /tmp/cvt-base --repeat 2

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

if "--root" in sys.argv:  # an --ab worker: import the package from that checkout (old or new)
    sys.path.insert(0, str(Path(sys.argv[sys.argv.index("--root") + 1]).resolve()))

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.methods import registry  # noqa: E402

METHODS = ("cvt-lloyd", "particle", "cvt-lloyd-adaptive", "particle-adaptive")
UNIFORM = ("cvt-lloyd", "particle")
HAND = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "hand.obj"
# (name, maker, target) of the bit-identity check
IDENTITY = (("sphere", lambda: procedural.sphere(5000), 2500),
            ("torus", lambda: procedural.torus(20000), 10000),
            ("knot", lambda: procedural.torus_knot(50000), 10000),
            ("cylinder", lambda: procedural.cad_cylinder(12000), 6000),
            ("hand", None, 10000))


def _identity_mesh(name, hand):
    """(vertices, faces, target) of an IDENTITY case, or None (hand.obj absent)."""
    for key, maker, target in IDENTITY:
        if key == name:
            if maker is not None:
                return (*maker(), target)
            if not hand.exists():
                return None
            from remeshbench.io import read_mesh

            mesh = read_mesh(hand)
            return mesh.vertices, mesh.faces, target
    raise SystemExit(f"unknown identity case {name!r}")


def _run_identity(names, methods, hand):
    """{(mesh, method): (vertices, faces, CPU seconds)} through the registry adapters."""
    out = {}
    for name in names:
        mesh = _identity_mesh(name, hand)
        if mesh is None:
            print(f"({hand} absent: hand skipped)", file=sys.stderr)
            continue
        v, f, target = mesh
        for method in methods:
            adapter = registry.load(method)
            c = time.process_time()
            res = adapter.remesh(v, f, target_vertices=target)
            out[name, method] = (res.vertices, res.faces, time.process_time() - c)
    return out


def _save(path, runs):
    import numpy as np

    arrays = {}
    for (name, method), (v, f, cpu) in runs.items():
        arrays[f"{name}|{method}|v"], arrays[f"{name}|{method}|f"] = v, f
        arrays[f"{name}|{method}|cpu"] = np.float64(cpu)
    np.savez(path, **arrays)


def _load(path):
    import numpy as np

    data = np.load(path)
    runs = {}
    for key in data.files:
        name, method, what = key.split("|")
        if what == "v":
            runs[name, method] = (data[key], data[f"{name}|{method}|f"],
                                  float(data[f"{name}|{method}|cpu"]))
    return runs


def _differs(a, b):
    """Names of the arrays of run a that are not bit-identical to run b's."""
    import numpy as np

    bad = []
    for which, x, y in (("vertices", a[0], b[0]), ("faces", a[1], b[1])):
        if not (x.dtype == y.dtype and np.array_equal(x, y)):
            bad.append(which)
    return bad


def identity_main(args, methods) -> int:
    """--record / --compare / --ab (module docstring); exit status 1 on any difference."""
    import subprocess
    import tempfile

    names = [n for n in args.meshes.split(",")] if args.meshes_given else [c[0] for c in IDENTITY]
    print(environment_line())
    print(f"load average at start: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    if args.worker:
        import remeshbench

        where = Path(remeshbench.__file__).resolve()
        if args.root and Path(args.root).resolve() not in where.parents:
            raise SystemExit(f"worker imported {where}, not the checkout {args.root}")
        _save(args.worker, _run_identity(names, methods, args.hand))
        return 0
    if args.record or args.compare:
        runs = _run_identity(names, methods, args.hand)
        ref = _load(args.compare) if args.compare else None
        bad = 0
        for (name, method), run in runs.items():
            note = ""
            if ref is not None:
                diff = _differs(run, ref[name, method]) if (name, method) in ref else ["missing"]
                bad += bool(diff)
                note = (f"  recorded {ref[name, method][2]:6.2f} s  "
                        + ("IDENTICAL" if not diff else "DIFFERS: " + ", ".join(diff))
                        if (name, method) in ref else "  not recorded")
            print(f"{name:9} {method:19} cpu {run[2]:6.2f} s{note}", flush=True)
        if args.record:
            _save(args.record, runs)
            print(f"recorded {len(runs)} runs to {args.record}")
        print(f"load average at end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
        if ref is not None:
            print("all bit-identical" if not bad else f"{bad} runs DIFFER")
        return 1 if bad else 0
    # --ab: per mesh, old then new (then new then old in the next round), each in a subprocess
    here = Path(__file__).resolve()
    roots = {"old": Path(args.ab).resolve(), "new": here.parents[1]}
    cpu = {}
    last = {}
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            for name in names:
                for side in (("old", "new") if r % 2 == 0 else ("new", "old")):
                    out = Path(tmp) / f"{side}.npz"
                    env = {**os.environ, "PYTHONPATH": str(roots[side])}
                    subprocess.run([sys.executable, str(here), "--worker", str(out), "--meshes",
                                    name, "--methods", ",".join(methods), "--hand",
                                    str(args.hand), "--root", str(roots[side])],
                                   check=True, env=env, cwd=str(roots[side]),
                                   stdout=subprocess.DEVNULL)
                    for key, run in _load(out).items():
                        cpu.setdefault((key, side), []).append(run[2])
                        last[key, side] = run
                for key in sorted({k for (k, s) in last if k[0] == name}):
                    if (key, "old") in last and (key, "new") in last:
                        diff = _differs(last[key, "old"], last[key, "new"])
                        bad += bool(diff)
                        print(f"round {r + 1} {key[0]:9} {key[1]:19} old {last[key, 'old'][2]:6.2f}"
                              f" new {last[key, 'new'][2]:6.2f} CPU s  "
                              + (f"DIFFERS ({', '.join(diff)})" if diff else "identical"),
                              flush=True)
    header = f"{'mesh':9} {'method':19} {'old cpu s':>9} {'new cpu s':>9} {'new/old':>7}"
    print(f"\nmin CPU seconds over {args.repeat} interleaved rounds")
    print(header + "\n" + "-" * len(header))
    tot = {"old": 0.0, "new": 0.0}
    for key in sorted({k for (k, s) in cpu}, key=lambda k: (names.index(k[0]), k[1])):
        o, n = min(cpu[key, "old"]), min(cpu[key, "new"])
        tot["old"] += o
        tot["new"] += n
        print(f"{key[0]:9} {key[1]:19} {o:9.2f} {n:9.2f} {n / o:7.2f}")
    print(f"{'total':29} {tot['old']:9.2f} {tot['new']:9.2f} {tot['new'] / tot['old']:7.2f}")
    print(f"load average at end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print("old and new bit-identical" if not bad else f"{bad} comparisons DIFFER")
    return 1 if bad else 0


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
    parser.add_argument("--record", metavar="PATH", help="save every output of the identity "
                        "cases to PATH (.npz)")
    parser.add_argument("--compare", metavar="PATH", help="compare the identity cases' outputs "
                        "with a --record file, bit for bit")
    parser.add_argument("--ab", metavar="DIR", help="time the checkout DIR (old) against this "
                        "one, interleaved, and check they give the same arrays")
    parser.add_argument("--worker", metavar="PATH", help=argparse.SUPPRESS)
    parser.add_argument("--root", help=argparse.SUPPRESS)  # the checkout a worker imports
    args = parser.parse_args()
    methods = args.methods.split(",")
    args.meshes_given = "--meshes" in sys.argv
    if args.record or args.compare or args.ab or args.worker:
        raise SystemExit(identity_main(args, methods))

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
