"""Whole-mesh measures in one chunked pass: orientation, smallest angles, eq. (1).

Everything an insertion must know about *every* cell -- that all cells turn
the same way (exactly), the ``MinAngle`` of each cell, the sums of eq. (1) at
each vertex -- derives from the same corner coordinates and edge vectors.
:func:`measure_mesh` gathers them once and works through the cells in
cache-sized chunks: no (m, 3, 2) fancy-index gather, and no fresh mesh-sized
temporaries, whose first-touch page faults cost more than the arithmetic.
For a mesh known to be conforming, :func:`conforming_length_scale` needs only
the area sums of eq. (1): its angle sums follow from the boundary.

Angles come from the law of cosines: with ``L_i`` the squared length of the
edge opposite corner ``i`` and ``C`` twice the cell's area, the angle at
corner ``i`` is ``atan2(2 C, sum(L) - 2 L_i)`` (``2 (b.c)`` of the two edges
leaving the corner is ``sum(L) - 2 L_i``).  For the smallest angle this is
as accurate as ``atan2(|cross|, dot)``: its two adjacent edges differ by less
than a factor of 2, so ``sum(L) - 2 L_min >= (b^2 + c^2) / 2`` never cancels.
(Near-right angles of needle-like cells lose a few digits; they only enter the
length scale's angle sums.)  A degenerate cell gets finite angles (0 where an
edge has zero length) and no floating-point warning.

The orientation uses the same edge vectors as :func:`~.predicates.orient2d`
(pivot at the third corner) and Shewchuk's error bound; the rare uncertain
cells are decided exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _accel
from .errors import InternalError, InvalidMeshError
from .predicates import CCW_BOUND, orient2d_exact

CHUNK = 16384  # cells per chunk: a chunk's temporaries stay in the CPU caches
_BOUND = 0.5 * CCW_BOUND * (1.0 + 2.0**-48)  # see _chunk_geometry
_DEG = 180.0 / np.pi


@dataclass(frozen=True)
class MeshMeasures:
    """What :func:`measure_mesh` found.

    ``orientation`` is +1 (all cells counter-clockwise) or -1 (all
    clockwise); ``min_angle`` (m,) degrees, ``length_scale`` (n,) eq. (1)
    and ``area_sums`` (n,), the sum of twice the areas of the cells at each
    vertex, are ``None`` when not requested.
    """

    orientation: int
    min_angle: np.ndarray | None
    length_scale: np.ndarray | None
    area_sums: np.ndarray | None = None


def measure_mesh(
    points, tris, *, min_angle: bool = True, length_scale: bool = True, area_sums: bool = False
) -> MeshMeasures:
    """Check a triangle mesh and measure all its cells in one pass.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
        Coordinates (a z column is ignored).
    tris : (m, 3) array_like of int
        Triangles, all counter-clockwise or all clockwise.
    min_angle, length_scale : bool, default: True
        Compute the smallest angle of every cell (degrees) and the length
        scale of eq. (1), ``sqrt(4 sum(A_i / 3) / sum(theta_i))``, at every
        vertex (``nan`` at a vertex in no cell).
    area_sums : bool, default: False
        Sum twice the areas of the cells at each vertex: with the angle sums
        that conformity fixes, all eq. (1) needs (see
        :func:`conforming_length_scale`), at no angle per corner.

    Returns
    -------
    MeshMeasures

    Raises
    ------
    InvalidMeshError
        Bad shape, an index out of range, a cell repeating a point, a
        zero-area cell or mixed orientation (the message names the cell).

    Examples
    --------
    >>> pts = np.array([[0.0, 0], [1, 0], [0.5, np.sqrt(3) / 2], [1.5, np.sqrt(3) / 2]])
    >>> m = measure_mesh(pts, [[0, 1, 2], [1, 3, 2]])
    >>> m.orientation, m.min_angle.round(6).tolist(), m.length_scale.round(4).tolist()
    (1, [60.0, 60.0], [0.7425, 0.7425, 0.7425, 0.7425])
    """
    xy = np.asarray(points, dtype=np.float64)
    xy = xy.reshape(len(xy), -1)
    t = _check_shape(tris)
    n, m = len(xy), len(t)
    kernels = None if length_scale or t.dtype != np.int64 else _accel.kernels()
    if kernels is not None:
        n_pos, n_neg, unsure, min_ang, acc = _measure_compiled(kernels, xy, t, min_angle, area_sums)
        orientation = _orientation(xy, t, n_pos, n_neg, unsure)
        return MeshMeasures(orientation, min_ang, None, acc)
    cols = _columns(xy, m)
    min_ang = np.empty(m) if min_angle else None
    sums = _Eq1Sums(t, n) if length_scale else None
    area = _AreaSums(t, n) if area_sums else None
    n_pos = n_neg = 0
    unsure: list[np.ndarray] = []
    with np.errstate(all="ignore"):  # inf/nan coordinates give nan, silently
        for lo in range(0, m, CHUNK):
            c = t[lo : lo + CHUNK]
            if int(c.min()) < 0 or int(c.max()) >= n:
                _raise_bad_index(t, n)
            det, bound, sq = _chunk_geometry(cols, c)
            pos = int(np.count_nonzero(det > bound))
            neg = int(np.count_nonzero(-det > bound)) if pos < len(c) else 0
            absdet = np.abs(det, out=det)
            if pos + neg < len(c):
                unsure.append(lo + np.flatnonzero(~(absdet > bound)))
            n_pos += pos
            n_neg += neg
            rows = slice(lo, lo + len(c))
            if length_scale:
                ang = sums.add(lo, absdet, sq)
                if min_angle:
                    np.minimum(np.minimum(ang[:, 0], ang[:, 1]), ang[:, 2], out=min_ang[rows])
                    min_ang[rows] *= _DEG
            elif min_angle:
                _smallest_angle(absdet, sq, min_ang[rows])
            if area_sums:
                area.add(lo, c, absdet)
    orientation = _orientation(xy, t, n_pos, n_neg, unsure)
    ls = sums.length_scale() if length_scale else None
    return MeshMeasures(orientation, min_ang, ls, area.sums() if area_sums else None)


def _measure_compiled(kernels, xy: np.ndarray, t: np.ndarray, min_angle: bool, area_sums: bool):
    """:func:`measure_mesh` without eq. (1), by the compiled kernel (see :mod:`._accel`).

    The kernel does the arithmetic of :func:`_chunk_geometry`, the counts and
    :class:`_AreaSums` in one loop per chunk; the smallest angles' ``atan2``
    and the scaling to degrees stay the same numpy calls on arrays of the
    same chunk, so every number is bit for bit the numpy path's.
    Returns ``(n_pos, n_neg, unsure, min_angle, area_sums)``.
    """
    n, m = len(xy), len(t)
    min_ang = np.empty(m) if min_angle else None
    acc = np.zeros(n) if area_sums else np.empty(0)
    y, x = np.empty(CHUNK), np.empty(CHUNK)
    buf = np.empty(CHUNK, dtype=np.int64)
    n_pos = n_neg = 0
    unsure: list[np.ndarray] = []
    for lo in range(0, m, CHUNK):
        hi = min(lo + CHUNK, m)
        args = (lo, hi, _BOUND, y, x, acc, min_angle, area_sums, buf)
        ok, pos, neg, n_unsure = kernels.measure_chunk(xy, t, *args)
        if not ok:
            _raise_bad_index(t, n)
        n_pos += pos
        n_neg += neg
        if n_unsure:
            unsure.append(buf[:n_unsure].copy())
        if min_angle:
            with np.errstate(all="ignore"):
                np.arctan2(y[: hi - lo], x[: hi - lo], out=min_ang[lo:hi])
            min_ang[lo:hi] *= _DEG
    return n_pos, n_neg, unsure, min_ang, acc if area_sums else None


def smallest_angles(points, tris) -> np.ndarray:
    """Smallest angle (degrees) of every triangle, of any orientation or shape.

    No validation: degenerate and inverted cells are measured as they are.

    Examples
    --------
    >>> smallest_angles(np.array([[0.0, 0], [2, 0], [0, 1]]), np.array([[0, 1, 2]])).round(4)
    array([26.5651])
    """
    xy = np.asarray(points, dtype=np.float64)
    xy = xy.reshape(len(xy), -1)
    t = np.asarray(tris).reshape(-1, 3)
    if not np.issubdtype(t.dtype, np.integer):
        t = t.astype(np.int64)
    kernels = _accel.kernels() if t.dtype == np.int64 else None
    if kernels is not None and len(t):
        try:
            return _measure_compiled(kernels, xy, t, True, False)[3]
        except InvalidMeshError:  # an id out of range: numpy's error, as without the kernel
            pass
    cols = _columns(xy, len(t))
    out = np.empty(len(t))
    with np.errstate(all="ignore"):
        for lo in range(0, len(t), CHUNK):
            c = t[lo : lo + CHUNK]
            det, _bound, sq = _chunk_geometry(cols, c)
            _smallest_angle(np.abs(det), sq, out[lo : lo + len(c)])
    return out


def _corner_angles(absdet: np.ndarray, sq: np.ndarray, out: np.ndarray) -> None:
    """Angle (radians) at each corner into ``out`` (k, 3), by the law of cosines."""
    two_c = absdet + absdet
    total = sq[0] + sq[1] + sq[2]
    for i in range(3):
        np.arctan2(two_c, total - (sq[i] + sq[i]), out=out[:, i])


def _smallest_angle(absdet: np.ndarray, sq: np.ndarray, out: np.ndarray) -> None:
    """Smallest angle (degrees) into ``out`` (k,): the one opposite the shortest edge."""
    total = sq[0] + sq[1] + sq[2]
    short = np.minimum(np.minimum(sq[0], sq[1]), sq[2])
    np.arctan2(absdet + absdet, total - (short + short), out=out)
    out *= _DEG


def _columns(xy: np.ndarray, m: int) -> tuple[np.ndarray, ...]:
    """The coordinates as :func:`_chunk_geometry` gathers them.

    One complex array ``x + iy`` (one gather per chunk fetches both
    coordinates: half the traffic of reading the cell ids twice), unless few
    cells are measured among many points -- then the copy would cost more
    than it saves, and the two strided columns are gathered from directly.
    """
    if 3 * m < len(xy):
        return xy[:, 0], xy[:, 1]
    pairs = np.ascontiguousarray(xy[:, :2], dtype=np.float64)
    return (pairs.view(np.complex128).reshape(-1),)


def _check_shape(tris) -> np.ndarray:
    t = np.asarray(tris)
    if t.ndim != 2 or t.shape[1] != 3:
        msg = f"triangles must be an (m, 3) array, got shape {t.shape}"
        raise InvalidMeshError(msg)
    if len(t) == 0:
        raise InvalidMeshError("the mesh is empty: it has no cells")
    if not np.issubdtype(t.dtype, np.integer):
        msg = f"triangles must be integer vertex ids, got {t.dtype}"
        raise InvalidMeshError(msg)
    return t


def _chunk_geometry(cols: tuple[np.ndarray, ...], c: np.ndarray):
    """Orientation determinant, an error bound for it and the squared edge lengths.

    ``det`` is ``orient2d(p0, p1, p2)`` computed as the scalar predicate does
    (pivot p2: its products are ``-right`` and ``-left`` below, so ``det``
    is bit for bit the same).  Shewchuk's bound ``B (|left| + |right|)`` is
    replaced by the larger ``B (|u|^2 + |v|^2) / 2`` (Cauchy-Schwarz and
    AM-GM, with a margin for the rounding of the squares), which costs one
    multiplication: a larger bound only sends more cells to the exact test.
    ``sq[i]`` (3, k) is the squared length of the edge opposite corner ``i``.
    """
    if len(cols) == 1:  # x + iy: one gather, the columns are views of it
        cz = np.take(cols[0], c)
        cx, cy = cz.real, cz.imag
    else:
        cx, cy = np.take(cols[0], c), np.take(cols[1], c)  # (k, 3) each
    ux, uy = cx[:, 2] - cx[:, 1], cy[:, 2] - cy[:, 1]  # p1 -> p2, opposite corner 0
    vx, vy = cx[:, 0] - cx[:, 2], cy[:, 0] - cy[:, 2]  # p2 -> p0, opposite corner 1
    wx, wy = cx[:, 1] - cx[:, 0], cy[:, 1] - cy[:, 0]  # p0 -> p1, opposite corner 2
    det = ux * vy
    det -= uy * vx
    sq = np.empty((3, len(c)))
    for row, (px, py) in enumerate(((ux, uy), (vx, vy), (wx, wy))):
        np.multiply(px, px, out=sq[row])
        py *= py
        sq[row] += py
    bound = sq[0] + sq[1]
    bound *= _BOUND
    return det, bound, sq


def _orientation(xy, t, n_pos: int, n_neg: int, unsure: list) -> int:
    """+1 or -1, after deciding the uncertain cells exactly; raise otherwise."""
    zero = []
    if unsure:
        ids = np.concatenate(unsure)
        for k in ids.tolist():
            a, b, c = (int(v) for v in t[k])
            s = orient2d_exact(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[c, 0], xy[c, 1])
            if s > 0:
                n_pos += 1
            elif s < 0:
                n_neg += 1
            else:
                zero.append(k)
    if not zero and n_neg == 0:
        return 1
    if not zero and n_pos == 0:
        return -1
    _raise_bad_cells(xy, t, zero, n_pos, n_neg)
    raise InternalError("unreachable: cells both valid and invalid")  # pragma: no cover


def _raise_bad_index(t: np.ndarray, n: int) -> None:
    cell = int(np.flatnonzero((t < 0).any(1) | (t >= n).any(1))[0])
    msg = f"cell {cell} refers to point ids {t[cell].tolist()} outside 0..{n - 1}"
    raise InvalidMeshError(msg)


def _raise_bad_cells(xy, t, zero: list, n_pos: int, n_neg: int) -> None:
    """The message for the first offending cell (the slow path, failures only)."""
    rep = np.flatnonzero((t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 0] == t[:, 2]))
    if len(rep):
        msg = f"cell {int(rep[0])} repeats a point: {t[rep[0]].tolist()}"
        raise InvalidMeshError(msg)
    if zero:
        c = min(zero)
        msg = f"cell {c} has zero area (points {t[c].tolist()} are collinear)"
        raise InvalidMeshError(msg)
    from .predicates import orient2d_array

    sign = orient2d_array(xy[t[:, 0], :2], xy[t[:, 1], :2], xy[t[:, 2], :2])
    minority = 1 if n_pos < n_neg else -1
    c = int(np.flatnonzero(sign == minority)[0])
    msg = (
        f"cell {c} is inverted: its orientation differs from {max(n_pos, n_neg)} "
        f"of the {len(t)} cells (points {t[c].tolist()})"
    )
    raise InvalidMeshError(msg)


# numpy >= 1.25 has a fast ``ufunc.at``: both sums of eq. (1) then accumulate
# chunk by chunk as one complex scatter (angle + 1j * 2A), with no mesh-sized
# temporaries.  Older numpy keeps the corner values and runs two bincounts.
_FAST_UFUNC_AT = np.lib.NumpyVersion(np.__version__) >= "1.25.0"


class _AreaSums:
    """Sum of twice the cell areas at each vertex, accumulated chunk by chunk.

    numpy >= 1.25 scatters each chunk into the sums (``ufunc.at``, fast
    there); older numpy keeps every cell's value for one bincount at the end.
    """

    def __init__(self, tris: np.ndarray, n: int) -> None:
        self.tris, self.n = tris, n
        self.acc = np.zeros(n) if _FAST_UFUNC_AT else np.empty((len(tris), 3))

    def add(self, lo: int, cells: np.ndarray, area2: np.ndarray) -> None:
        if _FAST_UFUNC_AT:
            # Row by row (not column by column): each vertex adds its cells in
            # cell order whichever way they turn, so the sums are bit for bit
            # the same for the clockwise and counter-clockwise input.
            np.add.at(self.acc, cells.reshape(-1), np.repeat(area2, 3))
        else:
            self.acc[lo : lo + len(cells)] = area2[:, None]

    def sums(self) -> np.ndarray:
        if _FAST_UFUNC_AT:
            return self.acc
        flat = self.tris.reshape(-1)
        return np.bincount(flat, weights=self.acc.reshape(-1), minlength=self.n)


class _Eq1Sums:
    """Per-bin sums of the corner angles and of twice the cell areas.

    Corner ``j`` of cell ``r`` goes to bin ``slots[r, j]`` (the vertex id, or
    a spare bin ``nbin`` for corners that are not wanted).
    """

    def __init__(self, slots: np.ndarray, nbin: int) -> None:
        self.slots, self.nbin = slots, nbin
        self.buf = np.empty((CHUNK, 3), dtype=np.complex128)
        if _FAST_UFUNC_AT:
            self.acc = np.zeros(nbin + 1, dtype=np.complex128)
        else:
            self.theta = np.empty((len(slots), 3))
            self.area2 = np.empty(len(slots))

    def add(self, lo: int, absdet: np.ndarray, sq: np.ndarray) -> np.ndarray:
        """Account for the chunk of cells starting at row ``lo``; return its angles."""
        k = len(absdet)
        if _FAST_UFUNC_AT:
            w = self.buf[:k]
            _corner_angles(absdet, sq, w.real)
            w.imag[:] = absdet[:, None]
            np.add.at(self.acc, self.slots[lo : lo + k].reshape(-1), w.reshape(-1))
            return w.real
        ang = self.theta[lo : lo + k]
        _corner_angles(absdet, sq, ang)
        self.area2[lo : lo + k] = absdet
        return ang

    def length_scale(self) -> np.ndarray:
        """Eq. (1): ``sqrt(4 sum(A_i / 3) / sum(theta_i))``; nan where no angle."""
        if _FAST_UFUNC_AT:
            acc = self.acc[: self.nbin]
            angle_sum, area_sum = acc.real, acc.imag  # area_sum: sum of 2 A_i
        else:
            flat = self.slots.reshape(-1)
            m = self.nbin + 1
            angle_sum = np.bincount(flat, weights=self.theta.reshape(-1), minlength=m)
            self.theta[:] = self.area2[:, None]  # reuse the buffer: each corner weighs 2 A
            area_sum = np.bincount(flat, weights=self.theta.reshape(-1), minlength=m)
            angle_sum, area_sum = angle_sum[: self.nbin], area_sum[: self.nbin]
        ls = area_sum * (2.0 / 3.0)  # 4 (A_i / 3) = (2 / 3) 2 A_i; in place from here on
        with np.errstate(divide="ignore", invalid="ignore"):
            ls /= angle_sum
            np.sqrt(ls, out=ls)
        ls[angle_sum == 0.0] = np.nan
        return ls


def eq1_length_scale(points, tris, slots: np.ndarray | None = None, nbin: int | None = None):
    """Eq. (1) summed over the corners of ``tris`` into bins (default: vertex ids).

    ``slots`` (m, 3) gives each corner's bin in ``0..nbin`` (``nbin`` itself
    is a discarded spare bin).  No validation: the caller checks the ids.

    Examples
    --------
    >>> pts = np.array([[0.0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    >>> eq1_length_scale(pts, np.array([[0, 1, 2]])).round(4).tolist()
    [0.7425, 0.7425, 0.7425]
    """
    xy = np.asarray(points, dtype=np.float64)
    xy = xy.reshape(len(xy), -1)
    t = np.asarray(tris).reshape(-1, 3)
    cols = _columns(xy, len(t))
    sums = _Eq1Sums(t if slots is None else slots, len(xy) if nbin is None else nbin)
    with np.errstate(all="ignore"):
        for lo in range(0, len(t), CHUNK):
            det, _bound, sq = _chunk_geometry(cols, t[lo : lo + CHUNK])
            sums.add(lo, np.abs(det, out=det), sq)
    return sums.length_scale()


def conforming_length_scale(points, area_sums: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """Eq. (1) at every vertex of a conforming mesh, from its area sums alone.

    In a conforming mesh the angles of the cells around a vertex fill the
    whole turn, so the angle sum of eq. (1) is exactly 2 pi, except at a
    boundary vertex, where they fill the domain's angle between its two
    boundary edges.  Only the area sums then need a pass over the cells, and
    no corner needs an angle: the sums of eq. (1) come out as measured from
    the cells, to rounding.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
    area_sums : (n,) float array
        Sum of twice the areas of the cells at each vertex (0 at a vertex in
        no cell), as :func:`measure_mesh` gives with ``area_sums=True``.
    boundary : (k, 2) int array
        The directed boundary edges of the counter-clockwise cells (the
        domain on their left), each vertex the origin of at most one, as
        :func:`~.meshcheck.check_conforming` returns them.

    Returns
    -------
    (n,) float array
        ``sqrt(4 sum(A_i / 3) / sum(theta_i))``; ``nan`` at a vertex in no cell.

    Examples
    --------
    >>> pts = np.array([[0.0, 0], [1, 0], [0.5, np.sqrt(3) / 2], [1.5, np.sqrt(3) / 2]])
    >>> m = measure_mesh(pts, [[0, 1, 2], [1, 3, 2]], area_sums=True)
    >>> edges = np.array([[0, 1], [1, 3], [3, 2], [2, 0]])
    >>> conforming_length_scale(pts, m.area_sums, edges).round(4).tolist()
    [0.7425, 0.7425, 0.7425, 0.7425]
    """
    xy = np.asarray(points, dtype=np.float64)
    xy = xy.reshape(len(xy), -1)
    ls = area_sums * (2.0 / 3.0 / (2.0 * np.pi))  # 4 (A_i / 3) = (2 / 3) 2 A_i, over 2 pi
    if len(boundary):
        dst = boundary[:, 1]
        ls[dst] = area_sums[dst] * (2.0 / 3.0) / _boundary_angles(xy, boundary)
    with np.errstate(invalid="ignore"):
        np.sqrt(ls, out=ls)
    ls[area_sums == 0.0] = np.nan
    return ls


def _boundary_angles(xy: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """The domain's angle in (0, 2 pi) at the end point of each boundary edge.

    At ``v``, reached by ``u -> v`` and left by ``v -> w``, the domain (on
    the left of both) spans the turn from ``w - v`` counter-clockwise to
    ``u - v``.
    """
    org, dst = boundary[:, 0], boundary[:, 1]
    order = np.argsort(org, kind="stable")
    nxt = dst[order[np.searchsorted(org[order], dst)]]  # the edge leaving each dst
    v = xy[dst, :2]
    a, b = xy[nxt, :2] - v, xy[org, :2] - v
    ang = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])
    ang[ang <= 0.0] += 2.0 * np.pi  # a straight boundary gives +-pi; a slit is refused
    return ang
