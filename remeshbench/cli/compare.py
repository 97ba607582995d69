"""``remeshbench compare BASE NEW``: what changed between two runs, task by task and per method,
each metric judged by its declared direction and noise, times by a test on the repeats. A gate
for a CI: exit 0 clean, 1 a regression (a task worse, newly failing, missing from NEW or new in
it, or an unfinished run), 2 could not compare (a run that does not load or has no records, a bad
option). The last line on stderr is the summary a CI log shows."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import RemeshError
from ..results import TIMES, noise_groups


def _thresholds_epilog() -> str:
    lines = ["default thresholds (each metric's declared noise, remeshbench.results.METRICS;",
             "a change within it is 'unchanged'; absolute, % relative to BASE, a+b% the larger):"]
    for text, names in noise_groups():
        label = "0 (exact)" if text == "0" else text
        lines.append(f"  {label:>9}  {', '.join(names)}")
    factors = sorted({info.noise for info in TIMES.values()})
    lines += [f"  times ({', '.join(TIMES)}): a factor beyond {'/'.join(factors)} AND a one-sided",
              "  Mann-Whitney U test on the repeats (p <= 0.05) AND a 95% bootstrap interval of",
              "  the factor excluding 1; fewer than 3 repeats a side: 'noisy', not judged.",
              "metrics without a direction (vertices, faces, euler, ...) are judged only when",
              "--threshold names them; docs/protocol.md gives the reasons."]
    return "\n".join(lines)


def register(sub) -> None:
    p = sub.add_parser("compare", help="compare two runs (regressions, fixes, new failures)",
                       description=__doc__, epilog=_thresholds_epilog(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("base", help="BASE run directory or result file")
    p.add_argument("new", help="NEW run directory or result file")
    p.add_argument("--threshold", action="append", default=[], metavar="METRIC=VALUE[%]",
                   help="change that counts for METRIC instead of its declared noise: absolute "
                        "(Q_min=0.02) or relative to BASE (Hd=10%%, seconds=20%%); repeatable")
    p.add_argument("--metric", action="append", default=None, metavar="NAME",
                   help="judge only these metrics (repeatable; default: all with a direction, "
                        "and the times)")
    p.add_argument("--allow-missing", action="store_true",
                   help="tasks of one run only (a dropped or added method or mesh) and an "
                        "unfinished run do not fail the comparison")
    p.add_argument("--skip-changed", action="store_true",
                   help="leave out of the verdict the pairs whose method version, parameters, "
                        "input checksum or seed changed (default: compared, and marked)")
    p.add_argument("--strict", action="store_true",
                   help="bit-level: every metric column with a zero threshold, any difference "
                        "(better included) fails; times are not judged")
    p.add_argument("--limit-noise", type=float, default=None, metavar="FACTOR",
                   help="an ok <-> timeout pair whose ok run used more than the CPU limit / "
                        "FACTOR is 'at the limit', not a regression or a fix (default 2, the "
                        "measured LIMIT_NOISE of remeshbench.bench.limits; 1 turns it off)")
    p.add_argument("--format", choices=("md", "json", "html"), default="md")
    p.add_argument("--out", help="write the output to this file instead of stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.compare import compare_runs, parse_threshold
    from ..bench.compare_report import render_html, render_json, render_markdown, summary_line

    try:
        thresholds = dict(parse_threshold(t) for t in args.threshold)
        comparison = compare_runs(args.base, args.new, thresholds=thresholds, metrics=args.metric,
                                  allow_missing=args.allow_missing,
                                  skip_changed=args.skip_changed, strict=args.strict,
                                  **({} if args.limit_noise is None
                                     else {"limit_noise": args.limit_noise}))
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
    print(f"remeshbench compare: {comparison.verdict}: {summary_line(comparison)}",
          file=sys.stderr)
    return comparison.exit_code
