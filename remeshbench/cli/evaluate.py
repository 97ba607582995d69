"""``remeshbench evaluate ORIGINAL REMESHED [--json]``: every metric of a remesh against its
original, printed as a table (or one JSON object).

Exit codes: 0 the remeshed file was read and measured; 1 the remeshed file is missing or
unreadable (the row of NaN metrics with its ``reason`` is still printed, so a script gets both
the row and a failure); 2 nothing was measured (unreadable original, bad arguments).
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap

from ..errors import MeshFileError, RemeshError

EPILOG = """\
exit codes:
  0  the remeshed file was read and measured (its validity fields say whether it is valid)
  1  the remeshed file is missing or unreadable; the row (NaN metrics, "reason") is still printed
  2  nothing was measured: unreadable original or bad arguments
"""


def register(subparsers) -> None:
    p = subparsers.add_parser("evaluate", help="metrics of a remeshed mesh against its original",
                              description=textwrap.fill(
                                  "Measure a remeshed mesh against its original: distances, "
                                  "triangle quality, angles, curvature, validity and cost, "
                                  "printed as a table or as one JSON object.", 79),
                              epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("original", help="original mesh file")
    p.add_argument("remeshed", help="remeshed mesh file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--samples", type=int, default=None,
                   help="area-uniform samples per surface (default: metrics.distance default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--target-vertices", type=int, default=None)
    p.add_argument("--details", action="store_true",
                   help="include histograms and the curvature curve")
    p.set_defaults(func=run)


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    import numpy as np

    from .._json import jsonable
    from ..io import read_mesh
    from ..metrics import METRICS, evaluate
    from ..metrics.distance import DEFAULT_SAMPLES

    samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    try:
        original = read_mesh(args.original)
    except RemeshError as exc:  # a bad original: say so, no traceback
        print(f"remeshbench evaluate: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    file_problem = ""
    try:
        remeshed = read_mesh(args.remeshed)
    except MeshFileError as exc:
        # a broken remesh still gets a row (the metrics say what is wrong), as in the Python API
        remeshed, file_problem = (np.zeros((0, 3)), np.zeros((0, 3), np.int64)), str(exc)
    try:
        row = evaluate(original, remeshed, samples=samples, seed=args.seed,
                       target_vertices=args.target_vertices, details=args.details)
    except RemeshError as exc:
        print(f"remeshbench evaluate: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    if file_problem:
        row["reason"] = "; ".join(x for x in (file_problem, row.get("reason", "")) if x)
    status = 1 if file_problem else 0
    if file_problem:
        print(f"remeshbench evaluate: MeshFileError: {file_problem}", file=sys.stderr)
    if args.json:
        print(json.dumps(jsonable(row, nan_to_none=True), indent=1))
        return status
    width = max(len(k) for k in row)
    for key, value in row.items():
        info = METRICS.get(key)
        unit = f"  [{info.unit}]" if info is not None and info.unit not in ("1", "count", "bool",
                                                                           "text") else ""
        print(f"{key:<{width}}  {_fmt(value)}{unit}")
    return status


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
