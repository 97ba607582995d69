"""The paper's Table 5 grid for our remesher: inputs 5k, 10k, 50k, 100k x outputs 1k, 5k, 10k,
50k (cells where the output exceeds the input are skipped, as in the paper), side by side with
the paper's times. Also prints time per input vertex to show linear growth.

    python benchmarks/bench_table5.py [--variant paper|authors-code] [--cad]
    python benchmarks/bench_table5.py --inputs 50000,100000,1000000 --outputs 10000,100000

``--inputs`` / ``--outputs`` change the grid (issue 19: extended to 1M inputs, where the cost per
input vertex should stay flat from 50k up).

``--cad`` adds the CAD-like inputs of docs/remesher.md ("Dense fans": fan caps, long slivers),
which cost more per vertex: cad_cylinder(12000) -> 6k, cad_box(10000) -> 5k, cad_gear(20000) -> 10k.
One run per cell (after one warm-up run on the first input), wall time of the call alone with the
scale search included.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_of, environment_line  # noqa: E402

from remeshbench.datasets import procedural  # noqa: E402
from remeshbench.methods.csf import remesh  # noqa: E402

INPUTS = [5000, 10000, 50000, 100000]
OUTPUTS = [1000, 5000, 10000, 50000]
CAD = [("cad_cylinder", 12000, 6000), ("cad_box", 10000, 5000), ("cad_gear", 20000, 10000)]
PAPER_TABLES = Path(__file__).resolve().parents[1].parent / "shared" / "paper" / "tables.csv"


def paper_times() -> dict:
    """Table 5 of the paper from ../shared/paper/tables.csv when present (else empty)."""
    if not PAPER_TABLES.exists():
        return {}
    out = {}
    with PAPER_TABLES.open() as fh:
        for row in csv.DictReader(fh):
            if row["table"] == "5":
                out[row["model"]] = row["value"] or row["note"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--variant", default="paper", choices=["paper", "authors-code"])
    parser.add_argument("--cad", action="store_true", help="also the CAD-like inputs")
    parser.add_argument("--inputs", default=",".join(map(str, INPUTS)),
                        help="input sizes (torus knot), comma-separated")
    parser.add_argument("--outputs", default=",".join(map(str, OUTPUTS)),
                        help="target output sizes, comma-separated")
    args = parser.parse_args()
    inputs = [int(x) for x in args.inputs.split(",")]
    outputs = [int(x) for x in args.outputs.split(",")]
    print(environment_line())
    paper = paper_times()
    print("input -> output: ours seconds (vertices)  [paper]")
    warm = procedural.torus_knot(INPUTS[0])
    remesh(*warm, variant=args.variant, target_vertices=OUTPUTS[0])  # untimed warm-up
    for n_in in inputs:
        v, f = procedural.torus_knot(n_in)
        for n_out in outputs:
            if n_out > n_in:  # the paper leaves these cells empty too
                continue
            seconds, (ov, _, _) = best_of(
                lambda: remesh(v, f, variant=args.variant, target_vertices=n_out), 1)
            ref = paper.get(f"in{n_in}_out{n_out}", "")
            print(f"{n_in:>7} -> {n_out:>6}: {seconds:7.3f} s ({len(ov)})  [{ref}]"
                  f"   {1e6 * seconds / n_in:.2f} us/input vertex")


    if args.cad:
        for name, n_in, n_out in CAD:
            v, f = procedural.make(name, n_in)
            seconds, (ov, of, _) = best_of(
                lambda: remesh(v, f, variant=args.variant, target_vertices=n_out), 1)
            print(f"{name}({n_in}) -> {n_out}: {seconds:7.3f} s ({len(ov)})   "
                  f"{1e6 * seconds / len(v):.2f} us/input vertex")


if __name__ == "__main__":
    main()
