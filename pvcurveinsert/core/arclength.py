"""Arc length of a curve's pieces, and the queries that place points by it.

* ``t -> s`` is Gauss–Legendre quadrature of the speed ``|P'(t)|`` on
  *panels* (sub-intervals of the pieces, split until the rule is converged)
  with a cumulative table;
* ``s -> t`` is Newton's method on that integral, safeguarded by bisection,
  vectorised over the queries, from a cubic Hermite first guess.

:class:`ArcLength` answers the placement's questions -- the points, the
tangents and an even sampling at given arc lengths -- for the
:class:`~.spline.Pieces` it is built on (a polyline's ``t`` *is* its arc
length: no quadrature at all).  Nothing is remembered between queries.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial.legendre import leggauss

from .errors import InvalidCurveError
from .spline import Pieces

_GL_X, _GL_W = leggauss(10)
# Rows of the (rows, 10) quadrature temporaries computed at a time, so that they
# stay in cache (each row's weighted sum is a fixed-order sum over its nodes, so
# the blocking does not change its bits).
_SPEED_ROWS = 2048
_GUESS_NODES = 16  # sub-intervals per panel in the table of first guesses for s -> t
_GUESS_ROWS = 8192  # queries per block of first guesses


class ArcLength:
    """The arc-length table of ``pieces`` and the queries by arc length.

    Examples
    --------
    >>> arc = ArcLength(Pieces([[0, 0], [1, 0], [1, 1]], "polyline", None))
    >>> arc.length, arc.xy([0.5, 1.5]).tolist()
    (2.0, [[0.5, 0.0], [1.0, 0.5]])
    """

    def __init__(self, pieces: Pieces) -> None:
        self.pieces = pieces
        self._build_panels()

    @property
    def length(self) -> float:
        """Arc length of the whole curve (the closing piece included)."""
        return float(self.S[-1])

    @property
    def corner_s(self) -> np.ndarray:
        """Arc lengths of the points that must become curve vertices, ascending.

        A polyline: every control point (both ends included when open).  A
        spline: its two ends, or just ``[0.0]`` when closed.
        """
        closed = self.pieces.closed
        if self.pieces.kind == "polyline":
            return self.knot_s[:-1].copy() if closed else self.knot_s.copy()
        return np.array([0.0]) if closed else np.array([0.0, self.length])

    # ------------------------------------------------------------ quadrature
    def speed_integral(self, j, u0, u1, end_speed: bool = False):
        """Gauss–Legendre approximation of the arc length of piece j over [u0, u1].

        With ``end_speed`` also ``|P'(u1)|`` (as :meth:`.Pieces.deriv` gives it),
        which Newton's method needs next to it: ``(integral, speed)``.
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
        pcols = self.pieces.cols
        for lo, hi, piece in _blocks(j):
            if piece >= 0:  # one piece: its coefficients are scalars, nothing to gather
                coef = [pcols[k][piece] for k in names]
            else:
                coef = [pcols[k][j[lo:hi]] for k in names]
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

    def _build_panels(self) -> None:
        """Split the pieces into panels on which the quadrature rule has converged."""
        pc = self.pieces
        m = len(pc.h)
        piece, ua, ub = np.arange(m), np.zeros(m), pc.h.copy()
        if pc.kind == "polyline":  # t is the arc length: no quadrature at all
            lens = pc.h
        else:
            for _ in range(40):
                whole = self.speed_integral(piece, ua, ub)
                mid = 0.5 * (ua + ub)
                halves = self.speed_integral(piece, ua, mid) + self.speed_integral(piece, mid, ub)
                # Relative accuracy, plus an absolute floor: near a cusp the speed
                # is computed with cancellation and no rule gets below roundoff.
                bad = np.abs(whole - halves) > 1e-14 * halves + 1e-15 * pc.h[piece]
                if not bad.any() or len(piece) > 64 * m + 1024:
                    break
                # Replace each bad panel by its two halves, keeping the panels in order.
                piece = np.concatenate([piece, piece[bad]])
                ub = np.concatenate([np.where(bad, mid, ub), ub[bad]])
                ua = np.concatenate([ua, mid[bad]])
                order = np.lexsort((ua, piece))
                piece, ua, ub = piece[order], ua[order], ub[order]
            lens = self.speed_integral(piece, ua, ub)
        self.p_piece, self.p_ua, self.p_ub = piece, ua, ub
        self.p_t0 = pc.t[piece] + ua  # global parameter where each panel starts
        if pc.kind == "polyline":
            self.S = pc.t  # exact: the corners keep their chord sums bit for bit
        else:
            self.S = np.concatenate([[0.0], np.cumsum(lens)])
        first = np.flatnonzero(ua == 0.0)  # first panel of each piece
        self.knot_s = np.concatenate([self.S[first], self.S[-1:]])
        if pc.kind == "spline":
            self._build_guess_table()

    def _build_guess_table(self) -> None:
        """(s, u, speed) at equally spaced parameters in every panel, for Newton's first guess."""
        npan, k = len(self.p_piece), _GUESS_NODES
        frac = np.linspace(0.0, 1.0, k + 1)
        j = np.repeat(self.p_piece, k + 1)
        ua = np.repeat(self.p_ua, k + 1)
        u = ua + np.tile(frac, npan) * np.repeat(self.p_ub - self.p_ua, k + 1)
        self.g_u = u
        self.g_s = np.repeat(self.S[:-1], k + 1) + self.speed_integral(j, ua, u)
        self.g_s[k :: k + 1] = self.S[1:]  # panel ends exactly as in the table
        self.g_sp = np.sqrt(np.sum(self.pieces.deriv(j, u) ** 2, axis=1))

    # ---------------------------------------------------- s <-> (piece, u)
    def wrap_s(self, s) -> np.ndarray:
        """Arc lengths checked, then taken modulo the length (closed) or clipped (open)."""
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        if s.ndim != 1 or not np.all(np.isfinite(s)):
            msg = f"arc lengths must be a finite 1-D array, got shape {s.shape}"
            raise InvalidCurveError(msg)
        if self.pieces.closed:
            return np.mod(s, self.length)
        return np.clip(s, 0.0, self.length)

    def s_to_piece(self, s, wrapped: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Piece index and local parameter of arc lengths s (wrapped or clipped).

        ``wrapped``: ``s`` comes from :meth:`wrap_s` already (clipping again
        would change nothing; the modulo may, at the end of a closed curve).
        """
        if not wrapped:
            s = self.wrap_s(s)
        elif self.pieces.closed:
            s = np.mod(s, self.length)
        return self.locate_s(s)

    def locate_s(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`s_to_piece` of arc lengths already in ``[0, length)`` (closed) or
        ``[0, length]`` (open): there wrapping them would change nothing."""
        pc = self.pieces
        npan = len(self.p_piece)
        p = np.clip(np.searchsorted(self.S, s, side="right") - 1, 0, npan - 1)
        j = self.p_piece[p]
        if pc.kind == "polyline":
            return j, np.clip(s - self.S[p], 0.0, pc.h[j])
        start, hi = self.p_ua[p], self.p_ub[p]  # (new arrays: the bracket starts as them)
        r = s - self.S[p]
        lo, width = start, hi - start
        u = self.guess_u(p, s)
        eps = 4e-16 * max(float(pc.t[-1]), 1e-300)
        ftol = 4e-16 * max(self.length, 1e-300)
        act = None  # all rows on the first pass: no gathers
        for _ in range(80):  # Newton, bisection when a step leaves the bracket
            if act is None:
                ua, la, ha, wa = u, lo, hi, width
                f, sp = self.speed_integral(j, start, u, end_speed=True)
                f -= r
            else:
                if len(act) == 0:
                    break
                ua, la, ha, wa = u[act], lo[act], hi[act], width[act]
                f, sp = self.speed_integral(j[act], start[act], ua, end_speed=True)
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

    def guess_u(self, p, s) -> np.ndarray:
        """Cubic Hermite guess of u(s) from the guess table (slopes du/ds = 1/speed)."""
        if len(s) > _GUESS_ROWS:  # in blocks: its many temporaries then stay in cache
            return np.concatenate(
                [
                    self.guess_u(p[lo : lo + _GUESS_ROWS], s[lo : lo + _GUESS_ROWS])
                    for lo in range(0, len(s), _GUESS_ROWS)
                ]
            )
        k = np.searchsorted(self.g_s, s, side="right") - 1
        first = p * (_GUESS_NODES + 1)
        k = np.clip(k, first, first + (_GUESS_NODES - 1))
        s0, s1 = self.g_s[k], self.g_s[k + 1]
        u0, u1 = self.g_u[k], self.g_u[k + 1]
        ds = s1 - s0
        x = np.clip((s - s0) / np.where(ds > 0, ds, 1.0), 0.0, 1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            m0, m1 = ds / self.g_sp[k], ds / self.g_sp[k + 1]
        # The Hermite basis (1 + 2x)(1 - x)^2, x(1 - x)^2, x^2(3 - 2x), x^2(x - 1),
        # with the common factors computed once.
        w, xx = (1 - x) ** 2, x * x
        u = (1 + 2 * x) * w * u0 + x * w * m0 + xx * (3 - 2 * x) * u1 + xx * (x - 1) * m1
        bad = ~(np.isfinite(u) & (u >= u0) & (u <= u1))
        if bad.any():  # (rare) linear in the sub-interval instead
            u[bad] = u0[bad] + (u1[bad] - u0[bad]) * x[bad]
        return u

    def t_to_s(self, t) -> np.ndarray:
        """Arc length at global parameters t (already inside [0, T])."""
        p = np.clip(np.searchsorted(self.p_t0, t, side="right") - 1, 0, len(self.p_piece) - 1)
        j = self.p_piece[p]
        u = t - self.pieces.t[j]
        if self.pieces.kind == "polyline":
            return self.S[p] + (t - self.p_t0[p])
        return self.S[p] + self.speed_integral(j, self.p_ua[p], u)

    def s_to_t(self, s) -> np.ndarray:
        """Global parameter at arc lengths ``s``."""
        j, u = self.s_to_piece(s)
        return self.pieces.t[j] + u

    # ------------------------------------------------------------ placement queries
    def xy(self, s) -> np.ndarray:
        """Points at arc lengths ``s``; (k, 2) (see :meth:`.Curve.xy`)."""
        q = np.atleast_1d(np.asarray(s, dtype=np.float64))
        w = self.wrap_s(q)
        return self._xy_wrapped(self.s_to_piece(w, wrapped=True), w)

    def _xy_wrapped(self, piece_u, s: np.ndarray) -> np.ndarray:
        """The points at ``(piece, u)`` of the wrapped arc lengths ``s``."""
        out = self.pieces.points(*piece_u)
        if not self.pieces.closed:  # make the end exact despite the Horner rounding
            out[s >= self.length] = self.pieces.ends[-1]
        return out

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at arc lengths ``s``; (k, 2) (see :meth:`.Curve.tangent`)."""
        pc = self.pieces
        j, u = self.s_to_piece(s)
        d = pc.deriv(j, u)
        n = np.sqrt(np.sum(d * d, axis=1))
        flat = n <= 1e-14 * max(self.length, 1e-300)
        if flat.any():  # a cusp: the second derivative gives the direction
            d[flat] = pc.deriv2(j[flat], u[flat])
            n[flat] = np.sqrt(np.sum(d[flat] ** 2, axis=1))
        return d / n[:, None]

    def polyline(self, max_spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Dense sampling: arc lengths and points (see :meth:`.Curve.polyline`)."""
        if not (np.isfinite(max_spacing) and max_spacing > 0):
            msg = f"max_spacing must be a positive number, got {max_spacing!r}"
            raise InvalidCurveError(msg)
        closed = self.pieces.closed
        bounds = np.concatenate([self.corner_s, [self.length]]) if closed else self.corner_s
        a, b = bounds[:-1], bounds[1:]
        n = np.maximum(1, np.ceil((b - a) / max_spacing)).astype(np.int64)
        first = np.cumsum(n) - n
        k = np.arange(int(n.sum())) - np.repeat(first, n)
        s = np.repeat(a, n) + k * np.repeat((b - a) / n, n)
        s = np.concatenate([s, [self.length]])
        # As xy(s), without its checks: these s are finite and >= 0, so one
        # modulo (closed) or clip (open) puts them where locate_s wants them.
        w = np.mod(s, self.length) if closed else np.clip(s, 0.0, self.length)
        return s, self._xy_wrapped(self.locate_s(w), w)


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
