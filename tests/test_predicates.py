"""Exact predicates: the float filter must never decide a sign wrongly."""

from fractions import Fraction

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pvcurveinsert.core.predicates import (
    CCW_BOUND,
    DOT_BOUND,
    ICC_LIFT_BOUND,
    incircle,
    incircle_exact,
    incircle_signs,
    orient2d,
    orient2d_array,
    orient2d_exact,
    orient2d_signs,
)

coord = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


def test_orient_basic_signs():
    assert orient2d(0, 0, 1, 0, 0, 1) == 1
    assert orient2d(0, 0, 0, 1, 1, 0) == -1
    assert orient2d(0, 0, 1, 1, 3, 3) == 0


def test_orient_exactly_collinear_with_inexact_decimals():
    # 0.1, 0.2, 0.3 are not representable, but these three binary numbers
    # are exactly collinear with the origin: (k*0.1 as a double) * 2**j.
    a = 0.1
    assert orient2d(0.0, 0.0, a, a, 4 * a, 4 * a) == 0
    # A point one ulp off the line is decided correctly.
    b = np.nextafter(4 * a, 1.0)
    assert orient2d(0.0, 0.0, a, a, 4 * a, b) == 1
    assert orient2d(0.0, 0.0, a, a, 4 * a, np.nextafter(4 * a, 0.0)) == -1


def test_orient_near_degenerate_far_from_origin():
    # Classic failure of naive arithmetic: points nearly on a line at 1e6.
    x = 1e6
    pts = [(x + 0.5, x + 0.5), (x + 12.0, x + 12.0), (x + 24.0, x + 24.0)]
    assert orient2d(*pts[0], *pts[1], *pts[2]) == 0
    nudged = np.nextafter(x + 24.0, np.inf)
    assert orient2d(*pts[0], *pts[1], x + 24.0, nudged) == 1


def test_incircle_cocircular_and_sides():
    assert incircle(0, 0, 1, 0, 1, 1, 0, 1) == 0  # square: cocircular
    assert incircle(0, 0, 1, 0, 1, 1, 0.5, 0.5) == 1
    assert incircle(0, 0, 1, 0, 1, 1, 2, 2) == -1


def _naive_sign_orient(*c):
    f = [Fraction(v) for v in c]
    d = (f[0] - f[4]) * (f[3] - f[5]) - (f[1] - f[5]) * (f[2] - f[4])
    return (d > 0) - (d < 0)


@given(st.lists(coord, min_size=6, max_size=6))
def test_orient_matches_rational(c):
    assert orient2d(*c) == _naive_sign_orient(*c) == orient2d_exact(*c)


@given(coord, coord, coord, coord, st.floats(0, 1))
def test_orient_points_on_a_segment(ax, ay, bx, by, t):
    # A point computed on the segment is exactly classified (often 0, never wrong).
    cx, cy = ax + t * (bx - ax), ay + t * (by - ay)
    assert orient2d(ax, ay, bx, by, cx, cy) == orient2d_exact(ax, ay, bx, by, cx, cy)


@given(st.lists(coord, min_size=8, max_size=8))
def test_incircle_matches_rational(c):
    assert incircle(*c) == incircle_exact(*c)


def test_orient_array_matches_scalar():
    rng = np.random.default_rng(3)
    a, b = rng.random((500, 2)), rng.random((500, 2))
    t = rng.random((500, 1))
    c = a + t * (b - a)  # nearly collinear: exercises the exact fallback
    c[::2] = rng.random((250, 2))
    got = orient2d_array(a, b, c)
    want = [orient2d(*a[k], *b[k], *c[k]) for k in range(500)]
    assert got.tolist() == want


def _lift_filter_error(pts):
    """(|float det - exact det|, ICC_LIFT_BOUND * lift bound) as swap computes them."""
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = pts
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = (
        alift * (bdx * cdy - cdx * bdy)
        + blift * (cdx * ady - adx * cdy)
        + clift * (adx * bdy - bdx * ady)
    )
    bound = ICC_LIFT_BOUND * (alift * blift + blift * clift + clift * alift)
    f = [[Fraction(u) for u in p] for p in pts]
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = f
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    exact = (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
    return abs(Fraction(det) - exact), Fraction(bound)


def test_cheaper_incircle_bound_covers_the_rounding_error():
    """The bound swap's inlined filter uses (ICC_LIFT_BOUND times the sum of
    products of lifts) exceeds the float error, on nearly cocircular points
    far from the origin, where cancellation is worst; 1/20 of it would not."""
    rng = np.random.default_rng(5)
    worst = Fraction(0)
    for _ in range(3000):
        centre = rng.uniform(-1e3, 1e3, 2) * rng.choice([1e-3, 1.0, 1e3])
        r = rng.uniform(0.1, 10.0)
        ang = rng.uniform(0, 2 * np.pi, 4)
        pts = [tuple(centre + r * np.array([np.cos(t), np.sin(t)])) for t in ang]
        err, bound = _lift_filter_error(pts)
        assert err <= bound
        worst = max(worst, err / bound)
    assert worst > Fraction(1, 20)


def _fraction_signs(a, b, c, d):
    """Reference orientation and incircle signs in plain Fraction arithmetic."""
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = [[Fraction(u) for u in p] for p in (a, b, c, d)]
    o = (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    i = (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
    return (o > 0) - (o < 0), (i > 0) - (i < 0)


def test_exact_predicates_in_integers_match_fractions():
    """The exact functions scale floats to integers; any magnitudes (tiny and
    huge exponents mixed), exact degeneracies and other number types."""
    rng = np.random.default_rng(11)
    signs = set()
    for k in range(400):
        scale = 10.0 ** rng.integers(-300, 300, 4) if k % 3 == 0 else np.ones(4)
        pts = rng.integers(-4, 5, (4, 2)) * scale[:, None] / 8.0  # lattice: degenerate often
        if k % 2:
            pts = pts + rng.normal(0, 1e-17, pts.shape) * (k % 4 == 1)
        a, b, c, d = [tuple(float(u) for u in p) for p in pts]
        want = _fraction_signs(a, b, c, d)
        assert (orient2d_exact(*a, *b, *c), incircle_exact(*a, *b, *c, *d)) == want
        signs.add(want)
    assert {s for s, _ in signs} == {-1, 0, 1} and {s for _, s in signs} == {-1, 0, 1}
    # Non-floats take the Fraction path and give the same answers.
    assert orient2d_exact(0, 0, 1, 0, np.float64(0.5), Fraction(1, 3)) == 1
    assert incircle_exact(0, 0, 1, 0, 0, 1, Fraction(1, 1), 1) == 0
    assert incircle_exact(0, 0, 1, 0, 0, 1, Fraction(1, 2), 1) == 1


def test_one_abs_orientation_bound_decides_as_two():
    """CCW_BOUND * abs(left + right) (what the hot loops use) makes exactly the
    filter decisions of CCW_BOUND * (abs(left) + abs(right)): equal factors for
    products of one sign, a certain sign either way when the signs differ."""
    rng = np.random.default_rng(21)
    n = 20000
    left = rng.normal(size=n) * 10.0 ** rng.integers(-8, 8, n)
    right = left * (1 + rng.normal(size=n) * 10.0 ** rng.integers(-17, 0, n))  # cancellation
    right[::3] = -right[::3]  # opposite signs
    right[::7] = rng.normal(size=len(right[::7]))
    left[::11] = 0.0
    right[::13] = 0.0
    kinds = set()
    for u, w in zip(left.tolist(), right.tolist(), strict=True):
        det = u - w
        two = CCW_BOUND * (abs(u) + abs(w))
        one = CCW_BOUND * abs(u + w)
        assert (det > two, -det > two) == (det > one, -det > one), (u, w)
        kinds.add((det > two, -det > two))
    assert kinds == {(True, False), (False, True), (False, False)}


def _exact_dot(a, b, c):
    (ax, ay), (bx, by), (cx, cy) = [[Fraction(u) for u in p] for p in (a, b, c)]
    return (bx - ax) * (cx - ax) + (by - ay) * (cy - ay)


def test_dot_bound_certifies_acute_angles():
    """m1 + m2 > DOT_BOUND * |m1 - m2| (swap's quick "no") only when the exact
    dot product is positive, on nearly right angles at any scale and offset;
    a bound 20 times smaller would certify some that are not."""
    rng = np.random.default_rng(8)
    wrong_if_smaller = 0
    for _ in range(6000):
        scale = 10.0 ** rng.integers(-6, 6)
        a = rng.uniform(-1e3, 1e3, 2) * rng.choice([1e-3, 1.0, 1e3])
        u = rng.normal(size=2) * scale
        v = np.array([-u[1], u[0]]) * rng.uniform(0.1, 10.0)
        v = v + u * rng.normal() * 10.0 ** rng.integers(-18, -12)  # a hair off 90 degrees
        b, c = tuple(a + u), tuple(a + v)
        a = tuple(a)
        m1 = (b[0] - a[0]) * (c[0] - a[0])
        m2 = (b[1] - a[1]) * (c[1] - a[1])
        exact = _exact_dot(a, b, c)
        if m1 + m2 > DOT_BOUND * abs(m1 - m2):
            assert exact > 0
        if m1 + m2 > DOT_BOUND / 20 * abs(m1 - m2) and exact <= 0:
            wrong_if_smaller += 1
    assert wrong_if_smaller > 0


def test_sign_arrays_match_scalar_predicates():
    """orient2d_signs and incircle_signs: row by row the scalar predicates,
    nearly degenerate rows (exact fallbacks) included."""
    rng = np.random.default_rng(4)
    n = 600
    a, b, d = rng.random((n, 2)), rng.random((n, 2)), rng.random((n, 2))
    t = rng.random((n, 1))
    c = a + t * (b - a)  # collinear, up to rounding
    c[::3] = rng.random((len(c[::3]), 2))
    lattice = rng.integers(0, 4, (n, 8)) / 4.0  # exact degeneracies
    a[::5], b[::5], c[::5], d[::5] = (lattice[::5, 2 * k : 2 * k + 2] for k in range(4))
    cols = [a[:, 0], a[:, 1], b[:, 0], b[:, 1], c[:, 0], c[:, 1], d[:, 0], d[:, 1]]
    got_o = orient2d_signs(*cols[:6])
    got_i = incircle_signs(*cols)
    want_o = [orient2d(*a[k], *b[k], *c[k]) for k in range(n)]
    want_i = [incircle(*a[k], *b[k], *c[k], *d[k]) for k in range(n)]
    assert got_o.tolist() == want_o and got_i.tolist() == want_i
    assert set(want_o) == {-1, 0, 1} and set(want_i) == {-1, 0, 1}
