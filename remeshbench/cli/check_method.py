"""``remeshbench check-method NAME_OR_MODULE:CLASS``: conformance checklist of a method (found,
available, versioned, runs isolated on a sphere, an open patch, a genus-3 mesh and a CAD part,
reaches the target window, valid output, deterministic, survives bad input). Exit 0 only when
every required item passes; 1 otherwise; 2 for bad arguments."""

from __future__ import annotations

import dataclasses
import json
import sys


def register(sub) -> None:
    p = sub.add_parser("check-method", help="conformance checklist of a (third-party) method",
                       description=__doc__)
    p.add_argument("method", help="registry or entry-point name, or module:Class")
    p.add_argument("--params", default="{}", help="adapter parameters as JSON, e.g. '{\"seed\": 1}'")
    p.add_argument("--mesh", action="append", default=None, metavar="NAME",
                   help="only these meshes (repeatable): sphere, 'open patch', genus-3, 'CAD part'")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per isolated run")
    p.add_argument("--memory-mb", type=int, help="address-space limit per run")
    p.add_argument("--json", action="store_true", help="print the checklist as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.conformance import MESHES, check_method, passed, render_checklist

    def fail(message):
        print(f"remeshbench check-method: InvalidInputError: {message}", file=sys.stderr)
        return 2

    try:
        params = json.loads(args.params)
    except ValueError as exc:
        return fail(f"--params is not JSON: {exc}")
    if not isinstance(params, dict):
        return fail("--params must be a JSON object")
    unknown = [m for m in args.mesh or () if m not in MESHES]
    if unknown:
        return fail(f"unknown mesh(es) {unknown}; known: {', '.join(MESHES)}")
    live = None if args.json else (
        lambda item: print(f"  {item.status:4s} {item.name}", file=sys.stderr, flush=True))
    items = check_method(args.method, params=params, meshes=args.mesh, timeout=args.timeout,
                         memory_mb=args.memory_mb, progress=live)
    if args.json:
        print(json.dumps({"method": args.method, "passed": passed(items),
                          "items": [dataclasses.asdict(i) for i in items]}, indent=1))
    else:
        sys.stdout.write(render_checklist(args.method, items))
    return 0 if passed(items) else 1
