"""The curve to insert: a parametric cubic spline or a polyline, addressed by arc length.

A :class:`Curve` is built from control points.  Internally it is a chain of
cubic pieces in the chord-length parameter ``t`` (a polyline is the special
case of straight pieces, where ``t`` *is* the arc length).  Everything public
is addressed by the arc length ``s`` in ``[0, length]``:

* ``t -> s`` is Gauss–Legendre quadrature of the speed ``|P'(t)|`` on
  *panels* (sub-intervals of the pieces, split until the rule is converged)
  with a cumulative table;
* ``s -> t`` is Newton's method on that integral, safeguarded by bisection,
  vectorised over the queries.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial.legendre import leggauss

from .errors import InvalidCurveError
from .predicates import orient2d_array

KINDS = ("spline", "polyline")

_GL_X, _GL_W = leggauss(10)
_MAX_TURN = np.pi / 24  # dense sampling: at most this tangent turn per segment
_MAX_SAMPLES_PER_PIECE = 64
_QUERY_CHUNK = 2048
_QUERY_BATCH = 16 * _QUERY_CHUNK  # queries searched and refined together
_FEW_SEGMENTS = 128  # dense chains this short are searched without blocks
# Rows of the (rows, 10) quadrature temporaries computed at a time, so that they
# stay in cache (each row's weighted sum is a fixed-order sum over its nodes, so
# the blocking does not change its bits).
_SPEED_ROWS = 2048
_GUESS_NODES = 16  # sub-intervals per panel in the table of first guesses for s -> t
_GUESS_ROWS = 8192  # queries per block of first guesses
# xy() remembers its last two results for queries of at most this many arc
# lengths: the placement and the insertion evaluate the same curve points.
_RECENT_MAX = 1 << 14


class Curve:
    """A planar curve through control points, parameterised by arc length.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
        Control points (a z column is dropped).  Consecutive duplicates are
        dropped.
    kind : {"spline", "polyline"}, default: "spline"
        ``"spline"``: parametric cubic interpolating spline in the chord-length
        parameter, not-a-knot end conditions when open, periodic when closed.
        ``"polyline"``: straight pieces; every control point is a corner.
    closed : bool or None, default: None
        ``None`` means closed if and only if the first and last points coincide.
        The duplicate end point of a closed curve is dropped internally.

    Raises
    ------
    InvalidCurveError
        Non-finite coordinates, fewer than 2 distinct points (3 when closed) or
        a wrong shape.

    Examples
    --------
    >>> c = Curve([[0, 0], [1, 0], [1, 1]], kind="polyline")
    >>> c.length, c.corner_s.tolist()
    (2.0, [0.0, 1.0, 2.0])
    >>> c.xy([0.5, 1.5]).tolist()
    [[0.5, 0.0], [1.0, 0.5]]
    """

    def __init__(self, points, kind: str = "spline", closed: bool | None = None) -> None:
        if kind not in KINDS:
            msg = f"curve kind must be one of {KINDS}, got {kind!r}"
            raise InvalidCurveError(msg)
        pts, closed = _clean_points(points, closed)
        if kind == "polyline":
            pts = _drop_straight_points(pts, closed)
        self._kind = kind
        self._closed = closed
        self._pts = pts
        ends = np.vstack([pts, pts[:1]]) if closed else pts
        self._ends = ends  # piece j runs from ends[j] to ends[j + 1]
        h = np.sqrt(np.sum(np.diff(ends, axis=0) ** 2, axis=1))
        self._h = h
        self._t = np.concatenate([[0.0], np.cumsum(h)])
        if kind == "polyline":
            self._coef = _polyline_coefficients(ends, h)
        else:
            self._coef = _spline_coefficients(ends, h, closed)
        # The coefficients per coordinate as contiguous 1-d arrays (gathering
        # from them is much cheaper than from (m, 2) rows), with 2c next to c:
        # the derivatives use 2c, exactly twice c.
        a, b, c, d = self._coef
        self._cols = tuple(
            np.ascontiguousarray(v[:, k]) for v in (a, b, c, 2.0 * c, d) for k in (0, 1)
        )
        self._build_panels()
        self._dense_cache = None
        self._dense_sag = None
        self._recent = (None, None)  # the last two xy() queries and their results

    # ------------------------------------------------------------ properties
    @property
    def kind(self) -> str:
        return self._kind

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def length(self) -> float:
        """Arc length of the whole curve (the closing piece included)."""
        return float(self._S[-1])

    @property
    def control_points(self) -> np.ndarray:
        """The distinct control points, (n, 2); a closed curve's end point is not repeated."""
        return self._pts.copy()

    @property
    def control_s(self) -> np.ndarray:
        """Arc length at each control point (and at ``length`` for the closing point)."""
        return self._knot_s.copy()

    @property
    def corner_s(self) -> np.ndarray:
        """Arc lengths of the points that must become curve vertices, ascending.

        A polyline: every control point (both ends included when open).  A
        spline: its two ends, or just ``[0.0]`` when closed.
        """
        if self._kind == "polyline":
            return self._knot_s[:-1].copy() if self._closed else self._knot_s.copy()
        return np.array([0.0]) if self._closed else np.array([0.0, self.length])

    @property
    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact bounding box ``(lo, hi)``, two (2,) arrays, of the curve (not of its polygon).

        Examples
        --------
        >>> lo, hi = Curve([[0, 0], [1, 1], [2, 1], [3, 0]]).bbox
        >>> lo.tolist(), bool(hi[1] > 1.0)  # the spline overshoots its middle points
        ([0.0, 0.0], True)
        """
        _, b, c, d = self._coef
        cand = [self._ends]
        for k in range(2):  # roots of each coordinate's derivative b + 2cu + 3du^2
            for u in _quadratic_roots(3.0 * d[:, k], 2.0 * c[:, k], b[:, k]):
                ok = (u > 0.0) & (u < self._h)
                cand.append(self._eval(np.flatnonzero(ok), u[ok]))
        allp = np.vstack(cand)
        return allp.min(axis=0), allp.max(axis=0)

    def __repr__(self) -> str:
        return (
            f"Curve(kind={self._kind!r}, closed={self._closed}, "
            f"n_points={len(self._pts)}, length={self.length:.6g})"
        )

    # ------------------------------------------------------- piece evaluation
    def _eval(self, j, u) -> np.ndarray:
        a, b, c, d = self._coef
        u = np.asarray(u)[:, None]
        if self._kind == "polyline":
            # Convex combination: exact at both ends of a piece; a coordinate
            # the piece keeps (an axis-parallel piece) stays exact all along,
            # where (1 - w) a + w a may round off it by an ulp.
            w = u / self._h[j][:, None]
            a, b = self._ends[j], self._ends[j + 1]
            return np.where(a == b, a, (1.0 - w) * a + w * b)
        return a[j] + u * (b[j] + u * (c[j] + u * d[j]))

    def _points(self, j, u) -> np.ndarray:
        """:meth:`_eval`, on a spline per coordinate (the same operations, faster)."""
        if self._kind == "polyline":
            return self._eval(j, u)
        ax, ay, bx, by, cx, cy = self._cols[:6]
        out = np.empty((len(u), 2))
        out[:, 0] = ax[j] + u * (bx[j] + u * (cx[j] + u * self._cols[8][j]))
        out[:, 1] = ay[j] + u * (by[j] + u * (cy[j] + u * self._cols[9][j]))
        return out

    def _deriv(self, j, u) -> np.ndarray:
        _, b, c, d = self._coef
        u = np.asarray(u)[:, None]
        return b[j] + u * (2.0 * c[j] + 3.0 * u * d[j])

    def _deriv2(self, j, u) -> np.ndarray:
        _, _, c, d = self._coef
        return 2.0 * c[j] + 6.0 * np.asarray(u)[:, None] * d[j]

    def _speed_integral(self, j, u0, u1, end_speed: bool = False):
        """Gauss–Legendre approximation of the arc length of piece j over [u0, u1].

        With ``end_speed`` also ``|P'(u1)|`` (as :meth:`_deriv` gives it), which
        Newton's method needs next to it: ``(integral, speed)``.
        """
        half = 0.5 * (u1 - u0)
        mid = 0.5 * (u0 + u1)
        n, nodes = len(half), len(_GL_X)
        total = np.empty(n)
        end = np.empty(n) if end_speed else None
        # The speed at u1 is one more "node" (an extra column, set to u1).
        x = np.append(_GL_X, 0.0) if end_speed else _GL_X
        cols = len(x)
        # Work arrays reused by every block (fresh large ones cost page faults).
        work = [np.empty(min(n, _SPEED_ROWS) * cols) for _ in range(3)]
        names = (2, 6, 8, 3, 7, 9)  # the columns of b, 2c, d for x, then for y
        for lo, hi, piece in _blocks(j):
            if piece >= 0:  # one piece: its coefficients are scalars, nothing to gather
                coef = [self._cols[k][piece] for k in names]
            else:
                coef = [self._cols[k][j[lo:hi]] for k in names]
            # A row per node, so that numpy's loops run along the queries.
            u, u3, px = (w[: (hi - lo) * cols].reshape(cols, hi - lo) for w in work)
            np.multiply(x[:, None], half[lo:hi], out=u)
            u += mid[lo:hi]
            if end_speed:
                u[nodes] = u1[lo:hi]
            res = _speeds(u, *coef, u3, px, out=px)
            # The weighted sum node by node, in a fixed order: a BLAS product
            # would round each row differently with its batch, its place in
            # the call and the library's thread count (and stall when the
            # other core is busy); this way a point is the same on every machine.
            acc = np.multiply(res[0], _GL_W[0], out=total[lo:hi])
            for k in range(1, nodes):
                acc += res[k] * _GL_W[k]
            if end_speed:
                end[lo:hi] = res[nodes]
        total *= half
        return (total, end) if end_speed else total

    def _geometry(self, j, u) -> tuple[np.ndarray, ...]:
        """P, P' and P'' of pieces j at local u, per coordinate: six (k,) arrays.

        The same operations as :meth:`_eval`, :meth:`_deriv` and
        :meth:`_deriv2` (spline pieces), with one gather of the coefficients.
        """
        ax, ay, bx, by, cx, cy, cx2, cy2, dx, dy = (v[j] for v in self._cols)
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

    def _build_panels(self) -> None:
        """Split the pieces into panels on which the quadrature rule has converged."""
        m = len(self._h)
        piece, ua, ub = np.arange(m), np.zeros(m), self._h.copy()
        if self._kind == "polyline":  # t is the arc length: no quadrature at all
            lens = self._h
        else:
            for _ in range(40):
                whole = self._speed_integral(piece, ua, ub)
                mid = 0.5 * (ua + ub)
                halves = self._speed_integral(piece, ua, mid) + self._speed_integral(piece, mid, ub)
                # Relative accuracy, plus an absolute floor: near a cusp the speed
                # is computed with cancellation and no rule gets below roundoff.
                bad = np.abs(whole - halves) > 1e-14 * halves + 1e-15 * self._h[piece]
                if not bad.any() or len(piece) > 64 * m + 1024:
                    break
                # Replace each bad panel by its two halves, keeping the panels in order.
                piece = np.concatenate([piece, piece[bad]])
                ub = np.concatenate([np.where(bad, mid, ub), ub[bad]])
                ua = np.concatenate([ua, mid[bad]])
                order = np.lexsort((ua, piece))
                piece, ua, ub = piece[order], ua[order], ub[order]
            lens = self._speed_integral(piece, ua, ub)
        self._p_piece, self._p_ua, self._p_ub = piece, ua, ub
        self._p_t0 = self._t[piece] + ua  # global parameter where each panel starts
        if self._kind == "polyline":
            self._S = self._t  # exact: the corners keep their chord sums bit for bit
        else:
            self._S = np.concatenate([[0.0], np.cumsum(lens)])
        first = np.flatnonzero(ua == 0.0)  # first panel of each piece
        self._knot_s = np.concatenate([self._S[first], self._S[-1:]])
        if self._kind == "spline":
            self._build_guess_table()

    def _build_guess_table(self) -> None:
        """(s, u, speed) at equally spaced parameters in every panel, for Newton's first guess."""
        npan, k = len(self._p_piece), _GUESS_NODES
        frac = np.linspace(0.0, 1.0, k + 1)
        j = np.repeat(self._p_piece, k + 1)
        ua = np.repeat(self._p_ua, k + 1)
        u = ua + np.tile(frac, npan) * np.repeat(self._p_ub - self._p_ua, k + 1)
        self._g_u = u
        self._g_s = np.repeat(self._S[:-1], k + 1) + self._speed_integral(j, ua, u)
        self._g_s[k :: k + 1] = self._S[1:]  # panel ends exactly as in the table
        self._g_sp = np.sqrt(np.sum(self._deriv(j, u) ** 2, axis=1))

    # ---------------------------------------------------- s <-> (piece, u)
    def _wrap_s(self, s) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        if s.ndim != 1 or not np.all(np.isfinite(s)):
            msg = f"arc lengths must be a finite 1-D array, got shape {s.shape}"
            raise InvalidCurveError(msg)
        if self._closed:
            return np.mod(s, self.length)
        return np.clip(s, 0.0, self.length)

    def _s_to_piece(self, s, wrapped: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Piece index and local parameter of arc lengths s (wrapped or clipped).

        ``wrapped``: ``s`` comes from :meth:`_wrap_s` already (clipping again
        would change nothing; the modulo may, at the end of a closed curve).
        """
        if not wrapped:
            s = self._wrap_s(s)
        elif self._closed:
            s = np.mod(s, self.length)
        return self._locate_s(s)

    def _locate_s(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_s_to_piece` of arc lengths already in ``[0, length)`` (closed) or
        ``[0, length]`` (open): there wrapping them would change nothing."""
        npan = len(self._p_piece)
        p = np.clip(np.searchsorted(self._S, s, side="right") - 1, 0, npan - 1)
        j = self._p_piece[p]
        if self._kind == "polyline":
            return j, np.clip(s - self._S[p], 0.0, self._h[j])
        start, hi = self._p_ua[p], self._p_ub[p]  # (new arrays: the bracket starts as them)
        r = s - self._S[p]
        lo, width = start, hi - start
        u = self._guess_u(p, s)
        eps = 4e-16 * max(float(self._t[-1]), 1e-300)
        ftol = 4e-16 * max(self.length, 1e-300)
        act = None  # all rows on the first pass: no gathers
        for _ in range(80):  # Newton, bisection when a step leaves the bracket
            if act is None:
                ua, la, ha, wa = u, lo, hi, width
                f, sp = self._speed_integral(j, start, u, end_speed=True)
                f -= r
            else:
                if len(act) == 0:
                    break
                ua, la, ha, wa = u[act], lo[act], hi[act], width[act]
                f, sp = self._speed_integral(j[act], start[act], ua, end_speed=True)
                f -= r[act]
            neg = f < 0.0
            la = np.where(neg, ua, la)
            ha = np.where(neg, ha, ua)
            with np.errstate(divide="ignore", invalid="ignore"):
                un = ua - f / sp
            bad = ~((un >= la) & (un <= ha))  # a step out of the bracket, or not finite
            un = np.where(bad, 0.5 * (la + ha), un)
            step = np.abs(un - ua)
            # A Newton step below 1e-10 of the panel leaves an error below ~1e-20 of it.
            small = ~bad & (step <= 1e-10 * wa)
            fok = np.abs(f) <= ftol
            done = fok | small | (step <= eps) | (ha - la <= eps)
            new_u = np.where(fok, ua, un)
            if act is None:
                lo, hi, u = la, ha, new_u
                act = np.flatnonzero(~done)
            else:
                lo[act], hi[act], u[act] = la, ha, new_u
                act = act[~done]
        return j, u

    def _guess_u(self, p, s) -> np.ndarray:
        """Cubic Hermite guess of u(s) from the guess table (slopes du/ds = 1/speed)."""
        if len(s) > _GUESS_ROWS:  # in blocks: its many temporaries then stay in cache
            return np.concatenate(
                [
                    self._guess_u(p[lo : lo + _GUESS_ROWS], s[lo : lo + _GUESS_ROWS])
                    for lo in range(0, len(s), _GUESS_ROWS)
                ]
            )
        k = np.searchsorted(self._g_s, s, side="right") - 1
        first = p * (_GUESS_NODES + 1)
        k = np.clip(k, first, first + (_GUESS_NODES - 1))
        s0, s1 = self._g_s[k], self._g_s[k + 1]
        u0, u1 = self._g_u[k], self._g_u[k + 1]
        ds = s1 - s0
        x = np.clip((s - s0) / np.where(ds > 0, ds, 1.0), 0.0, 1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            m0, m1 = ds / self._g_sp[k], ds / self._g_sp[k + 1]
        # The Hermite basis (1 + 2x)(1 - x)^2, x(1 - x)^2, x^2(3 - 2x), x^2(x - 1),
        # with the common factors computed once.
        w, xx = (1 - x) ** 2, x * x
        u = (1 + 2 * x) * w * u0 + x * w * m0 + xx * (3 - 2 * x) * u1 + xx * (x - 1) * m1
        bad = ~(np.isfinite(u) & (u >= u0) & (u <= u1))
        if bad.any():  # (rare) linear in the sub-interval instead
            u[bad] = u0[bad] + (u1[bad] - u0[bad]) * x[bad]
        return u

    def _t_to_s(self, t) -> np.ndarray:
        """Arc length at global parameters t (already inside [0, T])."""
        p = np.clip(np.searchsorted(self._p_t0, t, side="right") - 1, 0, len(self._p_piece) - 1)
        j = self._p_piece[p]
        u = t - self._t[j]
        if self._kind == "polyline":
            return self._S[p] + (t - self._p_t0[p])
        return self._S[p] + self._speed_integral(j, self._p_ua[p], u)

    def _t_to_piece(self, t) -> tuple[np.ndarray, np.ndarray]:
        T = self._t[-1]
        t = np.mod(t, T) if self._closed else np.clip(t, 0.0, T)
        j = np.clip(np.searchsorted(self._t, t, side="right") - 1, 0, len(self._h) - 1)
        return j, np.clip(t - self._t[j], 0.0, self._h[j])

    # ------------------------------------------------------------ public API
    def xy(self, s) -> np.ndarray:
        """Points at arc lengths ``s``; (k, 2).

        ``s`` is clipped to ``[0, length]`` on an open curve and taken modulo
        ``length`` on a closed one.

        Examples
        --------
        >>> c = Curve([[0, 0.5], [0.3, 0.4], [0.7, 0.6], [1, 0.5]])
        >>> c.xy([0.0, c.length]).tolist()
        [[0.0, 0.5], [1.0, 0.5]]
        """
        q = np.atleast_1d(np.asarray(s, dtype=np.float64))
        for entry in self._recent:
            if entry is not None and _same_bits(entry[0], q):
                return entry[1].copy()
        w = self._wrap_s(q)
        out = self._xy_wrapped(self._s_to_piece(w, wrapped=True), w)
        if q.ndim == 1 and len(q) <= _RECENT_MAX:
            # (One assignment of a new tuple: a concurrent reader sees either.)
            self._recent = ((q.copy(), out.copy()), self._recent[0])
        return out

    def _xy_wrapped(self, piece_u, s: np.ndarray) -> np.ndarray:
        """The points at ``(piece, u)`` of the wrapped arc lengths ``s``."""
        out = self._points(*piece_u)
        if not self._closed:  # make the end exact despite the Horner rounding
            out[s >= self.length] = self._ends[-1]
        return out

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at arc lengths ``s``; (k, 2).

        At a polyline corner the tangent of the piece that starts there is
        returned (of the last piece at the end of an open polyline).

        Examples
        --------
        >>> Curve([[0, 0], [2, 0], [2, 1]], kind="polyline").tangent([1.0, 2.0]).tolist()
        [[1.0, 0.0], [0.0, 1.0]]
        """
        j, u = self._s_to_piece(s)
        d = self._deriv(j, u)
        n = np.sqrt(np.sum(d * d, axis=1))
        flat = n <= 1e-14 * max(self.length, 1e-300)
        if flat.any():  # a cusp: the second derivative gives the direction
            d[flat] = self._deriv2(j[flat], u[flat])
            n[flat] = np.sqrt(np.sum(d[flat] ** 2, axis=1))
        return d / n[:, None]

    def polyline(self, max_spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Dense sampling: arc lengths and points, ``corner_s`` always included.

        Each piece between consecutive corners is cut into equal arc-length
        steps no longer than ``max_spacing``.  The last sample is the end of the
        curve (``length``); on a closed curve its point repeats the first one.

        Examples
        --------
        >>> s, p = Curve([[0, 0], [1, 0], [1, 3]], kind="polyline").polyline(1.0)
        >>> s.tolist()
        [0.0, 1.0, 2.0, 3.0, 4.0]
        """
        if not (np.isfinite(max_spacing) and max_spacing > 0):
            msg = f"max_spacing must be a positive number, got {max_spacing!r}"
            raise InvalidCurveError(msg)
        bounds = np.concatenate([self.corner_s, [self.length]]) if self._closed else self.corner_s
        a, b = bounds[:-1], bounds[1:]
        n = np.maximum(1, np.ceil((b - a) / max_spacing)).astype(np.int64)
        first = np.cumsum(n) - n
        k = np.arange(int(n.sum())) - np.repeat(first, n)
        s = np.repeat(a, n) + k * np.repeat((b - a) / n, n)
        s = np.concatenate([s, [self.length]])
        # As xy(s), without its checks: these s are finite and >= 0, so one
        # modulo (closed) or clip (open) puts them where _locate_s wants them.
        w = np.mod(s, self.length) if self._closed else np.clip(s, 0.0, self.length)
        return s, self._xy_wrapped(self._locate_s(w), w)

    # ------------------------------------------------------- dense sampling
    def turn_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths and points of a sampling that follows the curvature.

        The tangent turns by at most 7.5 degrees between samples (up to 64
        samples per spline piece; a polyline's samples are its corners), so
        the chords stay close to the curve even round tight bends.

        Examples
        --------
        >>> s, p = Curve([[0, 0], [1, 0], [1, 1]], kind="polyline").turn_samples()
        >>> s.tolist(), p.tolist()
        ([0.0, 1.0, 2.0], [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
        """
        t, xy = self._dense()
        return self._t_to_s(t), xy.copy()

    def _dense(self) -> tuple[np.ndarray, np.ndarray]:
        """Global parameters and points of a dense sampling (segments of the curve)."""
        if self._dense_cache is None:
            if self._kind == "polyline":
                t = self._t.copy()
                xy = self._ends.copy()
            else:
                k = self._samples_per_piece()
                j = np.repeat(np.arange(len(self._h)), k)
                frac = np.arange(len(j)) - np.repeat(np.cumsum(k) - k, k)
                u = frac / k[j] * self._h[j]
                t = np.concatenate([self._t[j] + u, self._t[-1:]])
                xy = np.vstack([self._eval(j, u), self._ends[-1:]])
            self._dense_cache = (t, xy)
        return self._dense_cache

    def _samples_per_piece(self) -> np.ndarray:
        """Segments per spline piece so that the tangent turns at most ``_MAX_TURN`` on each."""
        m, probe = len(self._h), 16
        j = np.repeat(np.arange(m), probe + 1)
        u = np.tile(np.linspace(0.0, 1.0, probe + 1), m) * self._h[j]
        d = self._deriv(j, u).reshape(m, probe + 1, 2)
        ang = np.arctan2(d[..., 1], d[..., 0])
        turn = np.abs(np.angle(np.exp(1j * np.diff(ang, axis=1)))).sum(axis=1)
        return np.clip(np.ceil(turn / _MAX_TURN), 2, _MAX_SAMPLES_PER_PIECE).astype(np.int64)

    def closest(self, pts) -> tuple[np.ndarray, np.ndarray]:
        """Closest point on the curve of each query point: ``(s, dist)``, both (k,).

        The nearest segment of a dense sampling is found through blocks of
        segments with bounding boxes (so the cost is about k·sqrt(segments));
        on a spline the parameter is then refined by safeguarded Newton on
        ``(P(t) - q)·P'(t) = 0`` around that segment.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
        >>> s, d = c.closest([[0.5, 1.0], [3.0, 0.0]])
        >>> s.tolist(), d.tolist()
        ([0.5, 2.0], [1.0, 1.0])
        """
        q = _as_points(pts, "query points")
        s = np.empty(len(q))
        dist = np.empty(len(q))
        for lo in range(0, len(q), _QUERY_BATCH):
            sl = slice(lo, lo + _QUERY_BATCH)
            s[sl], dist[sl] = self._closest_chunk(q[sl])
        return s, dist

    def closest_between(self, pts, s_lo: float, s_hi: float) -> tuple[np.ndarray, np.ndarray]:
        """Closest point on the part of the curve from arc length ``s_lo`` to ``s_hi``.

        As :meth:`closest`, but only points of that part count.  On a closed
        curve the part may wrap through the start (``s_hi <= s_lo``).  The
        returned ``s`` is the curve's own arc length.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0], [2, 2]], kind="polyline")
        >>> s, d = c.closest_between([[2.5, 1.0], [3.0, 0.0]], 0.0, 1.5)
        >>> s.tolist(), d.round(6).tolist()
        ([1.5, 1.5], [1.414214, 1.5])
        """
        q = _as_points(pts, "query points")
        t_lo, t_hi = (float(v) for v in self._s_to_t(np.array([s_lo, s_hi], dtype=np.float64)))
        period = float(self._t[-1])
        if self._closed and t_hi <= t_lo:
            t_hi += period
        tseg, _ = self._dense()
        if self._closed:  # the samples of two turns, so that a wrapping part is covered
            tseg = np.concatenate([tseg, tseg[1:] + period])
        inner = tseg[(tseg > t_lo) & (tseg < t_hi)]
        t_sub = np.concatenate([[t_lo], inner, [t_hi]])
        dense = (t_sub, self._eval(*self._t_to_piece(t_sub)))
        s = np.empty(len(q))
        dist = np.empty(len(q))
        for lo in range(0, len(q), _QUERY_BATCH):
            sl = slice(lo, lo + _QUERY_BATCH)
            s[sl], dist[sl] = self._closest_chunk(q[sl], dense)
        return s, dist

    def _s_to_t(self, s) -> np.ndarray:
        """Global parameter at arc lengths ``s``."""
        j, u = self._s_to_piece(s)
        return self._t[j] + u

    def _closest_chunk(self, q: np.ndarray, dense=None) -> tuple[np.ndarray, np.ndarray]:
        # ``dense``: the samples of a part of the curve (an open chain) instead of all of it.
        tseg, pseg = self._dense() if dense is None else dense
        periodic = self._closed and dense is None
        seg, w, d2 = _nearest_segment(q, pseg)
        t0 = tseg[seg] + w * (tseg[seg + 1] - tseg[seg])
        if self._kind == "spline":
            qx, qy = q[:, 0].copy(), q[:, 1].copy()
            j, u = self._t_to_piece(t0)  # the chord's distance is not the curve's
            p = self._points(j, u)
            d2 = (p[:, 0] - qx) ** 2 + (p[:, 1] - qy) ** 2
            sag = self._dense_sagitta() if dense is None else self._sagitta(tseg)
            # Refine on the nearest segment and on each neighbour separately:
            # one dense segment turns little, so the distance is unimodal on
            # it, while a bracket spanning a sharp turn may hide the minimum.
            last = len(tseg) - 1
            for k in (-1, 0, 1):
                i = seg + k
                if periodic:
                    period = self._t[-1]
                    shift = np.where(i < 0, -period, np.where(i >= last, period, 0.0))
                    i = np.mod(i, last)
                    lo, hi = tseg[i] + shift, tseg[i + 1] + shift
                    ok = np.ones(len(q), dtype=bool)
                else:
                    ok = (i >= 0) & (i < last)
                    i = np.clip(i, 0, last - 1)
                    lo, hi = tseg[i], tseg[i + 1]
                if k != 0:
                    # A neighbour whose piece of curve (within a sagitta of its
                    # chord) is farther than the best point so far cannot win.
                    ok &= _may_be_nearer(qx, qy, pseg[i], pseg[i + 1], sag[i], d2)
                rows = np.flatnonzero(ok)
                lo, hi = lo[rows], hi[rows]
                t1, d2n = self._refine_closest(
                    qx[rows], qy[rows], np.clip(t0[rows], lo, hi), lo, hi
                )
                better = d2n < d2[rows]
                rows = rows[better]
                t0[rows], d2[rows] = t1[better], d2n[better]
        if self._closed:  # s in [0, length): the end of a closed curve is its start
            t0 = np.mod(t0, self._t[-1])
        # t -> s in the blocks of _QUERY_CHUNK queries the quadrature always saw
        # (its rounding depends on the rows it is given); the rest is per query.
        s = np.empty(len(t0))
        for lo in range(0, len(t0), _QUERY_CHUNK):
            s[lo : lo + _QUERY_CHUNK] = self._t_to_s(t0[lo : lo + _QUERY_CHUNK])
        return s, np.sqrt(d2)

    def _dense_sagitta(self) -> np.ndarray:
        """:meth:`_sagitta` of the dense sampling's segments (cached)."""
        if self._dense_sag is None:
            self._dense_sag = self._sagitta(self._dense()[0])
        return self._dense_sag

    def _sagitta(self, t: np.ndarray) -> np.ndarray:
        """Bound on the distance of the curve from each chord P(t[i])-P(t[i+1]); (len(t) - 1,).

        The chord is the linear interpolation of P in t, so it is off the
        curve by at most dt^2 / 8 max|P''|, and P'' is linear on a spline
        piece (each segment lies in one piece), so its largest norm is at an end.
        A little is added for the rounding of the points and of this bound.
        """
        ta, tb = t[:-1], t[1:]
        j, um = self._t_to_piece(0.5 * (ta + tb))
        half = 0.5 * (tb - ta)
        cx2, cy2, dx, dy = self._cols[6:]
        sec = []
        for uu in (um - half, um + half):
            sx, sy = cx2[j] + 6.0 * uu * dx[j], cy2[j] + 6.0 * uu * dy[j]
            sec.append(np.sqrt(sx * sx + sy * sy))
        mag = float(np.max(np.abs(self._ends))) + self.length
        return 1.01 * (tb - ta) ** 2 / 8.0 * np.maximum(sec[0], sec[1]) + 1e-12 * mag

    def _refine_closest(self, qx, qy, t0, lo, hi) -> tuple[np.ndarray, np.ndarray]:
        """Minimise |P(t) - q| on [lo, hi] (global t); returns (t, squared distance).

        Newton on g(t) = (P(t) - q)·P'(t), kept inside a shrinking sign-change
        bracket (bisection when a step leaves it); only unconverged rows iterate.
        """

        def g(t, x, y):
            px, py, d1x, d1y, d2x, d2y = self._geometry(*self._t_to_piece(t))
            rx, ry = px - x, py - y
            return rx * d1x + ry * d1y, (d1x * d1x + rx * d2x) + (d1y * d1y + ry * d2y), rx, ry

        glo, _, rxl, ryl = g(lo, qx, qy)
        ghi, _, rxh, ryh = g(hi, qx, qy)
        inner = (glo < 0.0) & (ghi > 0.0)  # a minimum strictly inside the bracket
        t = np.clip(t0, lo, hi)
        a, b = lo.copy(), hi.copy()
        eps = 4e-16 * self._t[-1]
        act = np.flatnonzero(inner)
        for _ in range(80):
            if len(act) == 0:
                break
            ta = t[act]
            gt, dg, _, _ = g(ta, qx[act], qy[act])
            neg = gt < 0.0
            aa = np.where(neg, ta, a[act])
            bb = np.where(neg, b[act], ta)
            with np.errstate(divide="ignore", invalid="ignore"):
                tn = ta - gt / dg
            bad = ~((tn >= aa) & (tn <= bb)) | ~np.isfinite(tn) | (dg <= 0.0)
            tn = np.where(bad, 0.5 * (aa + bb), tn)
            done = (gt == 0.0) | (np.abs(tn - ta) <= eps) | (bb - aa <= eps)
            a[act], b[act], t[act] = aa, bb, np.where(gt == 0.0, ta, tn)
            act = act[~done]
        _, _, rx, ry = g(t, qx, qy)
        d2 = rx * rx + ry * ry
        # Without a sign change the minimum is at an end of the bracket.
        dlo, dhi = rxl * rxl + ryl * ryl, rxh * rxh + ryh * ryh
        t_end = np.where(dlo <= dhi, lo, hi)
        d_end = np.minimum(dlo, dhi)
        use_end = ~inner | (d_end < d2)
        return np.where(use_end, t_end, t), np.where(use_end, d_end, d2)

    def self_intersects(self) -> bool:
        """Whether the curve meets itself (checked on the segments of a dense sampling).

        Examples
        --------
        >>> Curve([[0, 0], [1, 1], [1, 0], [0, 1]], kind="polyline").self_intersects()
        True
        >>> Curve([[0, 0], [1, 0], [1, 1]], kind="polyline").self_intersects()
        False
        """
        _, p = self._dense()
        return _segments_self_intersect(p, self._closed)


# ---------------------------------------------------------------- helpers
def _drop_straight_points(pts: np.ndarray, closed: bool) -> np.ndarray:
    """Polyline control points where the line does not turn are no corners.

    A VTK Line Source samples its segment at 1000 points; keeping them all
    as corners would put 1000 vertices on a line a few cells long.  A point
    is dropped when the turn there is below 1e-9 rad (and the line goes on
    forwards, not back).

    Examples
    --------
    >>> _drop_straight_points(np.array([[0.0, 0], [0.5, 0], [1, 0], [1, 1]]), False).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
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
    return pts[keep]


def _as_points(pts, what: str) -> np.ndarray:
    arr = np.asarray(pts, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] in (2, 3):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        msg = f"{what} must have shape (k, 2) or (k, 3), got {arr.shape}"
        raise InvalidCurveError(msg)
    return np.ascontiguousarray(arr[:, :2])


def _clean_points(points, closed) -> tuple[np.ndarray, bool]:
    """Validated distinct control points and the resolved ``closed`` flag."""
    pts = _as_points(points, "curve points")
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


def _polyline_coefficients(ends, h) -> tuple[np.ndarray, ...]:
    z = np.zeros((len(h), 2))
    return ends[:-1].copy(), (ends[1:] - ends[:-1]) / h[:, None], z, z.copy()


def _spline_coefficients(ends, h, closed) -> tuple[np.ndarray, ...]:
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
        moments[:] = _not_a_knot_moments(h, slope)
    a = ends[:-1].copy()
    b = slope - h[:, None] * (2.0 * moments[:-1] + moments[1:]) / 6.0
    c = 0.5 * moments[:-1]
    d = (moments[1:] - moments[:-1]) / (6.0 * h[:, None])
    return a, b, c, d


def _not_a_knot_moments(h: np.ndarray, slope: np.ndarray) -> np.ndarray:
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


def _quadratic_roots(a, b, c) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of a x^2 + b x + c (nan where none), stable formula, vectorised."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
        qq = -0.5 * (b + np.where(b >= 0.0, sq, -sq))
        small = np.abs(a) <= 1e-14 * (np.abs(b) + np.abs(c))
        r1 = np.where(small, -c / b, qq / a)
        r2 = np.where(small, np.nan, c / qq)
    return r1, r2


def _nearest_segment(q: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest segment p[i]-p[i+1] of each query: (segment, fraction along it, squared distance).

    Segments are grouped in blocks with bounding boxes; only blocks whose box
    is nearer than an upper bound of the distance (to the blocks' first points)
    are searched, a bounded number of (query, block) pairs at a time.  x and y
    are kept apart: numpy reductions over a length-2 axis are slow.
    """
    nseg = len(p) - 1
    if nseg <= _FEW_SEGMENTS and np.isfinite(q).all():
        return _nearest_of_few(q, p)
    if len(q) > _QUERY_CHUNK:  # the (query, block) arrays stay small
        parts = [
            _nearest_segment(q[lo : lo + _QUERY_CHUNK], p) for lo in range(0, len(q), _QUERY_CHUNK)
        ]
        return tuple(np.concatenate(v) for v in zip(*parts, strict=True))
    bs = max(8, int(np.ceil(np.sqrt(nseg) / 2.0)))
    nb = -(-nseg // bs)
    seg_of = np.minimum(np.arange(nb * bs), nseg - 1).reshape(nb, bs)  # pad with the last one
    ax, ay = p[seg_of, 0], p[seg_of, 1]
    ex, ey = p[seg_of + 1, 0] - ax, p[seg_of + 1, 1] - ay
    ee = ex * ex + ey * ey
    inv_ee = np.where(ee > 0.0, 1.0 / np.where(ee > 0.0, ee, 1.0), 0.0)
    lox, hix = np.minimum(ax, ax + ex).min(axis=1), np.maximum(ax, ax + ex).max(axis=1)
    loy, hiy = np.minimum(ay, ay + ey).min(axis=1), np.maximum(ay, ay + ey).max(axis=1)
    qx, qy = q[:, :1], q[:, 1:]
    gx = np.maximum(lox - qx, 0.0) + np.maximum(qx - hix, 0.0)
    gy = np.maximum(loy - qy, 0.0) + np.maximum(qy - hiy, 0.0)
    lb = gx * gx + gy * gy
    ub = np.min((ax[:, 0] - qx) ** 2 + (ay[:, 0] - qy) ** 2, axis=1)
    qi, bi = np.nonzero(lb <= ub[:, None] * (1.0 + 1e-12))
    best_d2 = np.full(len(q), np.inf)
    best_seg = np.zeros(len(q), dtype=np.int64)
    best_w = np.zeros(len(q))
    step = max(1, (1 << 18) // bs)
    for lo in range(0, len(qi), step):
        pq, pb = qi[lo : lo + step], bi[lo : lo + step]
        rx, ry = q[pq, :1] - ax[pb], q[pq, 1:] - ay[pb]
        w = np.clip((rx * ex[pb] + ry * ey[pb]) * inv_ee[pb], 0.0, 1.0)
        dx, dy = rx - w * ex[pb], ry - w * ey[pb]
        d2 = dx * dx + dy * dy
        k = np.argmin(d2, axis=1)
        rows = np.arange(len(pq))
        pd2, pseg, pw = d2[rows, k], seg_of[pb, k], w[rows, k]
        # Keep, per query, the best pair of this batch if it beats the best so far.
        order = np.lexsort((pd2, pq))
        first = order[np.concatenate([[True], np.diff(pq[order]) != 0])]
        tq = pq[first]
        win = pd2[first] < best_d2[tq]
        tq, first = tq[win], first[win]
        best_d2[tq], best_seg[tq], best_w[tq] = pd2[first], pseg[first], pw[first]
    return best_seg, best_w, best_d2


def _nearest_of_few(q: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_nearest_segment` against every segment: the same distances, computed
    the same way, and the same winner (the first of equal ones), for few segments."""
    ax, ay = p[:-1, 0, None], p[:-1, 1, None]
    ex, ey = p[1:, 0, None] - ax, p[1:, 1, None] - ay
    ee = ex * ex + ey * ey
    inv_ee = np.where(ee > 0.0, 1.0 / np.where(ee > 0.0, ee, 1.0), 0.0)
    seg = np.empty(len(q), dtype=np.int64)
    w_out, d2_out = np.empty(len(q)), np.empty(len(q))
    step = max(1, (1 << 14) // len(ax))  # temporaries of ~128 kB: in cache
    for lo in range(0, len(q), step):  # (segments, queries) arrays of bounded size
        qx, qy = q[lo : lo + step, 0], q[lo : lo + step, 1]
        rx, ry = qx - ax, qy - ay
        w = np.clip((rx * ex + ry * ey) * inv_ee, 0.0, 1.0)
        dx, dy = rx - w * ex, ry - w * ey
        d2 = dx * dx + dy * dy
        k = np.argmin(d2, axis=0)
        cols = np.arange(len(qx))
        seg[lo : lo + step], w_out[lo : lo + step], d2_out[lo : lo + step] = (
            k,
            w[k, cols],
            d2[k, cols],
        )
    return seg, w_out, d2_out


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two float64 arrays hold the same numbers bit for bit (-0.0 is not 0.0)."""
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def _blocks(j: np.ndarray):
    """Row blocks ``(lo, hi, piece)`` of at most _SPEED_ROWS rows for the quadrature.

    When the rows come in long runs of one piece (queries sorted along the
    curve), each block lies in one run and ``piece`` is its piece; otherwise
    ``piece`` is -1 and the blocks just cut the rows.
    """
    n = len(j)
    cuts = np.flatnonzero(j[1:] != j[:-1]) + 1 if n else np.zeros(0, dtype=np.int64)
    if 64 * (len(cuts) + 1) > n:
        return [(lo, min(lo + _SPEED_ROWS, n), -1) for lo in range(0, n, _SPEED_ROWS)]
    starts = [0, *cuts.tolist()]
    ends = [*cuts.tolist(), n]
    return [
        (lo, min(lo + _SPEED_ROWS, end), int(j[start]))
        for start, end in zip(starts, ends, strict=True)
        for lo in range(start, end, _SPEED_ROWS)
    ]


def _speeds(u, bx, cx2, dx, by, cy2, dy, u3=None, px=None, out=None) -> np.ndarray:
    """|P'(u)|, P' = b + u (2c + 3u d) per coordinate, for any shape of ``u``.

    The coefficients broadcast against ``u`` (or are the scalars of one
    piece).  ``u3`` and ``px`` are optional work arrays shaped like ``u``.
    In place, the operations round as the plain expression
    ``sqrt(x * x + y * y)`` of ``b + u * (2c + 3u * d)`` does.
    """
    u3 = np.multiply(u, 3.0, out=u3)
    px = np.multiply(u3, dx, out=px)
    px += cx2
    px *= u
    px += bx
    u3 *= dy
    u3 += cy2
    u3 *= u
    u3 += by
    px *= px
    u3 *= u3
    px += u3
    return np.sqrt(px, out=px if out is None else out)


def _may_be_nearer(qx, qy, a: np.ndarray, b: np.ndarray, sag: np.ndarray, d2: np.ndarray):
    """Whether the curve near chord a[i]-b[i] (within ``sag[i]`` of it) may be nearer
    to query i than ``sqrt(d2[i])``: its distance to the chord, less the sagitta, is not more."""
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    rx, ry = qx - a[:, 0], qy - a[:, 1]
    ee = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.clip((rx * ex + ry * ey) / ee, 0.0, 1.0)
    w[~np.isfinite(w)] = 0.0
    dx, dy = rx - w * ex, ry - w * ey
    lower = np.sqrt(dx * dx + dy * dy) - sag
    return (lower <= 0.0) | (lower * lower <= d2 * (1.0 + 1e-9))


def _segments_self_intersect(p: np.ndarray, closed: bool) -> bool:
    """Whether the chain p[0]-p[1]-...-p[-1] meets itself (grid bucketing of segments)."""
    nseg = len(p) - 1
    a, b = p[:-1], p[1:]
    # Neighbours share a point; they only overlap if one folds back onto the other.
    nxt = np.arange(1, nseg + 1) % nseg if closed else np.arange(1, nseg)
    cur = np.arange(len(nxt))
    back = np.sum((b[cur] - a[cur]) * (b[nxt] - a[nxt]), axis=1) < 0.0
    if np.any(back & (orient2d_array(a[cur], b[cur], b[nxt]) == 0)):
        return True
    if nseg < 3:
        return False
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    item, cell = _grid_entries(lo, hi)
    order = np.argsort(cell, kind="stable")
    cell, item = cell[order], item[order]
    # Every pair of entries in one cell: entry k with the later entries of its cell,
    # a bounded number of pairs at a time.
    npair = np.searchsorted(cell, cell, side="right") - np.arange(len(cell)) - 1
    cum = np.concatenate([[0], np.cumsum(npair)])
    k0 = 0
    while k0 < len(cell):
        k1 = max(k0 + 1, int(np.searchsorted(cum, cum[k0] + (1 << 20), side="right")) - 1)
        k1 = min(k1, len(cell))
        n = npair[k0:k1]
        first = np.repeat(np.arange(k0, k1), n)
        second = first + 1 + np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
        if _any_crossing(a, b, lo, hi, item[first], item[second], nseg, closed):
            return True
        k0 = k1
    return False


def _grid_entries(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(item, cell) for every grid cell each box [lo, hi] overlaps; cells ~ twice a median box."""
    origin = lo.min(axis=0)
    extent = float(np.max(hi.max(axis=0) - origin))
    side = float(np.median(np.max(hi - lo, axis=1)))
    size = max(2.0 * side, extent / 2048.0, 1e-300)
    i0 = np.floor((lo - origin) / size).astype(np.int64)
    i1 = np.floor((hi - origin) / size).astype(np.int64)
    nx = int(i1[:, 0].max()) + 1
    w = i1 - i0 + 1
    cnt = w[:, 0] * w[:, 1]
    item = np.repeat(np.arange(len(lo)), cnt)
    r = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    cx = i0[item, 0] + r % w[item, 0]
    cy = i0[item, 1] + r // w[item, 0]
    return item, cy * nx + cx


def _any_crossing(a, b, lo, hi, i, j, nseg, closed) -> bool:
    """Whether any segment pair (i, j), neighbours excluded, touches (exact orientation)."""
    i, j = np.minimum(i, j), np.maximum(i, j)
    far = (j - i > 1) & ~(closed & (i == 0) & (j == nseg - 1))
    i, j = i[far], j[far]
    if len(i) == 0:
        return False
    o1 = orient2d_array(a[i], b[i], a[j]).astype(np.int64)
    o2 = orient2d_array(a[i], b[i], b[j]).astype(np.int64)
    o3 = orient2d_array(a[j], b[j], a[i]).astype(np.int64)
    o4 = orient2d_array(a[j], b[j], b[i]).astype(np.int64)
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0)
    # Collinear pairs only meet when their boxes overlap.
    overlap = np.all(np.maximum(lo[i], lo[j]) <= np.minimum(hi[i], hi[j]), axis=1)
    return bool(np.any(np.where(collinear, overlap, proper)))
