"""The plain reference versions of the kernel's fast paths, in one place.

Each function states plainly what a fast path of the kernel
(:class:`~pvcurveinsert.core.trimesh.TriMesh`) or of a stage's walk does, and
the tests compare the two result for result.  The reference for every
topological shortcut -- :meth:`~TriMesh.flip`, :meth:`~TriMesh.split_triangle`,
:meth:`~TriMesh.split_edge`, the cavity writer behind vertex removal -- is
:meth:`~TriMesh.replace`, the general cavity fill matched by end points.

========================  ==============================================
reference                 fast path
========================  ==============================================
plain_twins               trimesh.build_twins
reference_star            TriMesh.star / fan / neighbors (the one walk)
star_ring                 the ring of smoothing's fan (TriMesh.closed_ring)
reference_locate, _scan   TriMesh.locate, TriMesh._locate_scan
plain_star_polygon        TriMesh.removal_star
plain_ear_clip            remove.ear_clip (every power recomputed)
plain_remove              TriMesh.remove_vertex through replace
plain_fan                 smooth._fan
========================  ==============================================
"""

from __future__ import annotations

import numpy as np

from pvcurveinsert.core import smooth
from pvcurveinsert.core.predicates import orient2d
from pvcurveinsert.core.remove import _is_ear, _power
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    NEXT,
    PREV,
    V_BOUNDARY,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    V_REMOVED,
    TriMesh,
)


def plain_twins(tris) -> list[int]:
    """The twin table written out: the half-edge b -> a of each half-edge a -> b."""
    tris = np.asarray(tris).tolist()
    ends = [(t[NEXT[i]], t[PREV[i]]) for t in tris for i in range(3)]
    where = {ab: e for e, ab in enumerate(ends)}
    return [where.get((b, a), -1) for a, b in ends]


def reference_star(m: TriMesh, v: int) -> list[int]:
    """The plain star walk: clockwise to the rim (or all round), then back."""
    t = start = m.vtri[v]
    j = m.local_index(t, v)
    while True:
        f = m.twin[3 * t + PREV[j]]
        if f < 0:
            break
        t, j = f // 3, PREV[f % 3]
        if t == start:
            break
    out = [t]
    while True:
        f = m.twin[3 * t + NEXT[j]]
        if f < 0:
            break
        t, j = f // 3, NEXT[f % 3]
        if t == out[0]:
            break
        out.append(t)
    return out


def star_ring(mesh: TriMesh, v: int) -> list[tuple[int, int]]:
    """(p, q) of each star triangle (v, p, q), in TriMesh.star order."""
    out = []
    for t in mesh.star(v):
        j = mesh.local_index(t, v)
        out.append((mesh.tv[3 * t + NEXT[j]], mesh.tv[3 * t + PREV[j]]))
    return out


def reference_locate(m: TriMesh, x: float, y: float, start: int):
    """The plain visibility walk (every edge tested, via orient2d)."""
    t = start
    for step in range(4 * m.n_triangles + 16):
        offset = (step * 7 + t) % 3
        zeros = []
        for r in (0, 1, 2):
            i = (r + offset) % 3
            a, c = m.edge_vertices(3 * t + i)
            s = orient2d(m.px[a], m.py[a], m.px[c], m.py[c], x, y)
            if s < 0:
                f = m.twin[3 * t + i]
                if f < 0:
                    return reference_scan(m, x, y)
                t = f // 3
                break
            if s == 0:
                zeros.append(i)
        else:
            if not zeros:
                return t, 0, -1
            if len(zeros) == 1:
                return t, 1, zeros[0]
            return t, 2, ({0, 1, 2} - set(zeros)).pop()
    raise AssertionError("walk did not end")


def reference_scan(m: TriMesh, x: float, y: float):
    for t in m.alive_triangles():
        signs = [
            orient2d(m.px[a], m.py[a], m.px[c], m.py[c], x, y)
            for a, c in (m.edge_vertices(3 * t + i) for i in range(3))
        ]
        if min(signs) >= 0:
            zeros = [i for i in range(3) if signs[i] == 0]
            if not zeros:
                return t, 0, -1
            if len(zeros) == 1:
                return t, 1, zeros[0]
            return t, 2, ({0, 1, 2} - set(zeros)).pop()
    return -1, 0, -1


def plain_star_polygon(mesh, v):
    """(star, polygon, chord marks) of a removable vertex from TriMesh.star, else None."""
    star = mesh.star(v)
    ring, walls = [], 0
    for t in star:
        j = mesh.local_index(t, v)
        ring.append(mesh.tv[3 * t + (j + 1) % 3])
        for e in (3 * t + (j + 1) % 3, 3 * t + (j + 2) % 3):  # q -> v, v -> p
            if mesh.cons[e]:
                if mesh.twin[e] >= 0 or mesh.cons[e] != BOUNDARY:
                    return None
                walls += 1
    if walls == 0:
        return star, ring, None
    last = star[-1]
    nk = mesh.tv[3 * last + (mesh.local_index(last, v) + 2) % 3]
    n0 = ring[0]
    if walls != 2 or mesh.orient(nk, v, n0) != 0:
        return None
    (x0, y0), (xk, yk), (x, y) = mesh.point(n0), mesh.point(nk), mesh.point(v)
    if (x0 - x) * (xk - x) + (y0 - y) * (yk - y) >= 0:
        return None
    e0 = 3 * star[0] + (mesh.local_index(star[0], v) + 2) % 3  # v -> n0
    return star, [*ring, nk], (mesh.cons[e0], mesh.ecurve[e0])


def plain_ear_clip(mesh, polygon, v):
    """Devillers' ear clipping with every power recomputed for every cut: the
    reference for ear_clip, which recomputes only the two changed ears."""
    poly, out = list(polygon), []
    while len(poly) > 3:
        n = len(poly)
        for _, i in sorted((-_power(mesh, poly, i, v), i) for i in range(n)):
            if _is_ear(mesh, poly, i):
                out.append((poly[i - 1], poly[i], poly[(i + 1) % n]))
                del poly[i]
                break
        else:
            raise AssertionError("no ear")
    return [*out, tuple(poly)]


def plain_remove(mesh, v):
    """remove_vertex by the plain computation, or None if v may not go."""
    found = plain_star_polygon(mesh, v)
    if found is None:
        return None
    star, ring, chord = found
    tris = plain_ear_clip(mesh, ring, v)
    created = mesh.replace(star, tris, {(ring[-1], ring[0]): chord} if chord else None)
    mesh.vflag[v] |= V_REMOVED
    mesh.vtri[v] = -1
    return created


def plain_fan(m: TriMesh, v: int):
    """(fan, axis) from TriMesh.star, as smooth._fan promises."""
    if m.vflag[v] & (V_FROZEN | V_CURVE | V_REMOVED | V_CORNER):
        return None, None
    if m.vflag[v] & V_BOUNDARY:
        return smooth._boundary_fan(m, v)
    if not m.is_interior_vertex(v):
        return None, None
    fan = []
    for t in m.star(v):
        j = m.local_index(t, v)
        p, q = m.tv[3 * t + NEXT[j]], m.tv[3 * t + PREV[j]]
        if m.cons[m.edge_between(v, p)] or m.cons[m.edge_between(v, q)]:
            return None, None
        fan = fan or [p]
        fan.append(q)
    return fan, None
