"""The PyVista front door: types in and out, the accessor, the input left alone."""

from __future__ import annotations

import warnings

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


# ----------------------------------------------------------------------------- bad input

BAD_CURVES = {
    "ragged": ([[0.0, 0.5], [0.3], [1.0, 0.5]], "curve 0 is ragged"),
    "string": ("0,0.5 1,0.5", "the curve is a string"),
    "complex": (np.array(CUBIC) * (1 + 1e-3j), "complex coordinates"),
    "strings": ([["0", "a"], ["1", "b"]], "holds strings (for example 'a')"),
    "None": ([[0.0, 0.5], [None, 0.5]], "not numbers (for example None"),
    "booleans": (np.ones((4, 2), dtype=bool), "dtype bool"),
    "NaN": ([[0.0, 0.5], [0.5, np.nan], [1.0, 0.5]], "curve 0: curve point 1 is not finite"),
    "not planar": ([[0.0, 0.5, 0.0], [0.5, 0.4, 0.1], [1.0, 0.5, 0.0]], "not planar"),
    "a mesh as curve": (pv.Plane().triangulate().cast_to_unstructured_grid(), "vtkUnstructured"),
}


@pytest.mark.parametrize("case", BAD_CURVES)
def test_bad_curve_is_a_clear_invalid_curve_error(grid, case):
    curve, fragment = BAD_CURVES[case]
    with pytest.raises(pvcurveinsert.InvalidCurveError) as caught:
        pvcurveinsert.insert_curve(grid, curve)
    assert isinstance(caught.value, ValueError)
    assert fragment in str(caught.value)
    assert "inhomogeneous" not in str(caught.value)


@pytest.mark.parametrize(
    ("mesh", "fragment"),
    [
        (np.zeros((10, 3)), "the mesh is a ndarray, not a VTK or PyVista dataset"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "the mesh is a list"),
        (None, "the mesh is a NoneType"),
    ],
)
def test_a_mesh_that_is_no_dataset_is_a_clear_invalid_mesh_error(mesh, fragment):
    with pytest.raises(pvcurveinsert.InvalidMeshError, match=fragment) as caught:
        pvcurveinsert.insert_curve(mesh, CUBIC)
    assert isinstance(caught.value, ValueError)


def test_a_curve_off_the_mesh_plane_is_projected_with_a_warning(grid):
    lifted = np.column_stack([CUBIC, np.full(len(CUBIC), 0.3)])
    with pytest.warns(
        pvcurveinsert.CurveOffPlaneWarning, match=r"curve 0 lies 0\.3 off the mesh's plane"
    ):
        out = pvcurveinsert.insert_curve(grid, lifted)
    flat = pvcurveinsert.insert_curve(grid, CUBIC)
    assert np.array_equal(out.points, flat.points)  # inserted in the mesh's plane z = 0


def test_max_refinement_points_reaches_the_engine(grid):
    zigzag = [(0.1, 0.2), (0.3, 0.8), (0.5, 0.2), (0.7, 0.8), (0.9, 0.2)]
    options = {"kind": "polyline", "min_angle": 33.0, "smooth": False}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pvcurveinsert.QualityWarning)
        free = pvcurveinsert.insert_curve(grid, zigzag, **options)
        capped = pvcurveinsert.insert_curve(grid, zigzag, **options, max_refinement_points=3)
    assert int(free.field_data["RefinementPoints"][0]) > 3
    assert int(capped.field_data["RefinementPoints"][0]) == 3
    with pytest.raises(pvcurveinsert.InvalidOptionError, match="max_refinement_points"):
        pvcurveinsert.insert_curve(grid, CUBIC, max_refinement_points=-1)
