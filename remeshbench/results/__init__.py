"""The results layer: what a run's records are, and how they are stored and read.

- :mod:`.status` -- :class:`Status`, the one vocabulary of run statuses;
- :mod:`.metric_catalogue` -- :data:`METRICS`, every metric column with its direction and unit;
- :mod:`.columns` -- the record columns, the task's resume key, the records' timestamps;
- :mod:`.store` -- :class:`RunWriter` and :func:`load_run` (a run directory, schema
  ``remeshbench.run/2``);
- :mod:`.legacy` -- the one reader of the older single-file ``results.json``.

It imports nothing of remeshbench but ``errors`` and ``_json`` (docs/architecture.md): the
harness writes through it, reports and comparisons read through it.
"""

from __future__ import annotations

from .columns import (ID_COLUMNS, JSON_COLUMNS, METRIC_COLUMNS, RUN_COLUMNS, record_columns,
                      task_key, utc_timestamp)
from .metric_catalogue import HIGHER, LOWER, METRICS, NONE, MetricInfo
from .status import STATUSES, VALUE_STATUSES, Status
from .store import RUN_SCHEMA, RunData, RunWriter, load_run, write_json_atomic

__all__ = ["Status", "STATUSES", "VALUE_STATUSES", "METRICS", "MetricInfo", "HIGHER", "LOWER",
           "NONE", "ID_COLUMNS", "RUN_COLUMNS", "JSON_COLUMNS", "METRIC_COLUMNS",
           "record_columns", "task_key", "utc_timestamp", "RUN_SCHEMA", "RunData", "RunWriter",
           "load_run", "write_json_atomic"]
