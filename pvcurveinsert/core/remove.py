"""Removal of mesh vertices near the curve (paper §3.3, first step).

Vertices closer to the curve than a fraction of the local length scale would
leave slivers once the curve points go in, so they are removed first.  Each
removal retriangulates the star polygon of the vertex at once, so the mesh is
valid after every step.

The star polygon is triangulated by ear clipping.  Validity is exact (an ear
is strictly counter-clockwise and no other polygon vertex lies inside or on
it); among the valid ears the one cut first is the one whose circumcircle has
the largest power with respect to the removed point (Devillers, "On deletion
in Delaunay triangulations", 2002).  On a Delaunay star this rebuilds the
Delaunay triangulation of the hole; on any other star it is a good heuristic,
and it is always valid.

Removal is a hot loop of the band work, so it is written for speed without
changing a single bit of the result: the star of an interior vertex is
walked once by half-edges, collecting the cavity rim on the way; each
polygon vertex's coordinates relative to the removed point are computed once
for the ears it is in, and a cut rescores only the two ears it changes; and
a polygon certified strictly convex (every ear valid) is wired into the mesh
while its ears are cut, with the bookkeeping fill_cavity would do, instead of
being looked up edge by edge afterwards.  ``tests/test_remove.py`` compares
each shortcut with the plain computation.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .band import points_near
from .errors import CurveInsertError, InvalidOptionError
from .predicates import CCW_BOUND, orient2d
from .trimesh import (
    BOUNDARY,
    NEXT,
    PREV,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    V_REMOVED,
    TriMesh,
)

_KEEP = V_FROZEN | V_CORNER | V_CURVE | V_REMOVED
_NEG_INF = float("-inf")
# Walking round v by half-edges: with v at local index j of a triangle, its
# edge v -> p is at local index _OUT[j]; from the edge v -> p, at local index
# k, the edge p -> q opposite v is _FAR[k] further on and the edge q -> v
# _IN[k] further on.
_OUT = PREV
_FAR = tuple(NEXT[k] - k for k in range(3))
_IN = tuple(PREV[k] - k for k in range(3))


def can_remove(mesh: TriMesh, v: int) -> bool:
    """True when vertex ``v`` may be removed without changing the domain.

    Frozen (band rim), corner, curve and already removed vertices stay, and so
    does any vertex with an incident curve or rim edge.  A vertex on the domain
    boundary may go only when its two boundary neighbours are exactly collinear
    with it (a straight run), so the domain does not change.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]],
    ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> can_remove(m, 4), can_remove(m, 0)
    (True, False)
    """
    return _removable_polygon(mesh, v) is not None


def _removable_polygon(mesh: TriMesh, v: int) -> tuple | None:
    """The :func:`_star_walk` of v if :func:`can_remove` allows it, else None."""
    if mesh.vflag[v] & _KEEP:
        return None
    t = mesh.vtri[v]
    if t < 0 or not mesh.alive[t]:
        return None
    return _star_walk(mesh, v)


def _star_polygon(mesh: TriMesh, v: int) -> tuple[list[int], list[int], tuple, dict] | None:
    """(star, polygon, chord marks, link) of a removable vertex, else None.

    The polygon lists the neighbours of ``v`` counter-clockwise.  For a vertex
    on a straight boundary run it is open at ``v``: its closing edge (last,
    first) is the chord through ``v``, which takes the marks of the two
    boundary edges it replaces; chord marks are None for an interior vertex.
    The link maps each polygon edge (the edge opposite v in a star triangle)
    to its (twin, cons, ecurve): the cavity rim of
    :meth:`~.trimesh.TriMesh.fill_cavity`.
    """
    found = _star_walk(mesh, v)
    if found is None:
        return None
    star, ring, outer, chord = found
    n = len(ring)
    link = {(ring[k], ring[(k + 1) % n]): outer[k] for k in range(len(star))}
    return star, ring, chord, link


def _star_walk(mesh: TriMesh, v: int) -> tuple[list[int], list[int], list, tuple | None] | None:
    """(star, polygon, outer, chord marks) of a removable vertex, else None.

    As :func:`_star_polygon`, with the cavity rim as a list: ``outer[k]`` is
    the (twin, cons, ecurve) of polygon edge k (from polygon vertex k to the
    next); for an open polygon the last entry is the chord's (-1, cons,
    ecurve).

    The closed star of an interior vertex -- nearly every call -- is walked
    here by half-edges: in each triangle the edge v -> p is e, the edge q -> v
    is in the same triangle, its twin is the next triangle's edge v -> q, and
    the walk is back when that is the first e.  Twins carry the same marks,
    so checking each edge q -> v for a mark checks every edge at v.  A walk
    that reaches the rim of the mesh hands over to :func:`_open_star_walk`.
    """
    tv, twin, cons, ecurve = mesh.tv, mesh.twin, mesh.cons, mesh.ecurve
    b = 3 * mesh.vtri[v]
    j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
    e = e0 = b + _OUT[j]  # v -> p_0
    ring = [tv[b + NEXT[j]]]
    star = []
    outer = []
    for _ in range(len(tv)):
        k = e % 3
        star.append(e // 3)
        o = e + _FAR[k]  # p -> q, opposite v
        outer.append((twin[o], cons[o], ecurve[o]))
        e_in = e + _IN[k]  # q -> v
        f = twin[e_in]
        if f < 0:
            return _open_star_walk(mesh, v)
        if cons[e_in]:
            return None  # a constrained edge inside the mesh
        if f == e0:
            return star, ring, outer, None
        ring.append(tv[e])  # q, the p of the next triangle
        e = f
    msg = f"corrupt star around vertex {v}"  # pragma: no cover
    raise CurveInsertError(msg)  # pragma: no cover


def _open_star_walk(mesh: TriMesh, v: int):
    """:func:`_star_walk` of a vertex on the rim of the mesh: removable only on
    a straight boundary run whose two edges carry nothing but BOUNDARY."""
    tv, twin, cons, ecurve = mesh.tv, mesh.twin, mesh.cons, mesh.ecurve
    star = mesh.star(v)
    ring = []
    outer = []
    walls = 0
    for t in star:
        b = 3 * t
        j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
        ring.append(tv[b + NEXT[j]])
        e = b + j
        outer.append((twin[e], cons[e], ecurve[e]))
        for e in (b + PREV[j], b + NEXT[j]):
            c = cons[e]
            if c == 0:
                continue
            # Only the two rim edges of a boundary vertex may carry a mark,
            # and only the plain boundary mark.
            if twin[e] >= 0 or c != BOUNDARY:
                return None
            walls += 1
    if walls == 0:  # pragma: no cover - an unmarked rim edge breaks the invariants
        return star, ring, outer, None
    last = star[-1]
    j = mesh.local_index(last, v)
    nk = tv[3 * last + PREV[j]]
    n0 = ring[0]
    if walls != 2 or len(star) < 2 or mesh.orient(nk, v, n0) != 0:
        return None
    px, py = mesh.px, mesh.py
    # Collinear and on opposite sides of v: a straight run, not a slit.
    if (px[n0] - px[v]) * (px[nk] - px[v]) + (py[n0] - py[v]) * (py[nk] - py[v]) >= 0:
        return None
    e0 = 3 * star[0] + PREV[mesh.local_index(star[0], v)]  # v -> n0
    ring.append(nk)
    chord = (cons[e0], ecurve[e0])
    outer.append((-1, *chord))
    return star, ring, outer, chord


def remove_vertex(mesh: TriMesh, v: int) -> list[int]:
    """Remove ``v`` and retriangulate its star polygon; return the new triangles.

    The flag policy of :func:`can_remove` (frozen, corner, curve vertices) is
    the caller's business; this function only refuses vertices whose removal
    would change the domain or destroy a constrained edge.

    Raises
    ------
    CurveInsertError
        If the vertex is not removable or the polygon cannot be triangulated.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]],
    ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> len(remove_vertex(m, 4)), m.n_alive
    (2, 2)
    >>> m.check_invariants()
    """
    if mesh.vflag[v] & V_REMOVED:
        msg = f"vertex {v} is already removed"
        raise CurveInsertError(msg)
    t = mesh.vtri[v]
    found = _star_walk(mesh, v) if t >= 0 and mesh.alive[t] else None
    if found is None:
        x, y = mesh.point(v)
        msg = (
            f"vertex {v} at ({x:.6g}, {y:.6g}) cannot be removed: it has an incident "
            "constrained edge or lies on a boundary that is not straight there"
        )
        raise CurveInsertError(msg)
    return _remove_star(mesh, v, found)


def _remove_star(mesh: TriMesh, v: int, found: tuple) -> list[int]:
    """Retriangulate the star polygon ``found`` (from :func:`_star_walk`) of v."""
    star, ring, outer, _ = found
    corner, power, convex = _ears(mesh, ring, v)
    if convex:
        created = _cut_convex(mesh, star, list(ring), list(outer), corner, power)
    else:
        tris, sides = _cut(mesh, list(ring), v, corner, power, convex)
        created = _fill_star(mesh, star, outer, tris, sides)
    mesh.vflag[v] |= V_REMOVED
    mesh.vtri[v] = -1
    return created


def ear_clip(mesh: TriMesh, polygon: list[int], v: int = -1) -> list[tuple[int, int, int]]:
    """Triangulate the simple CCW ``polygon`` (vertex ids) by ear clipping.

    Valid ears are chosen by the largest power of their circumcircle with
    respect to point ``v`` (the removed vertex); with ``v = -1`` the first
    valid ear is cut.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> ear_clip(m, [0, 1, 2, 3])
    [(3, 0, 1), (1, 2, 3)]
    """
    return _cut(mesh, list(polygon), v, *_ears(mesh, polygon, v))[0]


def _ears(mesh: TriMesh, polygon: list[int], v: int) -> tuple[list, list[float], bool]:
    """(corners, powers, convex) of the ears of ``polygon`` for ear clipping.

    Each polygon vertex gets a corner (x, y, dx, dy, dx^2 + dy^2), its
    coordinates and those relative to v, computed once for all the ears it
    is in; the power of ear i (:func:`_power`) depends only on corners i-1,
    i and i+1.  ``convex`` is True when every ear is certainly strictly
    counter-clockwise (the orient2d filter on the orientation determinant):
    the (simple) polygon is then strictly convex, so every ear is valid, now
    and after every cut.  With ``v = -1`` every power is 0.0 and ``convex``
    False.
    """
    n = len(polygon)
    if v < 0:
        return [None] * n, [0.0] * n, False
    px, py = mesh.px, mesh.py
    vx, vy = px[v], py[v]
    corner = []
    for w in polygon:
        x, y = px[w], py[w]
        dx, dy = x - vx, y - vy
        corner.append((x, y, dx, dy, dx * dx + dy * dy))
    power = []
    sure = True
    a, b = corner[-2], corner[-1]
    for c in corner:  # the ear at b, starting with the one at the last vertex
        ax, ay, adx, ady, an = a
        bx, by, bdx, bdy, bn = b
        cx, cy, cdx, cdy, cn = c
        left = (bx - ax) * (cy - ay)
        right = (by - ay) * (cx - ax)
        det = left - right
        if det <= 0.0:
            power.append(_NEG_INF)
            sure = False
        else:
            if sure and det <= CCW_BOUND * (abs(left) + abs(right)):
                sure = False
            inc = an * (bdx * cdy - cdx * bdy) + bn * (cdx * ady - adx * cdy)
            inc += cn * (adx * bdy - bdx * ady)
            p = -inc / det
            power.append(p if p == p else _NEG_INF)
        a, b = b, c
    power.append(power.pop(0))
    return corner, power, sure


def _rescore(corner: list, power: list[float], i: int) -> None:
    """After a cut at position i: the powers of the two ears it changed,
    i - 1 and i (:func:`_power`'s arithmetic, from the corners)."""
    ax, ay, adx, ady, an = corner[i - 2]
    bx, by, bdx, bdy, bn = corner[i - 1]
    cx, cy, cdx, cdy, cn = corner[i]
    qx, qy, qdx, qdy, qn = corner[(i + 1) % len(corner)]
    bc = bdx * cdy - cdx * bdy
    det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if det <= 0.0:
        power[i - 1] = _NEG_INF
    else:
        p = -(an * bc + bn * (cdx * ady - adx * cdy) + cn * (adx * bdy - bdx * ady)) / det
        power[i - 1] = p if p == p else _NEG_INF
    det = (cx - bx) * (qy - by) - (cy - by) * (qx - bx)
    if det <= 0.0:
        power[i] = _NEG_INF
    else:
        p = -(bn * (cdx * qdy - qdx * cdy) + cn * (qdx * bdy - bdx * qdy) + qn * bc) / det
        power[i] = p if p == p else _NEG_INF


def _cut(mesh: TriMesh, poly: list[int], v: int, corner: list, power: list, convex: bool):
    """Ear clipping of ``poly`` from its :func:`_ears`: (triangles, sides).

    ``sides`` holds, per triangle (a, b, c), what lies across its edges
    b -> c, c -> a and a -> b, for :func:`_fill_star`: polygon edge k
    (0 <= k < n, the edge from polygon vertex k to the next), the diagonal
    cut off with triangle s (n + s), or -1 for the triangle's own new
    diagonal.  The lists passed in are used up.
    """
    n0 = len(poly)
    edge = list(range(n0))  # what lies across the edge from poly[i] to poly[i + 1]
    out: list[tuple[int, int, int]] = []
    sides: list[tuple[int, int, int]] = []
    while len(poly) > 3:
        n = len(poly)
        # Usually the best ear is valid: find it without sorting (index gives
        # the first of equal powers, as the sort by (-power, index) does; the
        # powers have no NaN, so max is well defined).
        best = power.index(max(power))
        if convex or _is_ear(mesh, poly, best):
            i = best
        else:
            ranked = sorted([(-p, i) for i, p in enumerate(power)])
            i = next((i for _, i in ranked[1:] if _is_ear(mesh, poly, i)), -1)
            if i < 0:
                msg = f"no valid ear in the star polygon {poly} of vertex {v}"
                raise CurveInsertError(msg)
        out.append((poly[i - 1], poly[i], poly[(i + 1) % n]))
        sides.append((edge[i], -1, edge[i - 1]))
        edge[i - 1] = n0 + len(sides) - 1  # the new diagonal poly[i-1] -> poly[i+1]
        del poly[i], power[i], edge[i], corner[i]
        if n > 4 and v >= 0:
            _rescore(corner, power, i % (n - 1))
    a, b, c = poly
    if not convex and mesh.orient(a, b, c) <= 0:
        msg = f"last triangle {(a, b, c)} of the star polygon of vertex {v} is degenerate"
        raise CurveInsertError(msg)
    out.append((a, b, c))
    sides.append((edge[1], edge[2], edge[0]))
    return out, sides


def _cut_convex(mesh: TriMesh, star: list[int], poly: list[int], edge: list, corner, power):
    """:func:`_cut` and :func:`_fill_star` in one pass, for a strictly convex
    polygon (no cut can fail, so the mesh may change as the ears are cut).

    ``edge[i]`` is the (twin, cons, ecurve) across the polygon edge from
    poly[i] to the next: the star's ``outer`` at first, then (c -> a, 0, -1)
    for each diagonal a -> c, from the triangle (a, b, c) cut off with it.
    The new triangles take the slots fill_cavity would give them, the
    star's from its end, and the rest of the star goes to the free list;
    only the end state of the mesh is fill_cavity's (a slot that is reused
    is never marked dead, a vertex gets its hint from its last triangle).
    """
    tv, twin, cons, ecurve = mesh.tv, mesh.twin, mesh.cons, mesh.ecurve
    alive, vtri, tsrc = mesh.alive, mesh.vtri, mesh.tsrc
    n = len(poly)
    spare = len(star) - (n - 2)
    slots = star[spare:]
    for t in star[:spare]:
        alive[t] = False
    mesh.free += star[:spare]
    created: list[int] = []
    while True:
        if n > 3:
            i = power.index(max(power))  # (as in _cut)
            j = i - 1
            a, b, c = poly[j], poly[i], poly[(i + 1) % n]
        else:
            i, j = 1, 0
            a, b, c = poly
        t = slots.pop()
        base = 3 * t
        tv[base] = a
        tv[base + 1] = b
        tv[base + 2] = c
        tsrc[t] = -1
        created.append(t)
        f, cons[base], ecurve[base] = edge[i]  # b -> c
        twin[base] = f
        if f >= 0:
            twin[f] = base
        f, cons[base + 2], ecurve[base + 2] = edge[j]  # a -> b
        twin[base + 2] = f
        if f >= 0:
            twin[f] = base + 2
        if n == 3:  # the last triangle: c -> a is a polygon edge too
            f, cons[base + 1], ecurve[base + 1] = edge[2]
            twin[base + 1] = f
            if f >= 0:
                twin[f] = base + 1
            vtri[a] = vtri[b] = vtri[c] = t
            return created
        twin[base + 1] = -1  # the new diagonal c -> a: its partner comes later
        cons[base + 1] = 0
        ecurve[base + 1] = -1
        vtri[b] = t  # b's last triangle: it leaves the polygon
        edge[j] = (base + 1, 0, -1)
        del poly[i], power[i], edge[i], corner[i]
        n -= 1
        if n > 3:
            _rescore(corner, power, i % n)


def _fill_star(mesh: TriMesh, star: list[int], outer: list, tris: list, sides: list) -> list[int]:
    """:meth:`~.trimesh.TriMesh.fill_cavity` for a star cut by :func:`_cut`.

    The same bookkeeping (slots, twins, marks, vertex hints, free list, in
    the same order), but every edge of a new triangle is known by position
    instead of being looked up by its end points: ``sides`` names, for each
    of its half-edges, polygon edge k < n (its rim entry ``outer[k]``), the
    diagonal cut off with triangle k - n (that triangle's half-edge
    c -> a), or -1 for the triangle's own new diagonal.
    """
    tv, twin, cons, ecurve = mesh.tv, mesh.twin, mesh.cons, mesh.ecurve
    alive, free, vtri, tsrc = mesh.alive, mesh.free, mesh.vtri, mesh.tsrc
    for t in star:
        alive[t] = False
        free.append(t)
    n = len(outer)
    created: list[int] = []
    for (a, b, c), ids in zip(tris, sides):  # noqa: B905 - equal lengths
        t = free.pop() if free else mesh._new_slot()
        base = 3 * t
        tv[base] = a
        tv[base + 1] = b
        tv[base + 2] = c
        alive[t] = True
        tsrc[t] = -1
        created.append(t)
        e = base
        for k in ids:
            if k < 0:  # the new diagonal c -> a: its partner comes later
                twin[e] = -1
                cons[e] = 0
                ecurve[e] = -1
            elif k < n:
                f, cons[e], ecurve[e] = outer[k]
                twin[e] = f
                if f >= 0:
                    twin[f] = e
            else:
                g = 3 * created[k - n] + 1
                twin[e] = g
                twin[g] = e
                cons[e] = cons[g]
                ecurve[e] = ecurve[g]
            e += 1
        vtri[a] = vtri[b] = vtri[c] = t
    return created


def _power(mesh: TriMesh, poly: list[int], i: int, v: int) -> float:
    """Power of point v w.r.t. the circumcircle of ear i of ``poly``.

    power = |v - centre|^2 - r^2 = -incircle_det / orient_det (floating point;
    ranking only).  Ears that look flat or reflex in floating point rank last,
    and so does an ear whose power overflows to NaN, so that the ranking is a
    total order; the exact test decides validity.  0.0 for ``v = -1``.  The
    plain computation, which :func:`_ears` and :func:`_rescore` do from
    cached corners.
    """
    if v < 0:
        return 0.0
    px, py = mesh.px, mesh.py
    vx, vy = px[v], py[v]
    n = len(poly)
    a, b, c = poly[i - 1], poly[i], poly[(i + 1) % n]
    ax, ay, bx, by, cx, cy = px[a], py[a], px[b], py[b], px[c], py[c]
    det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if det <= 0.0:
        return _NEG_INF
    adx, ady, bdx, bdy, cdx, cdy = ax - vx, ay - vy, bx - vx, by - vy, cx - vx, cy - vy
    inc = (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
    power = -inc / det
    return power if power == power else _NEG_INF


def _is_ear(mesh: TriMesh, poly: list[int], i: int) -> bool:
    """Exact: ear i is strictly CCW and no other polygon vertex is inside or on it."""
    n = len(poly)
    a, b, c = poly[i - 1], poly[i], poly[(i + 1) % n]
    px, py = mesh.px, mesh.py
    ax, ay, bx, by, cx, cy = px[a], py[a], px[b], py[b], px[c], py[c]
    if orient2d(ax, ay, bx, by, cx, cy) <= 0:
        return False
    xlo, xhi = min(ax, bx, cx), max(ax, bx, cx)
    ylo, yhi = min(ay, by, cy), max(ay, by, cy)
    for w in poly:
        if w == a or w == b or w == c:
            continue
        x, y = px[w], py[w]
        if x < xlo or x > xhi or y < ylo or y > yhi:
            continue
        if (
            orient2d(ax, ay, bx, by, x, y) >= 0
            and orient2d(bx, by, cx, cy, x, y) >= 0
            and orient2d(cx, cy, ax, ay, x, y) >= 0
        ):
            return False
    return True


def remove_near_curve(
    mesh: TriMesh,
    candidates: Iterable[int],
    distance: Iterable[float],
    limit: Iterable[float],
) -> list[int]:
    """Remove candidates closer to the curve than their limit, closest first.

    Parameters
    ----------
    mesh : TriMesh
        The band mesh, changed in place.
    candidates : iterable of int
        Vertex ids to consider.
    distance : iterable of float
        Distance of each candidate to the curve.
    limit : iterable of float
        ``removal_factor * LS`` at the closest curve point of each candidate.

    Returns
    -------
    list of int
        The removed vertex ids, in removal order.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]],
    ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> remove_near_curve(m, [4, 0], [0.1, 0.0], [0.5, 0.5])
    [4]
    """
    removed = []
    for _, v in _closest_first(candidates, distance, limit):
        found = _removable_polygon(mesh, v)
        if found is not None:
            _remove_star(mesh, v, found)
            removed.append(v)
    return removed


def _closest_first(candidates: Iterable[int], distance, limit) -> list[tuple[float, int]]:
    """Sorted (distance, id) of the candidates closer than their limit.

    The pipeline passes every band vertex and few are close: they are picked
    with numpy before anything is done per candidate.
    """
    ids = candidates if isinstance(candidates, list | tuple | np.ndarray) else list(candidates)
    d = np.asarray(distance, dtype=np.float64).reshape(-1)
    lim = np.asarray(limit, dtype=np.float64).reshape(-1)
    if not len(ids) == len(d) == len(lim):
        msg = f"remove_near_curve: {len(ids)} candidates, {len(d)} distances and {len(lim)} limits"
        raise InvalidOptionError(msg)
    keep = np.flatnonzero(d < lim)
    return sorted(zip(d[keep].tolist(), [int(ids[k]) for k in keep.tolist()], strict=True))


# ------------------------------------------------ the removal stage: which vertices, how near
def removal_limits(
    mesh: TriMesh, n_input: int, curves: list, field, removal_factor: float, reach: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The candidates of the removal stage, their distance to the curves and their limits.

    The candidates are the band's input vertices (the first ``n_input``) that
    are not frozen.  A candidate's distance is to the nearest of ``curves``,
    and its limit ``removal_factor * field(a')`` at its closest curve point
    ``a'`` -- computed only where the distance is below ``reach``, an upper
    bound of every limit (elsewhere the limit is 0: the vertex stays).

    Returns ``(candidates, distance, limit)``, three (k,) arrays.

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> m = TriMesh([[0, 0], [1, 0], [0.5, 0.05], [0.5, 1]], [[0, 1, 2], [2, 1, 3], [0, 2, 3]])
    >>> line = Curve([[0, 0.1], [1, 0.1]], kind="polyline")
    >>> cand, dist, limit = removal_limits(m, 4, [line], lambda p: np.ones(len(p)), 0.5, 1.0)
    >>> cand.tolist(), dist.round(6).tolist()[2], limit.tolist()[2]
    ([0, 1, 2, 3], 0.05, 0.5)
    """
    cand = np.flatnonzero((np.asarray(mesh.vflag[:n_input]) & V_FROZEN) == 0)
    pts = np.column_stack(
        [np.asarray(mesh.px[:n_input])[cand], np.asarray(mesh.py[:n_input])[cand]]
    )
    dist = np.full(len(cand), np.inf)
    limit = np.zeros(len(cand))
    for curve in curves:
        # Samples h apart along the curve are within h / 2 of each of its
        # points: a candidate within reach of the curve is within reach + h / 2
        # of a sample, and only those need their exact distance (the others
        # stay farther than any limit, with or without it).
        h = max(reach, curve.length / 65536.0)
        _, samples = curve.polyline(h)
        maybe = np.flatnonzero(points_near(pts, samples, 1.01 * (reach + 0.5 * h)))
        s, d = curve.closest(pts[maybe])
        closer = d < dist[maybe]
        dist[maybe[closer]] = d[closer]
        limit[maybe[closer]] = 0.0
        near = closer & (d < reach)
        limit[maybe[near]] = removal_factor * field(curve.xy(s[near]))
    return cand, dist, limit


def remove_near_curves(
    mesh: TriMesh,
    n_input: int,
    curves: list,
    field,
    removal_factor: float,
    length_scale_factor: float = 1.0,
) -> list[int]:
    """The removal stage: remove the band's vertices nearer to a curve than their limit.

    ``field`` is the frozen length-scale field of the band (a
    :class:`~.lengthscale.LengthScaleField` on its ``n_input`` input
    vertices).  No limit exceeds ``removal_factor`` times the band's largest
    length scale (the field interpolates its vertex values), so the field is
    evaluated only for the candidates within that reach (see
    :func:`removal_limits`).  Returns the removed vertices in removal order.

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> from pvcurveinsert.core.lengthscale import LengthScaleField
    >>> xy = [[0, 0], [1, 0], [0.5, 0.05], [0.5, 1]]
    >>> tris = [[0, 1, 2], [2, 1, 3], [0, 2, 3]]
    >>> m = TriMesh(xy, tris)
    >>> fld = LengthScaleField(xy, tris, [1.0, 1.0, 1.0, 1.0])
    >>> line = Curve([[0, 0.1], [1, 0.1]], kind="polyline")
    >>> remove_near_curves(m, 4, [line], fld, 0.5)
    [2]
    """
    if removal_factor == 0 or not np.any((np.asarray(mesh.vflag[:n_input]) & V_FROZEN) == 0):
        return []
    reach = removal_factor * length_scale_factor
    reach *= float(np.nanmax(field.vertex_ls[:n_input])) * (1.0 + 1e-9)
    cand, dist, limit = removal_limits(mesh, n_input, curves, field, removal_factor, reach)
    return list(remove_near_curve(mesh, cand.tolist(), dist, limit))
