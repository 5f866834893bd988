"""Awkward input: geometry that must give a correct mesh, input that must be refused.

Each case of issue 6 is a test.  "Correct" is the independent contract check
:func:`~pvcurveinsert.core.validate.check_result` (conforming, oriented, same
domain, curve as a chain of edges near the true curve, bit-identical outside
the modified region, every data array carried with its type), with the input
arrays unchanged.  "Refused" is a :class:`CurveInsertError` whose message
names the problem.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import test_paraview as pvtest
from fuzzcases import Case, build, data_arrays, make_mesh, run_case, transform
from shapes import EXAMPLE1_CUBIC, circle, square_mesh
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import (
    VTK_QUAD,
    VTK_TRIANGLE,
    vtkPolyData,
    vtkUnstructuredGrid,
)

from pvcurveinsert.algorithm import CurveInsertFilter
from pvcurveinsert.core import names
from pvcurveinsert.core.clip import Domain, SubCurve, clip_curve, keep_chords_inside
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import (
    CurveClippedWarning,
    CurveInsertError,
    InvalidCurveError,
    InvalidMeshError,
    InvalidOptionError,
    QualityWarning,
)
from pvcurveinsert.core.meshcheck import box_pairs
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.prepare import domain, prepare_curves, prepare_mesh
from pvcurveinsert.core.validate import check_result
from pvcurveinsert.vtkio import arrays_to_polydata, arrays_to_unstructured_grid, insert_curve_vtk


# ----------------------------------------------------------------------------- helpers
def grid_mesh(n: int = 8):
    """The unit square as n x n squares, each cut by its rising diagonal.

    Vertex (i, j) is at (i / n, j / n) exactly (n a power of two), with id j (n + 1) + i.
    """
    g = np.arange(n + 1) / n
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    v = (j * (n + 1) + i).ravel()
    tris = np.concatenate(
        [np.column_stack([v, v + 1, v + n + 2]), np.column_stack([v, v + n + 2, v + n + 1])]
    )
    return pts, tris.astype(np.int64)


def vid(n: int, x: float, y: float) -> int:
    return round(y * n) * (n + 1) + round(x * n)


def insert_ok(points, tris, control, *, allow=(QualityWarning,), **opts):
    """Insert, check the contract and that the input is untouched; (result, warnings)."""
    options = Options(**opts)
    pd, cd = data_arrays(points, len(tris), 7)
    before = (points.copy(), tris.copy(), {k: v.copy() for k, v in pd.items()})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = run(points, tris, [control], options, point_data=pd, cell_data=cd)
    unexpected = [w for w in caught if not issubclass(w.category, allow)]
    assert not unexpected, [str(w.message) for w in unexpected]
    assert np.array_equal(points, before[0]) and np.array_equal(tris, before[1])
    assert all(np.array_equal(pd[k], v) for k, v in before[2].items())
    curve = Curve(control, kind=options.kind, closed=options.closed)
    ls = res.curve_point_data[names.LENGTH_SCALE]
    check_result(
        points,
        tris,
        res,
        in_point_data=pd,
        in_cell_data=cd,
        curve=curve,
        curve_tolerance=0.06 * float(ls.max()),
    )
    status = res.point_data[names.POINT_STATUS]
    assert (status[res.curve_point_ids] == names.ON_CURVE).all()
    return res, [w for w in caught]


def assert_distinct_points(res) -> None:
    """No two output points at the same place (a reused vertex is not doubled)."""
    assert len(np.unique(res.points, axis=0)) == len(res.points)


def reused(res) -> np.ndarray:
    """Input point ids of the curve vertices that are original vertices."""
    opid = res.point_data[names.ORIGINAL_POINT_ID][res.curve_point_ids]
    return opid[opid >= 0]


@pytest.fixture(scope="module")
def grid8():
    return grid_mesh(8)


@pytest.fixture(scope="module")
def square():
    return square_mesh("pq30a0.004")


# ============================================================================= must work
def test_spline_through_existing_vertices_reuses_them(grid8):
    points, tris = grid8
    control = np.array([[0.125, 0.25], [0.5, 0.5], [0.875, 0.375]])  # all grid vertices
    res, _ = insert_ok(points, tris, control)
    ends = res.curve_points[res.curve_lines[0][[0, -1]], :2]
    assert np.array_equal(ends, control[[0, -1]])
    assert_distinct_points(res)


def test_example1_cubic_passes_exactly_through_a_vertex(grid8):
    points, tris = grid8
    res, _ = insert_ok(points, tris, EXAMPLE1_CUBIC)
    assert_distinct_points(res)


def test_polyline_along_existing_edges(grid8):
    """Along grid lines and diagonals: the curve edges are existing edges."""
    points, tris = grid8
    path = np.array([[0.125, 0.125], [0.5, 0.5], [0.5, 0.75], [0.875, 0.75]])
    res, _ = insert_ok(points, tris, path, kind="polyline", removal_factor=0.0)
    assert res.statistics["Removed"] == 0
    # Every grid vertex on the path is a curve vertex, and the new ones lie on its edges.
    on_path = {vid(8, 0.125 * k, 0.125 * k) for k in range(1, 5)}
    on_path |= {vid(8, 0.5, 0.625), vid(8, 0.5, 0.75), vid(8, 0.625, 0.75), vid(8, 0.75, 0.75)}
    assert on_path <= set(reused(res).tolist())


def test_vertex_lying_on_a_curve_segment_is_a_curve_vertex(grid8):
    """With no removal, a vertex exactly on a segment joins the chain with status 2."""
    points, tris = grid8
    path = np.array([[0.3, 0.5], [0.7, 0.5]])  # passes through the vertices at y = 0.5
    res, _ = insert_ok(points, tris, path, kind="polyline", removal_factor=0.0)
    assert {vid(8, 0.375, 0.5), vid(8, 0.5, 0.5), vid(8, 0.625, 0.5)} <= set(reused(res).tolist())


def test_polyline_along_the_boundary(grid8):
    points, tris = grid8
    path = np.array([[0.2, 0.0], [0.8, 0.0], [0.8, 0.4]])
    res, _ = insert_ok(points, tris, path, kind="polyline")
    assert (np.abs(res.curve_points[:3, 1]) == 0.0).all()


@pytest.mark.parametrize("kind", ["polyline", "spline"])
def test_closed_curve_tangent_to_the_boundary(square, kind):
    """A circle touching y = 0 at one point, from inside."""
    points, tris = square
    ring = circle((0.5, 0.25), 0.25, 16)
    assert ring[12, 1] == 0.0  # the lowest control point lies on the boundary
    res, caught = insert_ok(
        points, tris, ring, kind=kind, allow=(QualityWarning, CurveClippedWarning)
    )
    assert np.min(res.curve_points[:, 1]) >= 0.0
    if kind == "polyline":  # its vertex on y = 0 is a curve vertex; a spline's need not be
        assert np.min(res.curve_points[:, 1]) == 0.0
        assert not [w for w in caught if w.category is CurveClippedWarning]


@pytest.mark.parametrize(
    ("where", "start"),
    [
        ("interior vertex", (0.375, 0.5)),
        ("interior edge", (0.4375, 0.4375)),  # the middle of a diagonal
        ("boundary edge", (0.0, 0.3)),
        ("boundary vertex", (0.0, 0.375)),
        ("domain corner", (0.0, 0.0)),
    ],
)
def test_end_points_exactly_on_mesh_entities(grid8, where, start):
    points, tris = grid8
    control = np.array([start, [0.6, 0.7], [0.9, 0.8]])
    res, _ = insert_ok(points, tris, control)
    assert np.array_equal(res.curve_points[0, :2], start)


def test_curve_partly_outside_is_clipped_with_a_warning(square):
    points, tris = square
    control = np.array([[-0.3, 0.4], [0.5, 0.55], [1.4, 0.45]])
    res, caught = insert_ok(points, tris, control, allow=(QualityWarning, CurveClippedWarning))
    clip = [str(w.message) for w in caught if w.category is CurveClippedWarning]
    assert len(clip) == 1 and "lies outside and was dropped" in clip[0]
    assert "%" in clip[0] and "curve 0" in clip[0]
    assert len(res.curve_lines) == 1
    ends = res.curve_points[res.curve_lines[0][[0, -1]], 0]
    assert ends.tolist() == [0.0, 1.0]  # the piece's ends were put on the boundary


def test_curve_leaving_and_reentering_gives_several_pieces(square):
    points, tris = square
    control = np.array([[0.2, 0.5], [0.5, 1.3], [0.8, 0.5]])  # out through y = 1 and back
    res, caught = insert_ok(points, tris, control, allow=(QualityWarning, CurveClippedWarning))
    assert len(res.curve_lines) == 2
    assert res.curve_cell_data[names.CURVE_ID].tolist() == [0, 1]
    assert any("2 pieces inside are inserted as curves [0, 1]" in str(w.message) for w in caught)
    tops = [res.curve_points[line[-1], 1] for line in res.curve_lines[:1]]
    tops += [res.curve_points[line[0], 1] for line in res.curve_lines[1:]]
    assert tops == [1.0, 1.0]


def test_closed_curve_partly_outside_becomes_open_pieces(square):
    points, tris = square
    res, _ = insert_ok(
        points, tris, circle((0.9, 0.5), 0.3, 16), allow=(QualityWarning, CurveClippedWarning)
    )
    assert len(res.curve_lines) == 1
    line = res.curve_lines[0]
    assert line[0] != line[-1]  # open
    assert res.curve_points[line[[0, -1]], 0].tolist() == [1.0, 1.0]


def test_curve_through_a_hole_is_split_around_it():
    xy, tris = make_mesh("annulus", 0.08, 0)
    points = transform(xy, "unit")
    control = np.array([[0.1, 0.5], [0.5, 0.52], [0.9, 0.5]])  # across the hole of radius 0.2
    res, _ = insert_ok(points, tris, control, allow=(QualityWarning, CurveClippedWarning))
    assert len(res.curve_lines) == 2


def test_closed_curve(square):
    points, tris = square
    t = np.linspace(0, 2 * np.pi, 13)
    ellipse = np.column_stack([0.5 + 0.3 * np.cos(t), 0.5 + 0.15 * np.sin(t)])
    res, _ = insert_ok(points, tris, ellipse)
    line = res.curve_lines[0]
    assert line[0] == line[-1]


def test_curve_shorter_than_the_local_length_scale(square):
    points, tris = square
    res, _ = insert_ok(points, tris, np.array([[0.5, 0.5], [0.52, 0.51]]))
    assert len(res.curve_point_ids) == 2


def test_wiggles_smaller_than_the_mesh(square):
    points, tris = square
    x = np.linspace(0.1, 0.9, 40)
    wave = np.column_stack([x, 0.5 + 0.01 * np.sin(x * 120)])  # amplitude 1/10 of the cells
    insert_ok(points, tris, wave)


def test_tight_loop_smaller_than_the_mesh(square):
    points, tris = square
    insert_ok(points, tris, circle((0.5, 0.5), 0.015, 8))


@pytest.mark.parametrize("degrees", [3.0, 10.0])
def test_polyline_with_very_sharp_corners(square, degrees):
    points, tris = square
    half = np.radians(degrees) / 2
    tip = np.array([0.8, 0.5])
    arm = 0.6 * np.array([np.cos(half), np.sin(half)])
    hairpin = np.array([tip - arm * [1, -1], tip, tip - arm])
    res, _ = insert_ok(points, tris, hairpin, kind="polyline")
    assert np.min(np.linalg.norm(res.curve_points[:, :2] - tip, axis=1)) == 0.0


def test_duplicated_consecutive_control_points(square):
    points, tris = square
    control = np.array([[0.1, 0.3], [0.1, 0.3], [0.5, 0.6], [0.5, 0.6], [0.5, 0.6], [0.9, 0.4]])
    a, _ = insert_ok(points, tris, control)
    b, _ = insert_ok(points, tris, control[[0, 2, 5]])
    assert np.array_equal(a.points, b.points)


@pytest.mark.parametrize(
    "kind",
    [
        "graded",
        "anisotropic",
        "perturbed",
        "non_delaunay",
        "holes",
        "l_shape",
        "annulus",
        "islands",
    ],
)
def test_mesh_kinds(kind):
    xy, tris = make_mesh(kind, 0.07, 3)
    points = transform(xy, "unit")
    control = np.array([[0.05, 0.62], [0.4, 0.52], [0.75, 0.6], [0.97, 0.4]])
    insert_ok(points, tris, control, allow=(QualityWarning, CurveClippedWarning))


@pytest.mark.parametrize("where", ["far", "tiny"])
def test_far_from_the_origin_and_tiny(where):
    xy, tris = make_mesh("uniform", 0.07, 0)
    points = transform(xy, where)
    unit, _ = insert_ok(transform(xy, "unit"), tris, EXAMPLE1_CUBIC)
    res, _ = insert_ok(points, tris, transform(EXAMPLE1_CUBIC, where)[:, :2])
    # Scale-free: the same decisions as on the unit square.
    for key in ("Removed", "Inserted", "ReusedVertices", "FinalVertices"):
        assert res.statistics[key] == unit.statistics[key], key


def test_mesh_with_unused_points_carries_them(square):
    points, tris = square
    extra = np.vstack([points, [[5.0, 5.0, 0.0], [-1.0, 2.0, 0.0]]])
    res, _ = insert_ok(extra, tris, EXAMPLE1_CUBIC)
    opid = res.point_data[names.ORIGINAL_POINT_ID]
    assert {len(points), len(points) + 1} <= set(opid.tolist())


def test_every_common_data_type_is_carried_through(square):
    points, tris = square
    res, _ = insert_ok(points, tris, EXAMPLE1_CUBIC)  # checks dtype, shape and kept values
    pd, cd = data_arrays(points, len(tris), 7)
    for key, arr in pd.items():
        assert (
            res.point_data[key].dtype == arr.dtype
            and res.point_data[key].shape[1:] == arr.shape[1:]
        )
    for key, arr in cd.items():
        assert (
            res.cell_data[key].dtype == arr.dtype and res.cell_data[key].shape[1:] == arr.shape[1:]
        )
    # New points interpolate a linear field exactly; booleans take a vertex's value.
    new = res.point_data[names.ORIGINAL_POINT_ID] < 0
    x = res.points[new, 0] - points[:, 0].min()
    np.testing.assert_allclose(res.point_data["linear"][new], 2.0 * x, atol=1e-12)
    assert res.point_data["flag"].dtype == bool


def _vtk_grid_with_everything(points, tris):
    pd, cd = data_arrays(points, len(tris), 3)
    pd.pop("flag")  # VTK has no bool arrays (vtkBitArray is skipped on purpose)
    cd.pop("flag")
    grid = arrays_to_unstructured_grid(points, tris, pd, cd)
    label = vtkStringArray()
    label.SetName("Label")
    label.InsertNextValue("wafer 7, layer 3")
    grid.GetFieldData().AddArray(label)
    grid.GetFieldData().AddArray(_named(numpy_to_vtk(np.array([42.0, 43.0])), "Time"))
    return grid, pd, cd


def _named(array, name):
    array.SetName(name)
    return array


def test_vtk_layer_carries_arrays_and_string_field_data(square):
    points, tris = square
    grid, pd, cd = _vtk_grid_with_everything(points, tris)
    out, *_ = insert_curve_vtk(grid, EXAMPLE1_CUBIC)
    fd = out.GetFieldData()
    assert fd.GetAbstractArray("Label").GetValue(0) == "wafer 7, layer 3"
    assert vtk_to_numpy(fd.GetArray("Time")).tolist() == [42.0, 43.0]
    for key, arr in pd.items():
        got = vtk_to_numpy(out.GetPointData().GetArray(key))
        assert got.dtype == arr.dtype and got.shape[1:] == arr.shape[1:], key
    for key, arr in cd.items():
        got = vtk_to_numpy(out.GetCellData().GetArray(key))
        assert got.dtype == arr.dtype and got.shape[1:] == arr.shape[1:], key


# ============================================================================= refused
def _refused(error, match, points, tris, control=EXAMPLE1_CUBIC, **opts):
    with pytest.raises(error, match=match):
        run(points, tris, [control], Options(**opts))


def test_points_not_in_one_plane(grid8):
    points, tris = grid8
    p = points.copy()
    p[40, 2] = 1e-3
    _refused(InvalidMeshError, r"not planar in z: point 40 has z = 0\.001", p, tris)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(grid8, bad):
    points, tris = grid8
    p = points.copy()
    p[7, 1] = bad
    _refused(InvalidMeshError, "point 7 has a non-finite coordinate", p, tris)


def test_inverted_and_zero_area_cells(grid8):
    points, tris = grid8
    t = tris.copy()
    t[5] = t[5, ::-1]
    _refused(InvalidMeshError, "cell 5 is inverted", points, t)
    flat = points.copy()
    flat[vid(8, 0.5, 0.5), :2] = [0.5, 0.375]  # onto the vertex below: cells collapse
    with pytest.raises(InvalidMeshError, match="zero area|inverted"):
        run(flat, tris, [EXAMPLE1_CUBIC])
    t = tris.copy()
    t[9] = [t[9, 0], t[9, 0], t[9, 1]]
    _refused(InvalidMeshError, "cell 9 repeats a point", points, t)


def test_non_manifold_edge(grid8):
    points, tris = grid8
    a, b = vid(8, 0.5, 0.5), vid(8, 0.625, 0.5)
    apex = len(points)
    p = np.vstack([points, [[0.55, 0.45, 0.0]]])  # a third cell on the edge a-b, below it
    t = np.vstack([tris, [[b, a, apex]]])
    with pytest.raises(InvalidMeshError, match=rf"edge \({a}, {b}\) is shared by 3 cells"):
        run(p, t, [EXAMPLE1_CUBIC])


def test_duplicate_points_make_a_crack(grid8):
    points, tris = grid8
    # Give the cells right of x = 0.5 their own copies of the points on that line.
    line = [vid(8, 0.5, j / 8) for j in range(9)]
    copy = {v: len(points) + k for k, v in enumerate(line)}
    p = np.vstack([points, points[line]])
    t = tris.copy()
    right = points[t, 0].mean(axis=1) > 0.5
    for v, w in copy.items():
        t[right] = np.where(t[right] == v, w, t[right])
    with pytest.raises(InvalidMeshError, match=r"points \d+ and \d+ are both at .* crack"):
        run(p, t, [EXAMPLE1_CUBIC])


def test_t_junction():
    # Two cells above the edge 0-1 meet at its midpoint 4; one cell below uses 0-1 whole.
    p = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0], [1, 0, 0], [1, -1, 0]], float)
    t = np.array([[0, 4, 3], [4, 1, 2], [4, 2, 3], [0, 5, 1]])
    with pytest.raises(
        InvalidMeshError, match=r"point 4 .* lies on the boundary edge .*T-junction"
    ):
        run(p, t, [np.array([[0.2, 0.5], [1.8, 0.6]])])


def test_pinched_vertex():
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [2, 1, 0], [2, 2, 0], [1, 2, 0]], float)
    t = np.array([[0, 1, 2], [2, 3, 4], [2, 4, 5]])  # two fans meet at point 2 only
    with pytest.raises(InvalidMeshError, match="point 2 .* separate fans"):
        run(p, t, [np.array([[1.2, 1.5], [1.8, 1.6]])])


def test_overlapping_cells():
    p = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, 0.8, 0]], float)
    t = np.array([[0, 1, 2], [0, 1, 3]])  # both above the edge 0-1
    with pytest.raises(InvalidMeshError, match=r"cells \[0, 1\] lie on the same side"):
        run(p, t, [np.array([[0.3, 0.2], [0.6, 0.3]])])


def test_empty_mesh():
    with pytest.raises(InvalidMeshError, match="empty: it has no points"):
        run(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), [EXAMPLE1_CUBIC])
    with pytest.raises(InvalidMeshError, match="empty: it has no cells"):
        run(np.eye(3)[:, :2], np.zeros((0, 3), dtype=np.int64), [EXAMPLE1_CUBIC])


def test_non_integer_cell_ids(grid8):
    points, tris = grid8
    _refused(InvalidMeshError, "integer vertex ids", points, tris + 0.5)


@pytest.mark.parametrize(
    ("control", "match"),
    [
        (np.array([[0.5, 0.5]]), "curve 0: a curve needs at least 2 distinct points, got 1"),
        (np.array([[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]), "at least 2 distinct points, got 1"),
        (np.array([[0.2, 0.2], [np.nan, 0.5]]), "curve 0: curve point 1 is not finite"),
        (np.array([[0.2, 0.2], [np.inf, 0.5]]), "curve point 1 is not finite"),
        (np.array([[2.0, 2.0], [3.0, 3.0]]), "curve 0 lies entirely outside the mesh"),
        (np.array([[0.1, 0.1], [0.9, 0.9], [0.9, 0.1], [0.1, 0.9]]), "curve 0 intersects itself"),
        (np.zeros((3, 4)), r"shape \(k, 2\) or \(k, 3\)"),
    ],
)
def test_bad_curves(grid8, control, match):
    points, tris = grid8
    kind = "polyline" if len(control) == 4 else "spline"
    _refused(InvalidCurveError, match, points, tris, control, kind=kind)


def test_curve_that_only_grazes_the_domain(grid8):
    points, tris = grid8
    graze = np.array([[-0.5, -0.499], [0.001, 0.0005], [0.5, -0.499]])  # dips in by ~1e-3
    with pytest.raises(InvalidCurveError, match="sliver"):
        run(points, tris, [graze], Options(kind="polyline"))


def test_no_curve(grid8):
    points, tris = grid8
    with pytest.raises(InvalidCurveError, match="no curve was given"):
        run(points, tris, [])


@pytest.mark.parametrize(
    ("option", "value", "match"),
    [
        ("min_angle", 40.0, r"min_angle must be in \[0, 33\]"),
        ("min_angle", float("nan"), "min_angle must be in"),
        ("removal_factor", -0.1, r"removal_factor must be in \[0, 2\]"),
        ("length_scale_factor", 0.0, "length_scale_factor must be in"),
        ("equidistribution_tolerance", 2.0, "equidistribution_tolerance must be in"),
        ("max_sweeps", -1, "max_sweeps must be an integer >= 0"),
        ("max_sweeps", 2.5, "max_sweeps must be an integer"),
        ("kind", "bezier", "kind must be one of 'spline', 'polyline'"),
        ("equidistribution", "jacobi", "equidistribution must be one of"),
        ("smooth", "yes", "smooth must be True or False"),
        ("closed", 1, "closed must be None, True or False"),
    ],
)
def test_options_out_of_range(option, value, match):
    with pytest.raises(InvalidOptionError, match=match):
        Options(**{option: value})


def test_every_refusal_is_a_curve_insert_error_and_a_value_error():
    for cls in (InvalidMeshError, InvalidCurveError, InvalidOptionError):
        assert issubclass(cls, CurveInsertError) and issubclass(cls, ValueError)


# ----------------------------------------------------------------- through the VTK filter
def _filter_messages(mesh, curve_points, **setters):
    source = vtkPolyData()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.column_stack([curve_points, np.zeros(len(curve_points))])))
    source.SetPoints(pts)
    f = CurveInsertFilter()
    f.SetInputDataObject(0, mesh)
    f.SetInputDataObject(1, source)
    for name, value in setters.items():
        getattr(f, f"Set{name}")(value)
    errors: list[str] = []
    warns: list[str] = []

    def grab(store):
        @calldata_type(VTK_STRING)  # the message comes with the event
        def observer(_obj, _event, data):
            store.append(str(data))

        return observer

    f.AddObserver(vtkCommand.ErrorEvent, grab(errors))
    f.AddObserver(vtkCommand.WarningEvent, grab(warns))
    ok = f.GetExecutive().Update()
    return ok, errors, warns, f


def test_vtk_filter_reports_a_mixed_cell_mesh_with_the_cell_and_its_type(grid8):
    points, tris = grid8
    grid = vtkUnstructuredGrid()
    vp = vtkPoints()
    vp.SetData(numpy_to_vtk(points))
    grid.SetPoints(vp)
    for k, tri in enumerate(tris[:6].tolist()):
        if k == 3:
            grid.InsertNextCell(VTK_QUAD, 4, [0, 1, 10, 9])
        else:
            grid.InsertNextCell(VTK_TRIANGLE, 3, tri)
    ok, errors, _, _ = _filter_messages(grid, EXAMPLE1_CUBIC)
    assert ok == 0 and len(errors) == 1
    assert "cell 3 is a VTK_QUAD" in errors[0] and "Triangulate" in errors[0]


def test_vtk_filter_reports_refusals_through_the_error_output(grid8):
    points, tris = grid8
    line = [vid(8, 0.5, j / 8) for j in range(9)]
    p = np.vstack([points, points[line]])
    t = tris.copy()
    right = points[t, 0].mean(axis=1) > 0.5
    for k, v in enumerate(line):
        t[right] = np.where(t[right] == v, len(points) + k, t[right])
    ok, errors, _, f = _filter_messages(arrays_to_polydata(p, t), EXAMPLE1_CUBIC)
    assert ok == 0 and "crack" in errors[0] and "clean()" in errors[0]
    assert f.GetOutputDataObject(0).GetNumberOfCells() == 0
    ok, errors, _, _ = _filter_messages(arrays_to_polydata(points, tris), [[2.0, 2.0], [3.0, 3]])
    assert ok == 0 and "curve 0 lies entirely outside the mesh" in errors[0]


def test_vtk_filter_reports_clipping_through_the_warning_output(grid8):
    points, tris = grid8
    curve = np.array([[-0.3, 0.4], [0.5, 0.55], [1.4, 0.45]])
    ok, errors, warns, f = _filter_messages(arrays_to_polydata(points, tris), curve)
    assert ok == 1 and not errors
    assert any("CurveClippedWarning: curve 0 leaves the mesh" in w for w in warns)
    assert f.GetOutputDataObject(0).GetNumberOfCells() > len(tris)


# ----------------------------------------------------------------- regressions from the fuzzer
HOLE_CLOSE_PASS = Case(
    "holes",
    0.05,
    1137566382,
    "unit",
    "closed",
    [0.080433, 0.176665, 0.691352, 0.615202, 0.689703, 0.551367, 0.223126, 0.173218]
    + [0.655177, 0.338543, 0.716561, 0.188429, 0.1485, 0.117966, 0.317474, 0.724142]
    + [0.020533, 0.21892, 0.369847, 0.942563, 0.404718, 0.634327, 0.503, 0.291712],
)
THROUGH_HOLE_VERTEX = Case(
    "annulus",
    0.07,
    1032966075,
    "unit",
    "through_vertices",
    [0.245968, 0.376933, 0.490337, 0.753493, 0.410643, 0.008083, 0.87229, 0.564745]
    + [0.962258, 0.626352, 0.869133, 0.058355, 0.075023, 0.30568, 0.505361, 0.676371]
    + [0.656397, 0.1026, 0.468107, 0.989193, 0.69794, 0.298452, 0.745324, 0.157072],
    {"length_scale_factor": 2.0},
)


@pytest.mark.parametrize(
    "case",
    [
        HOLE_CLOSE_PASS,
        # Fixed (issue 17): a chord leaving the domain beside a hole's vertex on the
        # curve is split at that vertex, not halved onto it (clip.points_inside).
        THROUGH_HOLE_VERTEX,
    ],
    ids=["closed", "spline"],
)
def test_curve_passing_a_hole_closer_than_its_spacing(case):
    """A chord between two curve points would cut through the hole: more points go in."""
    points, tris, control, opts = build(case)
    xy, _, work, _ = prepare_mesh(points, tris)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CurveClippedWarning)
        pieces = prepare_curves([control], opts, xy, work)
    dom = domain(xy, work)
    added = 0
    for curve in pieces:
        n = max(4, int(curve.length / (0.74 * case.h)))  # about the mesh's spacing
        s = np.linspace(0.0, curve.length, n + 1)[: -1 if curve.closed else None]
        s0, s1 = keep_chords_inside(curve, s, s, dom)
        ends = np.append(s1, curve.length) if curve.closed else s1
        p = curve.xy(ends)
        assert (dom.crossings(p[:-1], p[1:]) == 0).all()
        assert np.array_equal(s0, s1)
        added += len(s1) - len(s)
    assert added > 0
    assert run_case(case).verdict == "valid"


def test_curve_much_smaller_than_the_mesh_is_inserted_where_it_is(square):
    """A curve 1/30 of the spacing long: its two points are not moved onto a vertex."""
    points, tris = square
    control = np.array([[0.5, 0.5], [0.5005, 0.5]])
    res = run(points, tris, [control])
    check_result(points, tris, res, curve=Curve(control))
    assert np.array_equal(res.curve_points[:, :2], control)


def test_vertex_at_a_sloped_boundary_far_from_the_origin_keeps_the_area():
    """Points put on a sloped boundary edge at 1e6 are off it by an ulp; still valid."""
    xy, tris = make_mesh("annulus", 0.1, 0)
    points = transform(xy, "far")
    control = transform(np.array([[0.0, 0.45], [0.5, 0.2], [1.0, 0.55]]), "far")[:, :2]
    insert_ok(points, tris, control, allow=(QualityWarning, CurveClippedWarning))


WIGGLES_POKING_OUT = Case(
    "islands",
    0.05,
    1079157031,
    "tiny",
    "wiggly",
    [0.832093, 0.384624, 0.985026, 0.79138, 0.072113, 0.195209, 0.283771, 0.581187]
    + [0.24517, 0.306884, 0.678599, 0.805516, 0.622973, 0.228004, 0.536402, 0.019857]
    + [0.69873, 0.729755, 0.77141, 0.523328, 0.2741, 0.642792, 0.303968, 0.428463],
)


def test_tight_bends_poking_out_of_the_domain_are_clipped():
    """Wiggles whose tips leave the domain between evenly spaced samples are found."""
    points, tris, control, opts = build(WIGGLES_POKING_OUT)
    xy, _, work, _ = prepare_mesh(points, tris)
    with pytest.warns(CurveClippedWarning, match="the 3 pieces inside"):
        pieces = prepare_curves([control], opts, xy, work)
    dom = domain(xy, work)
    for piece in pieces:
        _, p = piece.polyline(piece.length / 2000)
        assert dom.contains(p).all()
    assert run_case(WIGGLES_POKING_OUT).verdict == "valid"


def test_closed_curve_far_from_the_origin_closes_despite_rounding():
    ring = circle((0.5, 0.5), 0.3, 12) + 1e6
    ring[-1] = np.nextafter(ring[-1], np.inf)  # the closing point one ulp off the first
    assert Curve(ring).closed


# ----------------------------------------------------------------- through the ParaView plugin
PARAVIEW_SCRIPT = """
import inspect, json, sys
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec
from paraview import servermanager
from paraview.simple import LoadPlugin, Plane, SplineSource, Triangulate

plugin, report_file = sys.argv[1:3]
LoadPlugin(plugin, remote=False, ns=globals())
mesh = Triangulate(Input=Plane(XResolution=10, YResolution=10))  # [-0.5, 0.5]^2
report = {}
for name, points in (
    ("clipped", [-0.9, 0.0, 0.0, 0.0, 0.1, 0.0, 0.9, 0.05, 0.0]),
    ("outside", [2.0, 2.0, 0.0, 3.0, 2.5, 0.0, 4.0, 2.0, 0.0]),
):
    spline = SplineSource()
    spline.ParametricFunction = "Spline"
    spline.ParametricFunction.Points = points
    insert = CurveInsert(Mesh=mesh, Curve=spline)
    print(f"=== {name}", file=sys.stderr, flush=True)
    insert.UpdatePipeline()
    report[name] = servermanager.Fetch(insert, idx=0).GetNumberOfCells()
json.dump(report, open(report_file, "w"))
"""


@pytest.mark.paraview
def test_paraview_plugin_shows_the_same_messages(tmp_path):
    """The plugin is the VTK filter: its warnings and errors reach ParaView's output."""
    pvpython = pvtest._tool("pvpython")  # as test_paraview.py: missing -> skip, in CI -> fail
    package = tmp_path / "pvpath"
    package.mkdir()
    (package / "pvcurveinsert").symlink_to(pvtest.ROOT / "pvcurveinsert", target_is_directory=True)
    script = tmp_path / "robustness.py"
    script.write_text(PARAVIEW_SCRIPT)
    report_file = tmp_path / "report.json"
    done = pvtest.run_pvpython([pvpython], package, script, pvtest.PLUGIN, report_file)
    assert report_file.exists(), done.stderr
    report = json.loads(report_file.read_text())
    clipped, outside = done.stderr.split("=== outside")
    assert "CurveClippedWarning: curve 0 leaves the mesh" in clipped
    assert report["clipped"] > 200
    assert "ERROR" in outside and "curve 0 lies entirely outside the mesh" in outside
    assert report["outside"] == 0
    assert "Traceback" not in done.stderr


# ----------------------------------------------------------------- the clipping pieces
def test_subcurve_of_a_closed_curve_wraps_through_its_start():
    square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    parent = Curve(square, kind="polyline")  # closed, length 4, corners at 0, 1, 2, 3
    piece = SubCurve(parent, 3.5, 0.5)  # from (0, 0.5) through the corner (0, 0) to (0.5, 0)
    assert not piece.closed and piece.length == 1.0
    assert piece.corner_s.tolist() == [0.0, 0.5, 1.0]
    assert piece.xy([0.0, 0.5, 1.0]).tolist() == [[0.0, 0.5], [0.0, 0.0], [0.5, 0.0]]
    s, d = piece.closest(np.array([[0.2, -0.1], [0.9, 0.8], [-0.1, 0.45]]))
    np.testing.assert_allclose(s, [0.7, 1.0, 0.05], atol=1e-12)
    np.testing.assert_allclose(d, [0.1, np.hypot(0.4, 0.8), 0.1], atol=1e-12)
    lo, hi = piece.bbox
    assert lo.tolist() == [0.0, 0.0] and hi.tolist() == [0.5, 0.5]


def test_clip_keeps_a_curve_along_the_boundary_whole():
    xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    dom = Domain(xy, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    along = Curve([[0.2, 0.0], [0.8, 0.0], [0.8, 0.5]], kind="polyline")
    assert clip_curve(along, dom).pieces == [along]
    far = Domain(xy + 1e6, dom.edges)
    shifted = Curve(along.control_points + 1e6, kind="polyline")
    assert clip_curve(shifted, far).pieces == [shifted]  # rounding does not cut it


def test_box_pairs_finds_every_overlap():
    rng = np.random.default_rng(0)
    lo = rng.random((200, 2))
    hi = lo + rng.random((200, 2)) * 0.1
    i, j = box_pairs(lo, hi)
    found = set(zip(i.tolist(), j.tolist(), strict=True))
    overlap = (np.maximum(lo[:, None], lo[None]) <= np.minimum(hi[:, None], hi[None])).all(axis=2)
    truth = {(a, b) for a, b in zip(*np.nonzero(np.triu(overlap, 1)), strict=True)}
    assert truth <= found


def _square_cells(lo, hi, area):
    import triangle

    box = np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]], dtype=float)
    t = triangle.triangulate(
        {"vertices": box, "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}, f"pqa{area}"
    )
    return t["vertices"], t["triangles"].astype(np.int64)


def _ring_cells(outer, inner, area):
    import triangle

    box = lambda lo, hi: [[lo, lo], [hi, lo], [hi, hi], [lo, hi]]  # noqa: E731
    pts = np.array(box(*outer) + box(*inner), dtype=float)
    seg = [[i, (i + 1) % 4] for i in range(4)] + [[4 + i, 4 + (i + 1) % 4] for i in range(4)]
    mid = 0.5 * (inner[0] + inner[1])
    t = triangle.triangulate(
        {"vertices": pts, "segments": seg, "holes": [[mid, mid]]}, f"pqa{area}"
    )
    return t["vertices"], t["triangles"].astype(np.int64)


def _joined(*parts):
    pts, tris, n = [], [], 0
    for p, t in parts:
        pts.append(p)
        tris.append(t + n)
        n += len(p)
    return np.vstack(pts), np.vstack(tris)


@pytest.mark.parametrize("flip", [False, True], ids=["ccw", "cw"])
def test_a_part_of_the_mesh_inside_another_is_refused(flip):
    from pvcurveinsert.core.meshcheck import check_conforming

    outer, inner = _square_cells(0.0, 1.0, 0.01), _square_cells(0.3, 0.7, 0.005)
    xy, tris = _joined(outer, inner)
    tris = tris[:, ::-1] if flip else tris
    with pytest.raises(InvalidMeshError, match="cells overlap: the boundary through point"):
        check_conforming(xy, tris)
    # Valid nestings: a hole, an island in a hole, parts side by side.
    island = _joined(_ring_cells((0.0, 1.0), (0.2, 0.8), 0.01), _square_cells(0.3, 0.7, 0.005))
    apart = _joined(_square_cells(0.0, 1.0, 0.02), _square_cells(2.0, 3.0, 0.02))
    for xy, tris in (_ring_cells((0.0, 1.0), (0.3, 0.7), 0.01), island, apart):
        tris = tris[:, ::-1] if flip else tris
        assert len(check_conforming(xy, tris)) > 0
    # A part inside the island again covers the island twice.
    xy, tris = _joined(island, _square_cells(0.4, 0.6, 0.002))
    with pytest.raises(InvalidMeshError, match="cells overlap"):
        check_conforming(xy, tris[:, ::-1] if flip else tris)
