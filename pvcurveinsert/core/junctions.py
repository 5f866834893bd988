"""The fixed points of the curves of one call: where they meet each other and kept interfaces.

One :func:`.network.find_intersections` over the call's curves (after
clipping) and the kept interfaces near them (each kept chain a polyline)
gives every meeting point once, with one coordinate pair.  Each point becomes
a fixed point of every new curve through it, placed there exactly: the
insertion then makes it one vertex shared by all the chains (and splits the
kept edge there, see :func:`.pipeline.insert`).

One curve alone is :func:`.interfaces.kept_crossings`' case (the same
computation, with its own error wording); this module is for two or more.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .interfaces import kept_near, onto_kept_edge, with_midpoints
from .network import find_intersections

FixedPoints = list[list[tuple[float, tuple[float, float]]]]


def call_fixed_points(curves: Sequence, xy: np.ndarray, table: np.ndarray) -> FixedPoints:
    """Per curve, ``(s, (x, y))`` of each point where it meets another curve or a kept edge.

    Parameters
    ----------
    curves : sequence of Curve or SubCurve
        The curves of this call, clipped to the domain (curve ``k`` is the
        ``k``-th; a clipped curve's pieces are curves of their own).
    xy : (n, 2) float array
        The mesh points.
    table : (k, 3) int array
        The kept edges (point, point, curve id), possibly empty.

    Returns
    -------
    list of list of (float, (float, float))
        For curve ``k``, the arc length and the junction's coordinates of
        every junction through it (crossings, shared ends, T-junctions, kept
        interfaces crossed or touched).  A junction's coordinates are the same
        bits on every curve through it.

    Raises
    ------
    InvalidCurveError
        Two curves (or a curve and a kept interface) overlapping along a
        stretch or touching tangentially; the message names both ("curve 1",
        "kept interface 4") and the place.

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> a = Curve([[0.0, 0.0], [2.0, 2.0]], kind="polyline")
    >>> b = Curve([[0.0, 2.0], [2.0, 0.0]], kind="polyline")
    >>> [[(round(s, 6), p) for s, p in f] for f in call_fixed_points([a, b], np.zeros((0, 2)),
    ...                                                                np.zeros((0, 3), int))]
    [[(1.414214, (1.0, 1.0))], [(1.414214, (1.0, 1.0))]]
    """
    n = len(curves)
    kept = kept_near(curves, xy, table)
    names = [f"curve {k}" for k in range(n)] + [f"kept interface {cid}" for cid, _, _ in kept]
    net = find_intersections(list(curves) + [c for _, c, _ in kept], names=names)
    meets: list[list] = [[] for _ in range(n)]
    for index, j in enumerate(net.junctions):
        if len(set(j.curves)) < 2:  # an open curve's two ends meeting: no other curve
            continue
        p = (float(j.xy[0]), float(j.xy[1]))
        new = [(c, float(s)) for c, s in zip(j.curves, j.s, strict=True) if c < n]
        on_kept = [c - n for c in j.curves if c >= n]
        if on_kept and new:  # onto the kept edge as the mesh stores it (as one curve alone)
            cid, _, pts = kept[on_kept[0]]
            c0, s0 = new[0]
            s_ref, p = onto_kept_edge(curves[c0], s0, np.asarray(p), pts, net.tol, (c0, cid))
            new[0] = (c0, float(s_ref))
        tag = kept[on_kept[0]][0] if on_kept else -1 - index  # midpoints between kept ones only
        for c, s in new:
            meets[c].append((s, (float(p[0]), float(p[1])), tag))
    return [with_midpoints(curves[k], meets[k]) for k in range(n)]
