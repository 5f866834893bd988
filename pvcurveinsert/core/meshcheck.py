"""Validation of the input mesh: refuse what the engine cannot handle.

All checks are vectorised passes over the arrays (the cell checks are the
chunked pass of :mod:`.measure`); each failure raises
:class:`InvalidMeshError` with the offending cell or point named.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidMeshError
from .measure import measure_mesh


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
    # Two reductions over the points decide everything; the slow searches for
    # the offending point run only when there is one (nan propagates in min/max).
    # (Per column: numpy reduces a strided 1-d column ~20x faster than axis=0.)
    lo = np.array([pts[:, k].min() for k in range(pts.shape[1])])
    hi = np.array([pts[:, k].max() for k in range(pts.shape[1])])
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
        msg = f"point {int(bad[0])} has a non-finite coordinate {pts[bad[0]].tolist()}"
        raise InvalidMeshError(msg)
    xy = pts[:, :2]
    if pts.shape[1] == 2:
        return xy, 0.0
    z0 = float(pts[0, 2])
    extent = float(np.max(hi[:2] - lo[:2])) if len(xy) > 1 else 1.0
    if max(hi[2] - z0, z0 - lo[2]) > 1e-9 * max(extent, abs(z0), 1e-300):
        z = pts[:, 2]
        far = int(np.argmax(np.abs(z - z0)))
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
    return measure_mesh(xy, tris, min_angle=False, length_scale=False).orientation
