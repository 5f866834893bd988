"""``Region`` and ``CurveEdges`` of the pieces: a global labelling from per-rank parts.

Regions are connected across piece boundaries, so no rank can number its cells
alone.  Each rank labels its own output cells (a union-find over its edges that
are no interface: not a curve edge of this call, not between two different
carried ``Region`` values), then shares, for every edge of its piece used by
one own cell only, the edge's end coordinates, the label of its cell and that
cell's carried id.  Every rank receives all of that (a boundary-sized message),
matches the edges of different ranks by their exact end coordinates (an edge
``a -> b`` of one rank is ``b -> a`` of its neighbour), joins the labels across
the matched edges that are no interface, and numbers the regions -- the same
arithmetic on the same data on every rank, so no further exchange is needed.

Numbering (docs/parallel.md): the ranks' components are ordered by (rank, their
smallest own output cell id), the serial rule on the pieces' outputs appended
in rank order.  Without an input ``Region``: ids ``0, 1, ...`` in that order of
each region's first component.  With one: the serial rule exactly -- an
unsplit region keeps its id; of a split one the piece of largest area (summed
over the ranks) keeps it; the others take ``max + 1, ...`` in that order.
"""

from __future__ import annotations

import numpy as np

from ..core import errors, names
from ..core.loopfaces import label_by_loops
from ..core.meshcheck import _loops
from ..core.regions import (
    components,
    mark_mixed_stars,
    mesh_components,
    previous_regions,
    smallest_cells,
)
from .pieces import _keys, _lookup, _pair_keys

# The input Region carried through the engine under a private name: the engine's
# own Region output is a labelling of the gathered band, not the carried ids.
PREVIOUS = "_MPIPreviousRegion"


def input_regions(cell_data: dict) -> np.ndarray | None:
    """This rank's input ``Region`` as int64 (a clear error if it holds no ids), or None.

    Examples
    --------
    >>> input_regions({"Region": np.array([1.0, 2.0])}).tolist(), input_regions({})
    ([1, 2], None)
    """
    if names.REGION not in cell_data:
        return None
    return previous_regions(np.asarray(cell_data[names.REGION]))


def curve_edge_coordinates(points: np.ndarray, table: np.ndarray) -> dict:
    """The engine's ``CurveEdges`` (gathered point ids) as end coordinates, in curve order."""
    table = np.asarray(table, dtype=np.int64).reshape(-1, 3)
    return {
        "a": np.ascontiguousarray(points[table[:, 0], :2], dtype=np.float64),
        "b": np.ascontiguousarray(points[table[:, 1], :2], dtype=np.float64),
        "curve": table[:, 2].copy(),
    }


def _areas(xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    p = xy[tris]
    u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


def label_piece(
    points: np.ndarray, tris: np.ndarray, previous, curve: dict, boundary_points=None
) -> dict:
    """This rank's part: local components of its output cells, what it shares, and
    its ``CurveEdges`` (the curve edges that are edges of its cells, own point ids).

    ``boundary_points`` (optional) are point ids among which every point on the
    piece's boundary is (more do no harm): then only the half-edges between two
    of them or the curve's points are sorted, and the cells are joined through
    their other corners (:func:`~pvcurveinsert.core.regions.smallest_cells`);
    without them every half-edge of the piece is sorted.  The result is the same.

    Examples
    --------
    Two triangles of a square, cut along their shared diagonal:

    >>> pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> cut = curve_edge_coordinates(pts, np.array([[0, 2, 0]]))
    >>> part = label_piece(pts, tris, None, cut)
    >>> part["component"].tolist(), part["curve_edges"].tolist()
    ([0, 1], [[0, 2, 0]])
    """
    xy = np.ascontiguousarray(np.asarray(points, dtype=np.float64)[:, :2])
    tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    n, m = len(xy), len(tris)
    own_keys = _keys(xy)
    ca, cb = _curve_ends_here(xy, own_keys, curve)
    here = (ca >= 0) & (cb >= 0)
    ckey = np.minimum(ca, cb) * n + np.maximum(ca, cb)
    cut_keys = np.unique(ckey[here])  # curve-sized
    dirty = None
    if boundary_points is not None and m:
        dirty = np.zeros(n, dtype=bool)
        dirty[np.asarray(boundary_points, dtype=np.int64)] = True
        dirty[ca[here]] = dirty[cb[here]] = True
        if previous is not None:
            mark_mixed_stars(tris, previous, dirty)
    a, b, cell = _half_edges(tris, dirty)
    # Half-edges sorted by their undirected key: twins are neighbours in the order.
    key = np.minimum(a, b) * n + np.maximum(a, b)
    srt = np.argsort(key, kind="stable")
    k = key[srt]
    same = k[1:] == k[:-1]
    h1, h2 = srt[:-1][same], srt[1:][same]
    lone = np.ones(len(k), dtype=bool)
    lone[1:] &= ~same
    lone[:-1] &= ~same
    ho = srt[lone]  # half-edges of one own cell: the piece's boundary
    on_piece = here & _in_sorted(k, ckey)  # the curve edges that are edges of own cells
    table = np.column_stack([ca, cb, curve["curve"]])[on_piece]
    comp = None
    if dirty is not None and previous is None:  # the faces of the curves, if they tell
        cut_edges = np.column_stack([ca, cb])[on_piece]
        comp = _by_geometry(xy, tris, np.column_stack([a[ho], b[ho]]), cut_edges)
    if comp is None:
        cut = _in_sorted(cut_keys, key[h1])
        if previous is not None:
            cut |= previous[cell[h1]] != previous[cell[h2]]
        if dirty is None:
            root = components(m, cell[h1][~cut], cell[h2][~cut])  # the smallest cell of each
        else:
            root = smallest_cells(tris, dirty, n, cell[h1][~cut], cell[h2][~cut])
        is_root = root == np.arange(m)
        comp = (np.cumsum(is_root) - 1)[root]  # components numbered by their smallest cell
    else:  # numbered by smallest cell: a component's first cell has a new highest number
        top = np.maximum.accumulate(comp)
        is_root = np.ones(m, dtype=bool)
        is_root[1:] = top[1:] > top[:-1]
    roots = np.flatnonzero(is_root)
    share = {
        "edges": _pair_keys(own_keys[a[ho]], own_keys[b[ho]]),
        "label": comp[cell[ho]],
        "curve": _in_sorted(cut_keys, key[ho]),
        "prev": previous[cell[ho]] if previous is not None else None,
        "components": len(roots),
        "comp_prev": previous[roots] if previous is not None else None,
        "comp_area": (
            np.bincount(comp, weights=_areas(xy, tris), minlength=len(roots))
            if previous is not None
            else None
        ),
    }
    return {"component": comp, "share": share, "curve_edges": table.astype(np.int64)}


def _by_geometry(xy: np.ndarray, tris: np.ndarray, boundary: np.ndarray, cut: np.ndarray):
    """Components numbered by smallest cell from the faces of the curves
    (:func:`~pvcurveinsert.core.loopfaces.label_by_loops`), for a piece that is one
    piece (Euler's formula) with no pinched vertex (one boundary edge leaves each
    boundary point); None where that does not hold or the curves are not loops
    and chords of the piece (then the caller joins the cells)."""
    n, m = len(xy), len(tris)
    if not len(boundary) or np.bincount(boundary[:, 0], minlength=n).max() > 1:
        return None
    used = np.zeros(n, dtype=bool)
    used[tris.reshape(-1)] = True
    loops = len(_loops(boundary)[0])
    if mesh_components(int(np.count_nonzero(used)), m, loops, len(boundary)) != 1:
        return None
    p = xy[tris[0]]  # the cells turn one way: the boundary as counter-clockwise cells give it
    if (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) < (p[1, 1] - p[0, 1]) * (p[2, 0] - p[0, 0]):
        boundary = boundary[:, ::-1]
    faces = label_by_loops(tris, xy, cut, np.unique(boundary), (xy, boundary))
    return None if faces is None else faces.astype(np.int64)


def _half_edges(tris: np.ndarray, dirty: np.ndarray | None):
    """Ends and cell of every half-edge (``t0 -> t1, t1 -> t2, t2 -> t0`` per cell), or,
    with ``dirty``, of those between two dirty points only: the piece's boundary, the
    interfaces and the joins no clean corner makes are all among them."""
    if dirty is None:
        cell = np.repeat(np.arange(len(tris), dtype=np.int64), 3)
        return tris.reshape(-1), tris[:, [1, 2, 0]].reshape(-1), cell
    cand = np.flatnonzero(np.count_nonzero(dirty[tris], axis=1) >= 2)
    t = tris[cand]
    a, b = t.reshape(-1), t[:, [1, 2, 0]].reshape(-1)
    both = dirty[a] & dirty[b]
    return a[both], b[both], np.repeat(cand, 3)[both]


def _in_sorted(sorted_values: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``np.isin`` for a sorted first array, by binary search (no hashing, no sort)."""
    if len(sorted_values) == 0:
        return np.zeros(len(values), dtype=bool)
    at = np.minimum(np.searchsorted(sorted_values, values), len(sorted_values) - 1)
    return sorted_values[at] == values


def _curve_ends_here(xy: np.ndarray, own_keys: np.ndarray, curve: dict):
    """Own point ids of the curve edges' ends (-1 where not in this piece).

    The curve is band-sized: its end x values, sorted, pick the few own points that
    can match, and only those are compared by their full coordinate keys.
    """
    c = len(curve["a"])
    ends = np.concatenate([curve["a"], curve["b"]]).reshape(-1, 2)
    if c == 0 or len(xy) == 0:
        return np.full(c, -1, dtype=np.int64), np.full(c, -1, dtype=np.int64)
    ekeys = _keys(ends)
    uniq, inv = np.unique(ekeys, return_inverse=True)
    cand = np.flatnonzero(_in_sorted(np.unique(ends[:, 0]), xy[:, 0]))
    at = _lookup(uniq, own_keys[cand])
    where = np.full(len(uniq), -1, dtype=np.int64)
    where[at[at >= 0]] = cand[at >= 0]
    pid = where[inv.reshape(-1)]
    return pid[:c], pid[c:]


def global_ids(shares: list[dict], previous_max: int | None) -> list[np.ndarray]:
    """Every rank's components' final ``Region`` ids (the same on every rank).

    ``shares`` are the ranks' ``label_piece(...)["share"]`` in rank order;
    ``previous_max`` the largest input ``Region`` over all ranks (None without one).
    """
    counts = np.array([s["components"] for s in shares], dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(counts)])
    total = int(start[-1])
    edges = np.concatenate([s["edges"] for s in shares])
    node = np.concatenate([s["label"] + start[r] for r, s in enumerate(shares)]).astype(np.int64)
    curve = np.concatenate([s["curve"] for s in shares])
    # The reversed key of each edge: its twin on a neighbouring rank, if any.
    raw = edges.view(np.uint8).reshape(-1, 32)
    rev = np.ascontiguousarray(np.concatenate([raw[:, 16:], raw[:, :16]], axis=1))
    rev = rev.view(np.dtype((np.void, 32))).reshape(-1)
    order = np.argsort(edges, kind="stable")
    at = _lookup(edges[order], rev)
    i = np.flatnonzero(at >= 0)
    j = order[at[i]]
    keep = ~(curve[i] | curve[j])
    if previous_max is not None:
        prev = np.concatenate([s["prev"] for s in shares])
        keep &= prev[i] == prev[j]
    root = components(total, node[i[keep]], node[j[keep]])  # smallest node: first component
    heads, region = np.unique(root, return_inverse=True)
    region = region.reshape(-1)
    if previous_max is None:
        ids = np.arange(len(heads), dtype=np.int64)
    else:
        comp_prev = np.concatenate([s["comp_prev"] for s in shares]).astype(np.int64)
        area = np.bincount(
            region, weights=np.concatenate([s["comp_area"] for s in shares]), minlength=len(heads)
        )
        ids = _renumber(comp_prev[heads], area, previous_max)
    if len(ids) and (ids.max() > np.iinfo(np.int32).max or ids.min() < np.iinfo(np.int32).min):
        raise errors.InvalidMeshError("the Region ids do not fit in int32")
    final = ids[region]
    return [final[start[r] : start[r + 1]] for r in range(len(shares))]


def _renumber(old: np.ndarray, area: np.ndarray, top: int) -> np.ndarray:
    """Ids of regions (in numbering order) carrying ``old`` ids: an id held by one
    region stays; of several, the largest area keeps it (ties: the first), the
    others take ``top + 1, ...`` in numbering order."""
    ids = old.copy()
    _, count = np.unique(old, return_counts=True)
    if not np.any(count > 1):
        return ids
    order = np.lexsort((np.arange(len(old)), -area, old))
    first = np.ones(len(order), dtype=bool)
    first[1:] = old[order][1:] != old[order][:-1]
    losers = np.sort(order[~first])
    ids[losers] = top + 1 + np.arange(len(losers))
    return ids
