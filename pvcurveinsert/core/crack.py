"""Cracks: open the inserted curves, so that the cells on their two sides share no edge.

With ``crack=True`` the curves are first inserted as chains of edges like any
interface; then, on the assembled output arrays, every vertex of a crack is
duplicated once per *sector* of its star -- the cells around it that are
connected without crossing a crack edge.  A vertex inside the domain at the
open end of a crack (a *tip*) has one sector and stays one point; a crack
vertex on the boundary, or inside a crack, has two or more.  The first sector
(the one holding the smallest output cell) keeps the point's id; the others
get new points appended after the last one, at the same coordinates and with
copies of its point data.  Only cells in those other sectors change: each
gets the new id in place of the old one.

All of it is vectorised over the band's cells (the only cells a crack vertex
is in: the pipeline makes sure no crack vertex is on the band's rim); no
whole-mesh pass, so every cell away from the crack keeps its index and its
bits.  The half-edge tables are not involved: the band mesh is finished by
the time the output arrays are made.

Examples
--------
Two cells sharing the edge 0-2; the crack runs along it from boundary to boundary,
so both its ends are duplicated and the cells fall apart:

>>> tris = np.array([[0, 1, 2], [0, 2, 3]])
>>> opened = open_cracks(tris, 4, np.array([0, 1]), [np.array([0, 2])], [7])
>>> opened.triangles.tolist(), opened.copied.tolist()
([[0, 1, 2], [4, 5, 3]], [0, 2])
>>> opened.faces.tolist()
[[4, 5, 7], [0, 2, 7]]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import InvalidCurveError


@dataclass
class OpenedCracks:
    """What :func:`open_cracks` returns.

    ``triangles`` is the output connectivity with the crack vertices split;
    ``copied`` the id of the original of each new point (new point ``k`` is
    ``n_points + k``); ``changed`` the rows of the cells that took a new id;
    ``faces`` both faces of every crack edge as (point, point, curve id) rows
    (per curve: the face on the chain's left, then the one on its right);
    ``chains_left`` each chain's vertices on its left face.
    """

    triangles: np.ndarray
    copied: np.ndarray
    changed: np.ndarray
    faces: np.ndarray
    chains_left: list
    _nodes: _Nodes
    _new_vertex: np.ndarray

    def remap_edges(self, edges: np.ndarray) -> np.ndarray:
        """Edges (k, >= 2) given in the ids before the opening, as they are after it:
        each end takes its id in a cell on the edge (edges away from the cracks,
        and any further columns, are unchanged)."""
        return _remap(self._nodes, self._new_vertex, edges)


class _Nodes:
    """The corners of the band's cells at crack vertices (one *node* each), and
    which of them are joined across a non-crack edge."""

    def __init__(self, tris, rows, n: int, crack_vertices, crack_keys, orientation: int) -> None:
        self.n = n
        band = tris[rows]
        at = np.isin(band, crack_vertices)
        r, j = np.nonzero(at)
        self.row = r  # index into rows
        self.vertex = band[r, j]
        self.corner = j
        step = 1 if orientation > 0 else 2
        self.after = band[r, (j + step) % 3]  # the next corner counter-clockwise
        self.before = band[r, (j + 3 - step) % 3]
        k = len(r)
        # Each node has two edges at its vertex; an edge key seen twice joins two nodes.
        key = np.concatenate([self.vertex * n + self.after, self.vertex * n + self.before])
        node = np.concatenate([np.arange(k), np.arange(k)])
        order = np.argsort(key, kind="stable")
        key, node = key[order], node[order]
        same = np.flatnonzero(key[1:] == key[:-1])
        a, b = node[same], node[same + 1]
        w = key[same] % n
        v = key[same] // n
        und = np.minimum(v, w) * n + np.maximum(v, w)
        keep = ~np.isin(und, crack_keys)
        self.label = _components(k, a[keep], b[keep])
        # (row, vertex) lookup for every node
        self._rv = self.row.astype(np.int64) * n + self.vertex
        self._rv_order = np.argsort(self._rv, kind="stable")

    def node_of(self, row: np.ndarray, vertex: np.ndarray) -> np.ndarray:
        """The node of ``vertex`` in band cell ``row`` (-1 where there is none)."""
        want = row.astype(np.int64) * self.n + vertex
        sorted_rv = self._rv[self._rv_order]
        at = np.minimum(np.searchsorted(sorted_rv, want), max(len(sorted_rv) - 1, 0))
        if not len(sorted_rv):
            return np.full(len(want), -1, dtype=np.int64)
        found = sorted_rv[at] == want
        return np.where(found, self._rv_order[at], -1)


def _components(k: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest node index of the component of each of ``k`` nodes joined by pairs (a, b)."""
    label = np.arange(k, dtype=np.int64)
    while True:
        m = np.minimum(label[a], label[b])
        new = label.copy()
        np.minimum.at(new, a, m)
        np.minimum.at(new, b, m)
        new = new[new]
        if np.array_equal(new, label):
            return label
        label = new


def open_cracks(
    triangles: np.ndarray,
    n_points: int,
    band_rows: np.ndarray,
    chains: Sequence[np.ndarray],
    curve_ids: Sequence[int],
    orientation: int = 1,
    points: np.ndarray | None = None,
) -> OpenedCracks:
    """Duplicate the crack vertices so that the cells on the two sides share no edge.

    Parameters
    ----------
    triangles : (m, 3) int64 array
        The output cells, changed in place (only rows of ``band_rows``).
    n_points : int
        The output's point count before the new points.
    band_rows : (b,) int array
        Output rows of every cell of the band: all cells at a crack vertex are among them.
    chains : sequence of (k,) int arrays
        Each crack's vertices in order (output ids; a closed one repeats its first).
    curve_ids : sequence of int
        The curve id of each chain (the ``CurveEdges`` id).
    orientation : {1, -1}
        1 if the cells are counter-clockwise, -1 if clockwise.
    points : (n, 2|3) float array, optional
        The output points, for the messages.

    Returns
    -------
    OpenedCracks

    Raises
    ------
    InvalidCurveError
        A crack edge whose two ends both stay single points (a one-edge crack with
        both tips inside the domain): nothing can open it.  A crack along the
        domain boundary, or touching it at an inner vertex.
    """
    tris = triangles
    rows = np.unique(np.asarray(band_rows, dtype=np.int64))
    n = int(n_points)
    chains = [np.asarray(c, dtype=np.int64) for c in chains]
    edges = _chain_edges(chains, curve_ids)
    und = np.sort(edges[:, :2], axis=1)
    crack_keys = np.unique(und[:, 0] * n + und[:, 1])
    verts = np.unique(edges[:, :2])
    nodes = _Nodes(tris, rows, n, verts, crack_keys, orientation)
    # One point per (vertex, sector); the first sector of each vertex keeps it.
    pair = nodes.vertex * (len(nodes.label) + 1) + nodes.label
    uniq, inverse = np.unique(pair, return_inverse=True)
    inverse = inverse.reshape(-1)
    owner = uniq // (len(nodes.label) + 1)
    first = np.concatenate([[True], owner[1:] != owner[:-1]]) if len(owner) else owner.astype(bool)
    sector_id = np.empty(len(uniq), dtype=np.int64)
    sector_id[first] = owner[first]
    extra = np.flatnonzero(~first)
    sector_id[extra] = n + np.arange(len(extra))
    new_vertex = sector_id[inverse]  # per node
    moved = np.flatnonzero(new_vertex != nodes.vertex)
    tris[rows[nodes.row[moved]], nodes.corner[moved]] = new_vertex[moved]
    faces, lefts = _faces(nodes, new_vertex, edges, chains, _Where(points))
    out = OpenedCracks(
        triangles=tris,
        copied=owner[extra],
        changed=np.unique(rows[nodes.row[moved]]),
        faces=faces,
        chains_left=lefts,
        _nodes=nodes,
        _new_vertex=new_vertex,
    )
    return out


def _chain_edges(chains, curve_ids) -> np.ndarray:
    parts = []
    for c, cid in zip(chains, curve_ids, strict=True):
        part = np.empty((max(len(c) - 1, 0), 3), dtype=np.int64)
        part[:, 0], part[:, 1], part[:, 2] = c[:-1], c[1:], cid
        parts.append(part)
    return np.concatenate(parts) if parts else np.zeros((0, 3), dtype=np.int64)


class _Where:
    """A point's place for the messages: ``point 7 at (0.5, 0.25)``."""

    def __init__(self, points) -> None:
        self.points = points

    def __call__(self, v: int) -> str:
        if self.points is None:
            return f"point {v}"
        x, y = (float(c) for c in self.points[v][:2])
        return f"point {v} at ({x:.10g}, {y:.10g})"


def _faces(nodes: _Nodes, new_vertex, edges, chains, where: _Where):
    """Both faces of each crack edge, and each chain's vertices on its left face."""
    n = nodes.n
    a, b = edges[:, 0], edges[:, 1]
    # The node of a in the cell on the chain's left (a -> b counter-clockwise) and right.
    key_left = _lookup(nodes.vertex * n + nodes.after, a * n + b)
    key_right = _lookup(nodes.vertex * n + nodes.before, a * n + b)
    one_sided = np.flatnonzero((key_left < 0) | (key_right < 0))
    if len(one_sided):  # an edge of the domain's boundary: there is nothing to open
        e = int(one_sided[0])
        msg = (
            f"crack curve {int(edges[e, 2])} runs along the domain boundary (its edge from "
            f"{where(int(a[e]))} to {where(int(b[e]))} has cells on one side only): a crack "
            "must run inside the domain; keep the curve off the boundary, or insert it without "
            "crack"
        )
        raise InvalidCurveError(msg)
    la = new_vertex[key_left]
    lb = new_vertex[nodes.node_of(nodes.row[key_left], b)]
    ra = new_vertex[key_right]
    rb = new_vertex[nodes.node_of(nodes.row[key_right], b)]
    shut = np.flatnonzero((la == ra) & (lb == rb))
    if len(shut):
        e = int(shut[0])
        msg = (
            f"crack curve {int(edges[e, 2])}: its edge from {where(int(a[e]))} to "
            f"{where(int(b[e]))} has both ends inside the domain as tips, so duplicating its "
            "vertices cannot open it (a crack of one edge between two interior tips); make the "
            "crack longer than the local length scale, or reach the boundary"
        )
        raise InvalidCurveError(msg)
    faces = []
    at = 0
    lefts = []
    for c in chains:
        k = max(len(c) - 1, 0)
        cid = edges[at, 2] if k else 0
        sl = slice(at, at + k)
        left = np.column_stack([la[sl], lb[sl], np.full(k, cid)])
        right = np.column_stack([ra[sl], rb[sl], np.full(k, cid)])
        faces += [left, right]
        _check_one_face(la[sl], lb[sl], c, cid, where)
        lefts.append(np.append(la[sl], lb[sl][-1:]) if k else c.copy())
        at += k
    table = np.concatenate(faces) if faces else np.zeros((0, 3), dtype=np.int64)
    return table.astype(np.int64), lefts


def _check_one_face(la, lb, chain: np.ndarray, cid, where: _Where) -> None:
    """The chain's left face must be one chain of edges: at each inner vertex the
    incoming edge's left copy is the outgoing one's.  It is not where the crack
    touches the boundary (or another crack) at an inner vertex: the sides there
    are split further, and no single polyline is the crack's face."""
    closed = len(chain) > 2 and chain[0] == chain[-1]
    inc = np.concatenate([lb[-1:], lb[:-1]]) if closed else lb[:-1]
    out = la if closed else la[1:]
    split = np.flatnonzero(inc != out)
    if len(split):
        v = int(chain[split[0] + (0 if closed else 1)])
        msg = (
            f"crack curve {int(cid)} touches the domain boundary or another crack at its inner "
            f"{where(v)}, which splits its sides there: not supported, keep the crack off the "
            "boundary but at its ends"
        )
        raise InvalidCurveError(msg)


def _lookup(keys: np.ndarray, want: np.ndarray) -> np.ndarray:
    """Index of each ``want`` in ``keys`` (unique where looked up), -1 if absent."""
    if not len(keys):
        return np.full(len(want), -1, dtype=np.int64)
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    at = np.minimum(np.searchsorted(sk, want), len(sk) - 1)
    return np.where(sk[at] == want, order[at], -1)


def _remap(nodes: _Nodes, new_vertex, edges: np.ndarray) -> np.ndarray:
    """Edges (k, >=2) in the ids before opening, as they are after it (the ids of
    their ends in a cell on the edge; edges away from the crack are unchanged)."""
    out = np.array(edges, dtype=np.int64, copy=True)
    if not len(out) or not len(nodes.vertex):
        return out
    n = nodes.n
    p, q = out[:, 0], out[:, 1]
    node_p = _lookup(nodes.vertex * n + nodes.after, p * n + q)
    miss = node_p < 0
    node_p[miss] = _lookup(nodes.vertex * n + nodes.before, p[miss] * n + q[miss])
    node_q = _lookup(nodes.vertex * n + nodes.after, q * n + p)
    miss = node_q < 0
    node_q[miss] = _lookup(nodes.vertex * n + nodes.before, q[miss] * n + p[miss])
    # The cell of the edge: from whichever end is a crack vertex.
    row = np.where(node_p >= 0, nodes.row[np.maximum(node_p, 0)], -1)
    row = np.where(row < 0, np.where(node_q >= 0, nodes.row[np.maximum(node_q, 0)], -1), row)
    hit = row >= 0
    np_ = nodes.node_of(row[hit], p[hit])
    nq_ = nodes.node_of(row[hit], q[hit])
    pp, qq = p[hit].copy(), q[hit].copy()
    pp[np_ >= 0] = new_vertex[np_[np_ >= 0]]
    qq[nq_ >= 0] = new_vertex[nq_[nq_ >= 0]]
    out[hit, 0], out[hit, 1] = pp, qq
    return out
