"""The ``Region`` cell array: which cells are connected without crossing an interface.

An *interface edge* is a curve edge of this call, or an edge between two cells
whose carried ``Region`` differs (the interfaces of earlier runs: outside the
band those cells keep their input ids, inside it the new cells take theirs
from the input cell they overlap most, on their own side of the curve).  A
region is a connected component of the cells across all other edges.

Numbering (deterministic, see docs/data.md):

* without a previous ``Region``: ids ``0, 1, ...`` in the order of the
  smallest output cell id of each region;
* with one: a previous region that is still in one piece keeps its id; of
  the pieces of a previous id, the one with the largest area keeps it (on a
  tie, the one with the smallest cell id) and the others take ``max + 1,
  max + 2, ...`` (``max`` over the previous array) in the order of their
  smallest cell id.  A previous id held by cells that were already apart is
  treated the same way, so every output id is one connected region.

The whole-mesh part is vectorised and needs no sort of the edges: the cells
around a vertex that touches no interface are all in one region, so the
union-find runs over those vertices (each cell joins its clean corners),
by hooking roots and pointer jumping; only the edges between two interface
vertices -- a set the size of the interfaces -- are matched explicitly.
"""

from __future__ import annotations

import numpy as np

from .errors import InternalError, InvalidMeshError
from .predicates import orient2d_signs

_MAX_ROUNDS = 200  # hooking rounds; each at least halves the roots in practice
# numpy 1.25 made ufunc.at fast (it was a Python-speed loop per element before).
_FAST_UFUNC_AT = tuple(int(x) for x in np.__version__.split(".")[:2]) >= (1, 25)


def label_regions(
    tris: np.ndarray,
    n_points: int,
    cut_edges: np.ndarray,
    previous: np.ndarray | None = None,
    xy: np.ndarray | None = None,
    previous_max: int | None = None,
    *,
    connected: bool = False,
    boundary_points: np.ndarray | None = None,
) -> np.ndarray:
    """The ``Region`` id of every cell.

    Parameters
    ----------
    tris : (m, 3) int array
        The cells (any orientation).
    n_points : int
        Number of points ``tris`` indexes.
    cut_edges : (k, 2) int array
        Interface edges (point ids) besides those between different ``previous`` ids.
    previous : (m,) int array, optional
        The carried ``Region`` of every cell (an earlier run's ids).
    xy : (n, 2) float array, optional
        Point coordinates, needed with ``previous`` (the largest piece keeps the id).
    previous_max : int, optional
        The largest id in use before (default ``previous.max()``).
    connected : bool
        The caller knows that ``tris`` is one piece (e.g. by :func:`mesh_components`).
        With ``boundary_points``, ``xy`` and no ``previous``, interfaces that are
        vertex-disjoint simple closed loops off the boundary (plus edges that
        close no loop) are then labelled by geometry, with no whole-mesh
        union-find; any other case takes the union-find.  Same ids either way.
    boundary_points : int array, optional
        The ids of the boundary points among the ends of ``cut_edges`` (more are fine).

    Returns
    -------
    (m,) int32

    Examples
    --------
    Two triangles of a square, cut along their shared diagonal, then not:

    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> label_regions(tris, 4, np.array([[0, 2]])).tolist()
    [0, 1]
    >>> label_regions(tris, 4, np.zeros((0, 2), dtype=int)).tolist()
    [0, 0]
    """
    tris = np.asarray(tris, dtype=np.int64)
    m = len(tris)
    cut = np.asarray(cut_edges, dtype=np.int64).reshape(-1, 2)
    if previous is None and connected and boundary_points is not None and xy is not None:
        fast = _loops_or_none(tris, xy, cut, boundary_points, n_points)
        if fast is not None:
            return fast
    dirty = np.zeros(n_points, dtype=bool)
    dirty[cut.reshape(-1)] = True
    if previous is not None:
        previous = np.asarray(previous)
        _mark_mixed_stars(tris, previous, dirty)
    node, n_nodes, a, b = _cell_nodes(tris, dirty, n_points)
    pa, pb = _dirty_edge_pairs(tris, dirty, cut, n_points, previous)
    root = components(n_nodes, np.concatenate([a, node[pa]]), np.concatenate([b, node[pb]]))
    comp = root[node]
    first = np.full(n_nodes, m, dtype=np.int64)
    scatter_min(first, comp, np.arange(m, dtype=np.int64))
    first = first[comp]  # the smallest cell of each cell's region
    if previous is None:
        is_first = first == np.arange(m)
        return (np.cumsum(is_first) - 1)[first].astype(np.int32)
    return _renumber(first, previous, tris, xy, previous_max)


def closes_no_loop(edges: np.ndarray, on_boundary: np.ndarray) -> bool:
    """Whether curve ``edges`` close no loop, even with the whole boundary counted as
    one vertex: then they split no region of a connected mesh.

    A face of the planar graph of the boundary and the curves is split only by
    a new cycle; merging every boundary vertex into one node can only add
    cycles, so ``True`` is never wrong (``False`` may be: a curve from the
    outer boundary to a hole splits nothing).  Band-sized: ``edges`` are the
    curve edges, ``on_boundary`` flags their vertices (same ids).

    Examples
    --------
    >>> flags = np.array([True, False, False, True])
    >>> closes_no_loop(np.array([[1, 2]]), flags)  # inside, open
    True
    >>> closes_no_loop(np.array([[0, 1], [1, 2], [2, 3]]), flags)  # boundary to boundary
    False
    """
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    if not len(edges):
        return True
    ids, inv = np.unique(edges.reshape(-1), return_inverse=True)
    node = inv.reshape(-1, 2) + 1
    node[np.asarray(on_boundary, dtype=bool)[edges]] = 0  # the boundary, one node
    node = np.sort(node, axis=1)
    node = node[node[:, 0] != node[:, 1]] if len(node) else node
    if len(node) != len(edges):
        return False  # an edge from the boundary to the boundary: a loop through it
    pairs = np.unique(node, axis=0)
    if len(pairs) != len(node):  # pragma: no cover - a curve edge listed twice
        return False
    n = len(ids) + 1
    root = components(n, pairs[:, 0], pairs[:, 1])
    used = np.zeros(n, dtype=bool)
    used[pairs.reshape(-1)] = True
    k = int(np.count_nonzero(root[used] == np.flatnonzero(used)))
    return len(pairs) == int(used.sum()) - k  # a forest: no cycle


def mesh_components(n_used: int, m: int, boundary_loops: int, n_boundary: int) -> int | None:
    """Connected components of a triangulated planar domain, by Euler's formula.

    ``V - E + F = C - H`` and ``L = C + H`` (every component has one outer
    boundary loop, every hole one loop), so ``C = (V - E + F + L) / 2`` with
    ``E = (3 F + boundary edges) / 2``.  None if the counts are inconsistent.

    Examples
    --------
    >>> mesh_components(4, 2, 1, 4)  # a square of two triangles
    1
    """
    twice_e = 3 * m + n_boundary
    if twice_e % 2:
        return None
    c2 = n_used - twice_e // 2 + m + boundary_loops
    return c2 // 2 if c2 % 2 == 0 and c2 > 0 else None


def _cell_nodes(tris: np.ndarray, dirty: np.ndarray, n_points: int):
    """The union-find nodes: the clean vertices, and one extra node per cell
    whose corners are all dirty.  Returns each cell's node, the node count and
    the edges joining the clean corners of each cell (two per cell at most)."""
    clean = ~dirty[tris]
    c0, c1, c2 = clean[:, 0], clean[:, 1], clean[:, 2]
    t0, t1, t2 = tris[:, 0], tris[:, 1], tris[:, 2]
    node = np.where(c0, t0, np.where(c1, t1, t2))
    alone = np.flatnonzero(~(c0 | c1 | c2))
    node[alone] = n_points + np.arange(len(alone))
    j01, j02, j12 = c0 & c1, c0 & c2, c1 & c2 & ~c0
    a = np.concatenate([t0[j01], t0[j02], t1[j12]])
    b = np.concatenate([t1[j01], t2[j02], t2[j12]])
    return node, n_points + len(alone), a, b


def scatter_min(target: np.ndarray, index: np.ndarray, values: np.ndarray) -> None:
    """``target[index] = min(target[index], values)`` with repeated indices, in place.

    ``np.minimum.at`` where it is fast (numpy >= 1.25); on older numpy, whose
    ``ufunc.at`` is an order of magnitude slower, a plain assignment, then the
    entries some smaller value missed are written again until none is.

    Examples
    --------
    >>> t = np.array([9, 9, 9])
    >>> scatter_min(t, np.array([0, 0, 2, 0]), np.array([5, 3, 7, 4]))
    >>> t.tolist()
    [3, 9, 7]
    """
    if _FAST_UFUNC_AT:
        np.minimum.at(target, index, values)
        return
    keep = values < target[index]
    index, values = index[keep], values[keep]
    while len(index):
        target[index[::-1]] = values[::-1]  # usually the smallest wins at once
        keep = values < target[index]
        index, values = index[keep], values[keep]


def components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Root of every node of the graph with edges ``a[i] - b[i]``: the smallest
    node id of its connected component.

    Vectorised union-find: each round hooks every root that has an edge to a
    smaller root onto the smallest such root, then jumps pointers until every
    node points at its root; edges inside one component are dropped as they
    appear.  A root that is not the smallest of its neighbourhood is hooked in
    every round, so the roots thin out geometrically.

    Examples
    --------
    >>> components(5, np.array([3, 1]), np.array([4, 3])).tolist()
    [0, 1, 2, 1, 1]
    """
    # int32 where it fits: half the memory traffic of the gathers, which are the cost.
    dtype = np.int32 if n < 2**31 - 1 else np.int64
    p = np.arange(n, dtype=dtype)
    a, b = np.asarray(a, dtype=dtype), np.asarray(b, dtype=dtype)
    # Round 0: every node is its own root, so the edges' ends are the roots.
    scatter_min(p, np.maximum(a, b), np.minimum(a, b))
    for _ in range(_MAX_ROUNDS):
        _jump(p)
        ra, rb = p[a], p[b]
        apart = ra != rb
        if not apart.any():
            return p.astype(np.int64)
        # Pointers only ever go down: no cycles.  (An edge inside one tree hooks
        # its root onto itself, a no-op: no need to leave those out first.)
        scatter_min(p, np.maximum(ra, rb), np.minimum(ra, rb))
        a, b = a[apart], b[apart]
    raise InternalError(f"the region labelling did not settle in {_MAX_ROUNDS} rounds")


def _jump(p: np.ndarray) -> None:
    """Pointer jumping in place until every node points at its root, on the
    nodes that do not yet (fewer at each step)."""
    idx = np.flatnonzero(p[p] != p)
    while len(idx):
        p[idx] = p[p[idx]]
        parent = p[idx]
        idx = idx[p[parent] != parent]


def _mark_mixed_stars(tris: np.ndarray, previous: np.ndarray, dirty: np.ndarray) -> None:
    """Mark the vertices whose cells carry more than one previous id."""
    vertex = tris.reshape(-1)
    value = np.repeat(previous, 3)
    rep = np.empty(len(dirty), dtype=previous.dtype)
    rep[vertex] = value  # one of the star's values (whichever write wins)
    dirty[vertex[value != rep[vertex]]] = True


def _dirty_edge_pairs(tris, dirty, cut, n_points: int, previous):
    """Cell pairs across edges between two interface vertices that are not interfaces."""
    empty = np.zeros(0, dtype=np.int64)
    cand = np.flatnonzero(dirty[tris].sum(axis=1) >= 2)
    if not len(cand):
        return empty, empty
    t = tris[cand]
    cells, keys = [], []
    for j in range(3):
        u, w = t[:, j], t[:, (j + 1) % 3]
        both = dirty[u] & dirty[w]
        cells.append(cand[both])
        keys.append(np.minimum(u, w)[both] * n_points + np.maximum(u, w)[both])
    cells, keys = np.concatenate(cells), np.concatenate(keys)
    order = np.argsort(keys, kind="stable")
    cells, keys = cells[order], keys[order]
    twin = np.flatnonzero(keys[1:] == keys[:-1])
    c1, c2, k = cells[twin], cells[twin + 1], keys[twin]
    lo, hi = np.minimum(cut[:, 0], cut[:, 1]), np.maximum(cut[:, 0], cut[:, 1])
    cut_keys = np.unique(lo * n_points + hi)
    keep = ~np.isin(k, cut_keys)
    if previous is not None:
        keep &= previous[c1] == previous[c2]
    return c1[keep], c2[keep]


def _renumber(root, previous, tris, xy, previous_max) -> np.ndarray:
    """Ids of the pieces when a previous ``Region`` is carried (see the module doc);
    ``root`` is the smallest cell of each cell's piece."""
    m = len(root)
    roots = np.flatnonzero(root == np.arange(m))  # sorted: the pieces by smallest cell
    piece = np.empty(m, dtype=np.int64)
    piece[roots] = np.arange(len(roots))
    piece = piece[root]
    old = previous[roots].astype(np.int64)  # every cell of a piece carries the same id
    ids = old.copy()
    uniq, count = np.unique(old, return_counts=True)
    split = uniq[count > 1]
    if len(split):
        if xy is None:  # pragma: no cover - the caller passes it
            raise InternalError("label_regions needs the coordinates to number split regions")
        in_split = np.isin(previous, split)
        p = xy[tris[in_split]]
        area = 0.5 * np.abs(
            (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
            - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])
        )
        piece_area = np.bincount(piece[in_split], weights=area, minlength=len(roots))
        # Per old id: the largest piece first, ties by smallest cell (= piece order).
        order = np.lexsort((np.arange(len(roots)), -piece_area, old))
        first = np.ones(len(order), dtype=bool)
        first[1:] = old[order][1:] != old[order][:-1]
        losers = np.sort(order[~first])
        top = int(previous.max()) if previous_max is None else int(previous_max)
        ids[losers] = top + 1 + np.arange(len(losers))
    if ids.max(initial=0) > np.iinfo(np.int32).max or ids.min(initial=0) < np.iinfo(np.int32).min:
        raise InvalidMeshError("the Region ids do not fit in int32")
    return ids[piece].astype(np.int32)


def previous_regions(values: np.ndarray) -> np.ndarray:
    """An input ``Region`` array as int64 ids, or a clear error if it holds no ids.

    Examples
    --------
    >>> previous_regions(np.array([0.0, 2.0])).tolist()
    [0, 2]
    >>> previous_regions(np.array([0.5]))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidMeshError: ... got float64 values such as 0.5
    """
    values = np.asarray(values)
    if values.ndim == 1 and values.dtype.kind in "iub":
        return values.astype(np.int64)
    if values.ndim == 1 and values.dtype.kind == "f":
        ok = np.isfinite(values) & (values == np.round(values)) & (np.abs(values) < 2**31)
        if ok.all():
            return values.astype(np.int64)
        bad = values[~ok][0]
        msg = (
            "the input's cell array 'Region' must hold integer region ids (one per cell); "
            f"got {values.dtype} values such as {float(bad)!r}"
        )
        raise InvalidMeshError(msg)
    msg = (
        "the input's cell array 'Region' must hold integer region ids (one per cell); "
        f"got a {values.dtype} array of shape {values.shape}"
    )
    raise InvalidMeshError(msg)


# ------------------------------------------------------------------ closed loops, by geometry
#
# When the mesh is one piece, carries no earlier ids, and the interfaces are
# vertex-disjoint simple closed loops off the boundary (plus curves that close
# no loop), the regions are the faces of the loops: "inside loop k and inside
# no loop nested in k", or "inside no loop".  Each face is one region: the
# cells inside a simple loop (less the holes wholly inside it) are edge
# connected, and so are those outside, because the input has no pinched vertex
# (the mesh check) and a loop touches neither the boundary nor another loop;
# curves that close no loop split no face.  So a cell's region is the
# innermost loop around any of its corners that is not on a loop: a
# point-in-polygon test, looked up in a grid for the points of grid cells no
# loop edge comes near, decided exactly (orientation of the loop edges) for
# the others -- no union-find over the mesh.

_MAX_LOOPS = 62  # one bit of an int64 mask per loop
_GRID = 1024  # grid cells along the longer side of the loops' box, at most


def _simple_loops(cut: np.ndarray, boundary_points: np.ndarray):
    """The interfaces as loops, if they are vertex-disjoint simple closed loops off
    the boundary and the other interface edges close no loop (:func:`closes_no_loop`).

    Returns ``(edges, loop)`` -- the loop edges (point ids) and the loop number
    ``0, 1, ...`` of each -- or None when the interfaces are not of that kind.
    """
    cut = np.unique(np.sort(cut, axis=1), axis=0)
    ids, inv = np.unique(cut.reshape(-1), return_inverse=True)
    node = inv.reshape(-1, 2)
    on_boundary = np.isin(ids, boundary_points)
    comp = components(len(ids), node[:, 0], node[:, 1])
    degree = np.bincount(node.reshape(-1), minlength=len(ids))
    odd = np.bincount(comp, weights=(degree != 2) | on_boundary, minlength=len(ids))
    n_v = np.bincount(comp, minlength=len(ids))
    n_e = np.bincount(comp[node[:, 0]], minlength=len(ids))
    is_loop = (n_v > 0) & (odd == 0) & (n_e == n_v)  # connected, all degree 2: a cycle
    in_loop = is_loop[comp[node[:, 0]]]
    if not closes_no_loop(node[~in_loop], on_boundary):
        return None
    loop_roots = np.flatnonzero(is_loop)
    if len(loop_roots) > _MAX_LOOPS:
        return None
    number = np.full(len(ids), -1, dtype=np.int64)
    number[loop_roots] = np.arange(len(loop_roots))
    return ids[node[in_loop]], number[comp[node[in_loop, 0]]]


def _crossing_masks(px, py, ax, ay, bx, by, bit, point) -> np.ndarray:
    """XOR of ``bit`` over the (point, edge) pairs whose edge ``a-b`` a ray from the
    point towards +x crosses (half-open in y, exact orientation), per point.

    ``px, py`` are the points' coordinates, ``point`` the point of each pair and
    the other arrays the pair's edge."""
    x, y = px[point], py[point]
    straddle = (ay > y) != (by > y)
    up = by > ay  # orient the edge upwards: the crossing is right of the point iff
    lx, ly = np.where(up, ax, bx), np.where(up, ay, by)  # the point is left of it
    hx, hy = np.where(up, bx, ax), np.where(up, by, ay)
    keep = np.flatnonzero(straddle)
    left = orient2d_signs(lx[keep], ly[keep], hx[keep], hy[keep], x[keep], y[keep]) > 0
    keep = keep[left]
    mask = np.zeros(len(px), dtype=np.int64)
    np.bitwise_xor.at(mask, point[keep], bit[keep])
    return mask


class _LoopGrid:
    """Which loops contain a point, as a bit mask: a grid over the loops' box holds
    the answer for every grid cell no loop edge comes near (decided at its
    centre, which is far from every edge); the points in the other grid cells
    are tested exactly against the loop edges through their grid row."""

    def __init__(self, a: np.ndarray, b: np.ndarray, loop: np.ndarray) -> None:
        self.a, self.b, self.bit = a, b, np.left_shift(np.int64(1), loop.astype(np.int64))
        lo, hi = np.minimum(a, b).min(axis=0), np.maximum(a, b).max(axis=0)
        mean_edge = float(np.mean(np.hypot(*(b - a).T)))
        self.h = h = max(mean_edge, float((hi - lo).max()) / _GRID, 1e-300)
        self.origin = lo - 2 * h  # a margin of untouched cells around the loops
        self.shape = tuple(int(v) for v in np.floor((hi - self.origin) / h) + 3)
        ny, nx = self.shape[1], self.shape[0]
        # The grid cells each edge's box (widened by one cell) covers: "near".
        i0, j0 = self._index(np.minimum(a, b))
        i1, j1 = self._index(np.maximum(a, b))
        i0, j0, i1, j1 = i0 - 1, j0 - 1, i1 + 1, j1 + 1
        self.near = np.zeros((ny, nx), dtype=bool)
        edge, jj, ii = _box_cells(i0, j0, i1, j1)
        self.near[jj, ii] = True
        # Rows of edges, for the exact tests: edge e is listed in rows j0[e]..j1[e].
        rows = np.repeat(j0, j1 - j0 + 1) + _ramps(j1 - j0 + 1)
        order = np.argsort(rows, kind="stable")
        self.row_edges = np.repeat(np.arange(len(a)), j1 - j0 + 1)[order]
        self.row_start = np.searchsorted(rows[order], np.arange(ny + 1))
        self.state = self._centre_masks()

    def _index(self, p: np.ndarray):
        q = np.floor((p - self.origin) / self.h).astype(np.int64)
        return q[:, 0], q[:, 1]

    def _centre_masks(self) -> np.ndarray:
        """The mask at every grid cell's centre (meaningful where not ``near``)."""
        ny, nx = self.near.shape
        cy = self.origin[1] + (np.arange(ny) + 0.5) * self.h
        cx0 = self.origin[0] + 0.5 * self.h
        a, b = self.a, self.b
        counts = self.row_start[1:] - self.row_start[:-1]
        row = np.repeat(np.arange(ny), counts)
        e = self.row_edges
        y = cy[row]
        ay, by = a[e, 1], b[e, 1]
        hit = (ay > y) != (by > y)
        row, e, y = row[hit], e[hit], y[hit]
        ax, ay, bx, by = a[e, 0], a[e, 1], b[e, 0], b[e, 1]
        x = ax + (y - ay) * (bx - ax) / (by - ay)
        # the centres left of the crossing, columns 0 .. c-1, are toggled
        c = np.clip(np.ceil((x - cx0) / self.h), 0, nx).astype(np.int64)
        events = np.zeros((ny, nx + 1), dtype=np.int64)
        np.bitwise_xor.at(events, (row, c), self.bit[e])
        rev = np.bitwise_xor.accumulate(events[:, ::-1], axis=1)[:, ::-1]
        return rev[:, 1:]

    def exact(self, xy: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Masks of points in grid rows ``rows``, by the edges listed in those rows."""
        start, count = self.row_start[rows], self.row_start[rows + 1] - self.row_start[rows]
        point = np.repeat(np.arange(len(xy)), count)
        e = self.row_edges[np.repeat(start, count) + _ramps(count)]
        a, b = self.a[e], self.b[e]
        return _crossing_masks(
            xy[:, 0], xy[:, 1], a[:, 0], a[:, 1], b[:, 0], b[:, 1], self.bit[e], point
        )


def _ramps(count: np.ndarray) -> np.ndarray:
    """``0, 1, ..., count[k] - 1`` for every k, concatenated."""
    count = np.asarray(count, dtype=np.int64)
    total = int(count.sum())
    return np.arange(total) - np.repeat(np.cumsum(count) - count, count)


def _box_cells(i0, j0, i1, j1):
    """(box, row, column) of every grid cell of the boxes ``[i0, i1] x [j0, j1]``."""
    w, hgt = i1 - i0 + 1, j1 - j0 + 1
    box = np.repeat(np.arange(len(i0)), w * hgt)
    k = _ramps(w * hgt)
    return box, j0[box] + k // w[box], i0[box] + k % w[box]


def _loop_faces(a, b, loop, n_loops: int):
    """The grid, and the face number (``0``: inside no loop, ``k + 1``: innermost in
    loop ``k``) of each mask, as a function of masks."""
    grid = _LoopGrid(a, b, loop)
    order = np.argsort(loop, kind="stable")
    first = order[np.searchsorted(loop[order], np.arange(n_loops))]
    probe = a[first]  # a vertex of each loop: inside exactly the loops around it
    rows = np.floor((probe[:, 1] - grid.origin[1]) / grid.h).astype(np.int64)
    around = grid.exact(probe, rows)
    around &= ~grid.bit[first]  # (a loop's own vertex is on it, not inside)
    depth = np.array([bin(int(v)).count("1") for v in around])

    def face(mask: np.ndarray) -> np.ndarray:
        out = np.zeros(mask.shape, dtype=np.int32)
        for k in np.argsort(depth, kind="stable").tolist():  # outer loops first
            out[(mask >> k) & 1 == 1] = k + 1
        return out

    return grid, face


def _loops_or_none(tris, xy, cut, boundary_points, n_points: int):
    """:func:`label_regions` of a connected mesh by its loops, or None if the
    interfaces are not simple loops (then the union-find decides)."""
    if not len(cut):
        return np.zeros(len(tris), dtype=np.int32)
    loops = _simple_loops(cut, np.asarray(boundary_points, dtype=np.int64))
    if loops is None:
        return None
    edges, loop = loops
    if not len(edges):  # nothing closes a loop: one region
        return np.zeros(len(tris), dtype=np.int32)
    return _label_by_loops(tris, xy, edges, loop, n_points)


def _label_by_loops(tris, xy, a_ids, loop, n_points: int) -> np.ndarray:
    """Region ids (numbered by smallest cell) when the interfaces are simple loops."""
    m = len(tris)
    n_loops = int(loop.max()) + 1
    xy = np.asarray(xy, dtype=np.float64)[:, :2]
    grid, face = _loop_faces(xy[a_ids[:, 0]], xy[a_ids[:, 1]], loop, n_loops)
    grid.state = face(grid.state)  # faces instead of masks from here on
    vface = _grid_faces(grid, face, xy)
    vface[a_ids.reshape(-1)] = -1  # on a loop: no answer
    cell_face = vface[tris[:, 0]]
    for j in (1, 2):
        bad = np.flatnonzero(cell_face < 0)
        if not len(bad):
            break
        cell_face[bad] = vface[tris[bad, j]]
    bad = np.flatnonzero(cell_face < 0)
    if len(bad):  # every corner on a loop: the centroid, inside the cell, off the loops
        centroid = xy[tris[bad]].mean(axis=1)
        rows = np.floor((centroid[:, 1] - grid.origin[1]) / grid.h).astype(np.int64)
        inside = (rows >= 0) & (rows < grid.near.shape[0])
        masks = np.zeros(len(bad), dtype=np.int64)
        masks[inside] = grid.exact(centroid[inside], rows[inside])
        cell_face[bad] = face(masks)
    first = np.full(n_loops + 1, m, dtype=np.int64)
    scatter_min(first, cell_face, np.arange(m, dtype=np.int64))
    rank = np.empty(n_loops + 1, dtype=np.int32)
    rank[np.argsort(first, kind="stable")] = np.arange(n_loops + 1, dtype=np.int32)
    return rank[cell_face]


def _grid_faces(grid: _LoopGrid, face, xy: np.ndarray) -> np.ndarray:
    """Face number of every point of ``xy``: grid lookup, exact near the loops."""
    out = np.zeros(len(xy), dtype=np.int32)
    ny, nx = grid.near.shape
    fx = (xy[:, 0] - grid.origin[0]) / grid.h
    fy = (xy[:, 1] - grid.origin[1]) / grid.h
    box = np.flatnonzero((fx >= 0) & (fx < nx) & (fy >= 0) & (fy < ny))
    i, j = fx[box].astype(np.int64), fy[box].astype(np.int64)
    out[box] = grid.state[j, i]
    close = grid.near[j, i]
    if close.any():
        pts = box[close]
        out[pts] = face(grid.exact(xy[pts], j[close]))
    return out
