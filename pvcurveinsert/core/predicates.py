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
_CCW_BOUND = (3.0 + 16.0 * _EPS) * _EPS
_ICC_BOUND = (10.0 + 96.0 * _EPS) * _EPS


def _sign(value) -> int:
    return (value > 0) - (value < 0)


def orient2d_exact(ax, ay, bx, by, cx, cy) -> int:
    """Exact sign of the orientation determinant (rational arithmetic)."""
    ax, ay, bx, by, cx, cy = map(Fraction, (ax, ay, bx, by, cx, cy))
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
    bound = _CCW_BOUND * (abs(left) + abs(right))
    if det > bound:
        return 1
    if -det > bound:
        return -1
    return orient2d_exact(ax, ay, bx, by, cx, cy)


def incircle_exact(ax, ay, bx, by, cx, cy, dx, dy) -> int:
    """Exact sign of the incircle determinant (rational arithmetic)."""
    ax, ay, bx, by, cx, cy, dx, dy = map(Fraction, (ax, ay, bx, by, cx, cy, dx, dy))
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
    bound = _ICC_BOUND * permanent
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
    left = (a[:, 0] - c[:, 0]) * (b[:, 1] - c[:, 1])
    right = (a[:, 1] - c[:, 1]) * (b[:, 0] - c[:, 0])
    det = left - right
    bound = _CCW_BOUND * (np.abs(left) + np.abs(right))
    out = np.where(det > bound, 1, np.where(-det > bound, -1, 0)).astype(np.int8)
    unsure = np.flatnonzero(np.abs(det) <= bound)
    for k in unsure.tolist():
        out[k] = orient2d_exact(a[k, 0], a[k, 1], b[k, 0], b[k, 1], c[k, 0], c[k, 1])
    return out
