"""csf against adaptive-dunyach (both our engine) over a suite: median Q_min and median sampled Hd.

Issue 19 item 3: csf must not be dominated on (median Q_min, median Hd) by adaptive-dunyach over
the builtin suite. Each mesh is remeshed by both methods at the protocol's target
min(10000, n / 2) (their default iterations); Q_min and the sampled Hausdorff distance (relative to
the input's bounding-box diagonal) come from :func:`remeshbench.metrics.evaluate`.

    python benchmarks/bench_csf_vs_dunyach.py [--suite builtin]

Prints one row per mesh, then both medians and whether csf is dominated (adaptive-dunyach at least
as good on both medians and strictly better on one). Deterministic (a few minutes on two cores).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment_line  # noqa: E402

from remeshbench import methods  # noqa: E402
from remeshbench.datasets import suites  # noqa: E402
from remeshbench.metrics import evaluate  # noqa: E402

METHODS = ("csf", "adaptive-dunyach")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="builtin")
    args = parser.parse_args()
    print(environment_line())
    adapters = {name: methods.load(name) for name in METHODS}
    rows = {name: [] for name in METHODS}
    print(f"suite {args.suite!r}, target min(10000, n/2): Q_min / Hd per method")
    for entry in suites.suite(args.suite).entries:
        if entry.unavailable:
            print(f"  {entry.id}: skipped ({entry.unavailable})")
            continue
        m = entry.load()
        target = min(10000, len(m.vertices) // 2)
        cells = []
        for name, adapter in adapters.items():
            out = adapter.remesh(m.vertices, m.faces, target_vertices=target)
            r = evaluate((m.vertices, m.faces), (out.vertices, out.faces))
            rows[name].append((r["Q_min"], r["Hd"]))
            cells.append(f"{name} {r['Q_min']:.3f} / {r['Hd']:.4f}")
        print(f"  {entry.id:<36} " + "  ".join(cells))
    med = {name: (float(np.median([q for q, _ in r])), float(np.median([h for _, h in r])))
           for name, r in rows.items()}
    for name, (q, h) in med.items():
        print(f"  median {name:<18} Q_min {q:.3f}  Hd {h:.4f}")
    (qc, hc), (qd, hd) = med["csf"], med["adaptive-dunyach"]
    dominated = qd >= qc and hd <= hc and (qd > qc or hd < hc)
    print(f"  csf {'DOMINATED' if dominated else 'not dominated'} by adaptive-dunyach "
          "on (median Q_min, median Hd)")
    return 1 if dominated else 0


if __name__ == "__main__":
    sys.exit(main())
