"""Whole insertions on the paper's Example 1 and other curves: the contract holds."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import EXAMPLE1_CUBIC, circle, square_mesh

from pvcurveinsert.core import names
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveInsertError, InvalidCurveError, InvalidMeshError
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.quality import min_angles
from pvcurveinsert.core.validate import check_result


def _insert(points, tris, control, **opts):
    options = Options(**opts)
    pd = {"linear": 2.0 * points[:, 0] - 3.0 * points[:, 1], "pid": np.arange(len(points))}
    cd = {"cid": np.arange(len(tris)) * 1.5}
    before = (points.copy(), tris.copy(), {k: v.copy() for k, v in pd.items()})
    res = run(points, tris, [control], options, point_data=pd, cell_data=cd)
    # the input is never modified
    assert np.array_equal(points, before[0]) and np.array_equal(tris, before[1])
    assert all(np.array_equal(pd[k], before[2][k]) for k in pd)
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
    return res, curve


def _far_cells_unchanged(points, tris, res, curve, factor=4.0):
    """Input cells farther than `factor` length scales from the curve are kept as they were."""
    centroid = points[tris, :2].mean(axis=1)
    _, d = curve.closest(centroid)
    far = np.flatnonzero(d > factor * res.curve_point_data[names.LENGTH_SCALE].max())
    kept = res.cell_data[names.ORIGINAL_CELL_ID][res.cell_data[names.CELL_STATUS] == 0]
    assert np.isin(far, kept).all()
    return len(far)


@pytest.mark.parametrize("mesh", ["coarse_square", "medium_square"])
def test_example1(mesh, request):
    points, tris = request.getfixturevalue(mesh)
    res, curve = _insert(points, tris, EXAMPLE1_CUBIC)
    st = res.statistics
    input_min = float(min_angles(points[:, :2], tris).min())
    assert st["FinalMinAngle"] >= min(input_min, 25.65) - 1e-9
    assert st["InitialVertices"] == len(points)
    assert st["FinalVertices"] == len(res.points)
    assert st["FinalVertices"] == (
        st["InitialVertices"]
        - st["Removed"]
        + st["Inserted"]
        + st["RefinementPoints"]
        - st["ReusedVertices"]
    )
    # Each vertex of the curve has status 2, the end points lie on x = 0 and x = 1.
    status = res.point_data[names.POINT_STATUS]
    assert (status[res.curve_point_ids] == names.ON_CURVE).all()
    cp = res.curve_points
    assert cp[0, 0] == 0.0 and cp[-1, 0] == 1.0
    # The cubic passes through (0.5, 0.5), a vertex of Triangle's mesh: it is handled.
    assert np.isclose(curve.closest(np.array([[0.5, 0.5]]))[1][0], 0.0, atol=1e-12)
    if mesh == "medium_square":
        assert _far_cells_unchanged(points, tris, res, curve) > 0.8 * len(tris)
        assert st["UnchangedVertices"] > 0.95 * len(points)


def test_new_points_interpolate_linear_data_exactly(coarse_square):
    points, tris = coarse_square
    res, _ = _insert(points, tris, EXAMPLE1_CUBIC)
    new = res.point_data[names.ORIGINAL_POINT_ID] < 0
    xy = res.points[new]
    assert np.allclose(res.point_data["linear"][new], 2.0 * xy[:, 0] - 3.0 * xy[:, 1], atol=1e-12)
    # integer arrays take the nearest vertex's value, keeping their dtype
    assert res.point_data["pid"].dtype == np.arange(2).dtype


def test_closed_circle(medium_square):
    points, tris = medium_square
    res, curve = _insert(points, tris, circle())
    assert len(res.curve_lines) == 1
    line = res.curve_lines[0]
    assert line[0] == line[-1]  # closed polyline
    assert res.statistics["FinalMinAngle"] >= 25.65 - 1e-9
    _far_cells_unchanged(points, tris, res, curve)


def test_polyline_with_sharp_corners(medium_square):
    points, tris = medium_square
    zigzag = np.array([[0.15, 0.2], [0.5, 0.8], [0.55, 0.25], [0.85, 0.75], [0.9, 0.3]])
    res, curve = _insert(points, tris, zigzag, kind="polyline")
    # every control point is a vertex of the output
    ids = res.curve_point_ids
    for p in zigzag:
        assert np.min(np.linalg.norm(res.points[ids, :2] - p, axis=1)) < 1e-12
    ma = res.cell_data[names.MIN_ANGLE]
    corners = np.flatnonzero(
        np.isin(
            res.triangles,
            ids[[np.argmin(np.linalg.norm(res.points[ids, :2] - p, axis=1)) for p in zigzag[1:-1]]],
        ).any(axis=1)
    )
    rest = np.setdiff1d(np.arange(len(ma)), corners)
    assert ma[rest].min() >= 25.65 - 1e-9


def test_clockwise_input_stays_clockwise(coarse_square):
    points, tris = coarse_square
    cw = tris[:, ::-1].copy()
    res, _ = _insert(points, cw, EXAMPLE1_CUBIC)
    assert res.statistics["Inserted"] > 5


def test_curve_outside_is_refused(coarse_square):
    points, tris = coarse_square
    with pytest.raises(InvalidCurveError, match="outside"):
        run(points, tris, [np.array([[2.0, 2.0], [3.0, 3.0]])])


def test_bad_meshes_are_refused():
    points, tris = square_mesh("pq30a0.05")
    with pytest.raises(InvalidMeshError, match="not planar"):
        p = points.copy()
        p[3, 2] = 0.5
        run(p, tris, [EXAMPLE1_CUBIC])
    with pytest.raises(InvalidMeshError, match="inverted"):
        t = tris.copy()
        t[0] = t[0, ::-1]
        run(points, t, [EXAMPLE1_CUBIC])
    with pytest.raises(InvalidMeshError, match="non-finite"):
        p = points.copy()
        p[2, 0] = np.nan
        run(p, tris, [EXAMPLE1_CUBIC])


def test_errors_are_curve_insert_errors():
    assert issubclass(InvalidCurveError, CurveInsertError)
    assert issubclass(InvalidMeshError, ValueError)


def test_a_band_too_small_is_retried_wider(coarse_square, monkeypatch):
    """With no rings the band is just the crossed cells: curve points land on its
    rim, the stage raises BandTooSmallError and the run is retried on 3 rings."""
    from pvcurveinsert.core import pipeline

    points, tris = coarse_square
    monkeypatch.setattr(pipeline, "RING_SCHEDULE", (0,))
    with pytest.raises(CurveInsertError, match="band"):
        run(points, tris, [EXAMPLE1_CUBIC])
    monkeypatch.setattr(pipeline, "RING_SCHEDULE", (0, 3))
    res, _ = _insert(points, tris, EXAMPLE1_CUBIC)
    monkeypatch.setattr(pipeline, "RING_SCHEDULE", (3,))
    direct = run(points, tris, [EXAMPLE1_CUBIC])
    assert np.array_equal(res.triangles, direct.triangles)
    assert res.statistics["BandCells"] == direct.statistics["BandCells"]


@pytest.mark.parametrize("factor", [1.0, 1.3468], ids=["more-new-points", "more-removed"])
@pytest.mark.parametrize("flip", [False, True], ids=["ccw", "cw"])
def test_kept_points_and_cells_keep_their_ids(medium_square, factor, flip):
    """Outside the band the output arrays are the input's, index for index; only
    when fewer points come back than were removed do a few rows from the end
    move down into the free slots (and the cells using them are renumbered)."""
    points, tris = medium_square
    tris = tris[:, ::-1].copy() if flip else tris
    res, _ = _insert(points, tris, EXAMPLE1_CUBIC, length_scale_factor=factor)
    st = res.statistics
    opid = res.point_data[names.ORIGINAL_POINT_ID]
    ocid = res.cell_data[names.ORIGINAL_CELL_ID]
    n_out, m_out = len(res.points), len(res.triangles)
    moved_p = np.flatnonzero((opid >= 0) & (opid != np.arange(n_out)))
    moved_c = np.flatnonzero((ocid >= 0) & (ocid != np.arange(m_out)))
    if st["FinalVertices"] >= st["InitialVertices"]:
        assert len(moved_p) == 0 and len(moved_c) == 0
    else:  # the movers come from past the output's end
        assert len(moved_p) > 0 and (opid[moved_p] >= n_out).all()
        assert (ocid[moved_c] >= m_out).all()
    same = np.flatnonzero(res.cell_data[names.CELL_STATUS] == names.CELL_UNCHANGED)
    plain = same[~np.isin(res.triangles[same], moved_p).any(axis=1) & (ocid[same] == same)]
    assert len(plain) > 0.9 * len(tris)
    assert np.array_equal(res.triangles[plain], tris[plain])  # the very same rows
    # the MinAngle colouring is every output cell's own smallest angle, bit for bit
    got = res.cell_data[names.MIN_ANGLE]
    assert np.array_equal(got, min_angles(res.points[:, :2], res.triangles))


@pytest.mark.parametrize("control", [EXAMPLE1_CUBIC, circle()], ids=["cubic", "circle"])
@pytest.mark.parametrize("factor", [1.0, 2.5])
def test_removal_measures_only_candidates_within_reach(monkeypatch, control, factor):
    """The removal stage's grid prefilter drops only candidates that could not be
    removed: with every candidate measured exactly, the result is the same."""
    from pvcurveinsert.core import remove

    points, tris = square_mesh("pq30a0.002")
    opt = Options(length_scale_factor=factor)
    fast = run(points, tris, [control], opt)
    monkeypatch.setattr(remove, "points_near", lambda xy, c, r: np.ones(len(xy), dtype=bool))
    plain = run(points, tris, [control], opt)
    assert fast.statistics["Removed"] == plain.statistics["Removed"] > 0
    assert np.array_equal(fast.points, plain.points)
    assert np.array_equal(fast.triangles, plain.triangles)
