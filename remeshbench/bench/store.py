"""Result files: one self-describing JSON document per benchmark run (asv/pyperf style).

Schema ``remeshbench.results/1``::

    {"schema": ..., "environment": {...}, "config": {...},
     "meshes": {id: {source, sha256, vertices, faces, ...}},
     "rows": [{"mesh", "method", "status", "error", "seconds", "metrics": {...}, ...}, ...]}

Written atomically after every row, so an interrupted run keeps everything computed so far.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError

SCHEMA = "remeshbench.results/1"

__all__ = ["SCHEMA", "save_results", "load_results"]


def _clean(value):
    """JSON-safe: numpy scalars/arrays to Python, NaN/inf to None (JSON has no NaN)."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def save_results(path, document: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_clean({"schema": SCHEMA, **document}), indent=1))
    os.replace(tmp, path)
    return path


def load_results(path) -> dict:
    """Read a result file, checking its schema.

    Raises
    ------
    InvalidInputError
        Not JSON, or not a remeshbench result file.
    """
    path = Path(path)
    try:
        document = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"{path}: not a readable result file ({exc})") from None
    if not isinstance(document, dict) or document.get("schema") != SCHEMA:
        raise InvalidInputError(f"{path}: not a {SCHEMA} file")
    return document
