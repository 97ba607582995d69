"""csf on every member of the ``real`` suite, each run isolated; a per-mesh table of the outcome.

    nice python benchmarks/bench_real_suite.py [--suite real] [--methods csf,...] [--limit N] [--timeout S]
                                               [--no-repair]

Each prepared mesh is remeshed in a child process (remeshbench.bench.isolation.run_isolated) with a
target of min(10k, n/2) vertices and judged by remeshbench.metrics.validity: valid = edge- and
vertex-manifold, coherently oriented, no duplicate or zero-area faces (the runner's definition plus
orientation); the Euler number is reported separately (kept or not). Prints a Markdown table and a
summary; timings are of a shared 2-core machine (indicative).
"""

from __future__ import annotations

import argparse
import sys
import time


def valid(m: dict) -> tuple[bool, str]:
    problems = [what for what, bad in (
        ("non-manifold edges", not m["edge_manifold"]),
        ("non-manifold vertices", not m["vertex_manifold"]),
        (f"{m['orientation_errors']} orientation errors", m["orientation_errors"] > 0),
        (f"{m['duplicate_faces']} duplicate faces", m["duplicate_faces"] > 0),
        (f"{m['degenerate_faces']} zero-area faces", m["degenerate_faces"] > 0),
    ) if bad]  # fmt: skip
    return not problems, ", ".join(problems)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--methods", default="csf", help="comma-separated registry names (default csf)")
    ap.add_argument("--suite", default="real", help="any suite (default real)")
    ap.add_argument("--limit", type=int)
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--no-repair", action="store_true", help="strict loading (no preparation repair)")
    args = ap.parse_args(argv)

    from remeshbench import datasets
    from remeshbench.bench.isolation import run_isolated
    from remeshbench.metrics.validity import validity

    t0 = time.perf_counter()
    suite = datasets.suite(args.suite, repair=not args.no_repair)
    meshes, failures = suite.load()
    prep_s = time.perf_counter() - t0
    if args.limit:
        meshes = meshes[: args.limit]
    print(f"suite {args.suite}: {len(meshes)} meshes prepared in {prep_s:.1f} s; {len(failures)} not loaded, "
          f"{len(suite.excluded)} excluded ({suite.note})\n")  # fmt: skip
    for f in failures:
        print(f"not loaded: {f.id}: {f.reason}")
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    print("| mesh | method | V in | target | status | V out | valid | Euler in/out | s | problem |")
    print("|---|---|---:|---:|---|---:|---|---|---:|---|")
    n_valid, bad = dict.fromkeys(methods, 0), {m: [] for m in methods}
    for m in meshes:
        n = len(m.vertices)
        target = int(max(4, min(10_000, n // 2)))
        for method in methods:
            run = run_isolated(method, m.vertices, m.faces, target_vertices=target, timeout=args.timeout)
            if run.vertices is not None and len(run.faces):
                v = validity(run.vertices, run.faces, target_vertices=target)
                ok, why = valid(v)
                euler = f"{m.topology['euler']}/{v['euler']}"
                out = len(run.vertices)
            else:
                ok, why, euler, out = False, (run.error or "no output").splitlines()[0][:120], "-", "-"
            n_valid[method] += ok
            if not ok:
                bad[method].append((m.id, run.status, why))
            print(f"| {m.id} | {method} | {n} | {target} | {run.status} | {out} | {'yes' if ok else 'NO'} | "
                  f"{euler} | {run.seconds:.2f} | {why} |", flush=True)  # fmt: skip
    print()
    for method in methods:
        print(f"{method}: valid output on {n_valid[method]} of {len(meshes)} meshes")
        for mesh_id, status, why in bad[method]:
            print(f"  {mesh_id}: {status}: {why}")
    return 0 if all(n_valid[m] == len(meshes) for m in methods) else 1


if __name__ == "__main__":
    sys.exit(main())
