"""MMG's ridge detection on smooth meshes: Q_min / Q_avg with and without ``-nr``.

    python benchmarks/bench_mmg_ridges.py

Chooses the default of the ``mmg`` adapter's ``ridges`` parameter (docs/competitors.md, "MMG
ridge detection"). Smooth closed meshes have no true ridges, so any detected ridge is spurious.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment_line, quality  # noqa: E402

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.errors import SolverError  # noqa: E402
from remeshbench.io import read_mesh  # noqa: E402
from remeshbench.methods import load  # noqa: E402

HAND = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "hand.obj"


def meshes():
    yield "sphere-20k -> 5k", procedural.sphere(20000), 5000
    yield "torus-20k -> 5k", procedural.torus(20000), 5000
    yield "knot-50k -> 10k", procedural.torus_knot(50000), 10000
    if HAND.exists():
        m = read_mesh(HAND)
        yield "hand -> 10k", (m.vertices, m.faces), 10000


def main() -> int:
    print(environment_line())
    print(f"| mesh | ridges | V | Q_avg | Q_min | status |\n|---|---|---|---|---|---|")
    for name, (v, f), target in meshes():
        for ridges in (True, False):
            status = "ok"
            try:
                out = load("mmg", ridges=ridges).remesh(v, f, target_vertices=target)
                ov, of = out.vertices, out.faces
            except SolverError as exc:
                ov, of, _ = exc.result
                status = "target_not_reached"
            q_avg, q_min = quality(ov, of)
            flag = "detect (MMG default)" if ridges else "-nr"
            print(f"| {name} | {flag} | {len(ov)} | {q_avg:.3f} | {q_min:.3f} | {status} |",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
