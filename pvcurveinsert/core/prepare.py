"""Check and prepare the inputs of a run: the mesh arrays and the curves.

Everything the engine refuses is refused here, before any work, with a
message that names the problem.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .curve import Curve
from .errors import CurveInsertError, InvalidCurveError
from .meshcheck import check_triangles, planar_coordinates
from .options import Options


def prepare_mesh(points, triangles) -> tuple[np.ndarray, float, np.ndarray, int]:
    """Validate the mesh; return (xy, z0, CCW triangles, input orientation).

    Examples
    --------
    >>> xy, z0, tris, orientation = prepare_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 2, 1]])
    >>> tris.tolist(), orientation
    ([[1, 2, 0]], -1)
    """
    xy, z0 = planar_coordinates(points)
    tris = np.asarray(triangles, dtype=np.int64)
    orientation = check_triangles(xy, tris)
    work = tris if orientation > 0 else np.ascontiguousarray(tris[:, ::-1])
    return xy, z0, work, orientation


def prepare_curves(
    curves: Sequence, options: Options, xy: np.ndarray, tris: np.ndarray
) -> list[Curve]:
    """The curves to insert, validated.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> [c.kind for c in prepare_curves([[[0.2, 0.2], [0.8, 0.7]]], Options(), xy, None)]
    ['spline']
    """
    objs = [Curve(c, kind=options.kind, closed=options.closed) for c in curves]
    if not objs:
        raise CurveInsertError("no curve was given")
    for k, c in enumerate(objs):
        if c.self_intersects():
            msg = (
                f"curve {k} intersects itself: a curve inserted as a chain of edges must be "
                "simple (split it into pieces that do not cross)"
            )
            raise InvalidCurveError(msg)
    return objs
