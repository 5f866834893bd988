"""Close approaches are resolved, never merged (issue 13 item 3, issue 17 corners).

Where two curves, two parts of one curve, or a curve and the boundary come
closer than the length scale, the spacing shrinks there
(:mod:`pvcurveinsert.core.closeapproach`); every chain stays simple and covers
its curve (``check_result`` with the curves), and what cannot be resolved is
a clear error naming the place.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from fuzzcases import lost_edges
from shapes import grid, holed_grid

from pvcurveinsert.core.closeapproach import (
    FLOOR,
    SpacingCap,
    band_walls,
    close_approach_caps,
)
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.equidistribute import CurveLengthScale, capped_table, place_curve_points
from pvcurveinsert.core.errors import CurveClippedWarning, InvalidCurveError, QualityWarning
from pvcurveinsert.core.feature_size import local_feature_size
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.remove import removal_limits
from pvcurveinsert.core.trimesh import CURVE, TriMesh
from pvcurveinsert.core.validate import check_result, smallest_angles

N = 16
LS = 0.7425 / N  # eq. (1) at the inner vertices of grid(16)


def insert(controls, kind="spline", closed=None, points=None, tris=None, interfaces=None):
    """Insert the curves (one call) and run the contract check with them."""
    if points is None:
        points, tris = grid(N)
    opts = Options(kind=kind, closed=closed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        warnings.simplefilter("ignore", CurveClippedWarning)
        res = run(points, tris, list(controls), opts, interfaces=interfaces)
    curves = [Curve(c, kind=kind, closed=opts.closed) for c in controls]
    check_result(points, tris, res, curve=curves, in_interfaces=interfaces)
    return res


def min_angle(res) -> float:
    return float(smallest_angles(res.points[:, :2], res.triangles).min())


def steps(res, k=0) -> np.ndarray:
    """Lengths of the edges of chain k."""
    ids = np.asarray(res.curve_lines[k])
    p = res.curve_points[ids, :2]
    return np.hypot(*np.diff(p, axis=0).T)


# ----------------------------------------------------------------- sharp corners
@pytest.mark.parametrize("degrees", [1.0, 2.0, 5.0])
def test_a_sharp_corner_keeps_both_legs_apart(degrees):
    t = math.radians(degrees)
    corner = np.array([[0.8, 0.5], [0.2, 0.5], [0.8, 0.5 + 0.6 * math.tan(t)]])
    res = insert([corner], kind="polyline")
    # Where the legs are a gap g < LS apart the spacing is about g (not below
    # the floor), not LS: at distance r from the corner g = r sin(t).
    p = res.curve_points[np.asarray(res.curve_lines[0]), :2]
    mid = 0.5 * (p[1:] + p[:-1])
    gap = np.hypot(*(mid - [0.2, 0.5]).T) * math.sin(t)
    close = gap < 0.5 * LS
    assert close.sum() > 10
    assert np.all(steps(res)[close] < 1.5 * np.maximum(gap[close], FLOOR * LS))


def test_a_blunt_corner_keeps_the_papers_spacing():
    corner = np.array([[0.8, 0.5], [0.2, 0.5], [0.8, 0.5 + 0.6 * math.tan(math.radians(40))]])
    res = insert([corner], kind="polyline")
    assert steps(res).min() > 0.5 * LS  # nothing shrank


# ---------------------------------------------------------------- U-bends, parallels
def test_a_u_bend_with_legs_closer_than_the_length_scale():
    g = 0.3 * LS
    u = np.array([[0.8, 0.5], [0.2, 0.5], [0.2, 0.5 + g], [0.8, 0.5 + g]])
    res = insert([u], kind="polyline")
    assert np.median(steps(res)) < 1.1 * g
    assert min_angle(res) > 20.0  # 20.6 with the paper's spacing; 26 now


def test_two_parallel_curves_in_one_call_a_quarter_length_scale_apart():
    g = 0.25 * LS
    a = np.array([[0.1, 0.3], [0.5, 0.6], [0.9, 0.4]])
    res = insert([a, a + [0.0, g]])
    assert len(res.curve_lines) == 2
    for k in (0, 1):
        assert np.median(steps(res, k)) < 1.2 * g
    assert min_angle(res) > 20.0  # 13.4 with the paper's spacing; 25.8 now


def test_parallel_curves_far_apart_keep_the_papers_spacing():
    a = np.array([[0.1, 0.3], [0.9, 0.35]])
    caps = close_approach_caps(
        [Curve(a, kind="polyline"), Curve(a + [0, 3 * LS], kind="polyline")],
        lambda p: np.full(len(p), LS),
    )
    assert caps == [None, None]


def test_a_curve_near_the_wall_gets_a_smaller_spacing():
    res = insert([np.array([[0.1, 0.3 * LS], [0.9, 0.3 * LS]])], kind="polyline")
    assert np.median(steps(res)) < 0.4 * LS
    assert min_angle(res) > 10.0  # 1.2 with the paper's spacing


def test_a_curve_hugging_a_hole_stays_valid():
    pts, tris = holed_grid()
    insert([np.array([[0.2, 0.385], [0.5, 0.385], [0.8, 0.385]])], "polyline", None, pts, tris)


def test_a_circle_tangent_to_the_boundary_stays_valid():
    a = np.linspace(0.0, 2 * np.pi, 13)
    insert([np.column_stack([0.3 + 0.3 * np.cos(a), 0.5 + 0.3 * np.sin(a)])], closed=True)


# ------------------------------------------------------------- kept interfaces
def test_a_curve_a_quarter_length_scale_beside_a_kept_interface():
    pts, tris = grid(N)
    first = np.array([[0.1, 0.3], [0.5, 0.6], [0.9, 0.4]])
    res1 = insert([first])
    record = res1.field_data["CurveEdges"]
    res2 = insert([first + [0.0, 0.25 * LS]], points=res1.points, tris=res1.triangles,
                  interfaces=record)  # fmt: skip
    assert lost_edges(res1, res2) == 0


def test_a_curve_touching_close_to_a_kept_interface_is_refused():
    first = np.array([[0.1, 0.3], [0.5, 0.6], [0.9, 0.4]])
    res1 = insert([first])
    record = res1.field_data["CurveEdges"]
    with pytest.raises(
        InvalidCurveError, match=r"curve 0 comes within .* of the kept interface 0 near \("
    ):
        insert([first + [0.0, 0.01 * LS]], points=res1.points, tris=res1.triangles,
               interfaces=record)  # fmt: skip


# ------------------------------------------------------------------ error path
def test_two_curves_closer_than_the_floor_are_refused_naming_both():
    a = np.array([[0.1, 0.3], [0.9, 0.35]])
    with pytest.raises(InvalidCurveError, match=r"curve 0 comes within .* of curve 1 near \("):
        insert([a, a + [0.0, 0.01 * LS]], kind="polyline")


def test_a_u_bend_closer_than_the_floor_is_refused():
    g = 0.005 * LS
    u = np.array([[0.8, 0.5], [0.2, 0.5], [0.2, 0.5 + g], [0.8, 0.5 + g]])
    with pytest.raises(InvalidCurveError, match="another part of itself"):
        insert([u], kind="polyline")


def test_touching_curves_are_refused():
    a = Curve([[0.1, 0.3], [0.5, 0.5], [0.9, 0.3]])
    b = Curve([[0.1, 0.7], [0.5, 0.5], [0.9, 0.7]])
    with pytest.raises(InvalidCurveError, match="touch"):
        close_approach_caps([a, b], lambda p: np.full(len(p), LS))


# ------------------------------------------------------------------ the pieces
def test_the_cap_is_graded_and_floored():
    a = Curve([[0, 0], [1, 0]], kind="polyline")
    b = Curve([[0.4, 0.02], [0.6, 0.02]], kind="polyline")  # a short neighbour
    (cap, _) = close_approach_caps([a, b], lambda p: np.full(len(p), 0.1))
    h = cap(cap.s)
    assert h.min() == pytest.approx(0.02, rel=0.05)  # c * lfs beside b
    assert np.all(np.abs(np.diff(h)) <= 0.2 * np.diff(cap.s) + 1e-12)  # graded
    assert cap(np.array([0.0]))[0] > 0.05  # grows back towards LS


def test_band_walls_finds_boundary_and_kept_edges():
    m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    walls, kept = band_walls(m, 0)
    assert walls.shape == (4, 2, 2) and kept == []
    m.mark_edge(m.find_edge(0, 2), CURVE, curve_id=3)  # as the band marks a kept edge
    walls, kept = band_walls(m, 5)
    assert [cid for cid, _ in kept] == [3]
    assert band_walls(m, 3)[1] == []  # the curves of this run are not kept


def test_removal_uses_the_capped_spacing():
    m = TriMesh([[0, 0], [1, 0], [0.5, 0.05], [0.5, 1]], [[0, 1, 2], [2, 1, 3], [0, 2, 3]])
    line = Curve([[0, 0.1], [1, 0.1]], kind="polyline")
    one = lambda p: np.ones(len(p))  # noqa: E731
    _, _, plain = removal_limits(m, 4, [line], one, 0.5, 1.0)
    cap = SpacingCap(np.array([0.0, 1.0]), np.array([0.04, 0.04]))
    _, _, capped = removal_limits(m, 4, [line], one, 0.5, 1.0, caps=[cap])
    assert plain[2] == 0.5 and capped[2] == pytest.approx(0.02)


def test_the_placement_takes_the_cap():
    c = Curve([[0, 0], [1, 0]], kind="polyline")
    flat = lambda p: np.full(len(p), 0.2)  # noqa: E731
    plain = place_curve_points(c, flat)
    capped = place_curve_points(c, flat, spacing_cap=lambda s: np.full(len(s), 0.05))
    assert plain.spacing is None and len(plain.s_final) == 6
    assert len(capped.s_final) == 21 and capped.spacing.at(0.5) == pytest.approx(0.05)
    table = capped_table(CurveLengthScale(c, flat), flat)  # no cap: the same LS
    assert table.at(0.5) == pytest.approx(0.2)


def test_local_feature_size_names_the_nearest_part_and_checks_k_path():
    a = Curve([[0, 0], [1, 0]], kind="polyline")
    b = Curve([[0, 0.1], [1, 0.1]], kind="polyline")
    _, parts = local_feature_size([a, b], [[0.5], [0.5]], return_parts=True)
    assert [p.tolist() for p in parts] == [[1], [0]]
    with pytest.raises(Exception, match="k_path"):
        local_feature_size([a, b], [[0.5], [0.5]], k_path=0.5)


def test_a_curve_touching_the_wall_keeps_its_spacing_there_and_the_cap_stays_graded():
    a = np.linspace(0.0, 2 * np.pi, 17)
    circle = Curve(np.column_stack([0.5 + 0.3 * np.cos(a), 0.3 + 0.3 * np.sin(a)]), closed=True)
    wall = np.array([[[0.0, 0.0], [1.0, 0.0]]])  # tangent at (0.5, 0)
    (cap,) = close_approach_caps([circle], lambda p: np.full(len(p), 0.05), wall)
    s_touch = circle.closest(np.array([[0.5, 0.0]]))[0][0]
    assert cap(np.array([s_touch]))[0] == pytest.approx(0.05)  # lifted back to LS
    assert cap.h.min() < 0.05  # capped on the way in, where the wall is close but not touching
    assert np.all(np.abs(np.diff(cap.h)) <= 0.2 * np.diff(cap.s) + 1e-12)  # no jump


def test_a_steeply_graded_cap_converges_in_a_few_sweeps():
    c = Curve([[0, 0], [1, 0]], kind="polyline")
    flat = lambda p: np.full(len(p), 0.1)  # noqa: E731
    placed = place_curve_points(c, flat, spacing_cap=lambda s: 0.002 + 0.2 * np.abs(s - 0.5))
    assert placed.sweeps < 50
    assert len(placed.s_final) >= 40  # 2 * ln(0.1 / 0.002) / 0.2 = 39 intervals
