"""Loads a script of benchmarks/ as a module, for the tests of its checks (benchmarks/ is not a
package: its scripts run as files)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load_benchmark(filename: str, name: str):
    """The module of benchmarks/<filename>, registered in sys.modules as ``name`` (dataclasses
    defined in it look their module up there), with benchmarks/ on sys.path as when the script
    runs (its ``import _common``; test_load.py passed only after another test had put it there)."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / filename)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
