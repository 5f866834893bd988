"""Tiny hand-drawn meshes shared by the tests (import them, don't copy them).

Every builder returns a fresh :class:`TriMesh` with boundary flags set by
:func:`flag_boundary`, so a test may mutate it freely.  Vertex ids are drawn
in the sketches.
"""

from __future__ import annotations

import numpy as np
import triangle

from pvcurveinsert.core.predicates import orient2d_array
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    NEXT,
    PREV,
    V_BOUNDARY,
    V_CORNER,
    TriMesh,
)


def shake_interior(mesh: TriMesh, seed: int, scale: float) -> TriMesh:
    """Move each interior vertex by a normal random step (up to 20 tries), keeping
    its star valid and every angle above 2 degrees; boundary vertices stay."""
    from pvcurveinsert.core.quality import tri_min_angle

    rng = np.random.default_rng(seed)
    for v in range(mesh.n_points):
        if not mesh.is_interior_vertex(v):
            continue
        x, y = mesh.point(v)
        for _ in range(20):
            dx, dy = rng.normal(scale=scale, size=2)
            mesh.set_point(v, x + dx, y + dy)
            if all(mesh.area2(t) > 0 and tri_min_angle(mesh, t) > 2.0 for t in mesh.star(v)):
                break
            mesh.set_point(v, x, y)
    return mesh


def flag_boundary(mesh: TriMesh) -> TriMesh:
    """Set V_BOUNDARY on rim vertices and V_CORNER where the rim turns."""
    for t in mesh.alive_triangles():
        for i in (0, 1, 2):
            e = 3 * t + i
            if mesh.twin[e] < 0:
                for v in mesh.edge_vertices(e):
                    mesh.vflag[v] |= V_BOUNDARY
    for v in range(mesh.n_points):
        if mesh.vflag[v] & V_BOUNDARY and not mesh.is_interior_vertex(v):
            star = mesh.star(v)
            j0 = mesh.local_index(star[0], v)
            j1 = mesh.local_index(star[-1], v)
            n0 = mesh.tv[3 * star[0] + NEXT[j0]]
            nk = mesh.tv[3 * star[-1] + PREV[j1]]
            if mesh.orient(nk, v, n0) != 0:
                mesh.vflag[v] |= V_CORNER
    return mesh


def total_area2(mesh: TriMesh) -> float:
    """Twice the area of the live triangles."""
    return sum(mesh.area2(t) for t in mesh.alive_triangles())


def boundary_edges(mesh: TriMesh) -> set[tuple[int, int]]:
    """Directed rim edges carrying the BOUNDARY mark."""
    out = set()
    for t in mesh.alive_triangles():
        for i in (0, 1, 2):
            e = 3 * t + i
            if mesh.twin[e] < 0 and mesh.cons[e] & BOUNDARY:
                out.add(mesh.edge_vertices(e))
    return out


def square2() -> TriMesh:
    """Unit square split by its diagonal 0-2.

    ::

        3-----2
        |   / |
        | /   |
        0-----1
    """
    return flag_boundary(TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]]))


def square4() -> TriMesh:
    """Square [0, 2]^2 as a fan of four triangles around its centre 4.

    ::

        3-----2
        | \\ / |
        |  4  |
        | / \\ |
        0-----1
    """
    pts = [[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]]
    return flag_boundary(TriMesh(pts, [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]))


def grid(n: int = 3, m: int | None = None) -> TriMesh:
    """n x m unit squares, each split by its '/' diagonal; vertex id = j*(n+1)+i.

    For n = m = 3::

        12--13--14--15
        | / | / | / |
        8---9---10--11
        | / | / | / |
        4---5---6---7
        | / | / | / |
        0---1---2---3
    """
    m = n if m is None else m
    pts = [[i, j] for j in range(m + 1) for i in range(n + 1)]
    tris = []
    for j in range(m):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 2, a + n + 1
            tris += [[a, b, c], [a, c, d]]
    return flag_boundary(TriMesh(pts, tris))


def union_jack() -> TriMesh:
    """Square [-1, 1]^2 with its centre 0 joined to all 8 boundary vertices.

    The star polygon of 0 has three collinear vertices on each side and all
    its corners cocircular: the hardest ear-clipping input.

    ::

        4---3---2
        | \\ | / |
        5---0---1
        | / | \\ |
        6---7---8
    """
    pts = [[0, 0], [1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1]]
    tris = [[0, k, k % 8 + 1] for k in range(1, 9)]
    return flag_boundary(TriMesh(pts, tris))


def hexagon_fan() -> TriMesh:
    """Regular hexagon (vertices 1..6, radius 1) as a fan around its centre 0.

    ::

          3---2
         / \\ / \\
        4---0---1
         \\ / \\ /
          5---6
    """
    ang = np.arange(6) * np.pi / 3
    pts = np.vstack([[0.0, 0.0], np.column_stack([np.cos(ang), np.sin(ang)])])
    tris = [[0, k, k % 6 + 1] for k in range(1, 7)]
    return flag_boundary(TriMesh(pts, tris))


def star_fan(n: int = 6, inner: float = 0.35) -> TriMesh:
    """A non-convex star polygon (radii 1 and ``inner`` alternating) fanned from 0.

    The star polygon of vertex 0 has n reflex vertices, so most ears are invalid.
    """
    k = 2 * n
    ang = np.arange(k) * np.pi / n
    rad = np.where(np.arange(k) % 2 == 0, 1.0, inner)
    pts = np.vstack([[0.0, 0.0], np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])])
    tris = [[0, i, i % k + 1] for i in range(1, k + 1)]
    return flag_boundary(TriMesh(pts, tris))


def cap_fan(n: int = 9, k: float = 0.05) -> TriMesh:
    """Apex 1 fanned to a chain 2..n+1 that falls ever faster, between 0 and n+2.

    Chain vertex 1+i is at (i, -k i^2).  Segment 0-(n+2) runs along y = 0 and
    crosses all n fan edges.  Seen from the apex every chain vertex is reflex,
    so walking from 0 only the last fan edge can be flipped at first: Sloan's
    loop needs about n passes::

                   1
           /   /  |  \\   \\
        0 --------------------- n+2     (segment to recover)
          2 .                  /
                 .           /
                      .  n+1
    """
    xs = np.arange(1, n + 1, dtype=float)
    chain = np.column_stack([xs, -k * xs**2])
    pts = np.vstack([[[0.0, 0.0], [(n + 1) / 2, 3.0]], chain, [[n + 1.0, 0.0]]])
    apex, right = 1, n + 2
    tris = [[0, 2, apex]]
    tris += [[apex, 2 + i, 3 + i] for i in range(n - 1)]
    tris += [[n + 1, right, apex]]
    return flag_boundary(TriMesh(pts, tris))


def u_shape() -> TriMesh:
    """A U-shaped domain: segment 4-7 would cross the notch (boundary edges).

    ::

        5---4   7---6
        | / |   | / |
        |/  3---8  /|      (vertices 3, 8 at the notch floor)
        0---1-------2
    """
    pts = [[0, 0], [1, 0], [3, 0], [1, 1], [1, 2], [0, 2], [3, 2], [2, 2], [2, 1]]
    tris = [
        [0, 1, 3],
        [0, 3, 4],
        [0, 4, 5],
        [1, 2, 8],
        [1, 8, 3],
        [2, 6, 8],
        [8, 6, 7],
    ]
    return flag_boundary(TriMesh(pts, tris))


def _ccw(pts: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Make every triangle counter-clockwise (exact test: slivers happen)."""
    sign = orient2d_array(pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]])
    tris = tris.copy()
    flip = sign < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return tris


def delaunay(points) -> TriMesh:
    """Delaunay triangulation of ``points`` (its convex hull) by Triangle."""
    pts = np.asarray(points, dtype=np.float64)
    out = triangle.triangulate({"vertices": pts}, "Q")
    return flag_boundary(TriMesh(out["vertices"], _ccw(out["vertices"], out["triangles"])))


def triangle_square(max_area: float = 0.02) -> TriMesh:
    """Quality mesh of the unit square by Triangle ('pq30a<max_area>')."""
    box = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    out = triangle.triangulate({"vertices": box, "segments": seg}, f"pq30a{max_area:.12f}Q")
    return flag_boundary(TriMesh(out["vertices"], _ccw(out["vertices"], out["triangles"])))
