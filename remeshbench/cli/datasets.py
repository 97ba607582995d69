"""``remeshbench datasets``: list suites and meshes, show one mesh, install a Debian data source.

    remeshbench datasets list [--json] [--suite NAME] [--root DIR] [--no-repair]
    remeshbench datasets show ID [--json] [--root DIR] [--no-repair]
    remeshbench datasets install {cgal,glmark2,all} [--cache DIR] [--force] [--no-prepare]

Meshes are prepared when loaded (cleaned, then non-manifold edges/vertices cut, orientation made
coherent, small components dropped; recorded under "preparation"); --no-repair keeps the strict
behaviour (cleaning only).
"""

from __future__ import annotations

import json
import sys
import time

from ..errors import RemeshError


def register(sub) -> None:
    p = sub.add_parser("datasets", help="list, show and install benchmark meshes", description=__doc__,
                       formatter_class=__import__("argparse").RawDescriptionHelpFormatter)  # fmt: skip
    dsub = p.add_subparsers(dest="datasets_command", required=True)

    lp = dsub.add_parser("list", help="suites, or the members of one suite (nothing is loaded)")
    lp.add_argument("--suite", help="list this suite's members (see `datasets list`)")
    lp.add_argument("--root", help="user folder for paper-*/shrec/modelnet/thingi10k/folder suites")
    lp.add_argument("--json", action="store_true", help="machine-readable output")
    lp.add_argument("--no-repair", action="store_true",
                    help="strict loading, no repair (changes which meshes the `real` suite keeps)")
    lp.set_defaults(func=cmd_list)

    sp = dsub.add_parser("show", help="load one mesh: checksums, cleaning, topology")
    sp.add_argument("id", help="mesh id, e.g. pymeshlab/bunny, procedural/torus-n5000-s0, cgal/elephant")
    sp.add_argument("--root", help="user folder for shrec/modelnet/thingi10k ids")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--no-repair", action="store_true", help="strict loading: cleaning only, no repair")
    sp.set_defaults(func=cmd_show)

    ip = dsub.add_parser("install", help="download Debian data packages into the cache")
    ip.add_argument("name", help="cgal (libcgal-demo, 143 meshes), glmark2 (glmark2-data bunny) or all "
                                 "(both, skipping installed ones, then prepares the `real` suite)")
    ip.add_argument("--cache", help="cache directory (default: $REMESHBENCH_CACHE or ~/.cache/remeshbench)")
    ip.add_argument("--force", action="store_true", help="`all`: reinstall sources already installed")
    ip.add_argument("--no-prepare", action="store_true", help="`all`: do not prepare the `real` suite")
    ip.set_defaults(func=cmd_install)


def _fail(err) -> int:
    print(f"remeshbench datasets: {type(err).__name__}: {err}", file=sys.stderr)
    return 2


def cmd_list(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from .. import datasets

    try:
        if args.suite is None:
            suites = []
            for name, desc in datasets.list_suites().items():
                if name == "real":  # resolving it prepares every candidate: only on request
                    suites.append({"name": name, "description": desc, "members": 0, "available": 0,
                                   "note": "see `datasets list --suite real`"})  # fmt: skip
                    continue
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
        suite = datasets.suite(args.suite, root=args.root, repair=not args.no_repair)
    except RemeshError as err:
        return _fail(err)
    if args.json:
        print(json.dumps(suite.info(), indent=1, default=str))
        return 0
    print(f"suite {suite.name}: {suite.description}")
    if suite.note:
        print(f"note: {suite.note}")
    for e in suite.entries:
        state = "ok" if e.available else f"UNAVAILABLE: {e.unavailable}"
        print(f"  {e.id:40s} {e.source:10s} {state}")
        if e.card:
            print(f"      stand-in: {e.card}")
    for m in suite.missing:
        print(f"  {m.id:40s} {'-':10s} MISSING: {m.reason}")
    if suite.excluded:
        print(f"  ({len(suite.excluded)} candidates excluded; --json lists them with the reason)")
    return 0


def cmd_show(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from .. import datasets

    try:
        entry = datasets.get(args.id, root=args.root, repair=not args.no_repair)
        mesh = entry.load()
    except RemeshError as err:
        return _fail(err)
    info = {**mesh.info(), "description": entry.description, "tags": list(entry.tags)}
    steps = mesh.preparation.get("steps") or {}
    if entry.expected and (args.no_repair or not steps.get("changed")):  # stated: of the strict load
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
    print(f"            {mesh.sha256_arrays} (prepared arrays)")
    print(f"  cleaning: {mesh.cleaning.summary()}")
    print(f"  prepared: {mesh.preparation.get('summary', '-')} (cache: {mesh.preparation.get('cache', '-')})")
    if mesh.preparation.get("sha256_before") != mesh.sha256_arrays:
        print(f"            {mesh.preparation.get('sha256_before')} (arrays as read)")
    print(
        f"  topology: {t['vertices']} vertices, {t['faces']} faces, {t['components']} component(s), "
        f"{t['boundary_loops']} boundary loop(s), genus {t['genus']}, "
        f"{'manifold' if t['edge_manifold'] and t['vertex_manifold'] else 'NON-MANIFOLD'}, "
        f"{'oriented' if t['oriented'] else 'inconsistently oriented'}"
    )
    for note in mesh.notes:
        print(f"  note:     {note}")
    if "matches_expected" in info:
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
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from .. import datasets

    if args.name == "all":
        return _install_all(args)
    try:
        manifest = datasets.install(args.name, cache=args.cache, log=lambda s: print(s, file=sys.stderr))
    except RemeshError as err:
        return _fail(err)
    print(f"{args.name}: {len(manifest['files'])} files of {manifest['package']} {manifest['version']}")
    return 0


def _install_all(args) -> int:
    """Every Debian source (installed ones skipped unless --force), then the `real` suite prepared.

    Exit 0 when every source is installed at the end, 1 when some could not be (each failure is
    printed; nothing else stops): scripts/post-setup.sh turns that into a warning.
    """

    # start-up cost: `remeshbench --help` imports every subcommand's module
    from .. import datasets
    from ..datasets import debian

    say = lambda s: print(s, file=sys.stderr)  # noqa: E731
    failed = []
    for name in debian.DEBIAN_SOURCES:
        manifest = debian.installed_manifest(name, args.cache)
        if manifest is not None and not args.force:
            print(f"{name}: already installed ({len(manifest['files'])} files of {manifest['package']} "
                  f"{manifest['version']})")  # fmt: skip
            continue
        try:
            manifest = datasets.install(name, cache=args.cache, log=say)
            print(f"{name}: {len(manifest['files'])} files of {manifest['package']} {manifest['version']}")
        except RemeshError as err:
            failed.append(name)
            print(f"remeshbench datasets: {name}: not installed: {type(err).__name__}: {err}", file=sys.stderr)
    if not args.no_prepare:
        t = time.perf_counter()
        try:
            suite = datasets.suite("real", cache=args.cache)
            print(f"real: {len(suite.entries)} meshes prepared and cached in {time.perf_counter() - t:.1f} s "
                  f"({len(suite.missing)} not loadable, {len(suite.excluded)} excluded)")  # fmt: skip
        except RemeshError as err:
            return _fail(err)
    return 1 if failed else 0
