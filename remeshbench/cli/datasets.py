"""``remeshbench datasets``: list suites and meshes, show one mesh, install a Debian data source.

    remeshbench datasets list [--json] [--suite NAME] [--root DIR]
    remeshbench datasets show ID [--json] [--root DIR]
    remeshbench datasets install {cgal,glmark2} [--cache DIR]
"""

from __future__ import annotations

import json
import sys


def register(sub) -> None:
    p = sub.add_parser("datasets", help="list, show and install benchmark meshes", description=__doc__,
                       formatter_class=__import__("argparse").RawDescriptionHelpFormatter)  # fmt: skip
    dsub = p.add_subparsers(dest="datasets_command", required=True)

    lp = dsub.add_parser("list", help="suites, or the members of one suite (nothing is loaded)")
    lp.add_argument("--suite", help="list this suite's members (see `datasets list`)")
    lp.add_argument("--root", help="user folder for paper-*/shrec/modelnet/thingi10k/folder suites")
    lp.add_argument("--json", action="store_true", help="machine-readable output")
    lp.set_defaults(func=cmd_list)

    sp = dsub.add_parser("show", help="load one mesh: checksums, cleaning, topology")
    sp.add_argument("id", help="mesh id, e.g. pymeshlab/bunny, procedural/torus-n5000-s0, cgal/elephant")
    sp.add_argument("--root", help="user folder for shrec/modelnet/thingi10k ids")
    sp.add_argument("--json", action="store_true")
    sp.set_defaults(func=cmd_show)

    ip = dsub.add_parser("install", help="download a Debian data package into the cache")
    ip.add_argument("name", help="cgal (libcgal-demo, 143 meshes) or glmark2 (glmark2-data bunny)")
    ip.add_argument("--cache", help="cache directory (default: $REMESHBENCH_CACHE or ~/.cache/remeshbench)")
    ip.set_defaults(func=cmd_install)


def _fail(err) -> int:
    print(f"remeshbench datasets: {type(err).__name__}: {err}", file=sys.stderr)
    return 2


def cmd_list(args) -> int:
    from .. import datasets
    from ..errors import RemeshError

    try:
        if args.suite is None:
            suites = []
            for name, desc in datasets.list_suites().items():
                try:
                    s = datasets.suite(name, root=args.root)
                    n, n_ok, note = len(s), sum(e.available for e in s.entries), ""
                except RemeshError as err:  # e.g. a folder suite without a folder
                    n, n_ok, note = 0, 0, str(err)
                suites.append({"name": name, "description": desc, "members": n, "available": n_ok, "note": note})
            if args.json:
                print(json.dumps({"suites": suites}, indent=1))
            else:
                for s in suites:
                    count = f"{s['available']}/{s['members']}" if s["members"] else "-"
                    print(f"{s['name']:15s} {count:>8s}  {s['description']}")
                print("\n(members available/total; `datasets list --suite NAME` for the members)")
            return 0
        suite = datasets.suite(args.suite, root=args.root)
    except RemeshError as err:
        return _fail(err)
    if args.json:
        print(json.dumps(suite.info(), indent=1, default=str))
        return 0
    print(f"suite {suite.name}: {suite.description}")
    for e in suite.entries:
        state = "ok" if e.available else f"UNAVAILABLE: {e.unavailable}"
        print(f"  {e.id:40s} {e.source:10s} {state}")
    for m in suite.missing:
        print(f"  {m.id:40s} {'-':10s} MISSING: {m.reason}")
    return 0


def cmd_show(args) -> int:
    from .. import datasets
    from ..errors import RemeshError

    try:
        entry = datasets.get(args.id, root=args.root)
        mesh = entry.load()
    except RemeshError as err:
        return _fail(err)
    info = {**mesh.info(), "description": entry.description, "tags": list(entry.tags)}
    if entry.expected:
        info["expected"] = entry.info()["expected"]
        info["matches_expected"] = _matches(mesh.topology, entry.expected)
    if args.json:
        print(json.dumps(info, indent=1, default=str))
        return 0
    t = mesh.topology
    print(f"{mesh.id}  ({mesh.source})  {entry.description}")
    print(f"  license:  {mesh.license}")
    if mesh.path:
        print(f"  path:     {mesh.path}")
    print(f"  sha256:   {mesh.sha256_bytes} (bytes)")
    print(f"            {mesh.sha256_arrays} (cleaned arrays)")
    print(f"  cleaning: {mesh.cleaning.summary()}")
    print(
        f"  topology: {t['vertices']} vertices, {t['faces']} faces, {t['components']} component(s), "
        f"{t['boundary_loops']} boundary loop(s), genus {t['genus']}, "
        f"{'manifold' if t['edge_manifold'] and t['vertex_manifold'] else 'NON-MANIFOLD'}, "
        f"{'oriented' if t['oriented'] else 'inconsistently oriented'}"
    )
    for note in mesh.notes:
        print(f"  note:     {note}")
    if entry.expected:
        print(f"  stated topology {'matches' if info['matches_expected'] else 'DOES NOT MATCH'}")
    return 0


def _matches(topology: dict, expected: dict) -> bool:
    for key, want in expected.items():
        got = topology.get(key)
        if isinstance(want, tuple):
            if not (want[0] <= got <= want[1]):
                return False
        elif got != want:
            return False
    return True


def cmd_install(args) -> int:
    from .. import datasets
    from ..errors import RemeshError

    try:
        manifest = datasets.install(args.name, cache=args.cache, log=lambda s: print(s, file=sys.stderr))
    except RemeshError as err:
        return _fail(err)
    print(f"{args.name}: {len(manifest['files'])} files of {manifest['package']} {manifest['version']}")
    return 0
