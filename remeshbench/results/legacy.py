"""The one reader of the single-file format before run directories (schema
``remeshbench.results/1``, a ``results.json``): kept so that :func:`remeshbench.results.load_run`
reads every result remeshbench ever wrote (docs/results-format.md, "Versioning"). Nothing writes
this format any more.

Its rows become ordinary run/2 records: ``group`` ``quality`` (what that runner measured),
``repeat`` 0, the file's seed, the task key computed as the runner computes it. Nothing else in
the package knows that the old format existed.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InvalidInputError
from .columns import task_key

__all__ = ["LEGACY_SCHEMA", "legacy_records"]

LEGACY_SCHEMA = "remeshbench.results/1"


def legacy_records(path) -> tuple[dict, list[dict]]:
    """``(meta, records)`` of a ``remeshbench.results/1`` file: ``meta`` in run.json's shape
    (``schema``, ``environment``, ``spec``, ``meshes``, ``mesh_failures``), one record dict per
    row (record columns, metrics flattened).

    Raises
    ------
    InvalidInputError
        Not JSON, or not a ``remeshbench.results/1`` file.
    """
    path = Path(path)
    try:
        document = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"{path}: not a readable result file ({exc})") from None
    if not isinstance(document, dict) or document.get("schema") != LEGACY_SCHEMA:
        raise InvalidInputError(f"{path}: not a {LEGACY_SCHEMA} file")
    meshes = document.get("meshes", {})
    config = document.get("config", {})
    records = []
    for row in document.get("rows", []):
        mesh = meshes.get(row["mesh"], {})
        record = {"group": "quality", "suite": config.get("suite", ""), "mesh": row["mesh"],
                  "mesh_sha256": mesh.get("sha256_arrays") or mesh.get("sha256_bytes") or "",
                  "mesh_vertices": mesh.get("vertices"), "mesh_faces": mesh.get("faces"),
                  "method": row["method"], "method_version": row.get("method_version", ""),
                  "params": (config.get("params") or {}).get(row["method"]) or {},
                  "target_vertices": row.get("target_vertices"), "repeat": 0,
                  "seed": config.get("seed", 0), "status": row["status"],
                  "error": row.get("error", ""), "seconds": row.get("seconds"),
                  "wall_seconds": row.get("wall_seconds"), "peak_rss_mb": row.get("peak_rss_mb"),
                  "info": row.get("info", {}), "knob_tries": [], "details": {}}
        record["task_key"] = task_key(record["method"], record["method_version"],
                                      record["params"], record["mesh_sha256"],
                                      record["target_vertices"], 0, record["seed"])
        for key, value in (row.get("metrics") or {}).items():
            record.setdefault(key, value)
        records.append(record)
    meta = {"schema": LEGACY_SCHEMA, "environment": document.get("environment", {}),
            "spec": config, "meshes": meshes, "mesh_failures": document.get("mesh_failures", [])}
    return meta, records
