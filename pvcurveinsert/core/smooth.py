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
floats, without changing a single bit of the result.  Most candidates'
stars are already at least the threshold: one numpy pass finds those that
clearly are (a cheap sine test per triangle), and a move retests only the
mover's triangles, so those vertices are skipped without even walking their
stars (:class:`_Good`); a vertex tried before is not tried again until a
neighbour moves.  In the ascent itself, a shared side's vector and gradient
are computed once for its two triangles; a line-search step is first tested
on the triangle of the current minimum, which is where almost all rejected
steps fail; and the orientation test is skipped when the angle test already
implies it.  ``tests/test_smooth_fast_paths.py`` and ``tests/test_smooth.py``
check each shortcut against the plain computation.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from itertools import compress
from operator import sub

import numpy as np

from .predicates import orient2d
from .trimesh import (
    BOUNDARY,
    NEXT,
    PREV,
    V_BOUNDARY,
    V_MOVED,
    V_PINNED,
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
_PINNED = V_PINNED  # the kernel refuses to move these (TriMesh.set_point)
_NEVER = 1 << 62  # an idle clock no move reaches: the vertex is never tried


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
    # once, when first needed: most candidates are clearly good and never
    # need theirs.  The optimisation is deterministic: a vertex that did not
    # move when last tried, and none of whose neighbours has moved since,
    # would not move now either, and is not tried again.
    cands = _candidates(mesh, vertices)
    fans: dict[int, tuple] = {}  # v -> (fan, axis) as in _fan; (None, None): v stays
    good = _Good(mesh, cands, threshold)  # vertices that would not move
    moved: dict[int, None] = {}
    clock = 0
    # vertex -> clock at the last move of a neighbour: the neighbours of v
    # are its fan, and v is in the fan of each of them.
    touched: dict[int, int] = {}
    idle_since: dict[int, int] = {}  # vertex -> clock when it last failed to move
    for _ in range(max(passes, 0)):
        changed = False
        for v in cands:
            if v in good:  # most vertices stop here
                continue
            since = idle_since.get(v)
            if since is not None and touched.get(v, -1) < since:
                continue
            fan, axis = fans.get(v) or fans.setdefault(v, _fan(mesh, v))
            if fan is None:
                idle_since[v] = _NEVER
                continue
            done, low = _optimise(mesh, v, fan, max_iterations, threshold, axis)
            if done:
                changed = True
                moved.setdefault(v)
                clock += 1
                idle_since.pop(v, None)
                for w in fan:
                    touched[w] = clock
                good.moved(v, fan, low)
            else:
                idle_since[v] = clock
                good.stayed(v, low)
        if not changed:
            break
    for v in moved:
        mesh.flag_vertex(v, V_MOVED)
    return list(moved)


class _Good(set):
    """The candidates that would not move: their stars are at least the threshold.

    Every triangle of such a star, when it last changed, was found to have
    all its angles, as :func:`_optimise` computes them from the vertex, at
    least the threshold: so the optimisation would stop at its first test,
    and skipping the vertex changes nothing (trying one this misses only
    costs the time to find that out).  Each triangle was checked in one of
    three ways, the first two with a relative margin of 1e-9, far above the
    rounding of angles computed from any corner of a triangle:

    * the sine test of :func:`_clearly_above` (true from any corner): for
      all candidates at once to begin with (:func:`_clearly_good_stars`),
      and for the star of a vertex that has moved (:meth:`moved`), whose
      triangles are the only ones a move changes;
    * the angles the optimisation of a moved vertex ended with, when even
      their minimum is above the threshold by the margin (:meth:`moved`);
    * the exact test itself, for a vertex that did not move (:meth:`stayed`).

    Empty, and never filled, when :func:`_sin2_bound` finds no usable bound.
    """

    def __init__(self, mesh: TriMesh, vertices: list[int], threshold: float | None) -> None:
        super().__init__()
        self.px, self.py = mesh.px, mesh.py
        self.threshold = threshold
        self.s2 = _sin2_bound(threshold)
        if self.s2 is None:
            return
        self.safe = math.radians(threshold) * (1.0 + 1e-9)
        if vertices:
            self.update(compress(vertices, _clearly_good_stars(mesh, vertices, self.s2)))

    def stayed(self, v: int, low: float) -> None:
        """v did not move and its smallest angle is ``low`` (radians)."""
        if self.s2 is not None and math.degrees(low) >= self.threshold:
            self.add(v)  # as _optimise decides

    def moved(self, v: int, fan: list[int], low: float) -> None:
        """v has moved and its smallest angle is now ``low`` (radians)."""
        if self.s2 is None:
            return
        if low >= self.safe:
            self.add(v)  # and no neighbour lost anything
            return
        px, py = self.px, self.py
        ok = _triangles_above(px[v], py[v], [px[w] for w in fan], [py[w] for w in fan], self.s2)
        if all(ok):
            self.add(v)
            return
        self.discard(v)
        for k, fine in enumerate(ok):
            if not fine:  # p_k and p_k+1 have this triangle in their stars too
                self.discard(fan[k])
                self.discard(fan[k + 1])


def _candidates(mesh: TriMesh, vertices: Iterable[int]) -> list[int]:
    """The distinct vertices of ``vertices`` that exist and are not pinned."""
    n, vflag = len(mesh.px), mesh.vflag
    return [v for v in dict.fromkeys(vertices) if 0 <= v < n and not vflag[v] & _PINNED]


def _fans(mesh: TriMesh, vertices: Iterable[int]) -> list[tuple[int, list[int], int | None]]:
    """(v, fan, axis) of each distinct vertex of ``vertices`` that may move
    (see :func:`_fan`)."""
    fans = []
    for v in _candidates(mesh, vertices):
        fan, axis = _fan(mesh, v)
        if fan is not None:
            fans.append((v, fan, axis))
    return fans


def _fan(mesh: TriMesh, v: int) -> tuple[list[int] | None, int | None]:
    """(fan, axis) of an unpinned vertex v; (None, None) if it may not move.

    The fan lists the star's outer vertices p_0, p_1, ..., p_n counter-
    clockwise: the star triangles are (v, p_k, p_k+1), and a closed star
    repeats p_0 at the end.  axis is None for a free interior vertex, 0 or 1
    for a vertex that may slide along an axis-parallel boundary line (the
    coordinate that changes).
    """
    if mesh.vflag[v] & V_BOUNDARY:
        return _boundary_fan(mesh, v)
    return mesh.closed_ring(v), None


def _boundary_fan(mesh: TriMesh, v: int):
    """Fan of a boundary vertex whose two boundary edges lie on one
    axis-parallel line and carry no mark but BOUNDARY."""
    star = mesh.star(v)
    tv, twin, kind = mesh.tv, mesh.twin, mesh.kind
    fan = []
    for k, t in enumerate(star):
        j = mesh.local_index(t, v)
        e_in, e_out = 3 * t + NEXT[j], 3 * t + PREV[j]
        first, last = k == 0, k == len(star) - 1
        for e, rim_ok in ((e_out, first), (e_in, last)):
            if twin[e] < 0:
                if not rim_ok or kind(e) != BOUNDARY:
                    return None, None
            elif kind(e):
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
    exact test says so too, from whichever corner the triangle's angles are
    computed; near the threshold the exact test decides.
    """
    return all(_triangles_above(x, y, xs, ys, s2))


def _triangles_above(x: float, y: float, xs: list[float], ys: list[float], s2: float) -> list[bool]:
    """The test of :func:`_clearly_above` for each triangle (v, p_k, p_k+1)
    of the fan on its own; consecutive triangles share a side, computed once."""
    out = []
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
        if ee <= uu and ee <= ww:
            big = uu * ww  # e shortest: the angle at v is the smallest
        elif uu <= ww:
            big = ww * ee  # v-p shortest: the angle at q
        else:
            big = uu * ee  # v-q shortest: the angle at p
        out.append(c > 0.0 and not c * c < s2 * big)
        ux, uy, uu, ax, ay = wx, wy, ww, bx, by
    return out


def _clearly_good_stars(mesh: TriMesh, vertices: list[int], s2: float) -> list[bool]:
    """For each of ``vertices``: whether every live triangle around it passes
    the sine test of :func:`_clearly_above` (constant ``s2``).

    One numpy pass over the triangles that touch any of them, each tested
    once from its first corner: the test's margin argument holds from any
    corner, so True still implies the exact test.  Most candidates of a
    sweep are already good, and this needs neither their fans nor a call per
    star.
    """
    n = len(mesh.px)
    tv = np.fromiter(mesh.tv, dtype=np.int64, count=len(mesh.tv)).reshape(-1, 3)
    alive = np.frombuffer(bytes(mesh.alive), dtype=bool)
    mark = np.zeros(n, dtype=bool)
    mark[vertices] = True
    g = mark[tv]  # (a dead slot may hold -1: it is dropped by `alive`)
    tri = tv[alive & (g[:, 0] | g[:, 1] | g[:, 2])]
    xs = np.fromiter(mesh.px, dtype=float, count=n)[tri]
    ys = np.fromiter(mesh.py, dtype=float, count=n)[tri]
    ux, uy = xs[:, 1] - xs[:, 0], ys[:, 1] - ys[:, 0]
    wx, wy = xs[:, 2] - xs[:, 0], ys[:, 2] - ys[:, 0]
    ex, ey = xs[:, 2] - xs[:, 1], ys[:, 2] - ys[:, 1]
    uu = ux * ux + uy * uy
    ww = wx * wx + wy * wy
    ee = ex * ex + ey * ey
    c = ux * wy - uy * wx
    big = np.where((ee <= uu) & (ee <= ww), uu * ww, np.where(uu <= ww, ww * ee, uu * ee))
    ok = (c > 0.0) & ~(c * c < s2 * big)
    bad = np.zeros(n, dtype=bool)
    bad[tri[~ok].reshape(-1)] = True
    return (~bad[vertices]).tolist()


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

    (orient2d(v, p, q) > 0; the line search rarely needs it, see _SURE_ANGLE.)
    """
    for ax, ay, (bx, by, _, _) in zip(xs, ys, links, strict=False):  # xs, ys: one more
        if orient2d(x, y, ax, ay, bx, by) <= 0:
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


def _optimise(mesh: TriMesh, v, fan, max_iterations, threshold, axis) -> tuple[bool, float]:
    """Ascent on the star's minimum angle: (whether v moved, the star's
    smallest angle in radians at the end; -inf for a degenerate star).
    A vertex that moved is moved in ``mesh``."""
    px, py = mesh.px, mesh.py
    x, y = px[v], py[v]
    xs = [px[w] for w in fan]
    ys = [py[w] for w in fan]
    links = _links(xs, ys)
    x0, y0 = xs[0], ys[0]
    start = _star_angles(x, y, x0, y0, links)
    if start is None:
        return False, -math.inf  # v sits on a fan vertex: nothing to optimise
    angles, gx, gy = start
    current = min(angles)
    if threshold is not None and math.degrees(current) >= threshold:
        return False, current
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
        mesh.set_point(v, x, y)
    return moved, current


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
