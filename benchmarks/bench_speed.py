"""Speed of our CSF remesher against pymeshlab's isotropic explicit remeshing, timed in one run.

    python benchmarks/bench_speed.py            # 50k -> 10k (both) and 100k -> 10k (ours)
    python benchmarks/bench_speed.py --large    # also 1M -> 100k with peak memory (ours)

Targets (docs/benchmarks.md): 50k -> 10k under 1 s and at most 0.15 x pymeshlab's time;
100k -> 10k under 2 s; 1M -> 100k under 25 s with peak memory under 2 GB.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_of, environment_line, isotropic_edge_for, quality  # noqa: E402

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.methods.csf import remesh  # noqa: E402


def ours(v, f, target, variant="paper"):
    out_v, out_f, info = remesh(v, f, variant=variant, target_vertices=target)
    return out_v, out_f, info


def meshlab(v, f, target, iterations=10):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    ms.meshing_isotropic_explicit_remeshing(
        iterations=iterations, targetlen=pymeshlab.PureValue(isotropic_edge_for(v, f, target)))
    m = ms.current_mesh()
    return m.vertex_matrix(), m.face_matrix()


def _large_child(n_in: int, n_out: int) -> None:
    """Runs in a fresh process so its peak RSS is the remesher's alone (plus the input)."""
    from _common import peak_rss_mb

    v, f = procedural.torus_knot(n_in)
    base = peak_rss_mb()
    seconds, (out_v, out_f, info) = best_of(lambda: ours(v, f, n_out), 1)
    print(json.dumps({"seconds": seconds, "vertices": len(out_v), "peak_rss_mb": peak_rss_mb(),
                      "rss_before_mb": base, "runs": len(info["scale_search"])}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--large", action="store_true", help="also 1M -> 100k (about a minute)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--child", nargs=2, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _large_child(*args.child)
        return
    print(environment_line())
    v, f = procedural.torus_knot(50000)
    t_ours, (ov, of, info) = best_of(lambda: ours(v, f, 10000), args.repeat)
    q_ours = quality(ov, of)
    print(f"ours (paper)  {len(v)} -> {len(ov)} vertices: {t_ours:.3f} s  "
          f"Q_avg {q_ours[0]:.3f} Q_min {q_ours[1]:.3f}  ({len(info['scale_search'])} scale runs)")
    try:
        t_ml, (mv, mf) = best_of(lambda: meshlab(v, f, 10000), args.repeat)  # same rule as ours
    except ImportError:
        print("pymeshlab not installed: no ratio")
    else:
        q_ml = quality(mv, mf)
        print(f"pymeshlab     {len(v)} -> {len(mv)} vertices: {t_ml:.3f} s  "
              f"Q_avg {q_ml[0]:.3f} Q_min {q_ml[1]:.3f}  (isotropic explicit, 10 iterations)")
        ratio = t_ours / t_ml
        print(f"ratio ours / pymeshlab = {ratio:.3f}  (target <= 0.15: "
              f"{'met' if ratio <= 0.15 else 'NOT met'}); 50k -> 10k under 1 s: "
              f"{'met' if t_ours < 1 else 'NOT met'}")
    v, f = procedural.torus_knot(100000)
    t100, (ov, _, _) = best_of(lambda: ours(v, f, 10000), args.repeat)
    print(f"ours (paper)  {len(v)} -> {len(ov)} vertices: {t100:.3f} s  (target < 2 s: "
          f"{'met' if t100 < 2 else 'NOT met'})")
    if args.large:
        out = subprocess.run([sys.executable, __file__, "--child", "1000000", "100000"],
                             capture_output=True, text=True, check=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(f"ours (paper)  1000000 -> {r['vertices']} vertices: {r['seconds']:.2f} s, peak RSS "
              f"{r['peak_rss_mb']:.0f} MB (input alone {r['rss_before_mb']:.0f} MB)  (targets < 25 s, "
              f"< 2048 MB: {'met' if r['seconds'] < 25 and r['peak_rss_mb'] < 2048 else 'NOT met'})")


if __name__ == "__main__":
    main()
