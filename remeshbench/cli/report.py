"""``remeshbench report RUN_DIR [--out DIR] [--format md,tex,csv,html]``: the paper's Tables 1-5,
Figures 12, 13, 15, 16 and index.html from a finished (or partial) run directory."""

from __future__ import annotations

import sys

from ..errors import RemeshError


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="tables, figures and index.html of a run directory",
                              description="The paper's Tables 1-5, Figures 12, 13, 15, 16 "
                                          "and a self-contained index.html from a run "
                                          "directory (docs/reports.md).")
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
    p.add_argument("--quiet", action="store_true", help="do not list the written files")
    p.set_defaults(func=run)


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..reports import write_report

    formats = [f for f in args.format.split(",") if f.strip()]
    log = None if args.quiet else (lambda line: print(line, file=sys.stderr))
    try:
        paths = write_report(args.run_dir, args.out, formats, log, distance=args.distance,
                             units=args.units, statistic=args.statistic)
    except RemeshError as exc:
        print(f"remeshbench report: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    index = [p for p in paths if p.name == "index.html"]
    print(f"report: {len(paths)} files in {paths[0].parent if paths else args.out}"
          + (f"; open {index[0]}" if index else ""))
    return 0
