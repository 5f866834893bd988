"""Clip a curve to the domain: the parts of it inside the mesh, as curves of their own.

A curve drawn by hand often runs past the edge of the domain, or leaves it
and comes back.  :func:`clip_curve` finds where it crosses the domain
boundary and returns the pieces inside, each a :class:`SubCurve` that the
stages use exactly like a :class:`~.curve.Curve` (same arc-length interface).

The domain is what the boundary edges enclose (even-odd rule, exact
orientation tests), so holes, concave outlines and several components need
no special case, and no point location in the cells is needed.  The curve is
sampled densely; a sample interval is bisected while its two ends disagree
(inside/outside) or its chord properly crosses a boundary edge (the curve may
leave and come back between the samples), down to a relative ``1e-12``.  At
each crossing so bracketed, :func:`crossing` then finds the boundary edge
crossed and the crossing point to rounding: on the curve (the checker's
16 ulps) and on that edge's line, never on its outside.  The piece ends
there, and returns exactly that point at its end (the insertion splits the
boundary edge with it).  Points *on* the boundary count as inside, so a
curve that runs along the boundary or ends exactly on it is kept whole.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .curve import Curve
from .errors import InvalidCurveError
from .meshcheck import box_pairs
from .predicates import orient2d_array

_SAMPLES = 256  # initial samples along the curve (at least)
_MAX_SAMPLES = 1 << 16
_REL_TOL = 1e-12  # bisection stops at chords this long, relative to the curve length
_MAX_LEVELS = 64  # bisection levels (from the initial spacing down to the tolerance)
_PAIR_CHUNK = 1 << 18  # (point, edge) pairs per batch of the inside test
_ROUND = 32 * 2.0**-53  # "on the boundary": within this many ulps of the coordinates
# A crossing this near (relative to a typical boundary edge, along the curve) a
# boundary vertex on the curve is that vertex (_crossings_at_vertices).
_AT_VERTEX = 1e-9
_MAX_GROW = 24  # doublings of a crossing's bracket backwards, looking for the edge crossed
_MAX_BISECT = 2200  # bisection steps of a crossing (adjacent floats are reached long before)


class SubCurve:
    """The part of a curve between two of its arc lengths, with its own arc length.

    Parameters
    ----------
    parent : Curve
    s_start, s_end : float
        Arc lengths on ``parent``; on a closed parent ``s_end <= s_start``
        means the part wraps through the parent's start.

    A piece is always open.  Its corners are its two ends and, for a
    polyline, the parent's corners strictly inside it.

    Examples
    --------
    >>> c = Curve([[0, 0], [2, 0], [2, 2]], kind="polyline")
    >>> piece = SubCurve(c, 1.0, 3.0)
    >>> piece.length, piece.corner_s.tolist(), piece.xy([0.0, 2.0]).tolist()
    (2.0, [0.0, 1.0, 2.0], [[1.0, 0.0], [2.0, 1.0]])
    """

    def __init__(
        self, parent: Curve, s_start: float, s_end: float, start_xy=None, end_xy=None
    ) -> None:
        total = parent.length
        s0, s1 = float(s_start), float(s_end)
        if parent.closed:
            s0 = s0 % total
            length = (s1 - s0) % total
            if length == 0.0:
                length = total
            s1 = s0 + length
        else:
            if not 0.0 <= s0 < s1 <= total:
                msg = f"need 0 <= s_start < s_end <= {total:.6g}, got {s0:.6g}, {s1:.6g}"
                raise InvalidCurveError(msg)
            length = s1 - s0
        self._parent = parent
        self._s0, self._s1, self._len = s0, s1, float(length)
        margin = 1e-9 * total  # corners this near an end merge into it
        cs = parent.corner_s if parent.kind == "polyline" else np.zeros(0)
        if parent.closed:
            cs = np.concatenate([cs, cs + total])
        inner = cs[(cs > s0 + margin) & (cs < s1 - margin)] - s0
        self._corners = np.concatenate([[0.0], inner, [self._len]])
        # A crossing end is the crossing point computed to rounding, not the
        # parent's point at the rounded arc length (which is off the boundary).
        self._ends = [
            None if q is None else np.asarray(q, dtype=np.float64).reshape(2).copy()
            for q in (start_xy, end_xy)
        ]

    # ------------------------------------------------------------ properties
    @property
    def parent(self) -> Curve:
        return self._parent

    @property
    def s_start(self) -> float:
        """Where the piece starts on the parent (arc length)."""
        return self._s0

    @property
    def s_end(self) -> float:
        """Where it ends on the parent (may exceed the parent's length when it wraps)."""
        return self._s1

    @property
    def kind(self) -> str:
        return self._parent.kind

    @property
    def closed(self) -> bool:
        return False

    @property
    def length(self) -> float:
        return self._len

    @property
    def corner_s(self) -> np.ndarray:
        """Arc lengths (on the piece) of the points that must become vertices."""
        return self._corners.copy()

    @property
    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounding box ``(lo, hi)`` of a dense sampling of the piece."""
        _, p = self.polyline(self._len / 512.0)
        return p.min(axis=0), p.max(axis=0)

    def __repr__(self) -> str:
        return f"SubCurve({self._parent!r}, s_start={self._s0:.6g}, s_end={self._s1:.6g})"

    # ------------------------------------------------------------ evaluation
    def _to_parent(self, s) -> np.ndarray:
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=np.float64)), 0.0, self._len)
        # The ends exactly: they were found inside the domain as these numbers.
        return np.where(s >= self._len, self._s1, self._s0 + s)

    def xy(self, s) -> np.ndarray:
        """Points at arc lengths ``s`` of the piece (clipped to ``[0, length]``); (k, 2).

        At a crossing end (``s <= 0`` or ``s >= length``) the crossing point itself.
        """
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        out = self._parent.xy(self._to_parent(s))
        start, end = self._ends
        if start is not None:
            out[s <= 0.0] = start
        if end is not None:
            out[s >= self._len] = end
        return out

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at arc lengths ``s`` of the piece; (k, 2)."""
        return self._parent.tangent(self._to_parent(s))

    def polyline(self, max_spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Dense sampling with the corners included, as :meth:`Curve.polyline`."""
        if not (np.isfinite(max_spacing) and max_spacing > 0):
            msg = f"max_spacing must be a positive number, got {max_spacing!r}"
            raise InvalidCurveError(msg)
        a, b = self._corners[:-1], self._corners[1:]
        n = np.maximum(1, np.ceil((b - a) / max_spacing)).astype(np.int64)
        first = np.cumsum(n) - n
        k = np.arange(int(n.sum())) - np.repeat(first, n)
        s = np.repeat(a, n) + k * np.repeat((b - a) / n, n)
        s = np.concatenate([s, [self._len]])
        return s, self.xy(s)

    def closest(self, pts) -> tuple[np.ndarray, np.ndarray]:
        """Closest point of the piece to each query point: ``(s, dist)`` on the piece."""
        s, d = self._parent.closest_between(pts, self._s0, self._s1)
        local = s - self._s0
        if self._parent.closed:
            total = self._parent.length
            local = np.mod(local, total)
            # Rounding at the start can land just before it, i.e. near ``total``.
            local = np.where(local > self._len + 0.5 * (total - self._len), 0.0, local)
        return np.clip(local, 0.0, self._len), d

    def self_intersects(self) -> bool:
        """A piece of a simple curve is simple: the parent decides."""
        return self._parent.self_intersects()


class Domain:
    """Exact inside/outside tests against the directed boundary edges of a mesh.

    Parameters
    ----------
    xy : (n, 2) float array
    boundary : (k, 2) int array
        Boundary edges (any direction; the even-odd rule ignores it).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> d = Domain(xy, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    >>> d.contains(np.array([[0.5, 0.5], [1.0, 0.3], [1.5, 0.5]])).tolist()
    [True, True, False]
    """

    def __init__(self, xy: np.ndarray, boundary: np.ndarray) -> None:
        e = np.asarray(boundary, dtype=np.int64).reshape(-1, 2)
        self.a = np.ascontiguousarray(xy[e[:, 0], :2], dtype=np.float64)
        self.b = np.ascontiguousarray(xy[e[:, 1], :2], dtype=np.float64)
        self.edges = e
        self.lo = np.minimum(self.a, self.b)
        self.hi = np.maximum(self.a, self.b)
        length = np.sqrt(np.sum((self.b - self.a) ** 2, axis=1))
        self.typical_edge = float(np.median(length)) if len(e) else 0.0
        # Points this near the boundary are on it: far from the origin a point
        # computed on a boundary edge is off it by an ulp of its coordinates.
        mag = float(max(np.abs(self.lo).max(), np.abs(self.hi).max())) if len(e) else 0.0
        self.on_tol = _ROUND * mag
        self._build_strips()

    def _build_strips(self) -> None:
        """Horizontal strips, each listing the edges whose y-range meets it."""
        k = len(self.edges)
        if k == 0:
            self.y0, self.dy, self.nstrip = 0.0, 1.0, 1
            self.start, self.items = np.zeros(2, dtype=np.int64), np.zeros(0, dtype=np.int64)
            return
        self.y0 = float(self.lo[:, 1].min())
        span = float(self.hi[:, 1].max()) - self.y0
        self.nstrip = int(np.clip(k // 2, 1, 1 << 16))
        self.dy = max(span / self.nstrip, 1e-300)
        s0 = self._strip(self.lo[:, 1] - self.on_tol)
        s1 = self._strip(self.hi[:, 1] + self.on_tol)
        cnt = s1 - s0 + 1
        item = np.repeat(np.arange(k), cnt)
        strip = (
            np.repeat(s0, cnt) + np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        )
        order = np.argsort(strip, kind="stable")
        self.items = item[order]
        self.start = np.searchsorted(strip[order], np.arange(self.nstrip + 1))

    def _strip(self, y: np.ndarray) -> np.ndarray:
        return np.clip(np.floor((y - self.y0) / self.dy), 0, self.nstrip - 1).astype(np.int64)

    def contains(self, pts: np.ndarray) -> np.ndarray:
        """Inside or on the boundary, for each point (exact)."""
        q = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        out = np.zeros(len(q), dtype=bool)
        if len(self.edges) == 0:
            return out
        strip = self._strip(q[:, 1])
        cnt = self.start[strip + 1] - self.start[strip]
        step = max(1, _PAIR_CHUNK // max(1, int(cnt.max(initial=1))))
        for lo in range(0, len(q), step):
            sl = slice(lo, lo + step)
            out[sl] = self._contains_chunk(q[sl], strip[sl], cnt[sl])
        return out

    def _contains_chunk(self, q, strip, cnt) -> np.ndarray:
        pi = np.repeat(np.arange(len(q)), cnt)
        first = np.repeat(self.start[strip] - (np.cumsum(cnt) - cnt), cnt)
        ei = self.items[first + np.arange(int(cnt.sum()))]
        a, b, p = self.a[ei], self.b[ei], q[pi]
        o = orient2d_array(a, b, p)
        # Ray towards +x, half-open rule in y: an edge counts when it crosses
        # the horizontal line through p and passes to the right of p.
        up = b[:, 1] > a[:, 1]
        spans = (a[:, 1] > p[:, 1]) != (b[:, 1] > p[:, 1])
        right = np.where(up, o > 0, o < 0)
        crossings = np.bincount(pi[spans & right], minlength=len(q))
        lo, hi = self.lo[ei], self.hi[ei]
        on = (o == 0) & (lo <= p).all(axis=1) & (p <= hi).all(axis=1)
        near = (lo - self.on_tol <= p).all(axis=1) & (p <= hi + self.on_tol).all(axis=1)
        if near.any():  # the distance to the edge, in floating point
            k = np.flatnonzero(near)
            e, r = b[k] - a[k], p[k] - a[k]
            ee = np.maximum(np.sum(e * e, axis=1), 1e-300)
            w = np.clip(np.sum(r * e, axis=1) / ee, 0.0, 1.0)
            d = np.sqrt(np.sum((r - w[:, None] * e) ** 2, axis=1))
            on[k[d <= self.on_tol]] = True
        on_any = np.bincount(pi[on], minlength=len(q)) > 0
        return (crossings % 2 == 1) | on_any

    def crossings(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Number of boundary edges each segment p[i]-q[i] crosses properly (exact)."""
        out = np.zeros(len(p), dtype=np.int64)
        if len(self.edges) == 0 or len(p) == 0:
            return out
        slo, shi = np.minimum(p, q), np.maximum(p, q)
        i, j = box_pairs(slo, shi, self.lo, self.hi)
        hit = (np.maximum(slo[i], self.lo[j]) <= np.minimum(shi[i], self.hi[j])).all(axis=1)
        i, j = i[hit], j[hit]
        if len(i) == 0:
            return out
        a, b = self.a[j], self.b[j]
        o1 = orient2d_array(a, b, p[i]).astype(np.int64)
        o2 = orient2d_array(a, b, q[i]).astype(np.int64)
        o3 = orient2d_array(p[i], q[i], a).astype(np.int64)
        o4 = orient2d_array(p[i], q[i], b).astype(np.int64)
        proper = (o1 * o2 < 0) & (o3 * o4 < 0)
        return np.bincount(i[proper], minlength=len(p))

    def nearest_edge(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest boundary edge of each point and the fraction along it (brute force)."""
        q = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        e = self.b - self.a
        ee = np.maximum(np.sum(e * e, axis=1), 1e-300)
        best = np.zeros(len(q), dtype=np.int64)
        frac = np.zeros(len(q))
        for k, x in enumerate(q):
            r = x - self.a
            w = np.clip((r * e).sum(axis=1) / ee, 0.0, 1.0)
            d2 = np.sum((r - w[:, None] * e) ** 2, axis=1)
            best[k] = int(np.argmin(d2))
            frac[k] = w[best[k]]
        return best, frac


@dataclass
class ClipResult:
    """The pieces of one curve inside the domain.

    ``pieces`` holds the curve itself when it lies entirely inside.
    ``outside`` is the length outside the domain; ``ends`` the points (on
    the boundary) where pieces start or end at a crossing, two per piece
    (NaN for a piece end that is a true end of the curve).
    """

    pieces: list = field(default_factory=list)
    outside: float = 0.0
    ends: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))

    @property
    def clipped(self) -> bool:
        return self.outside > 0.0 or len(self.ends) > 0


def clip_curve(curve: Curve, domain: Domain) -> ClipResult:
    """Split ``curve`` into its parts inside ``domain``.

    Returns a :class:`ClipResult` whose pieces are :class:`SubCurve` views
    of ``curve`` (or ``[curve]`` itself when no part lies outside); no
    piece is empty, but pieces may be very short (the caller drops those).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> d = Domain(xy, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    >>> r = clip_curve(Curve([[-1, 0.5], [2, 0.5]], kind="polyline"), d)
    >>> [(round(p.s_start, 9), round(p.length, 9)) for p in r.pieces], round(r.outside, 9)
    ([(1.0, 1.0)], 2.0)
    """
    total = curve.length
    s, st = _initial_samples(curve, domain)
    s, st = _refine_crossings(curve, domain, s, st)
    if st.all():
        return ClipResult([curve], 0.0)
    runs = _inside_runs(s, st, curve.closed, total)
    # Each cut end moves from its last inside sample to the crossing itself
    # (all of the curve's crossings refined together).
    cut = [(i, j, r[j], r[j + 2]) for i, r in enumerate(runs) for j in (0, 1)]
    cut = [c for c in cut if c[3] is not None]
    s_cut, p_cut = crossings_at(
        curve, domain, np.array([c[2] for c in cut]), np.array([c[3] for c in cut])
    )
    s_cut, p_cut = _crossings_at_vertices(curve, domain, s_cut, p_cut)
    at = {(c[0], c[1]): k for k, c in enumerate(cut)}
    pieces, ends = [], []
    inside = 0.0
    for i, (a0, b0, _, _) in enumerate(runs):
        ka, kb = at.get((i, 0)), at.get((i, 1))
        a, pa = (a0, None) if ka is None else (float(s_cut[ka]), p_cut[ka])
        b, pb = (b0, None) if kb is None else (float(s_cut[kb]), p_cut[kb])
        length = _moved_length(a0, b0, a, b, total, curve.closed)
        if length <= 0.0:  # a touch: its two crossings met (or passed each other)
            continue
        inside += length
        pieces.append(SubCurve(curve, a, b, start_xy=pa, end_xy=pb))
        nan = np.full(2, np.nan)
        ends.append([nan if pa is None else pa, nan if pb is None else pb])
    ends_arr = np.asarray(ends, dtype=np.float64).reshape(-1, 2, 2)
    return ClipResult(pieces, max(total - inside, 0.0), ends_arr)


def _crossings_at_vertices(curve, domain: Domain, s_cut, p_cut):
    """The crossings that are a boundary vertex on the curve, moved exactly onto it.

    A curve through a boundary vertex (or along the boundary, where rounding
    cuts it into pieces between the vertices) crosses there; the computed
    crossing lands 1e-15 to 1e-13 from the vertex, on a boundary edge, and
    that point and the vertex would make a cell of no area (issue 17).  A
    crossing within ``_AT_VERTEX`` (relative to the domain's typical edge)
    of such a vertex, along the curve, is the vertex.
    """
    if not len(s_cut):
        return s_cut, p_cut
    sv, pv = vertices_on_curve(curve, domain)
    if not len(sv):
        return s_cut, p_cut
    s_cut, p_cut = np.array(s_cut, dtype=np.float64), np.array(p_cut, dtype=np.float64)
    j = np.clip(np.searchsorted(sv, s_cut), 1, len(sv) - 1) if len(sv) > 1 else None
    pick = np.zeros(len(s_cut), dtype=np.int64) if j is None else j
    if j is not None:
        left = np.abs(sv[j - 1] - s_cut) <= np.abs(sv[j] - s_cut)
        pick = np.where(left, j - 1, j)
    near = np.abs(sv[pick] - s_cut) <= _AT_VERTEX * max(domain.typical_edge, domain.on_tol)
    s_cut[near], p_cut[near] = sv[pick[near]], pv[pick[near]]
    return s_cut, p_cut


def _moved_length(a0, b0, a, b, total: float, closed: bool) -> float:
    """The length of the run ``a0``..``b0`` once its ends moved to ``a``, ``b``.

    On a closed curve each move is taken the short way round, so ends that
    pass each other give a negative length, not almost a whole turn.

    Examples
    --------
    >>> round(_moved_length(0.5, 0.5, 0.625, 0.375, 1.0, True), 9)  # they passed each other
    -0.25
    >>> round(_moved_length(0.875, 0.125, 0.75, 0.25, 1.0, True), 9)  # through the start
    0.5
    """
    if not closed:
        return b - a
    half = 0.5 * total

    def move(x, x0):
        return (x - x0 + half) % total - half

    return (b0 - a0) % total + move(b, b0) - move(a, a0)


def _initial_samples(curve, domain: Domain) -> tuple[np.ndarray, np.ndarray]:
    """Arc lengths of a first sampling and whether each sample is inside."""
    total = curve.length
    spacing = total / _SAMPLES
    if domain.typical_edge > 0.0:
        spacing = min(spacing, 0.25 * domain.typical_edge)
    spacing = max(spacing, total / _MAX_SAMPLES)
    # Even steps, and the samples that follow the curvature: a tight bend that
    # pokes out of the domain between two even samples is caught by the others.
    s = np.union1d(curve.polyline(spacing)[0], np.clip(curve.turn_samples()[0], 0.0, total))
    if curve.closed:  # the end repeats the start
        s = s[s < total]
    return s, domain.contains(curve.xy(s))


def _refine_crossings(curve, domain, s, st):
    """Bisect the sample intervals whose ends disagree or whose chord crosses the boundary."""
    total = curve.length
    tol = _REL_TOL * total
    closed = curve.closed
    # The sample intervals: ends (sa, sb), their statuses and points.
    if closed:  # the last interval runs back to the start, at s = total
        sa, sb, ta, tb = s, np.append(s[1:], total), st, np.roll(st, -1)
    else:
        sa, sb, ta, tb = s[:-1], s[1:], st[:-1], st[1:]
    pa, pb = curve.xy(sa), curve.xy(sb)
    new_s, new_st = [s], [st]
    for _ in range(_MAX_LEVELS):
        if len(sa) == 0:
            break
        need = (ta != tb) | (domain.crossings(pa, pb) > 0)
        need &= (sb - sa) > tol
        if not need.any():
            break
        sa, sb, ta, tb, pa, pb = sa[need], sb[need], ta[need], tb[need], pa[need], pb[need]
        mid = 0.5 * (sa + sb)
        pm = curve.xy(mid)
        tm = domain.contains(pm)
        new_s.append(mid)
        new_st.append(tm)
        # Each interval becomes its two halves.
        sa, sb = np.concatenate([sa, mid]), np.concatenate([mid, sb])
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        pa, pb = np.concatenate([pa, pm]), np.concatenate([pm, pb])
        if sum(len(x) for x in new_s) > 64 * _MAX_SAMPLES:
            break  # a pathological curve: stop refining (the stages will report it)
    s_all, st_all = np.concatenate(new_s), np.concatenate(new_st)
    if closed:
        s_all = np.mod(s_all, total)
    order = np.argsort(s_all, kind="stable")
    return s_all[order], st_all[order]


def _inside_runs(s, st, closed: bool, total: float):
    """(s_start, s_end, s_before, s_after) of each run of inside samples.

    ``s_before``/``s_after``: the outside sample next to the run's start/end
    (the other side of the crossing), or None where the run ends with the curve.
    """
    n = len(s)
    idx = np.arange(n)
    if closed:
        # Start the scan at an outside sample so that no run wraps the scan.
        shift = int(np.flatnonzero(~st)[0])
        idx = np.roll(idx, -shift)
    flags = st[idx]
    edges = np.diff(np.concatenate([[0], flags.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    runs = []
    for i0, i1 in zip(starts.tolist(), stops.tolist(), strict=True):
        a, b = float(s[idx[i0]]), float(s[idx[i1]])
        before = float(s[idx[i0 - 1]]) if closed or i0 > 0 else None
        after = float(s[idx[(i1 + 1) % n]]) if closed or i1 < n - 1 else None
        runs.append((a, b, before, after))
    return runs


def crossing(curve, domain: Domain, s_in: float, s_out: float) -> tuple[float, np.ndarray]:
    """Where the curve crosses the boundary between arc lengths ``s_in`` (inside)
    and ``s_out`` (outside): ``(s, point)``, the point on the curve to rounding
    and on a boundary edge's line to rounding; one of :func:`crossings_at`.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> d = Domain(xy, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    >>> c = Curve([[0.25, 0.25], [1.25, 0.75]], kind="polyline")
    >>> s, p = crossing(c, d, 0.8, 0.9)
    >>> p.tolist()
    [1.0, 0.625]
    """
    s, p = crossings_at(curve, domain, np.array([s_in]), np.array([s_out]))
    return float(s[0]), p[0]


def crossings_at(curve, domain: Domain, s_in, s_out) -> tuple[np.ndarray, np.ndarray]:
    """The crossings of the brackets ``s_in[k]`` (inside) .. ``s_out[k]`` (outside):
    ``(s, points)``, (k,) and (k, 2).

    The boundary edge is one the chord ``s_in``-``s_out`` meets (the bracket
    grows backwards while none does: ``s_in`` may be a rounding outside,
    counted inside).  The sign of the exact orientation of the curve point
    against that edge is bisected to adjacent arc lengths; a polyline's point
    is then the exact intersection of its segment with the edge's line,
    rounded once (or moved to the next float, as little as needed, to be on
    the line or inside it), a spline's the inside end of the last bracket.
    So the point is never outside the edge: its chord to the next curve
    point stays inside the domain.  Where no edge is found (a pathological
    bracket) the inside sample is kept as it is.  All brackets are refined
    together: one curve evaluation per bisection step.
    """
    total = curve.length
    s_in = np.asarray(s_in, dtype=np.float64).reshape(-1)
    s_out = np.asarray(s_out, dtype=np.float64).reshape(-1)
    if len(s_in) == 0:
        return s_in.copy(), np.zeros((0, 2))
    if curve.closed:  # the outside sample may lie across s = 0: unwrap it
        s_out = s_in + ((s_out - s_in + 0.5 * total) % total - 0.5 * total)
    s_res, p_res = s_in.copy(), _xy(curve, s_in)
    lo, a, b, ok = _crossed_edges(curve, domain, s_in, s_out)
    if not ok.any():
        return _wrap(curve, s_res), p_res
    k = np.flatnonzero(ok)
    lo, hi, a, b = lo[k], s_out[k], a[k], b[k]
    p_lo, p_hi = _xy(curve, lo), _xy(curve, hi)
    side = orient2d_array(a, b, p_hi)  # the outside's sign; the inside's is the other or 0
    live = np.ones(len(k), dtype=bool)
    for _ in range(_MAX_BISECT):
        mid = 0.5 * (lo + hi)
        live &= (mid != lo) & (mid != hi)
        if not live.any():
            break
        j = np.flatnonzero(live)
        pm = _xy(curve, mid[j])
        o = orient2d_array(a[j], b[j], pm)
        on, out = o == 0, o == side[j]
        inn = ~on & ~out
        hi[j[out | on]], p_hi[j[out | on]] = mid[j[out | on]], pm[out | on]
        lo[j[inn | on]], p_lo[j[inn | on]] = mid[j[inn | on]], pm[inn | on]
        live[j[on]] = False
    p = p_lo
    if curve.kind == "polyline":
        for r in range(len(k)):
            exact = _polyline_crossing(curve, lo[r], hi[r], a[r], b[r])
            if exact is not None:
                p[r] = _on_inside(a[r], b[r], exact, int(side[r]), p_lo[r])
    s_res[k], p_res[k] = lo, p
    return _wrap(curve, s_res), p_res


def _wrap(curve, s: np.ndarray) -> np.ndarray:
    return np.mod(s, curve.length) if curve.closed else np.clip(s, 0.0, curve.length)


def _xy(curve, s) -> np.ndarray:
    return curve.xy(_wrap(curve, np.asarray(s, dtype=np.float64)))


def _side(a, b, p) -> int:
    return int(orient2d_array(a[None], b[None], p[None])[0])


def _on_inside(a, b, p, side: int, fallback) -> np.ndarray:
    """``p``, or the nearest point of the float grid round it that is not on the
    outside (sign ``side``) of the line ``a``-``b``: a point an ulp outside
    would make its chord to the next curve point cross the boundary edge."""
    if _side(a, b, p) != side:
        return p
    best, best_d = None, np.inf
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            q = np.array([_step(p[0], dx), _step(p[1], dy)])
            if _side(a, b, q) == side:
                continue
            d = float(np.hypot(q[0] - p[0], q[1] - p[1]))
            if d < best_d:
                best, best_d = q, d
    return fallback if best is None else best


def _step(x: float, k: int) -> float:
    return float(np.nextafter(x, np.inf * k)) if k else float(x)


def _crossed_edges(curve, domain: Domain, s_in: np.ndarray, s_out: np.ndarray):
    """``(lo, a, b, found)``: for each bracket, a start ``lo`` (from ``s_in``
    backwards) whose chord to ``s_out`` meets boundary edge ``a``-``b`` with the
    ends on opposite sides of its line (or ``lo`` on it).  A proper crossing
    is preferred to a touch (at a corner, the edge the curve really crosses)."""
    n = len(s_in)
    lo = s_in.copy()
    a, b = np.zeros((n, 2)), np.zeros((n, 2))
    found = np.zeros(n, dtype=bool)
    if len(domain.edges) == 0 or n == 0:
        return lo, a, b, found
    p_out = _xy(curve, s_out)
    step = s_out - s_in
    todo = np.arange(n)
    for level in range(_MAX_GROW):  # the bracket doubles backwards
        lo[todo] = s_in[todo] - (2.0**level - 1.0) * step[todo]
        p_lo = _xy(curve, lo[todo])
        po = p_out[todo]
        pairs = _near_pairs(domain, np.minimum(p_lo, po), np.maximum(p_lo, po))
        if pairs is None:  # every edge a candidate
            i = np.repeat(np.arange(len(todo)), len(domain.edges))
            e = np.tile(np.arange(len(domain.edges)), len(todo))
        else:
            i, e = pairs
        ea, eb, pl, pq = domain.a[e], domain.b[e], p_lo[i], po[i]
        o_lo = orient2d_array(ea, eb, pl).astype(np.int64)
        o_out = orient2d_array(ea, eb, pq).astype(np.int64)
        o_a = orient2d_array(pl, pq, ea).astype(np.int64)
        o_b = orient2d_array(pl, pq, eb).astype(np.int64)
        meets = (o_out != 0) & (o_lo * o_out <= 0) & (o_a * o_b <= 0)
        proper = meets & (o_lo != 0) & (o_a * o_b < 0)
        # The best pair per bracket: proper first, then any that meets.
        score = np.where(proper, 2, np.where(meets, 1, 0))
        best = np.zeros(len(todo), dtype=np.int64)
        pick = np.full(len(todo), -1, dtype=np.int64)
        order = np.lexsort((-score, i))  # by bracket, best score first
        first = order[np.r_[True, i[order][1:] != i[order][:-1]]] if len(i) else order
        best[i[first]] = score[first]
        pick[i[first]] = first
        got = best > 0
        hit = todo[got]
        a[hit], b[hit] = ea[pick[got]], eb[pick[got]]
        found[hit] = True
        todo = todo[~got]
        if not len(todo) or np.all(np.abs(2.0**level * step[todo]) > 0.25 * curve.length):
            break
    lo[~found] = s_in[~found]
    return lo, a, b, found


def _polyline_crossing(curve, lo: float, hi: float, a, b):
    """The exact intersection of the polyline's segment at ``[lo, hi]`` with
    the line ``a``-``b``, rounded once (None if it is not a single point of
    that segment)."""
    total = curve.length
    ks = curve.control_s
    pts = curve.control_points
    if curve.closed:
        pts = np.vstack([pts, pts[:1]])
    mid = 0.5 * (lo + hi)
    mid = mid % total if curve.closed else mid
    k = int(np.clip(np.searchsorted(ks, mid, side="right") - 1, 0, len(ks) - 2))
    p, q = pts[k], pts[k + 1]
    fa = [Fraction(float(x)) for x in a]
    fb = [Fraction(float(x)) for x in b]
    fp = [Fraction(float(x)) for x in p]
    fq = [Fraction(float(x)) for x in q]

    def orient(r):
        return (fb[0] - fa[0]) * (r[1] - fa[1]) - (fb[1] - fa[1]) * (r[0] - fa[0])

    op, oq = orient(fp), orient(fq)
    if op == oq:
        return None
    t = op / (op - oq)
    if not 0 <= t <= 1:
        return None
    return np.array([float(fp[0] + t * (fq[0] - fp[0])), float(fp[1] + t * (fq[1] - fp[1]))])


def keep_chords_inside(curve, s_initial, s_final, domain: Domain, rounds: int = 24):
    """Add points where a chord between consecutive curve points leaves the domain.

    A curve inside the domain may still pass a concave corner or a hole
    closer than its point spacing: the straight edge between two of its
    points then cuts through the outside, and no mesh edge can join them.
    Such an interval gets its arc-length midpoint as a new point, until every
    chord stays inside (or ``rounds`` halvings are done; what is left the
    recovery reports).  ``s_initial`` follows ``s_final`` by interpolation.

    Returns ``(s_initial, s_final)``, unchanged when every chord is inside
    (:func:`points_inside` also returns the points).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])  # an L
    >>> d = Domain(xy, np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0]]))
    >>> c = Curve([[1.8, 0.6], [0.8, 0.8], [0.6, 1.8]])  # round the inner corner
    >>> s0, s1 = keep_chords_inside(c, np.array([0.0, c.length]), np.array([0.0, c.length]), d)
    >>> len(s1) > 2
    True
    """
    s0, s1, _ = points_inside(curve, s_initial, s_final, domain, rounds)
    return s0, s1


def points_inside(curve, s_initial, s_final, domain: Domain, rounds: int = 24):
    """:func:`keep_chords_inside`, and the curve's points at the final arc lengths.

    The points are those whose chords were tested (each evaluated once), so
    the chords inserted are the ones tested: ``(s_initial, s_final, points)``.

    Examples
    --------
    >>> d = Domain(np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0, 1], [1, 2], [2, 0]]))
    >>> c = Curve([[0.1, 0.1], [0.5, 0.2]], kind="polyline")
    >>> _, s, p = points_inside(c, np.array([0.0, c.length]), np.array([0.0, c.length]), d)
    >>> p.round(9).tolist()
    [[0.1, 0.1], [0.5, 0.2]]
    """
    s_final = np.asarray(s_final, dtype=np.float64)
    s_initial = np.asarray(s_initial, dtype=np.float64)
    s = s_final
    total = curve.length
    cap = 4 * len(s) + 64  # a curve that is itself outside would split forever
    p = None
    on = None  # (arc length, xy) of the boundary vertices on the curve, when needed
    for _ in range(rounds):
        ends = np.append(s, total) if curve.closed else s
        a, b = ends[:-1], ends[1:]
        p = curve.xy(s)
        out = _chords_outside(curve, s, domain, p)
        out &= (b - a) > _REL_TOL * total
        if not out.any() or len(s) + np.count_nonzero(out) > cap:
            break
        if on is None:
            on = vertices_on_curve(curve, domain)
        s = np.sort(np.concatenate([s, _split_at(a[out], b[out], on[0])]))
        p = None
    if p is None:  # the rounds ran out after adding points (or there were none)
        p = curve.xy(s)
    if on is not None and len(on[0]):  # such a vertex is the curve point there, exactly
        at = np.searchsorted(on[0], s)
        hit = (at < len(on[0])) & (on[0][np.minimum(at, len(on[0]) - 1)] == s)
        p[hit] = on[1][at[hit]]
    if len(s) == len(s_final):
        return s_initial, s_final, p
    return np.interp(s, s_final, s_initial), s, p


def vertices_on_curve(curve, domain: Domain) -> tuple[np.ndarray, np.ndarray]:
    """(sorted arc lengths, points) of the boundary vertices lying on the curve to rounding.

    Such a vertex is a point of the curve (issue 17): a curve run along the
    boundary or through a hole's vertex goes through it, so the placement
    makes it a curve point (exactly there), and a chord leaving the domain
    next to it is split there -- halving the chord would converge onto the
    vertex, leaving curve points 1e-9 from it and cells of no area.

    Examples
    --------
    >>> d = Domain(np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]]),
    ...            np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    >>> s, p = vertices_on_curve(Curve([[-0.5, 0.0], [1.5, 0.0]], kind="polyline"), d)
    >>> s.tolist(), p.tolist()
    ([0.5, 1.5], [[0.0, 0.0], [1.0, 0.0]])
    """
    v = np.unique(np.concatenate([domain.a, domain.b]), axis=0) if len(domain.a) else domain.a
    lo, hi = curve.bbox
    tol = max(domain.on_tol, _ROUND * float(np.abs([lo, hi]).max()))
    v = v[((v >= np.asarray(lo) - tol) & (v <= np.asarray(hi) + tol)).all(axis=1)]
    if not len(v):
        return np.zeros(0), np.zeros((0, 2))
    sv, d = curve.closest(v)
    keep = np.flatnonzero(d <= tol)
    order = keep[np.argsort(sv[keep], kind="stable")]
    return np.asarray(sv, dtype=np.float64)[order], v[order]


def _split_at(a: np.ndarray, b: np.ndarray, sv: np.ndarray) -> np.ndarray:
    """Where to split each interval (a, b) of arc length: at the first vertex on the
    curve strictly inside it (``sv`` sorted), else at its midpoint."""
    mid = 0.5 * (a + b)
    if not len(sv):
        return mid
    cand = sv[np.minimum(np.searchsorted(sv, a, side="right"), len(sv) - 1)]
    return np.where((cand > a) & (cand < b), cand, mid)


def _chords_outside(curve, s: np.ndarray, domain: Domain, points=None) -> np.ndarray:
    """Whether the chord from each point ``s[i]`` to the next (on a closed curve
    the last one back to the first) crosses the boundary or has its midpoint outside.

    ``points``: ``curve.xy(s)`` if the caller has them.  Only the chords whose box
    comes near the box of a boundary edge are tested against edges, and only
    against those edges; the others meet no boundary edge, so each run of
    them lies on one side of the boundary: the side of its first midpoint.
    """
    p = curve.xy(s) if points is None else points
    q = np.concatenate([p[1:], p[:1]]) if curve.closed else p[1:]
    if not curve.closed:
        p = p[:-1]
    mid = 0.5 * (p + q)
    n = len(p)
    pairs = _near_pairs(domain, np.minimum(p, q), np.maximum(p, q))
    if pairs is None:  # no edges, or too many candidates to list: every chord in full
        return (domain.crossings(p, q) > 0) | ~domain.contains(mid)
    chord, edge = pairs
    near = np.bincount(chord, minlength=n) > 0
    out = _crosses(domain, p, q, chord, edge, n)
    k = np.flatnonzero(near)
    out[k] |= ~domain.contains(mid[k])
    far = ~near
    starts = far & ~np.concatenate([[False], far[:-1]])  # where a run of far chords starts
    if starts.any():
        run = np.cumsum(starts) - 1
        outside = ~domain.contains(mid[starts])
        out[far] = outside[run[far]]
    return out


def _near_pairs(domain: Domain, lo: np.ndarray, hi: np.ndarray):
    """(box, edge) pairs of the boxes ``[lo[i], hi[i]]`` and the boundary edges
    whose boxes, grown by ``domain.on_tol``, meet them; pairs may repeat.

    Every pair of boxes that meet is there.  The candidate edges of a box are
    those of the horizontal strips its y-range spans (one slice of
    ``domain.items``).  None when the domain has no edges or the candidates
    are too many to list.
    """
    if len(domain.edges) == 0:
        return None
    tol = domain.on_tol
    first = domain.start[domain._strip(lo[:, 1] - tol)]
    cnt = domain.start[domain._strip(hi[:, 1] + tol) + 1] - first
    total = int(cnt.sum())
    if total > 16 * _PAIR_CHUNK:
        return None
    box = np.repeat(np.arange(len(lo)), cnt)
    edge = domain.items[np.repeat(first - (np.cumsum(cnt) - cnt), cnt) + np.arange(total)]
    # One coordinate at a time, x first (the strips have matched y roughly
    # already); gathers of single columns are much cheaper than of rows.
    for k in (0, 1):
        meet = (domain.lo[:, k][edge] - tol <= hi[:, k][box]) & (
            lo[:, k][box] <= domain.hi[:, k][edge] + tol
        )
        box, edge = box[meet], edge[meet]
    return box, edge


def _crosses(domain: Domain, p, q, chord, edge, n: int) -> np.ndarray:
    """Whether chord ``p[i]-q[i]`` properly crosses an edge it is paired with: the
    test of :meth:`Domain.crossings` (exact), on the given pairs only; (n,) bool."""
    if len(chord) == 0:
        return np.zeros(n, dtype=bool)
    a, b, pc, qc = domain.a[edge], domain.b[edge], p[chord], q[chord]
    o1 = orient2d_array(a, b, pc).astype(np.int64)
    o2 = orient2d_array(a, b, qc).astype(np.int64)
    o3 = orient2d_array(pc, qc, a).astype(np.int64)
    o4 = orient2d_array(pc, qc, b).astype(np.int64)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    return np.bincount(chord[proper], minlength=n) > 0
