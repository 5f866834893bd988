"""Robust geometric predicates: orientation and incircle.

Each test first evaluates the determinant in floating point and compares it
with Shewchuk's a-priori error bound; only when the sign is uncertain is the
determinant recomputed exactly with :class:`fractions.Fraction` from the
original (binary, hence exactly representable) coordinates.  The sign that is
returned is therefore always the sign of the exact determinant.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

_EPS = 2.0**-53
# Shewchuk, "Adaptive precision floating-point arithmetic", stage-A bounds.
# The orientation filter is written once for scalars (orient2d, which every
# stage calls) and once for arrays (orient2d_signs).
CCW_BOUND = (3.0 + 16.0 * _EPS) * _EPS
# Its factor |left| + |right| (the two products of the determinant) may be
# written abs(left + right), one call fewer: the two agree when the products
# have the same sign, and when their signs differ (or one is zero) the sign
# of det = left - right is certain, which both forms say (det is then at
# least |left + right|, and CCW_BOUND * |det| < |det|).  Shewchuk's orient2d
# takes the same shortcut.
ICC_BOUND = (10.0 + 96.0 * _EPS) * _EPS
# A cheaper bound for the incircle filter: the permanent of the determinant,
# sum |bdx*cdy| + |cdx*bdy| ... times the lifts, is at most
# alift*blift + blift*clift + clift*alift (|x*y| <= (x*x + y*y) / 2), so
# ICC_LIFT_BOUND * that sum bounds the error too.  12 instead of Shewchuk's
# 10 + 96 eps covers the few roundings by which the computed sum can fall
# short of the computed permanent.  It is a little less sharp, which only
# sends a few more near-cocircular cases to the exact test.
ICC_LIFT_BOUND = 12.0 * _EPS
# A dot product (bx - ax) * (cx - ax) + (by - ay) * (cy - ay) computed as
# m1 + m2 is certainly positive (angle bac strictly acute) when
# m1 + m2 > DOT_BOUND * |m1 - m2|: each product carries at most 3 roundings
# of relative size eps and the sum one more, so the error is below
# (4 eps + O(eps^2)) (|m1| + |m2|); and |m1 - m2| = |m1| + |m2| when the
# products differ in sign (when both are positive the sum is positive anyway,
# and the test may only fail).  6 eps leaves room for the O(eps^2) terms.
DOT_BOUND = 6.0 * _EPS


def _sign(value) -> int:
    return (value > 0) - (value < 0)


def _as_integers(values) -> list[int] | None:
    """The floats ``values`` times one common power of two, as exact ints.

    A float is n / 2**k exactly, so scaling all of them by the largest
    denominator gives integers with the same ratios; integer arithmetic on
    them is exact and much faster than :class:`~fractions.Fraction`, which
    normalises every intermediate result.  None if a value is not a float.
    """
    if not all(type(v) is float for v in values):
        return None
    ratios = [v.as_integer_ratio() for v in values]
    den = max(d for _, d in ratios)  # powers of two: the largest is a multiple of all
    return [n * (den // d) for n, d in ratios]


def orient2d_exact(ax, ay, bx, by, cx, cy) -> int:
    """Exact sign of the orientation determinant (rational arithmetic)."""
    ints = _as_integers((ax, ay, bx, by, cx, cy))
    if ints is None:  # other number types: fractions
        ints = [Fraction(v) for v in (ax, ay, bx, by, cx, cy)]
    ax, ay, bx, by, cx, cy = ints
    return _sign((ax - cx) * (by - cy) - (ay - cy) * (bx - cx))


def orient2d(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """Sign of the signed area of triangle (a, b, c).

    Returns +1 when a, b, c turn counter-clockwise, -1 when clockwise and 0
    when they are exactly collinear.

    Examples
    --------
    >>> orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0)
    1
    >>> orient2d(0.0, 0.0, 1.0, 1.0, 2.0, 2.0)
    0
    """
    left = (ax - cx) * (by - cy)
    right = (ay - cy) * (bx - cx)
    det = left - right
    bound = CCW_BOUND * abs(left + right)
    if det > bound:
        return 1
    if -det > bound:
        return -1
    return orient2d_exact(ax, ay, bx, by, cx, cy)


def incircle_exact(ax, ay, bx, by, cx, cy, dx, dy) -> int:
    """Exact sign of the incircle determinant (rational arithmetic)."""
    ints = _as_integers((ax, ay, bx, by, cx, cy, dx, dy))
    if ints is None:  # other number types: fractions
        ints = [Fraction(v) for v in (ax, ay, bx, by, cx, cy, dx, dy)]
    ax, ay, bx, by, cx, cy, dx, dy = ints
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = (
        alift * (bdx * cdy - cdx * bdy)
        + blift * (cdx * ady - adx * cdy)
        + clift * (adx * bdy - bdx * ady)
    )
    return _sign(det)


def incircle(ax, ay, bx, by, cx, cy, dx, dy) -> int:
    """Position of d relative to the circle through a, b, c (CCW).

    Returns +1 when d is strictly inside, -1 when strictly outside and 0 when
    the four points are exactly cocircular.

    Examples
    --------
    >>> incircle(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.5, 0.5)
    1
    >>> incircle(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    0
    """
    adx, ady = ax - dx, ay - dy
    bdx, bdy = bx - dx, by - dy
    cdx, cdy = cx - dx, cy - dy
    bdxcdy, cdxbdy = bdx * cdy, cdx * bdy
    cdxady, adxcdy = cdx * ady, adx * cdy
    adxbdy, bdxady = adx * bdy, bdx * ady
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady)
    permanent = (
        (abs(bdxcdy) + abs(cdxbdy)) * alift
        + (abs(cdxady) + abs(adxcdy)) * blift
        + (abs(adxbdy) + abs(bdxady)) * clift
    )
    bound = ICC_BOUND * permanent
    if det > bound:
        return 1
    if -det > bound:
        return -1
    return incircle_exact(ax, ay, bx, by, cx, cy, dx, dy)


def orient2d_array(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Vectorised exact orientation signs for rows of (n, 2) arrays.

    The floating-point filter decides almost every row; the rare uncertain
    rows fall back to :func:`orient2d_exact` one by one.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[0.0, 0.0], [0.0, 0.0]])
    >>> b = np.array([[1.0, 0.0], [1.0, 1.0]])
    >>> c = np.array([[0.0, 1.0], [2.0, 2.0]])
    >>> orient2d_array(a, b, c).tolist()
    [1, 0]
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    c = np.asarray(c, dtype=np.float64)
    return orient2d_signs(a[:, 0], a[:, 1], b[:, 0], b[:, 1], c[:, 0], c[:, 1])


def orient2d_signs(ax, ay, bx, by, cx, cy) -> np.ndarray:
    """Exact orientation signs of triangles given by coordinate arrays.

    :func:`orient2d` row by row: each argument is a 1-D float64 array (one
    coordinate of one corner per row).  Returns an int8 array of +1, -1, 0.

    Examples
    --------
    >>> import numpy as np
    >>> z, o = np.zeros(2), np.ones(2)
    >>> orient2d_signs(z, z, o, np.array([0.0, 1.0]), np.array([0.0, 2.0]), np.array([1.0, 2.0]))
    array([1, 0], dtype=int8)
    """
    left = (ax - cx) * (by - cy)
    right = (ay - cy) * (bx - cx)
    det = left - right
    bound = CCW_BOUND * (np.abs(left) + np.abs(right))
    out = (det > bound).view(np.int8) - (-det > bound).view(np.int8)
    for k in np.flatnonzero(np.abs(det) <= bound).tolist():
        args = (ax[k], ay[k], bx[k], by[k], cx[k], cy[k])
        out[k] = orient2d_exact(*(float(v) for v in args))
    return out


def incircle_signs(ax, ay, bx, by, cx, cy, dx, dy) -> np.ndarray:
    """Exact incircle signs (:func:`incircle`) for rows of coordinate arrays.

    The filter is the one :mod:`.swap` inlines (:data:`ICC_LIFT_BOUND`);
    the rows it leaves undecided go to :func:`incircle_exact` one by one.

    Examples
    --------
    >>> import numpy as np
    >>> z, o = np.zeros(2), np.ones(2)
    >>> incircle_signs(z, z, o, z, z, o, np.array([0.5, 1.0]), np.array([0.5, 1.0]))
    array([1, 0], dtype=int8)
    """
    adx, ady = ax - dx, ay - dy
    bdx, bdy = bx - dx, by - dy
    cdx, cdy = cx - dx, cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    det = (
        alift * (bdx * cdy - cdx * bdy)
        + blift * (cdx * ady - adx * cdy)
        + clift * (adx * bdy - bdx * ady)
    )
    bound = ICC_LIFT_BOUND * (alift * blift + blift * clift + clift * alift)
    out = (det > bound).view(np.int8) - (-det > bound).view(np.int8)
    for k in np.flatnonzero(np.abs(det) <= bound).tolist():
        args = (ax[k], ay[k], bx[k], by[k], cx[k], cy[k], dx[k], dy[k])
        out[k] = incircle_exact(*(float(v) for v in args))
    return out
