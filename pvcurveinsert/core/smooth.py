"""Optimisation-based smoothing (Freitag & Ollivier-Gooch).

Each free vertex is moved to maximise the smallest angle of the triangles
around it.  That objective is the minimum of smooth functions, so it is not
differentiable where two angles tie; the method treats it as a nonsmooth
max-min problem:

1. the *active set* is the angles within a small tolerance of the minimum;
2. the search direction is the minimum-norm element of the convex hull of
   the active angles' gradients -- the steepest ascent direction of their
   minimum; when it is (nearly) zero the vertex is optimal;
3. the step is the one at which, to first order, the first inactive angle
   would come down to meet the rising active ones, capped so the vertex
   moves at most a fraction of its shortest incident edge; it is halved
   until the move keeps every triangle of the star strictly counter-clockwise
   (exact orientation test) and raises the star's smallest angle.

Moving a vertex changes only the angles of its own star, so each accepted
move raises the local minimum and never lowers the mesh's.

A vertex on a straight, axis-parallel run of the domain boundary may slide
along it (the gradients are projected onto the boundary direction): the
domain is unchanged exactly, because one coordinate never changes.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from .predicates import orient2d
from .trimesh import (
    BOUNDARY,
    NEXT,
    PREV,
    V_BOUNDARY,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    V_MOVED,
    V_REMOVED,
    TriMesh,
)

# Angles closer than this to the minimum are active (radians, ~0.006 deg).
_ACTIVE_TOL = 1e-4
# A move must raise the star's minimum angle by more than this (radians).
_MIN_GAIN = 1e-6 * math.pi / 180.0
# Longest move in one step, as a fraction of the shortest incident edge.
_STEP_FRACTION = 0.5
_HALVINGS = 16
_PINNED = V_FROZEN | V_CURVE | V_REMOVED | V_CORNER


def smooth_vertices(
    mesh: TriMesh,
    vertices: Iterable[int],
    *,
    max_iterations: int = 20,
    passes: int = 3,
    threshold: float | None = None,
) -> list[int]:
    """Move each free vertex of ``vertices`` to maximise its star's minimum angle.

    A vertex is free when it is not flagged frozen, boundary, curve or
    removed, its star is closed and none of its edges is constrained.  The
    list is swept up to ``passes`` times (a neighbour's move changes the
    optimum), stopping early after a sweep that moved nothing.

    Parameters
    ----------
    mesh : TriMesh
        Modified in place; moved vertices get the ``V_MOVED`` flag.
    vertices : iterable of int
        Candidate vertex ids; pinned ones are skipped.
    max_iterations : int, default: 20
        Ascent steps per vertex and sweep.
    passes : int, default: 3
        Maximum number of sweeps over ``vertices``.
    threshold : float, optional
        Only move a vertex whose star's smallest angle (degrees) is below
        this.  Every vertex of a bad triangle has it in its star, so no bad
        cell is missed, while vertices whose cells are already good keep
        their exact input position (the unchanged-vertex count of Table 1).
        Default: no threshold.

    Returns
    -------
    list of int
        The vertices that moved, in order of their first move.

    Examples
    --------
    >>> import math
    >>> from pvcurveinsert.core.trimesh import TriMesh
    >>> ring = [[math.cos(k * math.pi / 3), math.sin(k * math.pi / 3)] for k in range(6)]
    >>> m = TriMesh(ring + [[0.3, 0.1]], [[6, k, (k + 1) % 6] for k in range(6)])
    >>> smooth_vertices(m, [6])
    [6]
    >>> [round(c, 2) + 0.0 for c in m.point(6)]
    [0.0, 0.0]
    """
    # Smoothing moves points only, never the topology, so each ring is found
    # once.  The optimisation is deterministic: a vertex that did not move
    # when last tried, and none of whose ring vertices has moved since,
    # would not move now either, and is not tried again.
    rings = [(v, *_movable_ring(mesh, v)) for v in dict.fromkeys(vertices)]
    rings = [(v, ring, axis, _ring_vertices(ring)) for v, ring, axis in rings if ring is not None]
    moved: dict[int, None] = {}
    clock = 0
    moved_at: dict[int, int] = {}  # vertex -> clock at its last move
    idle_since: dict[int, int] = {}  # vertex -> clock when it last failed to move
    for _ in range(max(passes, 0)):
        changed = False
        for v, ring, axis, around in rings:
            since = idle_since.get(v)
            if since is not None and all(moved_at.get(w, -1) < since for w in around):
                continue
            if _optimise(mesh, v, ring, max_iterations, threshold, axis):
                changed = True
                moved.setdefault(v)
                clock += 1
                moved_at[v] = clock
                idle_since.pop(v, None)
            else:
                idle_since[v] = clock
        if not changed:
            break
    for v in moved:
        mesh.vflag[v] |= V_MOVED
    return list(moved)


def _ring_vertices(ring: list[tuple[int, int]]) -> list[int]:
    """The distinct vertices of a ring, whose moves change the star's angles."""
    return list(dict.fromkeys(w for pq in ring for w in pq))


def _movable_ring(mesh: TriMesh, v: int):
    """(ring, axis): axis None for a free interior vertex, 0 or 1 for a vertex
    that may slide along an axis-parallel boundary line (the coordinate that
    changes); ring None when v may not move at all."""
    if not 0 <= v < mesh.n_points or mesh.vflag[v] & _PINNED:
        return None, None
    if not mesh.vflag[v] & V_BOUNDARY:
        return _free_ring(mesh, v), None
    return _boundary_ring(mesh, v)


def _boundary_ring(mesh: TriMesh, v: int):
    """Star of a boundary vertex whose two boundary edges lie on one
    axis-parallel line and carry no mark but BOUNDARY."""
    star = mesh.star(v)
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    ring = []
    for k, t in enumerate(star):
        j = mesh.local_index(t, v)
        e_in, e_out = 3 * t + NEXT[j], 3 * t + PREV[j]
        first, last = k == 0, k == len(star) - 1
        for e, rim_ok in ((e_out, first), (e_in, last)):
            if twin[e] < 0:
                if not rim_ok or cons[e] != BOUNDARY:
                    return None, None
            elif cons[e]:
                return None, None
        ring.append((tv[3 * t + NEXT[j]], tv[3 * t + PREV[j]]))
    a = ring[0][0]  # boundary neighbour after v
    b = ring[-1][1]  # boundary neighbour before v
    px, py = mesh.px, mesh.py
    if px[a] == px[v] == px[b]:
        return ring, 1  # vertical line: y may change
    if py[a] == py[v] == py[b]:
        return ring, 0
    return None, None


def _free_ring(mesh: TriMesh, v: int) -> list[tuple[int, int]] | None:
    """The (p, q) of each star triangle (v, p, q), or None if v may not move.

    The star is walked here rather than through :meth:`TriMesh.star` (this is
    the hot loop of smoothing): counter-clockwise from ``vtri[v]``, the order
    ``star`` gives for a closed star, and the twin half-edge tells v's local
    index in the next triangle without searching for it.
    """
    if not 0 <= v < mesh.n_points or mesh.vflag[v] & _PINNED:
        return None
    t0 = mesh.vtri[v]
    if t0 < 0 or not mesh.alive[t0]:
        return None
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    b = 3 * t0
    j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
    ring = []
    t = t0
    for _ in range(10_000):
        b = 3 * t
        e_in, e_out = b + NEXT[j], b + PREV[j]  # q -> v and v -> p
        f = twin[e_in]
        if cons[e_in] or cons[e_out] or f < 0 or twin[e_out] < 0:
            return None
        ring.append((tv[b + NEXT[j]], tv[b + PREV[j]]))
        t = f // 3
        if t == t0:
            return ring
        # f runs v -> q in the next triangle, so it is that triangle's edge PREV[j'].
        j = NEXT[f - 3 * t]
    return None  # pragma: no cover - corrupt mesh


def _star_angles(
    x: float, y: float, ring: list[tuple[float, float, float, float]]
) -> tuple[list[float], list[tuple[float, float]]]:
    """All angles of the star of a vertex at (x, y) and their gradients in (x, y).

    The gradient of the polar angle of a vector r is perp(r) / |r|^2 with
    perp(r) = (-r_y, r_x); each angle of a triangle (v, p, q) is a difference
    of polar angles, of which only those of v - p and v - q depend on v.
    """
    angles: list[float] = []
    grads: list[tuple[float, float]] = []
    for ax, ay, bx, by in ring:
        ux, uy = x - ax, y - ay  # p -> v
        wx, wy = x - bx, y - by  # q -> v
        ex, ey = bx - ax, by - ay  # p -> q
        uu = ux * ux + uy * uy
        ww = wx * wx + wy * wy
        # At p: from p->q counter-clockwise to p->v.
        ang_p = math.atan2(ex * uy - ey * ux, ex * ux + ey * uy)
        # At q: from q->v counter-clockwise to q->p.
        ang_q = math.atan2(wy * ex - wx * ey, -(wx * ex + wy * ey))
        gpx, gpy = -uy / uu, ux / uu
        gqx, gqy = wy / ww, -wx / ww
        angles.extend((math.pi - ang_p - ang_q, ang_p, ang_q))
        grads.extend(((-gpx - gqx, -gpy - gqy), (gpx, gpy), (gqx, gqy)))
    return angles, grads


def _clearly_above(x: float, y: float, ring, threshold: float) -> bool:
    """True when every angle of the star is above ``threshold`` degrees by a margin.

    A cheap filter before :func:`_star_angles` (no ``atan2``, no gradients):
    an angle A between edge vectors u and w is at least T < 90 degrees when
    u.w <= 0 or (u.w)^2 <= cos(T)^2 |u|^2 |w|^2.  The relative margin of
    1e-9 (about 1e-9 rad) is far above rounding, so whenever this says True
    the exact test says so too; near the threshold the exact test decides.
    """
    if not 0.0 < threshold < 90.0:
        return False
    c2 = math.cos(math.radians(threshold)) ** 2 * (1.0 - 1e-9)
    for ax, ay, bx, by in ring:
        ux, uy = ax - x, ay - y  # v -> p
        wx, wy = bx - x, by - y  # v -> q
        ex, ey = bx - ax, by - ay  # p -> q
        uu = ux * ux + uy * uy
        ww = wx * wx + wy * wy
        ee = ex * ex + ey * ey
        d = ux * wx + uy * wy  # at v
        if d > 0.0 and d * d > c2 * uu * ww:
            return False
        d = -(ux * ex + uy * ey)  # at p
        if d > 0.0 and d * d > c2 * uu * ee:
            return False
        d = wx * ex + wy * ey  # at q
        if d > 0.0 and d * d > c2 * ww * ee:
            return False
    return True


def _min_norm_on_segment(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    """Point of segment [a, b] closest to the origin."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    dd = dx * dx + dy * dy
    if dd <= 0.0:
        return a
    s = min(1.0, max(0.0, -(a[0] * dx + a[1] * dy) / dd))
    return a[0] + s * dx, a[1] + s * dy


def _origin_in_hull(gs: list[tuple[float, float]]) -> bool:
    """True when the origin lies in the closed convex hull of the 2D points gs.

    It does exactly when no open half-plane through the origin holds them
    all, i.e. when the directions of the points leave no angular gap > pi.
    """
    if any(gx == 0.0 and gy == 0.0 for gx, gy in gs):
        return True
    dirs = sorted(math.atan2(gy, gx) for gx, gy in gs)
    gaps = [dirs[k + 1] - dirs[k] for k in range(len(dirs) - 1)]
    gaps.append(dirs[0] + 2 * math.pi - dirs[-1])
    return max(gaps) <= math.pi


def min_norm_direction(gs: list[tuple[float, float]]) -> tuple[float, float]:
    """Minimum-norm element of the convex hull of the 2D vectors ``gs``.

    Exact for any count: the origin when it lies in the hull, otherwise the
    closest point of the closest hull edge (every pair is tried; active sets
    are small).

    Examples
    --------
    >>> min_norm_direction([(1.0, 1.0), (1.0, -1.0)])
    (1.0, 0.0)
    >>> min_norm_direction([(1.0, 0.0), (-1.0, 1.0), (-1.0, -1.0)])
    (0.0, 0.0)
    """
    if len(gs) == 1:
        return gs[0]
    if len(gs) >= 3 and _origin_in_hull(gs):
        return 0.0, 0.0
    best = gs[0]
    best_n = best[0] ** 2 + best[1] ** 2
    for i in range(len(gs)):
        for j in range(i + 1, len(gs)):
            cx, cy = _min_norm_on_segment(gs[i], gs[j])
            n = cx * cx + cy * cy
            if n < best_n:
                best, best_n = (cx, cy), n
    return best


def _project(grads, axis):
    """Gradients restricted to moving along one coordinate axis."""
    if axis is None:
        return grads
    if axis == 0:
        return [(gx, 0.0) for gx, _ in grads]
    return [(0.0, gy) for _, gy in grads]


def _direction(grads, axis) -> tuple[float, float]:
    if axis is None:
        return min_norm_direction(grads)
    comp = [g[axis] for g in grads]
    if min(comp) <= 0.0 <= max(comp):
        return 0.0, 0.0  # optimal along the line
    c = min(comp, key=abs)
    return (c, 0.0) if axis == 0 else (0.0, c)


def _optimise(
    mesh: TriMesh, v: int, ids: list[tuple[int, int]], max_iterations: int, threshold, axis=None
) -> bool:
    """Ascent on the star's minimum angle; True if v moved."""
    px, py = mesh.px, mesh.py
    ring = [(px[p], py[p], px[q], py[q]) for p, q in ids]
    x, y = px[v], py[v]
    if threshold is not None and _clearly_above(x, y, ring, threshold):
        return False  # most vertices stop here: their star is already good
    angles, grads = _star_angles(x, y, ring)
    current = min(angles)
    if threshold is not None and math.degrees(current) >= threshold:
        return False
    shortest = min(math.hypot(px[p] - x, py[p] - y) for p, _ in ids)
    moved = False
    for _ in range(max_iterations):
        active = [k for k, a in enumerate(angles) if a <= current + _ACTIVE_TOL]
        dx, dy = _direction(_project([grads[k] for k in active], axis), axis)
        dd = dx * dx + dy * dy
        norm = math.sqrt(dd)
        # Gradients scale like 1/length: compare |d| * length with 1.
        if norm * shortest < 1e-9:
            break
        step = _predicted_step(angles, _project(grads, axis), active, current, dx, dy, dd)
        step = min(step, _STEP_FRACTION * shortest / norm)
        accepted = _line_search(ring, x, y, dx, dy, step, current)
        if accepted is None:
            break
        x, y, angles, grads, current = accepted
        moved = True
    if moved:
        mesh.set_point(v, x, y)
    return moved


def _predicted_step(angles, grads, active, current, dx, dy, dd) -> float:
    """First-order step at which an inactive angle meets the rising minimum.

    Along d every active angle rises at least at rate |d|^2 (a property of
    the minimum-norm element); an inactive angle k changes at rate g_k . d.
    """
    step = math.inf
    is_active = set(active)
    for k, a in enumerate(angles):
        if k in is_active:
            continue
        rate = grads[k][0] * dx + grads[k][1] * dy
        if rate < dd:
            step = min(step, (a - current) / (dd - rate))
    return step


def _line_search(ring, x, y, dx, dy, step, current):
    """Halve the step until the star stays valid and its minimum rises."""
    for _ in range(_HALVINGS):
        nx, ny = x + step * dx, y + step * dy
        if all(orient2d(nx, ny, ax, ay, bx, by) > 0 for ax, ay, bx, by in ring):
            angles, grads = _star_angles(nx, ny, ring)
            low = min(angles)
            if low > current + _MIN_GAIN:
                return nx, ny, angles, grads, low
        step *= 0.5
    return None
