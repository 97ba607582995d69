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


def _read(path):
    """(vertices, faces) of a mesh file; ``remeshbench.io.read_mesh`` when it exists."""
    try:
        from ..io import read_mesh
    except ImportError:
        read_mesh = None
    if read_mesh is not None:
        return read_mesh(path)
    import os

    import trimesh

    from ..errors import MeshFileError

    if not os.path.isfile(path):
        raise MeshFileError(path, "no such file")
    try:
        mesh = trimesh.load(path, process=False, force="mesh")
    except Exception as exc:  # noqa: BLE001 -- trimesh raises many kinds
        raise MeshFileError(path, f"cannot read mesh: {exc}") from None
    return mesh.vertices, mesh.faces


def run(args) -> int:
    from ..metrics import METRICS, evaluate
    from ..metrics.distance import DEFAULT_SAMPLES

    from ..errors import RemeshError

    samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    try:
        row = evaluate(_read(args.original), _read(args.remeshed), samples=samples,
                       seed=args.seed, target_vertices=args.target_vertices,
                       details=args.details)
    except RemeshError as exc:  # a bad original or an unreadable file: say so, no traceback
        print(f"remeshbench evaluate: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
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
