"""Triangle quality, angles and valence against hand-computed values."""

import numpy as np
import pytest
import trimesh

from remeshbench.metrics.quality import (angle_histogram, face_angles, quality, triangle_quality,
                                         valence)

EQUILATERAL = (np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]]), np.array([[0, 1, 2]]))


def test_equilateral_has_quality_one_and_60_degree_angles():
    v, f = EQUILATERAL
    assert triangle_quality(v, f)[0] == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(face_angles(v, f), 60.0)
    # Q does not depend on scale, position or orientation
    rot = trimesh.transformations.random_rotation_matrix(np.random.default_rng(0).random(3))[:3, :3]
    assert triangle_quality(v @ rot.T * 37 + 5, f)[0] == pytest.approx(1.0, abs=1e-12)


def test_slivers_go_to_zero():
    heights = [0.5, 0.1, 1e-2, 1e-4, 1e-8]
    q = [triangle_quality(np.array([[0.0, 0, 0], [1, 0, 0], [0.5, h, 0]]), np.array([[0, 1, 2]]))[0]
         for h in heights]
    assert all(a > b for a, b in zip(q, q[1:]))
    assert q[-1] < 1e-7
    needle = np.array([[0.0, 0, 0], [1, 0, 0], [1e-9, 1e-9, 0]])  # a short edge, not a flat one
    assert triangle_quality(needle, np.array([[0, 1, 2]]))[0] < 1e-8


def test_degenerate_face_has_quality_zero():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    assert triangle_quality(v, np.array([[0, 1, 2], [0, 0, 1], [0, 0, 0]])).tolist() == [0, 0, 0]


def test_right_isosceles_quality_and_angles():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    f = np.array([[0, 1, 2]])
    # S = 1/2, p = (2 + sqrt 2)/2, h = sqrt 2
    expected = 6 / np.sqrt(3) * 0.5 / ((2 + np.sqrt(2)) / 2 * np.sqrt(2))
    assert triangle_quality(v, f)[0] == pytest.approx(expected)
    assert np.allclose(face_angles(v, f)[0], [90, 45, 45])
    row = quality(v, f)
    assert row["share_obtuse"] == 0 and row["min_angle_deg"] == pytest.approx(45)


def test_angle_shares_on_mixed_faces():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0],       # equilateral
                  [3, 0, 0], [5, 0, 0], [4, np.tan(np.radians(32)), 0],     # 32-116-32
                  [6, 0, 0], [7, 0, 0], [6.5, 3, 0]])                       # acute, thin
    f = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    row = quality(v, f, details=True)
    thin_min = np.degrees(2 * np.arctan(0.5 / 3))
    assert row["share_obtuse"] == pytest.approx(1 / 3)
    assert row["share_angle_lt30"] == pytest.approx(1 / 3)  # the thin one only
    assert row["min_angle_deg"] == pytest.approx(thin_min)
    assert row["mean_min_angle_deg"] == pytest.approx((60 + 32 + thin_min) / 3)
    assert row["max_angle_deg"] == pytest.approx(116)
    hist = row["angle_histogram"]
    assert sum(hist["share"]) == pytest.approx(1)
    assert hist["share"][3] == pytest.approx(1 / 9)  # [15, 20): the thin apex, 18.9 degrees
    assert hist["share"][16] == pytest.approx(2 / 9)  # [80, 85): its two base angles, 80.5


def test_valence_of_icosphere():
    m = trimesh.creation.icosphere(subdivisions=3)
    val, interior = valence(np.asarray(m.faces), len(m.vertices))
    assert interior.all() and np.sum(val == 5) == 12 and np.sum(val == 6) == len(val) - 12
    row = quality(np.asarray(m.vertices), np.asarray(m.faces), details=True)
    assert row["share_valence6"] == pytest.approx((len(val) - 12) / len(val))
    assert row["valence_histogram"][5] == 12


def test_boundary_vertices_are_not_interior():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, 0.3, 0]])
    f = np.array([[0, 1, 3], [1, 2, 3], [2, 0, 3]])
    val, interior = valence(f, 4)
    assert val.tolist() == [3, 3, 3, 3] and interior.tolist() == [False, False, False, True]


def test_histogram_edges():
    edges, share = angle_histogram(np.array([0.0, 179.9, 90.0]), bin_width=10)
    assert len(edges) == 19 and share[0] == share[9] == share[17] == pytest.approx(1 / 3)
