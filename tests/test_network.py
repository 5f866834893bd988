"""Curve networks: crossings, shared ends, T-junctions, and the errors for overlaps and tangency."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from pvcurveinsert.core import network as net_mod
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import InvalidCurveError
from pvcurveinsert.core.network import Network, box_pairs, find_intersections, segment_distance


def line(a, b) -> Curve:
    return Curve([a, b], kind="polyline")


def circle(center, r, n=16, kind="spline") -> Curve:
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return Curve(
        np.c_[center[0] + r * np.cos(th), center[1] + r * np.sin(th)], kind=kind, closed=True
    )


def on_curve(curve: Curve, p, tol=1e-12) -> bool:
    _, d = curve.closest(np.array([p]))
    return bool(d[0] <= tol)


def check_consistent(curves, net: Network) -> None:
    """Every junction lies on its curves at its arc lengths, and is a fixed point of each."""
    for j in net.junctions:
        assert len(j.curves) >= 2 and list(j.curves) == sorted(j.curves)
        for c, s in zip(j.curves, j.s, strict=True):
            assert np.hypot(*(curves[c].xy([s])[0] - j.xy)) <= 1e-9
            assert s in net.fixed_s[c]
    for c, f in enumerate(net.fixed_s):
        assert np.all(np.diff(f) > 0)
        assert set(curves[c].corner_s.tolist()) <= set(f.tolist())


# ---------------------------------------------------------------- networks
def test_hash_of_four_lines_has_four_crossings():
    curves = [
        line([0.3, 0], [0.3, 1]),
        line([0.7, 0], [0.7, 1]),
        line([0, 0.3], [1, 0.3]),
        line([0, 0.7], [1, 0.7]),
    ]
    net = find_intersections(curves)
    assert sorted(j.xy for j in net.junctions) == [(0.3, 0.3), (0.3, 0.7), (0.7, 0.3), (0.7, 0.7)]
    assert all(len(j.curves) == 2 for j in net.junctions)
    assert [len(f) for f in net.fixed_s] == [4, 4, 4, 4]  # two ends and two crossings each
    check_consistent(curves, net)


@pytest.mark.parametrize("kind", ["polyline", "spline"])
def test_star_of_five_lines_is_one_junction(kind):
    angles = np.arange(5) * np.pi / 5 + 0.1
    curves = [
        Curve([[0.5 + np.cos(a), 0.5 + np.sin(a)], [0.5 - np.cos(a), 0.5 - np.sin(a)]], kind=kind)
        for a in angles
    ]
    net = find_intersections(curves)
    assert len(net.junctions) == 1
    (j,) = net.junctions
    assert j.curves == (0, 1, 2, 3, 4)
    assert np.hypot(j.xy[0] - 0.5, j.xy[1] - 0.5) < 1e-14
    check_consistent(curves, net)


def test_circle_crossed_by_a_line():
    curves = [circle((0, 0), 1.0), line([-2, 0.3], [2, 0.5])]
    net = find_intersections(curves)
    assert len(net.junctions) == 2
    for j in net.junctions:
        assert on_curve(curves[0], j.xy) and on_curve(curves[1], j.xy)
    check_consistent(curves, net)
    assert len(net.fixed_s[0]) == 3  # the closed spline's start and two crossings
    pieces = net.pieces(0)
    assert pieces.shape == (3, 2) and np.isclose(
        np.sum(pieces[:, 1] - pieces[:, 0]), curves[0].length
    )


def test_two_overlapping_circles_cross_twice():
    curves = [circle((0, 0), 1.0), circle((1.0, 0.2), 0.8)]
    net = find_intersections(curves)
    assert len(net.junctions) == 2
    # Analytic circle-circle intersection of the spline approximations is close to the true one.
    for j in net.junctions:
        assert on_curve(curves[0], j.xy) and on_curve(curves[1], j.xy)
        assert abs(np.hypot(*j.xy) - 1.0) < 1e-3
    check_consistent(curves, net)


def test_polygon_circles_cross_exactly():
    curves = [circle((0, 0), 1.0, n=12, kind="polyline"), circle((0.9, 0.1), 0.7, 9, "polyline")]
    net = find_intersections(curves)
    assert len(net.junctions) == 2
    check_consistent(curves, net)


@pytest.mark.parametrize("frac", [0.02, 0.25, 0.5, 0.77, 0.98])
def test_spline_t_junction_at_several_positions(frac):
    base = Curve([[0, 0.5], [0.3, 0.4], [0.7, 0.6], [1, 0.5]])
    p = base.xy([frac * base.length])[0]
    stem = Curve([p, p + [0.1, 0.2], p + [0.05, 0.4]])
    net = find_intersections([base, stem])
    assert len(net.junctions) == 1
    (j,) = net.junctions
    assert j.curves == (0, 1)
    assert j.xy == tuple(p.tolist())  # the stem's end point, bit for bit
    assert j.s[1] == 0.0
    assert abs(j.s[0] - frac * base.length) < 1e-9
    assert len(net.fixed_s[0]) == 3 and len(net.fixed_s[1]) == 2
    check_consistent([base, stem], net)


def test_t_junction_within_tolerance_is_found():
    base = line([0, 0], [1, 0])
    stem = Curve([[0.4, 1e-12], [0.5, 0.5], [0.4, 1]])
    net = find_intersections([base, stem])
    (j,) = net.junctions
    assert j.xy == (0.4, 1e-12) and j.curves == (0, 1)
    assert abs(j.s[0] - 0.4) < 1e-15


def test_end_point_just_off_the_curve_is_no_junction():
    base = line([0, 0], [1, 0])
    stem = Curve([[0.4, 1e-6], [0.5, 0.5], [0.4, 1]])
    assert find_intersections([base, stem]).junctions == ()


def test_curves_meeting_at_end_points():
    a = Curve([[0, 0], [0.5, 0.2], [1, 0]])
    b = Curve([[1, 0], [1.3, 0.5], [1.2, 1]])
    c = line([1, 0], [2, -1])
    net = find_intersections([a, b, c])
    (j,) = net.junctions
    assert j.xy == (1.0, 0.0) and j.curves == (0, 1, 2)
    assert j.s == (a.length, 0.0, 0.0)


def test_spline_continuing_another_at_its_end_is_a_junction():
    a = Curve([[0, 0], [0.5, 0.2], [1, 0]])
    b = Curve([[1, 0], [1.5, -0.2], [2, 0]])  # leaves (1, 0) in a's direction
    (j,) = find_intersections([a, b]).junctions
    assert j.xy == (1.0, 0.0) and j.curves == (0, 1)


def test_polyline_through_a_corner_of_another():
    a = Curve([[0, 0], [1, 1], [2, 0]], kind="polyline")
    b = line([1, 2], [1, -1])
    net = find_intersections([a, b])
    (j,) = net.junctions
    assert j.xy == (1.0, 1.0) and j.s[0] == a.corner_s[1]
    assert len(net.fixed_s[0]) == 3  # the corner is not doubled


def test_polyline_and_spline_crossing():
    base = Curve([[0, 0.5], [0.3, 0.4], [0.7, 0.6], [1, 0.5]])
    zig = Curve([[0.5, 0], [0.5, 1], [0.6, 0]], kind="polyline")
    net = find_intersections([base, zig])
    assert len(net.junctions) == 2
    for j in net.junctions:
        assert on_curve(base, j.xy, 1e-14) and on_curve(zig, j.xy, 1e-14)
    check_consistent([base, zig], net)


@pytest.mark.parametrize("eps", [1e-4, 1e-6, 1e-8])
def test_nearly_tangent_crossings_are_both_found(eps):
    curves = [circle((0, 0), 1.0), line([-2, 1 - eps], [2, 1 - eps])]
    net = find_intersections(curves)
    assert len(net.junctions) == 2
    x = sorted(j.xy[0] for j in net.junctions)
    assert x[0] < 0 < x[1] and x[1] - x[0] == pytest.approx(2 * np.sqrt(2 * eps), rel=0.05)
    for j in net.junctions:
        assert on_curve(curves[0], j.xy) and j.xy[1] == pytest.approx(1 - eps, abs=1e-15)


def test_crossing_closer_than_the_tolerance_to_tangency_is_a_touch():
    with pytest.raises(
        InvalidCurveError, match=r"touch tangentially near \(.*\): they come within"
    ):
        find_intersections([circle((0, 0), 1.0), line([-2, 1 - 1e-10], [2, 1 - 1e-10])])


def test_closed_curve_start_is_not_a_crossing():
    assert find_intersections([circle((0, 0), 1.0)]).junctions == ()
    net = find_intersections([circle((0, 0), 1.0, kind="polyline")])
    assert net.junctions == () and len(net.fixed_s[0]) == 16


def test_crossing_at_a_closed_polylines_start():
    sq = Curve([[0, 0], [1, 0], [1, 1], [0, 1]], kind="polyline", closed=True)
    diag = line([-1, -1], [2, 2])
    net = find_intersections([sq, diag])
    assert sorted(j.xy for j in net.junctions) == [(0.0, 0.0), (1.0, 1.0)]
    assert sorted(j.s[0] for j in net.junctions) == [0.0, 2.0]
    assert net.pieces(0)[-1].tolist() == [3.0, 4.0]


def test_empty_and_single():
    assert find_intersections([]).junctions == ()
    net = find_intersections([Curve([[0, 0], [1, 0], [1, 1]], kind="polyline")])
    assert net.fixed_s[0].tolist() == [0.0, 1.0, 2.0] and net.pieces(0).tolist() == [
        [0.0, 1.0],
        [1.0, 2.0],
    ]


def test_junctions_on_lists_a_curves_junctions_in_order():
    curves = [line([0, 0], [1, 0]), line([0.2, -1], [0.2, 1]), line([0.6, -1], [0.6, 1])]
    net = find_intersections(curves)
    s, k = net.junctions_on(0)
    assert s.tolist() == [0.2, 0.6]
    assert [net.junctions[i].curves for i in k] == [(0, 1), (0, 2)]
    assert net.junction_xy.shape == (2, 2)


def test_junction_point_does_not_depend_on_curve_order():
    a, b = line([0.1, 0.0], [0.9, 1.0 / 3.0]), line([0.0, 0.7], [1.0, 0.05])
    (j1,) = find_intersections([a, b]).junctions
    (j2,) = find_intersections([b, a]).junctions
    assert j1.xy == j2.xy  # the same bits


# ---------------------------------------------------------------- errors
def test_collinear_overlapping_polylines_name_both_curves():
    curves = [line([0, 0], [1, 0]), line([2, 2], [3, 3]), line([0.5, 0], [2, 0])]
    with pytest.raises(
        InvalidCurveError, match=r"curve 0 and curve 2 overlap along 0\.5 .*near \(0\.75, 0\)"
    ):
        find_intersections(curves)


def test_identical_spline_arcs_overlap():
    a = Curve([[0, 0], [0.5, 0.2], [1, 0]])
    with pytest.raises(InvalidCurveError, match=r"curve 0 and curve 1 overlap along 1\.1"):
        find_intersections([a, Curve([[0, 0], [0.5, 0.2], [1, 0]])])


def test_spline_arcs_too_close_to_resolve():
    with pytest.raises(InvalidCurveError, match=r"curve 0 and curve 1 run within .* of each other"):
        find_intersections([circle((0, 0), 1.0), circle((0, 0), 1.0 + 1e-8)])


def test_tangent_circle_and_line():
    with pytest.raises(InvalidCurveError, match=r"curve 0 and curve 1 touch tangentially"):
        find_intersections([circle((0, 0), 1.0), line([-2, 1], [2, 1])])


def test_circles_tangent_inside():
    with pytest.raises(InvalidCurveError, match=r"curve 0 and curve 1 touch tangentially"):
        find_intersections([circle((0, 0), 1.0), circle((0.5, 0), 0.5)])


def test_polylines_meeting_at_a_tiny_angle():
    a = line([0, 0], [1, 0])
    b = line([0, 0], [1, 1e-7])
    with pytest.raises(
        InvalidCurveError, match=r"curve 0 and curve 1 touch tangentially at \(0, 0\)"
    ):
        find_intersections([a, b])


def test_line_touching_a_spline_end_tangentially():
    a = Curve([[0, 0], [0.5, 0.2], [1, 0]])
    t = a.tangent([0.0])[0]
    b = line([0, 0], (2 * t).tolist())
    with pytest.raises(InvalidCurveError, match=r"curve 0 and curve 1 touch tangentially"):
        find_intersections([a, b])


def test_self_crossing_curve_is_refused():
    bow = Curve([[0, 0], [1, 1], [1, 0], [0, 1]], kind="polyline")
    with pytest.raises(InvalidCurveError, match=r"curve 1 intersects itself"):
        find_intersections([line([5, 5], [6, 6]), bow])


def test_not_curves_are_refused():
    with pytest.raises(InvalidCurveError, match=r"curve 1 is not a Curve"):
        find_intersections([line([0, 0], [1, 0]), [[0, 0], [1, 1]]])
    with pytest.raises(InvalidCurveError, match=r"sequence of Curve"):
        find_intersections(3)


def test_a_curve_twice_through_one_junction_is_refused():
    g = net_mod._geometry(Curve([[0, 0], [1, 0], [1, 1]], kind="polyline"))
    other = net_mod._geometry(line([0, -1], [0, 1]))
    hits = [((0.0, 0.0), 1, ((0, 0.0), (1, 1.0))), ((0.0, 0.0), 1, ((0, 1.5), (1, 1.0)))]
    with pytest.raises(InvalidCurveError, match=r"curve 0 passes twice"):
        net_mod._cluster(hits, [g, other], 1e-10)


# ---------------------------------------------------------------- helpers
def test_box_pairs_matches_brute_force():
    rng = np.random.default_rng(3)
    lo_a = rng.random((300, 2))
    hi_a = lo_a + rng.random((300, 2)) * rng.choice([0.01, 0.3], (300, 1))
    lo_b = rng.random((200, 2))
    hi_b = lo_b + rng.random((200, 2)) * 0.05
    ia, ib = box_pairs(lo_a, hi_a, lo_b, hi_b)
    got = set(zip(ia.tolist(), ib.tolist(), strict=True))
    ov = np.all((lo_a[:, None] <= hi_b[None]) & (lo_b[None] <= hi_a[:, None]), axis=2)
    want = set(zip(*(v.tolist() for v in np.nonzero(ov)), strict=True))
    assert got == want and len(want) > 50
    assert [len(v) for v in box_pairs(lo_a[:0], hi_a[:0], lo_b, hi_b)] == [0, 0]


def test_segment_distance():
    z = np.zeros((3, 2))
    a1 = np.array([[1.0, 0], [1, 0], [1, 0]])
    b0 = np.array([[0.5, -1], [2, 1], [0.5, 0.5]])
    b1 = np.array([[0.5, 1], [3, 1], [0.5, 2]])
    assert segment_distance(z, a1, b0, b1).tolist() == [0.0, np.sqrt(2.0), 0.5]


# ------------------------------------------------------- random segments
small = st.integers(min_value=0, max_value=8)
segment = st.tuples(small, small, small, small).filter(lambda t: (t[0], t[1]) != (t[2], t[3]))


def brute_force(segs):
    """Exact meeting points {point: set of segment ids}, or None when two segments overlap."""
    pts: dict[tuple[Fraction, Fraction], set[int]] = {}
    for i in range(len(segs)):
        for j in range(i + 1, len(segs)):
            ax, ay, bx, by = (Fraction(v) for v in segs[i])
            cx, cy, dx, dy = (Fraction(v) for v in segs[j])
            ux, uy, vx, vy = bx - ax, by - ay, dx - cx, dy - cy
            den = ux * vy - uy * vx
            wx, wy = cx - ax, cy - ay
            if den == 0:
                if wx * uy - wy * ux != 0:
                    continue  # parallel, apart
                uu = ux * ux + uy * uy
                t0, t1 = sorted(((wx * ux + wy * uy) / uu, ((dx - ax) * ux + (dy - ay) * uy) / uu))
                lo, hi = max(t0, Fraction(0)), min(t1, Fraction(1))
                if lo < hi:
                    return None
                if lo == hi:
                    pts.setdefault((ax + lo * ux, ay + lo * uy), set()).update((i, j))
                continue
            t = (wx * vy - wy * vx) / den
            r = (wx * uy - wy * ux) / den
            if 0 <= t <= 1 and 0 <= r <= 1:
                pts.setdefault((ax + t * ux, ay + t * uy), set()).update((i, j))
    return pts


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(segment, min_size=2, max_size=7))
def test_random_segments_match_exact_brute_force(segs):
    curves = [line(s[:2], s[2:]) for s in segs]
    want = brute_force(segs)
    if want is None:
        with pytest.raises(InvalidCurveError, match="overlap"):
            find_intersections(curves)
        return
    net = find_intersections(curves)
    got = {j.xy: set(j.curves) for j in net.junctions}
    assert len(got) == len(net.junctions)
    assert {(float(x), float(y)): c for (x, y), c in want.items()} == got


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False, width=64)] * 4).filter(
            lambda t: np.hypot(t[2] - t[0], t[3] - t[1]) > 1e-3
        ),
        min_size=2,
        max_size=5,
    )
)
def test_random_float_segments_crossings_round_the_exact_point(segs):
    curves = [line(s[:2], s[2:]) for s in segs]
    want = brute_force(segs)
    if want is None:
        with pytest.raises(InvalidCurveError, match="overlap"):
            find_intersections(curves)
        return
    try:
        net = find_intersections(curves)
    except InvalidCurveError as err:  # only meetings at an angle below MIN_ANGLE may be refused
        assert "tangentially" in str(err)
        return
    exact = np.array(sorted((float(x), float(y)) for x, y in want)).reshape(-1, 2)
    got = net.junction_xy
    # Every junction is within the tolerance of an exactly rounded meeting
    # point and vice versa (points closer than it are one junction); a
    # junction far from all others is that rounded point itself.
    # (An end point within the tolerance of another segment is a junction too.)
    ends = np.array(segs, dtype=np.float64).reshape(-1, 2)
    dist = np.hypot(*(got[:, None] - exact[None]).transpose(2, 0, 1))
    is_end = (got[:, None] == ends[None]).all(axis=2).any(axis=1)
    assert np.all((dist.min(axis=1, initial=np.inf) <= 2 * net.tol) | is_end)
    assert np.all(dist.min(axis=0, initial=np.inf) <= 2 * net.tol)
    sep = np.hypot(*(exact[:, None] - np.vstack([exact, ends])[None]).transpose(2, 0, 1))
    sep[:, : len(exact)][np.eye(len(exact), dtype=bool)] = np.inf
    alone = sep.min(axis=1, initial=np.inf) > 4 * net.tol  # a crossing far from all other points
    assert {tuple(p) for p in exact[alone].tolist()} <= {j.xy for j in net.junctions}
    for j in net.junctions:
        for c, s in zip(j.curves, j.s, strict=True):
            assert np.hypot(*(curves[c].xy([s])[0] - j.xy)) <= 2 * net.tol


def test_polyline_corner_on_a_spline_is_the_junction_point():
    spline = Curve([[0, 0.5], [0.5, 0.5], [1, 0.6]])
    vee = Curve([[0.3, 0], [0.5, 0.5], [0.7, 0]], kind="polyline")  # touches from below
    (j,) = find_intersections([spline, vee]).junctions
    assert j.xy == (0.5, 0.5) and j.s[1] == vee.corner_s[1]


# ------------------------------------------------------- random splines
def dense_crossings(a: Curve, b: Curve, n: int = 1500):
    """Crossings of fine samplings of two curves: points and crossing angles (floats)."""
    _, p = a.polyline(a.length / n)
    _, q = b.polyline(b.length / n)
    p0, p1, q0, q1 = p[:-1, None], p[1:, None], q[None, :-1], q[None, 1:]
    u, v, w = p1 - p0, q1 - q0, q0 - p0
    den = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * v[..., 1] - w[..., 1] * v[..., 0]) / den
        r = (w[..., 0] * u[..., 1] - w[..., 1] * u[..., 0]) / den
    i, j = np.nonzero((t >= 0) & (t < 1) & (r >= 0) & (r < 1))
    pts = p[i] + t[i, j, None] * (p[i + 1] - p[i])
    uu, vv = u[i, 0], v[0, j]
    ang = np.arctan2(np.abs(uu[:, 0] * vv[:, 1] - uu[:, 1] * vv[:, 0]), np.abs(np.sum(uu * vv, 1)))
    return pts, ang


point = st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0))


def controls_near(a: Curve, b: Curve, dist: float) -> bool:
    _, d = b.closest(a.control_points)
    _, e = a.closest(b.control_points)
    return bool(min(d.min(), e.min()) < dist)


def ends_near(a: Curve, b: Curve, dist: float) -> bool:
    _, d = b.closest(a.xy([0.0, a.length]))
    _, e = a.closest(b.xy([0.0, b.length]))
    return bool(min(d.min(), e.min()) < dist)


@settings(
    max_examples=30,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(st.lists(point, min_size=3, max_size=5), st.lists(point, min_size=3, max_size=5))
def test_random_splines_match_a_dense_sampling(pa, pb):
    try:
        a, b = Curve(pa), Curve(pb)
    except InvalidCurveError:
        assume(False)  # coincident control points
    assume(min(a.length, b.length) > 0.05 and not (a.self_intersects() or b.self_intersects()))
    assume(not ends_near(a, b, 1e-3))  # end points on or near the other curve: tested elsewhere
    # A control point on the other curve puts sample points exactly on it, where the
    # half-open segment test of the sampling can miss a crossing (a found example:
    # b through (0, 0.6875) on the segment x = 0 of a).
    assume(not controls_near(a, b, 1e-6))
    pts, ang = dense_crossings(a, b)
    try:
        net = find_intersections([a, b])
    except InvalidCurveError as err:
        # Refused only where the curves come together at a vanishing angle.
        assert "tangentially" in str(err) or "overlap" in str(err)
        _, d = b.closest(a.polyline(a.length / 1500)[1])
        assert (len(ang) and ang.min() < 1e-2) or d.min() < 1e-6
        return
    # The sampling counts reliably away from tangency and when a coarser one agrees.
    assume(not (len(ang) and ang.min() < 1e-2))
    assume(len(dense_crossings(a, b, 500)[0]) == len(pts))
    got = net.junction_xy
    event(f"{len(pts)} crossings")
    assert len(got) == len(pts)
    for p in pts:  # each sampled crossing is within a chord's sagitta of a junction
        assert np.hypot(*(got - p).T).min() < 1e-3
    for j in net.junctions:  # refined to the tolerance (to rounding unless ill-conditioned)
        assert on_curve(a, j.xy, net.tol) and on_curve(b, j.xy, net.tol)


@settings(max_examples=40, deadline=None)
@given(st.floats(-1.5, 1.5), st.floats(0.0, np.pi))
def test_random_lines_across_a_circle(offset, angle):
    c = circle((0, 0), 1.0, n=24)
    normal = np.array([np.cos(angle), np.sin(angle)])
    tangent = np.array([-normal[1], normal[0]])
    base = offset * normal
    ln = line((base - 3 * tangent).tolist(), (base + 3 * tangent).tolist())
    if abs(abs(offset) - 1.0) < 1e-3:
        return  # near tangent: either answer is right
    net = find_intersections([c, ln])
    assert len(net.junctions) == (2 if abs(offset) < 1.0 else 0)
    for j in net.junctions:
        assert on_curve(c, j.xy, 1e-12) and on_curve(ln, j.xy, 1e-12)


def test_clipped_pieces_are_accepted():
    from pvcurveinsert.core.clip import SubCurve

    zig = Curve([[0, 0], [1, 1], [2, 0], [3, 1]], kind="polyline")
    piece = SubCurve(zig, 0.5, 4.0)  # corners at its ends and the two inner corners
    arc = SubCurve(Curve([[0, 0.5], [1.5, 0.6], [3, 0.5]]), 0.2, 2.8)
    net = find_intersections([piece, arc])
    assert len(net.junctions) == 3
    assert len(net.fixed_s[0]) == 4 + 3
    for j in net.junctions:
        assert on_curve(piece, j.xy, 1e-12) and on_curve(arc, j.xy, 1e-12)


def test_star_of_five_curved_splines_is_one_junction():
    curves = []
    for a in np.arange(5) * np.pi / 5 + 0.2:
        d = np.array([np.cos(a), np.sin(a)])
        n = np.array([-d[1], d[0]])
        pts = [0.5 + 0.4 * d + 0.05 * n, [0.5, 0.5], 0.5 - 0.4 * d + 0.05 * n]
        curves.append(Curve(pts))
    net = find_intersections(curves)
    assert len(net.junctions) == 1
    (j,) = net.junctions
    assert j.curves == (0, 1, 2, 3, 4)
    assert np.hypot(j.xy[0] - 0.5, j.xy[1] - 0.5) < 1e-15
    check_consistent(curves, net)
