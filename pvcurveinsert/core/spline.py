"""Spline fitting: the cubic pieces of a curve through its control points.

A curve is a chain of cubic pieces in the chord-length parameter ``t``;
piece ``j`` is ``a + b u + c u^2 + d u^3`` for the local ``u`` in
``[0, h_j]`` (a polyline is the special case of straight pieces).  This
module builds the pieces -- the control points cleaned, the moment equations
of the interpolating spline solved with its own tridiagonal solvers -- and
evaluates them at ``(piece, u)``.  Arc length lives in :mod:`.arclength`,
the geometric queries in :mod:`.curvequery`, and :class:`.curve.Curve` puts
the three together.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidCurveError

KINDS = ("spline", "polyline")


class Pieces:
    """The cubic pieces through cleaned control points, and their evaluation.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
        Control points (see :class:`.curve.Curve`).
    kind : {"spline", "polyline"}
    closed : bool or None

    Examples
    --------
    >>> p = Pieces([[0, 0], [1, 0], [1, 1]], "polyline", None)
    >>> p.h.tolist(), p.eval(np.array([1]), np.array([0.5])).tolist()
    ([1.0, 1.0], [[1.0, 0.5]])
    """

    def __init__(self, points, kind: str = "spline", closed: bool | None = None) -> None:
        if kind not in KINDS:
            msg = f"curve kind must be one of {KINDS}, got {kind!r}"
            raise InvalidCurveError(msg)
        pts, closed = clean_points(points, closed)
        if kind == "polyline":
            pts = drop_straight_points(pts, closed)
        self.kind = kind
        self.closed = closed
        self.pts = pts
        ends = np.vstack([pts, pts[:1]]) if closed else pts
        self.ends = ends  # piece j runs from ends[j] to ends[j + 1]
        h = np.sqrt(np.sum(np.diff(ends, axis=0) ** 2, axis=1))
        self.h = h
        self.t = np.concatenate([[0.0], np.cumsum(h)])
        if kind == "polyline":
            self.coef = polyline_coefficients(ends, h)
        else:
            self.coef = spline_coefficients(ends, h, closed)
        # The coefficients per coordinate as contiguous 1-d arrays (gathering
        # from them is much cheaper than from (m, 2) rows), with 2c next to c:
        # the derivatives use 2c, exactly twice c.
        a, b, c, d = self.coef
        self.cols = tuple(
            np.ascontiguousarray(v[:, k]) for v in (a, b, c, 2.0 * c, d) for k in (0, 1)
        )

    def eval(self, j, u) -> np.ndarray:
        """Points of pieces ``j`` at local ``u``; (k, 2)."""
        a, b, c, d = self.coef
        u = np.asarray(u)[:, None]
        if self.kind == "polyline":
            # Convex combination: exact at both ends of a piece; a coordinate
            # the piece keeps (an axis-parallel piece) stays exact all along,
            # where (1 - w) a + w a may round off it by an ulp.
            w = u / self.h[j][:, None]
            a, b = self.ends[j], self.ends[j + 1]
            return np.where(a == b, a, (1.0 - w) * a + w * b)
        return a[j] + u * (b[j] + u * (c[j] + u * d[j]))

    def points(self, j, u) -> np.ndarray:
        """:meth:`eval`, on a spline per coordinate (the same operations, faster)."""
        if self.kind == "polyline":
            return self.eval(j, u)
        ax, ay, bx, by, cx, cy = self.cols[:6]
        out = np.empty((len(u), 2))
        out[:, 0] = ax[j] + u * (bx[j] + u * (cx[j] + u * self.cols[8][j]))
        out[:, 1] = ay[j] + u * (by[j] + u * (cy[j] + u * self.cols[9][j]))
        return out

    def deriv(self, j, u) -> np.ndarray:
        """P' of pieces ``j`` at local ``u``; (k, 2)."""
        _, b, c, d = self.coef
        u = np.asarray(u)[:, None]
        return b[j] + u * (2.0 * c[j] + 3.0 * u * d[j])

    def deriv2(self, j, u) -> np.ndarray:
        """P'' of pieces ``j`` at local ``u``; (k, 2)."""
        _, _, c, d = self.coef
        return 2.0 * c[j] + 6.0 * np.asarray(u)[:, None] * d[j]

    def geometry(self, j, u) -> tuple[np.ndarray, ...]:
        """P, P' and P'' of pieces j at local u, per coordinate: six (k,) arrays.

        The same operations as :meth:`eval`, :meth:`deriv` and :meth:`deriv2`
        (spline pieces), with one gather of the coefficients.
        """
        ax, ay, bx, by, cx, cy, cx2, cy2, dx, dy = (v[j] for v in self.cols)
        px = ax + u * (bx + u * (cx + u * dx))
        py = ay + u * (by + u * (cy + u * dy))
        u3, u6 = 3.0 * u, 6.0 * u
        return (
            px,
            py,
            bx + u * (cx2 + u3 * dx),
            by + u * (cy2 + u3 * dy),
            cx2 + u6 * dx,
            cy2 + u6 * dy,
        )

    def t_to_piece(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Piece and local parameter of global parameters ``t`` (wrapped or clipped)."""
        T = self.t[-1]
        t = np.mod(t, T) if self.closed else np.clip(t, 0.0, T)
        j = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.h) - 1)
        return j, np.clip(t - self.t[j], 0.0, self.h[j])

    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact bounding box ``(lo, hi)`` of the pieces (not of the control polygon)."""
        _, b, c, d = self.coef
        cand = [self.ends]
        for k in range(2):  # roots of each coordinate's derivative b + 2cu + 3du^2
            for u in quadratic_roots(3.0 * d[:, k], 2.0 * c[:, k], b[:, k]):
                ok = (u > 0.0) & (u < self.h)
                cand.append(self.eval(np.flatnonzero(ok), u[ok]))
        allp = np.vstack(cand)
        return allp.min(axis=0), allp.max(axis=0)


# ------------------------------------------------------------ control points
def drop_straight_points(pts: np.ndarray, closed: bool) -> np.ndarray:
    """Polyline control points where the line does not turn are no corners.

    A VTK Line Source samples its segment at 1000 points; keeping them all
    as corners would put 1000 vertices on a line a few cells long.  A point
    is dropped when the turn there is below 1e-9 rad (and the line goes on
    forwards, not back), or when it lies within the rounding of its own
    coordinates of the line through the corners either side of it
    (:func:`drop_rounding_kinks`): a line sampled in float32 kinks by
    ulps at every sample, by turns far above 1e-9 rad.

    Examples
    --------
    >>> drop_straight_points(np.array([[0.0, 0], [0.5, 0], [1, 0], [1, 1]]), False).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    >>> line = np.linspace([0.1, 0.2], [0.7, 0.5], 101).astype(np.float32).astype(float)
    >>> len(drop_straight_points(line, False))  # float32 rounding kinks are no corners
    2
    """
    if len(pts) < 3:
        return pts
    prev = np.roll(pts, 1, axis=0)
    nxt = np.roll(pts, -1, axis=0)
    a, b = pts - prev, nxt - pts
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    norm = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    straight = (np.abs(cross) <= 1e-9 * norm) & (dot > 0)
    if not closed:
        straight[[0, -1]] = False
    keep = ~straight
    if closed and keep.sum() < 3:
        return pts
    keep = drop_rounding_kinks(pts, closed, keep)
    if closed and keep.sum() < 3:
        return pts
    return pts[keep]


# Rounding of a coordinate, relative to its magnitude: half an ulp of float32
# when every coordinate is a float32 number (the curve was sampled or stored
# in single precision, or is small integers or binary fractions, where the
# bound is still far below any corner meant), of float64 otherwise.
ROUNDING_FLOAT32 = 2.0**-24
ROUNDING_FLOAT64 = 2.0**-53
# A kink is rounding when the point lies within this many roundings (of the
# largest coordinate of it and the corners either side) of the line between
# those corners: each of the three points is off its true place by up to
# sqrt(2) roundings; a few more cover sources that compute in single precision.
KINK_ROUNDINGS = 8.0


def coordinate_rounding(pts: np.ndarray) -> float:
    """The relative rounding of the coordinates: :data:`ROUNDING_FLOAT32` when all are
    float32 numbers, else :data:`ROUNDING_FLOAT64`.

    The engine reads every curve as float64 (:mod:`.curveinput`), so the
    precision the points were made in is known from their values alone.

    Examples
    --------
    >>> coordinate_rounding(np.array([[0.1, 0.2]])) == ROUNDING_FLOAT64
    True
    >>> coordinate_rounding(np.float32([[0.1, 0.2]]).astype(float)) == ROUNDING_FLOAT32
    True
    """
    with np.errstate(over="ignore"):
        single = pts.astype(np.float32).astype(np.float64)
    return ROUNDING_FLOAT32 if np.array_equal(single, pts) else ROUNDING_FLOAT64


def drop_rounding_kinks(pts: np.ndarray, closed: bool, keep: np.ndarray) -> np.ndarray:
    """``keep`` without the points whose kink is only the rounding of the coordinates.

    A candidate lies within :data:`KINK_ROUNDINGS` roundings
    (:func:`coordinate_rounding`) of the line through its neighbours, between
    them.  Dropping candidates side by side could straighten a gentle arc
    sampled finely, so the result is checked as Douglas–Peucker does: each
    dropped candidate must lie within the bound of the chord between the
    kept points either side of it, strictly between them; in each chord
    that fails, the worst point is kept, until none fails (each round is one
    vectorised pass).  Points ``keep`` already drops stay dropped; a real
    corner (a turn of 1 degree over pieces longer than about 1e-4 of the
    coordinates' magnitude in float32) is never within the bound.

    Examples
    --------
    >>> p = np.array([[0.0, 0.0], [1.0, 1e-9], [2.0, 0.0]])
    >>> drop_rounding_kinks(p, False, np.ones(3, bool)).tolist()  # 1e-9 is not float64 rounding
    [True, True, True]
    """
    unit = KINK_ROUNDINGS * coordinate_rounding(pts)
    n = len(pts)
    mag = np.abs(pts).max(axis=1)
    prev = np.roll(np.arange(n), 1)
    nxt = np.roll(np.arange(n), -1)
    near, inside = _chord_offsets(pts, prev, np.arange(n), nxt)
    tol = unit * np.maximum(mag, np.maximum(mag[prev], mag[nxt]))
    cand = keep & (near <= tol) & inside
    if not closed:
        cand[[0, -1]] = False
    if not cand.any():
        return keep
    out = keep & ~cand
    if not out.any():  # a closed curve of candidates only: start from two far points
        far = int(np.argmax(np.sum((pts - pts[0]) ** 2, axis=1)))
        out[[0, far]] = True
    cand_idx = np.flatnonzero(cand & ~out)
    while len(cand_idx):
        kept = np.flatnonzero(out)
        ring = np.concatenate([kept[-1:] - n, kept, kept[:1] + n]) if closed else kept
        pos = np.searchsorted(ring, cand_idx)  # cand_idx is never a kept index
        lo, hi = ring[pos - 1] % n, ring[pos] % n
        near, inside = _chord_offsets(pts, lo, cand_idx, hi)
        tol = unit * np.maximum(mag[cand_idx], np.maximum(mag[lo], mag[hi]))
        score = np.where(inside, near / tol, np.inf)
        bad = score > 1.0
        if not bad.any():
            break
        order = np.lexsort((score[bad], pos[bad]))  # by chord, worst last
        chord = pos[bad][order]
        last = np.concatenate([chord[1:] != chord[:-1], [True]])
        out[cand_idx[bad][order][last]] = True
        cand_idx = cand_idx[~out[cand_idx]]
    return out


def _chord_offsets(pts, lo, mid, hi) -> tuple[np.ndarray, np.ndarray]:
    """Distance of ``pts[mid]`` from the line ``pts[lo]`` -> ``pts[hi]``, and whether it
    projects strictly between them."""
    a, p, b = pts[lo], pts[mid], pts[hi]
    d, q = b - a, p - a
    length2 = np.sum(d * d, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        near = np.abs(d[:, 0] * q[:, 1] - d[:, 1] * q[:, 0]) / np.sqrt(length2)
        t = np.sum(d * q, axis=1) / length2
    return np.where(length2 > 0.0, near, np.inf), (t > 0.0) & (t < 1.0)


def as_points(pts, what: str) -> np.ndarray:
    """``pts`` as a contiguous (k, 2) float array (a z column dropped); ``what`` names them.

    Examples
    --------
    >>> as_points([1, 2, 3], "a point").tolist()
    [[1.0, 2.0]]
    """
    arr = np.asarray(pts, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] in (2, 3):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        msg = f"{what} must have shape (k, 2) or (k, 3), got {arr.shape}"
        raise InvalidCurveError(msg)
    return np.ascontiguousarray(arr[:, :2])


def clean_points(points, closed) -> tuple[np.ndarray, bool]:
    """Validated distinct control points and the resolved ``closed`` flag.

    Examples
    --------
    >>> p, closed = clean_points([[0, 0], [1, 0], [1, 0], [0, 1], [0, 0]], None)
    >>> p.tolist(), closed
    ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], True)
    """
    pts = as_points(points, "curve points")
    bad = np.flatnonzero(~np.all(np.isfinite(pts), axis=1))
    if len(bad):
        msg = f"curve point {bad[0]} is not finite: {pts[bad[0]].tolist()}"
        raise InvalidCurveError(msg)
    scale = float(np.ptp(pts, axis=0).max()) if len(pts) else 0.0
    # Coincidence tolerance, relative to the curve's size, and never below the
    # rounding of its coordinates (far from the origin an ulp is 1e-10 at 1e6).
    magnitude = float(np.abs(pts).max()) if len(pts) else 0.0
    tol = 1e-12 * scale + 8.0 * 2.0**-53 * magnitude
    if len(pts):
        keep = np.concatenate([[True], np.sqrt(np.sum(np.diff(pts, axis=0) ** 2, axis=1)) > tol])
        pts = pts[keep]
    ends_meet = len(pts) >= 2 and float(np.sqrt(np.sum((pts[0] - pts[-1]) ** 2))) <= tol
    if closed is None:
        closed = bool(ends_meet and len(pts) >= 3)
    if closed and ends_meet:
        pts = pts[:-1]
    if len(pts) < 2:
        msg = f"a curve needs at least 2 distinct points, got {len(pts)}"
        raise InvalidCurveError(msg)
    if closed and len(pts) < 3:
        msg = f"a closed curve needs at least 3 distinct points, got {len(pts)}"
        raise InvalidCurveError(msg)
    return pts, bool(closed)


# ------------------------------------------------------------ coefficients
def polyline_coefficients(ends, h) -> tuple[np.ndarray, ...]:
    """Coefficients of straight pieces (c = d = 0) from ``ends[j]`` to ``ends[j + 1]``."""
    z = np.zeros((len(h), 2))
    return ends[:-1].copy(), (ends[1:] - ends[:-1]) / h[:, None], z, z.copy()


def spline_coefficients(ends, h, closed) -> tuple[np.ndarray, ...]:
    """Cubic coefficients a + b u + c u^2 + d u^3 of each piece (local u in [0, h_j]).

    Solves the classic second-derivative ("moment") equations
    h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (D_i - D_{i-1}),
    D_i the chord slope, for both coordinates at once.
    """
    m = len(h)
    slope = (ends[1:] - ends[:-1]) / h[:, None]
    moments = np.zeros((m + 1, 2))
    if closed:  # unknowns M_0..M_{m-1} cyclic, M_m = M_0
        hp = np.roll(h, 1)  # h_{i-1}
        rhs = 6.0 * (slope - np.roll(slope, 1, axis=0))
        moments[:m] = solve_cyclic_tridiagonal(hp, 2.0 * (hp + h), h, rhs)
        moments[m] = moments[0]
    elif m == 2:  # not-a-knot through 3 points: one parabola, M constant
        rhs = 6.0 * (slope[1] - slope[0])
        moments[:] = rhs / (3.0 * (h[0] + h[1]))
    elif m >= 3:
        moments[:] = not_a_knot_moments(h, slope)
    a = ends[:-1].copy()
    b = slope - h[:, None] * (2.0 * moments[:-1] + moments[1:]) / 6.0
    c = 0.5 * moments[:-1]
    d = (moments[1:] - moments[:-1]) / (6.0 * h[:, None])
    return a, b, c, d


def not_a_knot_moments(h: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """Moments of the open not-a-knot spline (m >= 3 pieces).

    The third derivative is continuous at the second and the last-but-one
    control point, which eliminates M_0 and M_m: M_0 = (1 + r0) M_1 - r0 M_2
    with r0 = h_0 / h_1, and symmetrically at the end.  This is the end
    condition of MATLAB's ``spline`` and SciPy's ``CubicSpline``; through four
    points it gives a single cubic.
    """
    m = len(h)
    rhs = 6.0 * (slope[1:] - slope[:-1])
    lower = h[:-1].copy()
    diag = 2.0 * (h[:-1] + h[1:])
    upper = h[1:].copy()
    r0, r1 = h[0] / h[1], h[m - 1] / h[m - 2]
    diag[0] += h[0] * (1.0 + r0)
    upper[0] -= h[0] * r0
    diag[-1] += h[m - 1] * (1.0 + r1)
    lower[-1] -= h[m - 1] * r1
    moments = np.zeros((m + 1, 2))
    moments[1:m] = solve_tridiagonal(lower, diag, upper, rhs)
    moments[0] = (1.0 + r0) * moments[1] - r0 * moments[2]
    moments[m] = (1.0 + r1) * moments[m - 1] - r1 * moments[m - 2]
    return moments


# ------------------------------------------------------------ solvers
def solve_tridiagonal(lower, diag, upper, rhs) -> np.ndarray:
    """Solve a tridiagonal system (Thomas algorithm, no pivoting: needs diagonal dominance).

    Row i reads ``lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1] = rhs[i]``;
    ``lower[0]`` and ``upper[-1]`` are ignored.  ``rhs`` may be (n,) or (n, k).
    The recurrences run on Python floats, which is faster than numpy for them.

    Examples
    --------
    >>> solve_tridiagonal([0, 1, 1], [4, 4, 4], [1, 1, 0], [5, 6, 5]).tolist()
    [1.0, 1.0, 1.0]
    """
    lo = np.asarray(lower, dtype=np.float64).tolist()
    di = np.asarray(diag, dtype=np.float64).tolist()
    up = np.asarray(upper, dtype=np.float64).tolist()
    r = np.asarray(rhs, dtype=np.float64)
    cols = r.reshape(len(di), -1).T.tolist()
    n = len(di)
    cp = [0.0] * n
    den = [0.0] * n
    den[0] = di[0]
    for i in range(1, n):
        cp[i - 1] = up[i - 1] / den[i - 1]
        den[i] = di[i] - lo[i] * cp[i - 1]
    out = []
    for col in cols:
        x = [0.0] * n
        x[0] = col[0] / den[0]
        for i in range(1, n):
            x[i] = (col[i] - lo[i] * x[i - 1]) / den[i]
        for i in range(n - 2, -1, -1):
            x[i] -= cp[i] * x[i + 1]
        out.append(x)
    return np.array(out).T.reshape(r.shape)


def solve_cyclic_tridiagonal(lower, diag, upper, rhs) -> np.ndarray:
    """Solve a periodic tridiagonal system (n >= 3) by Sherman–Morrison.

    As :func:`solve_tridiagonal`, but ``lower[0]`` multiplies ``x[n-1]`` and
    ``upper[-1]`` multiplies ``x[0]``.

    Examples
    --------
    >>> solve_cyclic_tridiagonal([1, 1, 1], [4, 4, 4], [1, 1, 1], [6, 6, 6]).round(12).tolist()
    [1.0, 1.0, 1.0]
    """
    lower = np.asarray(lower, dtype=np.float64)
    diag = np.array(diag, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    r = np.asarray(rhs, dtype=np.float64)
    n = len(diag)
    alpha, beta = lower[0], upper[-1]  # corner entries A[0, n-1] and A[n-1, 0]
    gamma = -diag[0]
    diag[0] -= gamma
    diag[-1] -= alpha * beta / gamma
    u = np.zeros(n)
    u[0], u[-1] = gamma, beta
    r2 = r.reshape(n, -1)
    both = solve_tridiagonal(lower, diag, upper, np.column_stack([r2, u]))
    y, z = both[:, :-1], both[:, -1]
    fact = (y[0] + alpha * y[-1] / gamma) / (1.0 + z[0] + alpha * z[-1] / gamma)
    return (y - np.outer(z, fact)).reshape(r.shape)


def quadratic_roots(a, b, c) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of a x^2 + b x + c (nan where none), stable formula, vectorised.

    Examples
    --------
    >>> [r.tolist() for r in quadratic_roots(np.array([1.0]), np.array([-3.0]), np.array([2.0]))]
    [[2.0], [1.0]]
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
        qq = -0.5 * (b + np.where(b >= 0.0, sq, -sq))
        small = np.abs(a) <= 1e-14 * (np.abs(b) + np.abs(c))
        r1 = np.where(small, -c / b, qq / a)
        r2 = np.where(small, np.nan, c / qq)
    return r1, r2
