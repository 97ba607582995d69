"""Run specification: what a benchmark run computes, read from a TOML file (docs/results-format.md).

A spec has run-level keys (``executor``, ``jobs``, ``scheduler``, ``out``) and one table per
*group* under ``[groups.NAME]``; a group is a set of suites x methods x targets x repeats x seeds
run with the same limits (the paper preset has ``quality``, Tables 1-4, and ``timing``, Table 5).

.. code-block:: toml

    executor = "local"            # or "dask"
    jobs = 2                      # 0 / absent: every core
    keep_outputs = true           # keep each task's output mesh (reports draw them)
    out = "results/mine"
    knob_cache = true             # start size searches where earlier runs ended (--no-knob-cache)

    [groups.quality]
    suites = ["quick"]
    methods = ["csf", {name = "csf", label = "csf-1thread", params = {threads = 1}}]
    targets = [10000]
    max_target_ratio = 0.5        # cap each target at this fraction of the input (default: none)
    max_target_action = "cap"     # ... or "skip": do not run a target above it (Table 5's "-")
    meshes = ["cgal/hand"]        # only these mesh ids of the suites (default: every member)
    window = [0.9, 1.3]           # an ``ok`` result outside [0.9 t, 1.3 t] is target_not_reached
    repeats = 1
    seeds = [0]
    timeout = 600                 # CPU seconds of the task's processes (docs/reliability.md)
    wall_backstop = 10            # ... and a wall-clock backstop of 10 x timeout
    memory_mb = 4096              # absent: a quarter of the machine's memory; 0: no cap
    samples = 100000
    timing = false                # true: the group's tasks run one at a time, after the others
    repair = true

Presets ship with the package (``remeshbench/bench/presets/*.toml``, :func:`load_preset`).
Every problem is a :class:`SpecError` naming the file and the key.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from importlib import resources
from pathlib import Path

from ..errors import InvalidInputError
from .limits import WALL_BACKSTOP

__all__ = ["SpecError", "MethodSpec", "GroupSpec", "RunSpec", "load_spec", "parse_spec",
           "load_preset", "list_presets", "ALL_AVAILABLE", "EXECUTORS", "TARGET_ACTIONS"]

ALL_AVAILABLE = "all-available"
EXECUTORS = ("local", "dask")
#: What a group does with a target above ``max_target_ratio`` x the input: run it at the cap
#: (methods that cannot refine), or not at all (a grid whose cells over the input are "-").
TARGET_ACTIONS = ("cap", "skip")


class SpecError(InvalidInputError):
    """A run specification is malformed: the message names the file and the key."""


@dataclasses.dataclass(frozen=True)
class MethodSpec:
    """One method of a group.

    Attributes
    ----------
    name : str
        Registry name (or ``"module:Class"``).
    label : str
        What the records' ``method`` column says (the name unless the spec sets a label).
    params : dict
        Adapter parameters.
    """

    name: str
    label: str
    params: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class GroupSpec:
    """One section ``[groups.NAME]`` of a spec (see the module docstring for each key)."""

    name: str
    suites: list
    methods: list | str = ALL_AVAILABLE  # list of MethodSpec, or ALL_AVAILABLE
    targets: list = dataclasses.field(default_factory=lambda: [10000])
    max_target_ratio: float | None = None  # None: no cap (a remesher refines as well as coarsens)
    max_target_action: str = "cap"  # a target above the ratio: lowered to it, or "skip"ped
    window: tuple | None = (0.9, 1.3)
    repeats: int = 1
    seeds: list = dataclasses.field(default_factory=lambda: [0])
    timeout: float = 600.0
    wall_backstop: float = WALL_BACKSTOP
    memory_mb: int | None = None
    samples: int | None = None
    timing: bool = False
    repair: bool = True
    root: str | None = None
    limit: int | None = None
    meshes: list | None = None
    suite_options: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class RunSpec:
    """A whole run: its groups and how it is executed.

    Attributes
    ----------
    groups : list of GroupSpec
    executor : {"local", "dask"}
    jobs : int or None
        Concurrent tasks (None: ``os.cpu_count()``).
    scheduler : str or None
        Address of an existing Dask scheduler (None: a LocalCluster).
    out : str or None
        Run directory.
    knob_cache : bool
        Start size searches from the knob cache of earlier runs on this machine
        (:mod:`~remeshbench.bench.knob_cache`; ``--no-knob-cache``).
    source : str
        Where the spec came from (a path, ``preset:NAME`` or ``command line``).
    keep_outputs : bool
        Keep each task's output mesh and each model's prepared original in the run directory
        (:mod:`remeshbench.results.outputs`), so reports can draw them.
    """

    groups: list
    executor: str = "local"
    jobs: int | None = None
    scheduler: str | None = None
    out: str | None = None
    source: str = "command line"
    keep_outputs: bool = True
    knob_cache: bool = True

    def effective_jobs(self) -> int:
        return int(self.jobs or os.cpu_count() or 1)

    def to_dict(self) -> dict:
        """JSON-serialisable form (recorded in run.json)."""
        groups = {}
        for g in self.groups:
            d = dataclasses.asdict(g)
            d.pop("name")
            d["methods"] = (g.methods if isinstance(g.methods, str)
                            else [dataclasses.asdict(m) for m in g.methods])
            d["window"] = list(g.window) if g.window else None
            groups[g.name] = d
        return {"source": self.source, "executor": self.executor, "jobs": self.jobs,
                "scheduler": self.scheduler, "out": self.out, "keep_outputs": self.keep_outputs,
                "knob_cache": self.knob_cache, "groups": groups}


_RUN_KEYS = {"executor", "jobs", "scheduler", "out", "keep_outputs", "knob_cache", "groups"}
_GROUP_KEYS = {f.name for f in dataclasses.fields(GroupSpec)} - {"name"}


class _Where:
    """Builds error messages that name the file and the key."""

    def __init__(self, source: str):
        self.source = source

    def error(self, key: str, problem: str) -> SpecError:
        return SpecError(f"{self.source}: {key}: {problem}")


def _type_name(value) -> str:
    return {str: "a string", int: "an integer", float: "a number", bool: "a boolean",
            list: "a list", dict: "a table"}.get(type(value), type(value).__name__)


def _int(where, key, value, *, minimum=None, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        raise where.error(key, f"expected an integer, got {_type_name(value)} ({value!r})")
    if minimum is not None and value < minimum:
        raise where.error(key, f"must be >= {minimum}, got {value}")
    return value


def _number(where, key, value, *, positive=True):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise where.error(key, f"expected a number, got {_type_name(value)} ({value!r})")
    if positive and not value > 0:
        raise where.error(key, f"must be > 0, got {value}")
    return float(value)


def _str_list(where, key, value):
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
        raise where.error(key, f"expected a non-empty list of names, got {value!r}")
    return list(value)


def _methods(where, key, value):
    if value == ALL_AVAILABLE:
        return ALL_AVAILABLE
    if isinstance(value, str):
        raise where.error(key, f"expected a list of methods or {ALL_AVAILABLE!r}, got {value!r}")
    if not isinstance(value, list) or not value:
        raise where.error(key, f"expected a non-empty list of methods or {ALL_AVAILABLE!r}, "
                               f"got {_type_name(value)}")
    out, seen = [], {}
    for i, item in enumerate(value):
        k = f"{key}[{i}]"
        if isinstance(item, str):
            item = {"name": item}
        if not isinstance(item, dict):
            raise where.error(k, f"expected a name or a table {{name, label, params}}, "
                                 f"got {_type_name(item)}")
        unknown = set(item) - {"name", "label", "params"}
        if unknown:
            raise where.error(k, f"unknown keys {sorted(unknown)} (known: name, label, params)")
        name = item.get("name")
        if not isinstance(name, str) or not name:
            raise where.error(f"{k}.name", "a method needs a name")
        label = item.get("label", name)
        if not isinstance(label, str) or not label:
            raise where.error(f"{k}.label", f"expected a non-empty string, got {label!r}")
        params = item.get("params", {})
        if not isinstance(params, dict):
            raise where.error(f"{k}.params", f"expected a table, got {_type_name(params)}")
        if label in seen:
            raise where.error(f"{k}.label", f"label {label!r} is used twice in this group "
                                            f"(give each entry its own label)")
        seen[label] = True
        out.append(MethodSpec(name, label, dict(params)))
    return out


def _group(where, name: str, table) -> GroupSpec:
    prefix = f"groups.{name}"
    if not isinstance(table, dict):
        raise where.error(prefix, f"expected a table, got {_type_name(table)}")
    unknown = set(table) - _GROUP_KEYS
    if unknown:
        raise where.error(prefix, f"unknown keys {sorted(unknown)} (known: {', '.join(sorted(_GROUP_KEYS))})")
    if "suites" not in table:
        raise where.error(f"{prefix}.suites", "missing (the dataset suites this group runs on)")
    k = lambda key: f"{prefix}.{key}"  # noqa: E731
    g = GroupSpec(name=name, suites=_str_list(where, k("suites"), table["suites"]))
    if "methods" in table:
        g.methods = _methods(where, k("methods"), table["methods"])
    if "targets" in table:
        targets = table["targets"]
        targets = [targets] if isinstance(targets, int) and not isinstance(targets, bool) else targets
        if not isinstance(targets, list) or not targets:
            raise where.error(k("targets"), f"expected a non-empty list of vertex counts, got {targets!r}")
        g.targets = [_int(where, f"{k('targets')}[{i}]", t, minimum=4) for i, t in enumerate(targets)]
    if "max_target_ratio" in table:
        ratio = table["max_target_ratio"]
        # false: no cap, as when the key is absent (a preset-derived file can say so explicitly)
        g.max_target_ratio = None if ratio is False else _number(where, k("max_target_ratio"), ratio)
    if "max_target_action" in table:
        action = table["max_target_action"]
        if action not in TARGET_ACTIONS:
            raise where.error(k("max_target_action"), f"expected one of "
                              f"{', '.join(map(repr, TARGET_ACTIONS))}, got {action!r}")
        g.max_target_action = action
    if "meshes" in table:
        g.meshes = _str_list(where, k("meshes"), table["meshes"])
    if "window" in table:
        w = table["window"]
        if w in ([], False):
            g.window = None
        elif (isinstance(w, list) and len(w) == 2
              and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in w)
              and 0 < w[0] <= 1 <= w[1]):
            g.window = (float(w[0]), float(w[1]))
        else:
            raise where.error(k("window"), f"expected [low, high] ratios with low <= 1 <= high "
                                           f"(or [] for none), got {w!r}")
    if "repeats" in table:
        g.repeats = _int(where, k("repeats"), table["repeats"], minimum=1)
    if "seeds" in table:
        seeds = table["seeds"]
        seeds = [seeds] if isinstance(seeds, int) and not isinstance(seeds, bool) else seeds
        if not isinstance(seeds, list) or not seeds:
            raise where.error(k("seeds"), f"expected a non-empty list of integers, got {seeds!r}")
        g.seeds = [_int(where, f"{k('seeds')}[{i}]", s, minimum=0) for i, s in enumerate(seeds)]
    if "timeout" in table:
        g.timeout = _number(where, k("timeout"), table["timeout"])
    if "wall_backstop" in table:
        g.wall_backstop = _number(where, k("wall_backstop"), table["wall_backstop"])
        if g.wall_backstop < 1:
            raise where.error(k("wall_backstop"), f"must be >= 1 (a multiple of timeout), "
                                                  f"got {table['wall_backstop']}")
    if "memory_mb" in table:
        g.memory_mb = _int(where, k("memory_mb"), table["memory_mb"], minimum=0)
    if "samples" in table:
        g.samples = _int(where, k("samples"), table["samples"], minimum=1)
    if "limit" in table:
        g.limit = _int(where, k("limit"), table["limit"], minimum=1)
    for key in ("timing", "repair"):
        if key in table:
            if not isinstance(table[key], bool):
                raise where.error(k(key), f"expected true or false, got {table[key]!r}")
            setattr(g, key, table[key])
    if "root" in table:
        if not isinstance(table["root"], str):
            raise where.error(k("root"), f"expected a path (string), got {_type_name(table['root'])}")
        g.root = table["root"]
    if "suite_options" in table:
        if not isinstance(table["suite_options"], dict):
            raise where.error(k("suite_options"), f"expected a table, got {_type_name(table['suite_options'])}")
        g.suite_options = dict(table["suite_options"])
    return g


def parse_spec(document: dict, source: str = "spec") -> RunSpec:
    """A :class:`RunSpec` from a parsed TOML document.

    Raises
    ------
    SpecError
        Unknown keys, wrong types or values; the message names ``source`` and the key.
    """
    where = _Where(source)
    unknown = set(document) - _RUN_KEYS
    if unknown:
        raise where.error("(top level)", f"unknown keys {sorted(unknown)} (known: "
                                         f"{', '.join(sorted(_RUN_KEYS))}; groups go under [groups.NAME])")
    groups = document.get("groups")
    if not isinstance(groups, dict) or not groups:
        raise where.error("groups", "a spec needs at least one [groups.NAME] table")
    spec = RunSpec(groups=[_group(where, name, table) for name, table in groups.items()],
                   source=source)
    executor = document.get("executor", "local")
    if executor not in EXECUTORS:
        raise where.error("executor", f"expected one of {', '.join(EXECUTORS)}, got {executor!r}")
    spec.executor = executor
    jobs = document.get("jobs", 0)
    spec.jobs = _int(where, "jobs", jobs, minimum=0) or None
    for key in ("keep_outputs", "knob_cache"):
        value = document.get(key, True)
        if not isinstance(value, bool):
            raise where.error(key, f"expected true or false, got {value!r}")
        setattr(spec, key, value)
    for key in ("scheduler", "out"):
        value = document.get(key)
        if value is not None and (not isinstance(value, str) or not value):
            raise where.error(key, f"expected a non-empty string, got {value!r}")
        setattr(spec, key, value)
    return spec


def load_spec(path) -> RunSpec:
    """Read a TOML run specification.

    Raises
    ------
    SpecError
        Missing or unreadable file, invalid TOML, or an invalid spec.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SpecError(f"{path}: cannot read the spec file ({exc.strerror or exc})") from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML ({exc})") from None
    return parse_spec(document, str(path))


def list_presets() -> list[str]:
    """Names of the presets shipped with the package."""
    folder = resources.files(__package__) / "presets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_preset(name: str) -> RunSpec:
    """A preset shipped with the package (``paper``, ``default``, ...).

    Raises
    ------
    SpecError
        No such preset (the message lists the known ones).
    """
    resource = resources.files(__package__) / "presets" / f"{name}.toml"
    if not resource.is_file():
        raise SpecError(f"unknown preset {name!r} (known: {', '.join(list_presets())})")
    try:
        document = tomllib.loads(resource.read_text())
    except tomllib.TOMLDecodeError as exc:  # a packaging bug, but say where
        raise SpecError(f"preset {name}: not valid TOML ({exc})") from None
    return parse_spec(document, f"preset:{name}")
