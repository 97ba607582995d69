"""remeshbench run: run methods on dataset suites, each run isolated and evaluated, into a run
directory (run.json + records.csv, see docs/results-format.md), then write the report.

What runs comes from a TOML spec (remeshbench run SPEC.toml), a shipped preset (--preset paper)
or, with neither, the default preset (the builtin suite, every available method); the flags
below override the spec in every group. Everything is checked before the first task: unknown
methods and suites without meshes stop the run (exit 2) with nothing written; unavailable
methods are named with their install command and recorded as unavailable without running.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import RemeshError


def register(sub) -> None:
    p = sub.add_parser("run", help="run methods on suites into a run directory, then the report",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", nargs="?", help="a TOML run specification (default: the default preset)")
    p.add_argument("--preset", metavar="NAME", help="a shipped spec instead of a file: default, paper")
    p.add_argument("--suite", metavar="NAMES", help="comma-separated dataset suites (see `remeshbench datasets list`)")
    p.add_argument("--methods", metavar="NAMES", help="comma-separated method names, or all-available "
                                     "(see `remeshbench methods`)")
    p.add_argument("--target-vertices", metavar="N[,N...]", help="comma-separated output sizes asked of every method, "
                                             "each capped at max_target_ratio of the input")
    p.add_argument("--max-target-ratio", type=float,
                   metavar="R", help="cap of a target as a fraction of the input's vertices")
    p.add_argument("--repeats", type=int, metavar="N", help="runs of every task")
    p.add_argument("--seed", metavar="S[,S...]", help="comma-separated seeds of the metrics' sampling")
    p.add_argument("--timeout", type=float, metavar="SECONDS", help="seconds per run")
    p.add_argument("--memory-mb", type=int, metavar="MB", help="address-space limit per run")
    p.add_argument("--samples", type=int, metavar="N", help="samples per surface for the sampled distances")
    p.add_argument("--limit", type=int, metavar="N", help="only the first N meshes of each suite")
    p.add_argument("--root", metavar="DIR", help="folder of a folder-based suite (folder, shrec, modelnet, "
                                  "thingi10k, paper-shrec, paper-modelnet)")
    p.add_argument("--no-repair", action="store_true",
                   help="keep the meshes as read (no preparation/repair stage)")
    p.add_argument("--executor", choices=["local", "dask"], help="where tasks run")
    p.add_argument("--jobs", type=int, metavar="N", help="tasks at a time (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing Dask scheduler (--executor dask)")
    p.add_argument("--out", metavar="DIR", help="run directory (default: the spec's, e.g. results/default)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out: finished tasks are skipped")
    p.add_argument("--no-keep-outputs", action="store_true",
                   help="do not keep each task's output mesh in the run directory (saves space; "
                        "the report then has no pictures of meshes)")
    p.add_argument("--no-report", action="store_true", help="do not write the report at the end")
    p.set_defaults(func=run)


def _cli_words(message: str) -> str:
    """Error text in the CLI's words: the datasets API says ``root=``, the user typed ``--root``."""
    return (message.replace("pass root=", "pass --root DIR").replace("needs root=", "needs --root DIR")
            .replace("root=", "--root"))


def _fail(err) -> int:
    print(f"remeshbench run: {type(err).__name__}: {_cli_words(str(err))}", file=sys.stderr)
    return 2


def _ints(text: str, flag: str) -> list[int]:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.spec import SpecError

    try:
        values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise SpecError(f"{flag}: expected comma-separated integers, got {text!r}") from None
    if not values:
        raise SpecError(f"{flag}: expected at least one integer")
    return values


def build_spec(args):
    """The spec of the command line: file or preset, then the flags over every group."""
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.spec import ALL_AVAILABLE, MethodSpec, SpecError, load_preset, load_spec

    if args.spec and args.preset:
        raise SpecError("give a spec file or --preset, not both")
    spec = load_spec(args.spec) if args.spec else load_preset(args.preset or "default")
    flags = []
    if args.suite is not None:
        suites = [s.strip() for s in args.suite.split(",") if s.strip()]
        if not suites:
            raise SpecError("--suite: expected at least one suite name")
        flags.append("--suite")
    if args.methods is not None:
        names = [m.strip() for m in args.methods.split(",") if m.strip()]
        if not names:
            raise SpecError("--methods: expected at least one method name")
        methods = ALL_AVAILABLE if names == [ALL_AVAILABLE] else [MethodSpec(n, n, {}) for n in names]
        flags.append("--methods")
    targets = _ints(args.target_vertices, "--target-vertices") if args.target_vertices else None
    seeds = _ints(args.seed, "--seed") if args.seed is not None else None
    for name, value, minimum in (("--repeats", args.repeats, 1), ("--timeout", args.timeout, 0),
                                 ("--memory-mb", args.memory_mb, 1), ("--samples", args.samples, 1),
                                 ("--limit", args.limit, 1), ("--jobs", args.jobs, 1)):
        if value is not None and (value < minimum or (minimum == 0 and value <= 0)):
            raise SpecError(f"{name}: must be {'> 0' if minimum == 0 else f'>= {minimum}'}, got {value}")
    if args.max_target_ratio is not None and not args.max_target_ratio > 0:
        raise SpecError(f"--max-target-ratio: must be > 0, got {args.max_target_ratio}")
    for g in spec.groups:
        if args.suite is not None:
            g.suites = list(suites)
            g.suite_options = {}  # options of the spec's suites need not fit the new ones
        if args.methods is not None:
            g.methods = methods
        if targets:
            g.targets = list(targets)
        if seeds:
            g.seeds = list(seeds)
        for attr in ("max_target_ratio", "repeats", "timeout", "memory_mb", "samples", "limit",
                     "root"):
            if getattr(args, attr) is not None:
                setattr(g, attr, getattr(args, attr))
        if args.no_repair:
            g.repair = False
    for attr in ("executor", "jobs", "scheduler", "out"):
        if getattr(args, attr) is not None:
            setattr(spec, attr, getattr(args, attr))
    if args.no_keep_outputs:
        spec.keep_outputs = False
    if flags:
        spec.source += " with " + ", ".join(flags)
    if spec.scheduler and spec.executor != "dask":
        raise SpecError("--scheduler needs --executor dask")
    if not spec.out:
        spec.out = "results/" + (Path(args.spec).stem if args.spec else (args.preset or "default"))
    return spec


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench import runner

    say = lambda message: print(message, file=sys.stderr, flush=True)  # noqa: E731
    try:
        spec = build_spec(args)
        plan = runner.plan_run(spec)  # unknown methods, empty suites: stop before anything
        for group, m in plan.unavailable():
            install = f"; install: {m.install}" if m.install and m.install not in m.why else ""
            say(f"remeshbench run: method {m.spec.label!r} (group {group}) is unavailable: "
                f"{m.why}{install}; recorded as `unavailable`, not run")
        out = runner.check_out(spec.out, resume=args.resume)
        runner.load_plan(plan, say)
    except RemeshError as err:
        return _fail(err)
    where = spec.scheduler or f"{spec.effective_jobs()} at a time"
    say(f"{len(plan.tasks)} tasks (groups: {', '.join(g.name for g in spec.groups)}) into {out}, "
        f"executor {spec.executor} ({where})")
    try:
        runner.execute(plan, out, resume=args.resume, log=say)
    except RemeshError as err:
        return _fail(err)
    except KeyboardInterrupt:
        say(f"remeshbench run: interrupted; finished tasks are in {out / 'records.csv'}; "
            f"continue with --resume --out {out}")
        return 130
    print(runner.format_summary(runner.summarize(out)))
    print(f"run directory: {out}")
    return _report(out) if not args.no_report else 0


def _report(out: Path) -> int:
    """Write the report (:func:`remeshbench.reports.write_report`, docs/reports.md) and print its
    path."""
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..reports import write_report
    from .report import csf_field_of

    try:
        paths = write_report(out, field=csf_field_of)
    except Exception as err:  # noqa: BLE001 -- the run's records are safe; say what failed
        print(f"remeshbench run: report failed: {type(err).__name__}: {err} "
              f"(records are in {out}; retry with `remeshbench report {out}`)", file=sys.stderr)
        return 1
    index = next((p for p in paths if Path(p).name == "index.html"), None)
    where = index or (Path(paths[0]).parent if paths else out / "report")
    print(f"report: {where}")
    return 0
