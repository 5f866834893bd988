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
        self._grid = _TriangleGrid(self._pts, self._tris)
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
        q = _as_xy(xy)
        cell, bary = self._grid.locate(q)
        out = np.empty(len(q))
        inside = cell >= 0
        out[inside] = np.sum(bary[inside] * self._ls[self._tris[cell[inside]]], axis=1)
        if not inside.all():
            out[~inside] = self._outside(q[~inside])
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


class _TriangleGrid:
    """Uniform bucket grid over triangles (each triangle in every bucket its box touches)."""

    def __init__(self, pts: np.ndarray, tris: np.ndarray) -> None:
        p = pts[tris]
        # (Reductions over the short axes written out: numpy's axis=1 reductions
        # of (m, 3, 2) arrays are many times slower than elementwise min/max.)
        lo = np.minimum(np.minimum(p[:, 0], p[:, 1]), p[:, 2])
        hi = np.maximum(np.maximum(p[:, 0], p[:, 1]), p[:, 2])
        span = hi - lo
        mag = float(np.max(np.abs(p))) if p.size else 0.0
        # Near-edge points still hit (rounding of the coordinates included).
        pad = 1e-9 * np.maximum(span[:, 0], span[:, 1])[:, None] + _ROUND * mag
        lo, hi = lo - pad, hi + pad
        self.origin = np.array([lo[:, 0].min(), lo[:, 1].min()])
        extent = np.maximum(np.array([hi[:, 0].max(), hi[:, 1].max()]) - self.origin, 1e-300)
        m = len(tris)
        # About one triangle per bucket, but never more than ~4m buckets in all.
        box = hi - lo
        size = max(float(np.sqrt(np.mean(box[:, 0] * box[:, 1]))), 1e-300)
        size = max(size, float(np.sqrt(np.prod(extent) / (4.0 * m + 16.0))))
        size = max(size, float(np.max(extent)) / (4.0 * m + 16.0))
        self.size = size
        self.shape = np.floor(extent / size).astype(np.int64) + 1
        i0 = self._cell_xy(lo)
        i1 = self._cell_xy(hi)
        w = i1 - i0 + 1
        cnt = w[:, 0] * w[:, 1]
        item = np.repeat(np.arange(m), cnt)
        r = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        cell = (i0[item, 1] + r // w[item, 0]) * self.shape[0] + i0[item, 0] + r % w[item, 0]
        order = np.argsort(cell, kind="stable")
        self.items = item[order]
        nb = int(self.shape[0] * self.shape[1])
        self.start = np.concatenate([[0], np.cumsum(np.bincount(cell, minlength=nb))])
        # Corner coordinates relative to a corner (smaller cancellation), as
        # 1-d arrays: gathering them per query is much cheaper than (k, 2) rows.
        self.ax, self.ay = p[:, 0, 0].copy(), p[:, 0, 1].copy()
        self.abx, self.aby = p[:, 1, 0] - p[:, 0, 0], p[:, 1, 1] - p[:, 0, 1]
        self.acx, self.acy = p[:, 2, 0] - p[:, 0, 0], p[:, 2, 1] - p[:, 0, 1]
        self.det = self.abx * self.acy - self.aby * self.acx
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

    def _cell_xy(self, xy: np.ndarray) -> np.ndarray:
        ij = np.floor((xy - self.origin) / self.size).astype(np.int64)
        return np.clip(ij, 0, self.shape - 1)

    def locate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cell = np.full(len(q), -1, dtype=np.int64)
        bary = np.full((len(q), 3), np.nan)
        for lo in range(0, len(q), _LOCATE_CHUNK):  # chunks keep the pair arrays small
            sl = slice(lo, lo + _LOCATE_CHUNK)
            cell[sl], bary[sl] = self._locate_chunk(q[sl])
        return cell, bary

    def _locate_chunk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cell = np.full(len(q), -1, dtype=np.int64)
        bary = np.full((len(q), 3), np.nan)
        qx, qy = q[:, 0], q[:, 1]
        rx = (qx - self.origin[0]) / self.size
        ry = (qy - self.origin[1]) / self.size
        ingrid = (rx >= 0.0) & (rx < self.shape[0]) & (ry >= 0.0) & (ry < self.shape[1])
        gi = np.clip(np.floor(rx[ingrid]).astype(np.int64), 0, self.shape[0] - 1)
        gj = np.clip(np.floor(ry[ingrid]).astype(np.int64), 0, self.shape[1] - 1)
        b = gj * self.shape[0] + gi
        cnt = self.start[b + 1] - self.start[b]
        some = cnt > 0
        qi = np.flatnonzero(ingrid)[some]
        b, cnt = b[some], cnt[some]
        if len(qi) == 0:
            return cell, bary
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
        rows = pq[hit]
        cell[rows] = t[hit]
        bary[rows, 0], bary[rows, 1], bary[rows, 2] = l0[hit], l1[hit], l2[hit]
        return cell, bary

    def _bary(self, t: np.ndarray, qx: np.ndarray, qy: np.ndarray):
        """Barycentric coordinates (three (k,) arrays) of (qx[i], qy[i]) in triangle t[i]."""
        acx, acy, abx, aby = self.acx[t], self.acy[t], self.abx[t], self.aby[t]
        dx, dy = qx - self.ax[t], qy - self.ay[t]
        det = self.det[t]
        with np.errstate(divide="ignore", invalid="ignore"):
            l1 = (dx * acy - dy * acx) / det
            l2 = (abx * dy - aby * dx) / det
        return (1.0 - l1) - l2, l1, l2
