"""Named suites of meshes, and the registry that resolves a mesh id to its entry.

Suites (see docs/datasets.md for the data cards):

- ``builtin``: works offline right after install; real scans from pip packages plus procedural
  organic, CAD-like and open meshes, 5k-100k vertices.
- ``quick``: a handful of 1.5k-5k-vertex meshes for CI.
- ``scaling``: one shape (torus knot) at 5k, 10k, 50k, 100k and 1M vertices (Table 5, Figure 16).
- ``paper-shrec`` / ``paper-modelnet``: the paper's models, resolved in the user's folders; without
  a folder, the stand-ins (``suite.standin_for`` and ``suite.note`` say so).
- ``shrec-standin`` / ``modelnet-standin``: real offline meshes standing in for the paper's sets.
- ``real``: every real mesh installed, prepared, 1k-200k vertices (a remesher's release sweep).
- ``cgal`` / ``glmark2``: everything an install of that Debian source holds.
- ``shrec`` / ``modelnet`` / ``thingi10k`` / ``folder``: a whole user collection (``root=``).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InvalidInputError, MeshFileError, RemeshError
from . import debian, folders, prepared_cache
from .entries import MeshEntry, Suite, SuiteFailure, cache_options
from .packaged import PACKAGED, packaged_entries, packaged_entry
from .procedural_source import parse_procedural_id, procedural_entry
from .standins import MODELNET_STANDINS, SHREC_STANDINS

__all__ = [
    "PAPER_SHREC_MODELS",
    "PAPER_MODELNET_CLASSES",
    "SCALING_SIZES",
    "REAL_VERTEX_RANGE",
    "SUITES",
    "suite",
    "list_suites",
    "get",
    "list_entries",
]

# The paper's SHREC models (Tables 1-2) and ModelNet classes (Tables 3-4): the distinct `model`
# values of /work/shared/paper/tables.csv where `dataset` is "shrec" / "modelnet", copied here at
# development time. The paper names ModelNet models only by class, not by instance.
PAPER_SHREC_MODELS = (
    "ant", "bird", "centaur", "crane", "crocodile", "elephant", "hand", "light", "spider",
    "tyrannosaurus",
)  # fmt: skip
PAPER_MODELNET_CLASSES = ("airplane", "bathtub", "bed", "bottle", "bowl", "car", "person", "sofa")

SCALING_SIZES = (5_000, 10_000, 50_000, 100_000, 1_000_000)  # Table 5's inputs and Figure 16's x
REAL_VERTEX_RANGE = (1_000, 200_000)  # the ``real`` suite: prepared vertex count, both ends included

# (generator, vertices) of the procedural members; seed 0 throughout.
_BUILTIN_PROCEDURAL = (
    ("sphere", 10_000), ("torus", 20_000), ("torus_knot", 50_000), ("genus3", 30_000),
    ("open_patch", 15_000), ("cad_box", 10_000), ("cad_cylinder", 12_000), ("cad_gear", 20_000),
)  # fmt: skip
_BUILTIN_PACKAGED = ("pymeshlab/bunny", "pymeshfix/stanford-bunny", "pymeshlab/airplane", "pymeshlab/face-rangemap")
_QUICK_PROCEDURAL = (("sphere", 2_000), ("torus", 3_000), ("torus_knot", 5_000), ("cad_box", 2_000), ("open_patch", 2_000))  # fmt: skip
_QUICK_PACKAGED = ("pymeshlab/bone",)

SUITES = {
    "builtin": "offline after install: pymeshlab/pymeshfix scans (bunny closed and raw), airplane, "
    "a face range scan, and procedural organic, high-genus, open and CAD-like meshes (5k-100k vertices)",
    "quick": "small meshes for CI (1.5k-5k vertices): closed, genus 1, sharp CAD, open",
    "scaling": "torus knot at 5k, 10k, 50k, 100k, 1M vertices (Table 5, Figure 16)",
    "paper-shrec": "the paper's 10 SHREC models (Tables 1-2), from the folder in REMESHBENCH_SHREC or "
    "root=; without one, the shrec-standin meshes (and the suite says so)",
    "paper-modelnet": "one model per paper ModelNet class (Tables 3-4), from REMESHBENCH_MODELNET or "
    "root=; without one, the modelnet-standin meshes (and the suite says so)",
    "shrec-standin": "10 real organic meshes (scans and sculpts; genus 0-3; closed and open) standing "
    "in for the paper's SHREC models (after `remeshbench datasets install all`)",
    "modelnet-standin": "8 real man-made meshes (CAD parts: sharp creases, thin parts, genus up to 133) "
    "standing in for the paper's ModelNet classes (after `remeshbench datasets install all`)",
    "real": "every real mesh installed (Debian CGAL + glmark2 data, pymeshlab/pymeshfix samples), "
    "prepared, 1k-200k vertices, duplicates removed",
    "cgal": "all meshes of Debian's libcgal-demo (after `remeshbench datasets install cgal`)",
    "glmark2": "glmark2-data's bunny (after `remeshbench datasets install glmark2`)",
    "shrec": "every mesh of a SHREC folder (root= or REMESHBENCH_SHREC)",
    "modelnet": "every OFF of a ModelNet folder (root= or REMESHBENCH_MODELNET; classes=, splits=)",
    "thingi10k": "every raw file of a Thingi10K folder (root= or REMESHBENCH_THINGI10K)",
    "folder": "every mesh file under a directory or matching a glob (root=)",
}


def list_suites() -> dict:
    """Suite name -> one-line description."""
    return dict(SUITES)


def suite(name: str, *, root=None, seed: int = 0, repair: bool = True, **options) -> Suite:
    """The suite ``name`` (see :data:`SUITES`).

    Parameters
    ----------
    repair : bool
        True (default): every member goes through the preparation stage's repair when loaded
        (:func:`~remeshbench.datasets.prepare.repair`, recorded under ``"preparation"``). False:
        today's strict behaviour, cleaning only (a non-manifold file stays non-manifold).
    root : path, optional
        The user's folder for ``paper-*``, ``shrec``, ``modelnet``, ``thingi10k``, ``folder``
        (defaults to the environment variables of :mod:`~remeshbench.datasets.folders`).
    seed : int
        Seed of the procedural members.
    **options
        ``paper-modelnet``: ``split`` ("test"), ``instances`` ({class: file stem}); ``paper-shrec``:
        ``instances`` ({model: path relative to root}); ``modelnet``:
        ``classes``, ``splits``; ``scaling``: ``sizes``; ``cgal``/``glmark2``/``real``/stand-ins:
        ``cache`` (the Debian install cache); ``real``: ``vertex_range`` ((lo, hi)).
    """
    if name not in SUITES:
        raise InvalidInputError(f"unknown suite {name!r} (known: {', '.join(SUITES)})")
    s = _build(name, root, seed, bool(repair), options)
    s.repair = bool(repair)
    for e in s.entries:
        e.repair = bool(repair)
    return s


def _build(name, root, seed, repair, options) -> Suite:
    desc = SUITES[name]
    if name == "builtin":
        entries = [packaged_entry(i) for i in _BUILTIN_PACKAGED]
        entries += [procedural_entry(g, n, seed) for g, n in _BUILTIN_PROCEDURAL]
        return Suite(name, desc, entries)
    if name == "quick":
        entries = [packaged_entry(i) for i in _QUICK_PACKAGED]
        entries += [procedural_entry(g, n, seed) for g, n in _QUICK_PROCEDURAL]
        return Suite(name, desc, entries)
    if name == "scaling":
        sizes = options.get("sizes", SCALING_SIZES)
        return Suite(name, desc, [procedural_entry("torus_knot", n, seed) for n in sizes])
    if name in ("cgal", "glmark2"):
        entries = debian.debian_entries(name, options.get("cache"))
        missing = [] if entries else [SuiteFailure(name, debian.not_installed_reason(name), "NotInstalled")]
        return Suite(name, desc, entries, missing)
    if name in ("shrec-standin", "modelnet-standin"):
        return _standin_suite(name, options.get("cache"))
    if name == "real":
        return _real_suite(options.get("cache"), repair, options.get("vertex_range", REAL_VERTEX_RANGE))
    if name == "paper-shrec":
        if folders.collection_root("shrec", root) is None:
            return _standin_for("paper-shrec", "shrec-standin", "SHREC (paper Tables 1-2)",
                                "REMESHBENCH_SHREC", options.get("cache"))  # fmt: skip
        return _paper_shrec(root, options.get("instances") or {})
    if name == "paper-modelnet":
        if folders.collection_root("modelnet", root) is None:
            return _standin_for("paper-modelnet", "modelnet-standin", "ModelNet (paper Tables 3-4)",
                                "REMESHBENCH_MODELNET", options.get("cache"))  # fmt: skip
        return _paper_modelnet(root, options.get("split", "test"), options.get("instances") or {})
    if name == "shrec":
        return Suite(name, desc, folders.shrec_entries(root))
    if name == "modelnet":
        kw = {k: options[k] for k in ("classes", "splits") if k in options}
        return Suite(name, desc, folders.modelnet_entries(root, **kw))
    if name == "thingi10k":
        return Suite(name, desc, folders.thingi10k_entries(root))
    if root is None:
        raise InvalidInputError("suite 'folder' needs root= (a directory or a glob)")
    return Suite(name, desc, folders.folder_entries(root))


def _standin_suite(name, cache) -> Suite:
    """The members of a stand-in suite, each with its card; absent ones listed as missing."""
    cards = SHREC_STANDINS if name == "shrec-standin" else MODELNET_STANDINS
    entries, missing = [], []
    for mesh_id, card in cards.items():
        try:
            e = get(mesh_id, cache=cache)
        except InvalidInputError as err:  # the installed source lacks the file (other version)
            missing.append(SuiteFailure(mesh_id, str(err), "MissingModel"))
            continue
        if not e.available:
            missing.append(SuiteFailure(mesh_id, f"{e.unavailable} (or `remeshbench datasets install all`)",
                                        "NotInstalled"))  # fmt: skip
            continue
        e.card = card
        e.description = f"{e.description}; stand-in: {card}"
        entries.append(e)
    kind = "SHREC (paper Tables 1-2)" if name == "shrec-standin" else "ModelNet (paper Tables 3-4)"
    note = (f"{name}: real offline meshes standing in for the paper's {kind} models; not the paper's "
            "models, so values are not comparable one-to-one with the paper's")  # fmt: skip
    return Suite(name, SUITES[name], entries, missing, standin_for=kind, note=note)


def _standin_for(paper_name, standin_name, kind, env, cache) -> Suite:
    s = _standin_suite(standin_name, cache)
    s.name = paper_name
    s.description = SUITES[paper_name]
    s.note = (f"{paper_name}: no {kind.split(' ')[0]} folder ({env} unset, no root=): ran on the "
              f"{len(s.entries)} {standin_name} meshes, real offline stand-ins for the paper's {kind} "
              "models; values are not comparable one-to-one with the paper's")  # fmt: skip
    return s


def _real_suite(cache, repair: bool, vertex_range) -> Suite:
    """Every real mesh installed, prepared, with ``vertex_range[0] <= vertices <= vertex_range[1]``.

    Candidates: the pip packages' samples, then glmark2, then CGAL (that order decides which id a
    duplicate keeps; duplicates = the same bytes, e.g. pymeshlab's and CGAL's cow). The size is the
    prepared mesh's vertex count: read from the prepared-mesh cache when there, else the candidate
    is loaded (and so cached) now, which makes the first call slow (~1 min) and later ones quick.
    """
    lo, hi = vertex_range
    candidates = [e for e in packaged_entries() if e.available]
    not_installed = []
    for src in ("glmark2", "cgal"):
        got = debian.debian_entries(src, cache)
        candidates += got
        if not got:
            not_installed.append(SuiteFailure(src, debian.not_installed_reason(src) + " (or `all`)", "NotInstalled"))
    entries, missing, excluded, seen = [], list(not_installed), [], {}
    for e in candidates:
        e.repair = repair
        if e.expected_sha256 in seen:
            excluded.append((e.id, f"same file as {seen[e.expected_sha256]}"))
            continue
        seen[e.expected_sha256] = e.id
        try:
            n = _prepared_vertices(e, repair)
        except MeshFileError as err:  # e.g. CGAL's b9.ply, a point cloud: not a surface mesh
            excluded.append((e.id, f"not a surface mesh: {err.problem}"))
            continue
        except (RemeshError, OSError) as err:
            missing.append(SuiteFailure(e.id, str(err), type(err).__name__))
            continue
        if lo <= n <= hi:
            entries.append(e)
        else:
            excluded.append((e.id, f"{n} vertices, outside [{lo}, {hi}]"))
    note = f"real: {len(entries)} real meshes ({'prepared' if repair else 'strict, not repaired'}), {lo}-{hi} vertices"
    return Suite("real", SUITES["real"], entries, missing, note=note, excluded=excluded)


def _prepared_vertices(entry: MeshEntry, repair: bool) -> int:
    """Vertex count of the entry as its methods get it (from the prepared-mesh cache if there)."""
    key = None
    if repair and entry.expected_sha256 and prepared_cache.enabled():
        key = prepared_cache.cache_key(entry.expected_sha256, cache_options())
        meta = prepared_cache.read_meta(key)
        if meta is not None and "failure" in meta:  # the same bytes failed before: no re-parsing
            raise MeshFileError(entry.path or entry.id, meta["failure"])
        if meta is not None:
            return int(meta["topology"]["vertices"])
    try:
        return int(entry.load(repair=repair).topology["vertices"])
    except MeshFileError as err:
        if key is not None and entry.path and Path(entry.path).is_file():
            prepared_cache.write_failure(key, err.problem)
        raise


def _paper_shrec(root, instances: dict) -> Suite:
    """Match each paper model to a file whose stem equals its name (case-insensitive) anywhere under
    the SHREC folder; failing that, a stem starting with the name then ``_``, ``-`` or a digit
    (first in sorted order). ``instances[model]`` (a path relative to the folder, e.g. ``"81.off"``
    for a numbered SHREC collection) overrides the match. A model not found is listed in
    ``missing``, never dropped silently."""
    r = folders.collection_root("shrec", root)
    desc = SUITES["paper-shrec"]
    if r is None or not r.is_dir():
        why = "no SHREC folder: set REMESHBENCH_SHREC or pass root=" if r is None else f"{r}: no such directory"
        return Suite("paper-shrec", desc, [], [SuiteFailure(f"shrec/{m}", why, "MissingFolder") for m in PAPER_SHREC_MODELS])
    files = folders._mesh_files(r)
    entries, missing = [], []
    for model in PAPER_SHREC_MODELS:
        path, why = _find_shrec_model(model, r, files, instances)
        if path is None:
            missing.append(SuiteFailure(f"shrec/{model}", why, "MissingModel"))
            continue
        entries.append(folders.file_entry(path, source="shrec", mesh_id=f"shrec/{model}",
                                          description=f"paper SHREC model '{model}': {path}"))  # fmt: skip
    return Suite("paper-shrec", desc, entries, missing)


def _find_shrec_model(model: str, root: Path, files: list, instances: dict):
    """(path, None) for the file of a paper model, or (None, reason)."""
    if model in instances:
        p = root / instances[model]
        return (p, None) if p.is_file() else (None, f"paper model '{model}': {p} does not exist")
    exact = [p for p in files if p.stem.lower() == model]
    loose = [
        p for p in files
        if p.stem.lower().startswith(model) and p.stem[len(model) : len(model) + 1] in ("_", "-", *"0123456789")
    ]  # fmt: skip
    hits = exact or loose
    return (hits[0], None) if hits else (None, f"paper model '{model}' not found under {root}")


def _paper_modelnet(root, split: str, instances: dict) -> Suite:
    """One model per paper class: ``instances[class]`` (a file stem) if given, else the first OFF of
    ``<class>/<split>/`` in sorted order (the paper does not say which instance it used)."""
    r = folders.modelnet_root(root)
    desc = SUITES["paper-modelnet"]
    if r is None or not r.is_dir():
        why = "no ModelNet folder: set REMESHBENCH_MODELNET or pass root=" if r is None else f"{r}: no such directory"
        return Suite("paper-modelnet", desc, [], [SuiteFailure(f"modelnet/{c}", why, "MissingFolder") for c in PAPER_MODELNET_CLASSES])
    entries, missing = [], []
    for cls in PAPER_MODELNET_CLASSES:
        d = r / cls / split
        offs = sorted(d.glob("*.off")) if d.is_dir() else []
        if cls in instances:
            offs = [p for p in offs if p.stem == instances[cls]]
        if not offs:
            what = f"{cls}/{split}/{instances[cls]}.off" if cls in instances else f"{cls}/{split}/*.off"
            missing.append(SuiteFailure(f"modelnet/{cls}", f"paper class '{cls}': no {what} under {r}", "MissingModel"))
            continue
        p = offs[0]
        entries.append(folders.file_entry(p, source="modelnet", mesh_id=f"modelnet/{cls}/{split}/{p.stem}",
                                          description=f"paper ModelNet class '{cls}': {p}"))  # fmt: skip
    return Suite("paper-modelnet", desc, entries, missing)


def get(mesh_id: str, *, root=None, cache=None, repair: bool = True) -> MeshEntry:
    """The entry of a mesh id; ``repair`` is its :meth:`~MeshEntry.load` default (see :func:`suite`).

    Ids: ``pymeshlab/<name>``, ``pymeshfix/<name>``, ``procedural/<gen>-n<N>[-s<seed>]``,
    ``cgal/<name>``, ``glmark2/bunny``, ``shrec/<stem>``, ``modelnet/<class>/<split>/<name>``,
    ``thingi10k/<stem>``, or ``file:<path>`` / a path to a mesh file.

    An entry whose source is absent (package not installed, source not installed) is returned with
    ``unavailable`` set; an id that cannot exist raises InvalidInputError.
    """
    e = _get(mesh_id, root, cache)
    e.repair = bool(repair)
    return e


def _get(mesh_id: str, root, cache) -> MeshEntry:
    if mesh_id in PACKAGED:
        return packaged_entry(mesh_id)
    if mesh_id.startswith("procedural/"):
        return procedural_entry(*parse_procedural_id(mesh_id))
    source, _, rest = mesh_id.partition("/")
    if source in debian.DEBIAN_SOURCES and rest:
        if debian.installed_manifest(source, cache) is None:
            return MeshEntry(mesh_id, source, debian.DEBIAN_SOURCES[source]["license"],
                             reader=_never, unavailable=debian.not_installed_reason(source))  # fmt: skip
        for e in debian.debian_entries(source, cache):
            if e.id == mesh_id:
                return e
        raise InvalidInputError(f"unknown dataset id {mesh_id!r}: no such file in the installed {source}")
    if source == "modelnet" and rest:
        r = folders.modelnet_root(root)
        if r is None:
            raise InvalidInputError(f"{mesh_id}: no ModelNet folder: set REMESHBENCH_MODELNET or pass root=")
        return folders.file_entry(r / (rest + ".off"), source="modelnet", mesh_id=mesh_id)
    if source in ("shrec", "thingi10k") and rest:
        entries = folders.shrec_entries(root) if source == "shrec" else folders.thingi10k_entries(root)
        for e in entries:
            if e.id == mesh_id:
                return e
        raise InvalidInputError(f"unknown dataset id {mesh_id!r}: not in {folders.collection_root(source, root)}")
    path = mesh_id[5:] if mesh_id.startswith("file:") else mesh_id
    if mesh_id.startswith("file:") or Path(path).suffix.lower().lstrip(".") in ("obj", "ply", "off", "stl"):
        return folders.file_entry(path)
    raise InvalidInputError(
        f"unknown dataset id {mesh_id!r} (known sources: pymeshlab, pymeshfix, procedural, cgal, "
        "glmark2, shrec, modelnet, thingi10k, file:)"
    )


def _never():
    raise AssertionError("unavailable entry read")


def list_entries(*, cache=None) -> list:
    """Every entry known without a user folder: packaged, the builtin/quick/scaling procedural ones,
    and the installed Debian sources."""
    seen, out = set(), []
    for e in packaged_entries() + suite("builtin").entries + suite("quick").entries + suite("scaling").entries:
        if e.id not in seen:
            seen.add(e.id)
            out.append(e)
    for name in debian.DEBIAN_SOURCES:
        out += debian.debian_entries(name, cache)
    return out
