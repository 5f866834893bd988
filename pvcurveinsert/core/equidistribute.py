"""Where the new vertices go on the curve: initial placement and equidistribution (paper §3.2).

Everything works in arc length ``s``.  The length scale along the curve,
``LS(s) = field(curve.xy(s))``, is tabulated once on a fine arc-length sampling
(:class:`CurveLengthScale`) and interpolated linearly, because the Gauss–Seidel
iteration of eq. (4) is sequential and evaluates it twice per point per sweep.

* :func:`initial_placement` marches from the start with step LS(previous
  point) and fixes the number of intervals N;
* :func:`gauss_seidel` iterates eq. (4): at convergence every interval has the
  same ``length / LS(midpoint)``;
* :func:`exact` gives the limit directly: equal increments of the integral of
  ``ds / LS``;
* :func:`place_curve_points` runs them on each piece between corners.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .chorderror import spacing_cap
from .curve import Curve
from .errors import CurveInsertError, InvalidCurveError, InvalidOptionError

METHODS = ("gauss-seidel", "exact")
_MIN_CLOSED_INTERVALS = 3  # a closed curve must become at least a triangle
_MARCH_ROWS = 64  # table rows searched first for the next step of the march
_SWEEP_ROWS = 8  # rows either side searched first for a midpoint that left its row


class CurveLengthScale:
    """The length scale along one curve, tabulated on a fine arc-length sampling.

    Parameters
    ----------
    curve : Curve
    field : callable
        Maps (k, 2) points to (k,) length scales, e.g. a
        :class:`~pvcurveinsert.core.lengthscale.LengthScaleField`.
    spacing : float, optional
        Table spacing.  Default: the smaller of ``length / 1024`` and 1/32 of
        the smallest LS seen on a first coarse sampling (so a piecewise-linear
        LS is reproduced to a small fraction of itself), with at most ~200 000
        samples.

    Examples
    --------
    >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
    >>> t = CurveLengthScale(c, lambda p: 0.1 + 0.1 * p[:, 0])
    >>> round(t.at(1.0), 12), round(float(t.integral(2.0)), 4)  # 10 ln 3 = 10.98612
    (0.2, 10.9861)
    """

    def __init__(self, curve: Curve, field: Callable, spacing: float | None = None) -> None:
        self.curve = curve
        L = curve.length
        if spacing is None:
            _, xy = curve.polyline(L / 256.0)
            spacing = min(L / 1024.0, float(np.min(field(xy))) / 32.0)
            spacing = max(spacing, L / 200_000.0)
        s, xy = curve.polyline(spacing)
        ls = np.asarray(field(xy), dtype=np.float64)
        bad = np.flatnonzero(~(np.isfinite(ls) & (ls > 0.0)))
        if len(bad):
            k = bad[0]
            msg = (
                f"the length scale at arc length {s[k]:.6g} of the curve, point "
                f"({xy[k, 0]:.6g}, {xy[k, 1]:.6g}), is {ls[k]}; it must be positive"
            )
            raise CurveInsertError(msg)
        self._set(s, ls)

    @classmethod
    def from_table(cls, curve: Curve, s: np.ndarray, ls: np.ndarray) -> CurveLengthScale:
        """A table of given rows: LS ``ls`` (positive) at the ascending arc lengths ``s``.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
        >>> t = CurveLengthScale.from_table(c, np.array([0.0, 2.0]), np.array([1.0, 3.0]))
        >>> round(t.at(1.0), 12)
        2.0
        """
        table = cls.__new__(cls)
        table.curve = curve
        table._set(np.asarray(s, dtype=np.float64), np.asarray(ls, dtype=np.float64))
        return table

    def _set(self, s: np.ndarray, ls: np.ndarray) -> None:
        self.s, self.ls = np.ascontiguousarray(s), np.ascontiguousarray(ls)
        # The loops on Python floats read the table through memoryviews: the
        # same numbers, and no list of ~10^5 floats to make (bisect takes them too).
        self._s_view, self._ls_view = memoryview(self.s), memoryview(self.ls)
        self._at = None  # scalar_interpolator, made on first use
        self._cumulative = None  # made on first use (the exact method, the march's guard)

    @property
    def cumulative(self) -> np.ndarray:
        """Cumulative trapezoid integral of ``ds / LS`` at the table's arc lengths."""
        if self._cumulative is None:
            inv = 1.0 / self.ls
            self._cumulative = np.concatenate(
                [[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(self.s))]
            )
        return self._cumulative

    def __call__(self, s) -> np.ndarray:
        """LS at arc lengths ``s`` (linear interpolation of the table)."""
        return np.interp(s, self.s, self.ls)

    def at(self, s: float) -> float:
        """LS at one arc length, on Python floats (fast inside the Gauss–Seidel loop)."""
        return self.scalar_interpolator()(s)

    def scalar_interpolator(self) -> Callable[[float], float]:
        """A function ``s -> LS(s)`` on Python floats: :meth:`at` without its lookups.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
        >>> f = CurveLengthScale(c, lambda p: 0.1 + 0.1 * p[:, 0]).scalar_interpolator()
        >>> round(f(1.0), 12), round(f(5.0), 12)
        (0.2, 0.3)
        """
        if self._at is None:
            self._at = _interpolator(self._s_view, self._ls_view)
        return self._at

    def rows(self, s: np.ndarray) -> np.ndarray:
        """Table row of each arc length: the last ``i`` with ``self.s[i] <= s`` (-1 before)."""
        return np.searchsorted(self.s, s, side="right") - 1  # as bisect_right in at()

    def values(self, s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """:meth:`at` at each of the arc lengths ``s`` (the same arithmetic, vectorised).

        ``rows``: :meth:`rows` of ``s``, when known already.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
        >>> t = CurveLengthScale(c, lambda p: 0.1 + 0.1 * p[:, 0])
        >>> t.values(np.array([1.0, 5.0])).round(12)
        array([0.2, 0.3])
        """
        s = np.asarray(s, dtype=np.float64)
        last = len(self.s) - 1
        k = self.rows(s) if rows is None else rows
        kk = np.clip(k, 0, max(last - 1, 0))
        s0, l0 = self.s[kk], self.ls[kk]
        k1 = np.minimum(kk + 1, last)
        with np.errstate(divide="ignore", invalid="ignore"):
            v = l0 + (s - s0) / (self.s[k1] - s0) * (self.ls[k1] - l0)
        return np.where(k < 0, self.ls[0], np.where(k >= last, self.ls[-1], v))

    def integral(self, s) -> np.ndarray:
        """Integral of ``ds / LS`` from 0 to ``s`` (cumulative trapezoid, interpolated)."""
        return np.interp(s, self.s, self.cumulative)

    def inverse_integral(self, value) -> np.ndarray:
        """Arc length at which :meth:`integral` reaches ``value``."""
        return np.interp(value, self.cumulative, self.s)


def _interpolator(sl, ll) -> Callable[[float], float]:
    """Linear interpolation in the table (sl, ll), constant beyond its ends.

    The table is bound to locals of the function, which is what makes it fast.
    """
    last = len(sl) - 1
    first_ls, last_ls = ll[0], ll[-1]

    def at(s: float, sl=sl, ll=ll, bisect_right=bisect.bisect_right) -> float:
        i = bisect_right(sl, s) - 1
        if i < 0:
            return first_ls
        if i >= last:
            return last_ls
        s0, l0 = sl[i], ll[i]
        return l0 + (s - s0) / (sl[i + 1] - s0) * (ll[i + 1] - l0)

    return at


@dataclass(frozen=True)
class PlacementResult:
    """The curve vertices, as arc lengths, before and after equidistribution.

    Attributes
    ----------
    s_initial, s_final : (N + 1,) or (N,) float64
        Arc lengths of the vertices from the start to the end of the curve.  On
        a closed curve the end (``s = length``) is the start again and is not
        repeated: the arrays hold N points and the last curve edge joins
        ``s[-1]`` back to ``s[0] == 0``.
    sweeps : int
        Gauss–Seidel sweeps, summed over the pieces (0 for ``"exact"``).
    piece_sweeps : tuple of int
        Sweeps of each piece between consecutive corners.
    corner_index : (c,) int64
        Positions in ``s_*`` of the points at ``curve.corner_s``.
    closed : bool
    """

    s_initial: np.ndarray
    s_final: np.ndarray
    sweeps: int
    piece_sweeps: tuple = ()
    corner_index: np.ndarray = None
    closed: bool = False
    spacing: CurveLengthScale | None = None  # the capped table when max_chord_error is on


def chord_capped(table: CurveLengthScale, field, bound: float) -> CurveLengthScale:
    """``table`` with its LS capped where a chord of that length would leave the curve
    by more than ``bound`` times the LS (see :mod:`.chorderror`).

    The rows are made finer first when the cap is below 32 rows' spacing (as
    the default table resolves the LS itself), unless ``field`` is itself a
    table; the LS of the rows stays the field's.

    Examples
    --------
    >>> t = np.linspace(0, np.pi, 9)
    >>> c = Curve(np.c_[np.cos(t), np.sin(t)])
    >>> flat = CurveLengthScale(c, lambda p: np.full(len(p), 0.5))
    >>> capped = chord_capped(flat, lambda p: np.full(len(p), 0.5), 0.01)
    >>> bool(capped.at(1.5) < 0.25), round(flat.at(1.5), 12)
    (True, 0.5)
    """
    return capped_table(table, field, bound)


def capped_table(
    table: CurveLengthScale, field, bound: float = 0.0, cap: Callable | None = None
) -> CurveLengthScale:
    """``table`` with its LS capped by the chord-error bound ``bound`` (if positive,
    see :func:`chord_capped`) and by ``cap``, a function of the arc length (the
    close-approach cap of :mod:`.closeapproach`), whichever is smaller.

    The rows are made finer first when a cap is below 32 rows' spacing, as in
    :func:`chord_capped`.

    Examples
    --------
    >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
    >>> flat = CurveLengthScale(c, lambda p: np.full(len(p), 0.5))
    >>> t = capped_table(flat, lambda p: np.full(len(p), 0.5), cap=lambda s: 0.1 + 0.0 * s)
    >>> round(t.at(1.0), 12), round(flat.at(1.0), 12)
    (0.1, 0.5)
    """
    curve = table.curve

    def caps(t: CurveLengthScale) -> np.ndarray:
        h = spacing_cap(curve, t.s, t.ls, bound) if bound > 0.0 else np.full(len(t.s), np.inf)
        return h if cap is None else np.minimum(h, cap(t.s))

    h = caps(table)
    fine = float(np.min(h)) / 32.0
    if fine < float(np.max(np.diff(table.s))) and not isinstance(field, CurveLengthScale):
        table = CurveLengthScale(curve, field, spacing=max(fine, curve.length / 200_000.0))
        h = caps(table)
    return CurveLengthScale.from_table(curve, table.s, np.minimum(table.ls, h))


def _table(curve: Curve, field) -> CurveLengthScale:
    """Reuse a table already built for this curve, else build one."""
    if isinstance(field, CurveLengthScale):
        if field.curve is not curve:
            msg = "the CurveLengthScale table was built for another curve"
            raise InvalidCurveError(msg)
        return field
    return CurveLengthScale(curve, field)


def _span(curve: Curve, s_start: float, s_end: float | None) -> tuple[float, float]:
    s_end = curve.length if s_end is None else float(s_end)
    s_start = float(s_start)
    if not (0.0 <= s_start < s_end <= curve.length * (1.0 + 1e-12)):
        msg = f"need 0 <= s_start < s_end <= {curve.length:.6g}, got {s_start:.6g}, {s_end:.6g}"
        raise InvalidCurveError(msg)
    return s_start, min(s_end, curve.length)


def initial_placement(curve: Curve, field, s_start: float = 0.0, s_end=None) -> np.ndarray:
    """March along the curve with step LS(previous point) (paper §3.2).

    From ``s_start`` each new point lies one LS (at the previous point) further,
    until the remaining distance is within the LS at ``s_end`` (or the next step
    would pass it); then ``s_end`` is placed.  This fixes N >= 1.  One change
    from the paper: when the last interval would be shorter than half the LS
    at the end, the last marched point is dropped, so no curve edge starts as
    a sliver.

    Parameters
    ----------
    curve : Curve
    field : callable or CurveLengthScale
        (k, 2) points -> (k,) LS; a table already built for ``curve`` is reused.
    s_start, s_end : float
        The piece of the curve to place points on (default: all of it).

    Returns
    -------
    (N + 1,) ndarray of float64, ascending, from ``s_start`` to ``s_end``.

    Examples
    --------
    >>> c = Curve([[0, 0], [1.2, 0]], kind="polyline")
    >>> initial_placement(c, lambda p: np.full(len(p), 0.25)).round(12).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0, 1.2]
    """
    table = _table(curve, field)
    a, b = _span(curve, s_start, s_end)
    ls_end = table.at(b)
    out = _march(table, a, b, ls_end)
    if len(out) > 1 and b - out[-1] < 0.5 * ls_end:
        # A last interval under half a length scale would be a sliver that
        # Gauss-Seidel (whose 1 % rule loosens as N grows) barely spreads:
        # merge it into the previous one, which is then 1 to 1.5 LS long.
        out.pop()
    out.append(b)
    return np.array(out)


def _march(table: CurveLengthScale, a: float, b: float, ls_end: float) -> list:
    """The points of :func:`initial_placement` before its end: from ``a`` on, steps
    of LS at the previous point while more than ``ls_end`` is left, none past ``b``.

    The LS is :meth:`CurveLengthScale.at`, written out: the march only moves
    forwards, so the table row is searched from the previous one, among the
    next ``_MARCH_ROWS`` first (a step spans some 32 rows).
    """
    sl, ll = table._s_view, table._ls_view
    n = len(sl)
    last, first_ls, last_ls = n - 1, ll[0], ll[n - 1]
    bisect_right = bisect.bisect_right
    # The guard only stops a runaway loop: ``_march_limit``, from ∫ ds / LS.
    # Until the march reaches a lower bound of it (from the largest LS) the
    # integral, a pass over the whole table, is not needed.
    limit, exact_limit = _march_limit_below(table, a, b), False
    out, cur, row = [a], a, 0
    while b - cur > ls_end * (1.0 + 1e-9):
        hi = row + _MARCH_ROWS
        if hi < n:
            i = bisect_right(sl, cur, row, hi) - 1
            if i == hi - 1:  # maybe further on
                i = bisect_right(sl, cur, i) - 1
        else:
            i = bisect_right(sl, cur, row) - 1
        if 0 <= i < last:
            s0, l0 = sl[i], ll[i]
            nxt = cur + (l0 + (cur - s0) / (sl[i + 1] - s0) * (ll[i + 1] - l0))
            row = i
        else:
            nxt = cur + (first_ls if i < 0 else last_ls)
        if nxt >= b:
            break
        if len(out) > limit:
            if not exact_limit:
                limit, exact_limit = _march_limit(table, a, b), True
            if len(out) > limit:
                break
        out.append(nxt)
        cur = nxt
    return out


def _march_limit(table: CurveLengthScale, a: float, b: float) -> int:
    """The guard of :func:`initial_placement` on ``[a, b]``: 4 ∫ ds / LS + 16 points."""
    return 4 * int(float(table.integral(b) - table.integral(a))) + 16


def _march_limit_below(table: CurveLengthScale, a: float, b: float) -> int:
    """A lower bound of :func:`_march_limit` without the integral.

    Every trapezoid of the integral is at least its width over the largest
    LS, so ∫ ds / LS >= (b - a) / max LS; one less than that absorbs the
    rounding of the cumulative sums (far below 1).
    """
    below = (b - a) / float(np.max(table.ls))
    return 4 * max(int(below) - 1, 0) + 16


def gauss_seidel(
    curve: Curve, field, s, tol: float = 0.01, max_sweeps: int = 10_000
) -> tuple[np.ndarray, int]:
    """Equidistribute LS along the points ``s`` by Gauss–Seidel on eq. (4).

    Interior points are updated in order with
    ``s_i <- (LS_l * s_{i+1} + LS_r * s_{i-1}) / (LS_l + LS_r)``, where LS_l and
    LS_r are the LS at the midpoints of the intervals left and right of s_i
    (the left one from the already updated s_{i-1}); the ends stay fixed.  A
    sweep ends the iteration when ``sum |Δs_i| / (s[-1] - s[0]) < tol``.

    Returns
    -------
    s : ndarray
        The new positions (a new array).
    sweeps : int
        Sweeps done (the converged sweep included); ``max_sweeps`` if capped.

    Examples
    --------
    >>> c = Curve([[0, 0], [1, 0]], kind="polyline")
    >>> s, n = gauss_seidel(c, lambda p: np.ones(len(p)), [0.0, 0.1, 0.2, 1.0], tol=1e-9)
    >>> s.round(6).tolist()
    [0.0, 0.333333, 0.666667, 1.0]
    """
    x = np.asarray(s, dtype=np.float64).ravel()
    if len(x) < 2 or not np.all(np.diff(x) > 0.0):
        msg = f"s must hold at least 2 strictly increasing arc lengths, got {len(x)} values"
        raise InvalidCurveError(msg)
    if len(x) == 2 or max_sweeps <= 0:
        return x.copy(), 0
    table = _table(curve, field)
    span = float(x[-1] - x[0])
    for sweep in range(1, max_sweeps + 1):
        x, moved = _sweep(table, x)
        x = np.array(x)
        if moved / span < tol:
            return x, sweep
    return x, max_sweeps


def _sweep(table: CurveLengthScale, x: np.ndarray) -> tuple[list, float]:
    """One Gauss–Seidel sweep over the interior of ``x``: the new positions and
    the total movement.

    The interval right of ``x[i]`` is not updated before ``x[i]`` is, so its
    LS comes from the positions at the start of the sweep: all at once.  The
    one left of it has moved only with ``x[i - 1]``: the LS there is
    :meth:`CurveLengthScale.at` at its midpoint, written out (this loop is the
    hot one), with the table row of the midpoint at the start of the sweep
    tried first; its ends and differences are gathered for all points at once
    (the same numbers the loop would compute), and the table is searched only
    when the midpoint has left that row.
    """
    mids = 0.5 * (x[:-1] + x[1:])
    rows = table.rows(mids)
    right_ls = table.values(mids[1:], rows[1:])
    s, ls = table.s, table.ls
    last = len(s) - 1
    k = rows[:-1]
    inner = (k >= 0) & (k < last)
    k = np.where(inner, k, 0)
    s0, l0 = s[k], ls[k]
    s1 = np.where(inner, s[k + 1], -np.inf)  # no midpoint is in a row off the table
    ds, dl = s[k + 1] - s0, ls[k + 1] - l0
    sl, ll = table._s_view, table._ls_view
    bisect_right = bisect.bisect_right
    xs = x.tolist()
    out = [xs[0]]
    append = out.append
    moved = 0.0
    left = xs[0]
    for xi, right, a, b, la, da, db, ls_r, row in zip(
        xs[1:-1],
        xs[2:],
        s0.tolist(),
        s1.tolist(),
        l0.tolist(),
        ds.tolist(),
        dl.tolist(),
        right_ls.tolist(),
        k.tolist(),
        strict=True,
    ):
        m = 0.5 * (left + xi)
        if a <= m < b:
            ls_l = la + (m - a) / da * db
        else:
            # The midpoint moves by half of x[i - 1]'s step: a few rows at most.
            lo, hi = max(row - _SWEEP_ROWS, 0), min(row + _SWEEP_ROWS, last + 1)
            j = bisect_right(sl, m, lo, hi) - 1
            if j < lo or j >= hi - 1:  # maybe outside those rows
                j = bisect_right(sl, m) - 1
            if 0 <= j < last:
                a, la = sl[j], ll[j]
                ls_l = la + (m - a) / (sl[j + 1] - a) * (ll[j + 1] - la)
            else:
                ls_l = ll[0] if j < 0 else ll[last]
        new = (ls_l * right + ls_r * left) / (ls_l + ls_r)
        moved += abs(new - xi)
        append(new)
        left = new
    append(xs[-1])
    return out, moved


def exact(curve: Curve, field, n: int, s_start: float = 0.0, s_end=None) -> np.ndarray:
    """``n`` intervals with equal increments of the integral of ``ds / LS``.

    This is what Gauss–Seidel converges to; the integral is the cumulative
    trapezoid rule on the fine table, inverted by linear interpolation.

    Returns
    -------
    (n + 1,) ndarray of float64 from ``s_start`` to ``s_end``.

    Examples
    --------
    >>> c = Curve([[0, 0], [3, 0]], kind="polyline")
    >>> exact(c, lambda p: np.ones(len(p)), 3).round(12).tolist()
    [0.0, 1.0, 2.0, 3.0]
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        msg = f"n must be an integer >= 1, got {n!r}"
        raise InvalidOptionError(msg)
    table = _table(curve, field)
    a, b = _span(curve, s_start, s_end)
    ia, ib = table.integral(a), table.integral(b)
    s = table.inverse_integral(np.linspace(ia, ib, int(n) + 1))
    s[0], s[-1] = a, b
    return s


def place_curve_points(
    curve: Curve,
    field,
    method: str = "gauss-seidel",
    tol: float = 0.01,
    max_sweeps: int = 10_000,
    max_chord_error: float = 0.0,
    spacing_cap: Callable | None = None,
) -> PlacementResult:
    """Initial placement then equidistribution, piece by piece between corners.

    Every ``curve.corner_s`` stays a vertex: each piece between consecutive
    corners is placed and equidistributed on its own.  A closed curve runs from
    0 to ``length`` (its start is a fixed vertex) and, if the march gives fewer
    than 3 intervals, gets 3 (equal in ``ds / LS``); see :class:`PlacementResult`
    for how its end is returned.

    Parameters
    ----------
    curve : Curve
    field : callable or CurveLengthScale
    method : {"gauss-seidel", "exact"}, default: "gauss-seidel"
    tol : float, default: 0.01
        Gauss–Seidel stopping tolerance (relative total movement per sweep).
    max_sweeps : int, default: 10000
    max_chord_error : float, default: 0.0
        When positive, the LS is capped where a chord would deviate from the
        curve by more than this many LS (:func:`chord_capped`); the capped
        table is returned as ``spacing``.  0: the paper's spacing.
    spacing_cap : callable, optional
        A further cap on the spacing, arc lengths -> spacing (the close
        approaches of :func:`.closeapproach.close_approach_caps`); the LS is
        the smaller of both, and the capped table is returned as ``spacing``.
        Gauss-Seidel then starts from the exact positions (:func:`exact`),
        not from the march.

    Examples
    --------
    >>> c = Curve([[0, 0], [1, 0], [1, 1]], kind="polyline")
    >>> r = place_curve_points(c, lambda p: np.full(len(p), 0.3), method="exact")
    >>> r.s_final.round(6).tolist(), r.corner_index.tolist()
    ([0.0, 0.333333, 0.666667, 1.0, 1.333333, 1.666667, 2.0], [0, 3, 6])
    """
    if method not in METHODS:
        msg = f"method must be one of {METHODS}, got {method!r}"
        raise InvalidOptionError(msg)
    table = _table(curve, field)
    capped = None
    if max_chord_error > 0.0 or spacing_cap is not None:
        table = capped = capped_table(table, field, max_chord_error, spacing_cap)
    bounds = curve.corner_s.tolist()
    if curve.closed:
        bounds.append(curve.length)
    init, final, sweeps, n_int = [], [], [], []
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        s0 = initial_placement(curve, table, a, b)
        if curve.closed and len(bounds) == 2 and len(s0) - 1 < _MIN_CLOSED_INTERVALS:
            s0 = exact(curve, table, _MIN_CLOSED_INTERVALS, a, b)
        if method == "exact":
            s1, k = exact(curve, table, len(s0) - 1, a, b), 0
        elif spacing_cap is not None:
            # A close approach grades the spacing down to a fraction of LS, over
            # hundreds of points: from the march Gauss-Seidel would take
            # thousands of sweeps, so it starts from the exact positions.
            start = exact(curve, table, len(s0) - 1, a, b)
            s1, k = gauss_seidel(curve, table, start, tol=tol, max_sweeps=max_sweeps)
        else:
            s1, k = gauss_seidel(curve, table, s0, tol=tol, max_sweeps=max_sweeps)
        # Consecutive pieces share their corner: keep it once.
        init.append(s0 if not init else s0[1:])
        final.append(s1 if not final else s1[1:])
        sweeps.append(k)
        n_int.append(len(s0) - 1)
    s_init, s_final = np.concatenate(init), np.concatenate(final)
    corner_index = np.concatenate([[0], np.cumsum(n_int)])
    if curve.closed:  # the end is the start again: return it once
        s_init, s_final, corner_index = s_init[:-1], s_final[:-1], corner_index[:-1]
    return PlacementResult(
        s_initial=s_init,
        s_final=s_final,
        sweeps=int(sum(sweeps)),
        piece_sweeps=tuple(sweeps),
        corner_index=corner_index.astype(np.int64),
        closed=curve.closed,
        spacing=capped,
    )


def interval_ratios(s: np.ndarray, ls: Callable) -> np.ndarray:
    """Each interval's length divided by the LS at its midpoint (1 = perfectly sized).

    Examples
    --------
    >>> interval_ratios(np.array([0.0, 1.0, 3.0]), lambda m: 2.0 * m).tolist()
    [1.0, 0.5]
    """
    s = np.asarray(s, dtype=np.float64)
    return np.diff(s) / ls(0.5 * (s[1:] + s[:-1]))


__all__ = [
    "METHODS",
    "CurveLengthScale",
    "PlacementResult",
    "capped_table",
    "chord_capped",
    "exact",
    "gauss_seidel",
    "initial_placement",
    "interval_ratios",
    "place_curve_points",
]
