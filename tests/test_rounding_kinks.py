"""Polyline corners and rounding: control points collinear to their own precision are no corners."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from vtkmodules.vtkFiltersSources import vtkLineSource

import pvcurveinsert as pci
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.spline import (
    ROUNDING_FLOAT32,
    ROUNDING_FLOAT64,
    coordinate_rounding,
    drop_rounding_kinks,
    drop_straight_points,
)
from pvcurveinsert.datasets import maple_leaf

P1, P2 = (-0.37, -0.21, 0.0), (0.41, 0.33, 0.0)


def _mesh() -> pv.PolyData:
    return pv.Plane(i_resolution=20, j_resolution=20).triangulate()


def _n_curve_vertices(curve) -> int:
    _, res = pci.insert_curve(_mesh(), curve, kind="polyline", return_result=True)
    return len(res.curve_point_ids)


def test_float32_line_sample_is_one_straight_piece():
    line = pv.Line(P1, P2, resolution=100)
    assert line.points.dtype == np.float32
    # The old 1e-9 rad rule alone keeps most samples as corners: the test can fail.
    old = np.asarray(line.points, dtype=np.float64)[:, :2]
    prev, nxt = old[:-2], old[2:]
    a, b = old[1:-1] - prev, nxt - old[1:-1]
    turn = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]) / (
        np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    )
    assert np.sum(turn > 1e-9) > 10
    assert Curve(line.points, kind="polyline").corner_s.tolist() == [
        0.0,
        Curve(line.points, kind="polyline").length,
    ]


@pytest.mark.parametrize("source", ["pyvista", "vtk"])
def test_float32_line_inserts_like_the_two_point_line(source):
    if source == "pyvista":
        line = pv.Line(P1, P2, resolution=100)
    else:
        src = vtkLineSource()
        src.SetPoint1(*P1)
        src.SetPoint2(*P2)
        src.SetResolution(100)
        src.Update()
        line = src.GetOutput()
        assert line.GetPoints().GetDataType() == 10  # VTK_FLOAT
    assert _n_curve_vertices(line) == _n_curve_vertices(np.array([P1, P2]))


def test_one_degree_corner_stays_a_corner_in_float32():
    th = np.radians(1.0)
    a = np.linspace([0.0, 0.0], [1.0, 0.0], 101)
    b = np.linspace([1.0, 0.0], [1.0 + np.cos(th), np.sin(th)], 101)[1:]
    pts = np.vstack([a, b]).astype(np.float32)
    c = Curve(pts, kind="polyline")
    assert len(c.corner_s) == 3
    assert c.corner_s[1] == pytest.approx(1.0)


def test_one_degree_corners_of_a_float64_polyline_are_exact():
    th = np.radians(np.arange(1, 8))
    pts = np.cumsum(np.c_[np.cos(np.cumsum(th)), np.sin(np.cumsum(th))], axis=0)
    pts = np.vstack([[0.0, 0.0], pts])
    assert len(Curve(pts, kind="polyline").control_points) == len(pts)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_maple_leaf_keeps_its_corners(dtype):
    leaf = maple_leaf().astype(dtype)
    assert len(Curve(leaf, kind="polyline").corner_s) == 33


def test_fine_float32_arc_is_not_straightened():
    # Every sample of a fine arc is within rounding of its neighbours' chord;
    # dropping them all would make a chord of the quarter circle.
    t = np.linspace(0.0, np.pi / 2, 20001)
    arc = np.c_[np.cos(t), np.sin(t)].astype(np.float32).astype(np.float64)
    kept = drop_straight_points(arc, False)
    assert 100 < len(kept) < len(arc)
    # every dropped sample lies within the bound of the kept polyline
    c = Curve(kept, kind="polyline")
    _, dist = c.closest(arc)
    assert dist.max() <= 8 * ROUNDING_FLOAT32 * 1.0 * 1.01


def test_fine_float32_circle_keeps_a_polygon():
    t = np.linspace(0.0, 2 * np.pi, 40001)[:-1]
    circ = np.c_[np.cos(t), np.sin(t)].astype(np.float32).astype(np.float64)
    kept = drop_straight_points(circ, True)
    assert 100 < len(kept) < len(circ)
    _, dist = Curve(kept, kind="polyline", closed=True).closest(circ)
    assert dist.max() <= 8 * ROUNDING_FLOAT32 * 1.01


def test_float64_kink_above_rounding_is_kept():
    p = np.array([[0.0, 0.0], [0.5, 1e-12], [1.0, 0.0]])
    assert coordinate_rounding(p) == ROUNDING_FLOAT64
    assert drop_rounding_kinks(p, False, np.ones(3, bool)).all()
    # the same kink, within float64 rounding, is dropped
    q = np.array([[0.0, 0.0], [0.5, 1e-17], [1.0, 0.0]])
    assert drop_rounding_kinks(q, False, np.ones(3, bool)).tolist() == [True, False, True]


def test_a_back_and_forth_point_is_kept():
    p = np.float32([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0], [2.0, 0.0]]).astype(np.float64)
    assert len(drop_straight_points(p, False)) == 4
