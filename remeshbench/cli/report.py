"""``remeshbench report RUN_DIR [--out DIR] [--format md,tex,csv,html] [--methods A,B]``: the
leaderboard, the paper's Tables 1-5, its charts and pictures of meshes (Figs. 4, 9/10, 11-17), a
gallery and index.html from a finished (or partial) run directory, redone from the kept meshes
without rerunning anything."""

from __future__ import annotations

import inspect
import sys

from ..errors import RemeshError


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="tables, figures and index.html of a run directory",
                              description="The leaderboard, the paper's Tables 1-5, its charts "
                                          "(Figs. 12, 13, 15, 16) and pictures of the run's "
                                          "kept meshes (Figs. 4, 9/10, 11, 13, 14, 17), a "
                                          "gallery and index.html from a run directory "
                                          "(docs/reports.md).")
    p.add_argument("run_dir", help="run directory (run.json + records.csv) or a results.json")
    p.add_argument("--out", default=None, help="output directory (default: RUN_DIR/report)")
    p.add_argument("--format", default="md,tex,csv,html",
                   help="comma-separated table formats and the page: md, tex, csv, html "
                        "(figures are always PNG and SVG)")
    p.add_argument("--distance", choices=("sampled", "vertex"), default="sampled",
                   help="distance convention of table1/table3 (the other goes to "
                        "table1_<other>, table3_<other>)")
    p.add_argument("--units", choices=("abs", "diag"), default="abs",
                   help="absolute distances (default, as beside the paper's) or fractions of "
                        "the bounding-box diagonal")
    p.add_argument("--statistic", choices=("median", "best"), default="median",
                   help="how Table 5 combines timing repeats")
    p.add_argument("--layout", choices=("auto", "wide", "rows"), default="auto",
                   help="Tables 1-4: the paper's layout (wide: a column group per method), "
                        "methods as rows (rows), or wide up to 8 methods (auto)")
    p.add_argument("--methods", metavar="A,B,...",
                   help="only these method labels in every table, figure and the leaderboard "
                        "(colours stay those of the whole run)")
    p.add_argument("--no-pictures", action="store_true",
                   help="do not draw pictures of meshes (faster; their figures say so)")
    p.add_argument("--quiet", action="store_true", help="do not list the written files")
    p.set_defaults(func=run)


def csf_field_of(vertices, faces, params):
    """Fig. 4's field: csf's Eq. 1 curvature and its CSF on a mesh, with a run's csf
    parameters (those :func:`remeshbench.methods.csf.csf_field` takes); the cleaned mesh the
    arrays refer to. Handed to the reports, which do not import methods."""
    from ..methods.csf import csf_field  # at first use: the command line starts without it

    known = inspect.signature(csf_field).parameters
    field = csf_field(vertices, faces, **{k: v for k, v in (params or {}).items()
                                          if k in known and k not in ("vertices", "faces")})
    return field["vertices"], field["faces"], field["raw"], field["smoothed"]


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..reports import write_report

    formats = [f for f in args.format.split(",") if f.strip()]
    log = None if args.quiet else (lambda line: print(line, file=sys.stderr))
    methods = [m for m in args.methods.split(",") if m.strip()] if args.methods else None
    try:
        paths = write_report(args.run_dir, args.out, formats, log, distance=args.distance,
                             units=args.units, statistic=args.statistic, methods=methods,
                             field=csf_field_of, pictures=not args.no_pictures,
                             layout=args.layout)
    except RemeshError as exc:
        print(f"remeshbench report: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    index = [p for p in paths if p.name == "index.html"]
    print(f"report: {len(paths)} files in {paths[0].parent if paths else args.out}"
          + (f"; open {index[0]}" if index else ""))
    return 0
