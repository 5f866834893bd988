"""numba twins of the numpy whole-mesh passes (optional; see :mod:`._accel`).

Each kernel repeats the arithmetic of its numpy original operation by
operation -- the same subtractions, products and sums in the same order --
in one loop over the cells instead of a dozen array passes, so its numbers
are bit for bit the numpy path's: numba is used without ``fastmath`` (no
reassociation, no fused multiply-add) and without parallel loops (no
reordered sums).  The ``atan2`` of the smallest angle is left to numpy, the
kernel only writes its two arguments: numpy's and the C library's ``atan2``
need not round alike.

Every kernel has one signature (any strides, int64 ids, float64
coordinates), compiled once and cached on disk: the callers hand over
other types to the numpy path instead of compiling another variant.
This module imports without numba (the kernels are then missing and
``njit`` is None), so that collecting its doctests never fails.
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit, types
except ImportError:  # the numpy path runs; see _accel.kernels
    njit = None

if njit is not None:
    # Inputs are read only (any strides, also numpy's read-only arrays); outputs C order.
    _XY = types.Array(types.float64, 2, "A", readonly=True)
    _IDS = types.Array(types.int64, 2, "A", readonly=True)
    _MASK = types.Array(types.boolean, 1, "A", readonly=True)
    _F, _I, _B = types.float64, types.int64, types.boolean
    _OUT_F, _OUT_I, _OUT_B = types.float64[::1], types.int64[::1], types.boolean[::1]

    @njit("float64(float64, float64)", cache=True, nogil=True)
    def _nan_min(a: float, b: float) -> float:
        """``np.minimum`` of two floats: a NaN wins."""
        return a if (a < b or a != a) else b

    @njit(
        types.Tuple((_B, _I, _I, _I))(
            _XY, _IDS, _I, _I, _F, _OUT_F, _OUT_F, _OUT_F, _B, _B, _OUT_I
        ),
        cache=True,
        nogil=True,
    )
    def measure_chunk(xy, t, lo, hi, bound_factor, y, x, area, want_angle, want_area, unsure):
        """Cells ``lo:hi`` of the measuring pass of :func:`.measure.measure_mesh`.

        For cell ``r`` it writes the two arguments of the smallest angle's
        ``atan2`` to ``y[r - lo]`` and ``x[r - lo]`` (if ``want_angle``), adds
        twice its area to ``area`` at each corner in corner order (if
        ``want_area``) and counts its orientation against the error bound;
        the ids of the cells the bound leaves uncertain go to ``unsure``.
        Returns ``(ok, n_pos, n_neg, n_unsure)``; ``ok`` is False, and
        nothing is measured, if an id of these cells is outside the points.
        """
        n = xy.shape[0]
        for r in range(lo, hi):
            for j in range(3):
                if t[r, j] < 0 or t[r, j] >= n:
                    return False, 0, 0, 0
        n_pos = n_neg = n_unsure = 0
        for r in range(lo, hi):
            a, b, c = t[r, 0], t[r, 1], t[r, 2]
            x0, y0, x1, y1, x2, y2 = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[c, 0], xy[c, 1]
            ux, uy = x2 - x1, y2 - y1  # as _chunk_geometry: opposite corner 0
            vx, vy = x0 - x2, y0 - y2
            wx, wy = x1 - x0, y1 - y0
            det = ux * vy - uy * vx
            sq0 = ux * ux + uy * uy
            sq1 = vx * vx + vy * vy
            sq2 = wx * wx + wy * wy
            bound = (sq0 + sq1) * bound_factor
            if det > bound:
                n_pos += 1
            elif -det > bound:
                n_neg += 1
            else:
                unsure[n_unsure] = r
                n_unsure += 1
            absdet = abs(det)
            if want_angle:  # as _smallest_angle
                total = sq0 + sq1 + sq2
                short = _nan_min(_nan_min(sq0, sq1), sq2)
                y[r - lo] = absdet + absdet
                x[r - lo] = total - (short + short)
            if want_area:  # as _AreaSums.add: the corners of a cell in order
                area[a] += absdet
                area[b] += absdet
                area[c] += absdet
        return True, n_pos, n_neg, n_unsure

    @njit(
        types.Tuple((_B, _OUT_B))(_XY, _MASK, _I, _F, _F, _F, _F, _F, _F, _F),
        cache=True,
        nogil=True,
    )
    def points_near(xy, flat, width, lo0, lo1, hi0, hi1, side, top_i, top_j):
        """``(ok, near)``: the point pass of :func:`.band.points_near` once its grid is made.

        A point outside the box ``lo``--``hi`` is not near; one inside is
        near if its square of the grid (clipped to ``top_i``, ``top_j``, as
        ``np.clip`` does there) is marked.  Inside the box the square's
        indices are never negative, so the truncation is numpy's ``astype``.
        ``ok`` is False for a NaN coordinate (numpy's gather fails on it).
        """
        n = xy.shape[0]
        near = np.zeros(n, dtype=np.bool_)
        for p in range(n):
            x, y = xy[p, 0], xy[p, 1]
            if x >= lo0 and x <= hi0 and y >= lo1 and y <= hi1:
                fi = min((x - lo0) / side, top_i)
                fj = min((y - lo1) / side, top_j)
                near[p] = flat[(int(fj) + 1) * width + int(fi) + 1]
            elif x != x or y != y:
                return False, near
        return True, near

    @njit(types.Tuple((_B, _OUT_I))(_IDS, _MASK), cache=True, nogil=True)
    def cells_touching(t, mark):
        """``(ok, ids)``: the cells with a marked vertex (:func:`.band._cells_touching`);
        ``ok`` is False for an id outside ``mark``."""
        n = len(mark)
        m = t.shape[0]
        hit = np.empty(m, dtype=np.int64)
        k = 0
        for r in range(m):
            a, b, c = t[r, 0], t[r, 1], t[r, 2]
            if a < 0 or a >= n or b < 0 or b >= n or c < 0 or c >= n:
                return False, hit[:0].copy()
            if mark[a] or mark[b] or mark[c]:
                hit[k] = r
                k += 1
        return True, hit[:k].copy()
