"""Every registered method at matched sizes, isolated, on the 50k torus knot and hand.obj -> 10k.

    python benchmarks/bench_competitors.py [--methods a,b,...] [--target 10000] [--json OUT]

Each method runs through ``run_isolated`` (a fresh process, as the benchmark runner does); its
output is judged by ``remeshbench.metrics.evaluate`` against the input. Printed: a table per mesh
(seconds of the final remesh call, the whole call with the size search, vertex count against the
paper's window [0.9 N, 1.3 N], Hd (sampled, / bbox diagonal), Q_avg, Q_min, valid), the adapter
overhead per call on a 10k mesh (process start, array transfer, output check), and how many
methods ``remeshbench methods`` lists and how many are available. ``../shared/data/hand.obj``
is skipped cleanly when absent. Timings on a shared machine are indicative.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import environment_line, is_valid, meshes  # noqa: E402

import numpy as np  # noqa: E402

from remeshbench.bench.isolation import run_isolated  # noqa: E402
from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.methods import is_available, list_methods  # noqa: E402
from remeshbench.methods.size_search import WINDOW  # noqa: E402

def run_table(mesh_id, v, f, methods, target, timeout):
    from remeshbench.metrics import Reference, evaluate

    reference = Reference((v, f))
    lo, hi = WINDOW[0] * target, WINDOW[1] * target
    print(f"\n### {mesh_id} ({len(v)} vertices) -> {target}; window [{lo:.0f}, {hi:.0f}]\n")
    print("| method | status | s | s (search) | tries | V | in window | Hd | Q_avg | Q_min | "
          "valid |\n|---|---|---|---|---|---|---|---|---|---|---|", flush=True)
    rows = []
    for name in methods:
        r = run_isolated(name, v, f, target_vertices=target, timeout=timeout)
        row = {"mesh": mesh_id, "method": name, "status": r.status, "seconds": r.seconds,
               "search_seconds": r.search_seconds, "tries": r.tries, "error": r.error,
               "version": r.method_version}
        cells = ["-"] * 7
        if r.vertices is not None:
            m = evaluate(reference, (r.vertices, r.faces), target_vertices=target)
            row.update(vertices=int(len(r.vertices)), Hd=m["Hd"], Q_avg=m["Q_avg"],
                       Q_min=m["Q_min"], valid=is_valid(m), in_window=lo <= len(r.vertices) <= hi)
            cells = [f"{r.tries}", f"{len(r.vertices):,}", "yes" if row["in_window"] else "NO",
                     f"{m['Hd']:.4f}", f"{m['Q_avg']:.3f}", f"{m['Q_min']:.3f}",
                     "yes" if row["valid"] else "no"]
        secs = f"{r.seconds:.2f}" if r.seconds == r.seconds else "-"
        search = f"{r.search_seconds:.2f}" if r.search_seconds == r.search_seconds else "-"
        print(f"| {name} | {r.status} | {secs} | {search} | " + " | ".join(cells) + " |",
              flush=True)
        rows.append(row)
    for row in rows:
        if row["status"] not in ("ok",):
            print(f"  {row['method']}: {row['status']}: {row['error'][:160]}")
    return rows


def overhead(n_calls: int = 5) -> dict:
    """Adapter overhead per call on a 10k-vertex mesh, by part and in total."""
    from remeshbench.bench.isolation import child_environment
    from remeshbench.methods.plugins import remesh_output

    v, f = procedural.sphere(10000)
    env = child_environment()
    start = []
    for _ in range(3):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import remeshbench.bench.worker, "
                        "remeshbench.methods"], env=env, check=True)
        start.append(time.perf_counter() - t)
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        for _ in range(2):  # input to the child, output back
            np.savez(Path(tmp) / "x.npz", vertices=v, faces=f)
            d = np.load(Path(tmp) / "x.npz")
            d["vertices"], d["faces"]
        transfer = time.perf_counter() - t
    t = time.perf_counter()
    remesh_output((v, f, {}))
    check = time.perf_counter() - t
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(HERE)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
    import resource

    totals, cpu = [], []
    for _ in range(n_calls):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.process_time()
        r = run_isolated("_identity_method:Identity", v, f)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        assert r.status == "ok", r.error
        totals.append(r.wall_seconds - r.seconds)
        # CPU seconds of child and parent: what the overhead costs without the machine's load
        cpu.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
                   + time.process_time() - t0)
    return {"process_start": min(start), "array_transfer": transfer, "output_check": check,
            "total_median": statistics.median(totals), "total_max": max(totals),
            "cpu_median": statistics.median(cpu), "load_average": os.getloadavg()[0]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--methods", help="comma-separated subset (default: every available one)")
    ap.add_argument("--target", type=int, default=10000)
    ap.add_argument("--timeout", type=float, default=900.0)
    ap.add_argument("--json", help="also write the rows here")
    args = ap.parse_args()
    print(environment_line())
    print(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "(shared machine: indicative "
          "timings)")
    listed = list_methods()
    availability = {name: is_available(name) for name in listed}
    n_ok = sum(ok for ok, _ in availability.values())
    print(f"remeshbench methods: {len(listed)} listed, {n_ok} available")
    for name, (ok, why) in availability.items():
        if not ok:
            print(f"  unavailable: {name}: {why[:120]}")
    methods = (args.methods.split(",") if args.methods
               else [n for n in listed if availability[n][0]])
    rows = []
    for mesh_id, (v, f) in meshes():
        rows += run_table(mesh_id, v, f, methods, args.target, args.timeout)
    ov = overhead()
    print("\nAdapter overhead per call, 10k-vertex mesh (target < 0.5 s): "
          f"process start {ov['process_start']:.3f} s, array transfer {ov['array_transfer']:.3f} "
          f"s, output check {ov['output_check']:.3f} s; measured total (wall - remesh call) "
          f"median {ov['total_median']:.3f} s, max {ov['total_max']:.3f} s; CPU time of the "
          f"call (child + parent) median {ov['cpu_median']:.3f} s; load average "
          f"{ov['load_average']:.1f} on {os.cpu_count()} cores")
    outside = [(r["mesh"], r["method"]) for r in rows if not r.get("in_window")]
    print(f"\nmethods outside the window or failed: {outside or 'none'}")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "overhead": ov}, indent=1,
                                              default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
