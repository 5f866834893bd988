"""Validation of the input mesh: refuse what the engine cannot handle.

All checks are vectorised passes over the arrays; each failure raises
:class:`InvalidMeshError` with the offending cell or point named.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidMeshError
from .predicates import orient2d_array


def planar_coordinates(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Return the (n, 2) xy coordinates and the plane's z value.

    The mesh must lie in one plane z = const (to a tolerance relative to its
    extent); points must be finite.

    Examples
    --------
    >>> xy, z = planar_coordinates(np.array([[0.0, 0, 1], [1, 0, 1], [0, 1, 1]]))
    >>> xy.shape, z
    ((3, 2), 1.0)
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        msg = f"points must be an (n, 2) or (n, 3) array, got shape {pts.shape}"
        raise InvalidMeshError(msg)
    if len(pts) == 0:
        raise InvalidMeshError("the mesh is empty: it has no points")
    bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
    if len(bad):
        msg = f"point {int(bad[0])} has a non-finite coordinate {pts[bad[0]].tolist()}"
        raise InvalidMeshError(msg)
    xy = pts[:, :2]
    if pts.shape[1] == 2:
        return xy, 0.0
    z = pts[:, 2]
    z0 = float(z[0])
    extent = float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 1.0
    dev = np.abs(z - z0)
    far = int(np.argmax(dev))
    if dev[far] > 1e-9 * max(extent, abs(z0), 1e-300):
        msg = (
            f"the mesh is not planar in z: point {far} has z = {z[far]!r} but point 0 has "
            f"z = {z0!r}; only meshes in a plane z = const are supported"
        )
        raise InvalidMeshError(msg)
    return xy, z0


def check_triangles(xy: np.ndarray, tris: np.ndarray) -> int:
    """Check indices and orientation; return +1 (CCW) or -1 (all CW).

    A mesh whose triangles are all clockwise is accepted (the engine works on
    the reversed triangles and reverses its new cells back); mixed
    orientation, zero-area cells and bad indices are refused.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> check_triangles(xy, np.array([[0, 1, 2]])), check_triangles(xy, np.array([[0, 2, 1]]))
    (1, -1)
    """
    tris = np.asarray(tris)
    if tris.ndim != 2 or tris.shape[1] != 3:
        msg = f"triangles must be an (m, 3) array, got shape {tris.shape}"
        raise InvalidMeshError(msg)
    if len(tris) == 0:
        raise InvalidMeshError("the mesh is empty: it has no cells")
    lo, hi = int(tris.min()), int(tris.max())
    if lo < 0 or hi >= len(xy):
        cell = int(np.flatnonzero((tris < 0).any(1) | (tris >= len(xy)).any(1))[0])
        msg = f"cell {cell} refers to point ids {tris[cell].tolist()} outside 0..{len(xy) - 1}"
        raise InvalidMeshError(msg)
    rep = np.flatnonzero(
        (tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])
    )
    if len(rep):
        msg = f"cell {int(rep[0])} repeats a point: {tris[rep[0]].tolist()}"
        raise InvalidMeshError(msg)
    sign = orient2d_array(xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]])
    zero = np.flatnonzero(sign == 0)
    if len(zero):
        c = int(zero[0])
        msg = f"cell {c} has zero area (points {tris[c].tolist()} are collinear)"
        raise InvalidMeshError(msg)
    n_pos = int(np.count_nonzero(sign > 0))
    if n_pos == len(tris):
        return 1
    if n_pos == 0:
        return -1
    minority = 1 if n_pos < len(tris) / 2 else -1
    c = int(np.flatnonzero(sign == minority)[0])
    msg = (
        f"cell {c} is inverted: its orientation differs from {max(n_pos, len(tris) - n_pos)} "
        f"of the {len(tris)} cells (points {tris[c].tolist()})"
    )
    raise InvalidMeshError(msg)
