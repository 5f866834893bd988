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

from .predicates import (
    CCW_BOUND,
    ICC_LIFT_BOUND,
    incircle,
    incircle_exact,
    orient2d,
    orient2d_exact,
)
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
    tv, twin, cons, alive = mesh.tv, mesh.twin, mesh.cons, mesh.alive
    n = len(alive)
    seeds = [t for t in dict.fromkeys(triangles) if 0 <= t < n and alive[t]]
    budget = 50 * len(seeds) + 1000 if max_flips is None else max_flips
    # Each entry is (half-edge, origin, destination): slots are recycled by
    # flips, so an entry is valid only while the half-edge still joins the same
    # two vertices.  A stale entry is simply dropped -- the flip that killed it
    # pushed the edges that replaced it.  Walls and rim edges are not pushed:
    # flips carry marks and rim status with the edge, so they never change.
    #
    # An edge between two seeds is pushed once, from the seed popped first
    # (the earlier one).  The later entry would test it again only after that
    # test, and the test is symmetric; if a flip changed the edge's quad in
    # between, that flip pushed it again on top; if a flip created it, it is
    # Delaunay by construction.  So the second test could only say "no".
    order = [len(seeds)] * n
    for k, t in enumerate(seeds):
        order[t] = k
    stack: list[tuple[int, int, int]] = []
    push = stack.append
    for k in range(len(seeds) - 1, -1, -1):
        b = 3 * seeds[k]
        p, q, r = tv[b], tv[b + 1], tv[b + 2]
        f = twin[b + 2]
        if f >= 0 and not cons[b + 2] and order[f // 3] > k:
            push((b + 2, p, q))
        f = twin[b + 1]
        if f >= 0 and not cons[b + 1] and order[f // 3] > k:
            push((b + 1, r, p))
        f = twin[b]
        if f >= 0 and not cons[b] and order[f // 3] > k:
            push((b, q, r))
    result = SwapResult()
    flipped = result.triangles
    flips = 0
    px, py = mesh.px, mesh.py
    while stack:
        e, p, q = stack.pop()
        i = e % 3
        t3 = e - i
        # (Every queued slot is live: seeds are, and flips reuse their slots.)
        if tv[t3 + NEXT[i]] != p or tv[t3 + PREV[i]] != q:
            continue
        f = twin[e]
        if cons[e] or f < 0:
            continue
        a, d = tv[e], tv[f]
        # _should_flip(mesh, a, p, q, d), written out: this is the hot test.
        # First incircle(a, p, q, d) > 0, filtered with the cheaper bound
        # predicates.ICC_LIFT_BOUND (see there), then the strict convexity.
        ax, ay, bx, by, cx, cy, dx, dy = px[a], py[a], px[p], py[p], px[q], py[q], px[d], py[d]
        adx, ady = ax - dx, ay - dy
        bdx, bdy = bx - dx, by - dy
        cdx, cdy = cx - dx, cy - dy
        alift = adx * adx + ady * ady
        blift = bdx * bdx + bdy * bdy
        clift = cdx * cdx + cdy * cdy
        det = (
            alift * (bdx * cdy - cdx * bdy)
            + blift * (cdx * ady - adx * cdy)
            + clift * (adx * bdy - bdx * ady)
        )
        bound = ICC_LIFT_BOUND * (alift * blift + blift * clift + clift * alift)
        if det <= bound and (-det > bound or incircle_exact(ax, ay, bx, by, cx, cy, dx, dy) <= 0):
            continue
        left = (ax - dx) * (by - dy)
        right = (ay - dy) * (bx - dx)
        det = left - right
        bound = CCW_BOUND * (abs(left) + abs(right))
        if det <= bound and (-det > bound or orient2d_exact(ax, ay, bx, by, dx, dy) <= 0):
            continue
        left = (ax - cx) * (dy - cy)
        right = (ay - cy) * (dx - cx)
        det = left - right
        bound = CCW_BOUND * (abs(left) + abs(right))
        if det <= bound and (-det > bound or orient2d_exact(ax, ay, dx, dy, cx, cy) <= 0):
            continue
        if flips >= budget:
            result.capped = True
            break
        flips += 1
        t, u = t3 // 3, f // 3
        mesh.flip(e, check=False)  # the convexity was just tested exactly
        # The new triangles are (a, p, d) in slot u and (a, d, q) in slot t.
        # Their outer edges may now be illegal; the new diagonal a-d is
        # Delaunay by construction.
        # Discard, then add: the steps of the plain loop, so that even the
        # iteration order of the set (which follows its history) is the same.
        flipped.discard(t)
        flipped.discard(u)
        flipped.add(u)
        flipped.add(t)
        u3 = 3 * u
        if not cons[u3] and twin[u3] >= 0:
            push((u3, p, d))
        if not cons[u3 + 2] and twin[u3 + 2] >= 0:
            push((u3 + 2, a, p))
        if not cons[t3] and twin[t3] >= 0:
            push((t3, d, q))
        if not cons[t3 + 1] and twin[t3 + 1] >= 0:
            push((t3 + 1, q, a))
    result.flips = flips
    return result


def _should_flip(mesh: TriMesh, a: int, p: int, q: int, d: int) -> bool:
    """Strictly convex quad and the far vertex strictly inside the circumcircle.

    The edge p->q has apex a in its triangle and d across.  This is the plain
    statement of the test that :func:`delaunay_swap` writes out inline.
    """
    px, py = mesh.px, mesh.py
    ax, ay, dx, dy = px[a], py[a], px[d], py[d]
    if incircle(ax, ay, px[p], py[p], px[q], py[q], dx, dy) <= 0:
        return False
    return orient2d(ax, ay, px[p], py[p], dx, dy) > 0 and orient2d(ax, ay, dx, dy, px[q], py[q]) > 0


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
            f = mesh.twin[e]
            if mesh.cons[e] or f < 0:
                continue
            p, q = mesh.edge_vertices(e)
            if _should_flip(mesh, mesh.tv[e], p, q, mesh.tv[f]):
                return False
    return True
