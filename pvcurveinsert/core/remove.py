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

The mesh itself is changed by the kernel
(:meth:`~.trimesh.TriMesh.remove_vertex`), which walks the star, refuses a
vertex on a constrained edge, and writes the triangles this module chooses.
Removal is a hot loop of the band work, so it is written for speed without
changing a single bit of the result: each polygon vertex's coordinates
relative to the removed point are computed once for the ears it is in, a cut
rescores only the two ears it changes, and a polygon certified strictly
convex (every ear valid) skips the exact ear tests; the triangles are handed
to the kernel with what lies across each of their edges, so it needs no
lookup.  ``tests/test_remove.py`` compares each shortcut with the plain
computation.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .band import points_near
from .errors import CurveInsertError, InvalidOptionError
from .predicates import orient2d
from .trimesh import V_BOUNDARY, V_CORNER, V_FROZEN, V_KEPT, V_REMOVED, TriMesh

# The kernel keeps frozen, curve and removed vertices; this stage also
# leaves corners (which the kernel would refuse by their geometry anyway).
_KEEP = V_KEPT | V_CORNER
_NEG_INF = float("-inf")
# A boundary vertex near a curve is removed only this many times its removal
# limit from a curve end (see _keep_boundary_beside).
_END_REACH = 2.0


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
    return not mesh.vflag[v] & _KEEP and mesh.can_remove(v)


def _star_polygon(mesh: TriMesh, v: int) -> tuple[list[int], list[int], tuple, dict] | None:
    """(star, polygon, chord marks, link) of a vertex the kernel may remove, else None.

    As :meth:`~.trimesh.TriMesh.removal_star`, with the cavity rim as a map:
    the link maps each polygon edge (the edge opposite v in a star triangle)
    to its (twin, cons, ecurve), the rim of
    :meth:`~.trimesh.TriMesh.fill_cavity`.
    """
    found = mesh.removal_star(v)
    if found is None:
        return None
    star, ring, outer, chord = found
    n = len(ring)
    link = {(ring[k], ring[(k + 1) % n]): outer[k] for k in range(len(star))}
    return star, ring, chord, link


def remove_vertex(mesh: TriMesh, v: int) -> list[int]:
    """Remove ``v`` and retriangulate its star polygon; return the new triangles.

    The kernel refuses vertices whose removal would change the domain or
    destroy a constrained edge, and frozen or curve vertices; the corner
    policy of :func:`can_remove` is the caller's business.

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
    if not mesh.can_remove(v):
        x, y = mesh.point(v)
        msg = (
            f"vertex {v} at ({x:.6g}, {y:.6g}) cannot be removed: it has an incident "
            "constrained edge or lies on a boundary that is not straight there"
        )
        raise CurveInsertError(msg)
    return mesh.remove_vertex(v, _triangulate)


def _triangulate(mesh: TriMesh, ring: list[int], v: int):
    """(triangles, sides) of the star polygon ``ring`` of v, for the kernel's
    :meth:`~.trimesh.TriMesh.remove_vertex`: ear clipping (:func:`_cut`)."""
    corner, power, convex = _ears(mesh, ring, v)
    return _cut(mesh, list(ring), v, corner, power, convex)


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
    i and i+1.  ``convex`` is True when every ear is strictly
    counter-clockwise (exactly, and in the floating-point determinant the
    power divides by): the (simple) polygon is then strictly convex, so every
    ear is valid, now and after every cut.  With ``v = -1`` every power is 0.0 and ``convex``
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
            if sure and orient2d(ax, ay, bx, by, cx, cy) <= 0:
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
    b -> c, c -> a and a -> b, as the kernel's cavity writer reads it
    (:meth:`~.trimesh.TriMesh._write_cavity`): polygon edge k (0 <= k < n,
    the edge from polygon vertex k to the next), the diagonal c -> a cut off
    with triangle s (-2 - (3 s + 1)), or -1 for the triangle's own new
    diagonal.  The lists passed in are used up.
    """
    edge = list(range(len(poly)))  # what lies across the edge from poly[i] to poly[i + 1]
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
        edge[i - 1] = -3 * len(sides)  # the new diagonal poly[i-1] -> poly[i+1]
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
    vflag, remove = mesh.vflag, mesh.remove_vertex
    for _, v in _closest_first(candidates, distance, limit):
        if not vflag[v] & _KEEP and remove(v, _triangulate, strict=False) is not None:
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
    mesh: TriMesh,
    n_input: int,
    curves: list,
    field,
    removal_factor: float,
    reach: float,
    caps: list | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The candidates of the removal stage, their distance to the curves and their limits.

    The candidates are the band's input vertices (the first ``n_input``) that
    are not frozen.  A candidate's distance is to the nearest of ``curves``,
    and its limit ``removal_factor * field(a')`` at its closest curve point
    ``a'`` -- computed only where the distance is below ``reach``, an upper
    bound of every limit (elsewhere the limit is 0: the vertex stays).
    ``caps``: per curve, None or a function of the arc length capping the
    spacing where parts of the curves come close (:mod:`.closeapproach`);
    the limit there is ``removal_factor * min(field(a'), cap(s'))``.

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
    for k, curve in enumerate(curves):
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
        h = field(curve.xy(s[near]))
        cap = caps[k] if caps is not None else None
        if cap is not None:  # where parts come close: the spacing there, not LS
            h = np.minimum(h, cap(s[near]))
        limit[maybe[near]] = removal_factor * h
    _keep_boundary_beside(mesh, cand, pts, limit, curves)
    return cand, dist, limit


def _keep_boundary_beside(mesh: TriMesh, cand, pts, limit, curves) -> None:
    """Zero the limit of boundary candidates the curves pass beside without meeting the boundary.

    Removal exists so a curve reaching the boundary does not leave slivers
    at its crossing; a curve running along the boundary (closer than the
    removal distance, issue 17) would instead lose every boundary vertex of
    the run, leaving one long boundary edge under a fan of needles that no
    refinement resolves.  There the boundary vertices stay: a boundary
    vertex is removed only within ``_END_REACH`` times its limit of an end of
    a curve (a clipped piece's ends are its boundary crossings; the factor
    keeps the vertices beside a crossing at 30 degrees or more removable).
    """
    bnd = np.flatnonzero((np.asarray(mesh.vflag)[cand] & V_BOUNDARY) != 0)
    bnd = bnd[limit[bnd] > 0.0]
    if not len(bnd):
        return
    ends = [c.xy(np.array([0.0, c.length])) for c in curves if not c.closed]
    if not ends:
        limit[bnd] = 0.0
        return
    e = np.concatenate(ends)
    d = np.sqrt(np.min(np.sum((pts[bnd, None, :] - e[None, :, :]) ** 2, axis=2), axis=1))
    limit[bnd[~(d < _END_REACH * limit[bnd])]] = 0.0


def remove_near_curves(
    mesh: TriMesh,
    n_input: int,
    curves: list,
    field,
    removal_factor: float,
    length_scale_factor: float = 1.0,
    caps: list | None = None,
) -> list[int]:
    """The removal stage: remove the band's vertices nearer to a curve than their limit.

    ``field`` is the frozen length-scale field of the band (a
    :class:`~.lengthscale.LengthScaleField` on its ``n_input`` input
    vertices).  No limit exceeds ``removal_factor`` times the band's largest
    length scale (the field interpolates its vertex values), so the field is
    evaluated only for the candidates within that reach (see
    :func:`removal_limits`, which also explains ``caps``).  Returns the
    removed vertices in removal order.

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
    cand, dist, limit = removal_limits(mesh, n_input, curves, field, removal_factor, reach, caps)
    return list(remove_near_curve(mesh, cand.tolist(), dist, limit))
