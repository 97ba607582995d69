"""Where the datasets keep what they install and prepare: one user cache directory."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir"]


def cache_dir() -> Path:
    """``$REMESHBENCH_CACHE`` or ``~/.cache/remeshbench``."""
    env = os.environ.get("REMESHBENCH_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "remeshbench"
