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

This is the hot loop of the band work, so it is written for speed in plain
floats, without changing a single bit of the result: each star is walked
once into a fan of vertex ids; stars that are clearly good enough are
rejected by a cheap sine test (all candidates at once with numpy, then again
only when a fan vertex has moved); a shared side's vector and gradient are
computed once for its two triangles; a line-search step is first tested on
the triangle of the current minimum, which is where almost all rejected
steps fail; and the orientation test is skipped when the angle test already
implies it.  ``tests/test_smooth_fast_paths.py`` checks each shortcut
against the plain computation.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from itertools import chain
from operator import sub

import numpy as np

from .predicates import CCW_BOUND, orient2d_exact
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
# When every angle a star triangle is computed to have exceeds this (radians),
# its orientation determinant is certainly positive: the computed angle at q
# is atan2(c, s) with c that determinant, so c >= ~sin(1e-6) |q-v| |q-p|,
# while the float filter of orient2d only asks c > 4.5e-16 |q-v| |q-p|.
_SURE_ANGLE = 1e-6
_PINNED = V_FROZEN | V_CURVE | V_REMOVED | V_CORNER
# Half-edge 3t+i runs v -> p when v is at local index NEXT[i]; the edge q -> v
# of that triangle is then 3t+PREV[i], at this offset (by i).
_IN_FROM_OUT = tuple(PREV[i] - i for i in range(3))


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
    # Smoothing moves points only, never the topology, so each fan is found
    # once.  The optimisation is deterministic: a vertex that did not move
    # when last tried, and none of whose fan vertices has moved since,
    # would not move now either, and is not tried again.
    fans = _fans(mesh, vertices)
    s2 = _sin2_bound(threshold)
    px, py = mesh.px, mesh.py
    # fan index -> clock when its star was last found clearly good (see
    # _still_good); the first sweep's filter is run for all fans at once.
    good_at: dict[int, int] = {}
    if s2 is not None:
        good_at = {k: 0 for k, ok in enumerate(_clearly_above_all(px, py, fans, s2)) if ok}
    moved: dict[int, None] = {}
    clock = 0
    moved_at: dict[int, int] = {}  # vertex -> clock at its last move
    has_moved = moved_at.keys()  # a live view
    idle_since: dict[int, int] = {}  # vertex -> clock when it last failed to move
    for _ in range(max(passes, 0)):
        changed = False
        for k, (v, fan, axis) in enumerate(fans):
            since = idle_since.get(v)
            if since is not None and (
                has_moved.isdisjoint(fan) or _unchanged_since(since, fan, moved_at)
            ):
                continue
            if s2 is not None:
                good_since = good_at.get(k)
                # Most vertices stop here: their star is still clearly good.
                if (good_since is not None and has_moved.isdisjoint(fan)) or _still_good(
                    px, py, v, fan, good_since, moved_at, s2
                ):
                    good_at[k] = clock
                    idle_since[v] = clock
                    continue
                good_at.pop(k, None)
            if _optimise(px, py, v, fan, max_iterations, threshold, axis):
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


def _still_good(px, py, v, fan, good_since, moved_at, s2) -> bool:
    """:func:`_clearly_above` for v's star, rechecking only what changed.

    ``good_since`` is the clock at which the filter last held for this star
    (None: never).  Only the triangles of fan vertices that moved after it
    can have changed -- v itself has not, or the filter would have been
    reset -- and the same arithmetic on the others gives the same answer.
    """
    x, y = px[v], py[v]
    if good_since is not None:
        get = moved_at.get
        changed = [i for i, w in enumerate(fan) if get(w, -1) > good_since]
        if len(changed) <= 2:  # (a closed fan's p_0 is at both of its ends)
            for i in changed:  # the one or two triangles of fan vertex i
                near = fan[max(i - 1, 0) : i + 2]
                if not _clearly_above(x, y, [px[w] for w in near], [py[w] for w in near], s2):
                    return False
            return True
    return _clearly_above(x, y, [px[w] for w in fan], [py[w] for w in fan], s2)


def _unchanged_since(since: int, fan: list[int], moved_at: dict[int, int]) -> bool:
    """True when no vertex of ``fan`` has moved at clock ``since`` or later."""
    get = moved_at.get
    for w in fan:
        if get(w, -1) >= since:
            return False
    return True


def _fans(mesh: TriMesh, vertices: Iterable[int]) -> list[tuple[int, list[int], int | None]]:
    """(v, fan, axis) of each distinct vertex of ``vertices`` that may move.

    The fan lists the star's outer vertices p_0, p_1, ..., p_n counter-
    clockwise: the star triangles are (v, p_k, p_k+1), and a closed star
    repeats p_0 at the end.  axis is None for a free interior vertex, 0 or 1
    for a vertex that may slide along an axis-parallel boundary line (the
    coordinate that changes).
    """
    n, vflag, vtri, alive = len(mesh.px), mesh.vflag, mesh.vtri, mesh.alive
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    fans = []
    for v in dict.fromkeys(vertices):
        if not 0 <= v < n or vflag[v] & _PINNED:
            continue
        if vflag[v] & V_BOUNDARY:
            fan, axis = _boundary_fan(mesh, v)
        else:
            t0 = vtri[v]
            fan = _walk(tv, twin, cons, v, t0) if t0 >= 0 and alive[t0] else None
            axis = None
        if fan is not None:
            fans.append((v, fan, axis))
    return fans


def _boundary_fan(mesh: TriMesh, v: int):
    """Fan of a boundary vertex whose two boundary edges lie on one
    axis-parallel line and carry no mark but BOUNDARY."""
    star = mesh.star(v)
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    fan = []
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
        if first:
            fan.append(tv[3 * t + NEXT[j]])
        # Consecutive star triangles share an edge: this q is the next p.
        fan.append(tv[3 * t + PREV[j]])
    a = fan[0]  # boundary neighbour after v
    b = fan[-1]  # boundary neighbour before v
    px, py = mesh.px, mesh.py
    if px[a] == px[v] == px[b]:
        return fan, 1  # vertical line: y may change
    if py[a] == py[v] == py[b]:
        return fan, 0
    return None, None


def _walk(tv, twin, cons, v: int, t0: int) -> list[int] | None:
    """The closed fan of v from its triangle t0, None if it meets a wall.

    The star is walked here rather than through :meth:`TriMesh.star` (this is
    the hot loop of smoothing): counter-clockwise from t0, the order
    ``star`` gives for a closed star.  The walk follows half-edges: in each
    triangle (v, p, q) the edge v -> p is e (its apex is q), the edge q -> v
    lies in the same triangle at a fixed offset from e, and its twin is the
    edge v -> q of the next triangle.
    """
    b = 3 * t0
    j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
    e = b + PREV[j]  # v -> p
    fan = [tv[b + NEXT[j]]]
    offset = _IN_FROM_OUT
    for _ in range(10_000):
        e_in = e + offset[e % 3]  # q -> v
        f = twin[e_in]
        if cons[e_in] or cons[e] or f < 0 or twin[e] < 0:
            return None
        fan.append(tv[e])  # q, the p of the next triangle
        if f // 3 == t0:
            return fan
        e = f
    return None  # pragma: no cover - corrupt mesh


def _sin2_bound(threshold: float | None) -> float | None:
    """The constant of :func:`_clearly_above` for ``threshold``: sin(T)^2
    grown by a relative margin of 1e-9; None when the filter cannot help (no
    threshold, or one so small or large that the margin argument fails)."""
    if threshold is None or not 0.01 <= threshold < 90.0:
        return None
    return math.sin(math.radians(threshold)) ** 2 * (1.0 + 1e-9)


def _clearly_above(x: float, y: float, xs: list[float], ys: list[float], s2: float) -> bool:
    """True when every angle of the fan's star is above a threshold T by a margin.

    A cheap filter before :func:`_star_angles` (no ``atan2``, no gradients).
    The smallest angle of a triangle is the one opposite its shortest side,
    and its sine is twice the area over the product of the two other sides;
    with c = 2 * area (> 0 for a counter-clockwise triangle) the angle is at
    least T when c^2 >= sin(T)^2 * (product of the two larger squared side
    lengths).  ``s2`` is sin(T)^2 grown by a relative margin of 1e-9
    (:func:`_sin2_bound`); for 0.01 <= T < 90 degrees that is far above the
    rounding of c and of the side lengths, so whenever this says True the
    exact test says so too; near the threshold the exact test decides.
    Consecutive triangles of the fan share a side, computed once.
    """
    fan = zip(xs, ys)  # noqa: B905 - equal lengths; strict= costs a dict per call
    ax, ay = next(fan)
    ux, uy = ax - x, ay - y  # v -> p
    uu = ux * ux + uy * uy
    for bx, by in fan:
        wx, wy = bx - x, by - y  # v -> q
        ex, ey = bx - ax, by - ay  # p -> q
        ww = wx * wx + wy * wy
        ee = ex * ex + ey * ey
        c = ux * wy - uy * wx
        if c <= 0.0:
            return False
        if ee <= uu and ee <= ww:
            big = uu * ww  # e shortest: the angle at v is the smallest
        elif uu <= ww:
            big = ww * ee  # v-p shortest: the angle at q
        else:
            big = uu * ee  # v-q shortest: the angle at p
        if c * c < s2 * big:
            return False
        ux, uy, uu, ax, ay = wx, wy, ww, bx, by
    return True


def _clearly_above_all(px, py, fans, s2: float) -> list[bool]:
    """:func:`_clearly_above` of every fan of ``fans`` (``(v, fan, axis)``
    triples), with the same arithmetic in one numpy pass: most candidates of
    a sweep are already good, and one call per fan costs far more."""
    if not fans:
        return []
    centres, fan_lists, _ = zip(*fans, strict=True)
    flat = list(chain.from_iterable(fan_lists))
    fx, fy = _gather(px, flat), _gather(py, flat)
    ends = np.cumsum(list(map(len, fan_lists)))
    counts = np.diff(ends, prepend=0) - 1  # triangles per fan
    x = np.repeat(_gather(px, centres), counts)
    y = np.repeat(_gather(py, centres), counts)
    # Triangle (v, p, q) of a fan takes p at a fan position and q at the next.
    is_p = np.ones(len(flat), dtype=bool)
    is_p[ends - 1] = False
    p = np.flatnonzero(is_p)
    ax, ay, bx, by = fx[p], fy[p], fx[p + 1], fy[p + 1]
    ux, uy = ax - x, ay - y
    wx, wy = bx - x, by - y
    ex, ey = bx - ax, by - ay
    uu = ux * ux + uy * uy
    ww = wx * wx + wy * wy
    ee = ex * ex + ey * ey
    c = ux * wy - uy * wx
    big = np.where((ee <= uu) & (ee <= ww), uu * ww, np.where(uu <= ww, ww * ee, uu * ee))
    ok = (c > 0.0) & ~(c * c < s2 * big)
    return np.logical_and.reduceat(ok, np.cumsum(counts) - counts).tolist()


def _gather(values: list[float], ids) -> np.ndarray:
    """``values[ids]`` as an array, without a Python-level loop."""
    return np.fromiter(map(values.__getitem__, ids), dtype=float, count=len(ids))


def _star_angles(x: float, y: float, x0: float, y0: float, links, lim: float = -math.inf):
    """All angles of the star of a vertex at (x, y) and their gradients in (x, y).

    The star is a fan starting at (x0, y0); ``links`` holds (bx, by, ex, ey)
    per star triangle (v, p, q): q = (bx, by), e = q - p, and p is the
    previous triangle's q.  Returns ``(angles, gx, gy)``, three entries per
    triangle (at v, p, q), or None as soon as an angle is not above ``lim``
    -- the line search then needs none of the rest.

    The gradient of the polar angle of a vector r is perp(r) / |r|^2 with
    perp(r) = (-r_y, r_x); each angle of a triangle (v, p, q) is a difference
    of polar angles, of which only those of v - p and v - q depend on v:
    the angle at q has gradient g(q) = perp(q - v) / |q - v|^2, the angle at
    p has -g(p), the angle at v has g(p) - g(q).  g of a fan vertex is
    computed once for its two triangles.
    """
    atan2, pi = math.atan2, math.pi
    angles: list[float] = []
    gxs: list[float] = []
    gys: list[float] = []
    ux, uy = x - x0, y - y0  # p -> v
    uu = ux * ux + uy * uy
    if uu == 0.0:
        return None  # v on the fan's first vertex: a degenerate star
    hx, hy = uy / uu, -ux / uu  # g(p)
    for bx, by, ex, ey in links:
        wx, wy = x - bx, y - by  # q -> v
        # At p: from p->q counter-clockwise to p->v.
        ang_p = atan2(ex * uy - ey * ux, ex * ux + ey * uy)
        # At q: from q->v counter-clockwise to q->p.
        ang_q = atan2(wy * ex - wx * ey, -(wx * ex + wy * ey))
        ang_v = pi - ang_p - ang_q
        if ang_v <= lim or ang_p <= lim or ang_q <= lim:
            return None
        ww = wx * wx + wy * wy
        gx, gy = hx, hy
        hx, hy = wy / ww, -wx / ww  # g(q)
        angles.extend((ang_v, ang_p, ang_q))
        gxs.extend((gx - hx, -gx, hx))
        gys.extend((gy - hy, -gy, hy))
        ux, uy = wx, wy
    return angles, gxs, gys


def _angles_above(x: float, y: float, ax: float, ay: float, link, lim: float) -> bool:
    """True when every angle of the star triangle (v, p, q) with v = (x, y),
    p = (ax, ay) and ``link`` (see :func:`_star_angles`, the same arithmetic)
    is above ``lim``."""
    bx, by, ex, ey = link
    wx, wy = x - bx, y - by
    ux, uy = x - ax, y - ay
    ang_p = math.atan2(ex * uy - ey * ux, ex * ux + ey * uy)
    ang_q = math.atan2(wy * ex - wx * ey, -(wx * ex + wy * ey))
    return ang_p > lim and ang_q > lim and math.pi - ang_p - ang_q > lim


def _all_ccw(x: float, y: float, xs: list[float], ys: list[float], links) -> bool:
    """True when every star triangle (v, p, q) of a fan (as in
    :func:`_star_angles`, p = (xs[k], ys[k])) is strictly counter-clockwise.

    This is orient2d(v, p, q) > 0 with its float filter inlined: its two
    products are wx * ey and wy * ex up to sign, exactly, and only an
    uncertain sign goes to the exact test.
    """
    for ax, ay, (bx, by, ex, ey) in zip(xs, ys, links, strict=False):  # xs, ys: one more
        wx, wy = x - bx, y - by
        left, right = wx * ey, wy * ex
        det = right - left
        bound = CCW_BOUND * (abs(left) + abs(right))
        if det > bound:
            continue
        if -det > bound or orient2d_exact(x, y, ax, ay, bx, by) <= 0:
            return False
    return True


def _origin_in_hull(gs: list[tuple[float, float]]) -> bool:
    """True when the origin lies in the closed convex hull of the 2D points gs.

    It does exactly when no open half-plane through the origin holds them
    all, i.e. when the directions of the points leave no angular gap > pi.
    """
    for gx, gy in gs:
        if gx == 0.0 and gy == 0.0:
            return True
    atan2, pi = math.atan2, math.pi
    dirs = sorted([atan2(gy, gx) for gx, gy in gs])
    for k in range(len(dirs) - 1):
        if dirs[k + 1] - dirs[k] > pi:
            return False
    return dirs[0] + 2 * pi - dirs[-1] <= pi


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
    n = len(gs)
    if n == 1:
        return gs[0]
    if n >= 3 and _origin_in_hull(gs):
        return 0.0, 0.0
    best = gs[0]
    best_n = best[0] ** 2 + best[1] ** 2
    for i in range(n - 1):
        ax, ay = gs[i]
        for j in range(i + 1, n):
            # The point of segment [g_i, g_j] closest to the origin.
            bx, by = gs[j]
            dx, dy = bx - ax, by - ay
            dd = dx * dx + dy * dy
            if dd <= 0.0:
                cx, cy = ax, ay
            else:
                s = min(1.0, max(0.0, -(ax * dx + ay * dy) / dd))
                cx, cy = ax + s * dx, ay + s * dy
            c = cx * cx + cy * cy
            if c < best_n:
                best, best_n = (cx, cy), c
    return best


def _direction(grads, axis) -> tuple[float, float]:
    """Steepest ascent of the minimum of the active angles, within the
    vertex's freedom (``axis`` as in :func:`_fans`)."""
    if axis is None:
        return min_norm_direction(grads)
    comp = [g[axis] for g in grads]
    if min(comp) <= 0.0 <= max(comp):
        return 0.0, 0.0  # optimal along the line
    c = min(comp, key=abs)
    return (c, 0.0) if axis == 0 else (0.0, c)


def _links(xs: list[float], ys: list[float]) -> list[tuple[float, float, float, float]]:
    """The (bx, by, ex, ey) of each star triangle of the fan through
    (xs, ys) (see :func:`_star_angles`); e is the same for every position
    of v."""
    bx, by = xs[1:], ys[1:]
    return list(zip(bx, by, map(sub, bx, xs), map(sub, by, ys)))  # noqa: B905 - all n long


def _optimise(px, py, v, fan, max_iterations, threshold, axis) -> bool:
    """Ascent on the star's minimum angle; True if v moved."""
    x, y = px[v], py[v]
    xs = [px[w] for w in fan]
    ys = [py[w] for w in fan]
    links = _links(xs, ys)
    x0, y0 = xs[0], ys[0]
    start = _star_angles(x, y, x0, y0, links)
    if start is None:
        return False  # v sits on a fan vertex: nothing to optimise
    angles, gx, gy = start
    current = min(angles)
    if threshold is not None and math.degrees(current) >= threshold:
        return False
    hypot = math.hypot
    shortest = min([hypot(ax - x, ay - y) for ax, ay in zip(xs[:-1], ys, strict=False)])
    moved = False
    for _ in range(max_iterations):
        ascent = _ascent(angles, gx, gy, current, shortest, axis)
        if ascent is None:
            break
        step, dx, dy = ascent
        # Line search: halve the step until the star stays valid and its
        # minimum rises.  Most rejected steps lower an angle of the triangle
        # of the current minimum, so that one is tested first.  Above
        # _SURE_ANGLE the angle test implies the orientation test.
        lim = current + _MIN_GAIN
        check = not lim >= _SURE_ANGLE
        k = angles.index(current) // 3
        sx, sy, slink = xs[k], ys[k], links[k]
        for _ in range(_HALVINGS):
            nx, ny = x + step * dx, y + step * dy
            if _angles_above(nx, ny, sx, sy, slink, lim) and (
                not check or _all_ccw(nx, ny, xs, ys, links)
            ):
                got = _star_angles(nx, ny, x0, y0, links, lim)
                if got is not None:
                    break
            step *= 0.5
        else:
            break  # no step raises the minimum
        x, y = nx, ny
        angles, gx, gy = got
        current = min(angles)
        moved = True
    if moved:
        px[v], py[v] = float(x), float(y)
    return moved


def _ascent(angles, gx, gy, current, shortest, axis):
    """(step, dx, dy) of the next ascent step, None when v is optimal.

    The direction d is the steepest ascent of the active angles' minimum.
    The step is the first-order one at which an inactive angle meets the
    rising minimum: along d every active angle rises at least at rate |d|^2
    (a property of the minimum-norm element), an inactive angle k changes at
    rate g_k . d.  For a vertex sliding along an axis d has a zero
    component, so the gradients need no projection onto the axis.  The step
    is capped so that v moves at most a fraction of its shortest edge.
    """
    tol = current + _ACTIVE_TOL
    active = [k for k, a in enumerate(angles) if a <= tol]
    if len(active) == 1 and axis is None:
        dx, dy = gx[active[0]], gy[active[0]]  # the common case: one angle is the minimum
    else:
        dx, dy = _direction([(gx[k], gy[k]) for k in active], axis)
    dd = dx * dx + dy * dy
    norm = math.sqrt(dd)
    # Gradients scale like 1/length: compare |d| * length with 1.
    if norm * shortest < 1e-9:
        return None
    step = _STEP_FRACTION * shortest / norm  # the cap, lowered by any earlier meeting
    # (zip without strict=: the lengths are equal, and strict= costs a dict per call)
    for a, gkx, gky in zip(angles, gx, gy):  # noqa: B905
        if a > tol:
            rate = gkx * dx + gky * dy
            if rate < dd:
                s = (a - current) / (dd - rate)
                if s < step:
                    step = s
    return step, dx, dy
