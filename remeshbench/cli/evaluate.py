"""``remeshbench evaluate ORIGINAL REMESHED [--json]``: every metric of a remesh against its
original, printed as a table (or one JSON object)."""

from __future__ import annotations

import json
import math
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("evaluate", help="metrics of a remeshed mesh against its original",
                              description=__doc__.split("\n")[0])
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
    import numpy as np

    from ..errors import MeshFileError, RemeshError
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
    if args.json:
        print(json.dumps({k: _jsonable(v) for k, v in row.items()}, indent=1))
        return 0
    width = max(len(k) for k in row)
    for key, value in row.items():
        info = METRICS.get(key)
        unit = f"  [{info.unit}]" if info is not None and info.unit not in ("1", "count", "bool",
                                                                           "text") else ""
        print(f"{key:<{width}}  {_fmt(value)}{unit}")
    return 0


def _jsonable(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
