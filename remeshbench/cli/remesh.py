"""``remeshbench remesh IN OUT --method NAME``: remesh one file, write the result."""

from __future__ import annotations

import json
import sys
import time

from ..errors import RemeshError, SolverError


def register(sub) -> None:
    p = sub.add_parser("remesh", help="remesh one mesh file (OBJ, PLY, OFF, STL)",
                       description=__doc__)
    p.add_argument("input", help="input mesh file")
    p.add_argument("output", help="output mesh file; the format follows the extension")
    p.add_argument("--method", default="csf", help="method name (see `remeshbench methods`)")
    p.add_argument("--variant", choices=["paper", "authors-code"],
                   help="CSF variant (methods of our engine only)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--target-vertices", type=int, help="vertex count to aim for (±5 %%)")
    size.add_argument("--scale", type=float, help="global target-length multiplier")
    p.add_argument("--iterations", type=int, help="edge-reconnection iterations")
    p.add_argument("--threads", type=int, help="worker threads (default: all cores)")
    p.add_argument("--json", action="store_true", help="print one JSON object with the result")
    p.set_defaults(func=run)


def _emit(args, record: dict, text: str) -> None:
    if args.json:
        print(json.dumps(record, default=str))
    else:
        print(text, file=sys.stderr if record["status"] != "ok" else sys.stdout)


def run(args) -> int:
    from ..io import read_mesh, write_mesh
    from ..methods import load

    params = {key: getattr(args, key) for key in ("variant", "scale", "iterations", "threads")
              if getattr(args, key) is not None}
    record: dict = {"input": args.input, "output": args.output, "method": args.method,
                    "status": "ok"}
    try:
        mesh = read_mesh(args.input)
        method = load(args.method, **params)
        t = time.perf_counter()
        try:
            out = method.remesh(mesh.vertices, mesh.faces, target_vertices=args.target_vertices)
            vertices, faces, info = out.vertices, out.faces, out.info
        except SolverError as err:
            if getattr(err, "result", None) is None:
                raise
            # keep what was computed: write the closest result and say the target was missed
            vertices, faces, info = err.result
            record.update(status="target_not_reached", error=str(err))
        record["seconds"] = time.perf_counter() - t
        write_mesh(args.output, vertices, faces)
    except RemeshError as err:
        record.update(status="error", error_type=type(err).__name__, error=str(err))
        _emit(args, record, f"remeshbench remesh: {type(err).__name__}: {err}")
        return 2
    record.update(vertices=int(len(vertices)), faces=int(len(faces)))
    if args.json:
        from .._json import jsonable

        record["info"] = jsonable(info)
    _emit(args, record, f"{args.output}: {record['vertices']} vertices, {record['faces']} faces "
                        f"in {record['seconds']:.3f} s ({args.method})")
    return 0 if record["status"] == "ok" else 3
