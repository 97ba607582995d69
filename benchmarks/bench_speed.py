"""Speed of our CSF remesher against pymeshlab's isotropic explicit remeshing and gpytoolbox's
Botsch-Kobbelt remesher, timed in one run; runs per call and the shape table.

    python benchmarks/bench_speed.py            # 50k -> 10k (all tools), 100k -> 10k (ours),
                                                # runs per call (builtin), the shape table
    python benchmarks/bench_speed.py --large    # also 1M -> 100k with peak memory (ours),
                                                # best of --large-runs fresh processes
    python benchmarks/bench_speed.py --shape    # only the shape table (equal iterations)
    python benchmarks/bench_speed.py --runs --suite real   # only runs per call, over a suite
    python benchmarks/bench_speed.py --shape --numberings 5  # and each mesh's spread over 5
                                                # random renumberings of its input

Fairness rules (issue 13): both tools get the same input, a target of the same size (ours:
``target_vertices``; pymeshlab: the equilateral edge length for that count over the same area),
one untimed warm-up run each, then best of ``--repeat`` rounds, each round timing every tool once
in turn (so a drift of the VM's speed lands on both sides of a ratio). Every row prints the output's
vertex count, Q_avg, Q_min and the sampled Hausdorff distance (remeshbench.metrics, / bbox
diagonal) next to the time, so a faster but worse or smaller result shows as such.

Two comparisons, and which target refers to which:
- "equal iterations": pymeshlab and gpytoolbox's ``remesh_botsch`` at 5 iterations (the same
  equilateral edge length), ours at 5 (our default). Targets (issue 19): ours <= 0.10 x
  pymeshlab and <= 0.15 x botsch.
- "defaults": pymeshlab at its default 10 iterations, ours at its default 5. The target
  "ours <= 0.15 x pymeshlab" (docs/benchmarks.md) refers to THIS comparison, as does the spec's
  speed table (pymeshlab, 50k knot, 10 iterations).
Runs per call: the csf calls print how many remesher runs they needed (``info["size_search"]["tries"]``):
1 when the in-loop run lands within the target tolerance, more when fixed-scale runs follow.

Shape table (issue 19 item 3, ``--shape`` or after the timings): hand (../shared/data/hand.obj,
skipped when absent), cgal armadillo / man / camel (skipped when not installed) and the builtin
suite's real meshes, each to min(10k, n/2) vertices at 5 iterations: ours with uniform sizing
(``isotropic-ours``), gpytoolbox's ``remesh_botsch`` at the equilateral edge length for the count
of ours' output (the same target length; its count is printed), and csf. Q_avg / Q_min / Hd per
mesh from remeshbench.metrics; the targets (ours' Q_avg >= botsch's on every mesh; csf on hand
Q_avg >= 0.90, Q_min >= 0.55, Hd <= 0.0025) are checked and printed.

Absolute targets: 50k -> 10k under 1 s (ours, default threads); 100k -> 10k under 2 s; 1M -> 100k
under 5 s with peak memory under 1 GB (issue 19 item 5). pymeshlab runs on one thread; ours uses
all cores unless ``threads=1`` (also printed, the paper's "Ours" vs "Ours-P").
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import (best_of, best_of_interleaved, cpu_probe_text, environment_line,  # noqa: E402
                     isotropic_edge_for)

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.methods.csf import remesh  # noqa: E402

RATIO_TARGET = 0.15  # ours / pymeshlab, "defaults" comparison (module docstring)
EQUAL_TARGETS = {"pymeshlab": 0.10, "botsch": 0.15}  # ours / tool at 5 / 5 iterations (issue 19)
SHAPE_ITERATIONS = 5
HAND = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "hand.obj"
SHAPE_MESHES = ("cgal/armadillo", "cgal/man", "cgal/camel", "pymeshlab/bunny",
                "pymeshfix/stanford-bunny", "pymeshlab/airplane", "pymeshlab/face-rangemap")
CSF_HAND = {"Q_avg": 0.90, "Q_min": 0.55, "Hd": 0.0025}  # issue 19 item 3
#: Issue 19 item 3's "Hd no worse than today": ours-uniform's sampled Hd (/ bbox diagonal) at 5
#: iterations as the issue measured it before the relaxation change, on the meshes it names;
#: worse than that by more than Hd's declared noise (5 %) is "NOT met".
UNIFORM_HD_BEFORE = {"hand": 0.0042, "armadillo": 0.0084, "man": 0.0066, "camel": 0.0153}
HD_NOISE = 0.05
LARGE_TARGET = (5.0, 1024)  # 1M -> 100k: seconds, peak MB (issue 19 item 5)


def ours(v, f, target, **kw):
    out_v, out_f, _ = remesh(v, f, target_vertices=target, **kw)
    return out_v, out_f


def runs_per_call(v, f, target, **kw):
    """``(runs, in-loop error)``: remesher runs one csf call needed (1: the in-loop run landed
    within the tolerance) and the in-loop run's relative count error."""
    attempts = remesh(v, f, target_vertices=target, **kw)[2]["size_search"]["tries"]
    return len(attempts), attempts[0]["vertices"] / target - 1


def runs_table(suite_name: str) -> None:
    """Runs per csf call over a suite at the protocol's target (min(10k, n/2), 5 iterations)."""
    from remeshbench.datasets import suites

    print(f"csf runs per call over suite {suite_name!r} (target min(10000, n/2), "
          f"{SHAPE_ITERATIONS} iterations, tolerance 5 %): in-loop error, runs")
    rows = []
    for entry in suites.suite(suite_name).entries:
        if entry.unavailable:
            continue
        m = entry.load()
        target = min(10000, len(m.vertices) // 2)
        runs, err = runs_per_call(m.vertices, m.faces, target, iterations=SHAPE_ITERATIONS)
        rows.append((runs, err))
        print(f"  {entry.id:<36} {len(m.vertices):>7}v -> {target:>5}  in-loop "
              f"{100 * err:+5.1f} %  runs {runs}")
    if rows:
        one = sum(r == 1 for r, _ in rows)
        within3 = sum(abs(e) <= 0.03 for _, e in rows)
        print(f"  one-run calls {one} / {len(rows)} ({100 * one / len(rows):.0f} %); in-loop "
              f"within 3 %: {within3} / {len(rows)}; mean runs {sum(r for r, _ in rows) / len(rows):.2f}")


def botsch(v, f, h, iterations):
    from gpytoolbox import remesh_botsch  # optional third-party (competitors extra)

    import numpy as np

    out_v, out_f = remesh_botsch(v, f.astype(np.int32), iterations, float(h), True)
    return np.asarray(out_v, dtype=np.float64), np.asarray(out_f, dtype=np.int64)


def shape_meshes():
    """(name, vertices, faces) of the shape table; absent meshes are skipped with a note."""
    from remeshbench.datasets import suites
    from remeshbench.io import read_mesh

    if HAND.exists():
        m = read_mesh(HAND)
        yield "hand", m.vertices, m.faces
    else:
        print(f"  hand: skipped ({HAND} absent)")
    for mesh_id in SHAPE_MESHES:
        entry = suites.get(mesh_id)
        if entry.unavailable:
            print(f"  {mesh_id}: skipped ({entry.unavailable})")
            continue
        m = entry.load()
        yield mesh_id.split("/", 1)[1], m.vertices, m.faces


def gpytoolbox_missing(what: str) -> bool:
    """True (after saying so) when botsch's package is absent: the shape tables need it."""
    try:
        import gpytoolbox  # noqa: F401
    except ImportError:
        print(f"{what}: gpytoolbox not installed, skipped")
        return True
    return False


def shape_row(v, f, ref_v, ref_f):
    """ours-uniform, botsch at ours' edge length and csf on (v, f) at the shape table's count and
    iterations, each evaluated against (ref_v, ref_f): {method: metrics row}."""
    from remeshbench.metrics import evaluate

    it, n = SHAPE_ITERATIONS, min(10000, len(v) // 2)
    uni = ours(v, f, n, sizing="uniform", iterations=it)
    outs = {"ours": uni, "botsch": botsch(v, f, isotropic_edge_for(v, f, len(uni[0])), it),
            "csf": ours(v, f, n, iterations=it)}
    return {key: evaluate((ref_v, ref_f), out) for key, out in outs.items()}


def renumbered(v, f, seed: int):
    """The same surface with its vertices and its faces numbered at random (``seed``)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(v))
    inv = np.argsort(perm)
    return np.asarray(v)[perm], inv[np.asarray(f)][rng.permutation(len(f))]


def numbering_table(k: int) -> None:
    """The spread that the input's numbering alone gives each method's Q_avg / Q_min / Hd on the
    shape table's meshes: k random renumberings of the same surface, every output evaluated
    against the mesh as stored (so the metrics' own sampling is the same for all). Greedy passes
    in index order decide which vertex survives at a thin tip or a sliver, so a single-mesh
    difference inside this spread says nothing (docs/benchmarks.md, "Numbering for locality")."""
    if gpytoolbox_missing("numbering spread"):
        return
    print(f"numbering spread over {k} random renumberings (min-max, median), "
          f"{SHAPE_ITERATIONS} iterations: Q_avg / Q_min / Hd")
    for name, v, f in shape_meshes():
        rows = [shape_row(*renumbered(v, f, seed), v, f) for seed in range(k)]
        for key in rows[0]:
            cells = []
            for metric, fmt in (("Q_avg", ".3f"), ("Q_min", ".3f"), ("Hd", ".4f")):
                vals = sorted(r[key][metric] for r in rows)
                cells.append(f"{vals[0]:{fmt}}-{vals[-1]:{fmt}} ({vals[len(vals) // 2]:{fmt}})")
            print(f"  {name:<16} {key:<7} " + " / ".join(cells))


def shape_table() -> bool:
    """Q_avg / Q_min / Hd at equal iterations, same target length; True if the targets are met."""
    if gpytoolbox_missing("shape table"):
        return True
    it = SHAPE_ITERATIONS
    print(f"shape at {it} iterations (ours-uniform / botsch at ours' edge length / csf): "
          "Q_avg / Q_min / Hd, vertices")
    met = True
    for name, v, f in shape_meshes():
        cells = shape_row(v, f, v, f)
        text = "  ".join(f"{key} {r['Q_avg']:.3f} / {r['Q_min']:.3f} / {r['Hd']:.4f} "
                         f"{r['vertices']:>5}v" for key, r in cells.items())
        ok = cells["ours"]["Q_avg"] >= cells["botsch"]["Q_avg"]
        before = UNIFORM_HD_BEFORE.get(name)
        hd_ok = before is None or cells["ours"]["Hd"] <= before * (1 + HD_NOISE)
        ok = ok and hd_ok
        if name == "hand":
            c = cells["csf"]
            ok = ok and (c["Q_avg"] >= CSF_HAND["Q_avg"] and c["Q_min"] >= CSF_HAND["Q_min"]
                         and c["Hd"] <= CSF_HAND["Hd"])
        met = met and ok
        hd_note = "" if hd_ok else f" (ours Hd {cells['ours']['Hd']:.4f} > before {before})"
        print(f"  {name:<16} {text}  {'met' if ok else 'NOT met'}{hd_note}")
    print(f"  targets (ours Q_avg >= botsch on every mesh, ours Hd no worse than before "
          f"{UNIFORM_HD_BEFORE} + {HD_NOISE:.0%}; csf on hand Q_avg >= "
          f"{CSF_HAND['Q_avg']}, Q_min >= {CSF_HAND['Q_min']}, Hd <= {CSF_HAND['Hd']}): "
          f"{'met' if met else 'NOT met'}")
    return met


def meshlab(v, f, target, iterations):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    ms.meshing_isotropic_explicit_remeshing(
        iterations=iterations, targetlen=pymeshlab.PureValue(isotropic_edge_for(v, f, target)))
    m = ms.current_mesh()
    return m.vertex_matrix(), m.face_matrix()


def describe(v, f, out, seconds):
    """One row: time, vertex count, Q_avg, Q_min, Hd / diagonal, validity of the output."""
    from remeshbench.metrics import evaluate

    row = evaluate((v, f), out)
    valid = (row["edge_manifold"] and row["vertex_manifold"] and row["euler_kept"]
             and row["duplicate_faces"] == 0 and row["degenerate_faces"] == 0)
    return (f"{seconds:7.3f} s  {len(out[0]):>6} v  Q_avg {row['Q_avg']:.3f}  Q_min "
            f"{row['Q_min']:.3f}  Hd {row['Hd']:.5f}  valid {'yes' if valid else 'NO'}")


def _large_child(n_in: int, n_out: int) -> None:
    """Runs in a fresh process so its peak RSS is the remesher's alone (plus the input)."""
    from _common import peak_rss_mb

    v, f = procedural.torus_knot(n_in)
    base = peak_rss_mb()
    seconds, (out_v, _) = best_of(lambda: ours(v, f, n_out), 1)
    print(json.dumps({"seconds": seconds, "vertices": len(out_v), "peak_rss_mb": peak_rss_mb(),
                      "rss_before_mb": base}))


def large_table(runs: int) -> None:
    """1M -> 100k, each run in a fresh process (so its peak RSS is the call's own): the best
    time and the largest peak of ``runs`` runs, each run's numbers and the VM's CPU probe before
    it (one run alone moved by 20-40 % with the VM's speed mode, docs/benchmarks.md)."""
    rows = []
    for _ in range(runs):
        probe = cpu_probe_text()
        res = subprocess.run([sys.executable, __file__, "--child", "1000000", "100000"],
                             capture_output=True, text=True, check=True).stdout
        rows.append((json.loads(res.strip().splitlines()[-1]), probe))
    best = min(r["seconds"] for r, _ in rows)
    peak = max(r["peak_rss_mb"] for r, _ in rows)
    met = best < LARGE_TARGET[0] and peak < LARGE_TARGET[1]
    print(f"1M knot -> 100k (best of {runs} fresh processes): {best:.2f} s, peak RSS {peak:.0f} MB; "
          f"targets < {LARGE_TARGET[0]:g} s, < {LARGE_TARGET[1]} MB: {'met' if met else 'NOT met'}")
    for r, probe in rows:
        print(f"  {r['seconds']:.2f} s, {r['vertices']} v, peak RSS {r['peak_rss_mb']:.0f} MB "
              f"(input alone {r['rss_before_mb']:.0f} MB); before it: {probe}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--large", action="store_true",
                        help="also 1M -> 100k (about 15 s per run, --large-runs runs)")
    parser.add_argument("--large-runs", type=int, default=3, metavar="N",
                        help="fresh processes of the 1M -> 100k check (best time, largest peak)")
    parser.add_argument("--shape", action="store_true", help="only the shape table")
    parser.add_argument("--runs", action="store_true", help="only the runs-per-call table")
    parser.add_argument("--suite", default="builtin", help="suite of the runs-per-call table")
    parser.add_argument("--numberings", type=int, default=0, metavar="K",
                        help="with the shape table: also the spread over K random renumberings "
                             "of each input (about 3 x K remeshings per mesh)")
    parser.add_argument("--repeat", type=int, default=5, help="best of N after one warm-up")
    parser.add_argument("--child", nargs=2, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _large_child(*args.child)
        return
    print(environment_line())
    if args.shape or args.runs:
        if args.runs:
            runs_table(args.suite)
        if args.shape:
            shape_table()
            if args.numberings > 0:
                numbering_table(args.numberings)
        return
    print(f"best of {args.repeat} rounds after one warm-up run, each tool; every round times "
          "each tool once, in turn")
    v, f = procedural.torus_knot(50000)
    n = 10000
    tools = {"ours": lambda: ours(v, f, n), "ours1": lambda: ours(v, f, n, threads=1)}
    try:
        import pymeshlab  # noqa: F401
    except ImportError:
        print("  pymeshlab not installed: no ratio")
    else:
        tools["meshlab5"] = lambda: meshlab(v, f, n, 5)
        tools["meshlab10"] = lambda: meshlab(v, f, n, 10)
    try:
        import gpytoolbox  # noqa: F401
    except ImportError:
        print("  gpytoolbox not installed: no botsch ratio")
    else:
        h = isotropic_edge_for(v, f, n)
        tools["botsch"] = lambda: botsch(v, f, h, 5)
    timed = best_of_interleaved(tools, args.repeat)
    (t_ours, out), (t1, out1) = timed["ours"], timed["ours1"]
    print(f"50k knot -> {n}")
    print(f"  ours, 5 iterations (default), all cores   {describe(v, f, out, t_ours)}")
    print(f"  ours, 5 iterations (default), 1 thread    {describe(v, f, out1, t1)}")
    if "meshlab5" in timed:
        (t5, m5), (t10, m10) = timed["meshlab5"], timed["meshlab10"]
        print(f"  pymeshlab, 5 iterations                   {describe(v, f, m5, t5)}")
        print(f"  pymeshlab, 10 iterations (default)        {describe(v, f, m10, t10)}")
        print(f"  equal iterations (5 / 5): ours / pymeshlab = {t_ours / t5:.3f} "
              f"(1 thread: {t1 / t5:.3f}); target <= {EQUAL_TARGETS['pymeshlab']}: "
              f"{'met' if t_ours / t5 <= EQUAL_TARGETS['pymeshlab'] else 'NOT met'}")
        ratio = t_ours / t10
        print(f"  defaults (ours 5 / pymeshlab 10): ours / pymeshlab = {ratio:.3f} "
              f"(1 thread: {t1 / t10:.3f}); target <= {RATIO_TARGET} (all cores): "
              f"{'met' if ratio <= RATIO_TARGET else 'NOT met'}")
    if "botsch" in timed:
        tb, b5 = timed["botsch"]
        print(f"  gpytoolbox botsch, 5 iterations           {describe(v, f, b5, tb)}")
        print(f"  equal iterations (5 / 5): ours / botsch = {t_ours / tb:.3f} (1 thread: "
              f"{t1 / tb:.3f}); target <= {EQUAL_TARGETS['botsch']}: "
              f"{'met' if t_ours / tb <= EQUAL_TARGETS['botsch'] else 'NOT met'}")
    runs, err = runs_per_call(v, f, n)
    print(f"  csf runs per call: {runs} (in-loop run {100 * err:+.1f} % off the target)")
    print(f"  50k -> 10k under 1 s: {'met' if t_ours < 1 else 'NOT met'}")
    v, f = procedural.torus_knot(100000)
    t100, out = best_of_interleaved({"ours": lambda: ours(v, f, n)}, args.repeat)["ours"]
    print(f"100k knot -> {n}")
    print(f"  ours, default                             {describe(v, f, out, t100)}")
    print(f"  under 2 s: {'met' if t100 < 2 else 'NOT met'}")
    runs_table("builtin")
    shape_table()
    if args.numberings > 0:
        numbering_table(args.numberings)
    if args.large:
        large_table(args.large_runs)


if __name__ == "__main__":
    main()
