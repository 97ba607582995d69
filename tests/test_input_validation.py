"""The boundary validators and the explicit cleaning of remeshbench.mesh.checks."""

import numpy as np
import pytest

from remeshbench.errors import InvalidInputError, RemeshError
from remeshbench.mesh.checks import clean_mesh, validate_mesh

TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_valid_input_is_converted_to_core_dtypes():
    v, f = validate_mesh(TET_V.astype(np.float32), TET_F.astype(np.uint16))
    assert v.dtype == np.float64 and f.dtype == np.int32
    assert v.flags.c_contiguous and f.flags.c_contiguous
    assert np.array_equal(f, TET_F)


@pytest.mark.parametrize(
    "vertices, faces, message",
    [
        (np.zeros((0, 3)), TET_F, "no vertices"),
        (TET_V, np.zeros((0, 3), int), "no faces"),
        (TET_V[:, :2], TET_F, r"shape \(n, 3\)"),
        (TET_V, np.array([[0, 1, 2, 3]]), "polygons must be triangulated"),
        (TET_V, TET_F.ravel(), r"shape \(m, 3\)"),
        (np.where(np.arange(12).reshape(4, 3) == 4, np.nan, TET_V), TET_F, "vertex 1"),
        (np.where(np.arange(12).reshape(4, 3) == 11, np.inf, TET_V), TET_F, "vertex 3"),
        (TET_V, np.array([[0, 1, 2], [0, 1, 4]]), "face 1 has vertex index 4 out of range"),
        (TET_V, np.array([[0, -1, 2]]), "face 0 has a negative vertex index"),
        (TET_V, np.array([[0, 1.5, 2]]), "must be integers"),
        (TET_V, [[0, 1, 2], [0, 1]], "triangulated"),
        (TET_V.astype(complex), TET_F, "real numbers"),
    ],
)
def test_bad_input_raises_typed_error_naming_the_problem(vertices, faces, message):
    with pytest.raises(InvalidInputError, match=message) as info:
        validate_mesh(vertices, faces)
    assert isinstance(info.value, RemeshError) and isinstance(info.value, ValueError)


def test_clean_mesh_keeps_a_clean_mesh_and_its_order():
    v, f = validate_mesh(TET_V, TET_F)
    cv, cf, report = clean_mesh(v, f)
    assert np.array_equal(cv, v) and np.array_equal(cf, f)
    assert report["duplicate_vertices"] == report["duplicate_faces"] == 0
    assert np.array_equal(report["vertex_map"], np.arange(4))


def test_clean_mesh_merges_drops_and_counts():
    # tetrahedron with: vertex 0 duplicated as 4, a repeated-index face, a zero-area face on
    # collinear points 5-6-7, a duplicate of face 0 with other orientation, unreferenced vertex 8
    v = np.vstack([TET_V, TET_V[:1], [[2, 0, 0], [3, 0, 0], [4, 0, 0]], [[9, 9, 9]]])
    f = np.array([[0, 2, 1], [4, 1, 3], [0, 3, 2], [1, 2, 3], [1, 1, 2], [5, 6, 7], [1, 2, 0]])
    cv, cf, report = clean_mesh(*validate_mesh(v, f))
    assert report["duplicate_vertices"] == 1
    assert report["repeated_index_faces"] == 1
    assert report["zero_area_faces"] == 1
    assert report["duplicate_faces"] == 1
    assert report["unreferenced_vertices"] == 4  # 5, 6, 7 (only in the dropped face) and 8
    assert len(cv) == 4 and len(cf) == 4
    assert report["vertex_map"][4] == report["vertex_map"][0] == 0
    assert report["vertex_map"][8] == -1


def test_thin_but_nonzero_faces_are_kept():
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1e-6, 0]])
    _, cf, report = clean_mesh(*validate_mesh(v, [[0, 1, 2]]))
    assert len(cf) == 1 and report["zero_area_faces"] == 0


def test_all_degenerate_raises():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    with pytest.raises(InvalidInputError, match="all 1 faces are degenerate"):
        clean_mesh(*validate_mesh(v, [[0, 1, 2]]))
