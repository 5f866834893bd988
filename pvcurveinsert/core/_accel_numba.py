"""numba twins of the numpy whole-mesh passes (optional; see :mod:`._accel`).

Each kernel repeats the arithmetic of its numpy original operation by
operation -- the same subtractions, products and sums in the same order --
in one loop over the cells instead of a dozen array passes, so its numbers
are bit for bit the numpy path's: numba is used without ``fastmath`` (no
reassociation, no fused multiply-add) and without parallel loops (no
reordered sums).  The ``atan2`` of the smallest angle is left to numpy, the
kernel only writes its two arguments: numpy's and the C library's ``atan2``
need not round alike.

This module imports without numba (the kernels are then missing and
``njit`` is None), so that collecting its doctests never fails.
"""

from __future__ import annotations

try:
    from numba import njit
except ImportError:  # the numpy path runs; see _accel.kernels
    njit = None

if njit is not None:

    @njit(cache=True, nogil=True)
    def _nan_min(a: float, b: float) -> float:
        """``np.minimum`` of two floats: a NaN wins."""
        return a if (a < b or a != a) else b

    @njit(cache=True, nogil=True)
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
