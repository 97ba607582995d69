"""From a :class:`~remeshbench.bench.spec.RunSpec` to tasks: which methods are known and
available, which meshes the suites resolve, and one :class:`Task` per
(group, mesh, method, target, repeat, seed).

Everything here runs BEFORE the first task, so that a bad method name or an empty suite stops the
run with nothing written.
"""

from __future__ import annotations

import dataclasses
import importlib

import numpy as np

from .. import datasets
from ..datasets import array_sha256, folders
from ..errors import ChecksumError, InvalidInputError, RemeshError
from ..methods import get_info, is_available, list_methods
from ..results import task_key
from .limits import default_memory_mb
from .spec import ALL_AVAILABLE, GroupSpec, MethodSpec, RunSpec

__all__ = ["ResolvedMethod", "BenchMesh", "Task", "UnknownMethodError", "EmptySuiteError",
           "resolve_methods", "resolve_suites", "load_meshes", "targets_for", "build_tasks"]


class UnknownMethodError(InvalidInputError):
    """A spec or ``--methods`` names a method the registry does not know."""


class EmptySuiteError(InvalidInputError):
    """A suite resolves no mesh (``where`` says where its meshes are looked for)."""

    def __init__(self, message: str, suite: str = "", where: str = ""):
        super().__init__(message)
        self.suite, self.where = suite, where


@dataclasses.dataclass(frozen=True)
class ResolvedMethod:
    """A method of a group, checked against the registry.

    Attributes
    ----------
    spec : MethodSpec
    version : str
        ``method_version`` (part of the resume key); "" when unavailable.
    available : bool
    why : str
        Why it is unavailable ("" if available).
    install : str
        The command that installs it ("" if unknown or built in).
    """

    spec: MethodSpec
    version: str
    available: bool
    why: str = ""
    install: str = ""


@dataclasses.dataclass
class BenchMesh:
    """An input of the benchmark.

    Attributes
    ----------
    id : str
    suite : str
    vertices : (n, 3) float64 or None
        None while the arrays are released (:meth:`release`); :meth:`arrays` loads them again.
    faces : (m, 3) int64 or None
    meta : dict
        Source, license, checksums, topology, preparation (recorded in run.json as given).
    sha256 : str
        Checksum of the arrays the methods get (part of the resume key).
    loader : callable () -> (vertices, faces), optional
        Reads the mesh again (the same preparation); without one the arrays are never released.
    """

    id: str
    suite: str
    vertices: np.ndarray | None
    faces: np.ndarray | None
    meta: dict = dataclasses.field(default_factory=dict)
    sha256: str = ""
    loader: object = dataclasses.field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if not self.sha256:
            self.sha256 = self.meta.get("sha256_arrays") or array_sha256(self.vertices, self.faces)
        if self.vertices is not None:
            self.meta.setdefault("vertices", int(len(self.vertices)))
            self.meta.setdefault("faces", int(len(self.faces)))

    @property
    def n_vertices(self) -> int:
        return int(self.meta["vertices"])

    @property
    def n_faces(self) -> int:
        return int(self.meta["faces"])

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays (also while released: what loading them costs)."""
        return 24 * self.n_vertices + 24 * self.n_faces

    def release(self) -> bool:
        """Drop the arrays when they can be read again; whether they were dropped."""
        if self.loader is None:
            return False
        self.vertices = self.faces = None
        return True

    def arrays(self) -> tuple:
        """``(vertices, faces)``, read again if released.

        Raises
        ------
        ChecksumError
            What was read differs from what the run was planned with (the file changed).
        RemeshError, OSError
            It cannot be read any more.
        """
        if self.vertices is None:
            vertices, faces = self.loader()
            got = array_sha256(vertices, faces)
            if got != self.sha256:
                raise ChecksumError(f"{self.id}: the mesh read again differs from the one the "
                                    f"run was planned with (arrays sha256 {got[:12]}, planned "
                                    f"{self.sha256[:12]}); was its file changed during the run?")
            self.vertices, self.faces = vertices, faces
        return self.vertices, self.faces


@dataclasses.dataclass
class Task:
    """One isolated run plus its evaluation; everything a worker needs except the mesh arrays."""

    key: str
    group: str
    suite: str
    mesh: str
    mesh_sha256: str
    mesh_vertices: int
    mesh_faces: int
    method: str  # the label
    name: str  # the registry name
    method_version: str
    params: dict
    target: int
    repeat: int
    seed: int
    timeout: float
    memory_mb: int | None
    samples: int | None
    window: tuple | None
    timing: bool
    available: bool = True
    unavailable_reason: str = ""
    wall_timeout: float | None = None  # the wall-clock backstop (limits.WALL_BACKSTOP x timeout)

    def id_columns(self) -> dict:
        return {"task_key": self.key, "group": self.group, "suite": self.suite, "mesh": self.mesh,
                "mesh_sha256": self.mesh_sha256, "mesh_vertices": self.mesh_vertices,
                "mesh_faces": self.mesh_faces, "method": self.method,
                "method_version": self.method_version, "params": self.params,
                "target_vertices": self.target, "repeat": self.repeat, "seed": self.seed}


def _method_version(name: str) -> str:
    """The adapter's version without running it (the worker reports the same one)."""
    module_name, _, class_name = get_info(name).entry.partition(":")
    try:
        cls = getattr(importlib.import_module(module_name), class_name)
        version = getattr(cls, "version", "")
        return str(version() if callable(version) else version)
    except Exception:  # noqa: BLE001 -- a broken plug-in shows in its task's status, not here
        return ""


def resolve_methods(spec: RunSpec) -> dict:
    """Check every method of every group against the registry.

    Returns
    -------
    dict
        group name -> list of :class:`ResolvedMethod` (``all-available`` expanded to every method
        that can run here).

    Raises
    ------
    UnknownMethodError
        Names the unknown methods, where they appear, and every known name.
    """
    resolved, unknown = {}, []
    for group in spec.groups:
        if group.methods == ALL_AVAILABLE:
            names = [n for n in list_methods() if is_available(n)[0]]
            group_methods = [MethodSpec(n, n, {}) for n in names]
        else:
            group_methods = list(group.methods)
        out = []
        for m in group_methods:
            try:
                info = get_info(m.name)
            except InvalidInputError:
                unknown.append(f"{m.name!r} (group {group.name!r})")
                continue
            ok, why = is_available(m.name)
            install = getattr(info, "install_command", None)
            install = install() if callable(install) else ""
            out.append(ResolvedMethod(m, _method_version(m.name) if ok else "", ok, why, install))
        resolved[group.name] = out
    if unknown:
        raise UnknownMethodError(f"unknown method{'s' if len(unknown) > 1 else ''} "
                                 f"{', '.join(unknown)} in {spec.source}; known: "
                                 f"{', '.join(sorted(list_methods()))}")
    return resolved


def _suite_kwargs(group: GroupSpec) -> dict:
    """Keyword arguments of :func:`remeshbench.datasets.suite` for a group."""
    kwargs = dict(group.suite_options)
    if group.root is not None:
        kwargs["root"] = group.root
    kwargs["repair"] = group.repair
    return kwargs


def _where_looked(name: str, root) -> tuple[str, str]:
    """(where the suite's meshes are looked for, how to point at them), in the CLI's words."""
    kind = {"paper-shrec": "shrec", "shrec": "shrec", "paper-modelnet": "modelnet",
            "modelnet": "modelnet", "thingi10k": "thingi10k"}.get(name)
    if kind:
        env = folders.COLLECTION_ENV[kind]
        try:
            folder = (folders.modelnet_root(root) if kind == "modelnet"
                      else folders.collection_root(kind, root))
        except InvalidInputError:
            folder = None
        where = f"in {folder}" if folder else f"in the folder of {env} or --root (neither is set)"
        return where, f"set {env}=DIR or pass --root DIR"
    if name == "folder":
        return (f"under {root}" if root else "under --root (not given)",
                "pass --root DIR (a directory or a glob)")
    if name in ("cgal", "glmark2", "real", "shrec-standin", "modelnet-standin"):
        return ("in the data installed by `remeshbench datasets install`",
                f"run `remeshbench datasets install {'all' if name not in ('cgal', 'glmark2') else name}`")
    return "in the suite's sources", "see `remeshbench datasets list`"


def resolve_suites(spec: RunSpec) -> dict:
    """The :class:`~remeshbench.datasets.Suite` of every (group, suite) pair, limited (a group's
    ``meshes``, then its ``limit``).

    Returns
    -------
    dict
        (group name, suite name) -> Suite; a suite the group's ``meshes`` leaves nothing of is
        left out.

    Raises
    ------
    EmptySuiteError
        A suite has no entry at all (message: where its meshes are looked for and how to point
        at them), or none of a group's ``meshes`` could be found.
    InvalidInputError
        Unknown suite or bad suite option (from :func:`remeshbench.datasets.suite`), or an id of
        a group's ``meshes`` that none of its suites lists.
    """
    out = {}
    for group in spec.groups:
        picked = {}
        for name in group.suites:
            s = datasets.suite(name, **_suite_kwargs(group))
            if group.meshes is None and not s.entries:
                raise _empty_suite(name, group, s)
            if group.meshes is not None:
                s.entries = [e for e in s.entries if e.id in group.meshes]
                s.missing = [f for f in s.missing if f.id in group.meshes]
            if group.limit:
                s.entries = s.entries[: group.limit]
            picked[name] = s
        if group.meshes is not None:
            _check_picked(group, picked)
        out.update({(group.name, name): s for name, s in picked.items()
                    if s.entries or group.meshes is None})
    return out


def _empty_suite(name: str, group: GroupSpec, s) -> EmptySuiteError:
    where, how = _where_looked(name, group.root)
    reasons = sorted({f.reason for f in s.missing})[:3]
    return EmptySuiteError(
        f"suite {name!r} resolves no mesh" + (f" ({'; '.join(reasons)})" if reasons else "")
        + f". Its meshes are looked for {where}; to point at them, {how}.", name, where)


def _check_picked(group: GroupSpec, picked: dict) -> None:
    """Every id of ``group.meshes`` is a member of one of the group's suites (found, or listed
    as missing: not installed), and at least one was found."""
    known = {e.id for s in picked.values() for e in s.entries}
    known |= {f.id for s in picked.values() for f in s.missing}
    unknown = [m for m in group.meshes if m not in known]
    if unknown:
        raise InvalidInputError(f"groups.{group.name}.meshes: {', '.join(unknown)} not in "
                                f"suite(s) {', '.join(group.suites)}")
    if not any(s.entries for s in picked.values()):
        name = group.suites[0]
        raise _empty_suite(name, group, picked[name])


#: Arrays kept in memory after planning, in MB; past it a mesh is released once its checksum and
#: metadata are taken, and read again when its first task starts (a folder of 12k models is not
#: held in memory before the first task).
KEEP_LOADED_MB = 256.0


def _reader(entry, repair):
    def read():
        mesh = entry.load(repair=repair)
        return mesh.vertices, mesh.faces

    return read


def load_meshes(suites: dict, log=None, *, keep_mb: float | None = None) -> tuple[dict, list]:
    """Load every suite member once (a suite shared by two groups is loaded once) for its
    checksum and metadata; keep the arrays of the first ``keep_mb`` MB, release the others
    (:meth:`BenchMesh.arrays` reads them again when a task needs them); ``keep_mb`` defaults
    to :data:`KEEP_LOADED_MB`.

    Returns
    -------
    meshes : dict
        (group, suite) -> list of :class:`BenchMesh`.
    failures : list of dict
        ``{"id", "suite", "reason", "error"}`` of members that could not be loaded.
    """
    say = log or (lambda message: None)
    budget = [KEEP_LOADED_MB if keep_mb is None else keep_mb]  # MB still to keep, shared
    cache, meshes, failures = {}, {}, []
    for (group, name), s in suites.items():
        key = (name, getattr(s, "repair", None), tuple(e.id for e in s.entries))
        if key not in cache:
            say(f"loading suite {name!r} ({len(s.entries)} meshes)")
            cache[key] = _load_suite(name, s, budget)
            failures += cache[key][1]
            for f in cache[key][1]:
                say(f"  not loaded: {f['id']}: {f['reason']}")
        meshes[(group, name)] = cache[key][0]
    return meshes, failures


def _load_suite(name: str, s, budget: list) -> tuple[list, list]:
    """(BenchMesh of every member that loads, failure records); a mesh past ``budget[0]`` MB of
    arrays is released once its metadata is taken."""
    repair = getattr(s, "repair", True)
    # a suite standing in for the paper's data set says so on every mesh (reports label those
    # tables); read with defaults, older datasets packages have no such fields
    standin = {"standin": getattr(s, "standin_for", None), "suite_note": getattr(s, "note", "")}
    members, failed = [], [{**f.info(), "suite": name} for f in getattr(s, "missing", [])]
    for entry in s.entries:
        try:
            m = entry.load(repair=repair)
        except (RemeshError, OSError) as exc:  # as Suite.load: the run goes on without it
            failed.append({"id": entry.id, "reason": str(exc), "error": type(exc).__name__,
                           "suite": name})
            continue
        mesh = BenchMesh(m.id, name, m.vertices, m.faces,
                         {**m.info(), **standin, "vertices": int(len(m.vertices)),
                          "faces": int(len(m.faces)),
                          # a stand-in's card (why it stands in, for which paper model) goes
                          # with its mesh, so that every table showing it can say so
                          **({"card": entry.card} if getattr(entry, "card", "") else {})},
                         loader=_reader(entry, repair))
        budget[0] -= mesh.nbytes / 2**20
        if budget[0] < 0:
            mesh.release()
        members.append(mesh)
    return members, failed


def targets_for(n_input: int, group: GroupSpec) -> list[int]:
    """The group's targets for an input of ``n_input`` vertices, in order, duplicates dropped.

    Without ``max_target_ratio`` (the default, and the paper's protocol: every method is asked
    for the same size whatever the input's, refining being part of remeshing) they are the
    group's targets as given. With it, a target above ``max_target_ratio * n_input`` is lowered
    to that (``max_target_action = "cap"``: for methods that cannot refine, such as
    simplifiers) or left out (``"skip"``: a grid whose cells over the input are the paper's
    "-", Table 5, where a capped target would fold into a smaller cell).

    >>> from remeshbench.bench.spec import GroupSpec
    >>> targets_for(5000, GroupSpec("t", ["s"], targets=[1000, 5000, 10000], max_target_ratio=1.0))
    [1000, 5000]
    >>> targets_for(5005, GroupSpec("t", ["s"], targets=[1000, 5000, 50000], max_target_ratio=1.0,
    ...                             max_target_action="skip"))
    [1000, 5000]
    >>> targets_for(1200, GroupSpec("q", ["s"], targets=[10000]))
    [10000]
    """
    out = []
    ratio = group.max_target_ratio
    for t in group.targets:
        if ratio is not None and t > ratio * n_input and group.max_target_action == "skip":
            continue
        capped = int(t if ratio is None else max(4, min(t, round(ratio * n_input))))
        if capped not in out:
            out.append(capped)
    return out


def build_tasks(spec: RunSpec, methods: dict, meshes: dict) -> list[Task]:
    """Every task of the run, in spec order (groups, suites, meshes, methods, targets, seeds,
    repeats). The resume key is :func:`~remeshbench.results.task_key` of (group/method name,
    method version, params, mesh id and checksum, target, repeat, seed): the same mesh listed by
    two suites of a group runs once, while two files of identical content keep a row each."""
    tasks, seen = [], set()
    default_cap = default_memory_mb()
    for group in spec.groups:
        memory_mb = default_cap if group.memory_mb is None else group.memory_mb  # 0: no cap
        for name in group.suites:
            for mesh in meshes[(group.name, name)]:
                for rm in methods[group.name]:
                    for target in targets_for(mesh.n_vertices, group):
                        for seed in group.seeds:
                            for repeat in range(group.repeats):
                                m = rm.spec
                                key = task_key(f"{group.name}/{m.name}", rm.version, m.params,
                                               f"{mesh.id}:{mesh.sha256}", target, repeat,
                                               seed)
                                if key in seen:  # one mesh in two suites of a group: run once
                                    continue
                                seen.add(key)
                                tasks.append(Task(
                                    key, group.name, name, mesh.id, mesh.sha256,
                                    mesh.n_vertices, mesh.n_faces, m.label,
                                    m.name, rm.version, dict(m.params), target, repeat, seed,
                                    group.timeout, memory_mb, group.samples, group.window,
                                    group.timing, rm.available,
                                    "" if rm.available else
                                    (rm.why + (f"; install: {rm.install}" if rm.install and rm.install not in rm.why else "")),
                                    group.timeout * group.wall_backstop))
    return tasks
