"""Geometric queries on a curve: closest points and self-intersection.

Both work on a *dense sampling* of the curve (its segments turn by at most
7.5 degrees each), made once per curve and kept by the :class:`CurveQueries`
that owns it: the nearest segment of each query point is found through
blocks of segments with bounding boxes, then on a spline the parameter is
refined by safeguarded Newton; the self-intersection test buckets the
segments in a grid and decides with exact orientations.
"""

from __future__ import annotations

import numpy as np

from .arclength import ArcLength
from .predicates import orient2d_array
from .spline import Pieces, as_points

_MAX_TURN = np.pi / 24  # dense sampling: at most this tangent turn per segment
_MAX_SAMPLES_PER_PIECE = 64
_QUERY_CHUNK = 2048
_QUERY_BATCH = 16 * _QUERY_CHUNK  # queries searched and refined together
_FEW_SEGMENTS = 128  # dense chains this short are searched without blocks


class CurveQueries:
    """Closest-point and self-intersection queries on the curve of ``pieces``.

    Examples
    --------
    >>> pieces = Pieces([[0, 0], [2, 0]], "polyline", None)
    >>> q = CurveQueries(pieces, ArcLength(pieces))
    >>> s, d = q.closest([[0.5, 1.0], [3.0, 0.0]])
    >>> s.tolist(), d.tolist(), q.self_intersects()
    ([0.5, 2.0], [1.0, 1.0], False)
    """

    def __init__(self, pieces: Pieces, arc: ArcLength) -> None:
        self.pieces = pieces
        self.arc = arc
        self._dense_samples = None  # (t, points) of the dense sampling, made on first use
        self._dense_sag = None  # the sagitta of its segments, made on first use

    def turn_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths and points of a sampling that follows the curvature.

        The tangent turns by at most 7.5 degrees between samples (up to 64
        samples per spline piece; a polyline's samples are its corners), so
        the chords stay close to the curve even round tight bends.
        """
        t, xy = self.dense()
        return self.arc.t_to_s(t), xy.copy()

    def dense(self) -> tuple[np.ndarray, np.ndarray]:
        """Global parameters and points of a dense sampling (segments of the curve)."""
        if self._dense_samples is None:
            if self.pieces.kind == "polyline":
                t = self.pieces.t.copy()
                xy = self.pieces.ends.copy()
            else:
                k = self._samples_per_piece()
                j = np.repeat(np.arange(len(self.pieces.h)), k)
                frac = np.arange(len(j)) - np.repeat(np.cumsum(k) - k, k)
                u = frac / k[j] * self.pieces.h[j]
                t = np.concatenate([self.pieces.t[j] + u, self.pieces.t[-1:]])
                xy = np.vstack([self.pieces.eval(j, u), self.pieces.ends[-1:]])
            self._dense_samples = (t, xy)
        return self._dense_samples

    def _samples_per_piece(self) -> np.ndarray:
        """Segments per spline piece so that the tangent turns at most ``_MAX_TURN`` on each."""
        m, probe = len(self.pieces.h), 16
        j = np.repeat(np.arange(m), probe + 1)
        u = np.tile(np.linspace(0.0, 1.0, probe + 1), m) * self.pieces.h[j]
        d = self.pieces.deriv(j, u).reshape(m, probe + 1, 2)
        ang = np.arctan2(d[..., 1], d[..., 0])
        turn = np.abs(np.angle(np.exp(1j * np.diff(ang, axis=1)))).sum(axis=1)
        return np.clip(np.ceil(turn / _MAX_TURN), 2, _MAX_SAMPLES_PER_PIECE).astype(np.int64)

    def closest(self, pts) -> tuple[np.ndarray, np.ndarray]:
        """Closest point on the curve of each query point: ``(s, dist)``, both (k,).

        The nearest segment of a dense sampling is found through blocks of
        segments with bounding boxes (so the cost is about k·sqrt(segments));
        on a spline the parameter is then refined by safeguarded Newton on
        ``(P(t) - q)·P'(t) = 0`` around that segment.
        """
        q = as_points(pts, "query points")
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
        """
        q = as_points(pts, "query points")
        t_lo, t_hi = (float(v) for v in self.arc.s_to_t(np.array([s_lo, s_hi], dtype=np.float64)))
        period = float(self.pieces.t[-1])
        if self.pieces.closed and t_hi <= t_lo:
            t_hi += period
        tseg, _ = self.dense()
        if self.pieces.closed:  # the samples of two turns, so that a wrapping part is covered
            tseg = np.concatenate([tseg, tseg[1:] + period])
        inner = tseg[(tseg > t_lo) & (tseg < t_hi)]
        t_sub = np.concatenate([[t_lo], inner, [t_hi]])
        dense = (t_sub, self.pieces.eval(*self.pieces.t_to_piece(t_sub)))
        s = np.empty(len(q))
        dist = np.empty(len(q))
        for lo in range(0, len(q), _QUERY_BATCH):
            sl = slice(lo, lo + _QUERY_BATCH)
            s[sl], dist[sl] = self._closest_chunk(q[sl], dense)
        return s, dist

    def _closest_chunk(self, q: np.ndarray, dense=None) -> tuple[np.ndarray, np.ndarray]:
        # ``dense``: the samples of a part of the curve (an open chain) instead of all of it.
        tseg, pseg = self.dense() if dense is None else dense
        periodic = self.pieces.closed and dense is None
        seg, w, d2 = _nearest_segment(q, pseg)
        t0 = tseg[seg] + w * (tseg[seg + 1] - tseg[seg])
        if self.pieces.kind == "spline":
            qx, qy = q[:, 0].copy(), q[:, 1].copy()
            j, u = self.pieces.t_to_piece(t0)  # the chord's distance is not the curve's
            p = self.pieces.points(j, u)
            d2 = (p[:, 0] - qx) ** 2 + (p[:, 1] - qy) ** 2
            sag = self.dense_sagitta() if dense is None else self.sagitta(tseg)
            # Refine on the nearest segment and on each neighbour separately:
            # one dense segment turns little, so the distance is unimodal on
            # it, while a bracket spanning a sharp turn may hide the minimum.
            last = len(tseg) - 1
            for k in (-1, 0, 1):
                i = seg + k
                if periodic:
                    period = self.pieces.t[-1]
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
        if self.pieces.closed:  # s in [0, length): the end of a closed curve is its start
            t0 = np.mod(t0, self.pieces.t[-1])
        # t -> s in the blocks of _QUERY_CHUNK queries the quadrature always saw
        # (its rounding depends on the rows it is given); the rest is per query.
        s = np.empty(len(t0))
        for lo in range(0, len(t0), _QUERY_CHUNK):
            s[lo : lo + _QUERY_CHUNK] = self.arc.t_to_s(t0[lo : lo + _QUERY_CHUNK])
        return s, np.sqrt(d2)

    def dense_sagitta(self) -> np.ndarray:
        """:meth:`sagitta` of the dense sampling's segments (cached)."""
        if self._dense_sag is None:
            self._dense_sag = self.sagitta(self.dense()[0])
        return self._dense_sag

    def sagitta(self, t: np.ndarray) -> np.ndarray:
        """Bound on the distance of the curve from each chord P(t[i])-P(t[i+1]); (len(t) - 1,).

        The chord is the linear interpolation of P in t, so it is off the
        curve by at most dt^2 / 8 max|P''|, and P'' is linear on a spline
        piece (each segment lies in one piece), so its largest norm is at an end.
        A little is added for the rounding of the points and of this bound.
        """
        ta, tb = t[:-1], t[1:]
        j, um = self.pieces.t_to_piece(0.5 * (ta + tb))
        half = 0.5 * (tb - ta)
        cx2, cy2, dx, dy = self.pieces.cols[6:]
        sec = []
        for uu in (um - half, um + half):
            sx, sy = cx2[j] + 6.0 * uu * dx[j], cy2[j] + 6.0 * uu * dy[j]
            sec.append(np.sqrt(sx * sx + sy * sy))
        mag = float(np.max(np.abs(self.pieces.ends))) + self.arc.length
        return 1.01 * (tb - ta) ** 2 / 8.0 * np.maximum(sec[0], sec[1]) + 1e-12 * mag

    def _refine_closest(self, qx, qy, t0, lo, hi) -> tuple[np.ndarray, np.ndarray]:
        """Minimise |P(t) - q| on [lo, hi] (global t); returns (t, squared distance).

        Newton on g(t) = (P(t) - q)·P'(t), kept inside a shrinking sign-change
        bracket (bisection when a step leaves it); only unconverged rows iterate.
        """

        def g(t, x, y):
            px, py, d1x, d1y, d2x, d2y = self.pieces.geometry(*self.pieces.t_to_piece(t))
            rx, ry = px - x, py - y
            return rx * d1x + ry * d1y, (d1x * d1x + rx * d2x) + (d1y * d1y + ry * d2y), rx, ry

        glo, _, rxl, ryl = g(lo, qx, qy)
        ghi, _, rxh, ryh = g(hi, qx, qy)
        inner = (glo < 0.0) & (ghi > 0.0)  # a minimum strictly inside the bracket
        t = np.clip(t0, lo, hi)
        a, b = lo.copy(), hi.copy()
        eps = 4e-16 * self.pieces.t[-1]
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
        """Whether the curve meets itself (checked on the segments of a dense sampling)."""
        _, p = self.dense()
        return _segments_self_intersect(p, self.pieces.closed)


# ---------------------------------------------------------------- helpers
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
