"""Local constrained Delaunay swapping (Lawson's flip algorithm).

After insertion and recovery the cells next to the curve are arbitrary; a few
edge flips make them locally Delaunay again, which is the best start for
smoothing and refinement.  The flips are *seeded*: only the edges of the
triangles the caller names, and the edges that the flips themselves create,
are ever examined.  A global pass would also "repair" a non-Delaunay input
mesh far from the curve, which the method promises to leave untouched.

An edge is flipped when it is unconstrained (``cons == 0``, so curve, domain
boundary and band rim edges are walls), interior, the quadrilateral around it
is strictly convex and the vertex across it lies strictly inside the
circumcircle of the triangle (exact :func:`~.predicates.incircle`).  The
strict test cannot cycle: each flip strictly lowers the lifted volume of the
triangulation, so the loop ends even on cocircular input.  A flip budget
bounds it anyway.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from .predicates import incircle
from .trimesh import NEXT, PREV, TriMesh


@dataclass
class SwapResult:
    """Outcome of :func:`delaunay_swap`.

    Attributes
    ----------
    flips : int
        Number of edge flips performed.
    triangles : set of int
        Ids of the live triangles the flips created (the modified region;
        empty when nothing was flipped).  Seed triangles that were not
        flipped are not included.
    capped : bool
        True when the flip budget ran out before the queue was empty.
    """

    flips: int = 0
    triangles: set[int] = field(default_factory=set)
    capped: bool = False


def delaunay_swap(
    mesh: TriMesh, triangles: Iterable[int], max_flips: int | None = None
) -> SwapResult:
    """Make the region around ``triangles`` locally Delaunay by edge flips.

    Parameters
    ----------
    mesh : TriMesh
        Modified in place.
    triangles : iterable of int
        Seed triangle ids; dead ids are ignored.  Their edges start the queue.
    max_flips : int, optional
        Flip budget; default ``50 * len(seeds) + 1000``.

    Returns
    -------
    SwapResult
        The number of flips and the triangles they created.

    Examples
    --------
    >>> from pvcurveinsert.core.trimesh import TriMesh
    >>> m = TriMesh([[0, 0], [4, 0], [4, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> delaunay_swap(m, [0, 1]).flips  # the square's other diagonal is not better
    0
    >>> m = TriMesh([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], [[0, 1, 2], [0, 2, 3]])
    >>> r = delaunay_swap(m, [0])
    >>> r.flips, sorted(m.tri(t) for t in r.triangles)
    (1, [(1, 2, 3), (1, 3, 0)])
    """
    seeds = [t for t in dict.fromkeys(triangles) if 0 <= t < mesh.n_triangles and mesh.alive[t]]
    budget = 50 * len(seeds) + 1000 if max_flips is None else max_flips
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    # Each entry is (half-edge, origin, destination): slots are recycled by
    # flips, so an entry is valid only while the half-edge still joins the same
    # two vertices.  A stale entry is simply dropped -- the flip that killed it
    # pushed the edges that replaced it.
    stack: list[tuple[int, int, int]] = []
    for t in reversed(seeds):
        for i in (2, 1, 0):
            e = 3 * t + i
            stack.append((e, tv[3 * t + NEXT[i]], tv[3 * t + PREV[i]]))
    result = SwapResult()
    while stack:
        e, a, b = stack.pop()
        t = e // 3
        if not mesh.alive[t] or mesh.edge_vertices(e) != (a, b):
            continue
        if cons[e] or twin[e] < 0 or not _should_flip(mesh, e):
            continue
        if result.flips >= budget:
            result.capped = True
            break
        u = twin[e] // 3
        d1, d2 = mesh.flip(e)
        result.flips += 1
        result.triangles.discard(t)
        result.triangles.discard(u)
        for d in (d1, d2):
            s = d // 3
            result.triangles.add(s)
            # The two outer edges of each new triangle may now be illegal;
            # the new diagonal itself is Delaunay by construction.
            for i in (0, 1, 2):
                f = 3 * s + i
                if f != d:
                    stack.append((f, tv[3 * s + NEXT[i]], tv[3 * s + PREV[i]]))
    return result


def _should_flip(mesh: TriMesh, e: int) -> bool:
    """Strictly convex quad and the far vertex strictly inside the circumcircle."""
    t, i = divmod(e, 3)
    b = 3 * t
    a, p, q = mesh.tv[b + i], mesh.tv[b + NEXT[i]], mesh.tv[b + PREV[i]]
    d = mesh.tv[mesh.twin[e]]
    px, py = mesh.px, mesh.py
    if incircle(px[a], py[a], px[p], py[p], px[q], py[q], px[d], py[d]) <= 0:
        return False
    return mesh.orient(a, p, d) > 0 and mesh.orient(a, d, q) > 0


def is_locally_delaunay(mesh: TriMesh, triangles: Iterable[int] | None = None) -> bool:
    """True when no unconstrained interior edge of ``triangles`` should be flipped.

    Examples
    --------
    >>> from pvcurveinsert.core.trimesh import TriMesh
    >>> m = TriMesh([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], [[0, 1, 2], [0, 2, 3]])
    >>> is_locally_delaunay(m)
    False
    """
    ids = mesh.alive_triangles() if triangles is None else triangles
    for t in ids:
        if not mesh.alive[t]:
            continue
        for i in (0, 1, 2):
            e = 3 * t + i
            if not mesh.cons[e] and mesh.twin[e] >= 0 and _should_flip(mesh, e):
                return False
    return True
