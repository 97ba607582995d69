"""Shared fixtures of the test suite."""

import os
from pathlib import Path

import pytest

TESTS = str(Path(__file__).resolve().parent)


@pytest.fixture
def child_sees_test_methods(monkeypatch):
    """Child processes (isolated runs) can import the test methods in tests/ (``module:Class``)."""
    monkeypatch.setenv("PYTHONPATH", TESTS + os.pathsep + os.environ.get("PYTHONPATH", ""))
