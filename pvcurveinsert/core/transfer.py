"""Values of the input's point and cell data on the new and changed points and cells.

Unchanged points and cells keep their values by slicing, in :mod:`.assemble`
(bit-identical).  New or moved points get the input field interpolated
linearly (barycentric) in the input cell containing them; integer, boolean
and string point arrays, for which a weighted mean has no meaning, take the
value of the vertex of that cell with the largest barycentric weight.

Cell data of the new cells (option ``cell_data_transfer``):

``"conservative"`` (the default)
    Each new or changed band cell is intersected exactly with the input cells
    it covers (:mod:`.overlap`).  A floating-point (or complex) array is read
    as a cell average -- a density -- and gets the overlap-weighted mean, so
    that the sum of value times area over the band is what it was, to
    rounding.  Every other array (integers, booleans, strings: ids and
    categories) gets the value of the input cell with the largest overlap;
    that overlap lies inside the new cell, so on the new cell's own side of
    the curve (ties: the smallest input cell id).
``"parent"``
    The value of the input cell containing the new cell's centroid (the
    behaviour before the option; cheaper, not conservative).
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
    >>> interpolate_point_array(np.array(["a", "b", "c"]), np.array([[0, 1, 2]]),
    ...                         np.array([[0.2, 0.5, 0.3]])).tolist()
    ['b']
    """
    values = np.asarray(values)
    if values.dtype.kind in "fc":
        w = bary.reshape(bary.shape + (1,) * (values.ndim - 1))
        return (values[cell_vertices] * w).sum(axis=1).astype(values.dtype, copy=False)
    nearest = cell_vertices[np.arange(len(cell_vertices)), np.argmax(bary, axis=1)]
    return values[nearest]


def is_density(values: np.ndarray) -> bool:
    """Whether a cell array is averaged by area (floats) or taken whole (the rest).

    Examples
    --------
    >>> is_density(np.zeros(2)), is_density(np.zeros(2, dtype=np.int32))
    (True, False)
    """
    return np.asarray(values).dtype.kind in "fc"


def overlap_mean(
    values: np.ndarray, new: np.ndarray, old: np.ndarray, weight: np.ndarray, n_new: int
) -> np.ndarray:
    """Overlap-weighted mean of a cell array on ``n_new`` new cells.

    Parameters
    ----------
    values : (m,) or (m, k) float array
        The input cell array.
    new, old : (p,) int arrays
        The pairs: new cell ``new[r]`` overlaps input cell ``old[r]``...
    weight : (p,) float array
        ...by this area.  Every new cell must have a pair.
    n_new : int
        Number of new cells.

    Examples
    --------
    >>> overlap_mean(np.array([1.0, 3.0]), np.array([0, 0, 1]), np.array([0, 1, 1]),
    ...              np.array([1.0, 1.0, 2.0]), 2).tolist()
    [2.0, 3.0]
    """
    values = np.asarray(values)
    if len(new) > 1 and (new[1:] < new[:-1]).any():
        order = np.argsort(new, kind="stable")
        new, old, weight = new[order], old[order], weight[order]
    total = np.bincount(new, weights=weight, minlength=n_new)
    # Where all the input cells a new cell overlaps hold one value, it gets that
    # value exactly (a mean of equal numbers need not round back to them).
    starts = np.flatnonzero(np.concatenate([[True], new[1:] != new[:-1]])) if len(new) else new
    flat = values.reshape(len(values), -1)
    out = np.empty((n_new, flat.shape[1]), dtype=np.result_type(values.dtype, np.float64))
    for c in range(flat.shape[1]):  # components (a handful), not cells
        col = flat[old, c]
        if col.dtype.kind == "c":
            re = np.bincount(new, weights=weight * col.real, minlength=n_new)
            im = np.bincount(new, weights=weight * col.imag, minlength=n_new)
            out[:, c] = (re + 1j * im) / total
        else:
            out[:, c] = np.bincount(new, weights=weight * col, minlength=n_new) / total
        if len(starts):
            same = np.minimum.reduceat(col, starts) == np.maximum.reduceat(col, starts)
            out[new[starts[same]], c] = col[starts[same]]
    return out.reshape((n_new,) + values.shape[1:]).astype(values.dtype, copy=False)


def largest_overlap(new: np.ndarray, old: np.ndarray, weight: np.ndarray, n_new: int) -> np.ndarray:
    """For each new cell, the input cell it overlaps most (ties: the smallest id).

    Examples
    --------
    >>> largest_overlap(np.array([0, 0, 1]), np.array([4, 2, 2]), np.array([1.0, 1.0, 3.0]), 2)
    array([2, 2])
    """
    order = np.lexsort((old, -weight, new))
    first = np.ones(len(order), dtype=bool)
    first[1:] = new[order][1:] != new[order][:-1]
    out = np.full(n_new, -1, dtype=np.int64)
    out[new[order][first]] = old[order][first]
    return out
