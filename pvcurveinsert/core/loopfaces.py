"""``Region`` by geometry: the faces cut out by loops and chords, without a whole-mesh pass.

When the mesh is one piece, carries no earlier ids, and the interfaces are
vertex-disjoint *loops* (simple closed chains off the boundary) and *chords*
(simple chains of two or more edges whose two ends, and only those, are on
one boundary loop), plus curves that close no loop, every interface
separates the domain in two, and the regions are the faces of those curves.
Each face is edge connected: the input has no pinched vertex (the mesh
check), the interfaces touch neither each other nor, but for a chord's two
ends, the boundary, and a curve that closes no loop splits nothing.

A chord is closed into a loop along the boundary (from one end to the
other, on the *input* boundary, which is the output's as a point set); a
cell's side of each closed curve is then a point-in-polygon parity.  With a
reference point ``r`` (the centroid of cell 0), bit ``k`` of a cell's mask
says "curve ``k`` separates the cell from ``r``".  The faces form a tree
rooted at ``r``'s face, so the curves separating a face from ``r`` are
nested, and the face is named by the deepest of them (``0``: ``r``'s face).

The parities are looked up in a grid over the curves' box for the points of
grid cells no curve edge comes near (decided once at the cell's centre, far
from every edge), and decided exactly for the others (orientation of the
edges through the point's grid row).  A cell takes the face of a corner that
is on no curve and not on the boundary, or of its centroid if it has none.
The whole-mesh work is a few vectorised passes: a lookup per point, a
gather per cell, the smallest cell of each face.
"""

from __future__ import annotations

import numpy as np

from .predicates import orient2d_signs
from .regions import closes_no_loop, components, scatter_min

_MAX_CURVES = 62  # one bit of an int64 mask per closed curve
_GRID = 1024  # grid cells along the longer side of the curves' box, at most


def label_by_loops(tris, xy, cut, boundary_points, domain) -> np.ndarray | None:
    """Region ids numbered by smallest cell (as :func:`.regions.label_regions`
    without ``previous``) of a connected mesh, or None if the interfaces are
    not loops and chords (see the module doc): then the union-find decides.

    Parameters
    ----------
    tris : (m, 3) int array
        The cells.
    xy : (n, 2) float array
        Their points.
    cut : (k, 2) int array
        The interface edges.
    boundary_points : int array
        Every boundary point of ``tris``.
    domain : tuple of ((p, 2) float array, (b, 2) int array), optional
        A polygon of the boundary (points, directed edges; the input mesh's),
        needed to close chords.

    Examples
    --------
    Four cells of a square around its centre 4, cut along the chord 0-4-2:

    >>> xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
    >>> tris = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> square = (xy, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    >>> label_by_loops(tris, xy, np.array([[0, 4], [4, 2]]), np.arange(4), square).tolist()
    [0, 0, 1, 1]
    """
    tris = np.asarray(tris, dtype=np.int64)
    xy = np.asarray(xy, dtype=np.float64)[:, :2]
    cut = np.asarray(cut, dtype=np.int64).reshape(-1, 2)
    boundary_points = np.asarray(boundary_points, dtype=np.int64)
    if not len(cut):
        return np.zeros(len(tris), dtype=np.int32)
    curves = _split_interfaces(cut, boundary_points)
    if curves is None:
        return None
    loop_edges, chords = curves
    if len(loop_edges) + len(chords) > _MAX_CURVES:
        return None
    a, b, curve, probes = [], [], [], []
    for k, edges in enumerate(loop_edges):
        a.append(xy[edges[:, 0]])
        b.append(xy[edges[:, 1]])
        curve.append(np.full(len(edges), k))
        probes.append(xy[edges[0, 0]])
    for k, (path, inner) in enumerate(chords, start=len(loop_edges)):
        closed = _close_chord(xy[path], domain)
        if closed is None:
            return None
        a.append(closed[:-1])
        b.append(closed[1:])
        curve.append(np.full(len(closed) - 1, k))
        probes.append(xy[inner])
    if not a:  # nothing closes: one region
        return np.zeros(len(tris), dtype=np.int32)
    grid = _CurveGrid(np.concatenate(a), np.concatenate(b), np.concatenate(curve))
    on = np.concatenate([cut.reshape(-1), boundary_points])
    return _number(tris, xy, grid, np.array(probes), on, len(a))


def _split_interfaces(cut: np.ndarray, boundary_points: np.ndarray):
    """The interface edges as loops (a list of their edges, point ids) and
    chords (a list of (path point ids, an inner point)); None if some
    interfaces are neither and close a loop, or a chord has one edge."""
    cut = np.unique(np.sort(cut, axis=1), axis=0)
    ids, inv = np.unique(cut.reshape(-1), return_inverse=True)
    node = inv.reshape(-1, 2)
    n = len(ids)
    on_boundary = np.isin(ids, boundary_points)
    comp = components(n, node[:, 0], node[:, 1])
    degree = np.bincount(node.reshape(-1), minlength=n)
    n_v = np.bincount(comp, minlength=n)
    n_e = np.bincount(comp[node[:, 0]], minlength=n)
    not2 = np.bincount(comp, weights=degree != 2, minlength=n)
    over2 = np.bincount(comp, weights=degree > 2, minlength=n)
    on_b = np.bincount(comp, weights=on_boundary, minlength=n)
    ends_on_b = np.bincount(comp, weights=(degree == 1) & on_boundary, minlength=n)
    is_loop = (n_v > 0) & (not2 == 0) & (on_b == 0) & (n_e == n_v)
    # a path (a tree of degree <= 2) whose two ends, and nothing else, are on the boundary
    is_chord = (n_v > 2) & (n_e == n_v - 1) & (over2 == 0) & (on_b == 2) & (ends_on_b == 2)
    edge_comp = comp[node[:, 0]]
    rest = ~(is_loop | is_chord)[edge_comp]
    if not closes_no_loop(node[rest], on_boundary):
        return None
    loops = [ids[node[edge_comp == c]] for c in np.flatnonzero(is_loop)]
    chords = []
    for c in np.flatnonzero(is_chord):
        path = _walk(node[edge_comp == c], degree)
        chords.append((ids[path], ids[path[1]]))
    return loops, chords


def _walk(edges: np.ndarray, degree: np.ndarray) -> np.ndarray:
    """The vertices of a simple path given by its edges, end to end (band-sized)."""
    nbrs: dict[int, list[int]] = {}
    for u, w in edges.tolist():
        nbrs.setdefault(u, []).append(w)
        nbrs.setdefault(w, []).append(u)
    start = next(v for v in nbrs if degree[v] == 1)
    path, prev = [start], -1
    while len(path) <= len(edges):
        nxt = [w for w in nbrs[path[-1]] if w != prev]
        prev = path[-1]
        path.append(nxt[0])
    return np.array(path, dtype=np.int64)


def _close_chord(path_xy: np.ndarray, domain):
    """The chord's points followed by the boundary from its last end back to its
    first: a closed polyline (first point repeated at the end); None if the ends
    are not on one boundary loop of ``domain``."""
    if domain is None:
        return None
    pts, edges = domain
    pts = np.asarray(pts, dtype=np.float64)[:, :2]
    edges = np.asarray(edges, dtype=np.int64)
    loop, pos, length, order, start = _ranked_loops(edges)
    e_p, e_q = _nearest_edge(pts, edges, path_xy[0]), _nearest_edge(pts, edges, path_xy[-1])
    if e_p is None or e_q is None or loop[e_p] != loop[e_q]:
        return None
    size = length[e_q]
    steps = (pos[e_p] - pos[e_q]) % size  # boundary edges from q's edge forward to p's
    if steps == 0:  # one edge: p ahead of q on it, or once around
        d = pts[edges[e_q, 1]] - pts[edges[e_q, 0]]
        steps = 0 if np.dot(path_xy[0] - path_xy[-1], d) > 0 else size
    k = (pos[e_q] + 1 + np.arange(steps)) % size
    arc = pts[edges[order[start[loop[e_q]] + k], 0]]  # the starts of the edges after q's
    return np.vstack([path_xy, arc, path_xy[:1]])


def _ranked_loops(edges: np.ndarray):
    """Per boundary edge: its loop, its position along it and the loop's length;
    and the edges sorted by (loop, position) with each loop's start in that list."""
    k = len(edges)
    order = np.argsort(edges[:, 0], kind="stable")
    nxt = order[np.searchsorted(edges[order, 0], edges[:, 1])]
    head = np.arange(k)
    step = nxt.copy()
    for _ in range(max(int(k).bit_length(), 1)):  # smallest edge of each loop
        head = np.minimum(head, head[step])
        step = step[step]
    # distance to the loop's head along nxt, by pointer doubling on the opened cycle
    succ = np.where(nxt == head, np.arange(k), nxt)
    dist = (succ != np.arange(k)).astype(np.int64)
    for _ in range(max(int(k).bit_length(), 1)):
        dist = dist + dist[succ]
        succ = succ[succ]
    _, loop, length = np.unique(head, return_inverse=True, return_counts=True)
    loop = loop.reshape(-1)
    length = length[loop]
    pos = length - 1 - dist
    by = np.lexsort((pos, loop))
    start = np.searchsorted(loop[by], np.arange(loop.max() + 1))
    return loop, pos, length, by, start


def _nearest_edge(pts, edges, p):
    """The boundary edge nearest to ``p``, if ``p`` is on it (to rounding)."""
    a, b = pts[edges[:, 0]], pts[edges[:, 1]]
    d = b - a
    along = np.einsum("ij,ij->i", p - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    t = np.clip(along, 0.0, 1.0)
    gap = np.hypot(*(a + t[:, None] * d - p).T)
    e = int(np.argmin(gap))
    scale = float(np.abs(a).max()) + float(np.hypot(*d[e]))
    return e if gap[e] <= 1e-9 * scale else None


class _CurveGrid:
    """Which closed curves a point is inside (parity), as a bit mask: a grid over
    the curves' box holds the answer for every grid cell no curve edge comes
    near (decided at its centre); points in the other grid cells are tested
    exactly against the edges through their grid row."""

    def __init__(self, a: np.ndarray, b: np.ndarray, curve: np.ndarray) -> None:
        self.a, self.b = a, b
        self.bit = np.left_shift(np.int64(1), curve.astype(np.int64))
        lo, hi = np.minimum(a, b).min(axis=0), np.maximum(a, b).max(axis=0)
        mean_edge = float(np.mean(np.hypot(*(b - a).T)))
        self.h = h = max(mean_edge, float((hi - lo).max()) / _GRID, 1e-300)
        # A margin of far cells around the curves: the first and last row and column
        # are never near (an edge's cells are at least two in), so a point outside the
        # grid may be clamped into them (see lookup).
        self.origin = lo - 3 * h
        nx, ny = (int(v) for v in np.floor((hi - self.origin) / h) + 3)
        i0, j0 = self._index(np.minimum(a, b))
        i1, j1 = self._index(np.maximum(a, b))
        i0, j0, i1, j1 = i0 - 1, j0 - 1, i1 + 1, j1 + 1  # widened by a cell
        self.near = np.zeros((ny, nx), dtype=bool)
        jj, ii = _box_cells(i0, j0, i1, j1)
        self.near[jj, ii] = True
        # Rows of the edges, for the crossing counts: an edge is listed in the rows its
        # y-range meets, a level one in none (a ray never crosses it, half-open in y).
        j0, j1 = j0 + 1, j1 - 1
        j1 = np.where(a[:, 1] == b[:, 1], j0 - 1, j1)
        span = j1 - j0 + 1
        rows = np.repeat(j0, span) + _ramps(span)
        order = np.argsort(rows, kind="stable")
        self.row_edges = np.repeat(np.arange(len(a)), span)[order]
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
        row = np.repeat(np.arange(ny), self.row_start[1:] - self.row_start[:-1])
        e, y = self.row_edges, cy[row]
        ax, ay, bx, by = self.a[e, 0], self.a[e, 1], self.b[e, 0], self.b[e, 1]
        hit = (ay > y) != (by > y)
        row, e, y = row[hit], e[hit], y[hit]
        ax, ay, bx, by = ax[hit], ay[hit], bx[hit], by[hit]
        x = ax + (y - ay) * (bx - ax) / (by - ay)
        c = np.clip(np.ceil((x - cx0) / self.h), 0, nx).astype(np.int64)
        events = np.zeros((ny, nx + 1), dtype=np.int64)  # toggles the centres left of c
        np.bitwise_xor.at(events, (row, c), self.bit[e])
        return np.bitwise_xor.accumulate(events[:, ::-1], axis=1)[:, ::-1][:, 1:]

    def masks(self, xy: np.ndarray) -> np.ndarray:
        """The mask of every point of ``xy`` (none on a curve edge)."""
        return self.lookup(xy, self.state, lambda mask: mask)

    def lookup(self, xy: np.ndarray, table: np.ndarray, convert, skip=None) -> np.ndarray:
        """``convert(mask)`` of every point of ``xy``: from ``table`` (``convert`` of
        the centre masks) in the far grid cells, exactly in the near ones but for
        the points ``skip`` (whose values are then meaningless)."""
        ny, nx = self.near.shape
        # The point's grid cell, clamped into the outermost ones (far, and outside every
        # curve like any point outside the grid): no box test and no scatter.
        fx = xy[:, 0] - self.origin[0]
        fx /= self.h
        np.clip(fx, 0, nx - 1, out=fx)
        fy = xy[:, 1] - self.origin[1]
        fy /= self.h
        np.clip(fy, 0, ny - 1, out=fy)
        j = fy.astype(np.intp)
        # flat indices: a 1-d take is several times faster than a 2-d fancy index
        flat = fx.astype(np.intp)
        flat += j * nx
        out = table.reshape(-1).take(flat)
        close = np.flatnonzero(self.near.reshape(-1).take(flat))
        if skip is not None and len(close):  # no answer wanted there
            close = close[~np.isin(close, skip)]
        if len(close):
            out[close] = convert(self._exact(xy[close], j[close]))
        return out

    def _exact(self, xy: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Masks of points in grid rows ``rows``, by the edges listed in those rows:
        XOR of the bits of the edges a ray towards +x crosses (half-open in y;
        right of the point iff the point is left of the upward edge, exactly)."""
        count = self.row_start[rows + 1] - self.row_start[rows]
        point = np.repeat(np.arange(len(xy)), count)
        e = self.row_edges[np.repeat(self.row_start[rows], count) + _ramps(count)]
        x, y = xy[point, 0], xy[point, 1]
        ax, ay, bx, by = self.a[e, 0], self.a[e, 1], self.b[e, 0], self.b[e, 1]
        keep = np.flatnonzero((ay > y) != (by > y))
        up = by[keep] > ay[keep]
        lx, ly = np.where(up, ax[keep], bx[keep]), np.where(up, ay[keep], by[keep])
        hx, hy = np.where(up, bx[keep], ax[keep]), np.where(up, by[keep], ay[keep])
        keep = keep[orient2d_signs(lx, ly, hx, hy, x[keep], y[keep]) > 0]
        out = np.zeros(len(xy), dtype=np.int64)
        np.bitwise_xor.at(out, point[keep], self.bit[e[keep]])
        return out


def _ramps(count: np.ndarray) -> np.ndarray:
    """``0, 1, ..., count[k] - 1`` for every k, concatenated."""
    count = np.asarray(count, dtype=np.int64)
    return np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)


def _box_cells(i0, j0, i1, j1):
    """(row, column) of every grid cell of the boxes ``[i0, i1] x [j0, j1]``."""
    w, hgt = i1 - i0 + 1, j1 - j0 + 1
    box = np.repeat(np.arange(len(i0)), w * hgt)
    k = _ramps(w * hgt)
    return j0[box] + k // w[box], i0[box] + k % w[box]


def _number(tris, xy, grid: _CurveGrid, probes, on, n_curves: int) -> np.ndarray:
    """Faces of the cells, numbered by smallest cell (see the module doc)."""
    m = len(tris)
    ref = grid.masks(xy[tris[:1]].mean(axis=1))[0]  # the centroid of cell 0: face 0
    own = np.left_shift(np.int64(1), np.arange(n_curves, dtype=np.int64))
    around = (grid.masks(probes) ^ ref) & ~own  # a probe is on its own curve only
    depth = np.array([bin(int(v)).count("1") for v in around])
    order = np.argsort(depth, kind="stable").tolist()  # outer curves first

    def face(mask: np.ndarray) -> np.ndarray:
        """The deepest curve separating each mask's point from ``r``, plus one."""
        mask = mask ^ ref
        out = np.zeros(mask.shape, dtype=np.int32)
        for k in order:
            out[(mask >> k) & 1 == 1] = k + 1
        return out

    table = face(grid.state)
    vface = grid.lookup(xy, table, face, skip=on)
    vface[on] = -1  # on a curve or on the boundary: no answer
    cell_face = vface[tris[:, 0]]
    for j in (1, 2):
        bad = np.flatnonzero(cell_face < 0)
        if not len(bad):
            break
        cell_face[bad] = vface[tris[bad, j]]
    bad = np.flatnonzero(cell_face < 0)
    if len(bad):  # every corner on a curve or the boundary: the centroid, off the curves
        centroid = xy[tris[bad]].mean(axis=1)
        cell_face[bad] = grid.lookup(centroid, table, face)
    first = np.full(n_curves + 1, m, dtype=np.int64)
    scatter_min(first, cell_face, np.arange(m, dtype=np.int64))
    rank = np.empty(n_curves + 1, dtype=np.int32)
    rank[np.argsort(first, kind="stable")] = np.arange(n_curves + 1, dtype=np.int32)
    return rank[cell_face]
