"""``remeshbench evaluate ORIGINAL REMESHED [--json]``: every metric of a remesh against its
original, printed as a table (or one JSON object).

Exit codes: 0 the remeshed file was read and measured; 1 the remeshed file is missing or
unreadable, or could not be measured (coordinates beyond what the metrics can square, an empty
mesh...: the row of NaN metrics with its ``reason`` is still printed, so a script gets both the
row and a failure); 2 nothing was measured (unreadable or unmeasurable original, bad arguments).
Messages name vertices and faces as the files number them.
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
  1  the remeshed file is missing, unreadable or could not be measured; the row (NaN metrics,
     "reason") is still printed
  2  nothing was measured: unreadable or unmeasurable original, or bad arguments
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
    except RemeshError as exc:  # about the original: named as its file numbers it
        print(f"remeshbench evaluate: {type(exc).__name__}: "
              f"{_about(original, str(exc), 'original mesh: ')}", file=sys.stderr)
        return 2
    unmeasured = row.get("reason", "")
    if unmeasured and not file_problem:
        unmeasured = f"{args.remeshed}: {remeshed.in_file_numbering(unmeasured)}"
    row["reason"] = "; ".join(x for x in (file_problem, unmeasured) if x)
    status = 1 if row["reason"] else 0
    if status:  # NaN numbers are never an exit 0
        print(f"remeshbench evaluate: {'MeshFileError' if file_problem else 'not measured'}: "
              f"{row['reason']}", file=sys.stderr)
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


def _about(mesh, message: str, prefix: str) -> str:
    """``message`` (from the metrics, about ``mesh``'s arrays) in the file's numbering."""
    return f"{mesh.path}: {mesh.in_file_numbering(message.removeprefix(prefix))}" if (
        message.startswith(prefix)) else message


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
