"""Local feature size along curves and the spacing it caps."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import InvalidCurveError, InvalidOptionError
from pvcurveinsert.core.feature_size import (
    C_DEFAULT,
    K_PATH,
    capped_spacing,
    local_feature_size,
)
from pvcurveinsert.core.network import find_intersections


def line(a, b) -> Curve:
    return Curve([a, b], kind="polyline")


def u_bend(d: float, n: int = 40) -> np.ndarray:
    """Two legs y = 0 and y = d on [0, 1], joined by a half circle round x = 0."""
    th = np.linspace(-np.pi / 2, -3 * np.pi / 2, n)
    bend = np.c_[0.5 * d * np.cos(th), 0.5 * d + 0.5 * d * np.sin(th)]
    legs = np.linspace(1.0, 0.0, n, endpoint=False)
    return np.vstack([np.c_[legs, np.zeros(n)], bend[1:-1], np.c_[legs[::-1], np.full(n, d)]])


@pytest.mark.parametrize("d", [0.5, 0.01, 1e-4])
def test_two_parallel_lines_at_distance_d(d):
    a, b = line([0, 0], [1, 0]), line([0, d], [1, d])
    s = np.linspace(0.0, 1.0, 11)
    fa, fb = local_feature_size([a, b], [s, s])
    assert np.allclose(fa, d, rtol=1e-12, atol=0) and np.allclose(fb, d, rtol=1e-12, atol=0)


def test_parallel_splines_at_distance_d():
    x = np.linspace(0, 1, 7)
    a = Curve(np.c_[x, 0.1 * np.sin(3 * x)])
    b = Curve(np.c_[x, 0.1 * np.sin(3 * x) + 0.02])
    s = np.linspace(0.2, 0.8, 7) * a.length
    (fa, _) = local_feature_size([a, b], [s, []], radius=0.5)
    # The normal distance between a curve and its vertical shift by 0.02.
    slope = 0.3 * np.cos(3 * a.xy(s)[:, 0])
    assert np.allclose(fa, 0.02 / np.sqrt(1 + slope**2), rtol=2e-3)


def test_a_lone_straight_or_gently_curved_curve_sees_nothing():
    s = np.linspace(0, 1, 21)
    (f,) = local_feature_size([line([0, 0], [1, 0])], [s])
    assert np.all(np.isinf(f))
    arc = Curve([[0, 0], [0.5, 0.1], [1, 0]])
    (f,) = local_feature_size([arc], [np.linspace(0, arc.length, 21)])
    assert np.all(np.isinf(f))


def test_five_degree_corner_decreases_towards_the_corner():
    th = np.radians(5.0)
    corner = Curve([[1, 0], [0, 0], [np.cos(th), np.sin(th)]], kind="polyline")
    s = np.linspace(0.0, 0.95, 20)  # leg 1, towards the corner at s = 1
    (f,) = local_feature_size([corner], [s])
    assert np.all(np.diff(f) < 0)
    r = 1.0 - s
    assert np.allclose(f, r * np.sin(th), rtol=1e-12)  # the distance to the other leg


@pytest.mark.parametrize("deg", [1.0, 5.0, 30.0])
def test_sharp_corners_count_and_blunt_ones_do_not(deg):
    th = np.radians(deg)
    corner = Curve([[1, 0], [0, 0], [np.cos(th), np.sin(th)]], kind="polyline")
    (f,) = local_feature_size([corner], [[0.5]])
    assert f[0] == pytest.approx(0.5 * np.sin(th), rel=1e-12)
    blunt = Curve([[1, 0], [0, 0], [0, 1]], kind="polyline")  # 90 degrees: legs adjacent
    (g,) = local_feature_size([blunt], [[0.5, 1.5]])
    assert np.all(np.isinf(g))


def test_u_bend_legs_closer_than_the_spacing():
    d = 0.01
    for kind in ("polyline", "spline"):
        u = Curve(u_bend(d), kind=kind)
        s = np.linspace(0.0, 0.8, 9)  # on the first leg, away from the bend
        (f,) = local_feature_size([u], [s], radius=0.1)
        assert np.allclose(f, d, rtol=1e-3), kind


def test_circle_does_not_see_itself():
    th = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    c = Curve(np.c_[np.cos(th), np.sin(th)], closed=True)
    (f,) = local_feature_size([c], [np.linspace(0, c.length, 10, endpoint=False)])
    assert np.all(np.isinf(f))


@pytest.mark.parametrize(
    ("deg", "counts"), [(55.0, True), (59.0, True), (61.0, False), (80.0, False)]
)
def test_crossing_angle_threshold_is_60_degrees(deg, counts):
    th = np.radians(deg)
    a = line([-1, 0], [1, 0])
    b = line([-np.cos(th), -np.sin(th)], [np.cos(th), np.sin(th)])
    fa, _ = local_feature_size([a, b], [[1.5], []])  # 0.5 from the crossing
    assert np.isfinite(fa[0]) == counts


def test_curves_crossing_at_right_angles_do_not_count_near_the_crossing():
    x = [line([0, 0.5], [1, 0.5]), line([0.5, 0], [0.5, 1])]
    fa, fb = local_feature_size(x, [np.linspace(0, 1, 11)] * 2)
    assert np.all(np.isinf(fa)) and np.all(np.isinf(fb))


def test_curves_crossing_at_a_small_angle_grade_towards_the_crossing():
    a, b = line([0, 0.5], [1, 0.5]), line([0.3, 0.45], [1.3, 0.55])  # cross at (0.8, 0.5)
    s = np.linspace(0.45, 0.75, 7)
    fa, _ = local_feature_size([a, b], [s, []])
    sin = 0.1 / np.hypot(1.0, 0.1)
    assert np.allclose(fa, (0.8 - s) * sin, rtol=1e-9)


def test_without_the_network_crossing_parts_would_count():
    a, b = line([0, 0.5], [1, 0.5]), line([0.5, 0], [0.5, 1])
    lonely = find_intersections([line([5, 5], [6, 5]), line([5, 6], [6, 6])])
    fa, _ = local_feature_size([a, b], [[0.4], []], network=find_intersections([a, b]))
    assert np.isinf(fa[0])
    # A network with the same lengths but no junction: the crossing line counts.
    fa, _ = local_feature_size([a, b], [[0.4], []], network=lonely)
    assert fa[0] == pytest.approx(0.1)


def test_boundary_segments_count_except_where_the_curve_ends_on_them():
    box = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    bnd = np.stack([box, np.roll(box, -1, axis=0)], axis=1)
    crossing = line([0, 0.5], [1, 0.5])  # wall to wall
    (f,) = local_feature_size([crossing], [np.linspace(0, 1, 11)], bnd, radius=0.3)
    assert np.all(np.isinf(f))
    near_wall = line([0.2, 0.05], [0.8, 0.05])  # parallel to the bottom wall, inside
    (g,) = local_feature_size([near_wall], [np.linspace(0, 0.6, 7)], bnd, radius=0.3)
    assert np.allclose(g, 0.05)


def test_hole_close_to_a_curve():
    th = np.linspace(0, 2 * np.pi, 33)
    ring = np.c_[0.5 + 0.1 * np.cos(th), 0.5 + 0.1 * np.sin(th)]
    hole = np.stack([ring[:-1], ring[1:]], axis=1)
    c = line([0, 0.62], [1, 0.62])
    (f,) = local_feature_size([c], [[0.5]], hole)
    assert f[0] == pytest.approx(0.02, rel=1e-12)


def test_radius_limits_the_search():
    a, b = line([0, 0], [1, 0]), line([0, 0.2], [1, 0.2])
    fa, _ = local_feature_size([a, b], [[0.5], []], radius=0.1)
    assert np.isinf(fa[0])
    fa, _ = local_feature_size([a, b], [[0.5], []], radius=0.25)
    assert fa[0] == pytest.approx(0.2)


def test_many_samples_are_vectorised():
    d = 1e-3
    a, b = line([0, 0], [1, 0]), line([0, d], [1, d])
    s = np.linspace(0, 1, 5001)
    fa, fb = local_feature_size([a, b], [s, s[::7]], radius=0.01)
    assert np.allclose(fa, d) and np.allclose(fb, d) and len(fb) == len(s[::7])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.floats(0.001, 0.3),
    st.floats(-1.0, 1.0),
    st.floats(0.05, 0.95),
)
def test_parallel_lines_any_direction(d, angle, frac):
    u = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-u[1], u[0]])
    a = line([0.0, 0.0], u.tolist())
    b = line((d * n).tolist(), (u + d * n).tolist())
    fa, fb = local_feature_size([a, b], [[frac], [frac]])
    assert fa[0] == pytest.approx(d, rel=1e-9) and fb[0] == pytest.approx(d, rel=1e-9)


# ---------------------------------------------------------------- spacing
def test_capped_spacing():
    ls = np.array([0.1, 0.1, 0.1])
    lfs = np.array([np.inf, 0.1, 0.04])
    assert capped_spacing(ls, lfs).tolist() == [0.1, 0.05, 0.02]
    assert capped_spacing(ls, lfs, c=1.0).tolist() == [0.1, 0.1, 0.04]
    assert C_DEFAULT == 0.5 and K_PATH == 2.0


@pytest.mark.parametrize(
    ("ls", "lfs", "c", "match"),
    [
        ([0.1], [0.1], 0.0, "c must be"),
        ([0.1], [0.1], 1.5, "c must be"),
        ([0.1], [0.1], "0.5", "c must be"),
        ([0.1, 0.2], [0.1], 0.5, "same shape"),
        ([0.0], [0.1], 0.5, "ls must be"),
        ([np.inf], [0.1], 0.5, "ls must be"),
        ([0.1], [0.0], 0.5, "lfs must be"),
        ([0.1], [np.nan], 0.5, "lfs must be"),
    ],
)
def test_capped_spacing_refuses(ls, lfs, c, match):
    with pytest.raises(InvalidOptionError, match=match):
        capped_spacing(ls, lfs, c=c)


# ---------------------------------------------------------------- errors
def test_feature_size_refuses_bad_input():
    a, b = line([0, 0], [1, 0]), line([0, 1], [1, 1])
    with pytest.raises(InvalidCurveError, match="one array per curve"):
        local_feature_size([a, b], [[0.5]])
    with pytest.raises(InvalidCurveError, match=r"arc lengths in \[0, 1\]"):
        local_feature_size([a, b], [[1.5], []])
    with pytest.raises(InvalidCurveError, match="arc lengths"):
        local_feature_size([a, b], [[np.nan], []])
    with pytest.raises(InvalidCurveError, match="1-d array"):
        local_feature_size([a, b], [[[0.5]], []])
    with pytest.raises(InvalidCurveError, match=r"\(m, 2, 2\)"):
        local_feature_size([a, b], [[0.5], []], np.zeros((3, 2)))
    with pytest.raises(InvalidCurveError, match="finite"):
        local_feature_size([a, b], [[0.5], []], np.full((1, 2, 2), np.inf))
    with pytest.raises(InvalidCurveError, match="must be a Network"):
        local_feature_size([a, b], [[0.5], []], network="none")
    with pytest.raises(InvalidCurveError, match="other curves"):
        local_feature_size([a, b], [[0.5], []], network=find_intersections([a]))
    for r in (0.0, -1.0, np.nan, "1"):
        with pytest.raises(InvalidOptionError, match="radius"):
            local_feature_size([a, b], [[0.5], []], radius=r)


def test_spline_network_junctions_are_seen_through():
    th = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    circle = Curve(np.c_[np.cos(th), np.sin(th)], closed=True)
    radial = line([0.0, 0.0], [2.0, 0.0])  # crosses the circle at a right angle at (1, 0)
    s = np.array([0.8, 0.9, 0.95, 1.05, 1.2])
    _, f = local_feature_size([circle, radial], [[], s])
    assert np.all(np.isinf(f))
    chord = line([-1.0, 0.95], [1.0, 0.95])  # crosses it at x = -0.312 at about 18 degrees
    x = np.array([0.0, -0.1, -0.2, -0.25])  # inside the circle, towards that crossing
    _, g = local_feature_size([circle, chord], [[], x + 1.0], radius=0.2)
    assert np.all(np.diff(g) < 0)
    assert np.allclose(g, 1.0 - np.hypot(x, 0.95), rtol=1e-2)  # the distance to the circle


def test_overlapping_curves_are_refused_when_the_network_is_computed():
    a, b = line([0, 0], [1, 0]), line([0.5, 0], [2, 0])
    with pytest.raises(InvalidCurveError, match="overlap"):
        local_feature_size([a, b], [[0.5], [0.5]])
