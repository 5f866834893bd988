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
    domain: tuple[np.ndarray, np.ndarray] | None = None,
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
        With ``boundary_points``, ``xy`` and no ``previous``, interfaces that
        are loops and chords are then labelled by geometry
        (:func:`.loopfaces.label_by_loops`), with no whole-mesh union-find;
        any other case takes the union-find.  The ids are the same.
    boundary_points : int array, optional
        Every boundary point of ``tris`` (for ``connected``).
    domain : tuple of ((p, 2) float array, (b, 2) int array), optional
        A polygon of the boundary, points and directed edges (for ``connected``:
        chords are closed along it).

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
        from .loopfaces import label_by_loops  # (it builds on this module)

        fast = label_by_loops(tris, xy, cut, boundary_points, domain)
        if fast is not None:
            return fast
    dirty = np.zeros(n_points, dtype=bool)
    dirty[cut.reshape(-1)] = True
    if previous is not None:
        previous = np.asarray(previous)
        mark_mixed_stars(tris, previous, dirty)
    pa, pb = _dirty_edge_pairs(tris, dirty, cut, n_points, previous)
    first = smallest_cells(tris, dirty, n_points, pa, pb)  # of each cell's region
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


def smallest_cells(
    tris: np.ndarray, dirty: np.ndarray, n_points: int, pa: np.ndarray, pb: np.ndarray
) -> np.ndarray:
    """The smallest cell of each cell's component: cells are joined through every
    corner that is not ``dirty`` and across the cell pairs ``pa[i] - pb[i]``.

    Sound where every clean vertex is an interior vertex of a conforming mesh (its
    cells one closed fan) touching no interface; the caller marks the rest dirty
    and lists the pairs across the non-interface edges between two dirty vertices.

    Examples
    --------
    Two triangles of a square sharing the diagonal 0-2, all corners dirty:

    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> dirty = np.ones(4, dtype=bool)
    >>> smallest_cells(tris, dirty, 4, np.array([0]), np.array([1])).tolist()
    [0, 0]
    >>> smallest_cells(tris, dirty, 4, np.zeros(0, int), np.zeros(0, int)).tolist()
    [0, 1]
    """
    m = len(tris)
    node, n_nodes, a, b = _cell_nodes(tris, dirty, n_points)
    root = components(n_nodes, np.concatenate([a, node[pa]]), np.concatenate([b, node[pb]]))
    comp = root[node]
    first = np.full(n_nodes, m, dtype=np.int64)
    scatter_min(first, comp, np.arange(m, dtype=np.int64))
    return first[comp]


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


def mark_mixed_stars(tris: np.ndarray, previous: np.ndarray, dirty: np.ndarray) -> None:
    """Mark (in ``dirty``, in place) the vertices whose cells carry more than one
    ``previous`` id.

    Examples
    --------
    >>> dirty = np.zeros(4, dtype=bool)
    >>> mark_mixed_stars(np.array([[0, 1, 2], [0, 2, 3]]), np.array([1, 2]), dirty)
    >>> dirty.tolist()
    [True, False, True, False]
    """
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
