"""``remeshbench history RUN_DIR... --metric NAME``: one metric over many runs, ordered by
remeshbench version, date and commit (from each run's environment), as a table and, with
``--plot FILE.png|FILE.svg``, a plot."""

from __future__ import annotations

import sys

from ..errors import RemeshError


def register(sub) -> None:
    p = sub.add_parser("history", help="one metric over many runs (a table and a plot)",
                       description=__doc__)
    p.add_argument("runs", nargs="+", help="run directories or result files")
    p.add_argument("--metric", required=True, help="metric column, e.g. Q_min, Hd, seconds")
    p.add_argument("--method", help="only this method (label)")
    p.add_argument("--mesh", help="only this mesh id")
    p.add_argument("--per-mesh", action="store_true", help="one series per (method, mesh)")
    p.add_argument("--order", choices=("version", "date", "given"), default="version")
    p.add_argument("--format", choices=("md", "csv", "json"), default="md")
    p.add_argument("--plot", metavar="FILE", help="write a plot (.png or .svg)")
    p.set_defaults(func=run)


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.history import load_history, plot_history, render_table

    try:
        history = load_history(args.runs, args.metric, method=args.method, mesh=args.mesh,
                               per_mesh=args.per_mesh, order=args.order)
        sys.stdout.write(render_table(history, args.format))
        if args.plot:
            print(f"wrote {plot_history(history, args.plot)}", file=sys.stderr)
    except RemeshError as err:
        print(f"remeshbench history: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    return 0
