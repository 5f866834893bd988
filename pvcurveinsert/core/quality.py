"""Angle-based quality measures of triangles.

Two flavours of the same measure: vectorised functions on plain arrays (for
whole meshes: statistics, the ``MinAngle`` output array) and scalar functions
on a :class:`~pvcurveinsert.core.trimesh.TriMesh` triangle (for the local
stages, which look at one cell at a time and must not pay numpy's per-call
overhead).

Angles are computed as ``atan2(|cross|, dot)`` of the two edge vectors at a
vertex.  Unlike ``acos`` of a normalised dot product this is accurate for very
small and very large angles and needs no division, so a degenerate cell (two
coincident vertices, three collinear ones) yields finite angles -- 0 where an
edge has zero length -- and never a NaN or a floating-point warning.
Angles are unsigned: an inverted triangle gets the angles of its mirror image.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .measure import smallest_angles
from .trimesh import NEXT, PREV, TriMesh

_DEG = 180.0 / math.pi


def triangle_angles(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Interior angles of every triangle, in degrees.

    Parameters
    ----------
    points : (n, 2) array_like of float
        Vertex coordinates (extra columns, e.g. z, are ignored).
    tris : (m, 3) array_like of int
        Vertex ids per triangle.

    Returns
    -------
    (m, 3) ndarray of float64
        Column ``i`` is the angle at vertex ``tris[:, i]``.

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    >>> triangle_angles(pts, np.array([[0, 1, 2]])).round(6).tolist()
    [[90.0, 45.0, 45.0]]
    """
    t = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if len(t) == 0:
        return np.zeros((0, 3))
    pts = np.asarray(points, dtype=np.float64)
    pts = pts.reshape(len(pts), -1)[:, :2]
    corners = pts[t]  # (m, 3, 2)
    out = np.empty((len(t), 3))
    with np.errstate(all="ignore"):  # inf/nan input coordinates stay silent too
        for i in range(3):
            u = corners[:, NEXT[i]] - corners[:, i]
            w = corners[:, PREV[i]] - corners[:, i]
            cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
            dot = u[:, 0] * w[:, 0] + u[:, 1] * w[:, 1]
            out[:, i] = np.degrees(np.arctan2(cross, dot))
    return out


def min_angles(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Smallest interior angle of every triangle, in degrees.

    The chunked pass of :func:`.measure.smallest_angles` (one ``atan2`` per
    cell, by the law of cosines at the corner opposite the shortest edge):
    several times faster than :func:`triangle_angles` on large meshes, and
    it agrees with it to rounding.

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.8660254037844386], [2.0, 0.0]])
    >>> min_angles(pts, np.array([[0, 1, 2], [0, 3, 2]])).round(4).tolist()
    [60.0, 30.0]
    """
    t = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if len(t) == 0:
        return np.zeros(0)
    return smallest_angles(points, t)


def _angle(ox: float, oy: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Angle at o between o->a and o->b, in degrees."""
    ux, uy, wx, wy = ax - ox, ay - oy, bx - ox, by - oy
    return math.atan2(abs(ux * wy - uy * wx), ux * wx + uy * wy) * _DEG


def corner_min_angle(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> float:
    """Smallest angle (degrees) of the triangle with corners a, b, c.

    Examples
    --------
    >>> round(corner_min_angle(0.0, 0.0, 2.0, 0.0, 0.0, 1.0), 4)
    26.5651
    """
    l0 = (bx - cx) ** 2 + (by - cy) ** 2
    l1 = (cx - ax) ** 2 + (cy - ay) ** 2
    l2 = (ax - bx) ** 2 + (ay - by) ** 2
    if l0 <= l1 and l0 <= l2:
        return _angle(ax, ay, bx, by, cx, cy)
    if l1 <= l2:
        return _angle(bx, by, cx, cy, ax, ay)
    return _angle(cx, cy, ax, ay, bx, by)


def tri_angles(mesh: TriMesh, t: int) -> tuple[float, float, float]:
    """The three angles of triangle ``t`` of ``mesh`` (degrees, vertex order).

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]])
    >>> [round(a, 6) for a in tri_angles(m, 0)]
    [90.0, 45.0, 45.0]
    """
    a, b, c = mesh.tri(t)
    px, py = mesh.px, mesh.py
    ax, ay, bx, by, cx, cy = px[a], py[a], px[b], py[b], px[c], py[c]
    return (
        _angle(ax, ay, bx, by, cx, cy),
        _angle(bx, by, cx, cy, ax, ay),
        _angle(cx, cy, ax, ay, bx, by),
    )


def tri_min_angle(mesh: TriMesh, t: int) -> float:
    """Smallest angle of triangle ``t`` of ``mesh``, in degrees.

    The smallest angle lies opposite the shortest edge, so only one
    ``atan2`` is evaluated.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [2, 0], [0, 1]], [[0, 1, 2]])
    >>> round(tri_min_angle(m, 0), 4)
    26.5651
    """
    i = smallest_angle_index(mesh, t)
    b = 3 * t
    o, u, w = mesh.tv[b + i], mesh.tv[b + NEXT[i]], mesh.tv[b + PREV[i]]
    px, py = mesh.px, mesh.py
    return _angle(px[o], py[o], px[u], py[u], px[w], py[w])


def smallest_angle_index(mesh: TriMesh, t: int) -> int:
    """Local index (0, 1, 2) of the vertex of ``t`` with the smallest angle.

    That vertex is the one opposite the shortest edge (ties go to the lowest
    index).

    Examples
    --------
    >>> m = TriMesh([[0, 0], [2, 0], [0, 1]], [[0, 1, 2]])
    >>> smallest_angle_index(m, 0)
    1
    """
    a, b, c = mesh.tri(t)
    px, py = mesh.px, mesh.py
    # Squared length of the edge opposite each vertex.
    l0 = (px[b] - px[c]) ** 2 + (py[b] - py[c]) ** 2
    l1 = (px[c] - px[a]) ** 2 + (py[c] - py[a]) ** 2
    l2 = (px[a] - px[b]) ** 2 + (py[a] - py[b]) ** 2
    if l0 <= l1 and l0 <= l2:
        return 0
    return 1 if l1 <= l2 else 2


def mesh_min_angle(mesh: TriMesh, triangles: Iterable[int] | None = None) -> float:
    """Smallest angle over ``triangles`` (default: all live ones); 180 if none.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> round(mesh_min_angle(m), 6)
    45.0
    """
    ids = mesh.alive_triangles() if triangles is None else triangles
    best = 180.0
    for t in ids:
        if mesh.alive[t]:
            best = min(best, tri_min_angle(mesh, t))
    return best
