"""A ``remeshbench.results/1`` file (the single-file format before run directories), written the
way that old runner wrote it: nothing in the package writes this format any more, but
:func:`remeshbench.results.load_run` still reads it (docs/results-format.md, "Versioning")."""

from __future__ import annotations

import json
from pathlib import Path

from remeshbench.results.legacy import LEGACY_SCHEMA


def write_legacy_results(path, document: dict) -> Path:
    path = Path(path)
    path.write_text(json.dumps({"schema": LEGACY_SCHEMA, **document}))
    return path
