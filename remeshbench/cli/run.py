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
from ._words import cli_words


def register(sub) -> None:
    p = sub.add_parser("run", help="run methods on suites into a run directory, then the report",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", nargs="?", help="a TOML run specification (default: the default preset)")
    from ..bench.spec import list_presets  # light: tomllib and the preset folder

    p.add_argument("--preset", metavar="NAME",
                   help="a shipped spec instead of a file: " + ", ".join(list_presets()))
    p.add_argument("--suite", metavar="NAMES", help="comma-separated dataset suites (see `remeshbench datasets list`)")
    p.add_argument("--methods", metavar="NAMES", help="comma-separated method names, or all-available "
                                     "(see `remeshbench methods`)")
    p.add_argument("--target-vertices", metavar="N[,N...]", help="comma-separated output sizes asked of every method "
                                             "(capped only where a group sets max_target_ratio)")
    p.add_argument("--max-target-ratio", type=_ratio, metavar="R|none",
                   help="cap of a target as a fraction of the input's vertices; none: no cap")
    p.add_argument("--window", metavar="LOW,HIGH",
                   help="accepted output sizes as fractions of the target, for every method "
                        "(default the paper's 0.9,1.3; docs/protocol.md)")
    p.add_argument("--repeats", type=int, metavar="N", help="runs of every task")
    p.add_argument("--seed", metavar="S[,S...]", help="comma-separated seeds of the metrics' sampling")
    p.add_argument("--timeout", type=float, metavar="SECONDS",
                   help="CPU seconds per task (its processes' user + system time, so a status "
                        "does not depend on the machine's load); a wall-clock backstop of "
                        "10 x this ends tasks that hang without using CPU")
    p.add_argument("--memory-mb", type=int, metavar="MB",
                   help="memory cap per task (address space of each process, resident memory "
                        "of all); default a quarter of the machine's memory, 0 for none")
    p.add_argument("--samples", type=int, metavar="N", help="samples per surface for the sampled distances")
    p.add_argument("--limit", type=int, metavar="N", help="only the first N meshes of each suite")
    p.add_argument("--root", metavar="DIR", help="folder of a folder-based suite (folder, shrec, modelnet, "
                                  "thingi10k, paper-shrec, paper-modelnet)")
    p.add_argument("--classes", metavar="NAMES", help="comma-separated ModelNet classes (suite "
                                                   "modelnet; default: every class)")
    p.add_argument("--splits", metavar="NAMES", help="comma-separated ModelNet splits (suite modelnet; "
                                                  "default: train,test)")
    p.add_argument("--no-repair", action="store_true",
                   help="keep the meshes as read (no preparation/repair stage)")
    p.add_argument("--executor", choices=["local", "dask"], help="where tasks run")
    p.add_argument("--jobs", type=int, metavar="N", help="tasks at a time (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing Dask scheduler (--executor dask)")
    p.add_argument("--out", metavar="DIR", help="run directory (default: the spec's, e.g. results/default)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out: finished tasks are skipped")
    p.add_argument("--no-knob-cache", action="store_true",
                   help="do not start size searches from the knob values earlier runs on this "
                        "machine found (every try is recorded either way)")
    p.add_argument("--no-keep-outputs", action="store_true",
                   help="do not keep each task's output mesh in the run directory (saves space; "
                        "the report then has no pictures of meshes)")
    p.add_argument("--no-report", action="store_true", help="do not write the report at the end")
    p.add_argument("--dry-run", action="store_true",
                   help="plan only: load the meshes, print the tasks per group and method "
                        "(runnable, unavailable, targets, repeats), run nothing, write nothing")
    p.set_defaults(func=run)


def _fail(err) -> int:
    print(f"remeshbench run: {type(err).__name__}: {cli_words(str(err))}", file=sys.stderr)
    return 2


_NO_CAP = "none"


def _ratio(text: str):
    """``--max-target-ratio``: a positive number, or ``none`` (no cap)."""
    if text.strip().lower() == _NO_CAP:
        return _NO_CAP
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'none', got {text!r}") from None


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


def _window(text: str) -> tuple[float, float]:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.spec import SpecError

    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise SpecError(f"--window: expected LOW,HIGH (e.g. 0.95,1.05), got {text!r}") from None
    if not 0 < lo <= 1 <= hi:
        raise SpecError(f"--window: expected 0 < LOW <= 1 <= HIGH, got {text!r}")
    return lo, hi


def _names(text: str, flag: str) -> list[str]:
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..bench.spec import SpecError

    names = [x.strip() for x in text.split(",") if x.strip()]
    if not names:
        raise SpecError(f"{flag}: expected at least one name")
    return names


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
    window = _window(args.window) if args.window is not None else None
    for name, value, minimum in (("--repeats", args.repeats, 1), ("--timeout", args.timeout, 0),
                                 ("--samples", args.samples, 1),
                                 ("--limit", args.limit, 1), ("--jobs", args.jobs, 1)):
        if value is not None and (value < minimum or (minimum == 0 and value <= 0)):
            raise SpecError(f"{name}: must be {'> 0' if minimum == 0 else f'>= {minimum}'}, got {value}")
    if args.memory_mb is not None and args.memory_mb < 0:
        raise SpecError(f"--memory-mb: must be >= 0 (0: no cap), got {args.memory_mb}")
    if args.max_target_ratio not in (None, _NO_CAP) and not args.max_target_ratio > 0:
        raise SpecError(f"--max-target-ratio: must be > 0 or none, got {args.max_target_ratio}")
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
        if window:
            g.window = window
        for attr in ("max_target_ratio", "repeats", "timeout", "memory_mb", "samples", "limit",
                     "root"):
            if getattr(args, attr) is not None:
                setattr(g, attr, getattr(args, attr))
        if args.max_target_ratio == _NO_CAP:
            g.max_target_ratio = None
        for attr in ("classes", "splits"):  # options of the modelnet suite (others ignore them)
            if getattr(args, attr) is not None:
                g.suite_options[attr] = _names(getattr(args, attr), f"--{attr}")
        if args.no_repair:
            g.repair = False
    for attr in ("executor", "jobs", "scheduler", "out"):
        if getattr(args, attr) is not None:
            setattr(spec, attr, getattr(args, attr))
    if args.no_knob_cache:
        spec.knob_cache = False
        flags.append("--no-knob-cache")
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

    say = lambda message: print(cli_words(message), file=sys.stderr, flush=True)  # noqa: E731
    try:
        spec = build_spec(args)
        plan = runner.plan_run(spec)  # unknown methods, empty suites: stop before anything
        for group, m in plan.unavailable():
            install = f"; install: {m.install}" if m.install and m.install not in m.why else ""
            say(f"remeshbench run: method {m.spec.label!r} (group {group}) is unavailable: "
                f"{m.why}{install}; recorded as `unavailable`, not run")
        if args.dry_run:
            runner.load_plan(plan, say)
            print(format_plan(plan))
            return 0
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


def format_plan(plan) -> str:
    """The tasks of a loaded plan, one line per (group, method): what ``--dry-run`` prints."""
    lines, total = [], {}
    header = f"{'group':<12}{'method':<24}{'tasks':>6}{'runnable':>9}  targets; repeats; meshes"
    lines += [header, "-" * len(header)]
    for group in plan.spec.groups:
        for m in plan.methods.get(group.name, []):
            tasks = [t for t in plan.tasks if t.group == group.name and t.method == m.spec.label]
            runnable = sum(t.available for t in tasks)
            targets = ", ".join(f"{n:,}" for n in sorted({t.target for t in tasks}))
            meshes = len({t.mesh for t in tasks})
            lines.append(f"{group.name:<12}{m.spec.label:<24}{len(tasks):>6}{runnable:>9}  "
                         f"{targets or '-'}; {group.repeats}; {meshes}")
            total[group.name] = total.get(group.name, 0) + len(tasks)
    runnable = sum(t.available for t in plan.tasks)
    lines.append(f"{len(plan.tasks)} tasks, {runnable} runnable, "
                 f"{len(plan.tasks) - runnable} unavailable (recorded without running); "
                 + ", ".join(f"{g} {n}" for g, n in total.items()) + "; nothing run (--dry-run)")
    return "\n".join(lines)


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
    _print_claims(out)
    print(f"report: {where}")
    return 0


def _print_claims(out: Path) -> None:
    """The paper's claims judged against its comparison set, one line each (claims.md has both
    sections and the details)."""
    # start-up cost: `remeshbench --help` imports every subcommand's module
    from ..reports.claims import SECTION_TITLES, PAPER_SECTION, claim_lines, paper_claims
    from ..results import load_run

    lines = claim_lines(paper_claims(load_run(out)), PAPER_SECTION)
    if lines:
        print(f"claims, {SECTION_TITLES[PAPER_SECTION]}:")
        for line in lines:
            print(f"  {line}")
