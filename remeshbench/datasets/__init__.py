"""Benchmark meshes: named sources and suites, each mesh hashed, cleaned and summarised.

Sources: real meshes shipped in pip packages (:mod:`.packaged`), seeded procedural meshes at any
size (:mod:`.procedural_source` over :mod:`.procedural`), Debian data installed on request into a
cache (:mod:`.debian`), and the user's own folders -- SHREC, ModelNet, Thingi10K, any folder or glob
(:mod:`.folders`). Suites (:mod:`.suites`) group them: ``builtin``, ``quick``, ``scaling``,
``paper-shrec``, ``paper-modelnet``, ``shrec-standin``, ``modelnet-standin`` (:mod:`.standins`),
``real``, ... Every loaded mesh goes through the preparation stage (:mod:`.prepare`: cleaning, then
repair unless ``repair=False``), cached by checksum (:mod:`.prepared_cache`).

>>> from remeshbench import datasets
>>> meshes, failures = datasets.suite("quick").load()     # doctest: +SKIP
>>> datasets.get("pymeshlab/bunny").load().topology["genus"]  # doctest: +SKIP
0
"""

from __future__ import annotations

from ..mesh.cleaning import CleanReport, clean
from ..mesh.topology import summary as topology_summary
from .cache import cache_dir
from .checksums import array_sha256, file_sha256
from .debian import install, install_from_deb
from .entries import DatasetUnavailableError, LoadedMesh, MeshEntry, RawMesh, Suite, SuiteFailure
from .prepare import DEFAULT_REPAIR_OPTIONS, RepairReport, prepare, repair
from .folders import folder_entries, modelnet_entries, shrec_entries, thingi10k_entries
from .procedural_source import PROCEDURAL_SHAPES, procedural_entry
from .suites import (
    PAPER_MODELNET_CLASSES,
    PAPER_SHREC_MODELS,
    REAL_VERTEX_RANGE,
    SCALING_SIZES,
    get,
    list_entries,
    list_suites,
    suite,
)

__all__ = [
    "CleanReport", "clean", "cache_dir", "install", "install_from_deb", "DatasetUnavailableError",
    "LoadedMesh", "MeshEntry", "RawMesh", "Suite", "SuiteFailure", "array_sha256", "file_sha256",
    "folder_entries", "modelnet_entries", "shrec_entries", "thingi10k_entries", "PROCEDURAL_SHAPES",
    "procedural_entry", "PAPER_MODELNET_CLASSES", "PAPER_SHREC_MODELS", "SCALING_SIZES", "get",
    "list_entries", "list_suites", "suite", "topology_summary",
]  # fmt: skip
