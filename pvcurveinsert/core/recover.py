"""Recovery of the curve segments as mesh edges by flips (paper §3.3).

For each pair of consecutive curve vertices a, b the edges crossing the open
segment are collected by walking from a, then flipped as in Sloan (1993): an
edge whose quad is strictly convex is flipped and its new diagonal queued
again if it still crosses; an edge in a non-convex quad waits for a later
pass.  A vertex lying exactly on the segment splits it, and the parts are
recovered in turn.  Recovered edges are marked :data:`CURVE`, which makes
them walls for every later stage.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

from .errors import BandTooSmallError, CurveInsertError
from .predicates import orient2d
from .trimesh import BOUNDARY, CURVE, NEXT, PREV, RIM, V_CURVE, TriMesh

# A wall's vertex this many ulps (of the coordinates) from a curve segment is
# on it to rounding (the checker allows 16 ulps of the largest coordinate).
_ON_ULPS = 4.0
_EPS = 2.0**-52
_VIA = -2  # _walk's edge value: the stop is a wall vertex on the segment


def recover_segment(mesh: TriMesh, a: int, b: int, curve_id: int = 0) -> list[int]:
    """Make the segment a-b a chain of mesh edges, marked as curve edges.

    Returns the vertex chain from a to b; it holds more than two vertices when
    existing vertices lie exactly on the segment.

    Raises
    ------
    CurveInsertError
        If the segment leaves the mesh or crosses a boundary, band rim or
        another curve edge (the message gives the coordinates).

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> recover_segment(m, 1, 3)
    [1, 3]
    >>> m.constrained_edges()
    [(1, 3)]
    """
    chain = [a]
    _recover_into(mesh, a, b, curve_id, chain)
    return chain


def recover_chain(mesh: TriMesh, chain: Sequence[int], curve_id: int = 0) -> list[int]:
    """Recover every segment of a vertex chain; return the full vertex chain.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]],
    ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> recover_chain(m, [0, 2, 3])
    [0, 4, 2, 3]
    """
    ids = [int(v) for v in chain]
    if not ids:
        return []
    out = [ids[0]]
    for u, w in zip(ids[:-1], ids[1:], strict=True):
        if u != w:
            _recover_into(mesh, u, w, curve_id, out)
    return out


def _recover_into(mesh: TriMesh, a: int, b: int, curve_id: int, out: list[int]) -> None:
    """:func:`recover_segment`, appending the chain after a to ``out``."""
    mark_edge, flag_vertex = mesh.mark_edge, mesh.flag_vertex
    cur = a
    for _ in range(len(mesh.px) + 1):  # each step reaches a new vertex of the segment
        if cur == b:
            return
        stop, crossing, e = _walk(mesh, cur, b, a)
        if e == _VIA:  # a wall's vertex on the segment to rounding: go through it
            _recover_into(mesh, cur, stop, curve_id, out)
            cur = stop
            continue
        if len(crossing) == 1:
            # The two triangles of the only crossing edge, (cur, p, q) and
            # (q, p, stop), are CCW with p and q strictly on either side of
            # cur-stop: a strictly convex quad, and its flip makes cur-stop.
            e = mesh.flip(crossing[0][2], check=False)[1]
        elif crossing:
            e = _flip_out(mesh, cur, stop, crossing)
        if e < 0:  # pragma: no cover - the walk or the last flip gives the edge
            e = mesh.edge_between(cur, stop)
        if e < 0:  # pragma: no cover - Sloan's flips always terminate with the edge
            msg = f"recovery of edge ({cur}, {stop}) failed"
            raise CurveInsertError(msg)
        mark_edge(e, CURVE, curve_id)
        flag_vertex(stop, V_CURVE)  # a vertex found on the segment is a curve vertex too
        out.append(stop)
        cur = stop
    msg = f"recovery of the segment ({a}, {b}) did not reach its end"  # pragma: no cover
    raise CurveInsertError(msg)  # pragma: no cover


def _ahead(mesh: TriMesh, a: int, b: int, p: int) -> bool:
    """For p collinear with a-b: is p on the ray from a through b?"""
    px, py = mesh.px, mesh.py
    if px[a] != px[b]:
        return (px[p] > px[a]) == (px[b] > px[a]) and px[p] != px[a]
    return (py[p] > py[a]) == (py[b] > py[a]) and py[p] != py[a]


def _walk(mesh: TriMesh, cur: int, b: int, a0: int) -> tuple[int, list[tuple[int, int, int]], int]:
    """Walk from cur towards b; return (stop vertex, crossed edges, edge).

    The walk stops at b or at the first vertex lying exactly on the segment.
    Each crossed edge is given as (right, left, half-edge right -> left) of
    the directed line cur->b.  With no crossed edge, ``edge`` is a half-edge
    between cur and stop (else -1).
    """
    tv, twin, cons, px, py = mesh.tv, mesh.twin, mesh.cons, mesh.px, mesh.py
    ax, ay = px[cur], py[cur]
    bx, by = px[b], py[b]
    # The side of a point p of the line cur -> b is orient2d(cur, b, p).
    # Find the wedge of cur's star that contains the direction of b.  It is
    # unique (as is a neighbour exactly on the ray), so the star is searched
    # in any order and only until found: counter-clockwise from the hint, and
    # on the rim clockwise from it too.  h is a wedge's edge (q -> cur), with
    # p = tv[h] after cur and q before it; counter-clockwise, the next wedge's
    # p is this one's q, whose side is then known.
    start = mesh.vtri[cur]
    h = 3 * start
    j = 0 if tv[h] == cur else 1 if tv[h + 1] == cur else 2
    if start < 0 or not mesh.alive[start] or tv[h + j] != cur:  # pragma: no cover
        msg = f"vertex {cur} has no live triangle"  # (curve vertices have a valid hint)
        raise CurveInsertError(msg)
    h0 = h = h + NEXT[j]
    ccw = True
    e = -1
    q = sq = -1
    for _ in range(len(mesh.alive) + 1):
        k = h % 3
        t3 = h - k
        p = tv[h]
        if p == q:
            sp = sq
        else:
            sp = orient2d(ax, ay, bx, by, px[p], py[p])
        q = tv[t3 + NEXT[k]]
        sq = orient2d(ax, ay, bx, by, px[q], py[q])
        if sp == 0 and _ahead(mesh, cur, b, p):
            return p, [], t3 + NEXT[k]  # the edge cur -> p
        if sq == 0 and _ahead(mesh, cur, b, q):
            return q, [], h
        if sp < 0 < sq:
            e = t3 + PREV[k]  # runs p -> q, right -> left
            break
        if ccw:
            f = twin[h]
            if f >= 0:
                if f // 3 == start:
                    break  # round the whole star
                h = f - f % 3 + PREV[f % 3]
                continue
            ccw = False  # on the rim: back to the hint, then clockwise
            q = -1
            k = h0 % 3
            t3 = h0 - k
        f = twin[t3 + NEXT[k]]  # the edge cur -> p, seen from the wedge clockwise
        if f < 0:
            break
        h = f
    if e < 0:
        _fail_leaves(mesh, a0, b, cur)
    crossing: list[tuple[int, int, int]] = []
    rv, lv = p, q  # the ends of e right and left of the line
    for _ in range(len(mesh.alive) + 2):
        if cons[e]:
            v = _vertex_on_segment(mesh, cur, b, e)
            if v >= 0:
                return v, crossing, _VIA
            _fail_crosses(mesh, a0, b, e)
        crossing.append((rv, lv, e))
        f = twin[e]
        k = f % 3
        r = tv[f]
        if r == b:
            return b, crossing, -1
        s = orient2d(ax, ay, bx, by, px[r], py[r])
        if s == 0:
            return r, crossing, -1
        # Triangle (lv, rv, r) is CCW; leave through the edge whose ends lie
        # on either side of the line, again stored right -> left.
        if s < 0:
            e = f - k + PREV[k]
            rv = r
        else:
            e = f - k + NEXT[k]
            lv = r
    msg = f"walk from vertex {cur} to vertex {b} did not terminate"  # pragma: no cover
    raise CurveInsertError(msg)  # pragma: no cover


def _vertex_on_segment(mesh: TriMesh, a: int, b: int, e: int) -> int:
    """An end of the boundary edge e within rounding of the open segment a-b, or -1.

    A curve through a hole's corner (or grazing the boundary at a vertex)
    passes the vertex to rounding, and its chord there may cross the wall by
    an ulp; the vertex is on the curve to the checker's rule and joins the
    chain instead of failing.
    """
    if not mesh.kind(e) & BOUNDARY or mesh.kind(e) & (RIM | CURVE):
        return -1
    px, py = mesh.px, mesh.py
    ax, ay, bx, by = px[a], py[a], px[b], py[b]
    dx, dy = bx - ax, by - ay
    len2 = dx * dx + dy * dy
    tol = _ON_ULPS * _EPS * max(abs(ax), abs(ay), abs(bx), abs(by), math.sqrt(len2))
    best, best_d = -1, tol
    for v in mesh.edge_vertices(e):
        s = ((px[v] - ax) * dx + (py[v] - ay) * dy) / len2
        if not 0.0 < s < 1.0:
            continue
        d = abs(dx * (py[v] - ay) - dy * (px[v] - ax)) / math.sqrt(len2)
        if d <= best_d:
            best, best_d = v, d
    return best


def _flip_out(mesh: TriMesh, a: int, b: int, crossing: list[tuple[int, int, int]]) -> int:
    """Sloan's loop: flip the edges crossing the open segment a-b until none is left.

    Returns the half-edge of the new edge a-b, which the last flip makes: the
    queue holds exactly the edges that still cross the segment (a flipped
    edge leaves it, a new diagonal joins it if it crosses), and a-b can be an
    edge only when none does.

    Queue entries are (origin, destination, half-edge hint): flips recycle
    slots, so the hint is used only while it still joins the same vertices
    (a directed edge is unique), else the edge is looked up again.
    """
    queue = deque(crossing)
    tv, twin, alive, px, py = mesh.tv, mesh.twin, mesh.alive, mesh.px, mesh.py
    flip, flippable = mesh.flip, mesh.flippable
    ax, ay, bx, by = px[a], py[a], px[b], py[b]
    n = len(crossing)
    budget = 50 * (n + 1) * (n + 1) + 1000
    made = -1
    h = g = 0  # the last flip's new diagonal, u3 + 1 and t3 + 2 (see TriMesh.flip); 0: none yet
    while queue:
        budget -= 1
        if budget < 0:
            msg = (
                f"recovery of curve segment ({ax:.10g}, {ay:.10g}) - "
                f"({bx:.10g}, {by:.10g}) did not converge: {len(queue)} edges still cross"
            )
            raise CurveInsertError(msg)
        u, w, e = entry = queue.popleft()
        k = e % 3
        if not (alive[e // 3] and tv[e - k + NEXT[k]] == u and tv[e - k + PREV[k]] == w):
            # Moved by a flip: most often the last one, which puts the outer
            # edges of the triangle across into edge 0 of both its triangles.
            if h and tv[h] == u and tv[h + 1] == w:
                e = h - 1
            elif h and tv[g - 1] == u and tv[g] == w:
                e = g - 2
            else:
                e = mesh.find_edge(u, w)
            if e < 0:  # pragma: no cover - queued edges are live edges
                msg = f"crossing edge ({u}, {w}) vanished during recovery"
                raise CurveInsertError(msg)
            entry = (u, w, e)
        # The last crossing edge needs no test: its two triangles hold a and
        # b (the segment passes through them only), a strictly convex quad.
        if queue and not flippable(e):
            queue.append(entry)
            continue
        c = tv[twin[e]]
        d = tv[e]  # the new diagonal runs c -> d
        h, g = flip(e, check=False)  # the convexity was just tested exactly
        if c == a or c == b or d == a or d == b:
            if (c == a and d == b) or (c == b and d == a):
                made = h
            continue
        sc = orient2d(ax, ay, bx, by, px[c], py[c])
        sd = orient2d(ax, ay, bx, by, px[d], py[d])
        if sc * sd < 0:
            queue.append((c, d, h) if sc < 0 else (d, c, g))
    return made


def _fail_leaves(mesh: TriMesh, a: int, b: int, v: int) -> None:
    px, py = mesh.px, mesh.py
    msg = (
        f"curve segment ({px[a]:.10g}, {py[a]:.10g}) - ({px[b]:.10g}, {py[b]:.10g}) leaves the "
        f"mesh at vertex {v} ({px[v]:.10g}, {py[v]:.10g}): the curve passes the domain boundary "
        "closer than its point spacing there (try a smaller length_scale_factor, or keep the "
        "curve a little away from the boundary)"
    )
    raise CurveInsertError(msg)


def _fail_crosses(mesh: TriMesh, a: int, b: int, e: int) -> None:
    c = mesh.kind(e)
    if c & RIM:
        what = "a band edge (the band is too small)"
    elif c & CURVE:
        what = "a curve edge"
    elif c & BOUNDARY:
        what = "a boundary edge"
    else:  # pragma: no cover - no other marks exist today
        what = "a constrained edge"
    u, w = mesh.edge_vertices(e)
    px, py = mesh.px, mesh.py
    msg = (
        f"curve segment ({px[a]:.10g}, {py[a]:.10g}) - ({px[b]:.10g}, {py[b]:.10g}) crosses "
        f"{what} ({px[u]:.10g}, {py[u]:.10g}) - ({px[w]:.10g}, {py[w]:.10g})"
    )
    if c & BOUNDARY:
        msg += "; the curve passes the domain boundary closer than its point spacing there"
    if c & RIM:
        raise BandTooSmallError(msg)  # the pipeline retries on a wider band
    err = CurveInsertError(msg)
    err.crossed_edge = e  # for the pipeline to name a kept interface crossed
    raise err
