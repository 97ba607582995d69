"""Time every metric for a 100k-vertex original against a 10k-vertex remesh (target: < 2 s with
default samples), per family, and the seed-to-seed spread of the sampled distances.

    nice python benchmarks/bench_metrics.py [--original 100000] [--remesh 10000] [--repeat 3]

A script printing times, not a timed test.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a work tree, uninstalled


def _meshes(n_original: int, n_remesh: int):
    try:
        from remeshbench.datasets.procedural import torus_knot
    except ImportError:  # before the datasets helper lands: an icosphere pair
        import trimesh

        def torus_knot(n, seed=0):
            sub = max(1, int(round(np.log(n / 10) / np.log(4))))
            m = trimesh.creation.icosphere(subdivisions=sub)
            return np.asarray(m.vertices), np.asarray(m.faces)
    return torus_knot(n_original, seed=0), torus_knot(n_remesh, seed=1)


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--original", type=int, default=100_000)
    parser.add_argument("--remesh", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args(argv)

    import open3d  # noqa: F401  -- import cost is not the metrics' cost

    from remeshbench.metrics import Reference, evaluate
    from remeshbench.metrics.curvature import face_curvature, sensitivity
    from remeshbench.metrics.distance import DEFAULT_SAMPLES, Surface, distances
    from remeshbench.mesh.geometry import face_areas
    from remeshbench.metrics.quality import quality
    from remeshbench.metrics.validity import validity

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from _common import environment_line

    print(environment_line())
    original, remesh = _meshes(args.original, args.remesh)
    print(f"original {len(original[0])} vertices {len(original[1])} faces; "
          f"remesh {len(remesh[0])} vertices {len(remesh[1])} faces; samples {DEFAULT_SAMPLES}")

    total, row = _best(lambda: evaluate(original, remesh), args.repeat)
    print(f"evaluate (everything, original prepared inside)  {total:7.3f} s   "
          f"{'OK' if total < 2 else 'OVER'} (target < 2 s)")
    ref_t, ref = _best(lambda: Reference(original), args.repeat)
    print(f"  Reference(original): scene, Eq. 1 field, normals  {ref_t:7.3f} s")
    again, _ = _best(lambda: evaluate(ref, remesh), args.repeat)
    print(f"  evaluate with a prepared Reference            {again:7.3f} s")
    v, f = remesh
    t, _ = _best(lambda: distances(ref.surface, Surface(v, f), diagonal=ref.diagonal), args.repeat)
    print(f"  distances (sampled + vertex, both directions) {t:7.3f} s")
    t, _ = _best(lambda: quality(v, f, details=True), args.repeat)
    print(f"  quality                                       {t:7.3f} s")

    def curv():
        _, face, bary = ref.surface.closest(v[f].mean(axis=1))
        sensitivity(face_curvature(ref.curvature, ref.faces, face, bary), face_areas(v, f),
                    details=True)
        return face

    t, face = _best(curv, args.repeat)
    print(f"  curvature sensitivity (centroid query + bins) {t:7.3f} s")
    t, _ = _best(lambda: validity(v, f, reference_normals=ref.normals[face]), args.repeat)
    print(f"  validity                                      {t:7.3f} s")

    hd, md = [], []
    rem_surface = Surface(v, f)
    for seed in range(args.seeds):
        d = distances(ref.surface, rem_surface, seed=seed, diagonal=ref.diagonal)
        hd.append(d["Hd"])
        md.append(d["Md"])
    print(f"sampled Hd over {args.seeds} seeds: {min(hd):.5g} .. {max(hd):.5g} "
          f"(spread {np.ptp(hd) / np.mean(hd):.2%}); Md: {min(md):.5g} .. {max(md):.5g} "
          f"(spread {np.ptp(md) / np.mean(md):.2%}); Hd_vertex {row['Hd_vertex']:.5g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
