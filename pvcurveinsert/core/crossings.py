"""Shallow boundary crossings: boundary points on the shells of the curve's vertices.

Where a curve meets a straight boundary edge at an angle θ below the quality
target, the strip between them is thin for a long way: at distance r from
the crossing its width is r sin θ.  The removal stage takes the boundary
vertices there (they are within ½ LS of the curve), so one boundary vertex is
left to fan to every curve vertex of the strip, with cells far thinner than θ
(0.31° at a 2° crossing).

:func:`shell_crossings` puts boundary points back at the distances of the curve
vertices from the crossing (on concentric shells round it), as far as the
strip is forced: then the cell at the crossing is isosceles with the wedge's
own angle θ at its apex, and the cells of the strip join vertices at equal
distances, with angles growing from about θ as the strip widens -- the best
the fixed curve vertices allow.  Local Delaunay swaps then join the strip's
vertices across.  The boundary only gains points on its edges (on them to
rounding: exactly on an axis-parallel edge).
"""

from __future__ import annotations

import math

from .diagnose import wedge, wedge_walls
from .predicates import orient2d
from .swap import delaunay_swap
from .trimesh import BOUNDARY, CURVE, RIM, V_BOUNDARY, V_INSERTED, V_REFINED, TriMesh

# A shell point closer to a boundary vertex than this fraction of the shells'
# spacing there is not added (the vertex is on the shell, near enough).
_MARGIN = 0.2
_MAX_SHELLS = 64  # per crossing
# Shells go on while the strip is narrower than this many times the height a
# cell on a curve edge needs to reach the target (refinement's points there
# would encroach upon the curve edges and be refused).
_REACH = 3.0


def shell_crossings(mesh: TriMesh, chain_vertices, min_angle: float) -> list[int]:
    """Add boundary points on the shells of every crossing below ``min_angle``; their ids.

    ``chain_vertices`` are the curves' vertices (the crossings are among those
    on the boundary).
    """
    added: list[int] = []
    for a in dict.fromkeys(chain_vertices):
        if not mesh.vflag[a] & V_BOUNDARY or mesh.vtri[a] < 0:
            continue
        for t in mesh.star(a):
            if not mesh.alive[t] or a not in mesh.tri(t):
                continue  # split by an earlier wedge at a
            i = mesh.tri(t).index(a)
            found = wedge(mesh, t, i)
            if found is None or found[0] != "crossing" or found[1] >= min_angle:
                continue
            added += _shell(mesh, a, t, i, found[1], min_angle)
    if added:
        cells = {s for v in added for s in mesh.star(v)}
        delaunay_swap(mesh, sorted(cells))
    return added


def _shell(mesh: TriMesh, a: int, t: int, i: int, theta: float, min_angle: float) -> list[int]:
    """The shell points of the wedge at vertex a holding cell t."""
    walls = _walls(mesh, t, i)
    if walls is None:
        return []
    curve_edge, boundary_edge = walls
    radii = _radii(mesh, a, curve_edge, theta, min_angle)
    px, py = mesh.px, mesh.py
    added: list[int] = []
    prev, e = a, boundary_edge
    for k, r in enumerate(radii):
        gap = _MARGIN * (r - (radii[k - 1] if k else 0.0))  # a vertex this near will do
        while e >= 0:
            u, w = _ends(mesh, e, prev)
            du = math.hypot(px[u] - px[a], py[u] - py[a])
            dw = math.hypot(px[w] - px[a], py[w] - py[a])
            if r < dw:
                break
            prev, e = w, _next_boundary_edge(mesh, w, u, a)
        if e < 0:
            break
        if r - du < gap or dw - r < gap:
            continue
        f = (r - du) / (dw - du)
        x, y = px[u] + f * (px[w] - px[u]), py[u] + f * (py[w] - py[u])
        v = _split(mesh, e, x, y)
        if v < 0:
            break
        added.append(v)
        prev, e = v, _edge_from(mesh, v, w)
    return added


def _walls(mesh: TriMesh, t: int, i: int) -> tuple[int, int] | None:
    """(curve edge, boundary edge) bounding the wedge at vertex i of t."""
    walls = wedge_walls(mesh, t, i)
    if walls is None:
        return None
    found = walls[0]
    curve = [e for e in found if mesh.cons[e] & CURVE]
    bound = [e for e in found if not mesh.cons[e] & (CURVE | RIM) and mesh.cons[e] & BOUNDARY]
    if len(curve) != 1 or len(bound) != 1:
        return None
    return curve[0], bound[0]


def _radii(mesh: TriMesh, a: int, e: int, theta: float, min_angle: float) -> list[float]:
    """Distances from a of the curve vertices along the curve from edge e, while forced."""
    px, py = mesh.px, mesh.py
    s = math.sin(math.radians(theta))
    lift = 0.5 * math.tan(math.radians(min_angle))
    out: list[float] = []
    prev, p = a, _other(mesh, e, a)
    for _ in range(_MAX_SHELLS):
        r = math.hypot(px[p] - px[a], py[p] - py[a])
        if out and r <= out[-1]:
            break  # the curve turns back: no more strip
        out.append(r)
        q = _curve_next(mesh, p, prev)
        if q < 0:
            break
        step = math.hypot(px[q] - px[p], py[q] - py[p])
        if r * s > _REACH * lift * step:  # the strip is wide enough from here on
            break
        prev, p = p, q
    return out


def _other(mesh: TriMesh, e: int, v: int) -> int:
    a, b = mesh.edge_vertices(e)
    return b if a == v else a


def _curve_next(mesh: TriMesh, p: int, prev: int) -> int:
    """The curve vertex after p (coming from prev), or -1 at the curve's end or a junction."""
    out = set()
    for t in mesh.star(p):
        for e in (3 * t, 3 * t + 1, 3 * t + 2):
            if mesh.cons[e] & CURVE and p in mesh.edge_vertices(e):
                q = _other(mesh, e, p)
                if q != prev:
                    out.add(q)
    return out.pop() if len(out) == 1 else -1


def _ends(mesh: TriMesh, e: int, near: int) -> tuple[int, int]:
    a, b = mesh.edge_vertices(e)
    return (a, b) if a == near else (b, a)


def _is_wall(mesh: TriMesh, e: int) -> bool:
    c = mesh.cons[e]
    return mesh.twin[e] < 0 and bool(c & BOUNDARY) and not c & (CURVE | RIM)


def _edge_from(mesh: TriMesh, v: int, w: int) -> int:
    """The boundary half-edge joining v and w, or -1."""
    for t in mesh.star(v):
        for e in (3 * t, 3 * t + 1, 3 * t + 2):
            if _is_wall(mesh, e) and set(mesh.edge_vertices(e)) == {v, w}:
                return e
    return -1


def _next_boundary_edge(mesh: TriMesh, w: int, u: int, a: int) -> int:
    """The boundary edge at w after u-w, if it continues the line through a; else -1."""
    for t in mesh.star(w):
        for e in (3 * t, 3 * t + 1, 3 * t + 2):
            if not _is_wall(mesh, e) or w not in mesh.edge_vertices(e):
                continue
            z = _other(mesh, e, w)
            if (
                z != u
                and orient2d(mesh.px[a], mesh.py[a], mesh.px[w], mesh.py[w], mesh.px[z], mesh.py[z])
                == 0
            ):
                return e
    return -1


def _split(mesh: TriMesh, e: int, x: float, y: float) -> int:
    """Split boundary edge e at (x, y) if both new cells are counter-clockwise; id or -1."""
    a, b = mesh.edge_vertices(e)
    c = mesh.tv[e]
    px, py = mesh.px, mesh.py
    if (
        orient2d(px[c], py[c], px[a], py[a], x, y) <= 0
        or orient2d(px[c], py[c], x, y, px[b], py[b]) <= 0
    ):
        return -1
    v = mesh.add_point(x, y, V_INSERTED | V_REFINED | V_BOUNDARY)
    mesh.split_edge(e, v)
    return v
