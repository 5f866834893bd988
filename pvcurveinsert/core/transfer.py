"""Values of the input's point data at new or moved points.

Unchanged points and cells keep their values by slicing, in :mod:`.assemble`
(bit-identical).  New or moved points get the input field interpolated linearly (barycentric)
in the input cell containing them; integer and boolean point arrays, for
which a weighted mean has no meaning, take the value of the nearest vertex of
that cell.  New cells take the value of the input cell containing their
centroid.
"""

from __future__ import annotations

import numpy as np


def interpolate_point_array(
    values: np.ndarray, cell_vertices: np.ndarray, bary: np.ndarray
) -> np.ndarray:
    """Values at points given their containing cells' vertices and weights.

    Parameters
    ----------
    values : (n,) or (n, k) array
        The input point array.
    cell_vertices : (q, 3) int array
        Global vertex ids of the cell containing each query point.
    bary : (q, 3) float array
        Barycentric coordinates of each query point in that cell.

    Examples
    --------
    >>> v = np.array([0.0, 1.0, 2.0])
    >>> interpolate_point_array(v, np.array([[0, 1, 2]]), np.array([[0.5, 0.25, 0.25]]))
    array([0.75])
    """
    values = np.asarray(values)
    if values.dtype.kind in "fc":
        w = bary.reshape(bary.shape + (1,) * (values.ndim - 1))
        return (values[cell_vertices] * w).sum(axis=1).astype(values.dtype, copy=False)
    nearest = cell_vertices[np.arange(len(cell_vertices)), np.argmax(bary, axis=1)]
    return values[nearest]
