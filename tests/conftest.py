"""Shared fixtures of the test suite."""

import os
from pathlib import Path

import pytest
from hypothesis import settings

TESTS = str(Path(__file__).resolve().parent)

# Property tests draw the same examples in every run (CI is repeatable: a red CI is a change of
# the code, not of the draw). REMESHBENCH_HYPOTHESIS=explore draws new ones at random, to look
# for cases; a case found so is then pinned by a named test (docs/testing.md, "Property tests").
settings.register_profile("repeatable", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile("explore" if os.environ.get("REMESHBENCH_HYPOTHESIS") == "explore" else "repeatable")


@pytest.fixture
def child_sees_test_methods(monkeypatch):
    """Child processes (isolated runs) can import the test methods in tests/ (``module:Class``)."""
    monkeypatch.setenv("PYTHONPATH", TESTS + os.pathsep + os.environ.get("PYTHONPATH", ""))


@pytest.fixture(autouse=True, scope="session")
def private_knob_cache(tmp_path_factory):
    """Runs of the test session learn knobs in a cache of their own, never the user's (a test
    that checks what the cache does sets its own file)."""
    path = tmp_path_factory.mktemp("knob-cache") / "knobs.jsonl"
    old = os.environ.get("REMESHBENCH_KNOB_CACHE")
    os.environ["REMESHBENCH_KNOB_CACHE"] = str(path)
    yield path
    if old is None:
        os.environ.pop("REMESHBENCH_KNOB_CACHE", None)
    else:
        os.environ["REMESHBENCH_KNOB_CACHE"] = old


@pytest.fixture(autouse=True)
def knob_cache_of_the_test(tmp_path_factory, monkeypatch):
    """Each test starts with an empty knob cache, so that what one test's runs learnt never
    changes how many tries another test sees (module-scoped runs use the session's)."""
    path = tmp_path_factory.mktemp("knobs") / "knobs.jsonl"
    monkeypatch.setenv("REMESHBENCH_KNOB_CACHE", str(path))
    return path
