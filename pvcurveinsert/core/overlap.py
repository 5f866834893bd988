"""Exact overlap areas of two sets of triangles (the conservative transfer's weights).

Each candidate pair (found by bounding boxes on a uniform grid,
:func:`.meshcheck.box_pairs`) is clipped by Sutherland--Hodgman: the first
triangle against the three half-planes of the second.  A triangle clipped by a
triangle has at most six vertices, so every pair is carried in fixed-size
arrays and all pairs are clipped at once -- no Python loop over pairs.
"""

from __future__ import annotations

import numpy as np

from .meshcheck import box_pairs

_MAX = 9  # vertices a clipped polygon may hold on the way (6 suffice at the end)


def clip_areas(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """Area of the intersection of ``subject[k]`` and ``clip[k]`` for every ``k``.

    Parameters
    ----------
    subject, clip : (k, 3, 2) float arrays
        Counter-clockwise triangles.

    Returns
    -------
    (k,) float64, each in ``[0, min(area(subject), area(clip))]`` up to rounding.

    Examples
    --------
    >>> s = np.array([[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]])
    >>> c = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]])
    >>> clip_areas(s, c).tolist(), clip_areas(c, s).tolist()
    ([0.5], [0.5])
    """
    subject = np.asarray(subject, dtype=np.float64)
    clip = np.asarray(clip, dtype=np.float64)
    k = len(subject)
    poly = np.zeros((k, _MAX, 2))
    poly[:, :3] = subject
    count = np.full(k, 3, dtype=np.int64)
    rows = np.arange(k)
    for j in range(3):
        a, b = clip[:, j], clip[:, (j + 1) % 3]
        poly, count = _clip_half_plane(poly, count, a, b, rows)
    return _polygon_area(poly, count)


def _clip_half_plane(poly, count, a, b, rows):
    """Keep the part of each polygon left of the directed line ``a -> b``."""
    k, n = poly.shape[:2]
    edge = b - a
    side = edge[:, None, 0] * (poly[:, :, 1] - a[:, None, 1]) - edge[:, None, 1] * (
        poly[:, :, 0] - a[:, None, 0]
    )
    idx = np.arange(n)
    valid = idx[None, :] < count[:, None]
    nxt = np.where(idx[None, :] + 1 < count[:, None], idx[None, :] + 1, 0)
    side_next = np.take_along_axis(side, nxt, axis=1)
    p_next = np.take_along_axis(poly, nxt[:, :, None], axis=1)
    inside = side >= 0.0
    inside_next = side_next >= 0.0
    cross = valid & (inside != inside_next)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = side / (side - side_next)
    t = np.where(cross, np.clip(t, 0.0, 1.0), 0.0)
    point = poly + t[:, :, None] * (p_next - poly)
    # Each vertex yields itself (if inside) then the crossing to the next (if any).
    out = np.empty((k, 2 * n, 2))
    out[:, 0::2] = poly
    out[:, 1::2] = point
    keep = np.empty((k, 2 * n), dtype=bool)
    keep[:, 0::2] = valid & inside
    keep[:, 1::2] = cross
    new_count = keep.sum(axis=1)
    if new_count.max(initial=0) > _MAX:  # pragma: no cover - convex clipping cannot
        raise RuntimeError("a clipped triangle has more than 9 vertices")
    order = np.argsort(~keep, axis=1, kind="stable")[:, :_MAX]
    return np.take_along_axis(out, order[:, :, None], axis=1), new_count


def _polygon_area(poly: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Shoelace area of each polygon's first ``count`` vertices (0 below 3)."""
    n = poly.shape[1]
    idx = np.arange(n)
    valid = idx[None, :] < count[:, None]
    nxt = np.where(idx[None, :] + 1 < count[:, None], idx[None, :] + 1, 0)
    q = np.take_along_axis(poly, nxt[:, :, None], axis=1)
    # Relative to the first vertex: no cancellation from far-away coordinates.
    o = poly[:, :1]
    p0, q0 = poly - o, q - o
    term = p0[:, :, 0] * q0[:, :, 1] - p0[:, :, 1] * q0[:, :, 0]
    area = 0.5 * np.where(valid, term, 0.0).sum(axis=1)
    return np.where(count >= 3, np.maximum(area, 0.0), 0.0)


def triangle_overlaps(
    first: np.ndarray, second: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every pair of overlapping triangles of two sets, with its overlap area.

    Parameters
    ----------
    first, second : (k, 3, 2), (l, 3, 2) float arrays
        Counter-clockwise triangles.

    Returns
    -------
    i, j : int64 arrays
        Indices into ``first`` and ``second`` of the pairs with a positive overlap.
    area : float64 array
        The overlap areas.

    Examples
    --------
    >>> sq = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> a = sq[[[0, 1, 2], [0, 2, 3]]]   # the square cut along one diagonal
    >>> b = sq[[[0, 1, 3], [1, 2, 3]]]   # ... and along the other
    >>> i, j, w = triangle_overlaps(a, b)
    >>> [(int(x), int(y), float(z)) for x, y, z in zip(i, j, w)]
    [(0, 0, 0.25), (0, 1, 0.25), (1, 0, 0.25), (1, 1, 0.25)]
    """
    first = np.asarray(first, dtype=np.float64)
    second = np.asarray(second, dtype=np.float64)
    i, j = box_pairs(first.min(axis=1), first.max(axis=1), second.min(axis=1), second.max(axis=1))
    if len(i):
        lo1, hi1 = first[i].min(axis=1), first[i].max(axis=1)
        lo2, hi2 = second[j].min(axis=1), second[j].max(axis=1)
        touch = np.all((lo1 <= hi2) & (lo2 <= hi1), axis=1)
        i, j = i[touch], j[touch]
    # Clipped about the pair's own corner: far from the origin (1e6, say) the
    # shoelace sums of absolute coordinates would lose the area of a small cell.
    origin = first[i][:, :1, :]
    area = clip_areas(first[i] - origin, second[j] - origin)
    keep = area > 0.0
    return i[keep], j[keep], area[keep]
