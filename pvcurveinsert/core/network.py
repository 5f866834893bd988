"""Where the curves of one call meet: crossings, shared end points and T-junctions.

:func:`find_intersections` takes the curves of one insertion and returns a
:class:`Network`: the *junctions* (points where two or more curves meet, each
with one coordinate pair that every curve through it uses) and, per curve,
the sorted arc lengths of its *fixed points* (its corners and its junctions).
The pipeline places and equidistributes each piece between two fixed points
on its own, so that every junction becomes one vertex shared by all chains.

How the meetings are found (see docs/networks.md):

* **polyline with polyline** -- exact: every candidate pair of segments is
  classified with :func:`~.predicates.orient2d`; a proper crossing is
  computed in exact rational arithmetic and rounded once, so both curves get
  the same bits; an end point or corner lying on the other segment is that
  input point itself; collinear segments sharing a stretch are an overlap.
* **with a spline** -- pairs of sub-pieces whose rigorous enclosures overlap
  are subdivided until each pair is *simple* (the tangent directions of the
  two pieces are separated, so they cross at most once), then Newton's method
  on the two arc lengths refines the crossing to rounding.  Pairs that never
  become simple are contacts: tangential touches or overlaps, an error unless
  a junction explains them (one curve continuing the other at a shared end).

Points closer than ``tol = REL_TOL * scale`` (``scale`` the diagonal of the
curves' common bounding box, never below 16 ulps of the coordinates) are one
point: an end point that close to another curve is a T-junction on it.

Only :func:`_geometry` touches the :class:`~.curve.Curve` API.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from .errors import InvalidCurveError
from .predicates import orient2d_signs

REL_TOL = 1e-10  # points this close (times the scale) are one point
MIN_ANGLE = 1e-5  # radians: curves meeting at a smaller angle touch tangentially
_LEAF = 1000.0  # pieces shorter than this many tolerances are not split further
_MAX_PAIRS = 20000  # more unresolved piece pairs than this: the curves overlap
_NEWTON_STEPS = 60
_EPS = 2.0**-53
_KEY = 1 << 31  # grid cell (gx, gy) -> gx * _KEY + gy


@dataclass(frozen=True)
class Junction:
    """A point where two or more curves meet.

    Attributes
    ----------
    xy : tuple of float
        The one coordinate pair every curve through the junction uses.
    curves : tuple of int
        Index of each curve through it (ascending; an open curve whose two
        ends meet here appears twice).
    s : tuple of float
        Arc length of the junction on each of those curves.
    """

    xy: tuple[float, float]
    curves: tuple[int, ...]
    s: tuple[float, ...]


@dataclass(frozen=True)
class Network:
    """The meeting points of a set of curves (see :func:`find_intersections`).

    Attributes
    ----------
    junctions : tuple of Junction
        Ordered by their first curve, then by arc length on it.
    fixed_s : tuple of ndarray
        Per curve, the sorted arc lengths of its fixed points: its corners
        (``Curve.corner_s``) and its junctions; in ``[0, length)`` on a
        closed curve.
    lengths : tuple of float
        Per curve, its arc length.
    closed : tuple of bool
        Per curve, whether it is closed.
    tol : float
        The coincidence tolerance that was used.
    """

    junctions: tuple[Junction, ...]
    fixed_s: tuple[np.ndarray, ...]
    lengths: tuple[float, ...]
    closed: tuple[bool, ...]
    tol: float

    @property
    def junction_xy(self) -> np.ndarray:
        """The junction coordinates, (k, 2)."""
        return np.array([j.xy for j in self.junctions], dtype=np.float64).reshape(-1, 2)

    def junctions_on(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths of the junctions on curve ``i`` and their indices, sorted by arc length."""
        rows = [
            (s, k)
            for k, j in enumerate(self.junctions)
            for c, s in zip(j.curves, j.s, strict=True)
            if c == i
        ]
        rows.sort()
        s = np.array([r[0] for r in rows], dtype=np.float64)
        return s, np.array([r[1] for r in rows], dtype=np.int64)

    def pieces(self, i: int) -> np.ndarray:
        """The ``(k, 2)`` arc-length intervals between consecutive fixed points of curve ``i``.

        On a closed curve the last piece runs from the last fixed point round
        to the first one plus one turn (its end exceeds the length when the
        first fixed point is not 0).
        """
        f = self.fixed_s[i]
        if self.closed[i]:
            return np.column_stack([f, np.append(f[1:], f[0] + self.lengths[i])])
        return np.column_stack([f[:-1], f[1:]])


# ------------------------------------------------------------------ adapter
def _geometry(curve) -> SimpleNamespace:
    """The one place that reads the :class:`~.curve.Curve` API (a rename is fixed here).

    Also takes a clipped piece (:class:`~.clip.SubCurve`), which has no
    ``control_points``: its corner points are then evaluated.
    """
    lo, hi = curve.bbox
    corner_s = np.asarray(curve.corner_s, dtype=np.float64)
    ctrl = getattr(curve, "control_points", None)
    if curve.kind == "polyline" and ctrl is not None:
        corner_xy = np.asarray(ctrl, dtype=np.float64)  # the input points, bit for bit
    else:
        corner_xy = np.asarray(curve.xy(corner_s), dtype=np.float64)
    return SimpleNamespace(
        kind=curve.kind,
        closed=bool(curve.closed),
        length=float(curve.length),
        corner_s=corner_s,
        points=corner_xy,
        n_control=0 if ctrl is None else len(ctrl),
        lo=np.asarray(lo, dtype=np.float64),
        hi=np.asarray(hi, dtype=np.float64),
        xy=curve.xy,
        tangent=curve.tangent,
        closest=curve.closest,
        samples=curve.polyline,
        self_intersects=curve.self_intersects,
    )


# --------------------------------------------------------------- public API
def find_intersections(curves: Sequence, names: Sequence[str] | None = None) -> Network:
    """All points where the curves of one call meet.

    Parameters
    ----------
    curves : sequence of Curve
        The curves of one insertion.  Each must be simple (not cross itself).
    names : sequence of str, optional
        What an error message calls each curve (default ``"curve <index>"``),
        e.g. ``"kept interface 3"`` for a kept interface given as a curve.

    Returns
    -------
    Network
        Its junctions (crossings, shared end points, T-junctions; several
        curves through one point are one junction) and each curve's fixed
        points.

    Raises
    ------
    InvalidCurveError
        An entry is not a curve, a curve crosses itself, two curves overlap
        along a stretch or touch tangentially (meet at an angle below
        :data:`MIN_ANGLE`); the message names both curves and the place.

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> net = find_intersections([Curve([[0, 0], [2, 2]], kind="polyline"),
    ...                           Curve([[0, 2], [2, 0]], kind="polyline")])
    >>> [(j.xy, j.curves) for j in net.junctions]
    [((1.0, 1.0), (0, 1))]
    >>> net.fixed_s[0].round(6).tolist()
    [0.0, 1.414214, 2.828427]
    >>> try:
    ...     find_intersections([Curve([[0, 0], [2, 0]], kind="polyline"),
    ...                         Curve([[1, 0], [3, 0]], kind="polyline")], names=["a", "b"])
    ... except InvalidCurveError as exc:
    ...     print(str(exc)[:19])
    a and b overlap alo
    """
    try:
        return _find(curves)
    except InvalidCurveError as exc:
        if names is None:
            raise
        raise InvalidCurveError(_renamed(str(exc), list(names))) from None


def _renamed(msg: str, names: list[str]) -> str:
    """``msg`` with each "curve <i>" this module wrote replaced by ``names[i]``."""

    def name(m: re.Match) -> str:
        i = int(m.group(1))
        return names[i] if i < len(names) else m.group(0)

    return re.sub(r"\bcurve (\d+)\b", name, msg)


def _find(curves: Sequence) -> Network:
    """:func:`find_intersections` with the curves called by their index."""
    geoms = _checked(curves)
    if not geoms:
        return Network((), (), (), (), 0.0)
    tol = _tolerance(geoms)
    chains = [_chain(g, tol) for g in geoms]
    hits = _end_hits(geoms, tol)
    hits += _polyline_hits(geoms, chains, tol)
    found, contacts = _spline_hits(geoms, chains, tol)
    hits += found
    junctions = _cluster(hits, geoms, tol)
    _check_angles(junctions, geoms)
    _check_contacts(contacts, junctions, geoms, tol)
    fixed = tuple(_fixed_points(i, g, junctions, tol) for i, g in enumerate(geoms))
    ordered = sorted(junctions, key=lambda j: (j.curves[0], j.s[0], j.xy))
    lengths = tuple(g.length for g in geoms)
    return Network(tuple(ordered), fixed, lengths, tuple(g.closed for g in geoms), tol)


def box_pairs(lo_a, hi_a, lo_b, hi_b) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``(i, j)`` of boxes ``a[i]`` and ``b[j]`` that overlap (closed boxes).

    A uniform grid: each box is registered in the cells it covers (the cell
    is made coarser until that is at most a few cells per box), and pairs are
    formed per cell by sorting, so the cost follows the number of boxes and
    of overlapping pairs, not their product.

    Examples
    --------
    >>> import numpy as np
    >>> lo = np.array([[0.0, 0.0], [5.0, 5.0]]); hi = lo + 1.0
    >>> [v.tolist() for v in box_pairs(lo, hi, lo + 0.5, hi + 0.5)]
    [[0, 1], [0, 1]]
    """
    lo_a, hi_a, lo_b, hi_b = (
        np.asarray(v, dtype=np.float64).reshape(-1, 2) for v in (lo_a, hi_a, lo_b, hi_b)
    )
    none = (np.zeros(0, np.int64), np.zeros(0, np.int64))
    if len(lo_a) == 0 or len(lo_b) == 0:
        return none
    origin = np.minimum(lo_a.min(axis=0), lo_b.min(axis=0))
    span = float(np.max(np.maximum(hi_a.max(axis=0), hi_b.max(axis=0)) - origin))
    # The cell: the typical box of the set with the larger boxes, coarsened
    # until the boxes cover at most a few cells each on average.
    med = [float(np.median(np.max(h - lo, axis=1))) for lo, h in ((lo_a, hi_a), (lo_b, hi_b))]
    cell = max(*med, span / 1024.0, 1e-300)
    n_boxes = len(lo_a) + len(lo_b)
    while _n_cells(lo_a, hi_a, origin, cell) + _n_cells(lo_b, hi_b, origin, cell) > (
        16 * n_boxes + 64
    ) and (cell <= span):
        cell *= 2.0
    (key_a, ia), (key_b, ib) = _cells(lo_a, hi_a, origin, cell), _cells(lo_b, hi_b, origin, cell)
    order = np.argsort(key_b, kind="stable")
    key_b, ib = key_b[order], ib[order]
    first = np.searchsorted(key_b, key_a, side="left")
    count = np.searchsorted(key_b, key_a, side="right") - first
    rows = np.repeat(np.arange(len(key_a)), count)
    offs = np.arange(len(rows)) - np.repeat(np.cumsum(count) - count, count)
    pa, pb, key = ia[rows], ib[first[rows] + offs], key_a[rows]
    # A pair shares every cell its boxes' overlap covers; keep it only in the
    # cell holding the overlap's lower corner (the larger of the two boxes'
    # lower-corner cells, floor being monotone), so each pair comes once.
    ga = np.floor((lo_a - origin) / cell).astype(np.int64)
    gb = np.floor((lo_b - origin) / cell).astype(np.int64)
    gx = np.maximum(ga[:, 0][pa], gb[:, 0][pb])
    gy = np.maximum(ga[:, 1][pa], gb[:, 1][pb])
    once = gx * _KEY + gy == key
    pa, pb = pa[once], pb[once]
    ok = lo_a[:, 0][pa] <= hi_b[:, 0][pb]
    ok &= lo_b[:, 0][pb] <= hi_a[:, 0][pa]
    ok &= lo_a[:, 1][pa] <= hi_b[:, 1][pb]
    ok &= lo_b[:, 1][pb] <= hi_a[:, 1][pa]
    pa, pb = pa[ok], pb[ok]
    order = np.argsort(pa * len(lo_b) + pb, kind="stable")
    return pa[order], pb[order]


def _n_cells(lo, hi, origin, cell) -> int:
    n = np.floor((hi - origin) / cell) - np.floor((lo - origin) / cell) + 1.0
    return int(np.sum(n[:, 0] * n[:, 1]))


def _cells(lo, hi, origin, cell) -> tuple[np.ndarray, np.ndarray]:
    """(cell key, box index) for every grid cell each box covers."""
    i0 = np.floor((lo - origin) / cell).astype(np.int64)
    i1 = np.floor((hi - origin) / cell).astype(np.int64)
    nx, ny = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
    n = nx * ny
    box = np.repeat(np.arange(len(lo)), n)
    k = np.arange(len(box)) - np.repeat(np.cumsum(n) - n, n)
    gx = i0[box, 0] + k % nx[box]
    gy = i0[box, 1] + k // nx[box]
    return gx * _KEY + gy, box


# ------------------------------------------------------------ preparation
def _checked(curves) -> list[SimpleNamespace]:
    try:
        items = list(curves)
    except TypeError:
        msg = f"curves must be a sequence of Curve objects, got {type(curves).__name__}"
        raise InvalidCurveError(msg) from None
    geoms = []
    for k, c in enumerate(items):
        if not all(hasattr(c, a) for a in ("xy", "tangent", "closest", "corner_s", "polyline")):
            msg = f"curve {k} is not a Curve (got {type(c).__name__})"
            raise InvalidCurveError(msg)
        g = _geometry(c)
        if g.self_intersects():
            msg = f"curve {k} intersects itself: split it into pieces that do not cross"
            raise InvalidCurveError(msg)
        geoms.append(g)
    return geoms


def _tolerance(geoms) -> float:
    lo = np.min([g.lo for g in geoms], axis=0)
    hi = np.max([g.hi for g in geoms], axis=0)
    magnitude = float(np.max(np.abs(np.concatenate([lo, hi]))))
    return REL_TOL * float(np.hypot(*(hi - lo))) + 16.0 * _EPS * magnitude


def _chain(g, tol: float) -> SimpleNamespace:
    """Sample arc lengths and points of a curve: a polyline's corners, a spline's flat pieces."""
    if g.kind == "polyline":
        s = g.corner_s
        p = g.points
        if g.closed:
            s, p = np.append(s, g.length), np.vstack([p, p[:1]])
        return SimpleNamespace(s=s, p=p)
    n0 = max(16, 4 * g.n_control)
    s, p = g.samples(g.length / n0)
    for _ in range(12):  # split pieces over which the tangent turns more than 0.2 rad
        turn = _turn(g, s[:-1], s[1:])
        bad = np.flatnonzero((turn > 0.2) & (np.diff(s) > 1e3 * tol))
        if len(bad) == 0:
            break
        mid = 0.5 * (s[bad] + s[bad + 1])
        s = np.insert(s, bad + 1, mid)
        p = np.insert(p, bad + 1, g.xy(mid), axis=0)
    return SimpleNamespace(s=s, p=p)


def _turn(g, s0, s1) -> np.ndarray:
    """Tangent turn over pieces ``[s0, s1]`` estimated at their ends and middle."""
    t0, tm, t1 = g.tangent(s0), g.tangent(0.5 * (s0 + s1)), g.tangent(s1)
    return _angle(t0, tm) + _angle(tm, t1)


def _angle(u, v) -> np.ndarray:
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return np.abs(np.arctan2(cross, np.sum(u * v, axis=1)))


def _s_on_segment(p, a, b, sa, sb) -> float:
    """Arc length of ``p`` on the straight piece from ``a`` (at ``sa``) to ``b`` (at ``sb``)."""
    if p[0] == a[0] and p[1] == a[1]:
        return float(sa)
    if p[0] == b[0] and p[1] == b[1]:
        return float(sb)
    return float(min(max(sa + np.hypot(*(np.asarray(p) - a)), sa), sb))


# Each hit is (point, rank, ((curve, s), (curve, s))): rank orders which
# point a junction takes (0: a curve end, 1: an input corner, 2: an exact
# polyline crossing, 3: a refined spline crossing).
def _end_hits(geoms, tol: float) -> list:
    """End points of open curves lying on another curve (T-junctions, shared ends)."""
    hits = []
    ends = [(i, e) for i, g in enumerate(geoms) if not g.closed for e in (0.0, g.length)]
    if not ends:
        return hits
    pts = np.array([geoms[i].xy([e])[0] for i, e in ends])
    for j, g in enumerate(geoms):
        near = np.flatnonzero(np.all((pts >= g.lo - tol) & (pts <= g.hi + tol), axis=1))
        near = [k for k in near if ends[k][0] != j]
        if not near:
            continue
        s, d = g.closest(pts[near])
        for k, sj, dj in zip(near, s.tolist(), d.tolist(), strict=True):
            if dj <= tol:
                i, e = ends[k]
                hits.append((tuple(pts[k].tolist()), 0, ((i, e), (j, sj))))
    return hits


# ------------------------------------------------------ polyline with polyline
def _segments(chains, idx) -> SimpleNamespace:
    cur = np.concatenate([np.full(len(chains[i].s) - 1, i) for i in idx]).astype(np.int64)
    a = np.vstack([chains[i].p[:-1] for i in idx])
    b = np.vstack([chains[i].p[1:] for i in idx])
    sa = np.concatenate([chains[i].s[:-1] for i in idx])
    sb = np.concatenate([chains[i].s[1:] for i in idx])
    return SimpleNamespace(cur=cur, a=a, b=b, sa=sa, sb=sb)


def _polyline_hits(geoms, chains, tol: float) -> list:
    poly = [i for i, g in enumerate(geoms) if g.kind == "polyline"]
    if len(poly) < 2:
        return []
    seg = _segments(chains, poly)
    lo, hi = np.minimum(seg.a, seg.b), np.maximum(seg.a, seg.b)
    ia, ib = box_pairs(lo, hi, lo, hi)
    keep = seg.cur[ia] < seg.cur[ib]
    ia, ib = ia[keep], ib[keep]
    a0, a1, b0, b1 = seg.a[ia], seg.b[ia], seg.a[ib], seg.b[ib]
    o1 = orient2d_signs(a0[:, 0], a0[:, 1], a1[:, 0], a1[:, 1], b0[:, 0], b0[:, 1])
    o2 = orient2d_signs(a0[:, 0], a0[:, 1], a1[:, 0], a1[:, 1], b1[:, 0], b1[:, 1])
    o3 = orient2d_signs(b0[:, 0], b0[:, 1], b1[:, 0], b1[:, 1], a0[:, 0], a0[:, 1])
    o4 = orient2d_signs(b0[:, 0], b0[:, 1], b1[:, 0], b1[:, 1], a1[:, 0], a1[:, 1])
    meet = (o1.astype(int) * o2 <= 0) & (o3.astype(int) * o4 <= 0)
    hits = []
    for k in np.flatnonzero(meet).tolist():
        x, y = int(ia[k]), int(ib[k])
        sides = (seg.cur[x], seg.a[x], seg.b[x], seg.sa[x], seg.sb[x])
        other = (seg.cur[y], seg.a[y], seg.b[y], seg.sa[y], seg.sb[y])
        if o1[k] == 0 and o2[k] == 0:
            hits += _collinear(sides, other, geoms)
        elif o1[k] * o2[k] < 0 and o3[k] * o4[k] < 0:
            p = _exact_crossing(seg.a[x], seg.b[x], seg.a[y], seg.b[y])
            hits.append((p, 2, (_on(sides, p), _on(other, p))))
        else:  # an end of one segment lies on the other
            for o, pt in (
                (o1[k], seg.a[y]),
                (o2[k], seg.b[y]),
                (o3[k], seg.a[x]),
                (o4[k], seg.b[x]),
            ):
                if o == 0:
                    p = tuple(pt.tolist())
                    hits.append((p, _rank(p, geoms), (_on(sides, p), _on(other, p))))
    return hits


def _on(side, p) -> tuple[int, float]:
    cur, a, b, sa, sb = side
    return int(cur), _s_on_segment(p, a, b, sa, sb)


def _rank(p, geoms) -> int:
    """0 when ``p`` is the end point of an open curve, else 1 (an input corner)."""
    for g in geoms:
        if not g.closed and (tuple(g.points[0]) == p or tuple(g.points[-1]) == p):
            return 0
    return 1


def _collinear(sa_, sb_, geoms) -> list:
    """Two collinear segments: an overlap (an error) or one shared end point."""
    (ca, a0, a1, *_), (cb, b0, b1, *_) = sa_, sb_
    axis = int(abs(a1[0] - a0[0]) < abs(a1[1] - a0[1]))
    la, ha = sorted((a0[axis], a1[axis]))
    lb, hb = sorted((b0[axis], b1[axis]))
    lo, hi = max(la, lb), min(ha, hb)
    if lo > hi:
        return []
    if lo < hi:
        ends = [q for q in (a0, a1, b0, b1) if lo <= q[axis] <= hi]
        q0 = min(ends, key=lambda q: q[axis])
        q1 = max(ends, key=lambda q: q[axis])
        _raise_overlap(int(ca), int(cb), float(np.hypot(*(q1 - q0))), 0.5 * (q0 + q1))
    p = next(tuple(q.tolist()) for q in (a0, a1) if q[axis] == lo)
    return [(p, _rank(p, geoms), (_on(sa_, p), _on(sb_, p)))]


def _raise_overlap(i: int, j: int, length: float, where) -> None:
    i, j = sorted((i, j))
    msg = (
        f"curve {i} and curve {j} overlap along {length:.3g} of length near "
        f"({where[0]:.6g}, {where[1]:.6g}): curves may cross or meet at points, "
        "not share a stretch (merge them into one curve)"
    )
    raise InvalidCurveError(msg)


def _exact_crossing(a0, a1, b0, b1) -> tuple[float, float]:
    """The crossing point of segments a and b computed exactly, rounded once per coordinate."""
    vals = [float(v) for v in (*a0, *a1, *b0, *b1)]
    ratios = [v.as_integer_ratio() for v in vals]
    den = max(d for _, d in ratios)
    ax0, ay0, ax1, ay1, bx0, by0, bx1, by1 = (n * (den // d) for n, d in ratios)
    ux, uy, vx, vy = ax1 - ax0, ay1 - ay0, bx1 - bx0, by1 - by0
    det = ux * vy - uy * vx
    num = (bx0 - ax0) * vy - (by0 - ay0) * vx  # t = num / det along a
    # x = ax0 + t ux, in units of 1/den: correctly rounded by int true division.
    x = (ax0 * det + num * ux) / (det * den)
    y = (ay0 * det + num * uy) / (det * den)
    return float(x), float(y)


# ------------------------------------------------------------ with a spline
def _spline_hits(geoms, chains, tol: float) -> tuple[list, list]:
    """Crossings of pairs involving a spline, and the unresolved contacts."""
    if all(g.kind == "polyline" for g in geoms):
        return [], []
    seg = _segments(chains, range(len(geoms)))
    lo, hi = _enclosure(seg.a, seg.b, seg.sb - seg.sa, tol)
    ia, ib = box_pairs(lo, hi, lo, hi)
    spline = np.array([g.kind == "spline" for g in geoms])
    keep = (seg.cur[ia] < seg.cur[ib]) & (spline[seg.cur[ia]] | spline[seg.cur[ib]])
    ia, ib = ia[keep], ib[keep]
    fr = SimpleNamespace(
        ca=seg.cur[ia], sa0=seg.sa[ia], sa1=seg.sb[ia], pa0=seg.a[ia], pa1=seg.b[ia],
        cb=seg.cur[ib], sb0=seg.sa[ib], sb1=seg.sb[ib], pb0=seg.a[ib], pb1=seg.b[ib],
    )  # fmt: skip
    leaf = _LEAF * tol
    hits, contacts = [], []
    while len(fr.ca):
        fr = _near(fr, tol)
        if len(fr.ca) > _MAX_PAIRS:
            _raise_crowded(fr, geoms, tol)
        ta = _turn_of(geoms, fr.ca, fr.sa0, fr.sa1)
        tb = _turn_of(geoms, fr.cb, fr.sb0, fr.sb1)
        phi = _line_angle(fr.pa1 - fr.pa0, fr.pb1 - fr.pb0)
        simple = phi > 1.5 * (ta + tb) + 1e-12
        la, lb = fr.sa1 - fr.sa0, fr.sb1 - fr.sb0
        small = ~simple & (np.maximum(la, lb) <= leaf)
        for mask, strict in ((simple, True), (small, False)):
            h, c = _newton(geoms, _take(fr, mask), tol, strict)
            hits += h
            contacts += c
        fr = _split(geoms, _take(fr, ~simple & ~small))
    return hits, contacts


def _enclosure(a, b, arc, tol) -> tuple[np.ndarray, np.ndarray]:
    """Bounding boxes of the ellipses with foci ``a``, ``b`` and major axis ``arc``.

    Every point of a curve piece of arc length ``arc`` between ``a`` and
    ``b`` lies in that ellipse (its distances to the two foci add up to at
    most the arc length), so the boxes are rigorous; ``tol`` pads the arc
    length (whose quadrature error is far smaller) and the boxes.
    """
    c = np.hypot(*(b - a).T)
    big = 0.5 * (arc + tol) + tol
    small = _sagitta(a, b, arc, tol)
    u = np.where(c[:, None] > 0, (b - a) / np.where(c > 0, c, 1.0)[:, None], 0.0)
    hx = np.sqrt((big * u[:, 0]) ** 2 + (small * u[:, 1]) ** 2)
    hy = np.sqrt((big * u[:, 1]) ** 2 + (small * u[:, 0]) ** 2)
    m = 0.5 * (a + b)
    h = np.column_stack([np.maximum(hx, small), np.maximum(hy, small)])
    return m - h, m + h


def _sagitta(a, b, arc, tol) -> np.ndarray:
    """Rigorous bound on the distance of a piece from its chord: the ellipse's semi-minor axis.

    (A point of the ellipse beyond an end of the chord is at most
    ``(arc**2 - c**2) / (2 arc)`` from it, which is less.)
    """
    c = np.hypot(*(b - a).T)
    arc = arc + tol
    return 0.5 * np.sqrt(np.maximum(arc * arc - c * c, 0.0)) + tol


def _take(fr, mask) -> SimpleNamespace:
    return SimpleNamespace(**{k: v[mask] for k, v in vars(fr).items()})


def _near(fr, tol) -> SimpleNamespace:
    """The pairs whose pieces may touch: chord distance within the two sagittas."""
    ha = _sagitta(fr.pa0, fr.pa1, fr.sa1 - fr.sa0, tol)
    hb = _sagitta(fr.pb0, fr.pb1, fr.sb1 - fr.sb0, tol)
    d = segment_distance(fr.pa0, fr.pa1, fr.pb0, fr.pb1)
    return _take(fr, d <= ha + hb + tol)


def segment_distance(a0, a1, b0, b1) -> np.ndarray:
    """Distances between segments ``a0 a1`` and ``b0 b1`` (rows), 0 when they cross.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.zeros((1, 2))
    >>> segment_distance(z, z + [1, 0], z + [0, 1], z + [1, 2]).tolist()
    [1.0]
    """
    d = np.minimum.reduce(
        [_point_segment(a0, b0, b1), _point_segment(a1, b0, b1),
         _point_segment(b0, a0, a1), _point_segment(b1, a0, a1)]
    )  # fmt: skip
    u, v, w = a1 - a0, b1 - b0, b0 - a0
    den = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * v[:, 1] - w[:, 1] * v[:, 0]) / den
        r = (w[:, 0] * u[:, 1] - w[:, 1] * u[:, 0]) / den
    cross = (den != 0) & (t >= 0) & (t <= 1) & (r >= 0) & (r <= 1)
    return np.where(cross, 0.0, d)


def _point_segment(p, a, b) -> np.ndarray:
    e = b - a
    ee = np.sum(e * e, axis=1)
    w = np.clip(np.sum((p - a) * e, axis=1) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    return np.hypot(*(a + w[:, None] * e - p).T)


def _line_angle(u, v) -> np.ndarray:
    """Angle in [0, pi/2] between the lines along ``u`` and ``v``."""
    cross = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    dot = np.abs(np.sum(u * v, axis=1))
    return np.arctan2(cross, dot)


def _per_curve(geoms, cur, fn, *args) -> np.ndarray:
    """``fn(geom, *args[rows])`` evaluated curve by curve and put back in row order."""
    out = None
    for c in np.unique(cur).tolist():
        rows = np.flatnonzero(cur == c)
        val = fn(geoms[c], *(a[rows] for a in args))
        if out is None:
            out = np.zeros((len(cur),) + np.shape(val)[1:])
        out[rows] = val
    return np.zeros((0,)) if out is None else out


def _turn_of(geoms, cur, s0, s1) -> np.ndarray:
    return _per_curve(
        geoms, cur, lambda g, a, b: _turn(g, a, b) if g.kind == "spline" else 0 * a, s0, s1
    )


def _split(geoms, fr) -> SimpleNamespace:
    """Halve the longer piece of each pair (two child pairs per pair)."""
    if len(fr.ca) == 0:
        return fr
    first = (fr.sa1 - fr.sa0) >= (fr.sb1 - fr.sb0)
    out = {k: np.concatenate([v, v]) for k, v in vars(fr).items()}
    n = len(fr.ca)
    for side, rows in (("a", np.flatnonzero(first)), ("b", np.flatnonzero(~first))):
        if len(rows) == 0:
            continue
        cur, s0, s1 = (getattr(fr, k)[rows] for k in (f"c{side}", f"s{side}0", f"s{side}1"))
        mid = 0.5 * (s0 + s1)
        pm = _per_curve(geoms, cur, lambda g, s: g.xy(s), mid)
        out[f"s{side}1"][rows] = mid
        out[f"p{side}1"][rows] = pm
        out[f"s{side}0"][rows + n] = mid
        out[f"p{side}0"][rows + n] = pm
    return SimpleNamespace(**out)


def _newton(geoms, fr, tol: float, strict: bool) -> tuple[list, list]:
    """Refine the crossing of each pair by Newton's method on the two arc lengths.

    ``strict``: the pair is simple (at most one crossing), so a pair without
    a root has none.  Otherwise (unresolved tiny pieces) a root at a small
    angle or a near miss within ``tol`` is a contact.
    """
    if len(fr.ca) == 0:
        return [], []
    s, t = _chord_start(fr)
    la, lb = fr.sa1 - fr.sa0, fr.sb1 - fr.sb0
    lo_s, hi_s = _bounds(geoms, fr.ca, fr.sa0 - la, fr.sa1 + la)
    lo_t, hi_t = _bounds(geoms, fr.cb, fr.sb0 - lb, fr.sb1 + lb)
    length = np.array([g.length for g in geoms])
    act = np.arange(len(s))
    for _ in range(_NEWTON_STEPS):
        ca, cb, sa, tb_ = fr.ca[act], fr.cb[act], s[act], t[act]
        pa = _per_curve(geoms, ca, lambda g, x: g.xy(x), sa)
        pb = _per_curve(geoms, cb, lambda g, x: g.xy(x), tb_)
        ta = _per_curve(geoms, ca, lambda g, x: g.tangent(x), sa)
        tb = _per_curve(geoms, cb, lambda g, x: g.tangent(x), tb_)
        f = pa - pb
        det = ta[:, 1] * tb[:, 0] - ta[:, 0] * tb[:, 1]  # of the Jacobian [ta, -tb]
        ok = np.abs(det) > 1e-300
        safe = np.where(ok, det, 1.0)
        ds = np.where(ok, (f[:, 0] * tb[:, 1] - f[:, 1] * tb[:, 0]) / safe, 0.0)
        dt = np.where(ok, (ta[:, 1] * f[:, 0] - ta[:, 0] * f[:, 1]) / safe, 0.0)
        s[act] = np.clip(sa + ds, lo_s[act], hi_s[act])
        t[act] = np.clip(tb_ + dt, lo_t[act], hi_t[act])
        # Converged to rounding (or stuck at an end of the search interval).
        small = 8.0 * _EPS * (length[ca] + length[cb])
        moving = ok & ((np.abs(s[act] - sa) > small) | (np.abs(t[act] - tb_) > small))
        act = act[moving]
        if len(act) == 0:
            break
    pa = _per_curve(geoms, fr.ca, lambda g, x: g.xy(x), s)
    pb = _per_curve(geoms, fr.cb, lambda g, x: g.xy(x), t)
    ta = _per_curve(geoms, fr.ca, lambda g, x: g.tangent(x), s)
    tb = _per_curve(geoms, fr.cb, lambda g, x: g.tangent(x), t)
    gap = np.hypot(*(pa - pb).T)
    angle = _line_angle(ta, tb)
    hits, contacts = [], []
    for k in np.flatnonzero(gap <= tol).tolist():
        if strict or angle[k] >= MIN_ANGLE:
            p = 0.5 * (pa[k] + pb[k])
            side = (
                (int(fr.ca[k]), _wrap(geoms, fr.ca[k], s[k])),
                (int(fr.cb[k]), _wrap(geoms, fr.cb[k], t[k])),
            )
            hits.append((tuple(p.tolist()), 3, side))
    if not strict:
        d = segment_distance(fr.pa0, fr.pa1, fr.pb0, fr.pb1)
        for k in np.flatnonzero((d <= tol) | (gap <= tol)).tolist():
            if gap[k] <= tol and angle[k] >= MIN_ANGLE:
                continue
            contacts.append(
                (
                    int(fr.ca[k]),
                    float(fr.sa0[k]),
                    float(fr.sa1[k]),
                    int(fr.cb[k]),
                    tuple(fr.pa0[k].tolist()),
                )
            )
    return hits, contacts


def _chord_start(fr) -> tuple[np.ndarray, np.ndarray]:
    """Start values: where the chords cross (or come closest), as arc lengths."""
    u, v, w = fr.pa1 - fr.pa0, fr.pb1 - fr.pb0, fr.pb0 - fr.pa0
    den = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    ok = np.abs(den) > 0
    safe = np.where(ok, den, 1.0)
    wa = np.where(ok, (w[:, 0] * v[:, 1] - w[:, 1] * v[:, 0]) / safe, 0.5)
    wb = np.where(ok, (w[:, 0] * u[:, 1] - w[:, 1] * u[:, 0]) / safe, 0.5)
    wa, wb = np.clip(wa, 0.0, 1.0), np.clip(wb, 0.0, 1.0)
    return fr.sa0 + wa * (fr.sa1 - fr.sa0), fr.sb0 + wb * (fr.sb1 - fr.sb0)


def _bounds(geoms, cur, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """Newton's search interval: near the piece, inside an open curve."""
    length = np.array([g.length for g in geoms])[cur]
    closed = np.array([g.closed for g in geoms])[cur]
    return np.where(closed, lo, np.maximum(lo, 0.0)), np.where(closed, hi, np.minimum(hi, length))


def _wrap(geoms, c, s) -> float:
    g = geoms[int(c)]
    return float(np.mod(s, g.length)) if g.closed else float(s)


def _raise_crowded(fr, geoms, tol) -> None:
    """Too many unresolved piece pairs: the curves share a stretch (or nearly)."""
    key = fr.ca * len(geoms) + fr.cb
    vals, counts = np.unique(key, return_counts=True)
    k = int(vals[np.argmax(counts)])
    i, j = k // len(geoms), k % len(geoms)
    rows = np.flatnonzero(key == k)
    s0, s1 = fr.sa0[rows], fr.sa1[rows]
    order = np.argsort(s0)
    s0, s1 = s0[order], np.maximum.accumulate(s1[order])
    covered = float(
        np.sum(np.maximum(0.0, s1 - np.maximum(s0, np.concatenate([[s0[0]], s1[:-1]]))))
    )
    mid = geoms[i].xy(0.5 * (fr.sa0[rows] + fr.sa1[rows]))
    _, d = geoms[j].closest(mid)
    where = mid[len(mid) // 2]
    if float(np.median(d)) <= tol:
        _raise_overlap(i, j, covered, where)
    msg = (
        f"curve {i} and curve {j} run within {float(np.median(d)):.3g} of each other along "
        f"{covered:.3g} of length near ({where[0]:.6g}, {where[1]:.6g}): closer than can be "
        "resolved; merge them or move them apart"
    )
    raise InvalidCurveError(msg)


# ------------------------------------------------------------ junctions
def _cluster(hits, geoms, tol: float) -> list[Junction]:
    """Hits closer than ``tol`` are one junction; its point is the best-ranked hit's."""
    if not hits:
        return []
    pts = np.array([h[0] for h in hits], dtype=np.float64)
    ia, ib = box_pairs(pts - tol, pts + tol, pts - tol, pts + tol)
    parent = list(range(len(hits)))

    def root(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in zip(ia.tolist(), ib.tolist(), strict=True):
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for k in range(len(hits)):
        groups.setdefault(root(k), []).append(k)
    return [_junction([hits[k] for k in members], geoms, tol) for members in groups.values()]


def _junction(members, geoms, tol) -> Junction:
    best = min(members, key=lambda h: (h[1], h[2][0][0], h[0]))
    xy = best[0]
    per: dict[int, list[tuple[int, float]]] = {}
    for _, rank, sides in members:
        for c, s in sides:
            per.setdefault(c, []).append((0 if rank == 0 and _is_end(geoms[c], s) else rank, s))
    curves, ss = [], []
    for c in sorted(per):
        g = geoms[c]
        vals = sorted(per[c])
        picked = [vals[0][1]]
        for _, s in vals[1:]:
            if all(_along(g, s, q) > 1e3 * tol for q in picked):
                if g.closed or not (_is_end(g, s) and all(_is_end(g, q) for q in picked)):
                    msg = (
                        f"curve {c} passes twice through ({xy[0]:.6g}, {xy[1]:.6g}) "
                        f"(at arc lengths {picked[0]:.6g} and {s:.6g})"
                    )
                    raise InvalidCurveError(msg)
                picked.append(s)
        for s in picked:
            curves.append(c)
            ss.append(_snap(g, s, tol))
    if best[1] > 1:  # no input point yet: a polyline corner the junction snapped to is one
        for c, s in zip(curves, ss, strict=True):
            g = geoms[c]
            if g.kind == "polyline" and s in g.corner_s:
                xy = tuple(g.points[int(np.searchsorted(g.corner_s, s))].tolist())
                break
    return Junction((float(xy[0]), float(xy[1])), tuple(curves), tuple(ss))


def _is_end(g, s) -> bool:
    return not g.closed and (s == 0.0 or s == g.length)


def _along(g, s, q) -> float:
    d = abs(s - q)
    return min(d, g.length - d) if g.closed else d


def _snap(g, s: float, tol: float) -> float:
    """An arc length within ``tol`` of a corner (or an end) is that corner."""
    cands = np.append(g.corner_s, g.length)
    k = int(np.argmin(np.abs(cands - s)))
    s = float(cands[k]) if abs(cands[k] - s) <= tol else float(s)
    return 0.0 if g.closed and s >= g.length else s


def _directions(g, s: float, tangent=None) -> np.ndarray:
    """Unit directions in which the curve leaves the point at ``s`` (one at an end, else two)."""
    if g.kind == "polyline":
        dirs = []
        chain_s = np.append(g.corner_s, g.length) if g.closed else g.corner_s
        pts = np.vstack([g.points, g.points[:1]]) if g.closed else g.points
        here = g.xy([s])[0]
        k = int(np.searchsorted(chain_s, s, side="right")) - 1
        on_corner = chain_s[k] == s
        nxt = k + 1 if k + 1 < len(pts) else (1 if g.closed else None)
        if nxt is not None and not (not g.closed and s == g.length):
            dirs.append(pts[nxt] - here)
        if on_corner:
            prv = k - 1 if k > 0 else (len(pts) - 2 if g.closed else None)
            if prv is not None:
                dirs.append(pts[prv] - here)
        else:
            dirs.append(pts[k] - here)
        d = np.array(dirs)
        return d / np.hypot(*d.T)[:, None]
    t = g.tangent([s])[0] if tangent is None else tangent
    if _is_end(g, s):
        return np.array([t if s == 0.0 else -t])
    return np.array([t, -t])


def _check_angles(junctions, geoms) -> None:
    """Two curves leaving a junction in (nearly) the same direction touch tangentially."""
    tangents = _junction_tangents(junctions, geoms)
    for j in junctions:
        dirs = [
            (c, d)
            for c, s in zip(j.curves, j.s, strict=True)
            for d in _directions(geoms[c], s, tangents.get((c, s)))
        ]
        for x in range(len(dirs)):
            for y in range(x + 1, len(dirs)):
                (ci, di), (cj, dj) = dirs[x], dirs[y]
                if ci == cj:
                    continue
                ang = float(np.arctan2(abs(di[0] * dj[1] - di[1] * dj[0]), di @ dj))
                if ang < MIN_ANGLE:
                    msg = (
                        f"curve {ci} and curve {cj} touch tangentially at "
                        f"({j.xy[0]:.6g}, {j.xy[1]:.6g}) (they meet at an angle of {ang:.2g} rad, "
                        f"below {MIN_ANGLE:g}); curves must cross or meet at an angle"
                    )
                    raise InvalidCurveError(msg)


def _junction_tangents(junctions, geoms) -> dict:
    """Unit tangents of the splines at their junctions, one :meth:`tangent` call per curve."""
    per: dict[int, list[float]] = {}
    for j in junctions:
        for c, s in zip(j.curves, j.s, strict=True):
            if geoms[c].kind == "spline":
                per.setdefault(c, []).append(s)
    out = {}
    for c, ss in per.items():
        for s, tv in zip(ss, geoms[c].tangent(np.array(ss)), strict=True):
            out[(c, s)] = tv
    return out


def _check_contacts(contacts, junctions, geoms, tol) -> None:
    """Unresolved contacts not explained by a junction of both curves are errors."""
    reach = (4.0 * _LEAF + 2.0) * tol
    bad: dict[tuple[int, int], list] = {}
    for ca, s0, s1, cb, p in contacts:
        near = any(
            ca in j.curves and cb in j.curves and np.hypot(p[0] - j.xy[0], p[1] - j.xy[1]) <= reach
            for j in junctions
        )
        if not near:
            bad.setdefault((ca, cb), []).append((s0, s1, p))
    for (ca, cb), rows in sorted(bad.items()):
        s_lo = min(r[0] for r in rows)
        s_hi = max(r[1] for r in rows)
        p = rows[len(rows) // 2][2]
        if s_hi - s_lo > 8.0 * _LEAF * tol:
            _raise_overlap(ca, cb, s_hi - s_lo, p)
        msg = (
            f"curve {ca} and curve {cb} touch tangentially near ({p[0]:.6g}, {p[1]:.6g}): "
            f"they come within {tol:.2g} of each other without crossing at an angle; "
            "move them apart or make them cross"
        )
        raise InvalidCurveError(msg)


def _fixed_points(i, g, junctions, tol) -> np.ndarray:
    s = [float(v) for v in g.corner_s]
    s += [v for j in junctions for c, v in zip(j.curves, j.s, strict=True) if c == i]
    out = np.unique(np.array(s, dtype=np.float64))
    return out
