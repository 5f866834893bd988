"""One rank's piece: its owned cells, its interfaces with the other ranks, eq. (1).

Piece-interface points are matched by their exact coordinates.  Every rank
learns the other ranks' boundary points and the cells around them, which gives
it the whole star of each of its points and the serial numbering of the points
(a serial run on the pieces appended in rank order numbers a shared point where
its first rank has it).
"""

from __future__ import annotations

import numpy as np
from vtkmodules.vtkCommonDataModel import vtkDataSet

from ..core import errors
from ..core.measure import measure_mesh
from ..core.meshcheck import edge_keys, planar_coordinates
from ..vtkio import mesh_to_arrays
from .comm import Comm

GHOST = "vtkGhostType"
DUPLICATE_CELL = 1  # vtkDataSetAttributes::DUPLICATECELL


def _keys(xy: np.ndarray) -> np.ndarray:
    """Exact coordinate keys (16 raw bytes of x, y) that sort and compare."""
    a = np.ascontiguousarray(np.asarray(xy, dtype=np.float64)[:, :2])
    return a.view(np.dtype((np.void, 16))).reshape(-1)


def _lookup(sorted_keys: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Index of each of ``keys`` in ``sorted_keys``, -1 where absent."""
    if len(sorted_keys) == 0 or len(keys) == 0:
        return np.full(len(keys), -1, dtype=np.int64)
    at = np.minimum(np.searchsorted(sorted_keys, keys), len(sorted_keys) - 1)
    return np.where(sorted_keys[at] == keys, at, -1)


def _boundary_edges(tris: np.ndarray, n: int) -> np.ndarray:
    """Directed edges of CCW ``tris`` used by one cell only (pinches allowed), sorted.

    One sort of :func:`~pvcurveinsert.core.meshcheck.edge_keys`, as the serial check
    makes it: an edge used twice has the same key but for the direction bit.
    """
    if len(tris) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    key = edge_keys(np.asarray(tris, dtype=np.int64), n)
    key.sort()
    twice = np.flatnonzero(key[1:] == key[:-1])
    if len(twice):  # the same directed edge in two cells: they overlap there
        a, b = np.divmod(int(key[twice[0]]) >> 1, n)
        msg = (
            f"the edge between points {a} and {b} is used twice on the same side: cells "
            "overlap there, or some turn the wrong way"
        )
        raise errors.InvalidMeshError(msg)
    edge = key >> 1
    single = np.ones(len(key), dtype=bool)
    same = edge[1:] == edge[:-1]
    single[1:] &= ~same
    single[:-1] &= ~same
    k = key[single]
    a, b = np.divmod(k >> 1, n)
    flipped = (k & 1).astype(bool)  # the edge runs from the larger id
    out = np.column_stack([np.where(flipped, b, a), np.where(flipped, a, b)])
    return out[np.lexsort((out[:, 1], out[:, 0]))]


class Piece:
    """One rank's owned cells as arrays, and everything learnt about them."""

    def __init__(self, mesh: vtkDataSet) -> None:
        self.polydata = mesh.IsA("vtkPolyData")
        if mesh.GetNumberOfCells() == 0:
            pts, tris, pd, cd = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), {}, {}
        else:
            pts, tris, pd, cd = mesh_to_arrays(mesh)
        ghost = cd.pop(GHOST, None)
        pd.pop(GHOST, None)
        self.has_ghosts = ghost is not None and bool(np.any(np.asarray(ghost) & DUPLICATE_CELL))
        self.cell_in = np.arange(len(tris), dtype=np.int64)  # own cell -> input cell id
        self.point_in = np.arange(len(pts), dtype=np.int64)  # own point -> input point id
        if self.has_ghosts:
            owned = (np.asarray(ghost) & DUPLICATE_CELL) == 0
            self.cell_in = np.flatnonzero(owned)
            tris = tris[owned]
            used = np.zeros(len(pts), dtype=bool)
            used[tris.reshape(-1)] = True
            self.point_in = np.flatnonzero(used)
            pos = np.cumsum(used) - 1
            tris, pts = pos[tris], pts[used]
            pd = {k: np.asarray(v)[used] for k, v in pd.items()}
            cd = {k: np.asarray(v)[owned] for k, v in cd.items()}
        elif len(tris):
            used = np.zeros(len(pts), dtype=bool)
            used[tris.reshape(-1)] = True
            if not used.all():  # points of no cell cannot be on an interface: not owned
                self.point_in = np.flatnonzero(used)
                pos = np.cumsum(used) - 1
                tris, pts = pos[tris], pts[used]
                pd = {k: np.asarray(v)[used] for k, v in pd.items()}
        else:
            pts = pts[:0]
            self.point_in = self.point_in[:0]
        self.points = np.asarray(pts, dtype=np.float64)
        self.tris = np.asarray(tris, dtype=np.int64)
        self.point_data, self.cell_data = pd, cd
        self.n, self.m = len(self.points), len(self.tris)
        if self.n:
            self.xy, self.z0 = planar_coordinates(self.points)
            meas = measure_mesh(self.xy, self.tris, length_scale=False, area_sums=True)
            self.orientation, self.min_angle = meas.orientation, meas.min_angle
            self.area_sums = meas.area_sums  # exact wherever all cells around are own
        else:
            self.xy, self.z0 = np.zeros((0, 2)), None
            self.orientation, self.min_angle, self.area_sums = 0, np.zeros(0), np.zeros(0)
        self.ccw = self.tris if self.orientation >= 0 else np.ascontiguousarray(self.tris[:, ::-1])


def _piece_summary(piece: Piece) -> dict:
    arrays = {
        "points": {
            k: (np.asarray(v).dtype.str, np.asarray(v).shape[1:])
            for k, v in piece.point_data.items()
        },
        "cells": {
            k: (np.asarray(v).dtype.str, np.asarray(v).shape[1:])
            for k, v in piece.cell_data.items()
        },
    }
    return {
        "m": piece.m,
        "z0": piece.z0,
        "orientation": piece.orientation,
        "min_angle": float(piece.min_angle.min()) if piece.m else np.inf,
        "arrays": arrays,
    }


def _check_pieces(summaries: list[dict]) -> dict:
    """Agree on what every rank must share: a plane, an orientation, the arrays."""
    full = [(r, s) for r, s in enumerate(summaries) if s["m"]]
    if not full:
        raise errors.InvalidMeshError("the mesh has no cells on any MPI rank")
    z0 = {s["z0"] for _, s in full}
    if len(z0) > 1:
        msg = f"the pieces of the mesh lie in different planes z = {sorted(z0)}; it must be planar"
        raise errors.InvalidMeshError(msg)
    turn = {s["orientation"] for _, s in full}
    if len(turn) > 1:
        bad = next(r for r, s in full if s["orientation"] != full[0][1]["orientation"])
        msg = f"the cells of MPI rank {bad} turn the other way from those of rank {full[0][0]}"
        raise errors.InvalidMeshError(msg)
    common = {}
    for on in ("points", "cells"):
        names_ = set.intersection(*(set(s["arrays"][on]) for _, s in full))
        common[on] = sorted(k for k in names_ if len({s["arrays"][on][k] for _, s in full}) == 1)
    return {
        "orientation": full[0][1]["orientation"],
        "z0": full[0][1]["z0"],
        "cells": sum(s["m"] for s in summaries),
        "min_angle": min(s["min_angle"] for s in summaries),
        "point_arrays": common["points"],
        "cell_arrays": common["cells"],
        # (dtype, shape) of each: an empty piece has no arrays but must make empty ones
        "specs": {on: {k: full[0][1]["arrays"][on][k] for k in common[on]} for on in common},
        "counts": [s["m"] for s in summaries],
    }


class Interfaces:
    """What one rank learns about its piece's boundary from the others (see :func:`_interfaces`).

    ``serial_key`` (n, 2): each own point's (rank, id) in the rank that holds it
    first -- the order in which a serial run on the pieces appended in rank order
    numbers the points; ``before`` / ``after``: the other ranks' cells touching
    this rank's boundary points, from lower / higher ranks in serial order, as
    (corner coordinates (k, 3, 3), corner ids here or -1); ``boundary_ids`` and
    ``boundary_cells``: this piece's boundary points and the cells touching them;
    ``true_boundary``: this piece's boundary edges on the whole mesh's boundary.
    """


def _published_boundary(piece: Piece) -> dict:
    """This rank's boundary points (exact keys, ids) and the cells touching them."""
    edges = _boundary_edges(piece.ccw, piece.n)
    ids = np.unique(edges.reshape(-1))
    keys = _keys(piece.xy[ids])
    order = np.argsort(keys, kind="stable")
    mark = np.zeros(piece.n, dtype=bool)
    mark[ids] = True
    cells = np.flatnonzero(mark[piece.tris].any(axis=1)) if piece.m else np.zeros(0, np.int64)
    return {
        "keys": keys[order],
        "ids": ids[order],
        "edges": edges,
        "cells": cells,
        "corners": piece.points[piece.tris[cells]],  # (k, 3, 3), as the input has them
    }


def _interfaces(comm: Comm, piece: Piece, every: list[dict]) -> Interfaces:
    me = every[comm.rank]
    out = Interfaces()
    serial = np.stack([np.full(piece.n, comm.rank), np.arange(piece.n)], axis=1)
    for q in range(comm.rank):  # the first rank holding a point numbers it
        at = _lookup(every[q]["keys"], me["keys"])
        hit = at >= 0
        fresh = hit & (serial[me["ids"], 0] == comm.rank)
        serial[me["ids"][fresh]] = np.stack(
            [np.full(int(fresh.sum()), q), every[q]["ids"][at[fresh]]], axis=1
        )
    out.serial_key = serial
    # The other ranks' cells with a corner at one of my boundary points, in serial order.
    before, after = [], []
    for q, other in enumerate(every):
        if q == comm.rank or len(other["cells"]) == 0 or len(me["keys"]) == 0:
            continue
        at = _lookup(me["keys"], _keys(other["corners"].reshape(-1, 3))).reshape(-1, 3)
        touch = (at >= 0).any(axis=1)
        if touch.any():  # (corners, their own ids or -1)
            ids = np.where(at >= 0, me["ids"][np.maximum(at, 0)], -1)[touch]
            (before if q < comm.rank else after).append((other["corners"][touch], ids))
    out.before, out.after = before, after
    out.boundary_ids, out.boundary_cells = me["ids"], me["cells"]
    # Boundary edges matched by a reversed edge of another rank are interfaces.
    out.true_boundary = _true_boundary(comm, piece, every)
    return out


def _pair_keys(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """32-byte keys of point-key pairs (a directed edge by its end points' coordinates)."""
    raw = np.concatenate([a.view(np.uint8).reshape(-1, 16), b.view(np.uint8).reshape(-1, 16)], 1)
    return np.ascontiguousarray(raw).view(np.dtype((np.void, 32))).reshape(-1)


def _true_boundary(comm: Comm, piece: Piece, every: list[dict]) -> np.ndarray:
    """This piece's boundary edges that are the whole mesh's boundary (own ids):
    those that no other rank has reversed on its boundary."""
    edges = every[comm.rank]["edges"]
    if len(edges) == 0:
        return edges
    mine = _pair_keys(_keys(piece.xy[edges[:, 0]]), _keys(piece.xy[edges[:, 1]]))
    matched = np.zeros(len(edges), dtype=bool)
    for q, other in enumerate(every):
        if q == comm.rank or len(other["edges"]) == 0:
            continue
        keys, ids = other["keys"], other["ids"]
        row = np.empty(int(ids.max()) + 1, dtype=np.int64)  # other's id -> row of its table
        row[ids] = np.arange(len(ids))
        oa, ob = keys[row[other["edges"][:, 0]]], keys[row[other["edges"][:, 1]]]
        matched |= _lookup(np.sort(_pair_keys(ob, oa)), mine) >= 0
    return edges[~matched]


def exact_length_scale(piece: Piece, inter: Interfaces) -> np.ndarray:
    """Eq. (1) at every own point, with the whole star, summed in serial order.

    The arithmetic is that of :func:`~pvcurveinsert.core.measure.conforming_length_scale`
    on the serial mesh: area sums over the cells in serial order, over 2 pi inside,
    over the angle between the two boundary edges at a boundary point.  Inside
    the piece the own cells are the whole star (the sums of the piece's
    measuring pass); at its boundary points the sums are made again over the
    few cells around them, the other ranks' included, in serial order.
    """
    if piece.n == 0:
        return np.zeros(0)
    area = piece.area_sums.copy()
    ids = inter.boundary_ids
    if len(ids):
        xy, tris, local = _boundary_stars(piece, inter)
        small = measure_mesh(xy, tris, min_angle=False, length_scale=False, area_sums=True)
        area[ids] = small.area_sums[local]
    ls = area * (2.0 / 3.0 / (2.0 * np.pi))
    if len(ids):
        ccw = tris if piece.orientation > 0 else tris[:, ::-1]
        boundary = _boundary_edges(ccw, len(xy))
        own = np.zeros(len(xy), dtype=bool)
        own[local] = True
        inb = boundary[own[boundary[:, 1]]]  # the boundary edges into own boundary points
        out_edges = boundary[own[boundary[:, 0]]]
        if len(inb):
            org_sorted = np.argsort(out_edges[:, 0], kind="stable")
            k = np.searchsorted(out_edges[org_sorted, 0], inb[:, 1])
            nxt = out_edges[org_sorted[k], 1]
            v = xy[inb[:, 1], :2]
            a, b = xy[nxt, :2] - v, xy[inb[:, 0], :2] - v
            ang = np.arctan2(
                a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]
            )
            ang[ang <= 0.0] += 2.0 * np.pi
            back = np.full(len(xy), -1, dtype=np.int64)
            back[local] = ids
            at = back[inb[:, 1]]
            ls[at] = area[at] * (2.0 / 3.0) / ang
    with np.errstate(invalid="ignore"):
        np.sqrt(ls, out=ls)
    ls[area == 0.0] = np.nan
    return ls


def _boundary_stars(piece: Piece, inter: Interfaces):
    """The cells around this piece's boundary points, in serial order: the other
    ranks' before it, its own, the other ranks' after it; as (xy, triangles, the
    positions of the boundary points in xy)."""
    own_cells = piece.tris[inter.boundary_cells]
    blocks = [i for _, i in inter.before] + [own_cells] + [i for _, i in inter.after]
    corners = [c for c, _ in inter.before] + [piece.points[own_cells]] + [c for c, _ in inter.after]
    ids = np.concatenate(blocks).reshape(-1)
    flat = np.concatenate(corners).reshape(-1, 3)
    used = np.unique(np.concatenate([ids[ids >= 0], inter.boundary_ids]))
    out = np.empty(len(ids), dtype=np.int64)
    known = ids >= 0
    out[known] = np.searchsorted(used, ids[known])
    xy = piece.xy[used]
    extra = np.flatnonzero(~known)  # corners of other ranks' cells away from my points
    if len(extra):
        _, first, inv = np.unique(_keys(flat[extra]), return_index=True, return_inverse=True)
        out[extra] = len(used) + inv.reshape(-1)
        xy = np.concatenate([xy, flat[extra][first, :2]])
    return xy, out.reshape(-1, 3), np.searchsorted(used, inter.boundary_ids)
