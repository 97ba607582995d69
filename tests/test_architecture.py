"""The layer order of docs/architecture.md, enforced: `lint-imports` checks the contracts of
pyproject.toml ([tool.importlinter]: layers, metrics independent of methods, reports off the
method registry, no import cycle between files, private modules kept private), so CI fails on an
upward import. The second test shows the check failing on purpose: a copy of the package with one
upward import and one cycle added must break those contracts."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "pyproject.toml"


def _lint_imports(package_parent: Path, config: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` on the remeshbench found first on the path in ``package_parent``."""
    exe = Path(sys.executable).with_name("lint-imports")
    if not exe.exists():
        found = shutil.which("lint-imports")
        if found is None:
            pytest.fail("lint-imports not found: import-linter is part of the test extra "
                        "(pip install -e '.[test]')")
        exe = Path(found)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(package_parent)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep)
                                 if p])}
    # from package_parent, so that its remeshbench (the source tree) is the one analysed
    return subprocess.run([str(exe), "--no-cache", "--no-logo", str(config)], cwd=package_parent,
                          env=env, capture_output=True, text=True, timeout=300)


def test_import_contracts_hold():
    result = _lint_imports(ROOT, CONFIG)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def test_an_upward_import_and_a_cycle_break_the_contracts(tmp_path):
    copy = tmp_path / "src"
    shutil.copytree(ROOT / "remeshbench", copy / "remeshbench",
                    ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    # the results layer (bottom) importing the harness above it
    store = copy / "remeshbench" / "results" / "store.py"
    store.write_text(store.read_text().replace(
        "from .columns import", "from ..bench import spec as _upward  # noqa: F401\nfrom .columns import", 1))
    # a file cycle inside the datasets package: checksums -> entries -> checksums
    checksums = copy / "remeshbench" / "datasets" / "checksums.py"
    checksums.write_text(checksums.read_text().replace(
        "import numpy as np\n", "import numpy as np\n\nfrom . import entries as _cycle  # noqa: F401\n", 1))
    config = tmp_path / "pyproject.toml"
    shutil.copyfile(CONFIG, config)
    result = _lint_imports(copy, config)
    out = result.stdout
    assert result.returncode != 0, out
    assert "remeshbench.results is not allowed to import remeshbench.bench" in out, out
    assert "remeshbench.results.store -> remeshbench.bench.spec" in out, out
    assert "No cycles are allowed in remeshbench.datasets" in out, out


#: Lines of code a function may have, its docstring not counted (a public entry point documents
#: every parameter in numpydoc; what a reader must hold is the code).
MAX_FUNCTION_LINES = 80


def test_no_function_a_reader_cannot_hold():
    import ast

    long = []
    for path in sorted((ROOT / "remeshbench").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            lines = node.end_lineno - node.lineno + 1
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
                    and isinstance(first.value.value, str):
                lines -= first.end_lineno - first.lineno + 1
            if lines > MAX_FUNCTION_LINES:
                long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({lines} lines)")
    assert not long, "split these functions (docs/architecture.md):\n" + "\n".join(long)
