"""The default sizing meets a quality bar: ``remesh(v, f)`` with every parameter at its default
(CSF paper variant, scale 1, 5 iterations) on five shapes.

Bounds were chosen from measurement (16 Dec 2026); the measured value is in the comment beside
each. Q is computed here in numpy (tests/_meshes_for_core.quality), validity by the independent
checks of tests/_mesh_checks.py, distances by trimesh: none of it is remeshbench.metrics.

The Q_avg bounds also guard the default iteration count: with ``iterations=1`` every shape falls
below its bound (measured at 1 iteration in the last column), so a default of 1 goes red here as
well as in test_default_iteration_count.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from _mesh_checks import assert_valid_like, flipped_against, max_distance_to, summary
from _meshes_for_core import quality
from remeshbench.datasets import procedural
from remeshbench.methods.csf import remesh

SHAPES = {
    "torus_knot": lambda: procedural.torus_knot(10000),
    "sphere": lambda: procedural.sphere(5000),
    "torus": lambda: procedural.torus(5000),
    "genus3": lambda: procedural.genus3(8000),
    "open_patch": lambda: procedural.open_patch(5000),
}

# shape: (Q_min bound, Q_avg bound)   measured at the defaults: Q_min, Q_avg | Q_avg at 1 iteration
# Q_min: every default run measured >= 0.500 (the sphere's 0.5003 is the tightest), so the bound
# is 0.495 for all: the margin covers rounding, not a real drop. Q_avg: measured - 0.006, which
# stays above the 1-iteration value by >= 0.004.
BARS = {
    "torus_knot": (0.495, 0.855),  # 0.5054, 0.8606 | 0.8449
    "sphere": (0.495, 0.858),      # 0.5003, 0.8654 | 0.8468
    "torus": (0.495, 0.851),       # 0.5045, 0.8573 | 0.8431
    "genus3": (0.495, 0.870),      # 0.5187, 0.8768 | 0.8500
    "open_patch": (0.495, 0.884),  # 0.5233, 0.8902 | 0.8640
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_default_remesh_meets_the_quality_bar(name):
    v, f = SHAPES[name]()
    out_v, out_f, info = remesh(v, f)
    q = quality(out_v, out_f)
    q_min, q_avg = BARS[name]
    assert q.min() >= q_min, f"{name}: Q_min {q.min():.4f}"
    assert q.mean() >= q_avg, f"{name}: Q_avg {q.mean():.4f}"
    # validity: manifold, oriented, no duplicate / zero-area / unreferenced, same topology
    assert_valid_like(out_v, out_f, summary(v, f))
    # no face turned over against the input surface (measured 0 on every shape)
    assert flipped_against(v, f, out_v, out_f) == 0
    # every vertex is ON the input surface (projection): measured <= 4.4e-16 of the diagonal,
    # float rounding of the closest-point computation. 1e-9 allows another algorithm's rounding;
    # an unprojected vertex after tangential smoothing is off by ~h^2 k, about 1e-4 here.
    assert max_distance_to(v, f, out_v) <= 1e-9
    # the default run is what the docs say it is
    assert info["scale"] == 1.0 and len(info["iterations"]) == 5 and info["variant"] == "paper"


def test_default_sizing_on_the_50k_knot_to_10k():
    # the benchmark case (issue 13: "on the 50k knot the default gives Q_avg 0.854, Q_min 0.483"):
    # defaults plus a target. Measured: 9,913 vertices, Q_min 0.4827, Q_avg 0.8540 (1 iteration:
    # Q_min 0.5048, Q_avg 0.8491). Q_min sits below the 0.5 of the smaller shapes at scale 1.
    v, f = procedural.torus_knot(50000)
    out_v, out_f, _ = remesh(v, f, target_vertices=10000)
    q = quality(out_v, out_f)
    assert abs(len(out_v) - 10000) <= 500
    assert q.min() >= 0.475, q.min()
    assert q.mean() >= 0.851, q.mean()
    assert_valid_like(out_v, out_f, summary(v, f))


def test_default_iteration_count():
    # 5, the authors' code's count (the paper gives none); documented in docs/csf-method.md
    assert inspect.signature(remesh).parameters["iterations"].default == 5


def test_more_iterations_improve_the_average_quality():
    # why the default is not 1: the loop keeps improving Q_avg (genus3: 0.850 at 1, 0.877 at 5)
    v, f = SHAPES["genus3"]()
    q1 = quality(*remesh(v, f, iterations=1)[:2]).mean()
    q5 = quality(*remesh(v, f, iterations=5)[:2]).mean()
    assert q5 >= q1 + 0.015, (q1, q5)  # measured gap 0.027
