"""Result files name the commit of the code that ran (remeshbench.bench.environment)."""

import subprocess
from pathlib import Path

import pytest

import remeshbench
from remeshbench.bench.environment import capture_environment


def _head(where):
    return subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                          text=True).stdout.strip()


def test_environment_commit_is_the_checkout_that_ran():
    # compared, not just matched against a pattern: the commit recorded must be the HEAD of the
    # checkout it names (the package's own tree, or the working directory for an installed one)
    git = capture_environment()["git"]
    where = {"package": Path(remeshbench.__file__).resolve().parent, "cwd": Path.cwd()}
    if git["source"] is None:
        if _head(Path.cwd()):
            pytest.fail("run from a git checkout, but no commit was recorded")
        pytest.skip("not run from a git checkout")
    assert git["commit"] == _head(where[git["source"]])
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                           cwd=where[git["source"]], capture_output=True, text=True).stdout.strip()
    assert git["dirty"] == bool(dirty)
