"""The mesh length scale: eq. (1) at the vertices, eq. (2) anywhere inside the cells.

Eq. (1) of the paper is the radius of the circle whose sector of angle
sum(theta_i) has the area of the vertex's share of its cells:
``LS(v) = sqrt(4 * sum(A_i / 3) / sum(theta_i))``.  On an equilateral mesh of
edge h it gives ``sqrt(sqrt(3) / pi) * h = 0.7425 h``, at interior vertices and
at vertices of a straight boundary alike (half the cells, half the angle).

:class:`LengthScaleField` freezes those vertex values on a set of triangles
(the band of the original mesh) and interpolates them linearly (eq. 2).
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidMeshError
from .measure import eq1_length_scale

_BARY_TOL = 1e-12  # a point this far (in barycentric terms) outside a cell is still in it
# ... plus the rounding of coordinates of this magnitude: far from the origin a
# point computed on an edge is off it by an ulp of its coordinates, which can
# be many times _BARY_TOL of a small cell (a relative 1e-10 at 1e6).
_ROUND = 128 * 2.0**-53
_OUTSIDE_CHUNK = 1 << 20
_LOCATE_CHUNK = 1 << 13  # queries per batch: the pair temporaries stay small and in cache
# In a sequence of nearby points (samples along a curve) only every k-th, the
# anchors, is searched in the grid; the others first try the cells of the
# anchors before and after them.  k is about a quarter of the number of points
# per bucket (a bucket is about a cell), and at most _MAX_ANCHOR_STEP.
_MAX_ANCHOR_STEP = 16
_MIN_ANCHOR_STEP = 3  # denser anchors save too little: plain grid search


def _as_xy(points, copy: bool = True) -> np.ndarray:
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] in (2, 3):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        msg = f"points must have shape (k, 2) or (k, 3), got {arr.shape}"
        raise InvalidMeshError(msg)
    return np.ascontiguousarray(arr[:, :2]) if copy else arr[:, :2]


def _as_tris(tris, n_points: int) -> np.ndarray:
    t = np.asarray(tris)
    if t.ndim != 2 or t.shape[1] != 3 or not np.issubdtype(t.dtype, np.integer):
        msg = f"triangles must be an (m, 3) integer array, got shape {t.shape} of {t.dtype}"
        raise InvalidMeshError(msg)
    t = t.astype(np.int64, copy=False)
    if t.size and (t.min() < 0 or t.max() >= n_points):
        msg = f"triangle vertex ids must be in [0, {n_points}), got [{t.min()}, {t.max()}]"
        raise InvalidMeshError(msg)
    return t


def corner_angles(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Interior angles (radians) of each triangle at each of its corners; (m, 3).

    Examples
    --------
    >>> a = corner_angles(np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0, 1, 2]]))
    >>> np.degrees(a).round(6).tolist()
    [[90.0, 45.0, 45.0]]
    """
    cross, dot = _corner_products(points, tris)
    return np.arctan2(cross, dot)  # accurate for small and near-pi angles alike


def _corner_products(points: np.ndarray, tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """|cross| and dot of the two edge vectors leaving each corner; (m, 3) each."""
    x, y = points[:, 0][tris], points[:, 1][tris]
    nxt, prv = [1, 2, 0], [2, 0, 1]
    ux, uy = x[:, nxt] - x, y[:, nxt] - y  # to the next corner
    vx, vy = x[:, prv] - x, y[:, prv] - y  # to the previous corner
    return np.abs(ux * vy - uy * vx), ux * vx + uy * vy


def vertex_length_scale(points, tris, vertices=None) -> np.ndarray:
    """Length scale of eq. (1) at the vertices.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
    tris : (m, 3) array_like of int
        Triangles; only those around the requested vertices matter, so a band
        of cells containing their full stars is enough.
    vertices : (k,) array_like of int, optional
        Compute only these vertices (default: all ``n``).

    Returns
    -------
    (n,) or (k,) ndarray of float64
        ``sqrt(4 * sum(A_i / 3) / sum(theta_i))`` over the cells around each
        vertex; ``nan`` for a vertex in no cell.

    Examples
    --------
    >>> pts = np.array([[0.0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    >>> vertex_length_scale(pts, [[0, 1, 2]]).round(4).tolist()
    [0.7425, 0.7425, 0.7425]
    """
    pts = _as_xy(points, copy=False)  # the pass below takes its own contiguous columns
    t = _as_tris(tris, len(pts))
    if vertices is None:
        return eq1_length_scale(pts, t)
    want = np.asarray(vertices, dtype=np.int64).ravel()
    # Bins are positions in the sorted request, found by searchsorted: the
    # cost stays proportional to the cells given, not to the whole mesh.
    uniq, back = np.unique(want, return_inverse=True)
    nbin = len(uniq)
    pos = np.clip(np.searchsorted(uniq, t), 0, max(nbin - 1, 0))
    match = uniq[pos] == t if nbin else np.zeros(t.shape, dtype=bool)
    rows = np.flatnonzero(match.any(axis=1))  # only the cells that touch a request
    slot = np.where(match[rows], pos[rows], nbin)  # corners of other vertices: a spare bin
    ls = eq1_length_scale(pts, t[rows], slot, nbin)
    return ls[back].reshape(np.shape(vertices))


class LengthScaleField:
    """Frozen length-scale field on a set of triangles, interpolated by eq. (2).

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
        Vertex coordinates (may hold more points than the triangles use).
    tris : (m, 3) array_like of int
        The triangles the field lives on (typically the band of the original mesh).
    ls : (n,) array_like of float
        Vertex length scales (eq. 1).
    factor : float, default: 1.0
        Multiplies every value returned by :meth:`__call__`.

    Notes
    -----
    A point outside every triangle gets the value at its nearest point on the
    boundary of the triangle set (linear along that boundary edge), so the
    field extends continuously outside its triangles.

    The triangles must not overlap (a mesh, or part of one).  Points in
    sequence, such as samples along a curve, are located mostly without the
    grid search, in the cell of a nearby sample; the answer is the same.

    Examples
    --------
    >>> f = LengthScaleField([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], [1.0, 2.0, 3.0])
    >>> f([[0.25, 0.25], [0.0, 2.0]]).tolist()
    [1.75, 3.0]
    """

    def __init__(self, points, tris, ls, factor: float = 1.0) -> None:
        self._pts = _as_xy(points)
        self._tris = _as_tris(tris, len(self._pts))
        if len(self._tris) == 0:
            msg = "a length-scale field needs at least one triangle"
            raise InvalidMeshError(msg)
        self._ls = np.asarray(ls, dtype=np.float64).ravel()
        if len(self._ls) != len(self._pts):
            msg = f"ls has {len(self._ls)} values for {len(self._pts)} points"
            raise InvalidMeshError(msg)
        used = self._ls[self._tris]
        if not np.all(np.isfinite(used)):
            bad = int(self._tris.ravel()[~np.isfinite(used.ravel())][0])
            msg = f"the length scale at vertex {bad} is not finite: {self._ls[bad]}"
            raise InvalidMeshError(msg)
        if not (np.isfinite(factor) and factor > 0):
            msg = f"factor must be a positive number, got {factor!r}"
            raise InvalidMeshError(msg)
        self.factor = float(factor)
        # Each cell's three vertex values, as columns (gathered per query point).
        self._corner_ls = tuple(np.ascontiguousarray(used[:, k]) for k in range(3))
        self._grid = TriangleLocator.of_mesh(self._pts, self._tris)
        self._rim = None  # boundary edges, built on the first outside query

    @property
    def points(self) -> np.ndarray:
        return self._pts

    @property
    def triangles(self) -> np.ndarray:
        return self._tris

    @property
    def vertex_ls(self) -> np.ndarray:
        """The vertex values (without ``factor``)."""
        return self._ls

    def locate(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """Cell (row of ``tris``) and barycentric coordinates of each point.

        Returns ``cell`` (k,) int64, -1 outside every triangle, and ``bary``
        (k, 3) (``nan`` rows outside).  A point on a shared edge or vertex goes
        to the cell in which its smallest barycentric coordinate is largest.

        Examples
        --------
        >>> square = [[0, 0], [1, 0], [0, 1], [1, 1]]
        >>> f = LengthScaleField(square, [[0, 1, 2], [1, 3, 2]], [1.0] * 4)
        >>> cell, bary = f.locate([[0.9, 0.9], [2.0, 0.0]])
        >>> cell.tolist(), bary[0].round(3).tolist()
        ([1, -1], [0.1, 0.8, 0.1])
        """
        return self._grid.locate(_as_xy(xy))

    def __call__(self, xy) -> np.ndarray:
        """``factor`` times the eq. (2) interpolation at each point; (k,)."""
        q = _as_xy(xy, copy=False)
        cell, b0, b1, b2 = self._grid.find(
            np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])
        )
        inside = cell >= 0
        everywhere = bool(inside.all())
        if not everywhere:
            cell, b0, b1, b2 = cell[inside], b0[inside], b1[inside], b2[inside]
        v0, v1, v2 = self._corner_ls
        # The three products summed in this order, as np.sum(axis=1) adds them.
        val = (b0 * v0[cell] + b1 * v1[cell]) + b2 * v2[cell]
        if everywhere:
            out = val
        else:
            out = np.empty(len(q))
            out[inside] = val
            out[~inside] = self._outside(np.ascontiguousarray(q[~inside]))
        return self.factor * out

    def _outside(self, q: np.ndarray) -> np.ndarray:
        """Value at the nearest point of the triangles' boundary (linear along the edge)."""
        if self._rim is None:
            self._rim = _boundary_edges(self._tris)
        ea, eb = self._pts[self._rim[:, 0]], self._pts[self._rim[:, 1]]
        la, lb = self._ls[self._rim[:, 0]], self._ls[self._rim[:, 1]]
        e = eb - ea
        ee = np.maximum(np.sum(e * e, axis=1), 1e-300)
        out = np.empty(len(q))
        step = max(1, _OUTSIDE_CHUNK // len(ea))
        for lo in range(0, len(q), step):
            rel = q[lo : lo + step, None, :] - ea[None]
            w = np.clip(np.sum(rel * e[None], axis=2) / ee[None], 0.0, 1.0)
            d2 = np.sum((rel - w[..., None] * e[None]) ** 2, axis=2)
            k = np.argmin(d2, axis=1)
            wk = w[np.arange(len(k)), k]
            out[lo : lo + step] = (1.0 - wk) * la[k] + wk * lb[k]
        return out


def _boundary_edges(tris: np.ndarray) -> np.ndarray:
    """Edges (a, b) used by exactly one triangle; (r, 2)."""
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return e[cnt[inv.ravel()] == 1]


def _bucket_lists(i0x, i0y, wx, wy, shape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each bucket's list of triangles: triangle ``t`` is in the ``wx[t]`` by ``wy[t]``
    buckets from ``(i0x[t], i0y[t])`` of a grid of ``shape`` (columns, rows).

    Returns the sorted keys ``row * columns + column`` of the occupied buckets,
    the start of each one's list (and the end of the last), and the lists, one
    after the other, each in increasing triangle order.
    """
    m, ncols = len(i0x), int(shape[0])
    bits = max(m - 1, 1).bit_length()
    if float(shape[0]) * float(shape[1]) * 2.0**bits >= 2.0**62:
        item = np.repeat(np.arange(m), wx * wy)
        r = np.arange(len(item)) - np.repeat(np.cumsum(wx * wy) - wx * wy, wx * wy)
        w = wx[item]
        cell = (i0y[item] + r // w) * ncols + i0x[item] + r % w
        order = np.argsort(cell, kind="stable")
        cell, items = cell[order], item[order]
    else:
        # (bucket, triangle) packed in one integer: one sort of plain integers
        # orders by bucket, then by triangle, much the fastest way.
        base = ((i0y * ncols + i0x) << bits) | np.arange(m)
        kx, ky = int(wx.max()), int(wy.max())
        if kx * ky <= 16:  # cells of similar sizes: one slice of the cells per offset
            parts = [
                (base if dx == dy == 0 else base[(wx > dx) & (wy > dy)])
                + ((dy * ncols + dx) << bits)
                for dy in range(ky)
                for dx in range(kx)
            ]
        else:  # a few large cells: the offsets of each cell written out
            cnt = wx * wy
            item = np.repeat(np.arange(m), cnt)
            r = np.arange(len(item)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            w = wx[item]
            parts = [base[item] + (((r // w) * ncols + r % w) << bits)]
        key = np.sort(np.concatenate(parts))
        cell, items = key >> bits, key & ((1 << bits) - 1)
    new = np.flatnonzero(cell[1:] != cell[:-1]) + 1
    keys = cell[np.concatenate([[0], new])] if len(cell) else cell
    return keys, np.concatenate([[0], new, [len(cell)]]), items


class TriangleLocator:
    """Which of a set of non-overlapping triangles holds each point.

    A uniform grid of buckets over the triangles, each triangle listed in every
    bucket its bounding box touches; only the occupied buckets are stored, as
    sorted keys with the start of each one's list of triangles.

    Parameters
    ----------
    x, y : (3, m) array_like of float
        Corner coordinates: ``x[k, t], y[k, t]`` is corner ``k`` of triangle ``t``.

    Examples
    --------
    >>> x = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0]]  # row k: corner k of both triangles
    >>> y = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0]]
    >>> loc = TriangleLocator(x, y)
    >>> loc.find(np.array([0.9, 0.1, 2.0]), np.array([0.5, 0.5, 0.0]))[0].tolist()
    [0, 1, -1]
    """

    def __init__(self, x, y) -> None:
        # Everything per coordinate and per corner, as 1-d arrays: numpy is many
        # times slower on the short axes of (m, 3, 2) arrays.
        x0, x1, x2 = (np.ascontiguousarray(v, dtype=np.float64) for v in x)
        y0, y1, y2 = (np.ascontiguousarray(v, dtype=np.float64) for v in y)
        lox, hix = np.minimum(np.minimum(x0, x1), x2), np.maximum(np.maximum(x0, x1), x2)
        loy, hiy = np.minimum(np.minimum(y0, y1), y2), np.maximum(np.maximum(y0, y1), y2)
        mag = max(float(np.max(np.abs(v))) for v in (lox, hix, loy, hiy))
        # Near-edge points still hit (rounding of the coordinates included).
        pad = 1e-9 * np.maximum(hix - lox, hiy - loy) + _ROUND * mag
        lox, hix, loy, hiy = lox - pad, hix + pad, loy - pad, hiy + pad
        self.origin = np.array([lox.min(), loy.min()])
        extent = np.maximum(np.array([hix.max(), hiy.max()]) - self.origin, 1e-300)
        m = len(x0)
        # Buckets about the size of a cell, of which only the occupied ones are
        # stored (sorted keys, found by binary search): a band of cells along a
        # curve fills little of its bounding box.  Larger buckets only if the
        # cells' boxes would cover too many (cells of very different sizes).
        size = max(float(np.sqrt(np.mean((hix - lox) * (hiy - loy)))), 1e-300)
        size = max(size, float(np.max(extent)) / float(1 << 20))  # keys stay small
        while True:
            self.size = size
            self.shape = np.floor(extent / size).astype(np.int64) + 1
            i0x, i1x = self._cell_index(lox, 0), self._cell_index(hix, 0)
            i0y, i1y = self._cell_index(loy, 1), self._cell_index(hiy, 1)
            wx, wy = i1x - i0x + 1, i1y - i0y + 1
            cnt = wx * wy
            if int(cnt.sum()) <= 8 * m + 1024:
                break
            size *= 1.5
        self.keys, self.start, self.items = _bucket_lists(i0x, i0y, wx, wy, self.shape)
        # Corner coordinates relative to a corner (smaller cancellation).
        self.ax, self.ay = x0, y0
        self.abx, self.aby = x1 - x0, y1 - y0
        self.acx, self.acy = x2 - x0, y2 - y0
        self.det = self.abx * self.acy - self.aby * self.acx  # twice the signed area
        # Barycentric tolerance of each cell: _BARY_TOL, plus the rounding of
        # the coordinates relative to the cell's height.
        bcx, bcy = self.acx - self.abx, self.acy - self.aby
        longest = np.sqrt(
            np.maximum(
                np.maximum(self.abx**2 + self.aby**2, self.acx**2 + self.acy**2),
                bcx**2 + bcy**2,
            )
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            self.tol = _BARY_TOL + _ROUND * mag * longest / np.abs(self.det)
        self.tol[~np.isfinite(self.tol)] = _BARY_TOL
        # A point this far inside a cell (smallest barycentric coordinate) is
        # inside no other one, even counting the rounding of the coordinates
        # there (bounded by tol): the grid search would return this cell too.
        self.margin = max(1e-9, 8.0 * float(self.tol.max()))

    @classmethod
    def of_mesh(cls, points: np.ndarray, tris: np.ndarray) -> TriangleLocator:
        """The locator of the triangles ``tris`` (rows of vertex ids) of ``points`` (n, 2).

        Examples
        --------
        >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        >>> loc = TriangleLocator.of_mesh(pts, np.array([[0, 1, 2], [0, 2, 3]]))
        >>> loc.find(np.array([0.9]), np.array([0.5]))[0].tolist()
        [0]
        """
        corners = np.asarray(tris).T  # (3, m): the gathers below come out as rows
        return cls(points[:, 0][corners], points[:, 1][corners])

    def _cell_index(self, v: np.ndarray, axis: int) -> np.ndarray:
        """Bucket index along ``axis`` of the coordinates ``v`` (clipped to the grid)."""
        i = np.floor((v - self.origin[axis]) / self.size).astype(np.int64)
        return np.clip(i, 0, self.shape[axis] - 1)

    def locate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cell and (k, 3) barycentric coordinates of the points ``q`` (-1 and nan outside)."""
        cell, l0, l1, l2 = self.find(np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1]))
        return cell, np.column_stack([l0, l1, l2])

    def find(self, qx: np.ndarray, qy: np.ndarray) -> tuple[np.ndarray, ...]:
        """:meth:`locate` on coordinate columns: cell and the three barycentric columns."""
        step = self._anchor_step(qx, qy)
        if step >= _MIN_ANCHOR_STEP:
            return self._find_sequence(qx, qy, step)
        return self._find_grid(qx, qy)

    def _find_grid(self, qx: np.ndarray, qy: np.ndarray) -> tuple[np.ndarray, ...]:
        n = len(qx)
        cell = np.full(n, -1, dtype=np.int64)
        l0, l1, l2 = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
        for lo in range(0, n, _LOCATE_CHUNK):  # chunks keep the pair arrays small
            rows, t, b0, b1, b2 = self._find_chunk(
                qx[lo : lo + _LOCATE_CHUNK], qy[lo : lo + _LOCATE_CHUNK]
            )
            rows += lo
            cell[rows], l0[rows], l1[rows], l2[rows] = t, b0, b1, b2
        return cell, l0, l1, l2

    def _anchor_step(self, qx: np.ndarray, qy: np.ndarray) -> int:
        """Anchor spacing for :meth:`_find_sequence` (0: not a sequence of nearby points)."""
        if len(qx) < 4 * _MAX_ANCHOR_STEP or self.margin >= 1e-3:
            return 0
        every = max(1, len(qx) // 4096)  # (a sample of the steps is enough)
        d = np.abs(qx[1::every] - qx[:-1:every])
        d += np.abs(qy[1::every] - qy[:-1:every])
        mean = float(np.mean(np.minimum(d, self.size)))  # a few jumps count as one bucket
        if not mean > 0.0:
            return 0
        return int(min(_MAX_ANCHOR_STEP, 0.25 * self.size / mean))

    def _find_sequence(self, qx: np.ndarray, qy: np.ndarray, step: int) -> tuple[np.ndarray, ...]:
        """:meth:`_find_grid` for points in sequence: most are in an anchor's cell.

        Every ``step``-th point, an anchor, is searched in the grid; each point
        then tries the cell of the anchor before it or after it, whichever is
        likelier, then the other one, and only the rest goes to the grid.  A
        point found well inside a guessed cell (by more than ``margin``) is in
        no other, so the answer, barycentric coordinates included, is the grid's.
        """
        n = len(qx)
        acell, a0, a1, a2 = self._find_grid(qx[::step].copy(), qy[::step].copy())
        last = len(acell) - 1
        nxt = np.minimum(np.arange(len(acell)) + 1, last)
        # Between two anchors the points lie nearly on a straight line: past
        # where it leaves the first anchor's cell the second's is the better guess.
        leave = self._exit_fraction(acell, a0, a1, a2, qx[::step][nxt], qy[::step][nxt], nxt)
        k = np.arange(n) // step
        ahead = (np.arange(n) - k * step) >= leave[k] * step
        first = np.where(ahead, acell[nxt][k], acell[k])
        return self.find_guessed(qx, qy, first, np.where(ahead, acell[k], acell[nxt][k]))

    def find_guessed(
        self, qx: np.ndarray, qy: np.ndarray, first: np.ndarray, second: np.ndarray
    ) -> tuple[np.ndarray, ...]:
        """:meth:`find` for points likely to be in the cells ``first`` or else ``second``.

        Each point tries its ``first`` cell, then its ``second`` one (-1: no
        guess), and only the rest goes to the grid.  A point found well inside
        a guessed cell (by more than ``margin``) is in no other, so the answer,
        barycentric coordinates included, is the grid's whatever the guesses.

        Examples
        --------
        >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        >>> loc = TriangleLocator.of_mesh(pts, np.array([[0, 1, 2], [0, 2, 3]]))
        >>> qx, qy = np.array([0.9, 0.1]), np.array([0.5, 0.5])
        >>> loc.find_guessed(qx, qy, np.array([1, 1]), np.array([-1, -1]))[0].tolist()
        [0, 1]
        """
        l0, l1, l2 = self._bary(first, qx, qy)  # (a guess of -1 fails here)
        ok = (np.minimum(np.minimum(l0, l1), l2) > self.margin) & (first >= 0)
        cell = np.where(ok, first, -1)
        l0[~ok], l1[~ok], l2[~ok] = np.nan, np.nan, np.nan
        rows = np.flatnonzero(~ok)
        two = rows[second[rows] != first[rows]]  # (the same cell again would fail again)
        if len(two):
            other = second[two]
            b0, b1, b2 = self._bary(other, qx[two], qy[two])
            ok = (np.minimum(np.minimum(b0, b1), b2) > self.margin) & (other >= 0)
            hit = two[ok]
            cell[hit], l0[hit], l1[hit], l2[hit] = other[ok], b0[ok], b1[ok], b2[ok]
            rows = rows[cell[rows] < 0]
        if len(rows):  # near an edge, past two cells, or outside: the grid
            cell[rows], l0[rows], l1[rows], l2[rows] = self._find_grid(qx[rows], qy[rows])
        return cell, l0, l1, l2

    def _exit_fraction(self, acell, a0, a1, a2, px, py, nxt) -> np.ndarray:
        """Per anchor, the fraction of the way to the next anchor (at ``px, py``) at
        which the straight line between them leaves the first anchor's cell (1: never)."""
        out = np.ones(len(acell))
        moves = np.flatnonzero((acell >= 0) & (acell != acell[nxt]))
        if len(moves) == 0:
            return out
        t = acell[moves]
        fall = np.full(len(moves), np.inf)
        for b, e in zip((a0, a1, a2), self._bary(t, px[moves], py[moves]), strict=True):
            b = b[moves]
            with np.errstate(divide="ignore", invalid="ignore"):
                # The coordinate falls linearly from b to e; it is 0 at b / (b - e).
                fall = np.minimum(fall, np.where(e < b, b / (b - e), np.inf))
        out[moves] = np.clip(np.nan_to_num(fall, nan=1.0), 0.0, 1.0)
        return out

    def _find_chunk(self, qx: np.ndarray, qy: np.ndarray) -> tuple[np.ndarray, ...]:
        """Grid search: the rows found, their cells and barycentric coordinates."""
        rx = (qx - self.origin[0]) / self.size
        ry = (qy - self.origin[1]) / self.size
        ingrid = (rx >= 0.0) & (rx < self.shape[0]) & (ry >= 0.0) & (ry < self.shape[1])
        gi = np.clip(np.floor(rx[ingrid]).astype(np.int64), 0, self.shape[0] - 1)
        gj = np.clip(np.floor(ry[ingrid]).astype(np.int64), 0, self.shape[1] - 1)
        key = gj * self.shape[0] + gi
        b = np.minimum(np.searchsorted(self.keys, key), len(self.keys) - 1)
        some = self.keys[b] == key  # an occupied bucket
        qi = np.flatnonzero(ingrid)[some]
        b = b[some]
        cnt = self.start[b + 1] - self.start[b]
        if len(qi) == 0:
            empty = np.zeros(0)
            return qi, qi.copy(), empty, empty, empty
        first = np.cumsum(cnt) - cnt  # where each query's candidates start
        pq = np.repeat(qi, cnt)
        t = self.items[np.repeat(self.start[b] - first, cnt) + np.arange(int(cnt.sum()))]
        l0, l1, l2 = self._bary(t, qx[pq], qy[pq])
        score = np.minimum(np.minimum(l0, l1), l2)
        score[~np.isfinite(score)] = -np.inf
        # Best candidate of each query: the cell it is most inside (first one on ties).
        best = np.maximum.reduceat(score, first)
        top = np.flatnonzero(score == np.repeat(best, cnt))
        top = top[np.concatenate([[True], np.diff(pq[top]) != 0])]
        hit = top[score[top] >= -self.tol[t[top]]]
        return pq[hit], t[hit], l0[hit], l1[hit], l2[hit]

    def _bary(self, t: np.ndarray, qx: np.ndarray, qy: np.ndarray):
        """Barycentric coordinates (three (k,) arrays) of (qx[i], qy[i]) in triangle t[i]."""
        acx, acy, abx, aby = self.acx[t], self.acy[t], self.abx[t], self.aby[t]
        dx, dy = qx - self.ax[t], qy - self.ay[t]
        det = self.det[t]
        with np.errstate(divide="ignore", invalid="ignore"):
            l1 = (dx * acy - dy * acx) / det
            l2 = (abx * dy - aby * dx) / det
        return (1.0 - l1) - l2, l1, l2
