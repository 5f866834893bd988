"""The PyVista front door: types in and out, the accessor, the input left alone."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import pvcurveinsert
from pvcurveinsert import datasets

CUBIC = [[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]]


@pytest.fixture()
def grid():
    return datasets.example_mesh("example1-coarse")


def test_grid_in_grid_out_and_input_untouched(grid):
    grid.point_data["f"] = grid.points[:, 0].copy()
    before = grid.copy(deep=True)
    out = pvcurveinsert.insert_curve(grid, CUBIC)
    assert isinstance(out, pv.UnstructuredGrid)
    assert grid == before  # same points, cells and arrays
    for name in ("LengthScale", "PointStatus", "OriginalPointId", "f"):
        assert name in out.point_data
    for name in ("MinAngle", "CellStatus", "OriginalCellId"):
        assert name in out.cell_data
    assert int(out.field_data["Inserted"][0]) == 15


def test_polydata_in_polydata_out(grid):
    poly = pv.PolyData.from_regular_faces(grid.points, grid.cells.reshape(-1, 4)[:, 1:])
    out = pvcurveinsert.insert_curve(poly, CUBIC)
    assert isinstance(out, pv.PolyData) and out.is_all_triangles


def test_accessor_matches_the_function(grid):
    a = grid.curveinsert.insert(CUBIC, min_angle=20.0)
    b = pvcurveinsert.insert_curve(grid, CUBIC, min_angle=20.0)
    assert np.array_equal(a.points, b.points)
    assert np.array_equal(a.cell_data["OriginalCellId"], b.cell_data["OriginalCellId"])


def test_polyline_dataset_as_curve(grid):
    line = pv.lines_from_points(
        np.column_stack([np.linspace(0.1, 0.9, 5), np.full(5, 0.31), np.zeros(5)])
    )
    out, result = pvcurveinsert.insert_curve(grid, line, kind="polyline", return_result=True)
    assert len(result.curve_lines) == 1
    assert out.n_points == result.points.shape[0]


def test_bad_option_is_a_clear_error(grid):
    with pytest.raises(pvcurveinsert.InvalidOptionError, match="removal_factor"):
        pvcurveinsert.insert_curve(grid, CUBIC, removal_factor=5.0)
