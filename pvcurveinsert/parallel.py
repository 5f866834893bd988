"""The curve insertion on a mesh split over MPI ranks (ParaView's ``pvbatch``/``pvserver``).

ParaView runs a filter's ``RequestData`` on every rank, each with its piece of
the mesh; :func:`insert_curve_mpi` is what :class:`~pvcurveinsert.algorithm.CurveInsertFilter`
runs then.  The design (DESIGN.md §11):

1. **Curve.** Every rank's curve input is gathered; identical copies (a source
   that runs on every rank) count once; all ranks then hold the same curves.
   (ParaView's Spline Source makes its points on rank 0 only.)
2. **Exact eq. (1) on every rank.** Piece-interface points are matched by
   their exact coordinates.  Each rank receives the cells of the other ranks
   around its interface points, so every point it owns sees its whole star;
   the sums of eq. (1) run over the cells in *serial order* (rank by rank, each
   piece in its own order), so the values are those of a serial run on the
   pieces appended in rank order, to the bit.
3. **The gathered band.** Each rank sends the cells with a vertex within a
   radius of the curve, with their data, to one rank (the one holding most of
   them).  Points are numbered there in serial order, the exact length scale
   and the whole mesh's boundary come along, and the serial engine runs on
   this sub-mesh with its checks taken as done.  The run is accepted only if
   every vertex of the band it used has its whole star in the sub-mesh: then
   the band, its frozen rim and every value the stages read are those of the
   serial run, and so is the result inside the band.  Otherwise the radius
   doubles and the run is repeated.
4. **Back to the owners.** Unchanged cells never leave their rank; the
   changed and new cells go to the rank that owned the input cell under their
   centroid (or the cell they modify).  Points shared by two ranks are copies
   of one computed point, so the pieces fit together bit for bit.
5. **Errors.** Each phase ends with an exchange of every rank's error (all
   ranks take part in every collective call, failed or not); the first error
   is raised on every rank, with the rank it came from.

Ghost cells (``vtkGhostType`` with the duplicate-cell bit) are not owned: they
are dropped on entry, and the outputs carry no ghost arrays.  The ``Original*Id``
arrays are ids in the rank's own input piece (-1 for entities that came from
another rank or are new).
"""

from __future__ import annotations

import pickle
import time
import warnings

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdTypeArray, vtkUnsignedCharArray
from vtkmodules.vtkCommonDataModel import vtkDataSet, vtkPolyData

from .core import errors, names
from .core.assemble import Slots
from .core.band import points_near
from .core.lengthscale import TriangleLocator
from .core.measure import MeshMeasures, measure_mesh
from .core.meshcheck import edge_keys, planar_coordinates
from .core.options import Options
from .core.pipeline import run
from .core.prepare import CheckedMesh, make_curves
from .core.result import InsertionResult
from .vtkio import (
    annotated_input,
    arrays_to_polydata,
    arrays_to_unstructured_grid,
    curves_from_polydata,
    field_data_from_dict,
    mesh_to_arrays,
)

GHOST = "vtkGhostType"
DUPLICATE_CELL = 1  # vtkDataSetAttributes::DUPLICATECELL
_TAG = 8117  # message tag of the point-to-point sends
# Radius of the gathered band in largest edges near the curve, then doubled per retry.
_FIRST_RADIUS = 4.0
_ATTEMPTS = 4


# --------------------------------------------------------------------------- communication


def global_controller():
    """ParaView's MPI controller when more than one process runs, else None.

    Examples
    --------
    >>> global_controller() is None  # a plain Python process
    True
    """
    try:
        from vtkmodules.vtkParallelCore import vtkMultiProcessController
    except ImportError:  # pragma: no cover - every VTK build has it
        return None
    controller = vtkMultiProcessController.GetGlobalController()
    if controller is None or controller.GetNumberOfProcesses() < 2:
        return None
    return controller


def _to_vtk_bytes(obj) -> vtkUnsignedCharArray:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    out = vtkUnsignedCharArray()
    out.SetNumberOfTuples(len(data))
    vtk_to_numpy(out)[:] = np.frombuffer(data, dtype=np.uint8)
    return out


def _from_bytes(buffer: np.ndarray):
    return pickle.loads(buffer.tobytes())  # noqa: S301 - our own ranks' messages


class Comm:
    """Python objects over a ``vtkMultiProcessController`` (pickled into byte arrays).

    Every rank must make the same collective calls in the same order.
    """

    def __init__(self, controller) -> None:
        self.controller = controller
        self.rank = controller.GetLocalProcessId()
        self.size = controller.GetNumberOfProcesses()

    def allgather(self, obj) -> list:
        """``obj`` of every rank, in rank order, on every rank."""
        send = _to_vtk_bytes(obj)
        count = vtkIdTypeArray()
        count.InsertNextValue(send.GetNumberOfTuples())
        counts = vtkIdTypeArray()
        self.controller.AllGather(count, counts)
        recv = vtkUnsignedCharArray()
        self.controller.AllGatherV(send, recv)
        sizes = vtk_to_numpy(counts).astype(np.int64)
        raw = vtk_to_numpy(recv)
        ends = np.cumsum(sizes)
        return [_from_bytes(raw[e - s : e]) for s, e in zip(sizes, ends, strict=True)]

    def send(self, obj, dest: int) -> None:
        self.controller.Send(_to_vtk_bytes(obj), dest, _TAG)

    def recv(self, source: int):
        buffer = vtkUnsignedCharArray()
        self.controller.Receive(buffer, source, _TAG)
        return _from_bytes(vtk_to_numpy(buffer))


def _error_class(name: str):
    cls = getattr(errors, name, None)
    if isinstance(cls, type) and issubclass(cls, Exception):
        return cls
    return errors.InternalError


def agree(comm: Comm, exc: BaseException | None) -> None:
    """Raise the first rank's error on every rank (a collective call: all ranks make it).

    The exception keeps its class (one of :mod:`pvcurveinsert.core.errors`; anything
    else becomes an ``InternalError``) and its message names the rank it came from.
    """
    every = comm.allgather(None if exc is None else (type(exc).__name__, str(exc)))
    for rank, item in enumerate(every):
        if item is None:
            continue
        name, text = item
        if "[MPI rank " not in text:
            text = f"{text} [MPI rank {rank} of {comm.size}]"
        raise _error_class(name)(text)


def _phase(comm: Comm, fn, *args):
    """Run ``fn`` on this rank; then every rank learns whether any rank failed."""
    try:
        out = fn(*args)
    except Exception as exc:  # noqa: BLE001 - every error must reach every rank
        agree(comm, exc)
        raise  # pragma: no cover - agree raised
    agree(comm, None)
    return out


# --------------------------------------------------------------------------- keys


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


# --------------------------------------------------------------------------- the piece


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
        "counts": [s["m"] for s in summaries],
    }


# --------------------------------------------------------------------------- interfaces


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


# --------------------------------------------------------------------------- the band


def _curve_samples(curves: list, spacing: float) -> np.ndarray:
    return np.concatenate([c.polyline(max(spacing, c.length / 65536.0))[1] for c in curves])


def _near_cells(xy: np.ndarray, tris: np.ndarray, samples: np.ndarray, radius: float):
    """Mask of the cells with a vertex within ``radius`` of a sample (per point:
    the same answer on every rank for the same coordinates)."""
    if len(tris) == 0:
        return np.zeros(0, dtype=bool)
    near = points_near(xy, samples, radius)
    return near[tris].any(axis=1)


def _longest_near_edge(piece: Piece, samples: np.ndarray, radius: float) -> float:
    cells = np.flatnonzero(_near_cells(piece.xy, piece.tris, samples, radius))
    if not len(cells):
        return 0.0
    p = piece.xy[piece.tris[cells]]
    d = p - np.roll(p, 1, axis=1)
    return float(np.sqrt(np.max(np.sum(d * d, axis=2))))


def _band_share(piece: Piece, inter: Interfaces, ls: np.ndarray, samples, radius) -> dict:
    """The cells this rank sends to the gathering rank, with all they carry."""
    if piece.m == 0:
        return {"cells": np.zeros(0, np.int64)}
    if radius is None:  # every cell
        sel = np.ones(piece.m, dtype=bool)
    else:
        sel = _near_cells(piece.xy, piece.tris, samples, radius)
    cells = np.flatnonzero(sel)
    # Completeness: all cells around a point, mine and the other ranks', are selected.
    total = np.bincount(piece.tris.reshape(-1), minlength=piece.n)
    chosen = np.bincount(piece.tris[cells].reshape(-1), minlength=piece.n)
    for corners, ids in inter.before + inter.after:
        flat = corners.reshape(-1, 3)
        if radius is None:
            ghost_sel = np.ones(len(corners), dtype=bool)
        else:
            ghost_sel = points_near(flat[:, :2], samples, radius).reshape(-1, 3).any(axis=1)
        hit = ids >= 0
        total += np.bincount(ids[hit], minlength=piece.n)
        chosen += np.bincount(ids[hit & ghost_sel[:, None]], minlength=piece.n)
    boundary = inter.true_boundary
    used = np.zeros(piece.n, dtype=bool)
    used[piece.tris[cells].reshape(-1)] = True
    used[boundary.reshape(-1)] = True  # the whole mesh's boundary points come along
    pts = np.flatnonzero(used)
    pos = np.full(piece.n, -1, dtype=np.int64)
    pos[pts] = np.arange(len(pts))
    return {
        "cells": cells,
        "tris": pos[piece.tris[cells]],
        "points": piece.points[pts],
        "ids": pts,
        "serial": inter.serial_key[pts],
        "complete": (chosen == total)[pts],
        "ls": ls[pts],
        "min_angle": piece.min_angle[cells],
        "boundary": pos[boundary],
        "point_data": {k: np.asarray(v)[pts] for k, v in piece.point_data.items()},
        "cell_data": {k: np.asarray(v)[cells] for k, v in piece.cell_data.items()},
    }


class Gathered:
    """The band of all ranks on the gathering rank, points in serial order."""

    def __init__(self, shares: list[dict], common: dict, orientation: int, z0) -> None:
        full = [(r, s) for r, s in enumerate(shares) if len(s["cells"])]
        ranks = [r for r, _ in full]
        serial = np.concatenate([s["serial"] for _, s in full])
        skey = serial[:, 0] * (1 << 40) + serial[:, 1]
        uniq, first, inv = np.unique(skey, return_index=True, return_inverse=True)
        inv = inv.reshape(-1)
        starts = np.cumsum([0] + [len(s["serial"]) for _, s in full])
        self.points = np.concatenate([s["points"] for _, s in full])[first]
        complete = np.ones(len(uniq), dtype=bool)
        np.logical_and.at(complete, inv, np.concatenate([s["complete"] for _, s in full]))
        self.complete = complete
        self.ls = np.concatenate([s["ls"] for _, s in full])[first]
        self.point_data = {
            k: np.concatenate([s["point_data"][k] for _, s in full])[first]
            for k in common["point_arrays"]
        }
        tris, owner, local, bnd, mins = [], [], [], [], []
        self.rank_points = {}  # rank -> (gathered point ids, that rank's own ids)
        for (r, s), lo in zip(full, starts[:-1], strict=False):
            g = inv[lo : lo + len(s["serial"])]
            tris.append(g[s["tris"]])
            bnd.append(g[s["boundary"]])
            owner.append(np.full(len(s["cells"]), r))
            local.append(s["cells"])
            mins.append(s["min_angle"])
            self.rank_points[r] = (g, s["ids"])
        self.tris = np.concatenate(tris)
        self.owner = np.concatenate(owner)
        self.local = np.concatenate(local)
        self.min_angle = np.concatenate(mins)
        self.cell_data = {
            k: np.concatenate([s["cell_data"][k] for _, s in full]) for k in common["cell_arrays"]
        }
        b = np.concatenate(bnd)
        b = np.unique(b, axis=0) if len(b) else b.reshape(-1, 2)
        self.boundary = b[np.lexsort((b[:, 1], b[:, 0]))] if len(b) else b
        self.orientation, self.z0 = orientation, z0
        self.ranks = ranks
        self.ccw = self.tris if orientation > 0 else np.ascontiguousarray(self.tris[:, ::-1])

    def checked(self) -> CheckedMesh:
        """The checks a serial run would have made, from the ranks' exact values."""
        xy = np.ascontiguousarray(self.points[:, :2])
        measures = MeshMeasures(self.orientation, self.min_angle, self.ls)
        return CheckedMesh(
            xy, self.z0, self.ccw, measures, self.boundary, (len(xy), len(self.tris))
        )


# --------------------------------------------------------------------------- back to the ranks


def _packets(gat: Gathered, res: InsertionResult, size: int) -> list[dict]:
    """What each rank gets back: the cells it drops, and the changed cells it takes."""
    cs = res.cell_data[names.CELL_STATUS]
    ocid = res.cell_data[names.ORIGINAL_CELL_ID]
    kept = np.zeros(len(gat.tris), dtype=bool)
    kept[ocid[(cs == 0) & (ocid >= 0)]] = True
    dropped = np.flatnonzero(~kept)
    changed = np.flatnonzero(cs != 0)
    owner = np.empty(len(changed), dtype=np.int64)
    mod = ocid[changed] >= 0
    owner[mod] = gat.owner[ocid[changed][mod]]
    new = np.flatnonzero(~mod)
    if len(new):
        owner[new] = gat.owner[_cells_under(gat, res, changed[new], dropped)]
    opid = res.point_data[names.ORIGINAL_POINT_ID]
    removed = res.input_point_data[names.REMOVED]
    out = []
    for r in range(size):
        if r not in gat.rank_points:
            out.append(
                {"drop": np.zeros(0, np.int64), "cells": None, "removed": np.zeros(0, np.int64)}
            )
            continue
        g, ids = gat.rank_points[r]
        to_own = np.full(len(gat.points), -1, dtype=np.int64)
        to_own[g] = ids
        mine = changed[owner == r]
        tris = res.triangles[mine]
        pts, loc = np.unique(tris.reshape(-1), return_inverse=True)
        src = opid[pts]
        packet = {
            "drop": np.sort(gat.local[dropped[gat.owner[dropped] == r]]),
            "removed": ids[removed[g] != 0],
            "tris": loc.reshape(-1, 3),
            "points": res.points[pts],
            "own": np.where(src >= 0, to_own[np.maximum(src, 0)], -1),
            "point_data": {k: v[pts] for k, v in res.point_data.items()},
            "cell_data": {k: v[mine] for k, v in res.cell_data.items()},
            "cell_own": np.where(
                (ocid[mine] >= 0) & (gat.owner[np.maximum(ocid[mine], 0)] == r),
                gat.local[np.maximum(ocid[mine], 0)],
                -1,
            ),
        }
        out.append(packet)
    return out


def _cells_under(gat: Gathered, res: InsertionResult, rows: np.ndarray, dropped) -> np.ndarray:
    """The dropped gathered cell under the centroid of each new output cell."""
    cent = res.points[res.triangles[rows]][:, :, :2].mean(axis=1)
    corners = gat.points[gat.ccw[dropped]][:, :, :2]  # (k, 3, 2)
    loc = TriangleLocator(corners[:, :, 0].T.copy(), corners[:, :, 1].T.copy())
    cell = loc.find(np.ascontiguousarray(cent[:, 0]), np.ascontiguousarray(cent[:, 1]))[0]
    bad = np.flatnonzero(cell < 0)
    if len(bad):  # on an edge to round-off: the nearest centroid
        cc = corners.mean(axis=1)
        for k in bad.tolist():
            cell[k] = int(np.argmin(((cc - cent[k]) ** 2).sum(axis=1)))
    return dropped[cell]


def _assemble_rank(piece: Piece, packet: dict, ls: np.ndarray, factor: float, common: dict):
    """This rank's output arrays: its own cells, less the dropped, plus the packet's."""
    scaled = ls if factor == 1.0 else ls * factor
    drop_cells = packet["drop"]
    if packet.get("tris") is None:
        tris_in, n_new = np.zeros((0, 3), np.int64), 0
        own, new_rows = np.zeros(0, np.int64), np.zeros(0, np.int64)
    else:
        tris_in = packet["tris"]
        own = packet["own"]
        new_rows = np.flatnonzero(own < 0)
        n_new = len(new_rows)
    # Own points no kept or received cell uses any more leave (removed, or taken elsewhere).
    keep_cell = np.ones(piece.m, dtype=bool)
    keep_cell[drop_cells] = False
    used = np.zeros(piece.n, dtype=bool)
    used[piece.tris[keep_cell].reshape(-1)] = True
    used[own[own >= 0]] = True
    prow = Slots(piece.n, np.flatnonzero(~used), n_new)
    crow = Slots(piece.m, drop_cells, len(tris_in))
    where = prow.position(np.arange(piece.n))
    pmap = np.empty(len(own), dtype=np.int64)
    pmap[own >= 0] = where[own[own >= 0]]
    pmap[new_rows] = prow.new
    points = prow.take(piece.points)
    tris = crow.take(where[piece.tris])
    if len(tris_in):
        points[pmap] = packet["points"]  # new points; moved own points get their place
        tris[crow.new] = pmap[tris_in]
    pd = {}
    for key in common["point_arrays"]:
        arr = prow.take(np.asarray(piece.point_data[key]))
        if len(tris_in):
            arr[pmap] = packet["point_data"][key]
        pd[key] = arr
    status = np.zeros(prow.n_out, dtype=np.uint8)
    lsv = prow.take(scaled)
    opid = prow.original_ids()
    opid = np.where(opid >= 0, piece.point_in[np.maximum(opid, 0)], -1)
    if len(tris_in):
        ps = packet["point_data"]
        status[pmap] = ps[names.POINT_STATUS]
        recomputed = (own < 0) | (ps[names.POINT_STATUS] == names.MOVED)
        lsv[pmap[recomputed]] = ps[names.LENGTH_SCALE][recomputed]
        opid[pmap[own < 0]] = -1
    pd[names.LENGTH_SCALE] = lsv
    pd[names.POINT_STATUS] = status
    pd[names.ORIGINAL_POINT_ID] = opid
    cd = {}
    for key in common["cell_arrays"]:
        arr = crow.take(np.asarray(piece.cell_data[key]))
        if len(tris_in):
            arr[crow.new] = packet["cell_data"][key]
        cd[key] = arr
    mins = crow.take(piece.min_angle)
    cstat = np.zeros(crow.n_out, dtype=np.uint8)
    ocid = crow.original_ids()
    ocid = np.where(ocid >= 0, piece.cell_in[np.maximum(ocid, 0)], -1)
    if len(tris_in):
        cs = packet["cell_data"]
        mins[crow.new] = cs[names.MIN_ANGLE]
        cstat[crow.new] = cs[names.CELL_STATUS]
        co = packet["cell_own"]
        ocid[crow.new] = np.where(co >= 0, piece.cell_in[np.maximum(co, 0)], -1)
    cd[names.MIN_ANGLE] = mins
    cd[names.CELL_STATUS] = cstat
    cd[names.ORIGINAL_CELL_ID] = ocid
    removed = np.zeros(piece.n, dtype=np.uint8)
    removed[packet["removed"]] = 1
    return points, tris, pd, cd, removed, scaled


# --------------------------------------------------------------------------- the whole call


class _Phases:
    """``phase(fn, *args)``: :func:`_phase` on ``comm``, timed per function (this rank's
    seconds, including the wait for the slowest rank at the end)."""

    def __init__(self, comm: Comm) -> None:
        self.comm, self.times = comm, {}

    def __call__(self, fn, *args):
        t = time.perf_counter()
        try:
            return _phase(self.comm, fn, *args)
        finally:
            self.add(fn.__name__.strip("_"), time.perf_counter() - t)

    def add(self, name: str, seconds: float) -> None:
        self.times[name] = self.times.get(name, 0.0) + seconds


def insert_curve_mpi(comm: Comm, mesh: vtkDataSet, curve: vtkPolyData | None, options: Options):
    """The parallel insertion: every rank calls it with its pieces; returns this rank's
    ``(mesh_out, annotated, curve_out, result)`` or raises the same error on every rank.

    See the module docstring for the method.  Warnings of the engine (run on
    the gathering rank) are issued on every rank.
    """
    t0 = time.perf_counter()
    phase = _Phases(comm)
    piece = phase(Piece, mesh)
    summaries = comm.allgather(phase(_piece_summary, piece))
    common = phase(_check_pieces, summaries)
    curves = phase(_local_curves, curve)
    curves = phase(_unique_curves, comm.allgather(curves))
    objs = phase(make_curves, curves, options)
    published = comm.allgather(phase(_published_boundary, piece))
    inter = phase(_interfaces, comm, piece, published)
    ls = phase(exact_length_scale, piece, inter)
    gather = int(np.argmax(common["counts"]))  # the rank holding most cells
    typical = _typical(comm, piece, common)
    near = phase(_longest_near_edge, piece, _curve_samples(objs, typical), 2.0 * typical)
    h = max(comm.allgather(near)) or typical
    verdict = packets = None
    for attempt in range(_ATTEMPTS + 1):
        # Wider each time; the last attempt gathers every cell (always complete).
        radius = _FIRST_RADIUS * h * (2.0**attempt) if attempt < _ATTEMPTS else None
        samples = _curve_samples(objs, 0.5 * radius) if radius is not None else None
        share = phase(_band_share, piece, inter, ls, samples, radius)
        if sum(comm.allgather(len(share["cells"]))) == 0:
            phase(_raise_outside)
        verdict = None
        t = time.perf_counter()
        if comm.rank == gather:
            got = {r: comm.recv(r) for r in range(comm.size) if r != gather}
            got[gather] = share
            verdict = _engine([got[r] for r in range(comm.size)], common, curves, options)
            packets = verdict.pop("packets", None)
        else:
            comm.send(share, gather)
        verdict = comm.allgather(verdict)[gather]
        phase.add("gather_and_engine", time.perf_counter() - t)
        if verdict["status"] == "error":
            name, text = verdict["error"]
            agree(comm, _error_class(name)(text) if comm.rank == gather else None)
        if verdict["status"] == "ok":
            break
    t = time.perf_counter()
    if comm.rank == gather:
        for r in range(comm.size):
            if r != gather:
                comm.send(packets[r], r)
        packet = packets[gather]
    else:
        packet = comm.recv(gather)
    phase.add("scatter", time.perf_counter() - t)
    out = phase(_assemble_rank, piece, packet, ls, options.length_scale_factor, common)
    low = float(out[3][names.MIN_ANGLE].min()) if len(out[1]) else np.inf
    final_min = min(comm.allgather(low))
    n_unique = sum(comm.allgather(int(np.count_nonzero(inter.serial_key[:, 0] == comm.rank))))
    stats = _statistics(verdict, n_unique, common, final_min, comm.size, gather)
    stats["MPIAttempts"] = np.array([attempt + 1])
    stats.update({f"Time_mpi_{k}": np.array([v]) for k, v in phase.times.items()})
    for category, text in verdict["warnings"]:
        warnings.warn(text, _warning_class(category), stacklevel=2)
    curve_out = verdict["curve"] if comm.rank == 0 else None
    return phase(_to_vtk, piece, mesh, out, stats, curve_out, time.perf_counter() - t0)


def _typical(comm: Comm, piece: Piece, common: dict) -> float:
    boxes = comm.allgather((piece.xy.min(axis=0), piece.xy.max(axis=0)) if piece.n else None)
    lo = np.min([b[0] for b in boxes if b is not None], axis=0)
    hi = np.max([b[1] for b in boxes if b is not None], axis=0)
    ext = hi - lo
    area = float(ext[0] * ext[1]) or float(np.max(ext)) ** 2 or 1.0
    return float(np.sqrt(2.0 * area / max(common["cells"], 1)))


def _raise_outside():
    msg = "the curve lies entirely outside the mesh (no cell of any MPI rank is near it)"
    raise errors.InvalidCurveError(msg)


def _local_curves(curve) -> list:
    if curve is None or curve.GetNumberOfPoints() == 0:
        return []
    return [np.array(c, dtype=np.float64) for c in curves_from_polydata(curve)]


def _unique_curves(every: list[list]) -> list:
    """The curves of all ranks, a curve that several ranks hold (same bytes) once."""
    out, seen = [], set()
    for curves in every:
        for c in curves:
            key = (c.shape, c.tobytes())
            if key not in seen:
                seen.add(key)
                out.append(c)
    if not out:
        raise errors.InvalidCurveError("the curve input has no points on any MPI rank")
    return out


def _engine(shares: list[dict], common: dict, curves: list, options: Options) -> dict:
    """On the gathering rank: run the engine on the gathered band and check it.

    ``"wider"`` when the band reached a point whose star is not all gathered
    (or an error might come from the edge of the gathered cells), ``"error"``
    with the message, or ``"ok"`` with everything the ranks need.
    """
    try:
        gat = Gathered(shares, common, common["orientation"], common["z0"])
        everything = len(gat.tris) == common["cells"]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = run(
                gat.points,
                gat.tris,
                curves,
                options,
                point_data=gat.point_data,
                cell_data=gat.cell_data,
                checked=gat.checked(),
            )
    except errors.CurveInsertError as exc:
        if not everything:
            return {"status": "wider"}
        return {"status": "error", "error": (type(exc).__name__, str(exc))}
    except Exception as exc:  # noqa: BLE001 - reported on every rank
        return {"status": "error", "error": ("InternalError", f"internal error {exc!r}")}
    try:
        if not everything and not gat.complete[res.band_vertices].all():
            return {"status": "wider"}
        packets = _packets(gat, res, len(shares))
    except Exception as exc:  # noqa: BLE001 - reported on every rank
        return {"status": "error", "error": ("InternalError", f"internal error {exc!r}")}
    return {
        "status": "ok",
        "stats": res.statistics,
        "options": {k: v for k, v in res.field_data.items() if k.startswith("Option_")},
        "timings": res.timings,
        "gathered": len(gat.tris),
        "packets": packets,
        "warnings": [(w.category.__name__, str(w.message)) for w in caught],
        "curve": {
            "points": res.curve_points,
            "lines": res.curve_lines,
            "point_data": res.curve_point_data,
            "cell_data": res.curve_cell_data,
        },
    }


def _warning_class(name: str):
    cls = getattr(errors, name, None)
    return cls if isinstance(cls, type) and issubclass(cls, Warning) else UserWarning


def _statistics(verdict: dict, n_unique: int, common: dict, final_min, size, gather) -> dict:
    """Table 1's columns for the whole mesh: the band's counts, the whole mesh's sizes."""
    s = dict(verdict["stats"])
    grown = s["FinalVertices"] - s["InitialVertices"]
    s["InitialVertices"] = n_unique
    s["FinalVertices"] = n_unique + grown
    s["UnchangedVertices"] = n_unique - s["Removed"] - s["Smoothed"]
    s["InitialMinAngle"] = common["min_angle"]
    s["FinalMinAngle"] = final_min
    s["ReusedMeshChecks"] = 0
    fd = {k: np.array([v]) for k, v in s.items()}
    fd["MPIRanks"] = np.array([size])
    fd["MPIGatherRank"] = np.array([gather])
    fd["MPIGatheredCells"] = np.array([verdict["gathered"]])
    fd.update(verdict["options"])
    for stage, seconds in verdict["timings"].items():
        fd[f"Time_{stage}"] = np.array([seconds])
    return fd


def _to_vtk(piece: Piece, mesh, out, stats: dict, curve: dict | None, seconds: float):
    """This rank's three outputs and its :class:`InsertionResult`."""
    points, tris, pd, cd, removed, scaled = out
    stats = dict(stats)
    stats["Time_mpi_total"] = np.array([seconds])
    result = InsertionResult(
        points=points,
        triangles=tris,
        point_data=pd,
        cell_data=cd,
        field_data=stats,
        input_point_data={names.LENGTH_SCALE: scaled, names.REMOVED: removed},
        input_cell_data={names.MIN_ANGLE: piece.min_angle},
    )
    build = arrays_to_polydata if piece.polydata else arrays_to_unstructured_grid
    mesh_out = build(points, tris, pd, cd, field_data_from_dict(stats, mesh.GetFieldData()))
    if piece.n == mesh.GetNumberOfPoints() and piece.m == mesh.GetNumberOfCells():
        annotated = annotated_input(mesh, result)
    else:  # ghost cells (or points of no cell) left out: the owned cells alone
        point_data = {**piece.point_data, **result.input_point_data}
        cell_data = {**piece.cell_data, **result.input_cell_data}
        annotated = build(piece.points, piece.tris, point_data, cell_data)
    curve_out = vtkPolyData()
    if curve is not None:
        curve_out = arrays_to_polydata(
            curve["points"],
            point_data=curve["point_data"],
            cell_data=curve["cell_data"],
            lines=curve["lines"],
        )
    return mesh_out, annotated, curve_out, result
