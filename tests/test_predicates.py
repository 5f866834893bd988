"""Exact predicates: the float filter must never decide a sign wrongly."""

from fractions import Fraction

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pvcurveinsert.core.predicates import (
    incircle,
    incircle_exact,
    orient2d,
    orient2d_array,
    orient2d_exact,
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
