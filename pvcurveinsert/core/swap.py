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
from operator import itemgetter

import numpy as np

from .predicates import (
    DOT_BOUND,
    ICC_LIFT_BOUND,
    incircle,
    incircle_exact,
    incircle_signs,
    orient2d,
    orient2d_signs,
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
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    seeds = _live_seeds(mesh, triangles)
    budget = 50 * len(seeds) + 1000 if max_flips is None else max_flips
    # Each entry is (half-edge, origin, destination): slots are recycled by
    # flips, so an entry is valid only while the half-edge still joins the same
    # two vertices.  A stale entry is simply dropped -- the flip that killed it
    # pushed the edges that replaced it.  Walls and rim edges are not pushed:
    # flips carry marks and rim status with the edge, so they never change.
    # The seed edges go in as _seed_stack selects them (most of them never).
    stack = _seed_stack(mesh, seeds)
    push = stack.append
    result = SwapResult()
    flipped = result.triangles
    flips = 0
    px, py, flip = mesh.px, mesh.py, mesh.flip
    while stack:
        e, p, q = stack.pop()
        i = e % 3
        t3 = e - i
        s_qa = t3 + NEXT[i]  # t's edge q -> a, opposite p
        s_ap = t3 + PREV[i]  # t's edge a -> p, opposite q
        # (Every queued slot is live: seeds are, and flips reuse their slots.)
        # A valid entry is an unconstrained interior edge: it was when pushed,
        # and an edge keeps its marks and its neighbour side through flips.
        if tv[s_qa] != p or tv[s_ap] != q:
            continue
        f = twin[e]
        a = tv[e]
        d = tv[f]
        # _should_flip(mesh, a, p, q, d), written out: this is the hot test.
        # First incircle(a, p, q, d) > 0, filtered with the cheaper bound
        # predicates.ICC_LIFT_BOUND (see there), then the strict convexity.
        # (One assignment a statement: a tuple assignment of four or more
        # builds a tuple.)
        ax = px[a]
        ay = py[a]
        bx = px[p]
        by = py[p]
        cx = px[q]
        cy = py[q]
        dx = px[d]
        dy = py[d]
        bdx, bdy = bx - dx, by - dy
        cdx, cdy = cx - dx, cy - dy
        # Most edges have acute angles at both apexes, which puts d strictly
        # outside the circle (the angles sum to less than pi): a cheaper
        # certain "no" than the incircle (predicates.DOT_BOUND).
        m1 = bdx * cdx
        m2 = bdy * cdy
        if m1 + m2 > DOT_BOUND * abs(m1 - m2):
            m1 = (bx - ax) * (cx - ax)
            m2 = (by - ay) * (cy - ay)
            if m1 + m2 > DOT_BOUND * abs(m1 - m2):
                continue
        adx, ady = ax - dx, ay - dy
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
        if orient2d(ax, ay, bx, by, dx, dy) <= 0 or orient2d(ax, ay, dx, dy, cx, cy) <= 0:
            continue
        if flips >= budget:
            result.capped = True
            break
        flips += 1
        # (a, p, d) goes to slot u and (a, d, q) to slot t, taking the outer
        # edges p->d, a->p, d->q, q->a with their neighbours and marks
        # (TriMesh.flip); the convexity was just tested exactly.
        h, g = flip(e, check=False)
        u3 = h - 1
        t3 = g - 2
        t = t3 // 3
        u = u3 // 3
        # Discard, then add: the steps of the plain loop, so that even the
        # iteration order of the set (which follows its history) is the same.
        flipped.discard(t)
        flipped.discard(u)
        flipped.add(u)
        flipped.add(t)
        # The outer edges may now be illegal; the new diagonal a-d is
        # Delaunay by construction.
        if not cons[u3] and twin[u3] >= 0:
            push((u3, p, d))
        if not cons[h + 1] and twin[h + 1] >= 0:
            push((h + 1, a, p))
        if not cons[t3] and twin[t3] >= 0:
            push((t3, d, q))
        if not cons[t3 + 1] and twin[t3 + 1] >= 0:
            push((t3 + 1, q, a))
    result.flips = flips
    return result


def modified_triangles(mesh: TriMesh) -> np.ndarray:
    """Ids of the live triangles made since ``mesh`` was built, in slot order.

    Those with no source cell (``tsrc < 0``): the seeds of the swap after
    insertion and recovery.  Two numpy passes instead of a Python loop.

    Examples
    --------
    >>> from pvcurveinsert.core.trimesh import TriMesh
    >>> m = TriMesh([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], [[0, 1, 2], [0, 2, 3]])
    >>> modified_triangles(m).tolist(), delaunay_swap(m, [0]).flips, modified_triangles(m).tolist()
    ([], 1, [0, 1])
    """
    n = len(mesh.alive)
    alive = np.frombuffer(bytes(mesh.alive), dtype=np.bool_)  # a list of bools is bytes 0/1
    new = np.fromiter(mesh.tsrc, dtype=np.int64, count=n) < 0
    return np.flatnonzero(new & alive)


def _live_seeds(mesh: TriMesh, triangles: Iterable[int]) -> np.ndarray:
    """The live ids among ``triangles``, first occurrences in order (int64)."""
    alive = mesh.alive
    n = len(alive)
    if not isinstance(triangles, np.ndarray):
        seeds = [t for t in dict.fromkeys(triangles) if 0 <= t < n and alive[t]]
        return np.array(seeds, dtype=np.int64)
    ids = triangles.astype(np.int64, copy=False).reshape(-1)
    ids = ids[(ids >= 0) & (ids < n)]
    ids = ids[np.frombuffer(bytes(alive), dtype=np.bool_)[ids]]
    if len(ids) > 1 and not np.all(ids[1:] > ids[:-1]):  # not sorted, so maybe repeated
        _, first = np.unique(ids, return_index=True)
        ids = ids[np.sort(first)]
    return ids


def _seed_stack(mesh: TriMesh, seeds: np.ndarray) -> list[tuple[int, int, int]]:
    """The seeds' stack entries that can lead to a flip, in the plain loop's order.

    The plain loop pushes, from the last seed to the first, the edges 2, 1, 0
    of each seed that are not walls, and it pushes an edge between two seeds
    once, from the earlier seed: the later entry would test it again only
    after the earlier one and the test is symmetric; if a flip changed the
    edge's quad in between, that flip pushed it again on top; if a flip
    created it, it is Delaunay by construction.  So that test could only say
    "no".

    The same argument drops every seed edge whose *first* test says "no", and
    that test can be made here, for all the seed edges at once in numpy: when
    such an entry comes off the stack, either its quad is still the one
    tested here (no flip), or the last flip that changed the quad pushed the
    edge again, on top, and its test said no (had it said yes, the edge would
    be gone), or a flip created the edge (Delaunay by construction).  So only
    the seed edges that would be flipped if popped first are pushed; a stale
    one among them is dropped by the loop as before.
    """
    tv, twin, cons = mesh.tv, mesh.twin, mesh.cons
    if not len(seeds):
        return []
    # Half-edges in push order: seeds from last to first, edges 2, 1, 0.
    rev = seeds[::-1]
    n_seeds = len(seeds)
    half = (3 * rev[:, None] + np.array([2, 1, 0])).ravel()
    pick = itemgetter(*half.tolist())
    apex = _gather(tv, pick, len(half))  # in the seed: the vertices r, q, p
    nbr = _gather(twin, pick, len(half))
    # Edge b+2 runs p -> q, b+1 r -> p, b q -> r.
    corner = apex.reshape(-1, 3)
    org = corner[:, [2, 0, 1]].ravel()
    dst = corner[:, [1, 2, 0]].ravel()
    # Where each triangle stands in the seed order (past the end: not a seed).
    rank = np.full(len(mesh.alive), n_seeds, dtype=np.int64)
    rank[rev] = np.arange(n_seeds - 1, -1, -1)
    own = np.repeat(np.arange(n_seeds - 1, -1, -1), 3)
    cand = np.flatnonzero(nbr >= 0)
    f = nbr[cand]
    f_rank = rank[f // 3]
    keep = f_rank > own[cand]
    cand, f, f_rank = cand[keep], f[keep], f_rank[keep]
    if not len(cand):
        return []
    # The vertex across: for a seed neighbour, in `apex` already (its edge
    # f is at row 3 * (its reversed position) + 2 - f % 3), else looked up.
    across = np.empty(len(cand), dtype=np.int64)
    inner = f_rank < n_seeds
    across[inner] = apex[3 * (n_seeds - 1 - f_rank[inner]) + 2 - f[inner] % 3]
    outer = np.flatnonzero(~inner)
    if len(outer):
        across[outer] = _gather(tv, itemgetter(*f[outer].tolist()), len(outer))
    a, p, q = apex[cand], org[cand], dst[cand]
    px = np.fromiter(mesh.px, dtype=np.float64, count=len(mesh.px))
    py = np.fromiter(mesh.py, dtype=np.float64, count=len(mesh.py))
    ax, ay, dx, dy = px[a], py[a], px[across], py[across]
    bx, by, cx, cy = px[p], py[p], px[q], py[q]
    # The loop's test: strictly inside the circle, then a strictly convex quad.
    keep = np.flatnonzero(incircle_signs(ax, ay, bx, by, cx, cy, dx, dy) > 0)
    for u, v, w in ((a, p, across), (a, across, q)):
        u, v, w = u[keep], v[keep], w[keep]
        keep = keep[orient2d_signs(px[u], py[u], px[v], py[v], px[w], py[w]) > 0]
    walls = [cons[h] for h in half[cand[keep]].tolist()]  # few are left to look up
    keep = keep[np.array(walls, dtype=np.int64) == 0]
    rows = cand[keep]
    return list(zip(half[rows].tolist(), org[rows].tolist(), dst[rows].tolist(), strict=True))


def _gather(values: list[int], pick: itemgetter, count: int) -> np.ndarray:
    """``pick(values)`` as an int64 array: an itemgetter of many indices gathers
    from a list faster than a loop, and faster than converting all of it."""
    got = pick(values)
    if count == 1:
        return np.array([got], dtype=np.int64)  # an itemgetter of one returns the item
    return np.fromiter(got, dtype=np.int64, count=count)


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
            if mesh.is_constrained(e) or f < 0:
                continue
            p, q = mesh.edge_vertices(e)
            if _should_flip(mesh, mesh.tv[e], p, q, mesh.tv[f]):
                return False
    return True
