"""Insertion of the curve points into the band mesh (paper §3.3).

Each point goes in alone (the paper's choice): it splits its cell 1->3, or the
two cells of an edge 2->4, or a boundary edge's cell 1->2; a point at an
existing vertex reuses that vertex.  A curve point is never moved off the
curve: a vertex is reused, or an edge split at the point, only when it lies
within rounding of it (a few ulps); a point merely near a vertex or a wall
is its own vertex, and the later stages deal with the small cells.  Only a
point the walk finds outside the mesh (a boundary crossing rounded the
wrong way) and an open curve's end (a crossing computed to a tolerance) go
onto the wall.  "On" is decided exactly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .errors import BandTooSmallError, CurveInsertError, InvalidCurveError
from .predicates import orient2d
from .trimesh import (
    BOUNDARY,
    NEXT,
    PREV,
    RIM,
    V_BOUNDARY,
    V_CURVE,
    V_INSERTED,
    TriMesh,
)

# Squared-distance margin of the quick rejection in _near_edge.
_FAR = 1.0 + 1e-6
# A vertex or edge this many ulps (of the point's coordinates or length
# scale) from a curve point is on the curve to rounding: the checker allows 16
# ulps of the largest coordinate, so 4 of the point's own size is safely inside.
_ON_ULPS = 4.0
_EPS = float(np.finfo(np.float64).eps)
# Flags of a curve point inserted inside a triangle.
_NEW_INSIDE = V_INSERTED | V_CURVE


def insert_point(
    mesh: TriMesh,
    x: float,
    y: float,
    *,
    hint: int = -1,
    vertex_tol: float = 0.0,
    edge_tol: float = 0.0,
    wall_edge_tol: float = 0.0,
) -> tuple[int, bool]:
    """Insert the point (x, y) into ``mesh``; return ``(vertex id, reused)``.

    Parameters
    ----------
    mesh : TriMesh
        Changed in place.
    x, y : float
        The point.
    hint : int, default: -1
        Triangle to start the point location from.
    vertex_tol : float, default: 0.0
        A vertex of the containing triangle this close is reused.
    edge_tol : float, default: 0.0
        A point this close to an unconstrained interior edge is projected onto
        it and splits it.
    wall_edge_tol : float, default: 0.0
        The same for boundary and curve edges (larger: a point very close to a
        wall would leave a sliver no flip can remove).

    Returns
    -------
    (int, bool)
        The vertex now at the point and whether it already existed.  A new
        vertex is flagged ``V_INSERTED | V_CURVE`` (plus ``V_BOUNDARY`` on a
        boundary edge); a reused one gets ``V_CURVE``.

    A point just outside the mesh (within ``wall_edge_tol`` of a rim edge or
    ``vertex_tol`` of a rim vertex, as rounding leaves curve ends computed on
    the boundary) is snapped onto it.

    Raises
    ------
    CurveInsertError
        If the point is outside the mesh, or would split a band rim edge (the
        band is too small there).

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> insert_point(m, 0.5, 0.5)  # on the diagonal: 2 -> 4
    (4, False)
    >>> insert_point(m, 1.0, 1e-3, vertex_tol=0.01)
    (1, True)
    >>> m.n_alive
    4
    """
    return _insert(mesh, x, y, hint, vertex_tol, edge_tol, wall_edge_tol)


def _insert(mesh: TriMesh, x, y, hint, vertex_tol, edge_tol, wall_edge_tol) -> tuple[int, bool]:
    """:func:`insert_point` with positional arguments."""
    t, kind, i = mesh.locate(x, y, hint)
    return _insert_located(mesh, t, kind, i, x, y, vertex_tol, edge_tol, wall_edge_tol)


def _insert_located(mesh: TriMesh, t, kind, i, x, y, vertex_tol, edge_tol, wall_edge_tol):
    """:func:`_insert` once ``mesh.locate`` has said ``(t, kind, i)``."""
    if t < 0:
        return _snap_from_outside(mesh, x, y, vertex_tol, wall_edge_tol)
    tv = mesh.tv
    if kind == 2:
        return _reuse(mesh, tv[3 * t + i])
    v = _near_vertex(mesh, t, kind, i, x, y, vertex_tol)
    if v >= 0:
        return _reuse(mesh, v)
    e, qx, qy = _near_edge(mesh, t, kind, i, x, y, edge_tol, wall_edge_tol)
    if e >= 0:
        _refuse_rim(mesh, e, x, y)
        if _edge_split_valid(mesh, e, qx, qy):
            return _split_edge(mesh, e, qx, qy), False
        if kind == 1:  # pragma: no cover - exact on-edge splits are always valid
            msg = f"cannot split edge {mesh.edge_vertices(e)} at ({qx!r}, {qy!r})"
            raise CurveInsertError(msg)
        # The projection would invert a cell (extreme sliver): keep the point.
    return _split_triangle(mesh, t, x, y), False


def _clear_inside(mesh: TriMesh, t: int, x, y, vertex_tol, edge_tol, wall_tol) -> bool:
    """True if, for a point strictly inside t, :func:`_near_vertex` and
    :func:`_near_edge` certainly find nothing (False: they must look).

    The common case, decided on t's three points loaded once: a vertex
    farther than ``_FAR * vertex_tol`` in x or in y is farther than the
    tolerance whatever the rounding of its squared distance, and an edge
    fails _near_edge's own quick rejection, computed here to the same value
    (its ``dx * (y - ay) - dy * (x - ax)`` is ``dy * (ax - x) - dx * (ay - y)``
    exactly: negation is exact).
    """
    tv, cons = mesh.tv, mesh.cons
    px, py = mesh.px, mesh.py
    b = 3 * t
    u = tv[b]
    v = tv[b + 1]
    w = tv[b + 2]
    ux = px[u]
    uy = py[u]
    vx = px[v]
    vy = py[v]
    wx = px[w]
    wy = py[w]
    # The vertices relative to the point.
    rux = ux - x
    ruy = uy - y
    rvx = vx - x
    rvy = vy - y
    rwx = wx - x
    rwy = wy - y
    if vertex_tol > 0.0:
        r = _FAR * vertex_tol
        if -r < rux < r and -r < ruy < r:
            return False
        if -r < rvx < r and -r < rvy < r:
            return False
        if -r < rwx < r and -r < rwy < r:
            return False
    # Edge b + i runs from vertex i + 1 to vertex i + 2: v->w, w->u, u->v.
    tol_e = wall_tol if cons[b] else edge_tol
    if tol_e > 0.0:
        dx = wx - vx
        dy = wy - vy
        cross = dy * rvx - dx * rvy
        if cross * cross <= _FAR * tol_e * tol_e * (dx * dx + dy * dy):
            return False
    tol_e = wall_tol if cons[b + 1] else edge_tol
    if tol_e > 0.0:
        dx = ux - wx
        dy = uy - wy
        cross = dy * rwx - dx * rwy
        if cross * cross <= _FAR * tol_e * tol_e * (dx * dx + dy * dy):
            return False
    tol_e = wall_tol if cons[b + 2] else edge_tol
    if tol_e > 0.0:
        dx = vx - ux
        dy = vy - uy
        cross = dy * rux - dx * ruy
        if cross * cross <= _FAR * tol_e * tol_e * (dx * dx + dy * dy):
            return False
    return True


def _refuse_rim(mesh: TriMesh, e: int, x: float, y: float) -> None:
    if mesh.kind(e) & RIM:
        msg = (
            f"curve point ({x:.10g}, {y:.10g}) lies on or next to the rim of the band "
            f"(edge {mesh.edge_vertices(e)}): the band is too small"
        )
        raise BandTooSmallError(msg)  # the pipeline retries on a wider band


def _snap_from_outside(
    mesh: TriMesh, x: float, y: float, vertex_tol: float, wall_tol: float, on_tol: float = 0.0
):
    """Insert a point just outside the mesh onto the closest rim edge or vertex.

    Curve ends computed on the boundary are often a rounding error outside
    it; within the wall tolerance they are projected onto the boundary (or
    reuse a rim vertex) instead of failing.  This scans the rim, which is
    fine: it only runs for points the walk could not place.
    """
    tv, px, py = mesh.tv, mesh.px, mesh.py
    best_v, best_vd = -1, vertex_tol * vertex_tol
    near: list[tuple[float, int, float, float]] = []
    for t in mesh.alive_triangles():
        for r in (0, 1, 2):
            e = 3 * t + r
            if mesh.twin[e] >= 0:
                continue
            a, b = tv[3 * t + NEXT[r]], tv[3 * t + PREV[r]]
            d = (px[a] - x) ** 2 + (py[a] - y) ** 2
            if d <= best_vd:
                best_v, best_vd = a, d
            ax, ay = px[a], py[a]
            dx, dy = px[b] - ax, py[b] - ay
            len2 = dx * dx + dy * dy
            s = ((x - ax) * dx + (y - ay) * dy) / len2
            dist = abs(dx * (y - ay) - dy * (x - ax)) / math.sqrt(len2)
            if 0.0 < s < 1.0 and dist <= wall_tol:
                near.append((dist, e, ax + s * dx if dx else ax, ay + s * dy if dy else ay))
    # The closest rim feature wins: a vertex only where it is nearer than
    # every edge (beyond a convex corner), so the point moves as little as it can.
    # A vertex within rounding (``on_tol``) of the point is the point.
    if best_v >= 0 and (best_vd <= on_tol * on_tol or not any(d * d < best_vd for d, *_ in near)):
        return _reuse(mesh, best_v)
    # Closest edge first; a projection that would invert a sliver tries the next.
    for _, e, qx, qy in sorted(near):
        _refuse_rim(mesh, e, x, y)
        if _edge_split_valid(mesh, e, qx, qy):
            return _split_edge(mesh, e, qx, qy), False
    if best_v >= 0:
        return _reuse(mesh, best_v)
    msg = f"curve point ({x:.10g}, {y:.10g}) is outside the mesh"
    raise CurveInsertError(msg)


def _reuse(mesh: TriMesh, v: int) -> tuple[int, bool]:
    mesh.flag_vertex(v, V_CURVE)
    return v, True


def _near_vertex(mesh: TriMesh, t: int, kind: int, i: int, x, y, tol: float) -> int:
    """Closest vertex of t (and of the cell across the edge for kind 1) within tol."""
    if tol <= 0.0:
        return -1
    tv, px, py = mesh.tv, mesh.px, mesh.py
    cand = [tv[3 * t], tv[3 * t + 1], tv[3 * t + 2]]
    if kind == 1:
        f = mesh.twin[3 * t + i]
        if f >= 0:
            cand.append(tv[f])
    best, best_d = -1, tol * tol
    for v in cand:
        d = (px[v] - x) ** 2 + (py[v] - y) ** 2
        if d <= best_d:
            best, best_d = v, d
    return best


def _near_edge(mesh: TriMesh, t: int, kind: int, i: int, x, y, tol: float, wall_tol: float):
    """(half-edge, projected x, projected y) of the closest edge within tolerance.

    A point exactly on an edge is kept as it is; otherwise it is projected
    perpendicularly, and only onto the open edge.  Returns ``(-1, x, y)`` if
    no edge is close enough.
    """
    if kind == 1:
        return 3 * t + i, x, y
    tv, px, py, cons = mesh.tv, mesh.px, mesh.py, mesh.cons
    best = (-1, x, y)
    best_d = math.inf
    for r in (0, 1, 2):
        e = 3 * t + r
        tol_e = wall_tol if cons[e] else tol
        if tol_e <= 0.0:
            continue
        a, b = tv[3 * t + NEXT[r]], tv[3 * t + PREV[r]]
        ax, ay = px[a], py[a]
        dx, dy = px[b] - ax, py[b] - ay
        len2 = dx * dx + dy * dy
        cross = dx * (y - ay) - dy * (x - ax)
        # Clearly farther than tol_e (the margin dwarfs the rounding of both
        # sides): skip the division and the square root.  Most edges go here.
        if cross * cross > _FAR * tol_e * tol_e * len2:
            continue
        s = ((x - ax) * dx + (y - ay) * dy) / len2
        if not 0.0 < s < 1.0:
            continue
        # Perpendicular distance from the (positive) cross product: inside t.
        dist = abs(cross) / math.sqrt(len2)
        if dist <= tol_e and dist < best_d:
            best_d = dist
            # A horizontal or vertical edge projects exactly onto its line.
            best = (e, ax + s * dx if dx else ax, ay + s * dy if dy else ay)
    return best


def _edge_split_valid(mesh: TriMesh, e: int, qx: float, qy: float) -> bool:
    """Exact: splitting e at q leaves every new triangle strictly CCW."""
    px, py = mesh.px, mesh.py
    a, b = mesh.edge_vertices(e)
    apexes = [mesh.tv[e]]
    if mesh.twin[e] >= 0:
        apexes.append(mesh.tv[mesh.twin[e]])
    for k, c in enumerate(apexes):
        u, w = (a, b) if k == 0 else (b, a)
        if orient2d(px[c], py[c], px[u], py[u], qx, qy) <= 0:
            return False
        if orient2d(px[c], py[c], qx, qy, px[w], py[w]) <= 0:
            return False
    return True


def _split_edge(mesh: TriMesh, e: int, x: float, y: float) -> int:
    """Split edge e at (x, y): 2 -> 4 inside, 1 -> 2 on the rim; halves keep marks."""
    flags = V_INSERTED | V_CURVE
    if mesh.kind(e) & BOUNDARY:
        flags |= V_BOUNDARY
    v = mesh.add_point(x, y, flags)
    mesh.split_edge(e, v)
    return v


def _split_triangle(mesh: TriMesh, t: int, x: float, y: float) -> int:
    """Split triangle t 1 -> 3 at the interior point (x, y)."""
    v = mesh.add_point(x, y, _NEW_INSIDE)
    mesh.split_triangle(t, v)
    return v


def insert_curve_points(
    mesh: TriMesh,
    xy: Sequence[Sequence[float]],
    ls: float | Sequence[float],
    *,
    closed: bool = False,
    vertex_factor: float = 0.0,
    edge_factor: float = 0.0,
    wall_factor: float = 0.0,
    outside_factor: float = 0.05,
    end_wall_factor: float = 1e-9,
) -> list[int]:
    """Insert the curve points in order; return the chain of vertex ids.

    Each point is inserted on its own (:func:`insert_point`) with tolerances
    ``factor * ls`` of its local length scale, locating from the previous
    point's triangle.  Consecutive points that land on the same vertex appear
    once.  For a closed curve the chain ends with its first id.

    Parameters
    ----------
    mesh : TriMesh
        Changed in place.
    xy : (n, 2) array_like of float
        The curve points in curve order.
    ls : float or (n,) array_like of float
        Length scale at each point.
    closed : bool, default: False
        Close the chain.
    vertex_factor, edge_factor, wall_factor : float, default: 0.0
        Tolerances of :func:`insert_point` relative to ``ls``, on top of the
        rounding tolerance (0: the curve is never moved).
    outside_factor : float, default: 0.05
        A point outside the mesh this close (relative to ``ls``) to the rim
        goes onto it; farther is an error.
    end_wall_factor : float, default: 1e-9
        An open curve's first and last points this close to a wall go onto it
        (boundary crossings are computed to a tolerance).

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> insert_curve_points(m, [[0.2, 0.5], [0.5, 0.5], [0.5, 0.5], [0.999, 0.5]], 0.1)
    [4, 5, 6]
    >>> m.check_invariants()
    """
    xs, ys = _xy_columns(xy)
    try:
        if isinstance(ls, np.ndarray) and ls.ndim == 1:
            scales = ls.astype(np.float64).tolist()  # one call, not one per point
        else:
            scales = [float(s) for s in ls]  # type: ignore[union-attr]
    except TypeError:  # a scalar (Python or numpy, 0-d arrays included)
        scales = [float(ls)] * len(xs)  # type: ignore[arg-type]
    else:
        if len(scales) != len(xs):
            msg = f"{len(xs)} curve points but {len(scales)} length scales"
            raise CurveInsertError(msg)
    chain: list[int] = []
    hint = last = -1
    vtri, locate, add_point, split = mesh.vtri, mesh.locate, mesh.add_point, mesh.split_triangle
    last_k = len(xs) - 1
    for k, (x, y, h) in enumerate(zip(xs, ys, scales, strict=True)):
        # A vertex or an edge within rounding of the point is on the curve to
        # the checker's rule: reuse or split it.  Anything farther is not, and
        # the point goes in as its own vertex (the curve is never moved).
        r = _ON_ULPS * _EPS * max(abs(x), abs(y), h)
        vertex_tol = max(vertex_factor * h, r)
        edge_tol = max(edge_factor * h, r)
        wall_tol = max(wall_factor * h, r)
        if not closed and (k == 0 or k == last_k):
            # An open curve's end may be a boundary crossing computed to a
            # tolerance (clip), a hair inside the wall: it goes onto the wall.
            wall_tol = max(wall_tol, end_wall_factor * h)
        t, kind, i = locate(x, y, hint)
        if t < 0:  # rounding put a point computed on the boundary just outside it
            out_tol = max(outside_factor * h, r)
            v, _ = _snap_from_outside(mesh, x, y, out_tol, out_tol, r)
        elif kind == 0 and _clear_inside(mesh, t, x, y, vertex_tol, edge_tol, wall_tol):
            v = add_point(x, y, _NEW_INSIDE)  # _split_triangle: what _insert_located would do
            split(t, v)
        else:
            v, _ = _insert_located(mesh, t, kind, i, x, y, vertex_tol, edge_tol, wall_tol)
        hint = vtri[v]
        if v != last:
            chain.append(v)
            last = v
    if closed and chain and chain[-1] != chain[0]:
        chain.append(chain[0])
    return chain


def check_chain(
    chain: Sequence[int],
    xy: Sequence[Sequence[float]],
    ls: Sequence[float],
    *,
    closed: bool = False,
    curve: int = 0,
    vertex_factor: float = 0.0,
) -> None:
    """Refuse a curve whose points fell on too few vertices to make an edge.

    Points within rounding (or ``vertex_factor * LS``) of a vertex are put on
    it, so the points of a degenerate curve can all land on one vertex (on
    two, for a closed curve): nothing would be inserted.

    Raises
    ------
    InvalidCurveError
        Saying how small the curve is against the tolerance.

    Examples
    --------
    >>> check_chain([4, 5], [[0.2, 0.5], [0.8, 0.5]], [0.1, 0.1])
    >>> check_chain([4], [[0.5, 0.5], [0.501, 0.5]], [0.1, 0.1])
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidCurveError: curve 0 is too small for this mesh: ...
    """
    distinct = len(set(chain))
    if distinct >= (3 if closed else 2):
        return  # enough whatever the points (the test below takes a min with this)
    pts = _xy_pairs(xy)
    if distinct >= min(len(set(pts)), 3 if closed else 2):
        return
    span = max(math.dist(p, q) for p in pts for q in pts)
    msg = (
        f"curve {curve} is too small for this mesh: its {len(pts)} points, {span:.3g} apart at "
        f"most, fall on {distinct} vertex(es) (a point within rounding or {vertex_factor:g} "
        f"length scale, {vertex_factor * float(min(ls)):.3g} here, of a vertex is put on it)"
    )
    raise InvalidCurveError(msg)


def _xy_columns(xy) -> tuple[list[float], list[float]]:
    """The x and the y of the points as float lists; a numpy array converts in two calls."""
    if isinstance(xy, np.ndarray) and xy.ndim == 2 and xy.shape[1] >= 2:
        xy = xy[:, :2].astype(np.float64)
        return xy[:, 0].tolist(), xy[:, 1].tolist()
    pts = _xy_pairs(xy)
    return [p[0] for p in pts], [p[1] for p in pts]


def _xy_pairs(xy) -> list[tuple[float, float]]:
    """The points as (x, y) float tuples; a numpy array converts in one call."""
    if isinstance(xy, np.ndarray) and xy.ndim == 2 and xy.shape[1] >= 2:
        return [(x, y) for x, y in xy[:, :2].astype(np.float64).tolist()]
    return [(float(p[0]), float(p[1])) for p in xy]
