"""Angle measures: vectorised and scalar versions agree and stay finite."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.quality import (
    mesh_min_angle,
    min_angles,
    smallest_angle_index,
    tri_angles,
    tri_min_angle,
    triangle_angles,
)
from pvcurveinsert.core.trimesh import TriMesh

coord = st.floats(-100, 100, allow_nan=False, allow_infinity=False)


def test_right_and_equilateral_triangles():
    h = math.sqrt(3) / 2
    pts = np.array([[0, 0], [1, 0], [0, 1], [0.5, h]])
    ang = triangle_angles(pts, np.array([[0, 1, 2], [0, 1, 3]]))
    assert ang[0] == pytest.approx([90, 45, 45])
    assert ang[1] == pytest.approx([60, 60, 60])
    assert min_angles(pts, [[0, 1, 2], [0, 1, 3]]) == pytest.approx([45, 60])


def test_z_column_is_ignored():
    pts = np.array([[0, 0, 5.0], [1, 0, -3.0], [0, 1, 1.0]])
    assert triangle_angles(pts, [[0, 1, 2]])[0] == pytest.approx([90, 45, 45])


def test_degenerate_cells_give_finite_angles_without_warnings():
    pts = np.array([[0, 0], [1, 0], [2, 0], [0, 0], [0, 0]], dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ang = triangle_angles(pts, [[0, 1, 2], [0, 1, 3], [0, 3, 4]])
        low = min_angles(pts, [[0, 1, 2], [0, 1, 3], [0, 3, 4]])
    assert np.isfinite(ang).all()
    assert ang[0] == pytest.approx([0, 180, 0])
    assert low.tolist() == [0, 0, 0]
    m = TriMesh(pts, [[0, 1, 2]])
    assert tri_min_angle(m, 0) == 0.0
    assert tri_angles(m, 0) == pytest.approx((0, 180, 0))


def test_empty_input():
    assert triangle_angles(np.zeros((0, 2)), np.zeros((0, 3), int)).shape == (0, 3)
    assert min_angles(np.zeros((0, 2)), np.zeros((0, 3), int)).shape == (0,)


@settings(max_examples=200, deadline=None)
@given(st.lists(coord, min_size=6, max_size=6))
def test_angles_sum_to_180_and_scalar_matches_vectorised(c):
    pts = np.array(c).reshape(3, 2)
    ab, ac = pts[1] - pts[0], pts[2] - pts[0]
    cross = ab[0] * ac[1] - ab[1] * ac[0]
    if abs(cross) < 1e-6 * (1 + np.abs(pts).max() ** 2):
        return  # near-degenerate: the sum is not well conditioned
    tri = [0, 1, 2] if cross > 0 else [0, 2, 1]
    ang = triangle_angles(pts, [tri])[0]
    assert ang.sum() == pytest.approx(180.0, abs=1e-6)
    m = TriMesh(pts, [tri])
    assert tri_angles(m, 0) == pytest.approx(tuple(ang), abs=1e-9)
    assert tri_min_angle(m, 0) == pytest.approx(ang.min(), abs=1e-9)
    assert ang[smallest_angle_index(m, 0)] == pytest.approx(ang.min(), abs=1e-9)


def test_mesh_min_angle_skips_dead_triangles():
    m = TriMesh([[0, 0], [4, 0], [4, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    expected = math.degrees(math.atan2(1, 4))
    assert mesh_min_angle(m) == pytest.approx(expected)
    assert mesh_min_angle(m, [1]) == pytest.approx(expected)
    m.flip(1)  # the shared diagonal; both slots are recycled
    assert mesh_min_angle(m) == pytest.approx(expected)
    assert mesh_min_angle(m, []) == 180.0
