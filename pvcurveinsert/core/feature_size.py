"""Local feature size along curves, and the point spacing it caps.

Where two curves, or two parts of one curve, come closer than the length
scale, the points placed on them must be closer still, or the two chains
merge.  :func:`local_feature_size` gives, at sample arc lengths on each
curve, the distance to the nearest *other* curve part or boundary segment;
:func:`capped_spacing` turns it into the spacing ``min(LS, c * lfs)`` of
DESIGN.md §10.

What counts as "other" (the path rule): a point ``y`` counts for a sample
``x`` when the shortest path from ``x`` to ``y`` along the curves is longer
than ``K_PATH * |x - y|`` (``K_PATH = 2``).  The paths considered are along
the same curve (the shorter way round a closed curve), through one junction
shared with the other curve (a :class:`~.network.Network`), and, for a
boundary segment, along the curve to one of its end points lying on the
boundary and then straight to ``y``.  So a straight or gently curved curve
never sees itself, neither do two curves crossing or meeting, nor the legs of
a corner, at 60 degrees or more (``2 * asin(1 / (2 * K_PATH))``); the legs of
a sharper corner, a U-bend, a curve ending close to (not on) another do count.

The other parts are discretised into straight pieces at most ``radius / 16``
long: polylines and boundary segments exactly (their segments split), splines
by chords (also at most a 256th of their length), so a spline's distance is
within a chord's sagitta of the truth.  The rule judges each piece at its
point nearest to the sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from types import SimpleNamespace

import numpy as np

from .errors import InvalidCurveError, InvalidOptionError
from .network import REL_TOL, Network, _geometry, box_pairs, find_intersections

K_PATH = 2.0  # a part counts when the path to it is longer than K_PATH times its distance
C_DEFAULT = 0.5  # spacing = min(LS, c * lfs): two parts at distance d get about 2 points across
_QUERY_CHUNK = 16384


# The Curve API is read in one place, network._geometry.


# --------------------------------------------------------------- public API
def local_feature_size(
    curves: Sequence,
    samples: Sequence,
    boundary=None,
    network: Network | None = None,
    *,
    radius: float | None = None,
    return_parts: bool = False,
    k_path: float = K_PATH,
) -> list[np.ndarray] | tuple[list[np.ndarray], list[np.ndarray]]:
    """Distance from sample points of each curve to the nearest other curve part or boundary.

    Parameters
    ----------
    curves : sequence of Curve
        The curves of one insertion.
    samples : sequence of array_like of float
        Per curve, the arc lengths at which the feature size is wanted.
    boundary : (m, 2, 2) array_like of float, optional
        Segments (start, end) of the mesh boundary and holes.
    network : Network, optional
        The curves' junctions (:func:`~.network.find_intersections`, which
        is called when it is not given): parts meeting at a junction are
        seen through it by the path rule.
    radius : float, optional
        Farther parts are not searched; where none is nearer the result is
        ``inf``.  Pass ``max(LS) / c``: a larger feature size does not cap
        the spacing.  Default: the diagonal of the curves and the boundary.
    return_parts : bool, default: False
        Also return, per curve, what is nearest at each sample: the index
        of the other curve, -1 for the boundary, -2 for nothing.
    k_path : float, default: K_PATH
        The path rule's factor (at least 1): a larger one counts the legs
        of corners and crossings only when they are sharper,
        ``2 * atan(1 / k_path)`` (the pipeline's choice: see
        :mod:`.closeapproach`).

    Returns
    -------
    list of ndarray
        Per curve, the feature size at each sample (``inf`` when nothing
        counts within ``radius``); with ``return_parts``, ``(sizes, parts)``.

    Raises
    ------
    InvalidCurveError
        Wrong shapes, non-finite values, arc lengths outside the curve,
        a ``network`` of other curves.
    InvalidOptionError
        ``radius`` not a positive number.

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> a = Curve([[0, 0], [1, 0]], kind="polyline")
    >>> b = Curve([[0, 0.1], [1, 0.1]], kind="polyline")
    >>> [v.round(12).tolist() for v in local_feature_size([a, b], [[0.5], [0.2, 0.9]])]
    [[0.1], [0.1, 0.1]]
    """
    if not (isinstance(k_path, int | float) and k_path >= 1.0 and np.isfinite(k_path)):
        msg = f"k_path must be a finite number >= 1, got {k_path!r}"
        raise InvalidOptionError(msg)
    geoms = [_geometry(c) for c in curves]
    queries = _queries(geoms, samples)
    bnd = _boundary(boundary)
    if network is None:
        network = find_intersections(curves)
    _check_network(network, geoms)
    scale = _scale(geoms, bnd)
    radius = _radius(radius, scale)
    tol = REL_TOL * scale
    segs = _parts(geoms, bnd, radius)
    junction_rows = _junction_rows(network)
    contacts = _boundary_contacts(geoms, bnd, tol)
    out = np.full(len(queries.c), np.inf)
    part = np.full(len(queries.c), -2, dtype=np.int64)
    for lo in range(0, len(out), _QUERY_CHUNK):
        sl = slice(lo, lo + _QUERY_CHUNK)
        q = SimpleNamespace(p=queries.p[sl], c=queries.c[sl], s=queries.s[sl])
        out[sl], part[sl] = _nearest_counted(
            q, segs, geoms, junction_rows, contacts, radius, tol, float(k_path)
        )
    far = out > radius
    out[far], part[far] = np.inf, -2
    cuts = np.cumsum([len(np.atleast_1d(s)) for s in samples])[:-1]
    if return_parts:
        return np.split(out, cuts), np.split(part, cuts)
    return np.split(out, cuts)


def capped_spacing(ls, lfs, c: float = C_DEFAULT) -> np.ndarray:
    """The point spacing ``min(LS, c * lfs)`` of DESIGN.md §10.

    ``c = 0.5`` (the default) puts about two spacings across the gap between
    two parts at distance ``d``, so the nearest points of the two parts are
    twice as far from each other as from their neighbours on their own part:
    the two chains stay separate.

    Parameters
    ----------
    ls : array_like of float
        The length scale (eq. 2) at the samples; positive.
    lfs : array_like of float
        The local feature size at the same samples (:func:`local_feature_size`);
        positive, ``inf`` allowed.
    c : float, default: 0.5
        In ``(0, 1]``.

    Returns
    -------
    ndarray
        The capped spacing, same shape as ``ls``.

    Raises
    ------
    InvalidOptionError
        ``c`` out of range, shapes that differ, ``ls`` not positive and
        finite, ``lfs`` not positive (NaN included).

    Examples
    --------
    >>> capped_spacing([0.1, 0.1], [1.0, 0.05]).tolist()
    [0.1, 0.025]
    """
    if not (isinstance(c, int | float) and 0.0 < c <= 1.0):
        msg = f"c must be a number in (0, 1], got {c!r}"
        raise InvalidOptionError(msg)
    ls = np.asarray(ls, dtype=np.float64)
    lfs = np.asarray(lfs, dtype=np.float64)
    if ls.shape != lfs.shape:
        msg = f"ls and lfs must have the same shape, got {ls.shape} and {lfs.shape}"
        raise InvalidOptionError(msg)
    if not np.all(np.isfinite(ls) & (ls > 0)):
        msg = "ls must be positive and finite"
        raise InvalidOptionError(msg)
    if not np.all(lfs > 0):  # NaN fails too
        msg = "lfs must be positive (inf allowed)"
        raise InvalidOptionError(msg)
    return np.minimum(ls, c * lfs)


# ------------------------------------------------------------ preparation
def _queries(geoms, samples) -> SimpleNamespace:
    if len(samples) != len(geoms):
        msg = f"samples must give one array per curve ({len(geoms)}), got {len(samples)}"
        raise InvalidCurveError(msg)
    p, c, s = [np.zeros((0, 2))], [np.zeros(0, np.int64)], [np.zeros(0)]
    for i, (g, si) in enumerate(zip(geoms, samples, strict=True)):
        si = np.asarray(si, dtype=np.float64)
        if si.ndim != 1:
            si = np.atleast_1d(si)
            if si.ndim != 1:
                msg = f"samples of curve {i} must be a 1-d array of arc lengths"
                raise InvalidCurveError(msg)
        if not np.all(np.isfinite(si) & (si >= 0) & (si <= g.length)):
            msg = f"samples of curve {i} must be finite arc lengths in [0, {g.length:.6g}]"
            raise InvalidCurveError(msg)
        p.append(g.xy(si).reshape(-1, 2) if len(si) else np.zeros((0, 2)))
        c.append(np.full(len(si), i, dtype=np.int64))
        s.append(si)
    return SimpleNamespace(p=np.vstack(p), c=np.concatenate(c), s=np.concatenate(s))


def _boundary(boundary) -> np.ndarray:
    if boundary is None:
        return np.zeros((0, 2, 2))
    b = np.asarray(boundary, dtype=np.float64)
    if b.ndim != 3 or b.shape[1:] != (2, 2):
        msg = f"boundary must be an (m, 2, 2) array of segments, got shape {b.shape}"
        raise InvalidCurveError(msg)
    if not np.all(np.isfinite(b)):
        msg = "boundary segments must have finite coordinates"
        raise InvalidCurveError(msg)
    return b


def _check_network(network, geoms) -> None:
    if not isinstance(network, Network):
        msg = f"network must be a Network (find_intersections), got {type(network).__name__}"
        raise InvalidCurveError(msg)
    if len(network.lengths) != len(geoms) or any(
        abs(a - g.length) > 1e-12 * max(g.length, 1.0)
        for a, g in zip(network.lengths, geoms, strict=True)
    ):
        msg = "network was computed for other curves (number or lengths differ)"
        raise InvalidCurveError(msg)


def _scale(geoms, bnd) -> float:
    pts = [g.lo[None] for g in geoms] + [g.hi[None] for g in geoms] + [bnd.reshape(-1, 2)]
    allp = np.vstack(pts)
    if len(allp) == 0:
        return 1.0
    return max(float(np.hypot(*np.ptp(allp, axis=0))), 1e-300)


def _radius(radius, scale) -> float:
    if radius is None:
        return scale
    if not (isinstance(radius, int | float) and np.isfinite(radius) and radius > 0):
        msg = f"radius must be a positive number, got {radius!r}"
        raise InvalidOptionError(msg)
    return float(radius)


def _parts(geoms, bnd, radius) -> SimpleNamespace:
    """All curve parts and boundary segments as short segments (curve id -1: boundary).

    Every piece is at most ``radius / 16`` long (a spline's also at most a
    256th of its length): the path rule judges a piece at its nearest point,
    so the pieces must be short for the rule to see what lies along them.
    """
    rows = []
    step = radius / 16.0
    for i, g in enumerate(geoms):
        if g.kind == "polyline":
            s = np.append(g.corner_s, g.length) if g.closed else g.corner_s
            p = np.vstack([g.points, g.points[:1]]) if g.closed else g.points
        else:
            s, p = g.samples(min(step, g.length / 256.0))
        rows.append(_subdivide(p[:-1], p[1:], s[:-1], s[1:], i, step))
    if len(bnd):
        z = np.zeros(len(bnd))
        rows.append(_subdivide(bnd[:, 0], bnd[:, 1], z, z, -1, step))
    if not rows:
        return SimpleNamespace(a=np.zeros((0, 2)), b=np.zeros((0, 2)), c=np.zeros(0, np.int64),
                               s0=np.zeros(0), s1=np.zeros(0))  # fmt: skip
    return SimpleNamespace(
        **{k: np.concatenate([getattr(r, k) for r in rows]) for k in "a b c s0 s1".split()}
    )


def _subdivide(a, b, s0, s1, cur, max_len) -> SimpleNamespace:
    """Straight segments split into equal pieces no longer than ``max_len``."""
    n = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / max_len)).astype(np.int64)
    row = np.repeat(np.arange(len(a)), n)
    k = np.arange(len(row)) - np.repeat(np.cumsum(n) - n, n)
    w0, w1 = k / n[row], (k + 1) / n[row]
    e, ds = b - a, s1 - s0
    pa = np.where((w0 == 0)[:, None], a[row], a[row] + w0[:, None] * e[row])
    pb = np.where((w1 == 1)[:, None], b[row], a[row] + w1[:, None] * e[row])
    return SimpleNamespace(a=pa, b=pb, c=np.full(len(row), cur, dtype=np.int64),
                           s0=s0[row] + w0 * ds[row], s1=s0[row] + w1 * ds[row])  # fmt: skip


def _junction_rows(network) -> np.ndarray:
    """(curve x, s on x, curve y, s on y) for every ordered pair of curves through a junction."""
    rows = []
    for j in network.junctions:
        for ci, si in zip(j.curves, j.s, strict=True):
            for cj, sj in zip(j.curves, j.s, strict=True):
                if ci != cj:
                    rows.append((ci, si, cj, sj))
    return np.array(rows, dtype=np.float64).reshape(-1, 4)


def _boundary_contacts(geoms, bnd, tol) -> list[list[tuple[float, np.ndarray]]]:
    """Per curve, its end points lying on the boundary (within ``tol``): (arc length, point)."""
    out: list[list] = [[] for _ in geoms]
    if len(bnd) == 0:
        return out
    ends = [(i, e) for i, g in enumerate(geoms) if not g.closed for e in (0.0, g.length)]
    if not ends:
        return out
    pts = np.vstack([geoms[i].xy([e]) for i, e in ends])
    lo, hi = np.minimum(bnd[:, 0], bnd[:, 1]), np.maximum(bnd[:, 0], bnd[:, 1])
    qa, sb = box_pairs(pts - tol, pts + tol, lo, hi)
    d = _point_segment(pts[qa], bnd[sb, 0], bnd[sb, 1])
    for k in np.unique(qa[d <= tol]).tolist():
        i, e = ends[k]
        out[i].append((e, pts[k]))
    return out


# ------------------------------------------------------------------ search
def _nearest_counted(q, segs, geoms, junction_rows, contacts, radius, tol, k_path):
    """For each query, the smallest distance to a segment point that the path
    rule counts, and the curve of that segment (-1: boundary, -2: none)."""
    out = np.full(len(q.c), np.inf)
    part = np.full(len(q.c), -2, dtype=np.int64)
    if len(segs.c) == 0 or len(q.c) == 0:
        return out, part
    lo, hi = np.minimum(segs.a, segs.b), np.maximum(segs.a, segs.b)
    qi, si = box_pairs(q.p - radius, q.p + radius, lo, hi)
    if len(qi) == 0:
        return out, part
    a, e = segs.a[si], segs.b[si] - segs.a[si]
    ee = np.sum(e * e, axis=1)
    w = np.clip(np.sum((q.p[qi] - a) * e, axis=1) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    y = a + w[:, None] * e
    d = np.hypot(*(q.p[qi] - y).T)
    sy = segs.s0[si] + w * (segs.s1[si] - segs.s0[si])
    path = _path(q.c[qi], q.s[qi], segs.c[si], sy, y, geoms, junction_rows, contacts)
    # ``tol``: a part is never "other" by a rounding of its arc length.
    counted = np.flatnonzero(path > k_path * d + 16.0 * tol)
    # The nearest counted piece of each query: sort by (query, distance), keep the first.
    order = counted[np.lexsort((d[counted], qi[counted]))]
    first = order[np.r_[True, qi[order][1:] != qi[order][:-1]]] if len(order) else order
    out[qi[first]] = d[first]
    part[qi[first]] = segs.c[si[first]]
    return out, part


def _along(geoms, c, s, t) -> np.ndarray:
    """Distance along curve(s) ``c`` between arc lengths ``s`` and ``t`` (rows)."""
    length = np.fromiter((g.length for g in geoms), np.float64, len(geoms))[c]
    closed = np.fromiter((g.closed for g in geoms), bool, len(geoms))[c]
    d = np.abs(s - t)
    return np.where(closed, np.minimum(d, length - d), d)


def _path(cx, sx, cy, sy, y, geoms, junction_rows, contacts) -> np.ndarray:
    """Shortest path considered by the rule from (curve cx at sx) to point y (of part cy at sy).

    The rows are grouped by their pair of curves (one sort), so each junction
    and each boundary contact touches only the rows of its own two curves.
    """
    path = np.full(len(cx), np.inf)
    same = cx == cy
    path[same] = _along(geoms, cx[same], sx[same], sy[same])
    n = len(geoms) + 1
    key = cx * n + (cy + 1)  # cy = -1 (boundary) -> 0
    order = np.argsort(key, kind="stable")
    skey = key[order]

    def rows(ci: int, cj: int) -> np.ndarray:
        k = ci * n + (cj + 1)
        return order[np.searchsorted(skey, k, "left") : np.searchsorted(skey, k, "right")]

    for row in junction_rows:
        ci, si, cj, sj = int(row[0]), row[1], int(row[2]), row[3]
        m = rows(ci, cj)
        if len(m):
            via = _along(geoms, cx[m], sx[m], np.full(len(m), si))
            via += _along(geoms, cy[m], sy[m], np.full(len(m), sj))
            path[m] = np.minimum(path[m], via)
    for i, ends in enumerate(contacts):
        m = rows(i, -1) if ends else ()
        for e, pe in ends:
            if len(m):
                via = np.abs(sx[m] - e) + np.hypot(*(y[m] - pe).T)
                path[m] = np.minimum(path[m], via)
    return path


def _point_segment(p, a, b) -> np.ndarray:
    e = b - a
    ee = np.sum(e * e, axis=1)
    w = np.clip(np.sum((p - a) * e, axis=1) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    return np.hypot(*(a + w[:, None] * e - p).T)
