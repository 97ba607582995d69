"""The columns of a record (one row of ``records.csv``, one task) and the task's resume key.

Columns, in order: :data:`ID_COLUMNS` (what the task was), :data:`RUN_COLUMNS` (what happened),
every metric of :data:`~remeshbench.results.metric_catalogue.METRICS`, then :data:`JSON_COLUMNS`
(nested values, stored as JSON text). Each is documented in docs/results-format.md; within a
schema, columns are only ever appended to these lists.
"""

from __future__ import annotations

import datetime
import hashlib
import json

from .._json import jsonable
from .metric_catalogue import METRICS

__all__ = ["ID_COLUMNS", "RUN_COLUMNS", "JSON_COLUMNS", "METRIC_COLUMNS", "record_columns",
           "task_key", "utc_timestamp"]

#: What identifies a task; (method, method_version, params, mesh_sha256, target, repeat, seed)
#: is the resume key (:func:`task_key`). ``group`` is the spec section the task belongs to
#: (e.g. ``quality`` for Tables 1-4, ``timing`` for Table 5 / Figure 16); ``method`` is the
#: method's label in the spec (its registry name unless the spec gives a label, e.g.
#: ``csf-1thread`` for csf with ``params = {threads = 1}``).
ID_COLUMNS = ["task_key", "group", "suite", "mesh", "mesh_sha256", "mesh_vertices", "mesh_faces",
              "method", "method_version", "params", "target_vertices", "repeat", "seed"]
#: What happened: status is one of :data:`~remeshbench.results.status.STATUSES`.
RUN_COLUMNS = ["status", "error", "seconds", "search_seconds", "wall_seconds", "peak_rss_mb",
               "knob", "tries", "finished_at"]
#: Nested values, stored as JSON text in the CSV.
JSON_COLUMNS = ["knob_tries", "info", "details"]
#: The metric columns (``target_vertices`` of the metrics row is the identity column above).
METRIC_COLUMNS = [name for name in METRICS if name not in ID_COLUMNS + RUN_COLUMNS]


def record_columns() -> list[str]:
    """Every column of ``records.csv``, in order."""
    return ID_COLUMNS + RUN_COLUMNS + METRIC_COLUMNS + JSON_COLUMNS


def task_key(method: str, method_version: str, params, mesh_sha256: str, target, repeat: int,
             seed: int) -> str:
    """The resume key of a task: a short hash of what makes two tasks the same computation."""
    blob = json.dumps([method, method_version, jsonable(params or {}), mesh_sha256,
                       None if target is None else int(target), int(repeat), int(seed)],
                      sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def utc_timestamp() -> str:
    """Now, as the UTC ISO-8601 text of ``finished_at`` / ``started`` (whole seconds)."""
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
