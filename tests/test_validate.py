"""The contract checker itself: every check of ``check_result`` catches its break.

Each test takes a good result (from the engine, or a small mesh made by hand
where the break must keep the area), breaks exactly one promise of the output
contract, and asserts the specific error.  The last tests check the engine's
removal rule against a brute-force computation of which input vertices lie
within ``removal_factor`` length scales of the curve.
"""

from __future__ import annotations

import copy
import warnings

import numpy as np
import pytest
from fuzzcases import Case as FuzzCase
from fuzzcases import run_case
from shapes import grid, holed_grid

from pvcurveinsert.core import names, pipeline
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveClippedWarning, QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.prepare import MIN_PIECE
from pvcurveinsert.core.result import InsertionResult
from pvcurveinsert.core.validate import (
    DROPPED_PIECE,
    MIN_CELL_ANGLE,
    InvalidResultError,
    check_result,
    check_triangulation,
    smallest_angles,
)

# ----------------------------------------------------------------------------- inputs


def data(points, tris):
    pd = {"f": 2.0 * points[:, 0] - points[:, 1], "i": np.arange(len(points), dtype=np.int32)}
    cd = {"c": np.arange(len(tris)) * 0.5, "u": np.arange(len(tris), dtype=np.uint8)}
    return pd, cd


class Case:
    """An engine result with everything ``check_result`` needs, and its check."""

    def __init__(self, points, tris, control, **opts):
        self.points, self.tris = points, tris
        self.options = Options(**opts)
        self.pd, self.cd = data(points, tris)
        self.res = run(points, tris, [control], self.options, point_data=self.pd, cell_data=self.cd)
        self.curve = Curve(control, kind=self.options.kind, closed=self.options.closed)

    def broken(self) -> InsertionResult:
        return copy.deepcopy(self.res)

    def check(self, res=None, curve=None) -> None:
        check_result(
            self.points,
            self.tris,
            self.res if res is None else res,
            in_point_data=self.pd,
            in_cell_data=self.cd,
            curve=self.curve if curve is None else curve,
        )


@pytest.fixture(scope="module")
def spline():
    return Case(*grid(16), np.array([[0.12, 0.3], [0.4, 0.62], [0.7, 0.35], [0.88, 0.71]]))


@pytest.fixture(scope="module")
def circle():
    a = np.linspace(0.0, 2 * np.pi, 9)
    ring = np.column_stack([0.5 + 0.3 * np.cos(a), 0.5 + 0.25 * np.sin(a)])
    return Case(*grid(16), ring, closed=True)


@pytest.fixture(scope="module")
def across_hole():
    """A straight polyline across the domain and its hole: clipped into two pieces."""
    with pytest.warns(CurveClippedWarning, match="2 pieces inside"):
        return Case(*holed_grid(), np.array([[-0.2, 0.53], [1.2, 0.53]]), kind="polyline")


@pytest.fixture(scope="module")
def corners():
    zigzag = np.array([[0.15, 0.2], [0.45, 0.75], [0.6, 0.25], [0.85, 0.8]])
    return Case(*grid(16), zigzag, kind="polyline")


def test_the_good_results_pass(spline, circle, across_hole, corners):
    for case in (spline, circle, across_hole, corners):
        case.check()
    assert len(across_hole.res.curve_lines) == 2  # the hole splits the line


def expect(case: Case, res, match: str, curve=None) -> None:
    with pytest.raises(InvalidResultError, match=match):
        case.check(res, curve)


# ----------------------------------------------------------------------------- helpers
def modified_cells(res) -> np.ndarray:
    return np.flatnonzero(res.cell_data[names.CELL_STATUS] != names.CELL_UNCHANGED)


def unchanged_cells(res) -> np.ndarray:
    return np.flatnonzero(res.cell_data[names.CELL_STATUS] == names.CELL_UNCHANGED)


def add_point(res, xy) -> int:
    """Append a new point (with a value in every point array); its id."""
    res.points = np.vstack([res.points, [[xy[0], xy[1], res.points[0, 2]]]])
    for key, arr in res.point_data.items():
        fill = (
            -1
            if key == names.ORIGINAL_POINT_ID
            else (names.REFINED if key == names.POINT_STATUS else 0)
        )
        res.point_data[key] = np.concatenate([arr, np.full((1,) + arr.shape[1:], fill, arr.dtype)])
    return len(res.points) - 1


def replace_cell(res, cell: int, new_cells) -> None:
    """Replace ``cell`` by ``new_cells`` (new, modified cells with copied data)."""
    new_cells = np.asarray(new_cells, dtype=np.int64)
    keep = np.flatnonzero(np.arange(len(res.triangles)) != cell)
    res.triangles = np.vstack([res.triangles[keep], new_cells])
    for key, arr in res.cell_data.items():
        extra = np.repeat(arr[cell : cell + 1], len(new_cells), axis=0)
        if key == names.ORIGINAL_CELL_ID:
            extra[:] = -1
        if key == names.CELL_STATUS:
            extra[:] = names.CELL_MODIFIED
        res.cell_data[key] = np.concatenate([arr[keep], extra])


def inner_curve_vertex(res, k: int = 0) -> tuple[int, int]:
    """(position in chain 0, output id) of a curve vertex in the middle of the chain."""
    line = res.curve_lines[0]
    pos = len(line) // 2 + k
    return pos, int(res.curve_point_ids[line[pos]])


def move_point(res, v: int, xy) -> None:
    res.points = res.points.copy()
    res.points[v, :2] = xy
    hit = np.flatnonzero(res.curve_point_ids == v)
    res.curve_points = res.curve_points.copy()
    res.curve_points[hit, :2] = xy


# ----------------------------------------------------------------------------- mesh
def test_a_flipped_triangle_is_refused(spline):
    res = spline.broken()
    c = modified_cells(res)[0]
    res.triangles[c] = res.triangles[c, ::-1]
    expect(spline, res, f"cell {c} .* is inverted or flat")


def test_a_doubled_cell_is_refused(spline):
    res = spline.broken()
    c = modified_cells(res)[0]
    replace_cell(res, c, [res.triangles[c], res.triangles[c]])
    expect(spline, res, "non-conforming output: edge .* used twice in the same direction")


def test_a_point_used_by_no_cell_is_refused(spline):
    res = spline.broken()
    v = add_point(res, (0.5, 0.5))
    expect(spline, res, f"point {v} is used by no cell")


def test_a_cell_naming_a_missing_point_is_refused(spline):
    res = spline.broken()
    res.triangles[modified_cells(res)[0], 0] = len(res.points)
    expect(spline, res, "refers to a point outside")


def test_a_sliver_cell_is_refused(spline):
    """A point 1e-12 inside a cell's edge splits it into two good cells and a 0-degree one."""
    res = spline.broken()
    c = int(modified_cells(res)[0])
    a, b, t = res.triangles[c]
    pa, pb, pt = res.points[[a, b, t], :2]
    m = 0.5 * (pa + pb) + 1e-12 * (pt - 0.5 * (pa + pb))
    v = add_point(res, m)
    replace_cell(res, c, [[a, b, v], [b, t, v], [t, a, v]])
    ang = smallest_angles(res.points[:, :2], res.triangles[-3:])
    assert ang[0] < MIN_CELL_ANGLE < ang[1:].min()  # valid orientation, one sliver
    expect(spline, res, r"is degenerate: smallest angle .* degrees, area")


def test_a_zero_area_cell_as_in_issue_17_is_refused():
    """The 5.8e-20-area, 0.000-degree cell of a curve along a hole's boundary."""
    pts, tris = grid(2)
    res = _identity_result(pts, tris)
    a, b, t = tris[0]
    pa, pb = pts[[a, b], :2]
    v = add_point(res, 0.5 * (pa + pb) + np.array([0.0, 1e-19]))
    replace_cell(res, 0, [[a, b, v], [b, t, v], [t, a, v]])
    with pytest.raises(InvalidResultError, match="is degenerate"):
        check_result(pts, tris, res)


def test_a_changed_area_is_refused(spline):
    """A boundary vertex moved outwards (the curve does not reach the boundary: a 1e-6 move)."""
    res = spline.broken()
    v = int(np.flatnonzero((res.points[:, 1] == 0.0) & (res.points[:, 0] == 0.5))[0])
    res.points[v, 1] = -1e-6
    res.point_data[names.POINT_STATUS][v] = names.MOVED
    expect(spline, res, "total area changed")


# The boundary breaks must keep the area: a small mesh made by hand, 3 x 3 unit
# squares with the middle one a hole, and a separate unit square island.
def _holed_mesh():
    g = np.arange(4.0)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel()])
    tris = []
    for j in range(3):
        for i in range(3):
            v = 4 * j + i
            if (i, j) == (1, 1):
                continue  # the hole
            if (i, j) == (0, 0):  # the corner cell is one triangle
                tris += [[v, v + 1, v + 4], [v + 1, v + 5, v + 4]]
            else:
                tris += [[v, v + 1, v + 5], [v, v + 5, v + 4]]
    island = np.array([[5.0, 0.0], [6.0, 0.0], [6.0, 1.0], [5.0, 1.0]])
    tris += [[16, 17, 18], [16, 18, 19]]
    pts = np.vstack([pts, island])
    return np.column_stack([pts, np.zeros(len(pts))]), np.array(tris, dtype=np.int64)


def _identity_result(pts, tris) -> InsertionResult:
    """The input as its own result, with a "curve" along the mesh edge of points 1 and 2."""
    n, m = len(pts), len(tris)
    status = np.zeros(n, dtype=np.uint8)
    status[[1, 2]] = names.ON_CURVE
    res = InsertionResult(
        points=pts.astype(np.float64).copy(),
        triangles=tris.copy(),
        point_data={
            names.ORIGINAL_POINT_ID: np.arange(n, dtype=np.int64),
            names.POINT_STATUS: status,
        },
        cell_data={
            names.ORIGINAL_CELL_ID: np.arange(m, dtype=np.int64),
            names.CELL_STATUS: np.zeros(m, dtype=np.uint8),
        },
        curve_points=pts[[1, 2]].astype(np.float64),
        curve_lines=[np.array([0, 1])],
        curve_edges=np.array([[1, 2]]),
        curve_point_ids=np.array([1, 2]),
    )
    return res


def _without_points(res, drop) -> None:
    """Remove the points ``drop`` (used by no cell any more) and renumber."""
    keep = np.setdiff1d(np.arange(len(res.points)), drop)
    new = np.full(len(res.points), -1)
    new[keep] = np.arange(len(keep))
    res.points = res.points[keep]
    res.triangles = new[res.triangles]
    res.curve_point_ids, res.curve_edges = new[res.curve_point_ids], new[res.curve_edges]
    for key in list(res.point_data):
        res.point_data[key] = res.point_data[key][keep]


def _as_modified(res, cells) -> None:
    res.cell_data[names.CELL_STATUS][cells] = names.CELL_MODIFIED
    res.cell_data[names.ORIGINAL_CELL_ID][cells] = -1


def test_the_hand_made_mesh_passes_unchanged():
    pts, tris = _holed_mesh()
    check_result(pts, tris, _identity_result(pts, tris))


def test_a_boundary_point_off_the_boundary_is_refused():
    """Two boundary vertices moved out and in by the same amount: same area, new boundary."""
    pts, tris = _holed_mesh()
    res = _identity_result(pts, tris)
    res.points[1, 1], res.points[2, 1] = -1e-3, 1e-3
    res.point_data[names.POINT_STATUS][[1, 2]] = names.MOVED
    _as_modified(res, np.flatnonzero(np.isin(tris, [1, 2]).any(axis=1)))
    with pytest.raises(InvalidResultError, match=r"output boundary point 1 .* from the input"):
        check_result(pts, tris, res)


def test_a_boundary_edge_cutting_a_corner_is_refused():
    """The corner cell dropped and half the hole filled: same area, all points on the boundary."""
    pts, tris = _holed_mesh()
    res = _identity_result(pts, tris)
    corner = int(np.flatnonzero((tris == 0).any(axis=1))[0])
    replace_cell(res, corner, [[5, 6, 10]])  # (1,1), (2,1), (2,2): in the hole
    _without_points(res, [0])
    with pytest.raises(InvalidResultError, match="output boundary edge .* cuts across"):
        check_result(pts, tris, res)


def test_a_dropped_boundary_is_refused():
    """The hole filled and the island dropped: same area, but the hole's boundary is gone."""
    pts, tris = _holed_mesh()
    res = _identity_result(pts, tris)
    island = int(np.flatnonzero((tris == 16).any(axis=1))[0])
    replace_cell(res, island, [[5, 6, 10], [5, 10, 9]])
    other = int(np.flatnonzero((res.triangles == 16).any(axis=1))[0])
    res.triangles = np.delete(res.triangles, other, axis=0)
    for key in res.cell_data:
        res.cell_data[key] = np.delete(res.cell_data[key], other)
    _without_points(res, [16, 17, 18, 19])
    with pytest.raises(InvalidResultError, match="input boundary point 5 .* not on the output"):
        check_result(pts, tris, res)


# ----------------------------------------------------------------------------- locality
def test_an_unchanged_point_shifted_by_one_ulp_is_refused(spline):
    res = spline.broken()
    c = unchanged_cells(res)[0]
    v = res.triangles[c, 0]
    res.points[v, 0] = np.nextafter(res.points[v, 0], np.inf)
    expect(spline, res, "unchanged cell .* a point that is not bit-identical")


def test_a_kept_point_moved_without_saying_so_is_refused(spline):
    """A kept input point of the modified region, not marked moved, shifted by one ulp."""
    res = spline.broken()
    in_unchanged = np.zeros(len(res.points), dtype=bool)
    in_unchanged[res.triangles[unchanged_cells(res)]] = True
    pstat = res.point_data[names.POINT_STATUS]
    kept = (res.point_data[names.ORIGINAL_POINT_ID] >= 0) & (pstat == names.UNCHANGED)
    v = int(np.flatnonzero(kept & ~in_unchanged)[0])
    res.points[v, 1] = np.nextafter(res.points[v, 1], np.inf)
    expect(spline, res, "an input point not marked moved changed its coordinates")


def test_an_unchanged_cell_with_other_connectivity_is_refused(spline):
    res = spline.broken()
    c = unchanged_cells(res)[0]
    res.triangles[c] = np.roll(res.triangles[c], 1)  # the same triangle, other first vertex
    expect(spline, res, f"unchanged cell {c} has different connectivity")


def test_an_unchanged_cell_without_its_input_id_is_refused(spline):
    res = spline.broken()
    res.cell_data[names.ORIGINAL_CELL_ID][unchanged_cells(res)[0]] = -1
    expect(spline, res, "an unchanged cell has no original cell id")


def test_an_unchanged_cell_with_a_moved_vertex_is_refused(spline):
    res = spline.broken()
    v = res.triangles[unchanged_cells(res)[0], 0]
    res.point_data[names.POINT_STATUS][v] = names.MOVED
    expect(spline, res, "a cell marked unchanged has a moved vertex")


def test_a_changed_value_in_an_unchanged_cell_is_refused(spline):
    res = spline.broken()
    res.cell_data["c"][unchanged_cells(res)[0]] += 1.0
    expect(spline, res, "cell array 'c' changed on unchanged cells")


def test_a_changed_value_on_an_unchanged_point_is_refused(spline):
    res = spline.broken()
    res.point_data["i"][res.triangles[unchanged_cells(res)[0], 0]] += 1
    expect(spline, res, "point array 'i' changed on unchanged points")


def test_a_missing_or_retyped_array_is_refused(spline):
    res = spline.broken()
    del res.point_data["f"]
    expect(spline, res, "point array 'f' is missing")
    res = spline.broken()
    res.cell_data["u"] = res.cell_data["u"].astype(np.int64)
    expect(spline, res, "cell array 'u' is int64 .* expected uint8")


def test_two_points_from_one_input_point_are_refused(spline):
    res = spline.broken()
    opid = res.point_data[names.ORIGINAL_POINT_ID]
    new = np.flatnonzero(opid < 0)[0]
    opid[new] = opid[np.flatnonzero(opid >= 0)[0]]
    expect(spline, res, "two output points have the same OriginalPointId")


def test_two_cells_from_one_input_cell_are_refused(spline):
    res = spline.broken()
    ocid = res.cell_data[names.ORIGINAL_CELL_ID]
    new = np.flatnonzero(ocid < 0)[0]
    ocid[new] = ocid[np.flatnonzero(ocid >= 0)[0]]
    expect(spline, res, "two output cells have the same OriginalCellId")


@pytest.mark.parametrize("key", [names.ORIGINAL_POINT_ID, names.ORIGINAL_CELL_ID])
def test_an_id_past_the_inputs_is_refused(spline, key):
    res = spline.broken()
    data = res.point_data if key == names.ORIGINAL_POINT_ID else res.cell_data
    count = len(spline.points) if key == names.ORIGINAL_POINT_ID else len(spline.tris)
    ids = data[key]
    ids[np.flatnonzero(ids < 0)[0]] = count
    expect(spline, res, f"{key} {count} is not an input")


def test_triangles_of_the_wrong_shape_are_refused(spline):
    res = spline.broken()
    res.triangles = res.triangles.reshape(-1)[: 4 * (len(res.triangles) * 3 // 4)].reshape(-1, 4)
    with pytest.raises(InvalidResultError, match=r"an array of shape \(\d+, 4\), not \(m, 3\)"):
        check_triangulation(res.points[:, :2], res.triangles)


def test_a_point_that_is_not_finite_is_refused(spline):
    res = spline.broken()
    res.points[np.flatnonzero(res.point_data[names.ORIGINAL_POINT_ID] < 0)[0], 1] = np.nan
    expect(spline, res, r"point \d+ is not finite")


def test_an_id_array_of_the_wrong_size_is_refused(spline):
    res = spline.broken()
    res.cell_data[names.CELL_STATUS] = res.cell_data[names.CELL_STATUS][:-1]
    expect(spline, res, "cell array 'CellStatus' is missing or not one value per cell")


# ----------------------------------------------------------------------------- chains
def test_no_curve_is_refused(spline):
    res = spline.broken()
    res.curve_lines = []
    expect(spline, res, "the result has no curve")


def test_a_one_vertex_chain_is_refused(spline):
    res = spline.broken()
    res.curve_lines = [res.curve_lines[0][:1]]
    expect(spline, res, "curve 0 has fewer than two vertices")


def test_a_duplicated_chain_vertex_is_refused(spline):
    res = spline.broken()
    line = res.curve_lines[0]
    pos, v = inner_curve_vertex(res)
    res.curve_lines = [np.insert(line, pos, line[pos])]
    expect(spline, res, f"curve 0: its chain visits vertex {v} more than once")


def test_a_chain_that_comes_back_is_refused(spline):
    """A chain that returns along its last edge (A B C B): simple edges, a repeated vertex."""
    res = spline.broken()
    line = res.curve_lines[0]
    res.curve_lines = [np.concatenate([line, line[-2:-1]])]
    expect(spline, res, "visits vertex .* more than once")


def test_two_chains_along_one_edge_are_refused(spline):
    """Two parts of a curve merged: the second chain runs along the first one's edges."""
    res = spline.broken()
    line = res.curve_lines[0]
    res.curve_lines = [line, line[len(line) // 2 : len(line) // 2 + 2].copy()]
    expect(spline, res, r"curves 0 and 1 share the edge \[\d+, \d+\]: two parts .* merged")


def test_a_deleted_chain_edge_is_refused(spline):
    res = spline.broken()
    res.curve_edges = np.delete(res.curve_edges, len(res.curve_edges) // 2, axis=0)
    expect(spline, res, "an edge of its chain is not among the curve edges")


def test_a_skipped_chain_vertex_is_refused(spline):
    res = spline.broken()
    line = res.curve_lines[0]
    pos, _ = inner_curve_vertex(res)
    res.curve_lines = [np.delete(line, pos)]
    expect(spline, res, "consecutive vertices .* are not joined by an edge")


def test_a_curve_edge_outside_every_chain_is_refused(spline):
    res = spline.broken()
    c = unchanged_cells(res)[0]
    res.curve_edges = np.vstack([res.curve_edges, res.triangles[c, :2]])
    expect(spline, res, "a curve edge belongs to no curve chain")


def test_a_curve_edge_that_is_no_mesh_edge_is_refused(spline):
    res = spline.broken()
    ids = res.curve_point_ids[res.curve_lines[0]]
    res.curve_edges = np.vstack([res.curve_edges, [[ids[0], ids[-1]]]])
    expect(spline, res, "a curve edge is not an edge of the output mesh")


def test_a_curve_edge_naming_a_missing_point_is_refused(spline):
    res = spline.broken()
    res.curve_edges = np.vstack([res.curve_edges, [[0, len(res.points)]]])
    expect(spline, res, "a curve edge names a point that does not exist")


def test_curve_point_ids_naming_missing_points_are_refused(spline):
    res = spline.broken()
    res.curve_point_ids = res.curve_point_ids.copy()
    res.curve_point_ids[0] = len(res.points)
    expect(spline, res, "curve_point_ids do not name one output point per curve point")


def test_curve_points_elsewhere_than_their_output_points_are_refused(spline):
    res = spline.broken()
    res.curve_points = res.curve_points.copy()
    res.curve_points[1, 0] += 1e-9
    expect(spline, res, "a curve point is not where its output point is")


def test_a_curve_vertex_with_the_wrong_status_is_refused(spline):
    res = spline.broken()
    _, v = inner_curve_vertex(res)
    res.point_data[names.POINT_STATUS][v] = names.REFINED
    expect(spline, res, "a curve vertex does not have PointStatus 2")


# ----------------------------------------------------------------------------- geometry
@pytest.mark.parametrize("fixture", ["spline", "circle", "corners"])
def test_a_curve_vertex_off_the_curve_by_1e_6_length_scales_is_refused(fixture, request):
    case = request.getfixturevalue(fixture)
    res = case.broken()
    pos, v = inner_curve_vertex(res)
    ls = float(res.curve_point_data[names.LENGTH_SCALE][res.curve_lines[0][pos]])
    s, _ = case.curve.closest(res.points[[v], :2])
    t = case.curve.tangent(s)[0]
    move_point(res, v, res.points[v, :2] + 1e-6 * ls * np.array([-t[1], t[0]]))
    expect(case, res, f"curve 0: vertex {v} .*inner vertex.* from the curve .*rounding")


def test_a_curve_vertex_off_far_from_the_origin_is_refused():
    """The limit scales with the coordinates: 1e-6 LS at 1e6 from the origin is still caught."""
    pts, tris = grid(16)
    pts = pts + np.array([1e6, 1e6, 0.0])
    control = np.array([[0.12, 0.3], [0.4, 0.62], [0.88, 0.71]]) + 1e6
    case = Case(pts, tris, control)
    case.check()
    res = case.broken()
    _, v = inner_curve_vertex(res)
    move_point(res, v, res.points[v, :2] + [0.0, 1e-6 * 0.0625])
    expect(case, res, "from the curve")


def test_a_reversed_chain_is_refused(spline):
    res = spline.broken()
    res.curve_lines = [res.curve_lines[0][::-1]]
    expect(spline, res, "curve 0: its chain does not follow the curve in order")


def test_a_reversed_closed_chain_is_refused(circle):
    res = circle.broken()
    res.curve_lines = [res.curve_lines[0][::-1]]
    expect(circle, res, "curve 0: its chain does not follow the curve in order, once round")


def test_a_chain_stopping_short_of_the_curve_end_is_refused(spline):
    """The last chain edge deleted: the chain ends inside the domain, not at the curve's end."""
    res = spline.broken()
    line = res.curve_lines[0]
    ids = res.curve_point_ids[line]
    last = np.sort(ids[-2:])
    ce = np.sort(res.curve_edges, axis=1)
    res.curve_edges = res.curve_edges[~(ce == last).all(axis=1)]
    res.curve_lines = [line[:-1]]
    expect(spline, res, "its chain ends at .* neither an end of the curve nor on the domain")


def test_an_open_closed_curve_is_refused(circle):
    """A closed curve's chain with its closing edge deleted ends inside the domain."""
    res = circle.broken()
    line = res.curve_lines[0]
    ids = res.curve_point_ids[line]
    closing = np.sort(ids[-2:])
    ce = np.sort(res.curve_edges, axis=1)
    res.curve_edges = res.curve_edges[~(ce == closing).all(axis=1)]
    res.curve_lines = [line[:-1]]
    expect(circle, res, "neither an end of the curve nor on the domain boundary")


def test_a_missing_piece_of_a_clipped_curve_is_refused(across_hole):
    """The piece right of the hole removed: its ends were on the boundary, its inside is bare."""
    res = across_hole.broken()
    right = max(range(2), key=lambda k: res.curve_points[res.curve_lines[k][0], 0])
    gone = res.curve_point_ids[res.curve_lines[right]]
    res.curve_lines = [res.curve_lines[1 - right]]
    ce = res.curve_edges
    res.curve_edges = ce[~np.isin(ce, gone).any(axis=1)]
    expect(across_hole, res, r"its part from arc length .* runs inside the domain .* not in any")


class _ExtraCorner:
    """The curve, claiming one more corner (a polyline's corners must be chain vertices)."""

    def __init__(self, curve: Curve, s: float) -> None:
        self._c, self._s = curve, s

    def __getattr__(self, name):
        return getattr(self._c, name)

    @property
    def corner_s(self) -> np.ndarray:
        return np.sort(np.append(self._c.corner_s, self._s))


def test_a_polyline_corner_that_is_no_chain_vertex_is_refused(corners):
    corners.check(curve=_ExtraCorner(corners.curve, 0.0))  # the helper itself is harmless
    res = corners.res
    line = res.curve_lines[0]
    s, _ = corners.curve.closest(res.curve_points[line[1:3], :2])
    liar = _ExtraCorner(corners.curve, float(s.mean()))
    with pytest.raises(
        InvalidResultError,
        match=r"its corner at .* is not a vertex of chain 0: the edge \(\d+, \d+\) cuts across it$",
    ):
        corners.check(curve=liar)


def test_the_check_of_another_curve_is_refused(spline):
    """The result checked against a curve moved by 1e-9: every vertex is off it."""
    moved = Curve(spline.curve.control_points + [0.0, 1e-9])
    with pytest.raises(InvalidResultError, match="from the curve"):
        spline.check(curve=moved)


# ----------------------------------------------------------------------------- removal
def _segment_closest(q, a, b):
    """Distance and parameter of the closest point of segments a-b to each point q (brute)."""
    ab = b - a
    t = np.clip(
        np.einsum("qkd,kd->qk", q[:, None, :] - a, ab) / np.einsum("kd,kd->k", ab, ab), 0, 1
    )
    d = np.linalg.norm(a + t[..., None] * ab - q[:, None, :], axis=2)
    k = np.argmin(d, axis=1)
    return k, t[np.arange(len(q)), k]


def brute_force_distance(curve: Curve, q: np.ndarray, return_s: bool = False):
    """Distance from each point to the curve and the closest point, without Curve.closest.

    Every point against every chord of a sampling 1/4000 of the curve apart,
    then the closest parameter refined by golden-section search on the exact
    curve within the two neighbouring samples.
    """
    n = 4000
    s = np.linspace(0.0, curve.length, n + 1)
    p = curve.xy(s)
    k, t = _segment_closest(q, p[:-1], p[1:])
    lo, hi = s[np.maximum(k - 1, 0)], s[np.minimum(k + 2, n)]
    g = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(90):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        d1 = np.linalg.norm(curve.xy(m1) - q, axis=1)
        d2 = np.linalg.norm(curve.xy(m2) - q, axis=1)
        left = d1 < d2
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    best = 0.5 * (lo + hi)
    if return_s:
        return np.linalg.norm(curve.xy(best) - q, axis=1), curve.xy(best), best
    return np.linalg.norm(curve.xy(best) - q, axis=1), curve.xy(best)


def _interpolate(points, tris, values, q):
    """Linear interpolation of vertex values at points q (brute-force point location)."""
    a, b, c = (points[tris[:, k], :2] for k in range(3))
    out = np.full(len(q), np.nan)
    for i, p in enumerate(q):
        det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
        l1 = ((p[0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (p[1] - a[:, 1]) * (c[:, 0] - a[:, 0])) / det
        l2 = ((b[:, 0] - a[:, 0]) * (p[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (p[0] - a[:, 0])) / det
        inside = np.flatnonzero((l1 >= -1e-12) & (l2 >= -1e-12) & (l1 + l2 <= 1 + 1e-12))
        t = inside[0]
        out[i] = (1 - l1[t] - l2[t]) * values[tris[t, 0]] + l1[t] * values[tris[t, 1]]
        out[i] += l2[t] * values[tris[t, 2]]
    return out


def eq1(points, tris) -> np.ndarray:
    """Eq. (1) of the paper at every vertex: sqrt(4 sum(A_i / 3) / sum(theta_i))."""
    p = points[tris, :2]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    share = np.zeros(len(points))
    theta = np.zeros(len(points))
    for k in range(3):
        u, w = p[:, (k + 1) % 3] - p[:, k], p[:, (k + 2) % 3] - p[:, k]
        ang = np.arccos(
            np.sum(u * w, axis=1) / np.linalg.norm(u, axis=1) / np.linalg.norm(w, axis=1)
        )
        np.add.at(theta, tris[:, k], ang)
        np.add.at(share, tris[:, k], area / 3.0)
    return np.sqrt(4.0 * share / theta)


def _corners_of_the_boundary(points, tris) -> np.ndarray:
    """Boundary vertices where the boundary turns (never removed)."""
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    b = u[cnt == 1]
    out = np.zeros(len(points), dtype=bool)
    for v in np.unique(b):
        nb = b[(b == v).any(axis=1)].ravel()
        nb = nb[nb != v]
        d1, d2 = points[nb[0], :2] - points[v, :2], points[nb[1], :2] - points[v, :2]
        out[v] = d1[0] * d2[1] - d1[1] * d2[0] != 0.0
    return out


def _on_the_boundary(points, tris) -> np.ndarray:
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    out = np.zeros(len(points), dtype=bool)
    out[u[cnt == 1].ravel()] = True
    return out


@pytest.mark.parametrize(
    ("control", "kind", "factor", "scale"),
    [
        ([[0.1, 0.23], [0.45, 0.61], [0.9, 0.37]], "spline", 0.5, 1.0),
        ([[0.1, 0.23], [0.45, 0.61], [0.9, 0.37]], "spline", 1.0, 1.0),
        ([[0.2, 0.1], [0.5, 0.8], [0.83, 0.16]], "polyline", 0.5, 1.0),
        ([[0.0, 0.31], [0.52, 0.47], [1.0, 0.0]], "polyline", 0.7, 1.0),  # ends on the boundary
        ([[0.1, 0.23], [0.45, 0.61], [0.9, 0.37]], "spline", 0.5, 2.0),
        ([[0.1, 0.01], [0.5, 0.012], [0.9, 0.3]], "polyline", 0.5, 1.0),  # beside the boundary
        ([[0.0, 0.02], [0.7, 0.005], [0.95, 0.0]], "polyline", 1.0, 1.0),  # ends on it, shallow
    ],
)
def test_the_engine_removes_exactly_the_vertices_near_the_curve(
    control, kind, factor, scale, monkeypatch
):
    """Removal rule, computed independently: every input vertex closer to the curve than
    ``removal_factor * LS`` (LS interpolated linearly at the closest curve point from the
    input's vertex length scales, eq. (1) times ``length_scale_factor``) is removed, except
    a corner of the boundary, and a boundary vertex farther than twice that limit from both
    ends of the curve (the curve runs beside the boundary there without reaching it: the
    boundary vertices stay, issue 17); every other vertex stays.  Where the curve comes
    close to the boundary the spacing, and with it the limit, is the close-approach cap
    (taken from the engine: the rule under test is the removal, not the cap)."""
    caps = []
    real_caps = pipeline.close_caps
    monkeypatch.setattr(
        pipeline, "close_caps", lambda state: caps.append(real_caps(state)) or caps[-1]
    )
    pts, tris = grid(24)
    control = np.array(control)
    opts = Options(kind=kind, removal_factor=factor, length_scale_factor=scale)
    with warnings.catch_warnings():  # the curves beside the boundary leave thin cells
        warnings.simplefilter("ignore", QualityWarning)
        res = run(pts, tris, [control], opts)
    curve = Curve(control, kind=kind)
    d, foot, s_foot = brute_force_distance(curve, pts[:, :2], return_s=True)
    vertex_ls = res.input_point_data[names.LENGTH_SCALE]
    np.testing.assert_allclose(vertex_ls, scale * eq1(pts, tris), rtol=1e-9)
    h = _interpolate(pts, tris, vertex_ls, foot)
    cap = caps[-1][0]
    if cap is not None:
        h = np.minimum(h, cap(s_foot))
    limit = factor * h
    removed = res.input_point_data[names.REMOVED].astype(bool)
    clear = np.abs(d - limit) > 1e-9 * limit  # not on the fence, where rounding decides
    ends = curve.xy(np.array([0.0, curve.length]))
    to_end = np.min(np.linalg.norm(pts[:, None, :2] - ends[None], axis=2), axis=1)
    beside = _on_the_boundary(pts, tris) & ~(to_end < 2.0 * limit)
    expect_removed = (d < limit) & ~_corners_of_the_boundary(pts, tris) & ~beside
    assert expect_removed.sum() >= 3  # the test is about something
    hugs = float(control[1, 1]) < 0.05  # the two cases beside the bottom side
    if cap is None:  # (with the cap beside the wall the limit may no longer reach it)
        assert (beside & (d < limit)).any() == hugs
    wrong = np.flatnonzero(clear & (removed != expect_removed))
    assert not len(wrong), [(int(v), d[v] / limit[v], bool(removed[v])) for v in wrong[:5]]
    assert res.statistics["Removed"] == int(removed.sum())


def test_a_vertex_between_04_and_05_length_scales_is_removed():
    """The default removal distance is 0.5 LS: the rule above would catch 0.4 LS only if
    some vertex lies between the two, which this case guarantees."""
    pts, tris = grid(24)
    control = np.array([[0.1, 0.23], [0.45, 0.61], [0.9, 0.37]])
    res = run(pts, tris, [control])
    d, foot = brute_force_distance(Curve(control), pts[:, :2])
    ls = _interpolate(pts, tris, res.input_point_data[names.LENGTH_SCALE], foot)
    between = (d > 0.41 * ls) & (d < 0.49 * ls) & ~_corners_of_the_boundary(pts, tris)
    assert between.any()
    assert res.input_point_data[names.REMOVED][between].all()


# ----------------------------------------------------------------------------- dropped slivers
def _corner_cut(c: float) -> np.ndarray:
    """A polyline out through the bottom side, across the corner (0, 0) of the square
    along x + y = c (a piece c sqrt(2) long inside), and in again through the left side."""
    return np.array([[0.5, 0.3], [c + 0.2, -0.2], [-0.2, c + 0.2], [0.3, 0.6]])


@pytest.mark.parametrize(("c", "inserted"), [(0.006, False), (0.012, True)])
def test_the_checker_allows_a_missing_sliver_exactly_where_the_engine_drops_it(c, inserted):
    """One rule, ``MIN_PIECE`` times the length scale at the sliver's ends: the engine
    drops the corner cut of 0.0085 (0.17 LS) and the checker accepts the result; it
    inserts the one of 0.017 (0.34 LS), and the result without that chain is refused."""
    assert DROPPED_PIECE == MIN_PIECE
    with pytest.warns(CurveClippedWarning, match="too short to insert" if not inserted else "3"):
        case = Case(*grid(16), _corner_cut(c), kind="polyline")
    case.check()
    assert len(case.res.curve_lines) == (3 if inserted else 2)
    if inserted:
        res = case.broken()
        k = min(range(3), key=lambda i: np.abs(res.curve_points[res.curve_lines[i]]).sum())
        gone = res.curve_point_ids[res.curve_lines[k]]
        res.curve_lines = [line for i, line in enumerate(res.curve_lines) if i != k]
        res.curve_edges = res.curve_edges[~np.isin(res.curve_edges, gone).all(axis=1)]
        expect(case, res, r"runs inside the domain .* not in any chain")


FUZZ_690 = dict(
    mesh="l_shape", h=0.07, mesh_seed=752184383, transform="unit", curve="sharp",
    u=[0.675966, 0.521479, 0.653605, 0.092769, 0.788896, 0.968577, 0.625656, 0.475999,
       0.812127, 0.594319, 0.773856, 0.114538, 0.057773, 0.875594, 0.409964, 0.641391,
       0.937056, 0.237472, 0.63139, 0.523076, 0.225796, 0.626645, 0.876317, 0.699511],
)  # fmt: skip


def test_fuzz_case_690_a_sliver_the_engine_drops_is_allowed():
    """Seed 2026, case 690: the engine drops a 0.0119 sliver (under 0.25 of the length
    scale at its ends); the checker once allowed only 0.25 of the largest length scale
    along the chains (0.01166) and refused the result."""
    assert run_case(FuzzCase(**FUZZ_690)).verdict == "valid"


# ----------------------------------------------------------------------------- kept interfaces
# An input interface edge far from the spline: the diagonal of the grid square with
# lower left corner (3, 13), between vertices (3, 13) and (4, 14) of grid(16).
_A, _B = 13 * 17 + 3, 14 * 17 + 4


@pytest.fixture(scope="module")
def kept():
    points, tris = grid(16)
    control = np.array([[0.12, 0.3], [0.4, 0.62], [0.7, 0.35], [0.88, 0.71]])
    case = Case(points, tris, control)
    case.interfaces = np.array([[_A, _B, 0]])
    case.res = run(
        points, tris, [control], case.options, point_data=case.pd, cell_data=case.cd,
        interfaces=case.interfaces,
    )  # fmt: skip
    return case


def _check_kept(case, res) -> None:
    check_result(
        case.points, case.tris, res, in_point_data=case.pd, in_cell_data=case.cd,
        curve=case.curve, in_interfaces=case.interfaces,
    )  # fmt: skip


def _touching(res, v: int) -> np.ndarray:
    """Mark the cells around output point v modified (so only the interface check sees v)."""
    cells = np.flatnonzero((res.triangles == v).any(axis=1))
    res.cell_data[names.CELL_STATUS][cells] = names.CELL_MODIFIED
    return cells


def test_the_kept_interface_passes(kept):
    _check_kept(kept, kept.res)
    assert [_A, _B, 0] in kept.res.field_data[names.CURVE_EDGES].tolist()


def test_an_interface_whose_end_is_gone_is_refused(kept):
    res = copy.deepcopy(kept.res)
    v = int(np.flatnonzero(res.point_data[names.ORIGINAL_POINT_ID] == _A)[0])
    _touching(res, v)
    res.point_data[names.ORIGINAL_POINT_ID][v] = -1
    with pytest.raises(InvalidResultError, match=r"interface 0: the end of its input edge .* gone"):
        _check_kept(kept, res)


def test_an_interface_whose_end_moved_is_refused(kept):
    res = copy.deepcopy(kept.res)
    v = int(np.flatnonzero(res.point_data[names.ORIGINAL_POINT_ID] == _A)[0])
    _touching(res, v)
    res.points[v, 0] += 1e-7
    res.point_data[names.POINT_STATUS][v] = names.MOVED
    with pytest.raises(InvalidResultError, match="interface 0: a point of its input edge .* moved"):
        _check_kept(kept, res)


def test_an_interface_edge_flipped_away_is_refused(kept):
    """The two cells on the kept edge re-cut along the other diagonal of their square."""
    res = copy.deepcopy(kept.res)
    opid = res.point_data[names.ORIGINAL_POINT_ID]
    a, b = (int(np.flatnonzero(opid == v)[0]) for v in (_A, _B))
    t = res.triangles
    pair = np.flatnonzero(np.isin(t, [a, b]).sum(axis=1) == 2)
    assert len(pair) == 2
    d, c = (int(np.flatnonzero(opid == v)[0]) for v in (13 * 17 + 4, 14 * 17 + 3))
    t[pair[0]], t[pair[1]] = [a, d, c], [d, b, c]  # a = (3, 13), d = (4, 13), c = (3, 14)
    res.cell_data[names.CELL_STATUS][pair] = names.CELL_MODIFIED
    with pytest.raises(InvalidResultError, match=r"interface 0: its input edge .* neither an out"):
        _check_kept(kept, res)
