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
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .errors import CurveInsertError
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
    """The :func:`_star_polygon` of v if :func:`can_remove` allows it, else None."""
    if mesh.vflag[v] & _KEEP:
        return None
    t = mesh.vtri[v]
    if t < 0 or not mesh.alive[t]:
        return None
    return _star_polygon(mesh, v)


def _star_polygon(mesh: TriMesh, v: int) -> tuple[list[int], list[int], tuple, dict] | None:
    """(star, polygon, chord marks, link) of a removable vertex, else None.

    The polygon lists the neighbours of ``v`` counter-clockwise.  For a vertex
    on a straight boundary run it is open at ``v``: its closing edge (last,
    first) is the chord through ``v``, which takes the marks of the two
    boundary edges it replaces; chord marks are None for an interior vertex.
    The link maps each polygon edge (the edge opposite v in a star triangle)
    to its (twin, cons, ecurve): the cavity rim of
    :meth:`~.trimesh.TriMesh.fill_cavity`, collected on the same walk.
    """
    tv, twin, cons, ecurve = mesh.tv, mesh.twin, mesh.cons, mesh.ecurve
    star = mesh.star(v)
    ring = []
    link = {}
    walls = 0
    for t in star:
        b = 3 * t
        j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
        p = tv[b + NEXT[j]]
        ring.append(p)
        e = b + j
        link[(p, tv[b + PREV[j]])] = (twin[e], cons[e], ecurve[e])
        if cons[b + PREV[j]] or cons[b + NEXT[j]]:
            for e in (b + PREV[j], b + NEXT[j]):
                c = cons[e]
                if c == 0:
                    continue
                # Only the two rim edges of a boundary vertex may carry a mark,
                # and only the plain boundary mark.
                if twin[e] >= 0 or c != BOUNDARY:
                    return None
                walls += 1
    if walls == 0:
        return star, ring, None, link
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
    return star, ring, (mesh.cons[e0], mesh.ecurve[e0]), link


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
    found = _star_polygon(mesh, v)
    if found is None:
        x, y = mesh.point(v)
        msg = (
            f"vertex {v} at ({x:.6g}, {y:.6g}) cannot be removed: it has an incident "
            "constrained edge or lies on a boundary that is not straight there"
        )
        raise CurveInsertError(msg)
    return _remove_star(mesh, v, found)


def _remove_star(mesh: TriMesh, v: int, found: tuple) -> list[int]:
    """Retriangulate the star polygon ``found`` (from :func:`_star_polygon`) of v."""
    star, ring, chord, link = found
    tris = ear_clip(mesh, ring, v)
    marks = {(ring[-1], ring[0]): chord} if chord is not None else None
    created = mesh.fill_cavity(star, link, tris, marks)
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
    poly = list(polygon)
    out: list[tuple[int, int, int]] = []
    # The power of ear i depends only on poly[i-1], poly[i], poly[i+1]: cut
    # ear i changes only the two ears beside it, so the others are kept.
    power, convex = _powers(mesh, poly, range(len(poly)), v)
    # If every ear is certainly strictly counter-clockwise, the (simple)
    # polygon is strictly convex, so every ear is valid, now and after every
    # cut: the exact ear tests can only say yes and are skipped.  That is the
    # common case for a star polygon.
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
        del poly[i]
        del power[i]
        if n > 4:
            i %= n - 1
            power[i - 1], power[i] = _powers(mesh, poly, (i - 1, i), v)[0]
    a, b, c = poly
    if not convex and mesh.orient(a, b, c) <= 0:
        msg = f"last triangle {(a, b, c)} of the star polygon of vertex {v} is degenerate"
        raise CurveInsertError(msg)
    out.append((a, b, c))
    return out


def _powers(mesh: TriMesh, poly: list[int], which, v: int) -> tuple[list[float], bool]:
    """Powers of point v w.r.t. the circumcircles of the ears ``which``, and
    whether all these ears are certainly strictly counter-clockwise.

    power = |v - centre|^2 - r^2 = -incircle_det / orient_det (floating point;
    ranking only).  Ears that look flat or reflex in floating point rank last,
    and so does an ear whose power overflows to NaN, so that the ranking is a
    total order; the exact test decides validity.  All 0.0 (and False) for
    ``v = -1``.  The certificate is the orient2d filter on orient_det.
    """
    if v < 0:
        return [0.0] * len(which), False
    px, py = mesh.px, mesh.py
    vx, vy = px[v], py[v]
    n = len(poly)
    out = []
    sure = True
    for i in which:
        a, b, c = poly[i - 1], poly[i], poly[(i + 1) % n]
        ax, ay, bx, by, cx, cy = px[a], py[a], px[b], py[b], px[c], py[c]
        left = (bx - ax) * (cy - ay)
        right = (by - ay) * (cx - ax)
        det = left - right
        if det <= 0.0:
            out.append(_NEG_INF)
            sure = False
            continue
        if sure and det <= CCW_BOUND * (abs(left) + abs(right)):
            sure = False
        adx, ady, bdx, bdy, cdx, cdy = ax - vx, ay - vy, bx - vx, by - vy, cx - vx, cy - vy
        inc = (
            (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
            + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
            + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
        )
        power = -inc / det
        out.append(power if power == power else _NEG_INF)
    return out, sure


def _power(mesh: TriMesh, poly: list[int], i: int, v: int) -> float:
    """Power of point v w.r.t. the circumcircle of ear i (see :func:`_powers`)."""
    return _powers(mesh, poly, (i,), v)[0][0]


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
    # Filter before sorting: the pipeline passes every band vertex.
    order = sorted(
        (d, v)
        for v, d, lim in zip(
            _floats_or_ints(candidates, int),
            _floats_or_ints(distance, float),
            _floats_or_ints(limit, float),
            strict=True,
        )
        if d < lim
    )
    removed = []
    for _, v in order:
        found = _removable_polygon(mesh, v)
        if found is not None:
            _remove_star(mesh, v, found)
            removed.append(v)
    return removed


def _floats_or_ints(values: Iterable, kind: type) -> list:
    """``[kind(x) for x in values]``; numpy arrays convert in one call (the
    pipeline passes one value per band vertex)."""
    if isinstance(values, np.ndarray):
        return values.astype(np.float64 if kind is float else np.int64).tolist()
    return [kind(x) for x in values]
