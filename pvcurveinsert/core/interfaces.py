"""Kept interfaces: the interface record of an earlier run, and ``constraints=``.

An output records its interfaces in the field-data array ``CurveEdges``:
rows of (point id, point id, curve id).  A later insertion on that output
reads the record back, and with ``constraints=`` takes polylines whose
segments are edges of the mesh, matched by exact coordinates.  Both become
one table of *kept* edges, (point, point, curve id) in input point ids:

* :func:`check_recorded` re-validates the record (every pair still an edge);
* :func:`match_constraints` turns polylines into rows of the table;
* :func:`kept_crossings` finds where a new curve crosses, touches or ends on
  a kept interface: each point becomes a fixed point of the new curve and,
  split there by the kernel, a vertex of the kept edge too.

The band marks the kept edges inside it :data:`~.trimesh.CURVE` (see
:func:`.band.mark_kept`): the kernel then never flips, removes or moves
them, and every stage works around them.  Every pass here is vectorised
over the kept edges, plus one pass over the cells to find those at their
vertices.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .curve import Curve
from .curveinput import as_curve_list
from .errors import InvalidCurveError, InvalidMeshError
from .network import find_intersections
from .predicates import orient2d

EMPTY = np.zeros((0, 3), dtype=np.int64)


def _edge_keys_at(tris: np.ndarray, n: int, verts: np.ndarray) -> np.ndarray:
    """Sorted undirected edge keys ``min * n + max`` of the cells touching ``verts``."""
    mark = np.zeros(n, dtype=bool)
    mark[verts] = True
    g = mark[tris]
    near = tris[g[:, 0] | g[:, 1] | g[:, 2]]
    und = np.sort(np.concatenate([near[:, [0, 1]], near[:, [1, 2]], near[:, [2, 0]]]), axis=1)
    return np.unique(und[:, 0] * n + und[:, 1])


def _missing(tris: np.ndarray, n: int, pairs: np.ndarray) -> np.ndarray:
    """Rows of ``pairs`` (k, 2), all ids valid, that are not edges of ``tris``."""
    if not len(pairs):
        return np.zeros(0, dtype=np.int64)
    keys = _edge_keys_at(tris, n, pairs.reshape(-1))
    lo, hi = pairs.min(axis=1), pairs.max(axis=1)
    want = lo * n + hi
    at = np.minimum(np.searchsorted(keys, want), max(len(keys) - 1, 0))
    found = (keys[at] == want) if len(keys) else np.zeros(len(want), dtype=bool)
    return np.flatnonzero(~found | (lo == hi))


def check_recorded(xy: np.ndarray, tris: np.ndarray, record) -> np.ndarray:
    """The recorded interfaces of an earlier run, re-validated: (k, 3) int64.

    Parameters
    ----------
    xy : (n, 2) float array
    tris : (m, 3) int array
    record : (k, 3) array_like of int or None
        The input's ``CurveEdges`` field data (point, point, curve id).

    Raises
    ------
    InvalidMeshError
        A malformed record, or a recorded pair that is no longer an edge of
        the mesh (naming the pair and its coordinates).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> check_recorded(xy, tris, [[0, 2, 5]]).tolist()
    [[0, 2, 5]]
    >>> try:
    ...     check_recorded(xy, tris, [[1, 3, 0]])
    ... except InvalidMeshError as exc:
    ...     print(str(exc)[:46])
    the recorded interface edge (1, 3) of curve 0,
    """
    if record is None:
        return EMPTY
    arr = np.asarray(record)
    if arr.size == 0:
        return EMPTY
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.dtype.kind not in "iuf":
        msg = (
            f"the input's field data 'CurveEdges' must be rows of (point id, point id, curve id), "
            f"got shape {arr.shape} of {arr.dtype}"
        )
        raise InvalidMeshError(msg)
    if arr.dtype.kind == "f" and not np.array_equal(arr, np.round(arr)):
        raise InvalidMeshError("the input's field data 'CurveEdges' holds non-integer ids")
    table = arr.astype(np.int64)
    n = len(xy)
    bad = np.flatnonzero((table[:, :2] < 0).any(axis=1) | (table[:, :2] >= n).any(axis=1))
    if len(bad) or (table[:, 2] < 0).any():
        row = table[bad[0]] if len(bad) else table[np.flatnonzero(table[:, 2] < 0)[0]]
        msg = (
            f"the input's 'CurveEdges' row {row.tolist()} names a point outside 0..{n - 1} or a "
            "negative curve id: the record does not belong to this mesh"
        )
        raise InvalidMeshError(msg)
    gone = _missing(tris, n, table[:, :2])
    if len(gone):
        a, b, c = (int(v) for v in table[gone[0]])
        msg = (
            f"the recorded interface edge ({a}, {b}) of curve {c}, from ({xy[a, 0]:.10g}, "
            f"{xy[a, 1]:.10g}) to ({xy[b, 0]:.10g}, {xy[b, 1]:.10g}), is not an edge of the mesh "
            f"({len(gone)} of {len(table)} recorded edges are not): the mesh was changed since "
            "the run that recorded it (remove the field data 'CurveEdges' to drop the record)"
        )
        raise InvalidMeshError(msg)
    return _unique_pairs(table)


def _unique_pairs(table: np.ndarray) -> np.ndarray:
    """The table with each undirected pair once (its first row)."""
    if not len(table):
        return table
    lo, hi = table[:, :2].min(axis=1), table[:, :2].max(axis=1)
    pairs = np.column_stack([lo, hi])
    _, first = np.unique(pairs, axis=0, return_index=True)
    return table[np.sort(first)]


def match_constraints(xy: np.ndarray, tris: np.ndarray, constraints, first_id: int) -> np.ndarray:
    """The segments of the ``constraints`` polylines as kept edges (k, 3) int64.

    Each polyline's points are matched to mesh points by exact coordinates (x
    and y); its segments must be mesh edges.  Constraint ``j`` gets curve id
    ``first_id + j``.

    Raises
    ------
    InvalidCurveError
        Naming the constraint, the segment and its coordinates, when an end
        point is no mesh point or the segment is no mesh edge.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> match_constraints(xy, tris, [[[0, 0], [1, 1], [0, 1]]], 3).tolist()
    [[0, 2, 3], [2, 3, 3]]
    """
    if constraints is None:
        return EMPTY
    arrays = _constraint_arrays(constraints)
    if not arrays:
        return EMPTY
    parts = []
    finder = _PointFinder(xy, np.concatenate(arrays)[:, :2])
    for j, pts in enumerate(arrays):
        ids = finder(pts[:, :2])
        segs = np.column_stack([ids[:-1], ids[1:]])
        for k in np.flatnonzero((segs < 0).any(axis=1))[:1]:
            p, q = pts[k], pts[k + 1]
            which = "start" if segs[k, 0] < 0 else "end"
            msg = (
                f"constraint {j}, segment {k} from ({p[0]:.10g}, {p[1]:.10g}) to ({q[0]:.10g}, "
                f"{q[1]:.10g}): its {which} point is not a point of the mesh (constraints are "
                "matched by exact coordinates)"
            )
            raise InvalidCurveError(msg)
        keep = segs[:, 0] != segs[:, 1]  # a repeated point is no segment
        gone = _missing(tris, len(xy), segs[keep])
        if len(gone):
            k = int(np.flatnonzero(keep)[gone[0]])
            p, q = pts[k], pts[k + 1]
            msg = (
                f"constraint {j}, segment {k} from ({p[0]:.10g}, {p[1]:.10g}) to ({q[0]:.10g}, "
                f"{q[1]:.10g}) is not an edge of the mesh (points {int(segs[k, 0])} and "
                f"{int(segs[k, 1])} are not joined): a constraint must run along mesh edges"
            )
            raise InvalidCurveError(msg)
        part = np.empty((int(keep.sum()), 3), dtype=np.int64)
        part[:, :2] = segs[keep]
        part[:, 2] = first_id + j
        parts.append(part)
    return _unique_pairs(np.concatenate(parts))


def _constraint_arrays(constraints) -> list[np.ndarray]:
    """The constraints as (n, 2|3) float arrays (the VTK layer turns a polyline
    dataset into one array per line cell first)."""
    try:
        arrays = as_curve_list(constraints)
    except InvalidCurveError as exc:
        raise InvalidCurveError(f"constraints: {exc}") from None
    return [np.asarray(a, dtype=np.float64) for a in arrays]


class _PointFinder:
    """Exact (x, y) lookup among the mesh points inside the queries' box: one
    pass over the points, then a sort of the few inside it."""

    def __init__(self, xy: np.ndarray, queries: np.ndarray) -> None:
        lo, hi = queries.min(axis=0), queries.max(axis=0)
        x, y = xy[:, 0], xy[:, 1]
        inside = np.flatnonzero((x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1]))
        z = xy[inside, 0] + 1j * xy[inside, 1]
        order = np.argsort(z, kind="stable")
        self.ids, self.z = inside[order], z[order]

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        q = pts[:, 0] + 1j * pts[:, 1]
        if not len(self.z):
            return np.full(len(q), -1, dtype=np.int64)
        at = np.minimum(np.searchsorted(self.z, q), len(self.z) - 1)
        return np.where(self.z[at] == q, self.ids[at], -1)


def kept_chains(xy: np.ndarray, table: np.ndarray) -> list[tuple[int, np.ndarray]]:
    """The kept edges as polylines: (curve id, (k, 2) points) per simple chain.

    Edges are chained through vertices of degree 2 of the same curve id;
    every other vertex ends a chain.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [2, 0], [3, 1]])
    >>> [(c, p[:, 0].tolist()) for c, p in kept_chains(xy, np.array([[0, 1, 4], [2, 1, 4]]))]
    [(4, [0.0, 1.0, 2.0])]
    """
    out = []
    for cid in np.unique(table[:, 2]).tolist():
        rows = table[table[:, 2] == cid, :2].tolist()
        adj: dict[int, list[int]] = {}
        for a, b in rows:
            adj.setdefault(a, []).append(b)
            adj.setdefault(b, []).append(a)
        used: set[tuple[int, int]] = set()
        starts = [v for v, nb in adj.items() if len(nb) != 2] + list(adj)
        for s in starts:
            for w in adj[s]:
                if (min(s, w), max(s, w)) in used:
                    continue
                chain = [s]
                prev, cur = s, w
                while True:
                    used.add((min(prev, cur), max(prev, cur)))
                    chain.append(cur)
                    nb = adj[cur]
                    if len(nb) != 2 or cur == s:
                        break
                    nxt = nb[0] if nb[1] == prev else nb[1]
                    if (min(cur, nxt), max(cur, nxt)) in used:
                        break
                    prev, cur = cur, nxt
                out.append((cid, xy[np.asarray(chain)]))
    return out


def kept_near(curves: Sequence, xy: np.ndarray, table: np.ndarray) -> list[tuple]:
    """The kept chains whose box overlaps the curves' box (padded by the meeting
    tolerance, ``network.REL_TOL``: a chain a tolerance away still meets), as
    ``(curve id, polyline Curve, (k, 2) points as the mesh stores them)``."""
    if not len(table) or not len(curves):
        return []
    boxes = [c.bbox for c in curves]
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    pad = 1e-9 * float(np.hypot(*(hi - lo))) + 64 * 2.0**-52 * float(np.abs([lo, hi]).max())
    lo, hi = lo - pad, hi + pad
    kept = []
    for cid, pts in kept_chains(xy, table):
        plo, phi = pts.min(axis=0), pts.max(axis=0)
        if (phi >= lo).all() and (plo <= hi).all():
            closed = len(pts) > 3 and bool((pts[0] == pts[-1]).all())
            kept.append((cid, Curve(pts, kind="polyline", closed=closed), pts))
    return kept


def kept_crossings(curves: Sequence, xy: np.ndarray, table: np.ndarray) -> list[list]:
    """Where each new curve meets a kept interface: per curve, ``(s, (x, y))`` pairs.

    The meeting points are found exactly (:func:`.network.find_intersections`,
    each kept chain a polyline; only chains whose box overlaps the curves' box
    are tested): proper crossings, a curve passing through a kept vertex, a
    curve ending on a kept interface.  Each becomes a fixed point of its curve
    (placed there exactly) and a vertex of both: the insertion splits the kept
    edge there (its halves keep the marks and the id).

    Raises
    ------
    InvalidCurveError
        A curve overlapping a kept interface along a stretch, or touching it
        tangentially (the message of :func:`.network.find_intersections`,
        with the kept interface's id).

    Examples
    --------
    >>> xy = np.array([[0.0, 0.5], [1.0, 0.5]])
    >>> kept_crossings([Curve([[0.5, 0], [0.5, 1]], kind="polyline")], xy, np.array([[0, 1, 3]]))
    [[(0.5, (0.5, 0.5))]]
    """
    out: list[list] = [[] for _ in curves]
    kept = kept_near(curves, xy, table)
    if not kept:
        return out
    for k, c in enumerate(curves):
        try:
            net = find_intersections([c] + [kc for _, kc, _ in kept])
        except InvalidCurveError as exc:
            ids = ", ".join(f"{i + 1} is kept interface {c}" for i, (c, _, _) in enumerate(kept))
            msg = f"curve {k} against the kept interfaces (here curve 0 is it, {ids}): {exc}"
            raise InvalidCurveError(msg) from None
        for j in net.junctions:
            if 0 in j.curves and any(i > 0 for i in j.curves):
                s = float(j.s[j.curves.index(0)])
                cid, _, pts = kept[next(i for i in j.curves if i > 0) - 1]  # as the mesh has it
                p = np.asarray(j.xy, dtype=np.float64)
                out[k].append((*onto_kept_edge(c, s, p, pts, net.tol, (k, cid)), cid))
        out[k] = with_midpoints(c, out[k])
    return out


def with_midpoints(curve, meets: list) -> list:
    """``(s, xy)`` of the meetings, and a curve point halfway between two meetings
    in a row with the same kept interface: the chord between them would run
    along that interface (two crossings closer than the spacing), an edge of
    both and no longer a separate curve.  ``meets``: ``(s, xy, interface id)``."""
    meets = sorted(meets)
    out = [(s, xy) for s, xy, _ in meets]
    pairs = list(zip(meets[:-1], meets[1:], strict=True))
    if curve.closed and len(meets) > 1:
        last, first = meets[-1], meets[0]
        pairs.append((last, (first[0] + curve.length, first[1], first[2])))
    for (s0, _, c0), (s1, _, c1) in pairs:
        if c0 == c1 and s1 > s0:
            mid = 0.5 * (s0 + s1)
            if curve.closed:
                mid %= curve.length
            q = curve.xy(np.array([mid]))[0]
            out.append((float(mid), (float(q[0]), float(q[1]))))
    return sorted(out)


# Bisection steps of a crossing against a kept edge (adjacent floats are reached
# long before), and how often the bracket may grow when it has no sign change.
_MAX_BISECT = 200
_MAX_GROW = 8
# A meeting point this many ulps (of its coordinates' magnitude) from a kept edge's
# line is on it (the insertion splits the edge within 64: pipeline._ON_KEPT_ULPS);
# as far from a kept vertex, it is that vertex (check_result: on the curve to 16 ulps
# of the coordinates' magnitude or the curve's length, whichever is larger).
_ON_EDGE_ULPS = 16.0
_AT_VERTEX_ULPS = 16.0
_EPS = 2.0**-52


def onto_kept_edge(curve, s: float, p, pts, tol: float, names=(0, 0)) -> tuple:
    """The meeting point ``p`` (at arc length ``s`` of ``curve``) refined onto the
    kept chain ``pts`` as the mesh stores it: ``(s, (x, y))``.

    The meeting points are found against each kept chain fitted as a
    polyline, which drops the points where it does not turn (a line stored in
    float32 kinks by rounding at every vertex), and a spline's crossing is
    Newton's, within the network tolerance ``tol``: either may be off the kept
    edge by far more than rounding, and the edge would not be split there.

    * At a kept vertex (within ``tol``), the point is that vertex, if the
      curve passes through it to rounding.
    * Exactly on the line of its nearest kept edge, it is kept as it is.
    * Otherwise, inside the curve, the sign of the exact orientation of the
      curve point against a nearby kept edge is bisected to adjacent arc
      lengths (as :func:`.clip.crossings_at` does for the boundary): the point
      is then the curve's own and within rounding of that edge, which is
      split there.  The result depends on the curve and the edge only, not on
      where the search started (an MPI run's band sees only pieces of the
      kept chains, and must find the serial run's point, bit for bit).
    * A curve's end is its own point: on the edge to rounding, or an error.

    Raises
    ------
    InvalidCurveError
        The curve ends, or passes a kept vertex, closer to the kept interface
        than ``tol`` but not on it to rounding: no vertex can be on both, and
        two so close would make cells of no area.  ``names`` (curve index,
        kept curve id) name the two in the message.

    Examples
    --------
    >>> c = Curve([[0.1, 0.0], [0.3, 1.0]])
    >>> kept = np.array([[0.0, 0.5], [1.0, 0.51]])
    >>> s, (x, y) = onto_kept_edge(c, 0.5, np.array([0.2, 0.5]), kept, 1e-3)
    >>> abs((x - 0.0) * 0.01 - (y - 0.5) * 1.0) < 1e-15
    True
    """
    pts = np.asarray(pts, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    at = (float(p[0]), float(p[1]))
    if len(pts) < 2:
        return s, at
    own = curve.xy(np.array([s]))[0]  # the curve's own point there
    ulp = _EPS * max(float(np.abs(p).max()), float(np.abs(own).max()), 1e-300)
    dv = np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])
    iv = int(np.argmin(dv))
    if dv[iv] <= tol:  # the meeting is at a kept vertex
        v = pts[iv]
        s_v, gap = _closest_near(curve, v, s, max(tol, 1e-15 * curve.length))
        if gap <= _AT_VERTEX_ULPS * ulp:
            return s_v, (float(v[0]), float(v[1]))
        _refuse_near(curve, s_v, names, gap, v, "its vertex")
    near = _nearest_segments(pts, p, 3)
    a, b = pts[near[0]], pts[near[0] + 1]
    if orient2d(a[0], a[1], b[0], b[1], p[0], p[1]) == 0:
        return s, at
    if not _at_end(curve, s):
        h = max(tol, 1e-15 * curve.length)
        for i in near.tolist():
            got = _bisected(curve, s, pts[i], pts[i + 1], h)
            if got is not None and _within(pts[i], pts[i + 1], got[1]):
                return got
    if _dist(a, b, p) <= _ON_EDGE_ULPS * ulp:  # an end on the edge to rounding
        return s, at
    _refuse_near(curve, s, names, _dist(a, b, own), own, "its edge")
    return s, at  # not reached


def _closest_near(curve, v: np.ndarray, s: float, h: float) -> tuple[float, float]:
    """Arc length and distance of the curve's point nearest ``v`` around ``s``
    (the meeting's own ``s`` when no nearer one is found)."""
    gap = float(np.hypot(*(curve.xy(np.array([s]))[0] - v)))
    lo, hi = s - 4.0 * h, s + 4.0 * h
    if not curve.closed:
        lo, hi = max(lo, 0.0), min(hi, curve.length)
    if hi <= lo:
        return s, gap
    between = getattr(curve, "closest_between", None)  # a clipped piece has only closest
    s_c = float((between(v[None], lo, hi) if between else curve.closest(v[None]))[0][0])
    if not lo <= s_c <= hi:
        return s, gap
    d = float(np.hypot(*(curve.xy(np.array([s_c]))[0] - v)))  # the point the curve gives
    return (s_c, d) if d < gap else (s, gap)


def _at_end(curve, s: float) -> bool:
    return not curve.closed and (s <= 0.0 or s >= curve.length)


def _refuse_near(curve, s: float, names, gap: float, where, what: str) -> None:
    k, cid = names
    verb = "ends" if _at_end(curve, s) else "passes"
    msg = (
        f"curve {k} {verb} {gap:.3g} from the kept interface {cid} near ({where[0]:.10g}, "
        f"{where[1]:.10g}) ({what}): too close to be apart, yet not on it to rounding, so no "
        "vertex can be on both; put the curve's point on the interface, or move it away"
    )
    raise InvalidCurveError(msg)


def _bisected(curve, s: float, a: np.ndarray, b: np.ndarray, h: float):
    """``(s, (x, y))`` where the curve crosses the line ``a``-``b`` near ``s``,
    bisected to adjacent arc lengths (None when it does not cross close by)."""
    lo, hi = _sign_bracket(curve, s, a, b, h)
    if lo is None:
        return None
    o_lo = _side(curve, lo, a, b)
    for _ in range(_MAX_BISECT):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        o = _side(curve, mid, a, b)
        if o == 0:
            lo = hi = mid
            break
        if o == o_lo:
            lo = mid
        else:
            hi = mid
    q_lo, q_hi = curve.xy(np.array([lo, hi]))
    s_best, q = (lo, q_lo) if _dist(a, b, q_lo) <= _dist(a, b, q_hi) else (hi, q_hi)
    return float(s_best), (float(q[0]), float(q[1]))


def _within(a: np.ndarray, b: np.ndarray, q) -> bool:
    """Whether ``q`` projects strictly inside the segment ``a``-``b``."""
    d = b - a
    t = float(np.dot(np.asarray(q) - a, d) / np.dot(d, d))
    return 0.0 < t < 1.0


def _nearest_segments(pts: np.ndarray, p: np.ndarray, k: int) -> np.ndarray:
    """Indices of the (up to) ``k`` segments of the polyline ``pts`` nearest to ``p``."""
    a, b = pts[:-1], pts[1:]
    d = b - a
    t = np.clip(np.sum((p - a) * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-300), 0, 1)
    dist = np.hypot(*(a + t[:, None] * d - p).T)
    return np.argsort(dist, kind="stable")[:k]


def _side(curve, s: float, a: np.ndarray, b: np.ndarray) -> int:
    q = curve.xy(np.array([s]))[0]
    return orient2d(a[0], a[1], b[0], b[1], q[0], q[1])


def _dist(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> float:
    d = b - a
    return abs(float(d[0] * (q[1] - a[1]) - d[1] * (q[0] - a[0]))) / float(np.hypot(*d))


def _sign_bracket(curve, s: float, a, b, h: float):
    """Arc lengths ``lo``, ``hi`` round ``s`` at which the curve is on either side
    of the line ``a``-``b`` (``(None, None)`` when none is found close by)."""
    for _ in range(_MAX_GROW):
        lo, hi = s - h, s + h
        if not curve.closed:
            lo, hi = max(lo, 0.0), min(hi, curve.length)
        o_lo, o_hi = _side(curve, lo, a, b), _side(curve, hi, a, b)
        if o_lo == 0:
            return lo, lo
        if o_hi == 0:
            return hi, hi
        if o_lo != o_hi:
            return lo, hi
        h *= 4.0
    return None, None
