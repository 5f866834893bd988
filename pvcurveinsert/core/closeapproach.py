"""Close approaches: the cap on the curves' spacing where parts come close (issue 13).

Where two curves, two parts of one curve (a sharp polyline corner, a U-bend)
or a curve and the domain boundary come closer than the length scale,
points one LS apart on each face each other across a gap smaller than their
spacing: the cells between are slivers the later stages cannot mend.  So the
spacing there shrinks to ``C_CLOSE * lfs`` (DESIGN.md §10, ``C_CLOSE = 1``:
about one spacing across the gap, the cells between near equilateral), with
``lfs`` the local feature size of :func:`.feature_size.local_feature_size`,
graded like the chord-error cap (slope at most :data:`~.chorderror.GRADING`)
so that it shrinks into the close stretch and grows back to LS smoothly.
Where nothing comes closer than LS there is no cap (``None``): the placement
is the paper's, bit for bit.

What counts: the feature size's path rule with ``K = cot(SHARP / 2)``, so the
legs of a corner, a crossing or a boundary crossing count only when sharper
than :data:`SHARP` (20 degrees); blunter ones keep the paper's spacing.

Floors and errors:

* The spacing never falls below :data:`FLOOR` LS.  Near a sharp corner or a
  shallow crossing the feature size falls to 0 at the shared point (``r sin a``
  at distance ``r`` along a leg): the floor applies, the corner's own angle
  forces its cells.
* Where a curve touches or all but touches the boundary (closer than
  :data:`TOUCH` LS: tangent to it, or running along it), the cap is lifted
  back to :data:`TOUCH_SPACING` LS: the wedge between them only thins towards
  the touching point (its angle is about the spacing over the curve's
  radius), and more points a hair from the wall make needles, not better cells.
* Anywhere else -- two curves, or two parts of one curve, closer than
  ``2 FLOOR`` LS without meeting there -- the spacing would have to shrink
  below the floor: an :class:`~.errors.InvalidCurveError` names the place,
  the distance and the other part.
* A kept interface does not shrink the spacing (its edges cannot be split,
  so a finer curve beside it only makes thinner fans of cells; measured in
  ``docs/networks.md``), but a curve closer to one than ``2 FLOOR`` LS where
  it does not cross or meet it is refused the same way.

Everything is computed from the curves, the kept interface edges and the
boundary edges of the band, at about :data:`SAMPLES_PER_LS` samples per
length scale: no pass over the mesh.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .chorderror import graded
from .curve import Curve
from .errors import InvalidCurveError
from .feature_size import local_feature_size
from .interfaces import kept_chains
from .network import find_intersections
from .trimesh import BOUNDARY, CURVE, NEXT, PREV, TriMesh

C_CLOSE = 1.0  # spacing = min(LS, C_CLOSE * lfs): about one spacing across a gap
FLOOR = 1.0 / 64.0  # the smallest spacing, in length scales
TOUCH = 0.125  # closer to the boundary than this (in LS): a touch, or all but one
TOUCH_SPACING = 1.0  # the smallest spacing where the curve touches the boundary, in LS
_ON_WALL_ULPS = 64.0  # an end this many ulps of the coordinates from a wall is on it
_EPS = float(np.finfo(np.float64).eps)
SAMPLES_PER_LS = 4.0  # feature-size samples per length scale along a curve
# A part closer than 2 FLOOR LS is accepted when it is the other leg of a
# corner or crossing at least this sharp: the feature size there is at least
# ``r sin(MIN_ANGLE)`` at distance r (along the curve) from the shared point.
MIN_ANGLE = math.radians(0.5)
# Corners, crossings and boundary crossings sharper than this are close
# approaches (their legs see each other); blunter ones are not (the paper's
# spacing, as before): the feature size's path rule with K = cot(SHARP / 2).
SHARP = math.radians(20.0)
K_CLOSE = 1.0 / math.tan(0.5 * SHARP)
_SIN_SHARP = 1.01 * math.sin(SHARP)


@dataclass(frozen=True)
class SpacingCap:
    """A cap on one curve's spacing: linear between its rows (arc length, spacing).

    Examples
    --------
    >>> cap = SpacingCap(np.array([0.0, 1.0]), np.array([0.1, 0.3]))
    >>> cap(np.array([0.5])).round(12).tolist()
    [0.2]
    """

    s: np.ndarray
    h: np.ndarray

    def __call__(self, s) -> np.ndarray:
        return np.interp(s, self.s, self.h)


def close_approach_caps(
    curves: Sequence,
    field,
    boundary=None,
    kept: Sequence[tuple[int, np.ndarray]] = (),
    *,
    c: float = C_CLOSE,
) -> list[SpacingCap | None]:
    """Per curve, the cap on its spacing where it comes close to something, or None.

    Parameters
    ----------
    curves : sequence of Curve (or SubCurve)
        The curves of one insertion.
    field : callable
        (k, 2) points -> (k,) length scales (the band's frozen field).
    boundary : (m, 2, 2) array_like of float, optional
        Boundary and hole segments near the curves.
    kept : sequence of (int, (k, 2) array)
        Kept interfaces as polylines, with their curve ids
        (:func:`.interfaces.kept_chains`): checked, not capping.
    c : float, default: C_CLOSE
        The spacing is ``min(LS, c * lfs)``.

    Returns
    -------
    list of SpacingCap or None
        None for a curve that nothing approaches closer than ``LS / c``.

    Raises
    ------
    InvalidCurveError
        Two curve parts, or a curve and a kept interface, closer than
        ``2 FLOOR`` LS where they do not meet (naming both and the place);
        the errors of :func:`.network.find_intersections` (curves
        overlapping or touching).

    Examples
    --------
    >>> a = Curve([[0, 0], [1, 0]], kind="polyline")
    >>> b = Curve([[0, 0.05], [1, 0.05]], kind="polyline")
    >>> caps = close_approach_caps([a, b], lambda p: np.full(len(p), 0.1))
    >>> round(float(caps[0](np.array([0.5]))[0]), 12)
    0.05
    >>> close_approach_caps([a], lambda p: np.full(len(p), 0.1))
    [None]
    """
    curves = list(curves)
    if not curves:
        return []
    network = find_intersections(curves)
    fixed = [
        np.union1d(_fixed_s(cv, network, i), _ends_on(cv, boundary)) for i, cv in enumerate(curves)
    ]
    maybe = _maybe_close(curves, field, boundary, network, fixed, c)
    samples, ls = zip(
        *(
            _samples(cv, field, f) if m else (np.zeros(0), np.zeros(0))
            for cv, f, m in zip(curves, fixed, maybe, strict=True)
        ),
        strict=True,
    )
    if any(maybe):
        radius = max(float(np.max(v)) for v in ls if len(v)) / c
        lfs, parts = local_feature_size(
            curves, list(samples), boundary, network, radius=radius, return_parts=True,
            k_path=K_CLOSE,
        )  # fmt: skip
    if kept:  # every curve, also those nothing else comes close to
        full = [
            (si, hi) if m else _samples(cv, field, f)
            for si, hi, cv, f, m in zip(samples, ls, curves, fixed, maybe, strict=True)
        ]
        _refuse_near_kept(curves, [a for a, _ in full], [b for _, b in full], kept, fixed)
    out = []
    for i, cv in enumerate(curves):
        if not maybe[i]:
            out.append(None)
            continue
        s, h, part = samples[i], ls[i], parts[i]
        d = _at_meetings(s, lfs[i], h, fixed[i])
        raw = np.where(c * d < h, c * d, np.inf)
        if not np.any(np.isfinite(raw)):
            out.append(None)
            continue
        floor = FLOOR * h
        low = np.flatnonzero(raw < floor)
        if len(low):
            names = _part_names(i, len(curves), [])
            _refuse_unresolved(i, cv, s, d, part, low, fixed[i], names, h)
            raw[low] = floor[low]
        cap = _clear_of_touches(cv, s, _grade(cv, s, raw), lfs[i], part, h)
        out.append(_as_cap(cv, s, cap))
    return out


def _maybe_close(curves, field, boundary, network, fixed, c) -> list[bool]:
    """Per curve, whether anything may come closer than LS / c: a first search at
    one sample per LS, with the margin of half a step (between two samples the
    distance to anything changes by at most the arc length)."""
    coarse = [_samples(cv, field, f, per_ls=1.0) for cv, f in zip(curves, fixed, strict=True)]
    step = [np.diff(s, append=s[-1:]) if len(s) else s for s, _ in coarse]
    margin = [0.5 * np.maximum(st, np.roll(st, 1)) for st in step]
    radius = max(float(np.max(ls / c + m)) for (_, ls), m in zip(coarse, margin, strict=True))
    lfs = local_feature_size(
        curves, [s for s, _ in coarse], boundary, network, radius=radius, k_path=K_CLOSE
    )
    return [
        bool(np.any(c * (d - m) < ls)) for d, (_, ls), m in zip(lfs, coarse, margin, strict=True)
    ]


def _refuse_near_kept(curves, samples, ls, kept, fixed_new) -> None:
    """A curve closer than 2 FLOOR LS to a kept interface, where it does not cross
    or meet it, is refused (the kept interface does not shrink the spacing: its
    edges cannot be split, so smaller spacing beside it only makes thinner cells).

    Each curve is searched against the kept interfaces alone, as
    :func:`.interfaces.kept_crossings` met them (their crossings are its
    junctions); the band's pieces of the kept chains meet where that search
    did not look (at the band's rim), so a network error here skips the check
    of that curve rather than refuse what the kept record allows.
    """
    kept_curves = [Curve(p, kind="polyline", closed=_ring(p)) for _, p in kept]
    names = _part_names(-1, 1, [cid for cid, _ in kept])
    for i, cv in enumerate(curves):
        try:
            network = find_intersections([cv] + kept_curves)
        except InvalidCurveError:
            continue
        lfs, parts = local_feature_size(
            [cv] + kept_curves,
            [samples[i]] + [np.zeros(0)] * len(kept_curves),
            None,
            network,
            radius=2.0 * FLOOR * float(np.max(ls[i])),
            return_parts=True,
            k_path=K_CLOSE,
        )
        low = np.flatnonzero((parts[0] >= 1) & (lfs[0] < 2.0 * FLOOR * ls[i]))
        if len(low):
            fixed = np.union1d(_fixed_s(cv, network, 0), fixed_new[i])
            _refuse_unresolved(i, cv, samples[i], lfs[0], parts[0], low, fixed, names, ls[i])


def band_walls(mesh: TriMesh, first_id: int) -> tuple[np.ndarray, list[tuple[int, np.ndarray]]]:
    """The band's boundary segments (m, 2, 2) and its kept interfaces as polylines.

    The kept interface edges are the band's curve edges with an id below
    ``first_id`` (the curves of this run are not inserted yet).  One pass
    over the band's half-edges, in numpy.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]])
    >>> walls, kept = band_walls(m, 0)
    >>> walls.shape, kept
    ((3, 2, 2), [])
    """
    cons = np.asarray(mesh.cons, dtype=np.int64)
    alive = np.repeat(np.asarray(mesh.alive, dtype=bool), 3)
    tv = np.asarray(mesh.tv, dtype=np.int64)
    e = np.arange(len(cons))
    t3, i = e - e % 3, e % 3
    a = tv[t3 + np.take(NEXT, i)]
    b = tv[t3 + np.take(PREV, i)]
    xy = np.column_stack([np.asarray(mesh.px), np.asarray(mesh.py)])
    wall = np.flatnonzero(alive & ((cons & BOUNDARY) != 0))
    segments = np.stack([xy[a[wall]], xy[b[wall]]], axis=1)
    ecurve = np.asarray(mesh.ecurve, dtype=np.int64)
    twin = np.asarray(mesh.twin, dtype=np.int64)
    k = alive & ((cons & CURVE) != 0) & (ecurve >= 0) & (ecurve < first_id)
    k &= (twin < 0) | (a < b)  # each edge once
    rows = np.flatnonzero(k)
    if not len(rows):
        return segments, []
    table = np.column_stack([a[rows], b[rows], ecurve[rows]])
    return segments, kept_chains(xy, table)


# ------------------------------------------------------------------ helpers
def _ring(p: np.ndarray) -> bool:
    return len(p) > 3 and bool((p[0] == p[-1]).all())


def _samples(curve, field, fixed, per_ls: float = SAMPLES_PER_LS) -> tuple[np.ndarray, np.ndarray]:
    """About SAMPLES_PER_LS arc lengths per LS along the curve (ends and the
    ``fixed`` points included), and the LS there.

    The LS comes from a first sampling of 1024 intervals; the samples are
    equal steps of ``SAMPLES_PER_LS * integral(ds / LS)``.
    """
    s0, xy0 = curve.polyline(curve.length / 1024.0)
    ls0 = np.asarray(field(xy0), dtype=np.float64)
    inv = 1.0 / ls0
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(s0))])
    n = max(2, int(math.ceil(per_ls * cum[-1])) + 1)
    s = np.interp(np.linspace(0.0, cum[-1], n), cum, s0)
    s[0], s[-1] = 0.0, curve.length
    s = np.union1d(s, fixed)
    if curve.closed:
        s = s[s < curve.length]  # the end is the start again
    return s, np.interp(s, s0, ls0)


def _ends_on(curve, boundary) -> np.ndarray:
    """The arc lengths of an open curve's ends lying on a boundary segment (to
    rounding): a clipped piece's ends, where its part outside was cut off."""
    if curve.closed or boundary is None or not len(boundary):
        return np.zeros(0)
    b = np.asarray(boundary, dtype=np.float64)
    ends = np.array([0.0, curve.length])
    p = curve.xy(ends)
    a, e = b[:, 0], b[:, 1] - b[:, 0]
    ee = np.maximum(np.sum(e * e, axis=1), np.finfo(float).tiny)
    w = np.clip(np.sum((p[:, None, :] - a) * e, axis=2) / ee, 0.0, 1.0)
    dist = np.hypot(*(a + w[..., None] * e - p[:, None, :]).transpose(2, 0, 1)).min(axis=1)
    tol = _ON_WALL_ULPS * _EPS * max(float(np.abs(b).max()), float(np.abs(p).max()), 1e-300)
    return ends[dist <= tol]


def _clear_of_touches(curve, s, cap, lfs, part, ls) -> np.ndarray:
    """Where the curve touches or all but touches the boundary (closer than
    TOUCH LS), the cap is lifted to TOUCH_SPACING LS, and around it to that
    less GRADING times the distance (so the cap stays continuous): the wedge
    between them only thins towards the touching point (its angle there is
    about the spacing over the curve's radius), and a point put a hair from
    the wall would make a needle (see the module docstring)."""
    touch = (part == -1) & (lfs < TOUCH * ls)
    if not touch.any():
        return cap
    lift = np.where(touch, TOUCH_SPACING * ls, 0.0)
    return np.maximum(cap, -_grade(curve, s, -lift))  # max-plus: falls off at the grading


def _at_meetings(s, lfs, ls, fixed) -> np.ndarray:
    """The feature size with 0 at the corners and junctions where the gap closes:
    a neighbouring sample sees a part closer than LS and than ``sin(SHARP)``
    times its distance to the meeting point (the other leg of a sharp corner or
    crossing, not a part beside a blunt one).  The search gives ``inf`` at the
    meeting point itself."""
    d = lfs.copy()
    at = np.flatnonzero(np.isin(s, fixed))
    for k in at.tolist():
        for j in (k - 1, k + 1):
            if 0 <= j < len(s) and lfs[j] < min(ls[j], _SIN_SHARP * abs(s[j] - s[k])):
                d[k] = 0.0
    return d


def _grade(curve, s: np.ndarray, h: np.ndarray) -> np.ndarray:
    """:func:`~.chorderror.graded` of ``h`` at the samples ``s``, through the
    start of a closed curve (three periods, the middle one kept)."""
    if not curve.closed:
        return graded(s, h)
    n, length = len(s), curve.length
    tiled = np.concatenate([s - length, s, s + length])
    return graded(tiled, np.tile(h, 3))[n : 2 * n]


def _as_cap(curve, s: np.ndarray, h: np.ndarray) -> SpacingCap:
    """The rows as a cap (a closed curve's gets a last row at ``s = length``,
    the first one again)."""
    if not curve.closed:
        return SpacingCap(s, h)
    return SpacingCap(np.append(s, curve.length), np.append(h, h[0]))


def _fixed_s(curve, network, i: int) -> np.ndarray:
    """Arc lengths of the points where two parts of the curve meet: a
    polyline's inner corners and the junctions (not a free end)."""
    out = [network.junctions_on(i)[0]]
    if curve.kind == "polyline":
        cs = np.asarray(curve.corner_s, dtype=np.float64)
        out.append(cs if curve.closed else cs[(cs > 0.0) & (cs < curve.length)])
    return np.concatenate(out)


def _part_names(i: int, n_new: int, kept_ids):
    """What part id ``k`` of the feature size is called in a message."""

    def name(k: int) -> str:
        if k == i:
            return "another part of itself"
        if k >= n_new:
            return f"the kept interface {kept_ids[k - n_new]}"
        return f"curve {k}"

    return name


def _refuse_unresolved(i, curve, s, lfs, part, low, fixed, names, ls) -> None:
    """Raise where a part other than the boundary is closer than 2 FLOOR LS and
    not the other leg of a corner or junction of the curve at least MIN_ANGLE sharp."""
    cand = low[part[low] != -1]  # the boundary: the floor, never an error
    if not len(cand):
        return
    if len(fixed):
        r = np.abs(s[cand, None] - fixed[None, :])
        if curve.closed:
            r = np.minimum(r, curve.length - r)
        explained = (lfs[cand, None] >= r * math.sin(MIN_ANGLE)).any(axis=1)
        cand = cand[~explained]
    if not len(cand):
        return
    k = cand[np.argmin(lfs[cand])]
    x, y = curve.xy(np.array([s[k]]))[0]
    what = names(int(part[k]))
    msg = (
        f"curve {i} comes within {lfs[k]:.3g} of {what} near ({x:.10g}, {y:.10g}) "
        f"(arc length {s[k]:.6g}) without meeting it there: closer than {2 * FLOOR:g} length "
        f"scale ({2 * FLOOR * float(ls[k]):.3g} here), too close for the points of both to stay "
        "apart; move them apart, or make them meet (cross or share a point)"
    )
    raise InvalidCurveError(msg)


__all__ = [
    "FLOOR",
    "MIN_ANGLE",
    "SAMPLES_PER_LS",
    "SpacingCap",
    "band_walls",
    "close_approach_caps",
]
