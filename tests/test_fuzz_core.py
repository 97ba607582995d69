"""Fuzzing the C++ core through its Python API, at a small budget (CI).

Every call either returns a well-formed mesh (finite coordinates, indices in range, no duplicate
faces) or raises a typed :class:`~remeshbench.errors.RemeshError`. Anything else -- another
exception type, a non-finite output, an index out of range -- fails; a segfault kills the test
run, which is also a failure. ``scripts/fuzz-campaign`` runs the same properties for longer, each
case in a child process, and writes what fails into ``tests/corpus/``.

Budget: ``REMESHBENCH_FUZZ_EXAMPLES`` examples per test (default 40).
"""

import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from fuzz_strategies import BROKEN, meshes, remesh_params
from remeshbench.errors import RemeshError

EXAMPLES = int(os.environ.get("REMESHBENCH_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _check_output(v, f):
    v, f = np.asarray(v), np.asarray(f)
    assert v.ndim == 2 and v.shape[1] == 3 and f.ndim == 2 and f.shape[1] == 3
    assert np.isfinite(v).all(), "non-finite output coordinates"
    assert len(f) == 0 or (f.min() >= 0 and f.max() < len(v)), "face index out of range"
    keys = np.sort(f, axis=1)
    assert len(np.unique(keys, axis=0)) == len(keys), "duplicate faces in the output"


@FUZZ
@given(mesh=meshes(), params=remesh_params())
def test_remesh_returns_a_mesh_or_a_typed_error(mesh, params):
    from remeshbench.methods.csf import remesh

    v, f, defect = mesh
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out_v, out_f, info = remesh(v, f, **params)
        except RemeshError as exc:
            assert str(exc), "a typed error must say what is wrong"
            return
    assert defect not in BROKEN, f"{defect} input was accepted"
    _check_output(out_v, out_f)


@FUZZ
@given(mesh=meshes())
def test_csf_field_returns_finite_values_or_a_typed_error(mesh):
    from remeshbench.methods.csf import csf_field

    v, f, defect = mesh
    try:
        field = csf_field(v, f)
    except RemeshError:
        return
    assert defect not in BROKEN
    for key in ("raw", "smoothed"):
        if key in field:
            assert np.isfinite(np.asarray(field[key], float)).all(), key


@FUZZ
@given(mesh=meshes(defects=("none", "jitter", "holes", "out_of_range", "negative_index")))
def test_core_entry_points_validate_indices(mesh):
    """The bindings themselves (below the Python validation) never read out of bounds."""
    from remeshbench import _core

    v, f, defect = mesh
    f32 = f.astype(np.int32)
    for call in (lambda: _core.check_manifold(v, f32),
                 lambda: _core.vertex_normals(v, f32),
                 lambda: _core.mean_edge_length(v, f32),
                 lambda: _core.closest_points(v, f32, v[:5] + 0.01)):
        try:
            call()
        except RemeshError:
            continue
        except TypeError:  # nanobind's signature check (a wrong dtype/shape): also clean
            continue
        assert defect not in ("out_of_range", "negative_index"), "bad index accepted by the core"


@pytest.mark.parametrize("points", [np.full((3, 3), np.nan), np.full((2, 3), 1e300),
                                    np.zeros((0, 3))])
def test_closest_points_of_odd_queries(points):
    from remeshbench import _core
    from remeshbench.datasets import procedural

    v, f = procedural.sphere(200)
    try:
        out = _core.closest_points(v, f.astype(np.int32), points)
    except (RemeshError, TypeError):
        return
    assert out is not None
