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

from collections import deque
from collections.abc import Sequence

from .errors import BandTooSmallError, CurveInsertError
from .predicates import orient2d
from .trimesh import BOUNDARY, CURVE, NEXT, PREV, RIM, V_CURVE, TriMesh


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
    cur = a
    for _ in range(mesh.n_points + 1):  # each step reaches a new vertex of the segment
        if cur == b:
            return chain
        stop, crossing = _walk(mesh, cur, b, a)
        if crossing:
            _flip_out(mesh, cur, stop, crossing)
        e = mesh.find_edge(cur, stop)
        if e < 0:
            e = mesh.find_edge(stop, cur)
        if e < 0:  # pragma: no cover - Sloan's flips always terminate with the edge
            msg = f"recovery of edge ({cur}, {stop}) failed"
            raise CurveInsertError(msg)
        mesh.mark_edge(e, CURVE, curve_id)
        mesh.vflag[stop] |= V_CURVE  # a vertex found on the segment is a curve vertex too
        chain.append(stop)
        cur = stop
    msg = f"recovery of the segment ({a}, {b}) did not reach its end"  # pragma: no cover
    raise CurveInsertError(msg)  # pragma: no cover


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
            out.extend(recover_segment(mesh, u, w, curve_id)[1:])
    return out


def _ahead(mesh: TriMesh, a: int, b: int, p: int) -> bool:
    """For p collinear with a-b: is p on the ray from a through b?"""
    px, py = mesh.px, mesh.py
    if px[a] != px[b]:
        return (px[p] > px[a]) == (px[b] > px[a]) and px[p] != px[a]
    return (py[p] > py[a]) == (py[b] > py[a]) and py[p] != py[a]


def _walk(mesh: TriMesh, cur: int, b: int, a0: int) -> tuple[int, list[tuple[int, int, int]]]:
    """Walk from cur towards b; return (stop vertex, crossed edges).

    The walk stops at b or at the first vertex lying exactly on the segment.
    Each crossed edge is given as (right, left, half-edge right -> left) of
    the directed line cur->b.
    """
    tv, twin, cons, px, py = mesh.tv, mesh.twin, mesh.cons, mesh.px, mesh.py
    ax, ay, bx, by = px[cur], py[cur], px[b], py[b]
    # Find the wedge of cur's star that contains the direction of b.  It is
    # unique (as is a neighbour exactly on the ray), so the fan is searched in
    # any order and only until found.  Consecutive triangles share an edge:
    # the side of one wedge's left end q is often that of the next wedge's
    # right end p, computed once.
    e = -1
    q = sq = -1
    for h in mesh.fan(cur):
        k = h % 3
        t3 = h - k
        p = tv[h]  # the vertex after cur
        sp = sq if p == q else orient2d(ax, ay, bx, by, px[p], py[p])
        q = tv[t3 + NEXT[k]]  # the vertex before cur
        sq = orient2d(ax, ay, bx, by, px[q], py[q])
        if sp == 0 and _ahead(mesh, cur, b, p):
            return p, []
        if sq == 0 and _ahead(mesh, cur, b, q):
            return q, []
        if sp < 0 < sq:
            e = t3 + PREV[k]  # runs p -> q, right -> left
            break
    if e < 0:
        _fail_leaves(mesh, a0, b, cur)
    crossing: list[tuple[int, int, int]] = []
    for _ in range(len(mesh.alive) + 2):
        if cons[e]:
            _fail_crosses(mesh, a0, b, e)
        k = e % 3
        crossing.append((tv[e - k + NEXT[k]], tv[e - k + PREV[k]], e))
        f = twin[e]
        k = f % 3
        r = tv[f]
        if r == b:
            return b, crossing
        s = orient2d(ax, ay, bx, by, px[r], py[r])
        if s == 0:
            return r, crossing
        # Triangle (left, right, r) is CCW; leave through the edge whose ends
        # lie on either side of the line, again stored right -> left.
        e = f - k + (PREV[k] if s < 0 else NEXT[k])
    msg = f"walk from vertex {cur} to vertex {b} did not terminate"  # pragma: no cover
    raise CurveInsertError(msg)  # pragma: no cover


def _flip_out(mesh: TriMesh, a: int, b: int, crossing: list[tuple[int, int, int]]) -> None:
    """Sloan's loop: flip the edges crossing the open segment a-b until none is left.

    Queue entries are (origin, destination, half-edge hint): flips recycle
    slots, so the hint is used only while it still joins the same vertices
    (a directed edge is unique), else the edge is looked up again.
    """
    queue = deque(crossing)
    tv, twin, alive, px, py = mesh.tv, mesh.twin, mesh.alive, mesh.px, mesh.py
    flippable = mesh.flippable
    ax, ay, bx, by = px[a], py[a], px[b], py[b]
    n = len(crossing)
    budget = 50 * (n + 1) * (n + 1) + 1000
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
            e = mesh.find_edge(u, w)
            if e < 0:  # pragma: no cover - queued edges are live edges
                msg = f"crossing edge ({u}, {w}) vanished during recovery"
                raise CurveInsertError(msg)
            entry = (u, w, e)
        if not flippable(e):
            queue.append(entry)
            continue
        c, d = tv[twin[e]], tv[e]  # the new diagonal runs c -> d
        h, g = mesh.flip(e, check=False)  # flippable tested the convexity exactly
        if c == a or c == b or d == a or d == b:
            continue
        sc = orient2d(ax, ay, bx, by, px[c], py[c])
        sd = orient2d(ax, ay, bx, by, px[d], py[d])
        if sc * sd < 0:
            queue.append((c, d, h) if sc < 0 else (d, c, g))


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
    c = mesh.cons[e]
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
    raise CurveInsertError(msg)
