"""The curve to insert: a parametric cubic spline or a polyline, addressed by arc length.

A :class:`Curve` is built from control points.  Internally it is a chain of
cubic pieces in the chord-length parameter ``t`` (a polyline is the special
case of straight pieces, where ``t`` *is* the arc length); everything public
is addressed by the arc length ``s`` in ``[0, length]``.  The work is split
by job, one module each, and :class:`Curve` only puts them together:

* :mod:`.spline` -- the fit: cleaned control points, the moment equations
  and their tridiagonal solvers, the pieces' evaluation;
* :mod:`.arclength` -- ``t <-> s`` and the placement queries (points,
  tangents, even sampling at given arc lengths);
* :mod:`.curvequery` -- closest points and self-intersection, on a dense
  sampling the curve keeps once made.

Nothing is remembered of earlier queries: whoever evaluates the curve at
some arc lengths keeps the points (the pipeline carries the placed points
from the placement to the insertion).
"""

from __future__ import annotations

import numpy as np

from .arclength import ArcLength
from .curvequery import CurveQueries
from .spline import KINDS, Pieces, solve_cyclic_tridiagonal, solve_tridiagonal

__all__ = ["KINDS", "Curve", "solve_cyclic_tridiagonal", "solve_tridiagonal"]


class Curve:
    """A planar curve through control points, parameterised by arc length.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array_like of float
        Control points (a z column is dropped).  Consecutive duplicates are
        dropped.
    kind : {"spline", "polyline"}, default: "spline"
        ``"spline"``: parametric cubic interpolating spline in the chord-length
        parameter, not-a-knot end conditions when open, periodic when closed.
        ``"polyline"``: straight pieces; every control point is a corner.
    closed : bool or None, default: None
        ``None`` means closed if and only if the first and last points coincide.
        The duplicate end point of a closed curve is dropped internally.

    Raises
    ------
    InvalidCurveError
        Non-finite coordinates, fewer than 2 distinct points (3 when closed) or
        a wrong shape.

    Examples
    --------
    >>> c = Curve([[0, 0], [1, 0], [1, 1]], kind="polyline")
    >>> c.length, c.corner_s.tolist()
    (2.0, [0.0, 1.0, 2.0])
    >>> c.xy([0.5, 1.5]).tolist()
    [[0.5, 0.0], [1.0, 0.5]]
    """

    def __init__(self, points, kind: str = "spline", closed: bool | None = None) -> None:
        self._pieces = Pieces(points, kind, closed)  # the fit
        self._arc = ArcLength(self._pieces)  # arc length, placement queries
        self._queries = CurveQueries(self._pieces, self._arc)  # closest point, crossings

    # ------------------------------------------------------------ properties
    @property
    def kind(self) -> str:
        return self._pieces.kind

    @property
    def closed(self) -> bool:
        return self._pieces.closed

    @property
    def length(self) -> float:
        """Arc length of the whole curve (the closing piece included)."""
        return self._arc.length

    @property
    def control_points(self) -> np.ndarray:
        """The distinct control points, (n, 2); a closed curve's end point is not repeated."""
        return self._pieces.pts.copy()

    @property
    def control_s(self) -> np.ndarray:
        """Arc length at each control point (and at ``length`` for the closing point)."""
        return self._arc.knot_s.copy()

    @property
    def corner_s(self) -> np.ndarray:
        """Arc lengths of the points that must become curve vertices, ascending.

        A polyline: every control point (both ends included when open).  A
        spline: its two ends, or just ``[0.0]`` when closed.
        """
        return self._arc.corner_s

    @property
    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact bounding box ``(lo, hi)``, two (2,) arrays, of the curve (not of its polygon).

        Examples
        --------
        >>> lo, hi = Curve([[0, 0], [1, 1], [2, 1], [3, 0]]).bbox
        >>> lo.tolist(), bool(hi[1] > 1.0)  # the spline overshoots its middle points
        ([0.0, 0.0], True)
        """
        return self._pieces.bbox()

    def __repr__(self) -> str:
        return (
            f"Curve(kind={self.kind!r}, closed={self.closed}, "
            f"n_points={len(self._pieces.pts)}, length={self.length:.6g})"
        )

    # ------------------------------------------------- placement (arc length)
    def xy(self, s) -> np.ndarray:
        """Points at arc lengths ``s``; (k, 2).

        ``s`` is clipped to ``[0, length]`` on an open curve and taken modulo
        ``length`` on a closed one.

        Examples
        --------
        >>> c = Curve([[0, 0.5], [0.3, 0.4], [0.7, 0.6], [1, 0.5]])
        >>> c.xy([0.0, c.length]).tolist()
        [[0.0, 0.5], [1.0, 0.5]]
        """
        return self._arc.xy(s)

    def tangent(self, s) -> np.ndarray:
        """Unit tangents at arc lengths ``s``; (k, 2).

        At a polyline corner the tangent of the piece that starts there is
        returned (of the last piece at the end of an open polyline).

        Examples
        --------
        >>> Curve([[0, 0], [2, 0], [2, 1]], kind="polyline").tangent([1.0, 2.0]).tolist()
        [[1.0, 0.0], [0.0, 1.0]]
        """
        return self._arc.tangent(s)

    def polyline(self, max_spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Dense sampling: arc lengths and points, ``corner_s`` always included.

        Each piece between consecutive corners is cut into equal arc-length
        steps no longer than ``max_spacing``.  The last sample is the end of the
        curve (``length``); on a closed curve its point repeats the first one.

        Examples
        --------
        >>> s, p = Curve([[0, 0], [1, 0], [1, 3]], kind="polyline").polyline(1.0)
        >>> s.tolist()
        [0.0, 1.0, 2.0, 3.0, 4.0]
        """
        return self._arc.polyline(max_spacing)

    # ------------------------------------------------------- geometric queries
    def turn_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths and points of a sampling that follows the curvature.

        The tangent turns by at most 7.5 degrees between samples (up to 64
        samples per spline piece; a polyline's samples are its corners), so
        the chords stay close to the curve even round tight bends.

        Examples
        --------
        >>> s, p = Curve([[0, 0], [1, 0], [1, 1]], kind="polyline").turn_samples()
        >>> s.tolist(), p.tolist()
        ([0.0, 1.0, 2.0], [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
        """
        return self._queries.turn_samples()

    def closest(self, pts) -> tuple[np.ndarray, np.ndarray]:
        """Closest point on the curve of each query point: ``(s, dist)``, both (k,).

        The nearest segment of a dense sampling is found through blocks of
        segments with bounding boxes (so the cost is about k·sqrt(segments));
        on a spline the parameter is then refined by safeguarded Newton on
        ``(P(t) - q)·P'(t) = 0`` around that segment.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0]], kind="polyline")
        >>> s, d = c.closest([[0.5, 1.0], [3.0, 0.0]])
        >>> s.tolist(), d.tolist()
        ([0.5, 2.0], [1.0, 1.0])
        """
        return self._queries.closest(pts)

    def closest_between(self, pts, s_lo: float, s_hi: float) -> tuple[np.ndarray, np.ndarray]:
        """Closest point on the part of the curve from arc length ``s_lo`` to ``s_hi``.

        As :meth:`closest`, but only points of that part count.  On a closed
        curve the part may wrap through the start (``s_hi <= s_lo``).  The
        returned ``s`` is the curve's own arc length.

        Examples
        --------
        >>> c = Curve([[0, 0], [2, 0], [2, 2]], kind="polyline")
        >>> s, d = c.closest_between([[2.5, 1.0], [3.0, 0.0]], 0.0, 1.5)
        >>> s.tolist(), d.round(6).tolist()
        ([1.5, 1.5], [1.414214, 1.5])
        """
        return self._queries.closest_between(pts, s_lo, s_hi)

    def self_intersects(self) -> bool:
        """Whether the curve meets itself (checked on the segments of a dense sampling).

        Examples
        --------
        >>> Curve([[0, 0], [1, 1], [1, 0], [0, 1]], kind="polyline").self_intersects()
        True
        >>> Curve([[0, 0], [1, 0], [1, 1]], kind="polyline").self_intersects()
        False
        """
        return self._queries.self_intersects()
