"""What our engine costs before its loop: input validation, cleaning and the manifold check
(``methods.csf.check_input``: numpy validation + the core's one-pass cpp/validate.cpp) against the
path it replaced (``mesh.checks.clean_mesh``, numpy, then the core's halfedge check_manifold),
timed in the same run, interleaved, best of N; the memory each allocates beyond its input; and
whether both give the same arrays.

    nice python benchmarks/bench_input_checks.py [--sizes 10000,50000,200000] [--repeat 7]

Target (issue 19): a 50k-vertex mesh in < 20 ms, no second copy of a mesh that needs none.
A script printing times, not a timed test.
"""

from __future__ import annotations

import argparse
import sys
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_of, environment_line  # noqa: E402

from remeshbench.datasets.procedural import torus_knot  # noqa: E402
from remeshbench.mesh.checks import clean_mesh, validate_mesh  # noqa: E402
from remeshbench.methods import csf  # noqa: E402

TARGET_MS = 20.0


def reference(v, f):
    """The path before: numpy cleaning, then the halfedge check."""
    vv, ff = validate_mesh(v, f)
    vv, ff, _ = clean_mesh(vv, ff)
    csf._core().check_manifold(vv, ff)
    return vv, ff


def ours(v, f):
    vv, ff, _ = csf.check_input(v, f, {})
    return vv, ff


def extra_mb(fn, v, f) -> float:
    """Peak numpy/Python allocation during fn beyond its inputs, MB (tracemalloc)."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    fn(v, f)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def cases(sizes):
    for n in sizes:
        v, f = torus_knot(n, seed=0)
        v = np.ascontiguousarray(v, np.float64)
        yield f"knot {len(v):,} v, int64 faces", v, np.asarray(f, np.int64)
        yield f"knot {len(v):,} v, int32 faces", v, np.ascontiguousarray(f, np.int32)
        dirty = np.vstack([f, f[: len(f) // 100]])  # 1 % duplicate faces: cleaning has work
        yield f"knot {len(v):,} v + 1 % duplicate faces", v, np.ascontiguousarray(dirty, np.int32)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="10000,50000,200000")
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    print(environment_line())
    print(f"best of {args.repeat}, interleaved; 'copies': output arrays that are new objects")
    print()
    print("| input | ours ms | before ms | ratio | ours extra MB | before extra MB | mesh MB "
          "| copies (ours) | same result |")
    print("|---|---|---|---|---|---|---|---|---|")
    met = []
    for name, v, f in cases(int(x) for x in args.sizes.split(",")):
        ours(v, f), reference(v, f)  # warm-up
        t_ours = t_ref = float("inf")
        for _ in range(args.repeat):  # interleaved: both sides see the same load
            t_ours = min(t_ours, best_of(lambda: ours(v, f), 1)[0])
            t_ref = min(t_ref, best_of(lambda: reference(v, f), 1)[0])
        ov, of = ours(v, f)
        rv, rf = reference(v, f)
        same = np.array_equal(ov, rv) and np.array_equal(of, rf)
        copies = [x for x, out, inp in (("vertices", ov, v), ("faces", of, f)) if out is not inp]
        mesh_mb = (v.nbytes + f.nbytes) / 2**20
        print(f"| {name} | {1e3 * t_ours:.1f} | {1e3 * t_ref:.1f} | {t_ours / t_ref:.2f} "
              f"| {extra_mb(ours, v, f):.1f} | {extra_mb(reference, v, f):.1f} | {mesh_mb:.1f} "
              f"| {', '.join(copies) or 'none'} | {'yes' if same else 'NO'} |")
        if "50,0" in name[:12] or name.startswith("knot 49,9"):
            met.append(1e3 * t_ours)
    print()
    if met:
        print(f"50k-vertex mesh: {min(met):.1f} ms before the loop (target < {TARGET_MS:g} ms: "
              f"{'met' if min(met) < TARGET_MS else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
