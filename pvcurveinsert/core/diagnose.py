"""Why cells stay below ``min_angle``: the text of the ``QualityWarning``.

A cell can be forced below the target by the geometry it is given: the two
walls (curve or boundary edges) meeting at one of its vertices enclose a
*wedge* smaller than the target, and every cell in the wedge at that vertex
has an angle no larger than the wedge.  That place is named with its kind and
its own angle:

* ``curve corner of X°`` -- two edges of one curve (a polyline corner);
* ``curve junction of X°`` -- edges of two different curves;
* ``boundary crossing at X°`` -- a curve edge and a domain boundary edge;
* ``boundary corner of X°`` -- two boundary edges (the input's own corner).

A bad cell is attributed to such a place when one lies within a few cells of
it (a shallow crossing leaves a thin strip of poor cells along the boundary,
not only the one at its apex).  Any other bad cell is *not* forced by the
geometry, and the warning says so -- it does not blame the curve.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from .quality import tri_angles, tri_min_angle
from .trimesh import BOUNDARY, CURVE, NEXT, PREV, RIM, TriMesh

# How far (in cell steps across unconstrained edges) a bad cell looks for the
# forcing place it is attributed to.
SEARCH_STEPS = 24
_KIND_TEXT = {
    "corner": "curve corner of {a:.2f}°",
    "junction": "curve junction of {a:.2f}°",
    "crossing": "boundary crossing at {a:.2f}°",
    "boundary": "boundary corner of {a:.2f}°",
}


def quality_message(
    mesh: TriMesh, cells: Iterable[int], min_angle: float, capped: bool = False
) -> str:
    """The warning text for the live ``cells`` still below ``min_angle``.

    Examples
    --------
    Two curve edges meeting at 10° at the origin, a cell in the wedge:

    >>> import math
    >>> c = (math.cos(math.radians(10)), math.sin(math.radians(10)))
    >>> m = TriMesh([[0, 0], [1, 0], c], [[0, 1, 2]])
    >>> m.mark_edge(1, CURVE, 0)  # edges 2-0 and 0-1 are curve edges, 1-2 the boundary
    >>> m.mark_edge(2, CURVE, 0)
    >>> print(quality_message(m, [0], 25.65))  # doctest: +NORMALIZE_WHITESPACE
    1 cell(s) near the curve stay below min_angle=25.65 degrees (smallest angle now 10.00):
    1 forced by the curve corner of 10.00° at (0, 0)
    """
    bad = [t for t in dict.fromkeys(cells) if mesh.alive[t]]
    worst = min(tri_min_angle(mesh, t) for t in bad)
    head = (
        f"{len(bad)} cell(s) near the curve stay below min_angle={min_angle:g} degrees "
        f"(smallest angle now {worst:.2f}):"
    )
    by_place: dict[tuple, list[int]] = {}
    free: list[int] = []
    for t in bad:
        place = forcing_place(mesh, t, min_angle)
        (by_place.setdefault(place, []) if place is not None else free).append(t)
    parts = []
    for (kind, v, angle), ts in sorted(by_place.items(), key=lambda kv: kv[0][2]):
        x, y = mesh.point(v)
        where = _KIND_TEXT[kind].format(a=angle)
        parts.append(f"{len(ts)} forced by the {where} at ({x:.6g}, {y:.6g})")
    if free:
        t = min(free, key=lambda s: tri_min_angle(mesh, s))
        x, y = _centroid(mesh, t)
        why = (
            "the refinement point cap was reached"
            if capped
            else (
                "the refinement found no acceptable point (its candidates encroach upon the curve "
                "or the boundary)"
            )
        )
        parts.append(
            f"{len(free)} not forced by any curve corner or boundary crossing ({why}), "
            f"the worst ({tri_min_angle(mesh, t):.2f}°) at ({x:.6g}, {y:.6g})"
        )
    return head + " " + "; ".join(parts)


def forcing_place(mesh: TriMesh, t: int, min_angle: float) -> tuple[str, int, float] | None:
    """(kind, vertex, wedge angle) of the wedge below min_angle that forces t, or None.

    A wedge of angle θ at P forces the cells within ``reach`` of P: along the
    wedge the gap between its walls grows as r sin θ, and a cell of size L
    (t's longest edge) reaches min_angle only where the gap is about
    (L / 2) tan(min_angle) -- at r = L (1 + tan(min_angle) / (2 sin θ)).
    Wedges are looked for across unconstrained edges, nearest first.
    """
    cx, cy = _centroid(mesh, t)
    size = _longest_edge(mesh, t)
    lift = 0.5 * math.tan(math.radians(min(min_angle, 89.0)))
    seen = {t}
    ring = [t]
    for _ in range(SEARCH_STEPS + 1):
        found = []
        for s in ring:
            for kind, v, angle in _wedges_of(mesh, s, min_angle):
                reach = size * (1.0 + lift / max(math.sin(math.radians(angle)), 1e-12))
                if math.hypot(mesh.px[v] - cx, mesh.py[v] - cy) <= reach:
                    found.append((kind, v, angle))
        if found:
            return min(found, key=lambda p: p[2])
        nxt = []
        for s in ring:
            for e in (3 * s, 3 * s + 1, 3 * s + 2):
                f = mesh.twin[e]
                if f >= 0 and not mesh.cons[e] and f // 3 not in seen:
                    seen.add(f // 3)
                    nxt.append(f // 3)
        ring = nxt
    return None


def _longest_edge(mesh: TriMesh, t: int) -> float:
    a, b, c = mesh.tri(t)
    px, py = mesh.px, mesh.py
    return max(math.hypot(px[u] - px[w], py[u] - py[w]) for u, w in ((a, b), (b, c), (c, a)))


def _wedges_of(mesh: TriMesh, t: int, min_angle: float) -> list[tuple[str, int, float]]:
    out = []
    for i, v in enumerate(mesh.tri(t)):
        found = wedge(mesh, t, i)
        if found is not None and found[1] < min_angle:
            out.append((found[0], v, found[1]))
    return out


def wedge_walls(mesh: TriMesh, t: int, i: int) -> tuple[list[int], list[tuple[int, int]]] | None:
    """The two walls (constrained or outer half-edges) of the wedge at vertex i of t that
    holds t, walking out of t through each of its two edges at the vertex, and the cells
    passed on the way as (cell, corner at the vertex); None when the walk goes all round
    the vertex without a wall."""
    v = mesh.tri(t)[i]
    walls, passed = [], []
    for side in (NEXT, PREV):  # out of t through each of its two edges at v
        e = 3 * t + side[i]
        for _ in range(len(mesh.alive) + 1):
            if mesh.cons[e] or mesh.twin[e] < 0:
                walls.append(e)
                break
            f = mesh.twin[e]
            s = f // 3
            if s == t:
                return None  # all round v without a wall
            k = mesh.tri(s).index(v)
            passed.append((s, k))
            e = 3 * s + (PREV[k] if f == 3 * s + NEXT[k] else NEXT[k])  # the other edge at v
        else:
            return None  # pragma: no cover - a broken fan
    return walls, passed


def wedge(mesh: TriMesh, t: int, i: int) -> tuple[str, float] | None:
    """(kind, angle) of the wedge between walls at vertex i of t that holds t, or None.

    None when the vertex has no two walls around t (or a band rim bounds the
    wedge: the input's own cells are there, nothing forced by the insertion).
    """
    found = wedge_walls(mesh, t, i)
    if found is None:
        return None
    walls, passed = found
    total = tri_angles(mesh, t)[i]
    for s, k in passed:  # in the walk's order, as the angles were always added
        total += tri_angles(mesh, s)[k]
    kinds = [_wall_kind(mesh, e) for e in walls]
    if "rim" in kinds:
        return None
    if kinds == ["curve", "curve"]:
        same = mesh.ecurve[walls[0]] == mesh.ecurve[walls[1]]
        return ("corner" if same else "junction"), total
    if "curve" in kinds:
        return "crossing", total
    return "boundary", total


def _wall_kind(mesh: TriMesh, e: int) -> str:
    bits = mesh.cons[e]
    if bits & RIM:
        return "rim"
    if bits & CURVE:
        return "curve"
    if bits & BOUNDARY or mesh.twin[e] < 0:
        return "boundary"
    return "rim"


def _centroid(mesh: TriMesh, t: int) -> tuple[float, float]:
    a, b, c = mesh.tri(t)
    return (
        (mesh.px[a] + mesh.px[b] + mesh.px[c]) / 3.0,
        (mesh.py[a] + mesh.py[b] + mesh.py[c]) / 3.0,
    )
