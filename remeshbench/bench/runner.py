"""The benchmark runner: a spec's tasks, isolated, evaluated, appended to a run directory.

Stages (the CLI calls them in this order so that every check comes before the first task):

1. :func:`~remeshbench.bench.plan.resolve_methods` -- unknown names stop the run;
2. :func:`~remeshbench.bench.plan.resolve_suites` -- a suite with no mesh stops the run;
3. :func:`check_out` -- the run directory must be writable (and not hold a run, unless resumed);
4. :func:`~remeshbench.bench.plan.load_meshes` and :func:`~remeshbench.bench.plan.build_tasks`;
5. :func:`execute` -- unavailable methods get ``unavailable`` records without running; tasks of
   ordinary groups run ``jobs`` at a time, longest first; tasks of ``timing`` groups after them,
   one at a time; each record is appended as its task finishes; finished tasks are skipped on
   resume; size searches start from the knob cache.

:func:`run_spec` does all of it in one call (the Python API).
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path

import pandas as pd

from ..errors import InvalidInputError
from ..results import RunWriter, Status, load_run, utc_timestamp
from .environment import capture_environment
from .executors import make_executor, unavailable_record
from .knob_cache import KnobTable, knob_cache_path
from .limits import (LIMIT_NOISE, MEMORY_FRACTION, default_memory_mb, machine_memory_mb,
                     recorded_cpu_limits)
from .plan import (BenchMesh, EmptySuiteError, Task, UnknownMethodError, build_tasks,
                   load_meshes, resolve_methods, resolve_suites, targets_for)
from .progress import Progress
from .schedule import order_by_cost
from .spec import RunSpec, parse_spec
from .summary import common_medians, failures_text

__all__ = ["BenchMesh", "Task", "Plan", "UnknownMethodError", "EmptySuiteError", "plan_run",
           "plan_for_meshes", "load_plan",
           "check_out", "execute", "run_spec", "summarize", "format_summary", "targets_for"]


@dataclasses.dataclass
class Plan:
    """Everything decided before the first task."""

    spec: RunSpec
    methods: dict  # group -> [ResolvedMethod]
    suites: dict  # (group, suite) -> Suite
    meshes: dict = dataclasses.field(default_factory=dict)  # (group, suite) -> [BenchMesh]
    mesh_failures: list = dataclasses.field(default_factory=list)
    tasks: list = dataclasses.field(default_factory=list)
    load_seconds: float = 0.0  # reading the meshes while planning

    def unavailable(self) -> list:
        """(group, ResolvedMethod) of every method that cannot run here."""
        return [(g, m) for g, ms in self.methods.items() for m in ms if not m.available]


def plan_run(spec: RunSpec) -> Plan:
    """Stages 1-2: methods and suites resolved (nothing loaded, nothing written).

    Raises
    ------
    UnknownMethodError, EmptySuiteError, InvalidInputError
    """
    methods = resolve_methods(spec)
    return Plan(spec, methods, resolve_suites(spec))


def plan_for_meshes(meshes, methods, *, group: str = "quality", suite: str = "arrays",
                    **keys) -> Plan:
    """A plan over meshes already in memory (no dataset suite): the Python API's way to run
    methods on one's own arrays, e.g. ``execute(plan_for_meshes([("m", V, F)], ["csf"],
    targets=[1000]), "results/mine")``.

    Parameters
    ----------
    meshes : list
        :class:`BenchMesh` or ``(id, vertices (n, 3), faces (m, 3))``.
    methods : list or "all-available"
        As a spec's ``methods`` (names or ``{name, label, params}``).
    group, suite : str
        The records' ``group`` and ``suite``.
    **keys
        Any other key of a spec group (``targets``, ``samples``, ``window``, ``timeout``, ...).

    Raises
    ------
    SpecError, UnknownMethodError
    """
    spec = parse_spec({"groups": {group: {"suites": [suite], "methods": methods, **keys}}},
                      "plan_for_meshes")
    resolved = resolve_methods(spec)
    members = [m if isinstance(m, BenchMesh) else BenchMesh(m[0], suite, m[1], m[2])
               for m in meshes]
    plan = Plan(spec, resolved, {}, meshes={(group, suite): members})
    plan.tasks = build_tasks(spec, resolved, plan.meshes)
    return plan


def load_plan(plan: Plan, log=None) -> Plan:
    """Stage 4: load the meshes and build the tasks.

    Raises
    ------
    EmptySuiteError
        No mesh of any suite could be loaded (the reasons are in the message).
    """
    t = time.perf_counter()
    plan.meshes, plan.mesh_failures = load_meshes(plan.suites, log)
    plan.load_seconds = time.perf_counter() - t
    if not any(plan.meshes.values()):
        reasons = "; ".join(f"{f['id']}: {f['reason']}" for f in plan.mesh_failures[:3])
        raise EmptySuiteError(f"no mesh could be loaded ({reasons})")
    plan.tasks = build_tasks(plan.spec, plan.methods, plan.meshes)
    return plan


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_out(path, *, resume: bool = False) -> Path:
    """Stage 3: the run directory can be written and does not hold a run (unless ``resume``),
    checked without creating anything.

    Raises
    ------
    InvalidInputError
        Not writable, not a directory, or already holding records without ``resume``.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InvalidInputError(f"--out {path}: exists and is not a directory")
    base = _nearest_existing(path)
    if not base.is_dir():
        raise InvalidInputError(f"--out {path}: {base} is not a directory")
    # Try it (os.access says yes to root everywhere, also on read-only file systems), then
    # remove what the try created: a run stopped by a later check leaves nothing behind.
    created = []
    try:
        for p in reversed([path.absolute(), *path.absolute().parents]):
            if not p.exists():
                p.mkdir()
                created.append(p)
        probe = path / ".write-probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InvalidInputError(f"--out {path}: not writable ({exc.strerror or exc})") from None
    finally:
        for p in reversed(created):
            try:
                p.rmdir()
            except OSError:
                pass
    records = path / "records.csv"
    if records.exists() and records.stat().st_size > 0 and not resume:
        raise InvalidInputError(f"--out {path} already holds a run (records.csv); pass --resume "
                                "to continue it or choose another --out")
    return path


def _meta(plan: Plan, executor_info: dict, started: str, previous: dict | None) -> dict:
    meshes: dict = {}
    for (group, suite), members in plan.meshes.items():
        for m in members:
            entry = meshes.setdefault(m.id, {**m.meta, "sha256": m.sha256, "suites": [], "groups": []})
            if suite not in entry["suites"]:
                entry["suites"].append(suite)
            if group not in entry["groups"]:
                entry["groups"].append(group)
    timing = [g.name for g in plan.spec.groups if g.timing]
    notes = []
    if timing:
        notes.append(f"tasks of the timing group{'s' if len(timing) > 1 else ''} "
                     f"{', '.join(timing)} ran one at a time, after the other groups, so their "
                     "seconds do not compete with other tasks")
    others = [g.name for g in plan.spec.groups if not g.timing]
    if others:
        width = executor_info.get("jobs") or executor_info.get("workers")
        notes.append(f"tasks of {', '.join(others)} ran up to {width} at a time "
                     f"({executor_info.get('executor')}); their seconds are indicative")
    for group, m in plan.unavailable():
        notes.append(f"{m.spec.label} ({group}) is unavailable here: {m.why}"
                     + (f"; install: {m.install}" if m.install and m.install not in m.why else ""))
    meta = {
        "spec": plan.spec.to_dict(),
        "environment": capture_environment(),
        "executor": executor_info,
        "started": started,
        "finished": None,
        "seeds": sorted({s for g in plan.spec.groups for s in g.seeds}),
        "methods": {g: [{"label": m.spec.label, "name": m.spec.name, "params": m.spec.params,
                         "version": m.version, "available": m.available, "why": m.why,
                         "install": m.install} for m in ms] for g, ms in plan.methods.items()},
        "suites": {name: {"description": getattr(s, "description", ""),
                          "standin_for": getattr(s, "standin_for", None),
                          "note": getattr(s, "note", ""), "repair": getattr(s, "repair", None),
                          "members": len(s.entries),
                          "excluded": [list(x) for x in getattr(s, "excluded", [])]}
                   for (_, name), s in plan.suites.items()},
        "meshes": meshes,
        "mesh_failures": plan.mesh_failures,
        "tasks_total": len(plan.tasks),
        "notes": notes,
    }
    if previous:  # a resumed run keeps when it first started
        meta["started"] = previous.get("started", started)
        meta["resumed"] = list(previous.get("resumed", [])) + [started]
    return meta


def _limits_meta(plan: Plan) -> dict:
    """run.json's ``limits``: what each group's tasks ran under, the default memory cap named."""
    groups = {}
    for g in plan.spec.groups:
        if g.memory_mb is None:
            memory, source = default_memory_mb(), (
                f"default: {MEMORY_FRACTION:g} of the machine's {machine_memory_mb()} MB")
        elif g.memory_mb == 0:
            memory, source = None, "none (memory_mb = 0)"
        else:
            memory, source = g.memory_mb, "memory_mb"
        groups[g.name] = {"cpu_seconds": g.timeout, "wall_seconds": g.timeout * g.wall_backstop,
                          "wall_backstop": g.wall_backstop, "memory_mb": memory,
                          "memory_source": source}
    return {"judged_on": "CPU time (user + system) of the task's process group, children "
                         "included; wall_seconds is a backstop for hangs that use no CPU",
            "groups": groups}


class _Phases:
    """Seconds summed over the tasks of a run, by phase (run.json ``phases``)."""

    NAMES = ("startup", "search_tries", "final_run", "ended_by_limit", "metrics", "write")

    def __init__(self, load_seconds: float = 0.0):
        self.sums = {name: 0.0 for name in self.NAMES}
        self.load_seconds = load_seconds
        self.tasks = 0
        self.cpu = 0.0

    def add(self, row: dict, write_seconds: float) -> None:
        def num(key):
            x = row.get(key)
            return float(x) if isinstance(x, (int, float)) and x == x else 0.0

        task, search, final, metrics = (num("task_seconds"), num("search_seconds"),
                                        num("seconds"), num("eval_seconds"))
        if row.get("status") == Status.UNAVAILABLE:
            return
        self.tasks += 1
        self.cpu += num("cpu_seconds")
        self.sums["write"] += write_seconds
        self.sums["metrics"] += metrics
        if search <= 0:  # killed by a limit, crashed: how its time split is unknown
            self.sums["ended_by_limit"] += max(0.0, task - metrics)
            return
        self.sums["search_tries"] += max(0.0, search - final)
        self.sums["final_run"] += final
        # everything else of the task: process start, input and output, checks, limits
        self.sums["startup"] += max(0.0, task - search - metrics)

    def describe(self, extra: dict) -> dict:
        return {"tasks": self.tasks, "load": self.load_seconds + extra.get("reload_seconds", 0.0),
                **self.sums, **extra, "cpu_of_tasks": self.cpu}


def execute(plan: Plan, out, *, resume: bool = False, log=None, progress_stream=None,
            tty: bool | None = None, executor=None) -> Path:
    """Stage 5: run the plan's tasks into the run directory ``out``; returns its path.

    Tasks of ordinary groups run longest first (:mod:`~remeshbench.bench.schedule`), each size
    search starting from what earlier tasks learnt (:mod:`~remeshbench.bench.knob_cache`: the
    machine's knob cache unless ``spec.knob_cache`` is false, the resumed records, this run).

    Parameters
    ----------
    executor : object, optional
        An executor (:mod:`~remeshbench.bench.executors`); default: the spec's.
    """
    say = log or (lambda message: None)
    out = Path(out)
    previous = None
    if resume and (out / "run.json").exists():
        try:
            previous = json.loads((out / "run.json").read_text())
        except (OSError, ValueError):
            previous = None
    writer = RunWriter(out, resume=resume, keep_outputs=plan.spec.keep_outputs)
    started = utc_timestamp()
    meshes = {m.id: m for members in plan.meshes.values() for m in members}
    spec = plan.spec
    knobs = KnobTable(knob_cache_path() if spec.knob_cache else None)
    if resume and writer.done:
        knobs.seed_from_records(plan.tasks, load_run(out).records.to_dict("records"))
    own_executor = executor is None
    if own_executor:
        executor = make_executor(spec.executor, meshes, spec.effective_jobs(), spec.scheduler)
    phases = _Phases(getattr(plan, "load_seconds", 0.0))
    try:
        meta = _meta(plan, executor.describe(), started, previous)
        meta["limits"] = _limits_meta(plan)
        meta["knob_cache"] = knobs.describe()
        todo = [t for t in plan.tasks if t.key not in writer.done]
        meta["tasks_skipped"] = len(plan.tasks) - len(todo)
        writer.write_meta(meta)
        if meta["tasks_skipped"]:
            say(f"resuming: {meta['tasks_skipped']} of {len(plan.tasks)} tasks already recorded")
        # unavailable methods: their rows first, without running; outside the progress count
        # so that the ETA is the rate of tasks that run
        gone = [t for t in todo if not t.available]
        for t in gone:
            writer.append(unavailable_record(t))
        if gone:
            say(f"recorded {len(gone)} `unavailable` rows without running "
                f"({', '.join(sorted({t.method for t in gone}))})")
        runnable = [t for t in todo if t.available]
        by_key = {t.key: t for t in runnable}
        ordinary = [t for t in runnable if not t.timing]
        ordinary = order_by_cost(ordinary, knobs.expected_costs(ordinary))
        if hasattr(executor, "store"):  # every mesh is kept until its last task of the run
            executor.store.expect(runnable)
        with Progress(len(runnable), stream=progress_stream, tty=tty) as progress:
            def record(row):
                t = time.perf_counter()
                writer.append(row)
                phases.add(row, time.perf_counter() - t)
                task = by_key.get(row.get("task_key"))
                if task is not None:
                    knobs.learn(task, row)
                progress.update(row)

            executor.run(ordinary, record, hint=knobs.hint)
            executor.run([t for t in runnable if t.timing], record, concurrency=1,
                         hint=knobs.hint)
        meta["finished"] = utc_timestamp()
        meta["knob_cache"] = knobs.describe()
        stats = executor.stats() if hasattr(executor, "stats") else {}
        meta["phases"] = phases.describe(stats)
        writer.write_meta(meta)
        writer.write_parquet()
    finally:
        if own_executor:
            executor.close()
    return out


def run_spec(spec: RunSpec, out=None, *, resume: bool = False, log=None, progress_stream=None,
             tty: bool | None = None) -> Path:
    """Plan, check, load and execute ``spec`` in one call; returns the run directory.

    Raises
    ------
    UnknownMethodError, EmptySuiteError, InvalidInputError
        Before anything is written.
    """
    out = out or spec.out
    if not out:
        raise InvalidInputError("no output directory: give out= (or out in the spec)")
    plan = plan_run(spec)
    check_out(out, resume=resume)
    load_plan(plan, log)
    return execute(plan, out, resume=resume, log=log, progress_stream=progress_stream, tty=tty)


def summarize(run_dir):
    """Per (group, method): tasks, ``ok`` tasks, failures by status, and the medians of Q_min,
    Hd and seconds over the group's common successful meshes (:mod:`.summary`: the meshes where
    every compared method is ``ok``), so that no method is judged on its own easy subset.

    Returns
    -------
    pandas.DataFrame
        Columns ``group, method, tasks, valid, failures, common, Q_min, Hd, seconds``
        (``valid``: tasks with status ok; ``failures``: text such as ``1 timeout``;
        ``common``: meshes behind the medians, 0 for a method not compared). ``attrs["notes"]``
        holds one sentence per group saying what the medians are over.
    """
    run = load_run(run_dir)
    frame = run.records
    # the spec's order of groups and methods, not the order in which tasks happened to finish
    spec_order = [(g, m.get("label")) for g, ms in (run.meta.get("methods") or {}).items()
                  for m in ms]
    rows, notes = [], {}
    groups = list(dict.fromkeys([g for g, _ in spec_order] + frame["group"].tolist()))
    cpu_limits = recorded_cpu_limits(run.meta)
    for group in groups:
        part = frame[frame["group"] == group]
        if not len(part):
            continue
        present = set(part["method"])
        methods = [m for g, m in spec_order if g == group and m in present]
        methods += [m for m in dict.fromkeys(part["method"]) if m not in methods]
        medians, selection = common_medians(part, ["Q_min", "Hd", "seconds"], methods)
        notes[group] = selection.note() + _near_limit_note(part, cpu_limits.get(group))
        tasks = part.groupby("method").size()
        valid = part[part["status"] == Status.OK].groupby("method").size()
        for r in medians.set_index("method").loc[methods].reset_index().itertuples(index=False):
            rows.append({"group": group, "method": r.method, "tasks": int(tasks[r.method]),
                         "valid": int(valid.get(r.method, 0)),
                         "failures": failures_text(r.failures), "common": int(r.common),
                         "Q_min": r.Q_min, "Hd": r.Hd, "seconds": r.seconds})
    out = pd.DataFrame(rows, columns=["group", "method", "tasks", "valid", "failures", "common",
                                      "Q_min", "Hd", "seconds"])
    out.attrs["notes"] = notes
    return out


def _near_limit_note(part, limit) -> str:
    """"; 3 ok tasks used more than 8 of the 16 CPU s limit, 5 timed out: ..." -- the tasks
    whose status a rerun may flip (:data:`.limits.LIMIT_NOISE`); "" when there are none."""
    if limit is None or "cpu_seconds" not in part.columns:
        return ""
    cpu = pd.to_numeric(part["cpu_seconds"], errors="coerce")
    near = int(((part["status"] == Status.OK) & (cpu * LIMIT_NOISE >= limit)).sum())
    timed_out = int((part["status"] == Status.TIMEOUT).sum())
    if not near and not timed_out:
        return ""
    return (f"; {near} ok task{'s' * (near != 1)} used more than {limit / LIMIT_NOISE:g} of the "
            f"{limit:g} CPU s limit and {timed_out} timed out: the same work's CPU time moves "
            f"by up to x{LIMIT_NOISE:g} between runs here, so a rerun may flip their status "
            "(`compare` marks such flips 'at the limit')")


def format_summary(summary) -> str:
    """A compact fixed-width table of :func:`summarize`, with what the medians are over."""
    def num(x, fmt):
        return "-" if x != x else format(x, fmt)

    gw = max([5] + [len(str(g)) for g in summary["group"]])
    mw = max([6] + [len(str(m)) for m in summary["method"]])
    fw = max([8] + [len(str(f)) for f in summary["failures"]])
    header = (f"{'group':{gw}s} {'method':{mw}s} {'ok':>9s} {'failures':{fw}s} {'Q_min':>7s} "
              f"{'Hd':>9s} {'seconds':>8s}")
    lines = [header, "-" * len(header)]
    for r in summary.itertuples(index=False):
        lines.append(f"{str(r.group):{gw}s} {str(r.method):{mw}s} "
                     f"{f'{r.valid}/{r.tasks}':>9s} {str(r.failures):{fw}s} "
                     f"{num(r.Q_min, '.3f'):>7s} {num(r.Hd, '.2e'):>9s} "
                     f"{num(r.seconds, '.2f'):>8s}")
    for group, note in (summary.attrs.get("notes") or {}).items():
        lines.append(f"({group}: {note})")
    lines.append("(seconds: the final run alone, not the size search; docs/protocol.md)")
    return "\n".join(lines)
