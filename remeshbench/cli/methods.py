"""``remeshbench methods``: every known method, its family, and whether it can run here."""

from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("methods", help="list known methods and their availability",
                       description=__doc__)
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..methods import is_available, list_methods

    rows = []
    for name, info in list_methods().items():
        ok, why = is_available(name)
        rows.append({"name": name, "family": info.family, "available": ok, "why": why,
                     "paper_name": info.paper_name, "adaptive": info.adaptive,
                     "description": info.description})
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    for r in rows:
        state = "available" if r["available"] else f"unavailable: {r['why']}"
        print(f"{r['name']:20s} {r['family']:10s} {state:12s}  {r['description']}")
    return 0
