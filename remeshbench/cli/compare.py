"""``remeshbench compare BASE NEW``: what changed between two runs, task by task and per method,
each metric judged by its declared direction; exit 1 when a threshold is crossed or a task newly
fails (so it can gate a CI), 2 for bad input."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import RemeshError


def register(sub) -> None:
    p = sub.add_parser("compare", help="compare two runs (regressions, fixes, new failures)",
                       description=__doc__)
    p.add_argument("base", help="BASE run directory or result file")
    p.add_argument("new", help="NEW run directory or result file")
    p.add_argument("--threshold", action="append", default=[], metavar="METRIC=VALUE[%]",
                   help="change that counts for METRIC: absolute (Q_min=0.02) or relative to "
                        "BASE (Hd=10%%, seconds=20%%); repeatable. Defaults: any change beyond "
                        "float noise for quality metrics, 10%% (and outside the spread of "
                        "repeats) for times")
    p.add_argument("--metric", action="append", default=None, metavar="NAME",
                   help="judge only these metrics (repeatable; default: all with a direction)")
    p.add_argument("--ignore-version", action="store_true",
                   help="compare tasks whose method version differs (a version bump)")
    p.add_argument("--format", choices=("md", "json", "html"), default="md")
    p.add_argument("--out", help="write the output to this file instead of stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.compare import (compare_runs, parse_threshold, render_html, render_json,
                                 render_markdown)

    try:
        thresholds = dict(parse_threshold(t) for t in args.threshold)
        comparison = compare_runs(args.base, args.new, thresholds=thresholds, metrics=args.metric,
                                  ignore=("method_version",) if args.ignore_version else ())
    except RemeshError as err:
        print(f"remeshbench compare: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    render = {"md": render_markdown, "json": render_json, "html": render_html}[args.format]
    text = render(comparison)
    if args.out:
        Path(args.out).write_text(text)
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 1 if comparison.failed else 0
