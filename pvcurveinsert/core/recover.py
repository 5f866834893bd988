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


def _walk(mesh: TriMesh, cur: int, b: int, a0: int) -> tuple[int, list[tuple[int, int]]]:
    """Walk from cur towards b; return (stop vertex, crossed edges as vertex pairs).

    The walk stops at b or at the first vertex lying exactly on the segment.
    Each crossed edge is given as (right, left) of the directed line cur->b.
    """
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    orient = mesh.orient
    # Find the wedge of cur's star that contains the direction of b.
    e = -1
    for t in mesh.star(cur):
        j = mesh.local_index(t, cur)
        p, q = tv[3 * t + NEXT[j]], tv[3 * t + PREV[j]]
        sp, sq = orient(cur, b, p), orient(cur, b, q)
        if sp == 0 and _ahead(mesh, cur, b, p):
            return p, []
        if sq == 0 and _ahead(mesh, cur, b, q):
            return q, []
        if sp < 0 < sq:
            e = 3 * t + j  # runs p -> q, right -> left
            break
    if e < 0:
        _fail_leaves(mesh, a0, b, cur)
    crossing: list[tuple[int, int]] = []
    for _ in range(len(mesh.alive) + 2):
        if cons[e]:
            _fail_crosses(mesh, a0, b, e)
        right, left = mesh.edge_vertices(e)
        crossing.append((right, left))
        f = twin[e]
        u, k = divmod(f, 3)
        r = tv[f]
        if r == b:
            return b, crossing
        s = orient(cur, b, r)
        if s == 0:
            return r, crossing
        # Triangle (left, right, r) is CCW; leave through the edge whose ends
        # lie on either side of the line, again stored right -> left.
        e = 3 * u + (PREV[k] if s < 0 else NEXT[k])
    msg = f"walk from vertex {cur} to vertex {b} did not terminate"  # pragma: no cover
    raise CurveInsertError(msg)  # pragma: no cover


def _flip_out(mesh: TriMesh, a: int, b: int, crossing: list[tuple[int, int]]) -> None:
    """Sloan's loop: flip the edges crossing the open segment a-b until none is left."""
    queue = deque(crossing)
    orient = mesh.orient
    n = len(crossing)
    budget = 50 * (n + 1) * (n + 1) + 1000
    while queue:
        budget -= 1
        if budget < 0:
            px, py = mesh.px, mesh.py
            msg = (
                f"recovery of curve segment ({px[a]:.10g}, {py[a]:.10g}) - "
                f"({px[b]:.10g}, {py[b]:.10g}) did not converge: {len(queue)} edges still cross"
            )
            raise CurveInsertError(msg)
        u, w = queue.popleft()
        e = mesh.find_edge(u, w)
        if e < 0:  # pragma: no cover - queued edges are live edges
            msg = f"crossing edge ({u}, {w}) vanished during recovery"
            raise CurveInsertError(msg)
        if not mesh.flippable(e):
            queue.append((u, w))
            continue
        h, _ = mesh.flip(e)
        c, d = mesh.edge_vertices(h)
        if c in (a, b) or d in (a, b):
            continue
        sc, sd = orient(a, b, c), orient(a, b, d)
        if sc * sd < 0:
            queue.append((c, d) if sc < 0 else (d, c))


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
