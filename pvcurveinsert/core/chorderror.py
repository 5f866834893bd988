"""The chord-error cap on the curve's spacing (the ``max_chord_error`` option).

The paper takes the spacing of the curve vertices from the mesh alone, eq. (1),
and notes (its Fig. 4f) that a tightly bent curve is then resolved poorly: a
chord between consecutive curve vertices cuts the bend.  With a bound ``b``
(relative to the local length scale LS) the spacing is capped where the curve
bends: a chord of length ``h`` over a bend of curvature ``k`` deviates from it
by about ``k h^2 / 8``, so ``h <= sqrt(8 b LS / k)`` keeps the deviation at or
below ``b LS``.  The cap is then graded, ``|dh/ds| <= GRADING``, so the
spacing shrinks into a bend and grows back to LS smoothly, and equidistribution
(the paper's Gauss–Seidel on eq. 4) runs on ``min(LS, cap)`` unchanged.

Everything is computed on the arc-length table of
:class:`~.equidistribute.CurveLengthScale`; the curvature comes from the
curve's exact unit tangents (the turn between consecutive rows over their
distance), so it is as accurate far from the origin as near it.  A polyline
is never capped: its chords between corners lie on it.
"""

from __future__ import annotations

import numpy as np

# Largest slope of the capped spacing along the curve: neighbouring chords
# differ in length by about this fraction at most.
GRADING = 0.2
# The cap's margin: the sagitta k h^2 / 8 underestimates an arc's (by 7 % at
# h = R), a chord also spans where the curvature is higher than at its
# middle (the grading lets the cap there be up to GRADING h / 2 larger), and
# Gauss–Seidel stops 1 % short of equal intervals.
MARGIN = 0.8 * (1.0 - 0.5 * GRADING)


def curvature(curve, s: np.ndarray) -> np.ndarray:
    """Curvature at the arc lengths ``s`` (ascending), from the turn of the unit tangent.

    Each row gets the larger turn rate of the two table intervals next to it;
    a polyline's curvature is 0 (between corners it is straight).

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> t = np.linspace(0, 2 * np.pi, 17)
    >>> c = Curve(np.c_[2 * np.cos(t), 2 * np.sin(t)])  # a circle of radius 2
    >>> s = np.linspace(0.0, c.length, 200)
    >>> bool(np.allclose(curvature(c, s), 0.5, rtol=2e-2))  # the spline's, not the circle's
    True
    """
    s = np.asarray(s, dtype=np.float64)
    if curve.kind == "polyline" or len(s) < 2:
        return np.zeros(len(s))
    tan = curve.tangent(s)
    a, b = tan[:-1], tan[1:]
    turn = np.arctan2(np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), np.sum(a * b, axis=1))
    rate = turn / np.maximum(np.diff(s), np.finfo(float).tiny)
    out = np.empty(len(s))
    out[0], out[-1] = rate[0], rate[-1]
    out[1:-1] = np.maximum(rate[:-1], rate[1:])
    return out


def spacing_cap(curve, s: np.ndarray, ls: np.ndarray, bound: float) -> np.ndarray:
    """The graded chord-error cap of the spacing at the table rows ``s`` (inf: no cap).

    ``bound`` is the largest chord deviation relative to the local length
    scale ``ls``.  The raw cap ``MARGIN sqrt(8 bound ls / k)`` is graded by
    the min-plus sweeps ``h_i = min_j (h_j + GRADING |s_i - s_j|)`` (one
    cumulative minimum each way; through the end of a closed curve too).

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> t = np.linspace(0, np.pi, 9)
    >>> c = Curve(np.c_[np.cos(t), np.sin(t)])  # radius 1
    >>> s = np.linspace(0.0, c.length, 400)
    >>> cap = spacing_cap(c, s, np.ones(400), 0.01)
    >>> bool(np.all(cap[50:-50] < 0.8 * np.sqrt(0.08) * 1.01))  # about sqrt(8 b R)
    True
    """
    kappa = curvature(curve, s)
    with np.errstate(divide="ignore"):
        raw = np.where(kappa > 0.0, MARGIN * np.sqrt(8.0 * bound * ls / kappa), np.inf)
    if curve.closed:  # grade through the start: three periods, keep the middle one
        n, length = len(s), curve.length
        tiled = np.concatenate([s - length, s, s + length])
        return graded(tiled, np.tile(raw, 3))[n : 2 * n]
    return graded(s, raw)


def graded(s: np.ndarray, h: np.ndarray, slope: float = GRADING) -> np.ndarray:
    """The largest function below ``h`` whose slope in ``s`` is at most ``slope``.

    ``min_j (h_j + slope |s_i - s_j|)``, by a forward and a backward
    cumulative minimum (inf stays inf where nothing caps).

    Examples
    --------
    >>> graded(np.arange(5.0), np.array([9.0, 9.0, 1.0, 9.0, 9.0]), 0.5).tolist()
    [2.0, 1.5, 1.0, 1.5, 2.0]
    """
    fwd = slope * s + np.minimum.accumulate(h - slope * s)
    bwd = -slope * s + np.minimum.accumulate((h + slope * s)[::-1])[::-1]
    return np.minimum(h, np.minimum(fwd, bwd))  # h itself: the sums round by an ulp


__all__ = ["GRADING", "MARGIN", "curvature", "graded", "spacing_cap"]
