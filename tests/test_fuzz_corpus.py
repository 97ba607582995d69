"""Replays every case the fuzz campaign saved (tests/corpus/*.npz): each must now give a mesh or
a typed error, in a child process so that a case that still segfaults fails this test instead of
killing the test run."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

CORPUS = Path(__file__).resolve().parent / "corpus"
CASES = sorted(CORPUS.glob("*.npz")) if CORPUS.is_dir() else []

REPLAY = r'''
import json, sys, numpy as np
from remeshbench.errors import RemeshError
from remeshbench.methods.csf import remesh
data = np.load(sys.argv[1], allow_pickle=False)
params = json.loads(str(data["params"]))
try:
    v, f, _ = remesh(data["vertices"], data["faces"], **params)
except RemeshError as exc:
    print("typed", type(exc).__name__)
else:
    assert np.isfinite(v).all() and (len(f) == 0 or (f.min() >= 0 and f.max() < len(v)))
    print("mesh", len(v))
'''


@pytest.mark.skipif(not CASES, reason="the fuzz campaign has saved no failing case")
@pytest.mark.parametrize("case", CASES, ids=[c.stem for c in CASES])
def test_saved_case_no_longer_fails(case):
    from remeshbench.bench.isolation import child_environment

    res = subprocess.run([sys.executable, "-c", REPLAY, str(case)], capture_output=True,
                         text=True, timeout=300, env=child_environment())
    assert res.returncode == 0, f"{case.name}: exit {res.returncode}\n{res.stderr[-2000:]}"
    assert res.stdout.split()[0] in ("typed", "mesh")
