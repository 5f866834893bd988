"""The PyVista front door: types in and out, the accessor, the input left alone."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from vtkmodules.util.numpy_support import numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkCellArray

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


@pytest.mark.parametrize("as_polydata", [False, True])
def test_output_arrays_are_the_results_in_vtk_layout(grid, as_polydata):
    mesh = grid
    if as_polydata:
        mesh = pv.PolyData.from_regular_faces(grid.points, grid.cells.reshape(-1, 4)[:, 1:])
    mesh.point_data["f"] = mesh.points[:, 0].copy()
    mesh.cell_data["m"] = np.arange(mesh.n_cells, dtype=np.int16)
    out, res = pvcurveinsert.insert_curve(mesh, CUBIC, return_result=True)
    m = len(res.triangles)
    cells = out.GetPolys() if as_polydata else out.GetCells()
    offsets = vtk_to_numpy(cells.GetOffsetsArray())
    assert offsets.dtype == np.int64 and np.array_equal(offsets, np.arange(m + 1) * 3)
    assert np.array_equal(vtk_to_numpy(cells.GetConnectivityArray()), res.triangles.reshape(-1))
    if not as_polydata:
        assert out.celltypes.dtype == np.uint8 and (out.celltypes == pv.CellType.TRIANGLE).all()
    assert np.array_equal(out.points, res.points)
    for name, values in res.point_data.items():
        assert out.point_data[name].dtype == values.dtype
        assert np.array_equal(out.point_data[name], values)
    for name, values in res.cell_data.items():
        assert out.cell_data[name].dtype == values.dtype
        assert np.array_equal(out.cell_data[name], values)


def _with_cells(grid, types_at: dict):
    """``grid`` with the cells in ``types_at`` made vertices or quads."""
    flat, types = [], []
    for c, row in enumerate(grid.cells.reshape(-1, 4)[:, 1:].tolist()):
        kind = types_at.get(c, pv.CellType.TRIANGLE)
        ids = {pv.CellType.VERTEX: row[:1], pv.CellType.QUAD: [*row, row[0]]}.get(kind, row)
        flat += [len(ids), *ids]
        types.append(kind)
    return pv.UnstructuredGrid(np.array(flat), np.array(types, dtype=np.uint8), grid.points)


@pytest.mark.parametrize(
    ("types_at", "named"),
    [
        ({7: pv.CellType.VERTEX, 40: pv.CellType.QUAD}, "cell 7 is a VTK_VERTEX"),
        ({7: pv.CellType.QUAD, 40: pv.CellType.VERTEX}, "cell 7 is a VTK_QUAD"),
        ({40: pv.CellType.QUAD}, "cell 40 is a VTK_QUAD"),
        ({12: pv.CellType.VERTEX}, "cell 12 is a VTK_VERTEX"),
    ],
)
def test_the_first_cell_that_is_not_a_triangle_is_named(grid, types_at, named):
    with pytest.raises(pvcurveinsert.InvalidMeshError, match=named):
        pvcurveinsert.insert_curve(_with_cells(grid, types_at), CUBIC)


def _cell_array(sizes):
    """A vtkCellArray with explicit offsets holding cells of ``sizes`` points."""
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    cells = vtkCellArray()
    connectivity = np.zeros(offsets[-1], dtype=np.int64)
    cells.SetData(
        numpy_to_vtkIdTypeArray(offsets, deep=True),
        numpy_to_vtkIdTypeArray(connectivity, deep=True),
    )
    return cells


def test_first_cell_not_of_size_by_blocks_and_in_fixed_size_storage(monkeypatch):
    from pvcurveinsert import vtkio

    monkeypatch.setattr(vtkio, "_BLOCK", 4)
    for bad in (None, 0, 3, 4, 5, 12, 13):  # first, last and inside blocks of 4 cells
        sizes = np.full(14, 3)
        if bad is not None:
            sizes[bad] = 4 if bad % 2 else 2
            sizes[-1] = 5  # a later bad cell too
        assert vtkio._first_cell_not_of_size(_cell_array(sizes), 3) == bad
    assert vtkio._first_cell_not_of_size(_cell_array([]), 3) is None
    pts = np.random.default_rng(0).random((6, 3))
    tri = pv.PolyData.from_regular_faces(pts, np.array([[0, 1, 2], [1, 2, 3]]))
    quad = pv.PolyData.from_regular_faces(pts, np.array([[0, 1, 2, 3], [2, 3, 4, 5]]))
    assert tri.GetPolys().IsStorageFixedSize() and quad.GetPolys().IsStorageFixedSize()
    assert vtkio._first_cell_not_of_size(tri.GetPolys(), 3) is None
    assert vtkio._first_cell_not_of_size(quad.GetPolys(), 3) == 0
    with pytest.raises(pvcurveinsert.InvalidMeshError, match="cell 0 is a VTK_QUAD"):
        pvcurveinsert.insert_curve(quad, CUBIC)


def test_internal_error_is_not_a_caller_error():
    """Engine bugs must never be caught by handlers meant for the caller's mistakes."""
    from pvcurveinsert import CurveInsertError, InternalError

    assert not issubclass(InternalError, ValueError)
    assert not issubclass(InternalError, CurveInsertError)
