"""Curve geometry: spline and polyline, arc length, inverse, closest point, self-intersection."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import CubicSpline

from pvcurveinsert.core.curve import Curve, solve_cyclic_tridiagonal, solve_tridiagonal
from pvcurveinsert.core.errors import InvalidCurveError

EXAMPLE1 = np.array([[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]])


def circle(n: int, r: float = 1.0, close: bool = False) -> np.ndarray:
    th = np.linspace(0.0, 2.0 * np.pi, n + 1)[: (n + 1 if close else n)]
    return np.c_[r * np.cos(th), r * np.sin(th)]


def chord_params(p: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


def scipy_length(cs: CubicSpline, t: np.ndarray) -> float:
    d = cs.derivative()
    return sum(
        quad(lambda u: float(np.hypot(*d(u))), t[i], t[i + 1], epsabs=1e-14, epsrel=1e-13)[0]
        for i in range(len(t) - 1)
    )


def brute_closest(curve: Curve, q: np.ndarray, n: int = 20001) -> tuple[np.ndarray, np.ndarray]:
    """Distances to a fine sampling: to its segments (within a sagitta of the truth)
    and to its points (never below the truth)."""
    _, p = curve.polyline(curve.length / n)
    a, e = p[:-1], np.diff(p, axis=0)
    seg, pts = np.empty(len(q)), np.empty(len(q))
    for k, x in enumerate(q):
        w = np.clip(np.sum((x - a) * e, axis=1) / np.sum(e * e, axis=1), 0.0, 1.0)
        seg[k] = np.sqrt(np.min(np.sum((a + w[:, None] * e - x) ** 2, axis=1)))
        pts[k] = np.sqrt(np.min(np.sum((p - x) ** 2, axis=1)))
    return seg, pts


# --------------------------------------------------------------- Example 1
def test_example1_interpolates_control_points_exactly():
    c = Curve(EXAMPLE1)
    assert not c.closed and c.kind == "spline"
    np.testing.assert_allclose(c.xy(c.control_s), EXAMPLE1, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(c.xy([0.0, c.length]), EXAMPLE1[[0, -1]])
    np.testing.assert_array_equal(c.corner_s, [0.0, c.length])


def test_example1_passes_through_centre_by_symmetry():
    c = Curve(EXAMPLE1)
    np.testing.assert_allclose(c.xy([0.5 * c.length])[0], [0.5, 0.5], atol=1e-13)
    s, d = c.closest([[0.5, 0.5]])
    assert d[0] < 1e-13
    assert s[0] == pytest.approx(0.5 * c.length, abs=1e-12)


def test_example1_length_not_a_knot_chord_spline_matches_scipy():
    c = Curve(EXAMPLE1)
    t = chord_params(EXAMPLE1)
    ref = scipy_length(CubicSpline(t, EXAMPLE1, bc_type="not-a-knot"), t)
    assert c.length == pytest.approx(ref, rel=1e-12)
    assert c.length == pytest.approx(1.1199, abs=1e-4)


def test_paper_length_1126_is_the_cubic_function_y_of_x():
    """The paper's 1.126 is the cubic *polynomial* y(x) through the 4 points, not a chord spline."""
    x = np.linspace(0.0, 1.0, 129)
    y = np.polyval(np.polyfit(EXAMPLE1[:, 0], EXAMPLE1[:, 1], 3), x)
    assert Curve(np.c_[x, y]).length == pytest.approx(1.126, abs=5e-4)
    assert Curve(EXAMPLE1).length < 1.122  # the chord-length spline is a little shorter


# ------------------------------------------------------------------ closed
def test_circle_from_16_points_closed_periodic():
    c = Curve(circle(16), closed=True)
    assert c.closed and len(c.control_points) == 16
    _, p = c.polyline(1e-3)
    assert np.max(np.abs(np.hypot(*p.T) - 1.0)) < 1e-3
    assert c.length == pytest.approx(2.0 * np.pi, rel=1e-4)
    # Periodic: the seam is as smooth as any knot (C1 visible through the tangent).
    t0, t1 = c.tangent([0.0])[0], c.tangent([c.length - 1e-9])[0]
    np.testing.assert_allclose(t0, t1, atol=1e-8)
    np.testing.assert_allclose(t0, [0.0, 1.0], atol=1e-3)


def test_closed_detected_from_repeated_end_point():
    c = Curve(circle(16, close=True))
    assert c.closed and len(c.control_points) == 16
    assert Curve(circle(16, close=True), closed=False).closed is False
    assert not Curve(circle(16)).closed


def test_closed_spline_matches_scipy_periodic():
    p = circle(12) * [2.0, 1.0] + [0.3, -0.1]
    c = Curve(p, closed=True)
    pc = np.vstack([p, p[:1]])
    t = chord_params(pc)
    cs = CubicSpline(t, pc, bc_type="periodic")
    assert c.length == pytest.approx(scipy_length(cs, t), rel=1e-12)
    # scipy's points lie on our curve.
    _, d = c.closest(cs(np.linspace(0, t[-1], 200)))
    assert d.max() < 1e-12
    assert c.corner_s.tolist() == [0.0]


def test_closed_xy_wraps_modulo_length():
    c = Curve(circle(8), closed=True)
    np.testing.assert_allclose(c.xy([0.3 + c.length]), c.xy([0.3]), atol=1e-14)
    np.testing.assert_array_equal(c.xy([c.length]), c.xy([0.0]))


# ------------------------------------------------------ arc length, inverse
@pytest.mark.parametrize(
    "pts,closed",
    [
        (EXAMPLE1, False),
        (circle(16), True),
        (np.array([[0, 0], [1, 2], [1.1, 2.05], [3, 0]]), False),
    ],
)
def test_arc_length_matches_fine_polyline(pts, closed):
    c = Curve(pts, closed=closed)
    s = np.linspace(0.0, c.length, 200_001)
    chords = np.hypot(*np.diff(c.xy(s), axis=0).T)
    assert chords.sum() == pytest.approx(c.length, rel=1e-9)
    # s is an arc length: every small chord equals its arc-length step.
    np.testing.assert_allclose(chords, np.diff(s), rtol=1e-6)


def test_inverse_round_trip_through_closest():
    c = Curve([[0, 0], [1, 1], [2, -1], [3, 0.5], [4, 0]])
    s = np.random.default_rng(1).uniform(0.0, c.length, 500)
    s2, d = c.closest(c.xy(s))
    assert d.max() < 1e-12
    np.testing.assert_allclose(s2, s, atol=1e-10 * c.length)


def test_tangent_is_unit_and_matches_finite_differences():
    c = Curve(EXAMPLE1)
    s = np.linspace(0.01, c.length - 0.01, 50)
    t = c.tangent(s)
    np.testing.assert_allclose(np.hypot(*t.T), 1.0, atol=1e-14)
    fd = (c.xy(s + 1e-6) - c.xy(s - 1e-6)) / 2e-6
    np.testing.assert_allclose(t, fd, atol=1e-6)


def test_strongly_curved_piece_still_accurate():
    # Sharp turn: the quadrature panels split where the speed varies.
    p = np.array([[0, 0], [1, 0], [1.001, 0.001], [1, 0.002], [0, 0.002]])
    c = Curve(p)
    t = chord_params(p)
    assert c.length == pytest.approx(
        scipy_length(CubicSpline(t, p, bc_type="not-a-knot"), t), rel=1e-9
    )


# ---------------------------------------------------------------- closest
@pytest.mark.parametrize("kind", ["spline", "polyline"])
def test_closest_matches_brute_force(kind):
    rng = np.random.default_rng(0)
    c = Curve([[0, 0], [0.5, 0.8], [1.0, 0.2], [1.6, 0.9], [2.0, 0.0]], kind=kind)
    q = rng.uniform([-0.5, -0.5], [2.5, 1.5], (300, 2))
    s, d = c.closest(q)
    seg, pts = brute_closest(c, q)
    assert np.all(d <= pts + 1e-14)  # never farther than a sample point
    np.testing.assert_allclose(d, seg, atol=1e-7)
    # The reported s is the reported distance.
    np.testing.assert_allclose(np.hypot(*(c.xy(s) - q).T), d, atol=1e-14)


def test_closest_is_orthogonal_to_tangent():
    c = Curve(circle(20) * [1.5, 1.0], closed=True)
    q = np.random.default_rng(2).uniform(-2, 2, (1000, 2))
    s, d = c.closest(q)
    r = q - c.xy(s)
    assert np.max(np.abs(np.sum(r * c.tangent(s), axis=1))) < 1e-10 * max(1.0, d.max())


def test_closest_on_long_curve_is_fast_and_consistent():
    th = np.linspace(0, 2 * np.pi, 2001)[:-1]
    r = 1 + 0.3 * np.sin(7 * th)
    c = Curve(np.c_[r * np.cos(th), r * np.sin(th)], closed=True)
    q = np.random.default_rng(3).uniform(-1.4, 1.4, (5000, 2))
    s, d = c.closest(q)
    np.testing.assert_allclose(np.hypot(*(c.xy(s) - q).T), d, atol=1e-13)
    k = np.arange(0, 5000, 50)
    seg, pts = brute_closest(c, q[k], 100_000)
    assert np.all(d[k] <= pts + 1e-14)
    np.testing.assert_allclose(d[k], seg, atol=1e-7)


# --------------------------------------------------------------- polyline
def test_polyline_corners_and_exact_vertices():
    p = np.array([[0, 0], [3, 0], [3, 4], [0, 4.0]])
    c = Curve(p, kind="polyline")
    np.testing.assert_array_equal(c.corner_s, [0.0, 3.0, 7.0, 10.0])
    np.testing.assert_array_equal(c.xy(c.corner_s), p)
    assert c.length == 10.0
    np.testing.assert_allclose(c.xy([1.5, 5.0, 8.5]), [[1.5, 0], [3, 2], [1.5, 4]])
    np.testing.assert_array_equal(c.tangent([3.0]), [[0.0, 1.0]])  # outgoing piece
    s, xy = c.polyline(0.7)
    assert set(c.corner_s.tolist()) <= set(s.tolist())
    assert np.max(np.diff(s)) <= 0.7 + 1e-12
    np.testing.assert_allclose(np.hypot(*np.diff(xy, axis=0).T), np.diff(s), atol=1e-12)


def test_closed_polyline_corners():
    c = Curve([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], kind="polyline")
    assert c.closed and c.length == 4.0
    np.testing.assert_array_equal(c.corner_s, [0.0, 1.0, 2.0, 3.0])
    s, xy = c.polyline(0.5)
    assert s[-1] == 4.0 and np.array_equal(xy[-1], xy[0])


def test_spline_polyline_sampling_includes_ends():
    c = Curve(EXAMPLE1)
    s, xy = c.polyline(0.05)
    assert s[0] == 0.0 and s[-1] == c.length
    np.testing.assert_array_equal(xy[[0, -1]], EXAMPLE1[[0, -1]])
    assert np.max(np.diff(s)) <= 0.05 + 1e-12


# ---------------------------------------------------------- bbox, validity
def test_bbox_is_exact_including_overshoot():
    c = Curve([[0, 0], [1, 1], [2, 1], [3, 0]])
    lo, hi = c.bbox
    _, p = c.polyline(1e-5)
    np.testing.assert_allclose(lo, p.min(axis=0), atol=1e-12)
    np.testing.assert_allclose(hi, p.max(axis=0), atol=1e-12)
    assert hi[1] > 1.0


def test_validation():
    with pytest.raises(InvalidCurveError, match="not finite"):
        Curve([[0, 0], [np.nan, 1], [2, 2]])
    with pytest.raises(InvalidCurveError, match="at least 2 distinct"):
        Curve([[1, 1], [1, 1], [1, 1]])
    with pytest.raises(InvalidCurveError, match="closed curve needs at least 3"):
        Curve([[0, 0], [1, 0]], closed=True)
    with pytest.raises(InvalidCurveError, match="shape"):
        Curve([[0, 0, 0, 0], [1, 1, 1, 1]])
    with pytest.raises(InvalidCurveError, match="kind"):
        Curve([[0, 0], [1, 1]], kind="bezier")
    with pytest.raises(InvalidCurveError):
        Curve([[0, 0], [1, 1]]).xy([np.inf])
    assert issubclass(InvalidCurveError, ValueError)


def test_duplicates_dropped_and_z_ignored():
    c = Curve([[0, 0, 5], [0, 0, 5], [1, 0, 5], [1, 0, 7], [2, 1, 5]])
    np.testing.assert_array_equal(c.control_points, [[0, 0], [1, 0], [2, 1]])
    two = Curve([[0, 0], [2, 0]])  # two points: the spline is the segment
    np.testing.assert_allclose(two.xy([0.5]), [[0.5, 0.0]])
    assert two.length == pytest.approx(2.0)


def test_self_intersection():
    assert not Curve(EXAMPLE1).self_intersects()
    assert not Curve(circle(16), closed=True).self_intersects()
    th = np.linspace(0, 2 * np.pi, 17)[:-1]
    eight = np.c_[np.sin(2 * th), np.sin(th)]
    assert Curve(eight, closed=True).self_intersects()
    assert Curve([[0, 0], [2, 0], [2, 1], [1, -1]], kind="polyline").self_intersects()
    assert Curve([[0, 0], [2, 0], [1, 0]], kind="polyline").self_intersects()  # folds back
    loop = np.vstack([circle(8), circle(8)[:1]])  # returns exactly to its start
    assert Curve(loop, closed=False, kind="polyline").self_intersects()
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert not Curve(square, kind="polyline", closed=True).self_intersects()
    # A long wavy closed curve is simple.
    th = np.linspace(0, 2 * np.pi, 3001)[:-1]
    r = 1 + 0.3 * np.sin(7 * th)
    assert not Curve(np.c_[r * np.cos(th), r * np.sin(th)], closed=True).self_intersects()


def test_tridiagonal_solvers_against_dense():
    rng = np.random.default_rng(5)
    n = 9
    lo, up = rng.uniform(0.1, 1, n), rng.uniform(0.1, 1, n)
    di = lo + up + rng.uniform(0.5, 1, n)
    rhs = rng.normal(size=(n, 2))
    a = np.diag(di) + np.diag(lo[1:], -1) + np.diag(up[:-1], 1)
    np.testing.assert_allclose(solve_tridiagonal(lo, di, up, rhs), np.linalg.solve(a, rhs))
    a[0, -1], a[-1, 0] = lo[0], up[-1]
    np.testing.assert_allclose(solve_cyclic_tridiagonal(lo, di, up, rhs), np.linalg.solve(a, rhs))
    np.testing.assert_allclose(
        solve_cyclic_tridiagonal(lo[:3], di[:3], up[:3], rhs[:3, 0]),
        np.linalg.solve(
            np.array([[di[0], up[0], lo[0]], [lo[1], di[1], up[1]], [up[2], lo[2], di[2]]]),
            rhs[:3, 0],
        ),
    )


def test_cusp_is_cheap_accurate_and_refused():
    # Collinear points that turn back: the spline stops and reverses (speed 0).
    p = np.array([[0.75, 0.5], [0.75, 0.75], [0.75, 0.25]])
    c = Curve(p)
    assert len(c._arc.p_piece) < 200  # the quadrature panels do not explode at the cusp
    t = chord_params(p)
    ref = scipy_length(CubicSpline(t, p, bc_type="not-a-knot"), t)
    assert c.length == pytest.approx(ref, rel=1e-9)
    assert c.self_intersects()


def test_closest_after_a_sharp_turn():
    # Found by the property test: the nearest chord of the dense sampling is
    # beside a sharp turn, and a refinement bracket spanning the turn missed
    # the true closest point (0.0107 instead of 1.9e-5).
    c = Curve([[0.25, 0.375], [0.75, 0.25], [0.5, 0.5], [0.25, 0.75]])
    q = np.array([[0.7045, 0.306]])
    s, d = c.closest(q)
    ss = np.linspace(0.0, c.length, 400_001)
    brute = np.linalg.norm(c.xy(ss) - q, axis=1)
    assert brute.min() - 1e-6 < d[0] <= brute.min()  # brute force only samples
    assert s[0] == pytest.approx(ss[brute.argmin()], abs=1e-4)


# ------------------------------------------- fast paths give the plain answers
def plain_speed_integral(c: Curve, j, u0, u1):
    """The quadrature written as one expression over all rows (the reference)."""
    from pvcurveinsert.core.arclength import _GL_W, _GL_X

    half = 0.5 * (u1 - u0)
    u = (0.5 * (u0 + u1))[:, None] + half[:, None] * _GL_X[None, :]
    _, b, cc, d = c._pieces.coef
    dx = b[j, 0][:, None] + u * (2.0 * cc[j, 0][:, None] + 3.0 * u * d[j, 0][:, None])
    dy = b[j, 1][:, None] + u * (2.0 * cc[j, 1][:, None] + 3.0 * u * d[j, 1][:, None])
    speed = np.sqrt(dx * dx + dy * dy)
    total = speed[:, 0] * _GL_W[0]
    for k in range(1, len(_GL_W)):  # node by node, in order
        total = total + speed[:, k] * _GL_W[k]
    return half * total


@pytest.mark.parametrize("order", ["sorted", "shuffled"])
def test_blocked_quadrature_rounds_as_the_plain_expression(order):
    # Sorted rows come in runs of one piece (scalar coefficients); shuffled
    # rows gather them per row.  Several blocks of rows either way.
    c = Curve(circle(7), closed=True)
    rng = np.random.default_rng(6)
    n = 5000
    j = np.sort(rng.integers(0, len(c._pieces.h), n))
    if order == "shuffled":
        j = rng.permutation(j)
    u1 = rng.uniform(0.0, 1.0, n) * c._pieces.h[j]
    u0 = u1 * rng.uniform(0.0, 1.0, n)
    got, speed = c._arc.speed_integral(j, u0, u1, end_speed=True)
    np.testing.assert_array_equal(got, plain_speed_integral(c, j, u0, u1))
    np.testing.assert_array_equal(speed, np.sqrt(np.sum(c._pieces.deriv(j, u1) ** 2, axis=1)))
    np.testing.assert_array_equal(c._arc.speed_integral(j, u0, u1), got)


def test_quadrature_of_a_row_does_not_depend_on_its_batch():
    # A BLAS product rounds rows by their place in the call; the fixed-order
    # sum gives each row the same bits alone, in any batch, in any order.
    c = Curve(EXAMPLE1)
    rng = np.random.default_rng(8)
    n = 999
    j = rng.integers(0, len(c._pieces.h), n)
    u1 = rng.uniform(0.0, 1.0, n) * c._pieces.h[j]
    u0 = u1 * rng.uniform(0.0, 1.0, n)
    whole = c._arc.speed_integral(j, u0, u1)
    for rows in (np.arange(n)[::-1], np.arange(0, n, 7), np.arange(3), [500]):
        rows = np.asarray(rows)
        assert np.array_equal(c._arc.speed_integral(j[rows], u0[rows], u1[rows]), whole[rows])


def test_polyline_samples_are_the_points_xy_gives():
    for c in (Curve(EXAMPLE1), Curve(circle(9), closed=True)):
        s, p = c.polyline(c.length / 3001)
        np.testing.assert_array_equal(p, c.xy(s))


def test_few_segments_search_matches_the_block_search(monkeypatch):
    import pvcurveinsert.core.curvequery as curve_module

    c = Curve(circle(16), closed=True)
    _, p = c._queries.dense()
    assert len(p) - 1 <= curve_module._FEW_SEGMENTS
    rng = np.random.default_rng(7)
    # Random points, the sample points themselves and points equidistant from
    # two segments (ties: the first segment wins in both searches).
    q = np.vstack([rng.uniform(-1.5, 1.5, (4000, 2)), p[:-1], [[0.0, 0.0]] * 5])
    few = curve_module._nearest_segment(q, p)
    monkeypatch.setattr(curve_module, "_FEW_SEGMENTS", 0)
    blocks = curve_module._nearest_segment(q, p)
    for a, b in zip(few, blocks, strict=True):
        np.testing.assert_array_equal(a, b)


def test_sagitta_bounds_the_curve_off_its_chords():
    for c in (Curve(circle(5), closed=True), Curve([[0, 0], [1, 2], [2, -1], [3, 3]])):
        t, p = c._queries.dense()
        sag = c._queries.sagitta(t)
        w = np.linspace(0.0, 1.0, 41)
        for i in range(len(t) - 1):
            tt = t[i] + w * (t[i + 1] - t[i])
            on_curve = c._pieces.eval(*c._pieces.t_to_piece(tt))
            chord = p[i] + w[:, None] * (p[i + 1] - p[i])
            off = np.hypot(*(on_curve - chord).T).max()
            assert off <= sag[i]
            assert sag[i] < 2.0 * off + 1e-10  # and is not loose


def test_skipping_far_neighbours_changes_no_closest_point(monkeypatch):
    import pvcurveinsert.core.curvequery as curve_module

    rng = np.random.default_rng(8)
    curves = [
        Curve([[0.25, 0.375], [0.75, 0.25], [0.5, 0.5], [0.25, 0.75]]),  # a sharp turn
        Curve(circle(12) * [1.0, 0.4], closed=True),
        Curve(EXAMPLE1),
    ]
    for c in curves:
        lo, hi = c.bbox
        q = np.vstack(
            [
                rng.uniform(lo - 0.2, hi + 0.2, (3000, 2)),
                c.xy(rng.uniform(0, c.length, 500)) + rng.normal(0, 1e-3, (500, 2)),
            ]
        )
        fast = c.closest(q)
        fast_part = c.closest_between(q[:500], 0.1 * c.length, 0.8 * c.length)
        monkeypatch.setattr(curve_module, "_may_be_nearer", lambda *a: np.ones(len(a[0]), bool))
        c2 = Curve(c.control_points, closed=c.closed)
        slow = c2.closest(q)
        slow_part = c2.closest_between(q[:500], 0.1 * c.length, 0.8 * c.length)
        monkeypatch.undo()
        for a, b in zip(fast + fast_part, slow + slow_part, strict=True):
            np.testing.assert_array_equal(a, b)


def plain_guess_u(c: Curve, p: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Newton's first guess for s -> u written out plainly: cubic Hermite in the guess table."""
    from pvcurveinsert.core.arclength import _GUESS_NODES

    arc = c._arc
    k = np.searchsorted(arc.g_s, s, side="right") - 1
    k = np.clip(k, p * (_GUESS_NODES + 1), p * (_GUESS_NODES + 1) + _GUESS_NODES - 1)
    s0, s1, u0, u1 = arc.g_s[k], arc.g_s[k + 1], arc.g_u[k], arc.g_u[k + 1]
    ds = s1 - s0
    x = np.clip((s - s0) / np.where(ds > 0, ds, 1.0), 0.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        m0, m1 = ds / arc.g_sp[k], ds / arc.g_sp[k + 1]
    h00, h10 = (1 + 2 * x) * (1 - x) ** 2, x * (1 - x) ** 2
    h01, h11 = x * x * (3 - 2 * x), x * x * (x - 1)
    u = h00 * u0 + h10 * m0 + h01 * u1 + h11 * m1
    ok = np.isfinite(u) & (u >= u0) & (u <= u1)
    return np.where(ok, u, u0 + (u1 - u0) * x)


def test_first_guess_is_the_plain_hermite_formula_bit_for_bit():
    rng = np.random.default_rng(10)
    for c in (Curve(EXAMPLE1), Curve(circle(16), closed=True), Curve(circle(5) * [1, 0.2])):
        # More queries than one block; panel ends and table nodes included.
        arc = c._arc
        s = np.sort(np.concatenate([rng.uniform(0, c.length, 20_000), arc.S, arc.g_s]))
        s = s[s <= c.length]
        p = np.clip(np.searchsorted(arc.S, s, side="right") - 1, 0, len(arc.p_piece) - 1)
        np.testing.assert_array_equal(arc.guess_u(p, s), plain_guess_u(c, p, s))


def test_xy_remembers_nothing_and_hands_out_fresh_arrays():
    """No memo of last results: each query is computed, the same bits every time,
    and what a caller does to its answer changes no later answer."""
    rng = np.random.default_rng(11)
    c = Curve(circle(9), closed=True)
    s = rng.uniform(-1.0, 2 * c.length, 3001)
    fresh = Curve(circle(9), closed=True)
    state = dict(vars(c))
    first = c.xy(s)
    first[:] = 0.0  # the caller's array: changing it changes nothing the curve holds
    again = c.xy(s.copy())
    np.testing.assert_array_equal(again, fresh.xy(s))
    assert again is not c.xy(s)
    assert vars(c) == state  # the queries left nothing behind
    # Queries equal as numbers but not bit for bit give the same points.
    z = np.array([0.0, 0.25])
    open_c = Curve(EXAMPLE1)
    np.testing.assert_array_equal(open_c.xy(-z), Curve(EXAMPLE1).xy(z * 0.0))
    np.testing.assert_array_equal(open_c.xy(z), Curve(EXAMPLE1).xy(z))
    with pytest.raises(InvalidCurveError):
        c.xy(np.array([0.0, np.nan]))
