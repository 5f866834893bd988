"""Validation of the input mesh: refuse what the engine cannot handle.

All checks are vectorised passes over the arrays (the cell checks are the
chunked pass of :mod:`.measure`); each failure raises
:class:`InvalidMeshError` with the offending cell or point named.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidMeshError
from .measure import measure_mesh
from .predicates import orient2d_array


def planar_coordinates(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Return the (n, 2) xy coordinates and the plane's z value.

    The mesh must lie in one plane z = const (to a tolerance relative to its
    extent); points must be finite.

    Examples
    --------
    >>> xy, z = planar_coordinates(np.array([[0.0, 0, 1], [1, 0, 1], [0, 1, 1]]))
    >>> xy.shape, z
    ((3, 2), 1.0)
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        msg = f"points must be an (n, 2) or (n, 3) array, got shape {pts.shape}"
        raise InvalidMeshError(msg)
    if len(pts) == 0:
        raise InvalidMeshError("the mesh is empty: it has no points")
    # Two reductions over the points decide everything; the slow searches for
    # the offending point run only when there is one (nan propagates in min/max).
    lo, hi = _column_extremes(pts)
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
        msg = f"point {int(bad[0])} has a non-finite coordinate {pts[bad[0]].tolist()}"
        raise InvalidMeshError(msg)
    xy = pts[:, :2]
    if pts.shape[1] == 2:
        return xy, 0.0
    z0 = float(pts[0, 2])
    extent = float(np.max(hi[:2] - lo[:2])) if len(xy) > 1 else 1.0
    if max(hi[2] - z0, z0 - lo[2]) > 1e-9 * max(extent, abs(z0), 1e-300):
        z = pts[:, 2]
        far = int(np.argmax(np.abs(z - z0)))
        msg = (
            f"the mesh is not planar in z: point {far} has z = {float(z[far])!r} but point 0 has "
            f"z = {z0!r}; only meshes in a plane z = const are supported"
        )
        raise InvalidMeshError(msg)
    return xy, z0


def _column_extremes(pts: np.ndarray, block: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """Per-column min and max of (n, d) points, one pass over the memory each.

    numpy reduces ``axis=0`` of an (n, 3) array slowly (a short inner loop
    per row) and a strided column at a third of the memory speed; viewed as
    rows of ``block`` points, ``axis=0`` runs along long contiguous rows.
    """
    d = pts.shape[1]
    k = (len(pts) // block) * block
    if not k or not pts.flags.c_contiguous:
        return pts.min(axis=0), pts.max(axis=0)
    body = pts[:k].reshape(-1, block * d)
    lo = np.minimum.reduce(body, axis=0).reshape(block, d).min(axis=0)
    hi = np.maximum.reduce(body, axis=0).reshape(block, d).max(axis=0)
    if k < len(pts):
        lo = np.minimum(lo, pts[k:].min(axis=0))
        hi = np.maximum(hi, pts[k:].max(axis=0))
    return lo, hi


def check_triangles(xy: np.ndarray, tris: np.ndarray) -> int:
    """Check indices and orientation; return +1 (CCW) or -1 (all CW).

    A mesh whose triangles are all clockwise is accepted (the engine works on
    the reversed triangles and reverses its new cells back); mixed
    orientation, zero-area cells and bad indices are refused.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> check_triangles(xy, np.array([[0, 1, 2]])), check_triangles(xy, np.array([[0, 2, 1]]))
    (1, -1)
    """
    return measure_mesh(xy, tris, min_angle=False, length_scale=False).orientation


# ---------------------------------------------------------------- conformity
def check_conforming(xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Check that counter-clockwise triangles form a conforming manifold mesh.

    One sort of the edge keys decides the topology: every edge must be used
    by one cell (a boundary edge) or by two cells on opposite sides.  The
    boundary -- usually a tiny fraction of the edges -- must then be closed
    loops that meet nowhere: a vertex on two loops (a pinch), two points at
    the same coordinates (a crack between cells that share no edge), a vertex
    lying on a boundary edge (a T-junction), crossing boundary edges
    (overlapping cells) and loops nested as no single cover of the plane
    nests them (a part of the mesh lying inside another) are all refused.

    Parameters
    ----------
    xy : (n, 2) float array
    tris : (m, 3) int array
        Triangles, all counter-clockwise (see :func:`check_triangles`).

    Returns
    -------
    (k, 2) int64 array
        The directed boundary edges: the domain lies on their left.

    Raises
    ------
    InvalidMeshError
        Naming the offending edge, cells or points.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> check_conforming(xy, np.array([[0, 1, 2], [0, 2, 3]])).tolist()
    [[0, 1], [1, 2], [2, 3], [3, 0]]
    >>> check_conforming(np.vstack([xy, xy[2]]), np.array([[0, 1, 2], [0, 4, 3]]))
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidMeshError: points 2 and 4 are both at (1.0, 1.0) ...
    """
    t = np.asarray(tris, dtype=np.int64)
    return boundary_from_keys(xy, t, edge_keys(t, len(xy)))


def boundary_from_keys(
    xy: np.ndarray, tris: np.ndarray, key: np.ndarray, chunk: int = 0, crack_faces=None
):
    """:func:`check_conforming` once the :func:`edge_keys` of ``tris`` are made.

    ``key`` is sorted in place.  The sort is one numpy call that releases the
    GIL, so this runs well on a second core while the caller's thread measures
    the cells; ``chunk`` (keys per numpy call in the pass after the sort)
    then should be large, since every call hands the GIL over between the
    threads (the default suits a single thread: the chunks stay in cache).

    ``crack_faces`` ((k, 2) point ids, optional) are the recorded faces of
    cracks (an earlier run with ``crack=True``): their points may coincide
    and the two faces of a crack may lie on each other, which is otherwise
    refused.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> boundary_from_keys(xy, tris, edge_keys(tris, 4)).tolist()
    [[0, 1], [1, 2], [2, 3], [3, 0]]
    """
    xy = np.asarray(xy, dtype=np.float64)
    t = np.asarray(tris, dtype=np.int64)
    n = len(xy)
    key.sort()
    single = _single_keys(key, chunk or _CHUNK)
    if single is None:  # an edge used twice in one direction (the slow path: failures only)
        twice = key[1:] == key[:-1]
        _raise_same_side(xy, t, int(key[int(np.argmax(twice))]), n)
    key = key[single]
    flipped = (key & 1).astype(bool)  # org > dst: the edge runs from the larger id
    key >>= 1
    a, b = np.divmod(key, n)
    edges = np.column_stack([np.where(flipped, b, a), np.where(flipped, a, b)])
    if len(edges):
        _check_boundary_loops(xy, edges, _Cracks(crack_faces, n))
    # Sorted by origin, then destination: a deterministic order for callers.
    return edges[np.lexsort((edges[:, 1], edges[:, 0]))]


_CHUNK = 1 << 15  # cells (or keys) per chunk: the temporaries stay in the CPU caches


def _single_keys(key: np.ndarray, chunk: int = _CHUNK) -> np.ndarray | None:
    """Mask of the sorted keys whose edge has no twin; None if a key repeats.

    Neighbouring keys equal: an edge used twice in one direction; differing
    only in the direction bit: an interior edge.  One XOR per pair of
    neighbours decides both, chunk by chunk (no mesh-sized temporary).
    """
    single = np.ones(len(key), dtype=bool)
    for lo in range(0, len(key) - 1, chunk):
        hi = min(lo + chunk, len(key) - 1)
        x = np.bitwise_xor(key[lo + 1 : hi + 1], key[lo:hi])
        if not x.all():
            return None
        same = x == 1
        single[lo + 1 : hi + 1] &= ~same
        single[lo:hi] &= ~same
    return single


def edge_keys(t: np.ndarray, n: int, chunk: int = 0) -> np.ndarray:
    """``(min * n + max) * 2 + (org > dst)`` for every edge of every cell.

    Written column by column into one array: the two uses of an interior
    edge get the same key but for the direction bit.  The cells are taken in
    cache-sized chunks: memory traffic, not arithmetic, is what this costs.
    Ids out of range give meaningless keys, not an error (the cell pass of
    :mod:`.measure` names the cell).  ``chunk`` (cells per block, default:
    cache-sized) should be large on a second core, as in :func:`boundary_from_keys`.

    Examples
    --------
    >>> edge_keys(np.array([[0, 1, 2]]), 3).tolist()  # edges 0-1, 1-2, 2-0
    [2, 10, 5]
    """
    if n >= 1 << 31:  # pragma: no cover - the key would overflow
        msg = f"meshes of more than 2**31 points are not supported, got {n}"
        raise InvalidMeshError(msg)
    m = len(t)
    key = np.empty(3 * m, dtype=np.int64)
    two_n = np.int64(2 * n)
    chunk = chunk or _CHUNK
    for lo in range(0, m, chunk):
        c = t[lo : lo + chunk]
        k = len(c)
        for j in range(3):
            u, w = c[:, j], c[:, (j + 1) % 3]
            out = key[j * m + lo : j * m + lo + k]
            hi = np.maximum(u, w)
            np.multiply(np.minimum(u, w), two_n, out=out)
            out += hi
            out += hi
            out += np.greater(u, w)
    return key


def _cells_with_edge(t: np.ndarray, a: int, b: int) -> np.ndarray:
    return np.flatnonzero((t == a).any(axis=1) & (t == b).any(axis=1))


def _raise_same_side(xy, t, key: int, n: int) -> None:
    """Two cells use an edge in the same direction: a non-manifold edge or a fold."""
    a, b = divmod(key >> 1, n)
    cells = _cells_with_edge(t, a, b)
    if len(cells) >= 3:
        msg = (
            f"edge ({a}, {b}) is shared by {len(cells)} cells {cells[:6].tolist()}: the mesh is "
            "non-manifold (an edge may be used by at most two cells)"
        )
    else:
        msg = (
            f"cells {cells.tolist()} lie on the same side of their common edge ({a}, {b}): "
            "they overlap (the mesh folds over itself)"
        )
    raise InvalidMeshError(msg)


class _Cracks:
    """The recorded crack faces (point pairs) that the boundary checks admit."""

    def __init__(self, faces, n: int) -> None:
        f = np.zeros((0, 2), dtype=np.int64) if faces is None else np.asarray(faces, np.int64)
        f = f.reshape(-1, 2)
        f = f[((f >= 0) & (f < n)).all(axis=1)]
        self.n = n
        self.vertices = np.unique(f)
        s = np.sort(f, axis=1)
        self.keys = np.unique(s[:, 0] * n + s[:, 1])

    def __bool__(self) -> bool:
        return bool(len(self.keys))

    def is_vertex(self, ids: np.ndarray) -> np.ndarray:
        return np.isin(ids, self.vertices)

    def is_face(self, edges: np.ndarray) -> np.ndarray:
        s = np.sort(edges, axis=1)
        return np.isin(s[:, 0] * self.n + s[:, 1], self.keys)


_NO_CRACKS = _Cracks(None, 0)


def _check_boundary_loops(xy: np.ndarray, edges: np.ndarray, cracks: _Cracks = _NO_CRACKS):
    """Boundary edges must form disjoint simple loops (exact tests); the two
    faces of a recorded crack may lie on each other."""
    _check_duplicate_points(xy, np.unique(edges), cracks)
    _check_touching(xy, edges, cracks)
    org, cnt = np.unique(edges[:, 0], return_counts=True)
    if (cnt > 1).any():
        v = int(org[np.argmax(cnt > 1)])
        msg = (
            f"point {v} {_fmt(xy[v])} joins {int(cnt.max())} separate fans of cells (the "
            "boundary passes through it twice): the mesh is non-manifold there"
        )
        raise InvalidMeshError(msg)
    _check_nesting(xy, edges, cracks)


def _check_nesting(xy: np.ndarray, edges: np.ndarray, cracks: _Cracks = _NO_CRACKS) -> None:
    """The boundary loops must nest as the boundary of one cover of the plane.

    Disjoint simple loops do not yet make a valid domain: a part of the mesh
    lying inside another, with no hole there, covers that region twice (the
    cells overlap although no boundary edges cross).  A loop enclosed by an
    even number of other loops bounds the domain from outside, and one
    enclosed by an odd number bounds a hole; with the domain on a fixed side
    of every directed edge, the first kind turns one way and the second the
    other.  So ``sign(area) * (-1) ** (number of loops around it)`` must be
    the same for every loop.  The count is the parity of the crossings of a
    ray from one vertex of the loop with the other loops (exact tests).  A
    crack's points lie on other loops, so the ray starts at a vertex of the
    loop that is none (a loop of crack faces alone is not tested).
    """
    first, loop = _loops(edges)
    n_loops = len(first)
    if n_loops < 2:
        return
    query = first
    testable = np.ones(n_loops, dtype=bool)
    if cracks:
        k = len(edges)
        cand = np.where(cracks.is_vertex(edges[:, 0]), k, np.arange(k))
        query = np.full(n_loops, k, dtype=np.int64)
        np.minimum.at(query, loop, cand)
        testable = query < k
        query = np.where(testable, query, first)
    a, b = xy[edges[:, 0], :2], xy[edges[:, 1], :2]
    origin = a[first[loop]]  # shoelace about a point of the loop: less cancellation
    u, w = a - origin, b - origin
    terms = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    area2 = np.bincount(loop, weights=terms, minlength=n_loops)
    scale = np.bincount(loop, weights=np.abs(terms), minlength=n_loops)
    sure = (np.abs(area2) > 1e-12 * scale) & testable  # the sign is certain
    parity = _crossings_of_others(a, b, loop, a[query]) % 2
    side = np.where(area2 > 0, 1, -1) * np.where(parity == 1, -1, 1)
    if not sure.any() or np.all(side[sure] == side[sure][0]):
        return
    # The loops of the minority kind are the ones inside another part of the mesh.
    kind = side[sure]
    minority = 1 if np.count_nonzero(kind == 1) < np.count_nonzero(kind == -1) else -1
    bad = int(np.flatnonzero(sure & (side == minority))[0])
    v = int(edges[query[bad], 0])
    msg = (
        f"cells overlap: the boundary through point {v} {_fmt(xy[v])} lies inside another "
        "part of the mesh without bounding a hole of it, so two parts cover the same region "
        "(no boundary edges cross, but the mesh is a double cover there)"
    )
    raise InvalidMeshError(msg)


def _loops(edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(an edge of each loop, the loop number 0, 1, ... of each edge) of
    directed boundary edges.

    Each boundary vertex starts exactly one edge (checked before), so
    following the edges is a permutation of closed loops; pointer doubling
    labels each edge with the smallest edge index of its loop.
    """
    k = len(edges)
    order = np.argsort(edges[:, 0], kind="stable")
    nxt = order[np.searchsorted(edges[order, 0], edges[:, 1])]  # the edge after each
    label = np.arange(k)
    step = nxt
    span = 1
    while span < k:
        label = np.minimum(label, label[step])
        step = step[step]
        span *= 2
    first, loop = np.unique(label, return_inverse=True)
    return first, loop.reshape(-1)


def _crossings_of_others(a, b, loop, q) -> np.ndarray:
    """For each loop i, how often a ray from ``q[i]`` towards +x crosses the
    edges ``a -> b`` of the other loops (half-open in y, exact)."""
    lo_e, hi_e = np.minimum(a, b), np.maximum(a, b)
    far = float(np.max(hi_e[:, 0]))
    ray_hi = np.column_stack([np.maximum(q[:, 0], far), q[:, 1]])
    i, j = box_pairs(q, ray_hi, lo_e, hi_e)
    keep = loop[j] != i
    i, j = i[keep], j[keep]
    qi, aj, bj = q[i], a[j], b[j]
    spans = (aj[:, 1] > qi[:, 1]) != (bj[:, 1] > qi[:, 1])
    o = orient2d_array(aj, bj, qi)
    up = bj[:, 1] > aj[:, 1]
    right = np.where(up, o > 0, o < 0)  # the edge passes on the ray's side of q
    return np.bincount(i[spans & right], minlength=len(q))


def _check_touching(xy: np.ndarray, edges: np.ndarray, cracks: _Cracks = _NO_CRACKS) -> None:
    """Boundary edges may meet only at a shared end point (exact tests); the two
    faces of a recorded crack lie on each other (the same two places)."""
    p, q = xy[edges[:, 0]], xy[edges[:, 1]]
    blo, bhi = np.minimum(p, q), np.maximum(p, q)
    i, j = box_pairs(blo, bhi)
    # Only edges whose closed boxes overlap can meet (exact comparisons).
    hit = (np.maximum(blo[i], blo[j]) <= np.minimum(bhi[i], bhi[j])).all(axis=1)
    i, j = i[hit], j[hit]
    ea, eb = edges[i], edges[j]
    shared = (ea[:, :, None] == eb[:, None, :]).any(axis=(1, 2))
    # Edges sharing a vertex meet there; they are wrong only if they also run
    # along each other from it (the boundary folds back onto itself).
    k = np.flatnonzero(shared)
    back = k[_fold_back(p[i[k]], q[i[k]], p[j[k]], q[j[k]], ea[k], eb[k])]
    k = np.flatnonzero(~shared)
    o1 = orient2d_array(p[i[k]], q[i[k]], p[j[k]]).astype(np.int64)
    o2 = orient2d_array(p[i[k]], q[i[k]], q[j[k]]).astype(np.int64)
    o3 = orient2d_array(p[j[k]], q[j[k]], p[i[k]]).astype(np.int64)
    o4 = orient2d_array(p[j[k]], q[j[k]], q[i[k]]).astype(np.int64)
    # With overlapping boxes, collinear segments do meet; others when they straddle.
    touch = k[((o1 * o2 <= 0) & (o3 * o4 <= 0)) | ((o1 == 0) & (o2 == 0))]
    bad = np.concatenate([touch, back])
    if len(bad) and cracks:
        bad = bad[~_crack_pair(p, q, edges, i[bad], j[bad], cracks)]
    if len(bad):
        r = int(bad.min())
        _raise_touching(xy, edges[i[r]], edges[j[r]])


def _fmt(p) -> str:
    return f"({float(p[0])!r}, {float(p[1])!r})"


def _crack_pair(p, q, edges, i, j, cracks: _Cracks) -> np.ndarray:
    """Whether boundary edges i and j meet only as a crack's faces may: both
    recorded faces between the same two places (in either direction), or
    meeting at one place only, where a point of each is a crack point (the
    two copies of a crack vertex, each in its own fan)."""
    both = cracks.is_face(edges[i]) & cracks.is_face(edges[j])
    same = (p[i] == p[j]).all(axis=1) & (q[i] == q[j]).all(axis=1)
    swapped = (p[i] == q[j]).all(axis=1) & (q[i] == p[j]).all(axis=1)
    ok = both & (same | swapped)
    ends_i, ends_j = (p[i], q[i]), (p[j], q[j])
    ids_i, ids_j = (edges[i, 0], edges[i, 1]), (edges[j, 0], edges[j, 1])
    collinear = (orient2d_array(p[i], q[i], p[j]) == 0) & (orient2d_array(p[i], q[i], q[j]) == 0)
    for a in range(2):
        for b in range(2):
            at = (ends_i[a] == ends_j[b]).all(axis=1)
            at &= cracks.is_vertex(ids_i[a]) & cracks.is_vertex(ids_j[b])
            # From the place they share, collinear edges must run apart.
            di = ends_i[1 - a] - ends_i[a]
            dj = ends_j[1 - b] - ends_j[b]
            apart = (di * dj).sum(axis=1) < 0
            ok |= at & (~collinear | apart)
    return ok


def _check_duplicate_points(xy: np.ndarray, ids: np.ndarray, cracks: _Cracks = _NO_CRACKS):
    """Two boundary points at the same place: cells on either side share no edge
    (unless both are points of a recorded crack)."""
    order = np.lexsort((xy[ids, 1], xy[ids, 0]))
    p = xy[ids[order]]
    same = np.flatnonzero((p[1:] == p[:-1]).all(axis=1))
    if len(same) and cracks:
        crack = cracks.is_vertex(ids[order])
        same = same[~(crack[same] & crack[same + 1])]
    if len(same):
        u, w = sorted((int(ids[order[same[0]]]), int(ids[order[same[0] + 1]])))
        msg = (
            f"points {u} and {w} are both at {_fmt(xy[u])} and both used by cells, which "
            "therefore share no edge there (a crack in the mesh); merge duplicate points "
            "first: in ParaView the Clean to Grid filter (a .pvtu read by one process repeats "
            "the points its pieces share), in PyVista clean()"
        )
        raise InvalidMeshError(msg)


def _fold_back(pi, qi, pj, qj, ea, eb) -> np.ndarray:
    """For edges sharing a vertex: do they run along each other from it?"""
    # Direction of each edge away from the shared vertex.
    s_org = (ea[:, :1] == eb).any(axis=1)  # the shared vertex is edge i's origin
    di = np.where(s_org[:, None], qi - pi, pi - qi)
    j_org = (eb[:, :1] == ea).any(axis=1)
    dj = np.where(j_org[:, None], qj - pj, pj - qj)
    ahead = np.flatnonzero((di * dj).sum(axis=1) > 0)  # less than 90 degrees apart
    out = np.zeros(len(pi), dtype=bool)
    if len(ahead):
        tip = np.where(j_org[ahead, None], qj[ahead], pj[ahead])  # j's far end
        out[ahead] = orient2d_array(pi[ahead], qi[ahead], tip) == 0
    return out


def _raise_touching(xy, e: np.ndarray, f: np.ndarray) -> None:
    """The message for two boundary edges that meet where they should not."""
    ends = [int(v) for v in e] + [int(v) for v in f]
    for v, (a, b) in ((ends[0], f), (ends[1], f), (ends[2], e), (ends[3], e)):
        if v in (a, b):
            continue
        o = orient2d_array(xy[[a]], xy[[b]], xy[[v]])[0]
        lo, hi = np.minimum(xy[a], xy[b]), np.maximum(xy[a], xy[b])
        if o == 0 and (lo <= xy[v]).all() and (xy[v] <= hi).all():
            msg = (
                f"point {v} {_fmt(xy[v])} lies on the boundary edge ({a}, {b}) "
                "without being one of its ends: the mesh is not conforming there (a "
                "T-junction, or duplicate points along a seam)"
            )
            raise InvalidMeshError(msg)
    msg = (
        f"boundary edges ({ends[0]}, {ends[1]}) and ({ends[2]}, {ends[3]}) cross: cells of the "
        "mesh overlap"
    )
    raise InvalidMeshError(msg)


def box_pairs(lo, hi, lo2=None, hi2=None, max_entries: int = 1 << 22):
    """Pairs of axis-aligned boxes that may overlap, found through a uniform grid.

    With one set of boxes, the pairs ``i < j`` of boxes that share a grid
    cell; with two sets, the pairs ``(i, j)`` of a box of the first and one
    of the second that do.  Every overlapping pair is found (and some others
    that only share a cell); each pair once.

    Parameters
    ----------
    lo, hi : (k, 2) float arrays
        Corners of the boxes.
    lo2, hi2 : (l, 2) float arrays, optional
        A second set of boxes.
    max_entries : int
        Bound on the grid entries: the cells grow until the boxes fit.

    Returns
    -------
    (i, j) : two int64 arrays

    Examples
    --------
    >>> lo = np.array([[0.0, 0.0], [0.5, 0.5], [5.0, 5.0]])
    >>> i, j = box_pairs(lo, lo + 1.0)
    >>> list(zip(i.tolist(), j.tolist()))
    [(0, 1)]
    """
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    two = lo2 is not None
    lo2 = lo if not two else np.asarray(lo2, dtype=np.float64)
    hi2 = hi if not two else np.asarray(hi2, dtype=np.float64)
    empty = np.zeros(0, dtype=np.int64)
    if len(lo) == 0 or len(lo2) == 0:
        return empty, empty
    origin = np.minimum(lo.min(axis=0), lo2.min(axis=0))
    extent = float(np.max(np.maximum(hi.max(axis=0), hi2.max(axis=0)) - origin))
    sizes = np.concatenate([np.max(hi - lo, axis=1), np.max(hi2 - lo2, axis=1)])
    size = max(2.0 * float(np.median(sizes)), extent / 2048.0, 1e-300)
    for _ in range(64):  # count the entries before making them
        count = _grid_count(lo, hi, origin, size) + (
            _grid_count(lo2, hi2, origin, size) if two else 0
        )
        if count <= max_entries:
            break
        size *= 2.0
    ea, ca = _grid_cells(lo, hi, origin, size)
    eb, cb = (ea, ca) if not two else _grid_cells(lo2, hi2, origin, size)
    oa, ob = np.argsort(ca, kind="stable"), np.argsort(cb, kind="stable")
    ea, ca, eb, cb = ea[oa], ca[oa], eb[ob], cb[ob]
    first = np.searchsorted(cb, ca, side="left")
    count = np.searchsorted(cb, ca, side="right") - first
    i = np.repeat(ea, count)
    j = eb[np.repeat(first - np.cumsum(count) + count, count) + np.arange(int(count.sum()))]
    if not two:
        keep = i < j
        i, j = i[keep], j[keep]
    pair = np.unique(i * len(lo2) + j)
    return pair // len(lo2), pair % len(lo2)


def _grid_count(lo, hi, origin, size) -> int:
    """How many grid cells the boxes overlap, in all."""
    w = np.floor((hi - origin) / size) - np.floor((lo - origin) / size) + 1.0
    return int(np.sum(w[:, 0] * w[:, 1]))


def _grid_cells(lo, hi, origin, size) -> tuple[np.ndarray, np.ndarray]:
    """(box, cell key) for every grid cell each box overlaps."""
    i0 = np.floor((lo - origin) / size).astype(np.int64)
    i1 = np.floor((hi - origin) / size).astype(np.int64)
    w = i1 - i0 + 1
    cnt = w[:, 0] * w[:, 1]
    box = np.repeat(np.arange(len(lo)), cnt)
    r = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    cx = i0[box, 0] + r % w[box, 0]
    cy = i0[box, 1] + r // w[box, 0]
    return box, cy * (1 << 32) + cx
