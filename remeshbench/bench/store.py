"""Result files: one self-describing JSON document per benchmark run (asv/pyperf style).

Schema ``remeshbench.results/1``::

    {"schema": ..., "environment": {...}, "config": {...},
     "meshes": {id: {source, sha256, vertices, faces, ...}},
     "rows": [{"mesh", "method", "status", "error", "seconds", "metrics": {...}, ...}, ...]}

Written atomically after every row, so an interrupted run keeps everything computed so far.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from .._json import jsonable
from ..errors import InvalidInputError

SCHEMA = "remeshbench.results/1"

__all__ = ["SCHEMA", "save_results", "load_results"]


def save_results(path, document: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(jsonable({"schema": SCHEMA, **document}, nan_to_none=True), indent=1))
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
