"""Dataset entries, loaded meshes and suites: the objects every source produces.

A :class:`MeshEntry` is cheap (nothing read): an id, a source, a license note and a ``reader`` that
returns the raw arrays. :meth:`MeshEntry.load` reads, hashes, cleans and summarises, giving a
:class:`LoadedMesh`. A :class:`Suite` is a named list of entries whose :meth:`Suite.load` loads all it
can and reports every member it could not load, with the reason, instead of stopping.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from ..errors import ChecksumError, MeshFileError, RemeshError
from ..io import read_mesh
from ..mesh.cleaning import CleanReport
from ..mesh.topology import summary
from . import prepared_cache
from .checksums import array_sha256, file_sha256
from .prepare import DEFAULT_REPAIR_OPTIONS, prepare

__all__ = [
    "MeshEntry",
    "LoadedMesh",
    "Suite",
    "SuiteFailure",
    "RawMesh",
    "DatasetUnavailableError",
    "cache_options",
]


class DatasetUnavailableError(RemeshError):
    """A dataset source is not present here (package not installed, folder not given, not installed)."""


def cache_options(clean_options=None, repair_options=None) -> dict:
    """The preparation options that key the prepared-mesh cache (defaults filled in)."""
    return {"clean": dict(clean_options or {}), "repair": {**DEFAULT_REPAIR_OPTIONS, **(repair_options or {})}}


@dataclass
class RawMesh:
    """What a reader returns: the arrays as stored, plus where they came from."""

    vertices: np.ndarray
    faces: np.ndarray
    sha256_bytes: str  # of the file's bytes, or of the generated arrays (procedural)
    path: Optional[str] = None
    notes: list = field(default_factory=list)


@dataclass
class LoadedMesh:
    """A dataset mesh ready for a benchmark: cleaned arrays plus everything needed to trust them.

    Attributes
    ----------
    id, source, license : str
    vertices : (n, 3) float64
        After :func:`~remeshbench.mesh.cleaning.clean` (the original file is never modified).
    faces : (m, 3) int64
    sha256_bytes : str
        SHA-256 of the file's bytes (procedural meshes: of the generated arrays, see
        :func:`array_sha256`).
    sha256_arrays : str
        SHA-256 of the cleaned arrays (:func:`array_sha256`).
    cleaning : CleanReport
    topology : dict
        :func:`~remeshbench.mesh.topology.summary` of the cleaned mesh.
    raw_topology : dict
        The same of the arrays as read, before cleaning.
    path : str or None
    notes : list of str
        What the reader did (polygons triangulated, ...) and checksum verification.
    preparation : dict
        The preparation stage's record (:func:`~remeshbench.datasets.prepare.prepare`): whether
        it repaired, what it did with counts, ``sha256_before`` / ``sha256_after``,
        ``topology_after``, and ``cache`` ("hit", "stored", "off").
    """

    id: str
    source: str
    license: str
    vertices: np.ndarray
    faces: np.ndarray
    sha256_bytes: str
    sha256_arrays: str
    cleaning: CleanReport
    topology: dict
    raw_topology: dict
    path: Optional[str] = None
    notes: list = field(default_factory=list)
    preparation: dict = field(default_factory=dict)

    def info(self) -> dict:
        """JSON-serialisable description (no arrays)."""
        return {
            "id": self.id,
            "source": self.source,
            "license": self.license,
            "path": self.path,
            "sha256_bytes": self.sha256_bytes,
            "sha256_arrays": self.sha256_arrays,
            "cleaning": self.cleaning.to_dict(),
            "topology": self.topology,
            "raw_topology": self.raw_topology,
            "notes": list(self.notes),
            "preparation": self.preparation,
        }


@dataclass
class MeshEntry:
    """One named mesh of a source; nothing is read until :meth:`load`.

    Attributes
    ----------
    id : str
        Unique, e.g. ``"pymeshlab/bunny"``, ``"procedural/torus_knot-n50000-s0"``, ``"cgal/elephant"``.
    source : str
        ``"pymeshlab"``, ``"pymeshfix"``, ``"procedural"``, ``"cgal"``, ``"glmark2"``, ``"shrec"``,
        ``"modelnet"``, ``"thingi10k"`` or ``"folder"``.
    license : str
        A short license / provenance note.
    reader : callable () -> RawMesh
        Raises :class:`DatasetUnavailableError` when the source is absent, MeshFileError for a bad
        file, ChecksumError for bytes that differ from the recorded checksum.
    description : str
    expected_sha256 : str or None
        If set, the bytes' SHA-256 must equal it (ChecksumError otherwise).
    expected : dict
        Topology the entry is stated to have (subset of :func:`summary` keys; ``"vertices"`` may be
        ``(lo, hi)``); checked by the tests, shown by ``datasets show``.
    tags : tuple of str
        E.g. ``"scan"``, ``"organic"``, ``"cad"``, ``"open"``, ``"dirty"``.
    unavailable : str or None
        Set when it is known up front that the entry cannot load (the reason).
    path : str or None
        The file the reader reads, when known without reading (lets :meth:`load` find a cached
        prepared mesh by the file's checksum without parsing the file).
    repair : bool
        Default of :meth:`load`'s ``repair`` (``suite(..., repair=)`` / ``get(..., repair=)``).
    card : str
        Why this mesh is in its suite (stand-in suites: what property of the paper's set it covers).
    checksum_origin : str
        Where ``expected_sha256`` comes from, for the notes ("the install manifest" for Debian data).
    """

    id: str
    source: str
    license: str
    reader: Callable[[], RawMesh] = field(repr=False)
    description: str = ""
    expected_sha256: Optional[str] = None
    expected: dict = field(default_factory=dict)
    tags: tuple = ()
    unavailable: Optional[str] = None
    path: Optional[str] = None
    repair: bool = True
    card: str = ""
    checksum_origin: str = "the recorded checksum"

    @property
    def available(self) -> bool:
        return self.unavailable is None

    def load(self, *, do_clean: bool = True, repair=None, cache: bool = True, repair_options=None,
             **clean_options) -> LoadedMesh:
        """Read, verify and prepare (clean, then repair unless ``repair=False``), and summarise.

        Parameters
        ----------
        do_clean : bool
            False keeps the arrays exactly as read (no cleaning, no repair).
        repair : bool, optional
            The preparation's repair step (:func:`~remeshbench.datasets.prepare.repair`); default
            ``self.repair`` (True unless the suite or ``get`` said otherwise). False is today's
            strict behaviour: cleaning only, a non-manifold mesh stays non-manifold.
        cache : bool
            Use the prepared-mesh cache (:mod:`~remeshbench.datasets.prepared_cache`) when
            repairing: the second load of a file is a checksum plus an ``.npz`` read.
        repair_options : dict, optional
            Keyword arguments of :func:`~remeshbench.datasets.prepare.repair`.
        **clean_options
            Passed to :func:`~remeshbench.mesh.cleaning.clean` (``merge_tolerance``,
            ``drop_zero_area``).

        Raises
        ------
        DatasetUnavailableError, MeshFileError, ChecksumError
        """
        if self.unavailable is not None:
            raise DatasetUnavailableError(f"{self.id}: unavailable: {self.unavailable}")
        repair = (self.repair if repair is None else bool(repair)) and do_clean
        options = cache_options(clean_options, repair_options)
        use_cache = repair and cache and prepared_cache.enabled()
        known = self._cached_by_checksum(options) if use_cache else None
        if known is not None:
            return known
        raw = self.reader()
        notes = list(raw.notes)
        if self.expected_sha256 is not None:
            self._check_sha(raw.sha256_bytes, raw.path)
            if f"SHA-256 verified against {self.checksum_origin}" not in notes:
                notes.append(f"SHA-256 verified against {self.checksum_origin}")
        # generated meshes (no file) are not stored: regenerating them is what the cache would save
        key = prepared_cache.cache_key(raw.sha256_bytes, options) if use_cache and raw.path else None
        if key is not None:
            hit = prepared_cache.read(key)
            if hit is not None:
                return self._from_cache(hit, raw.path, notes)
        raw_topo = summary(raw.vertices, raw.faces)
        V, F, report, prep = _prepared(raw, raw_topo, do_clean, repair, repair_options,
                                       clean_options)
        topo = prep["topology_after"]
        if topo["faces"] == 0:
            raise MeshFileError(raw.path or self.id, "no faces left after cleaning")
        prep["cache"] = "off"
        mesh = LoadedMesh(
            id=self.id,
            source=self.source,
            license=self.license,
            vertices=V,
            faces=F,
            sha256_bytes=raw.sha256_bytes,
            sha256_arrays=prep["sha256_after"],
            cleaning=report,
            topology=topo,
            raw_topology=raw_topo,
            path=raw.path,
            notes=notes,
            preparation=prep,
        )
        if key is not None:
            prep["cache"] = "stored"
            meta = {"sha256_bytes": raw.sha256_bytes, "cleaning": report.to_dict(), "raw_topology": raw_topo,
                    "topology": topo, "notes": notes, "preparation": prep}  # fmt: skip
            if not prepared_cache.write(key, V, F, report.vertex_map, meta):
                prep["cache"] = "off (cache not writable)"
        return mesh

    def _cached_by_checksum(self, options):
        """The cached preparation of :attr:`path` when the file still has the recorded bytes
        checksum (no parsing), else None (a changed file goes on to the reader, which raises its
        own precise error)."""
        if not (self.expected_sha256 and self.path and Path(self.path).is_file()):
            return None
        if file_sha256(self.path) != self.expected_sha256:
            return None
        hit = prepared_cache.read(prepared_cache.cache_key(self.expected_sha256, options))
        if hit is None:
            return None
        notes = [n for n in hit[3]["notes"] if not n.startswith("SHA-256 verified")]
        return self._from_cache(hit, self.path,
                                notes + [f"SHA-256 verified against {self.checksum_origin}"])

    def _check_sha(self, actual: str, path) -> None:
        if actual != self.expected_sha256:
            raise ChecksumError(
                f"{self.id}: {path or 'generated arrays'}: SHA-256 {actual} "
                f"differs from the recorded {self.expected_sha256}"
            )

    def _from_cache(self, hit, path, notes) -> LoadedMesh:
        """A LoadedMesh from a cache hit; ``notes``: this entry's own (the cache is keyed by bytes,
        so the stored ones may come from another entry with the same file)."""
        V, F, vmap, meta = hit
        c = {k: v for k, v in meta["cleaning"].items() if k != "changed"}
        prep = {**meta["preparation"], "cache": "hit"}
        return LoadedMesh(
            id=self.id, source=self.source, license=self.license, vertices=V, faces=F,
            sha256_bytes=meta["sha256_bytes"], sha256_arrays=prep["sha256_after"],
            cleaning=CleanReport(**c, vertex_map=vmap), topology=meta["topology"],
            raw_topology=meta["raw_topology"], path=str(path) if path else None,
            notes=list(notes) + ["prepared mesh read from the cache (same bytes checksum and options)"],
            preparation=prep,
        )  # fmt: skip

    def info(self) -> dict:
        return {
            "id": self.id,
            "source": self.source,
            "license": self.license,
            "description": self.description,
            "tags": list(self.tags),
            "available": self.available,
            "unavailable": self.unavailable,
            "expected": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.expected.items()},
            "expected_sha256": self.expected_sha256,
            "repair": self.repair,
            "card": self.card,
        }


@dataclass
class SuiteFailure:
    """A suite member that could not be loaded, and why (the exception's message and class)."""

    id: str
    reason: str
    error: str

    def info(self) -> dict:
        return {"id": self.id, "reason": self.reason, "error": self.error}


@dataclass
class Suite:
    """A named list of entries, plus members that could not even be resolved (``missing``).

    Attributes
    ----------
    repair : bool
        Whether :meth:`load` repairs (the preparation stage); ``suite(name, repair=False)`` keeps
        the strict behaviour.
    standin_for : str or None
        Set when the members stand in for a data set that is not here (``paper-shrec`` without a
        SHREC folder: ``"SHREC (paper Tables 1-2)"``); None when they are the real thing.
    note : str
        One sentence saying what the suite really holds, for reports to print with every table
        (e.g. that ``paper-shrec`` ran on the offline stand-ins, not the paper's models).
    excluded : list of (id, reason)
        Candidates left out by the suite's rules (``real``: outside the vertex range, duplicates).
    """

    name: str
    description: str
    entries: list
    missing: list = field(default_factory=list)  # SuiteFailure for members not found at all
    repair: bool = True
    standin_for: Optional[str] = None
    note: str = ""
    excluded: list = field(default_factory=list)

    def __len__(self):
        return len(self.entries) + len(self.missing)

    def ids(self) -> list:
        return [e.id for e in self.entries]

    def load(self, **load_options):
        """Load every member that can be loaded.

        Returns
        -------
        meshes : list of LoadedMesh
        failures : list of SuiteFailure
            Members missing from the source (e.g. a paper model absent from the user's SHREC
            folder), unavailable, unreadable or failing their checksum, each with its reason.
        """
        load_options.setdefault("repair", self.repair)
        meshes, failures = [], list(self.missing)
        for entry in self.entries:
            try:
                meshes.append(entry.load(**load_options))
            except (RemeshError, OSError) as exc:
                failures.append(SuiteFailure(entry.id, str(exc), type(exc).__name__))
        return meshes, failures

    def info(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "repair": self.repair,
            "standin_for": self.standin_for,
            "note": self.note,
            "entries": [e.info() for e in self.entries],
            "missing": [m.info() for m in self.missing],
            "excluded": [{"id": i, "reason": r} for i, r in self.excluded],
        }


def _prepared(raw: RawMesh, raw_topo: dict, do_clean: bool, repair: bool, repair_options,
              clean_options):
    """``(vertices, faces, cleaning, preparation)`` of the arrays as read: the preparation stage
    (:func:`~remeshbench.datasets.prepare.prepare`), or with ``do_clean=False`` the arrays
    untouched and a preparation record that says so."""
    if do_clean:
        return prepare(raw.vertices, raw.faces, repair_mesh=repair, repair_options=repair_options,
                       clean_options=clean_options, raw_topology=raw_topo)
    V, F = raw.vertices, raw.faces
    report = CleanReport(vertices_in=len(V), faces_in=len(F), vertices_out=len(V),
                         faces_out=len(F), vertex_map=np.arange(len(V)))
    sha = array_sha256(V, F)
    prep = {"repair": False, "summary": "arrays as read (do_clean=False)", "steps": None,
            "sha256_before": sha, "sha256_after": sha, "topology_after": raw_topo}
    return V, F, report, prep


def file_reader(path, *, triangulate: bool = True) -> Callable[[], RawMesh]:
    """A reader for a mesh file: hashes its bytes and reads it with :func:`remeshbench.io.read_mesh`."""

    def read() -> RawMesh:
        p = Path(path)
        mesh = read_mesh(p, triangulate=triangulate)  # raises MeshFileError for missing/bad files
        return RawMesh(mesh.vertices, mesh.faces, file_sha256(p), str(p), list(mesh.notes))

    return read
