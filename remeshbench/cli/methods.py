"""``remeshbench methods``: every known method, its family, version, size knob, install command,
and whether it can run here (with the reason when not)."""

from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("methods", help="list known methods and their availability",
                       description=__doc__)
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=run)


def method_rows() -> list[dict]:
    """One dict per known method: name, family, available, why, version, knob, extra, install,
    paper_name (the paper column the reports put it beside), reference, adaptive, description."""
    # start-up cost (numpy, pandas): `remeshbench --help` imports every subcommand's module
    from ..methods.registry import installed_version, is_available, list_methods
    from ..reports.paper_values import paper_method

    rows = []
    for name, info in list_methods().items():
        ok, why = is_available(name)
        rows.append({"name": name, "family": info.family, "available": ok, "why": why,
                     "version": installed_version(info) if not info.unavailable else "",
                     "knob": info.knob or ("" if info.unavailable else "vertices (direct)"),
                     "extra": info.extra, "install": info.install_command(),
                     "paper_name": paper_method(name), "reference": info.reference,
                     "adaptive": info.adaptive, "description": info.description})
    return rows


def run(args) -> int:
    rows = method_rows()
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'method':20s} {'family':15s} {'version':24s} {'size knob':20s} status")
    for r in rows:
        state = "available" if r["available"] else f"unavailable: {r['why']}"
        print(f"{r['name']:20s} {r['family']:15s} {r['version'] or '-':24s} "
              f"{r['knob'] or '-':20s} {state}")
        if not r["available"] and r["install"] and r["install"] not in r["why"]:
            print(f"{'':20s} install: {r['install']}")
    n_ok = sum(r["available"] for r in rows)
    print(f"\n{len(rows)} methods listed, {n_ok} available")
    return 0
