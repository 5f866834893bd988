"""The parallel insertion, step by step on every rank (see :mod:`pvcurveinsert.parallel`)."""

from __future__ import annotations

import time
import warnings

import numpy as np
from vtkmodules.vtkCommonDataModel import vtkDataSet, vtkPolyData

from ..core import errors, names
from ..core.assemble import Slots
from ..core.options import Options
from ..core.prepare import make_curves
from ..core.result import InsertionResult
from ..vtkio import (
    annotated_input,
    arrays_to_polydata,
    arrays_to_unstructured_grid,
    curve_arrays,
    field_data_from_dict,
)
from .comm import Comm, _error_class, _Phases, agree
from .curves import local_share, merged_curves
from .gather import _band_share, _curve_samples, _engine, _longest_near_edge, _warning_class
from .kept import constraint_found, constraint_rows, merge_rows, next_id, record_rows
from .pieces import (
    Piece,
    _check_pieces,
    _interfaces,
    _piece_summary,
    _published_boundary,
    exact_length_scale,
)
from .regions import PREVIOUS, global_ids, input_regions, label_piece

# Radius of the gathered band in largest edges near the curve, then doubled per retry.
_FIRST_RADIUS = 4.0
_ATTEMPTS = 4


def insert_curve_mpi(
    comm: Comm,
    mesh: vtkDataSet,
    curve: vtkPolyData | None,
    options: Options,
    constraints: vtkPolyData | None = None,
):
    """The parallel insertion: every rank calls it with its pieces; returns this rank's
    ``(mesh_out, annotated, curve_out, result)`` or raises the same error on every rank.

    See :mod:`pvcurveinsert.parallel` for the method.  Warnings of the engine
    (run on the gathering rank) are issued on every rank.

    Parameters
    ----------
    comm : Comm
        Over ParaView's controller (``Comm(global_controller())``).
    mesh : vtkUnstructuredGrid or vtkPolyData
        This rank's piece of the triangle mesh (may be empty).
    curve : vtkPolyData, sequence of (n, 2|3) arrays, or None
        This rank's curve input (may be empty: the curves are gathered from all
        ranks, see :func:`.curves.merged_curves`; several curves make a network).
    options : Options
        A per-curve ``kind`` or ``closed`` counts either this rank's curves or,
        the same on every rank, the gathered ones.
    constraints : vtkPolyData, optional
        This rank's Constraints input (polylines along mesh edges to keep; the
        lines of all ranks count, a line several ranks hold once).  Each
        piece's own interface record (field data ``CurveEdges``) is kept too.

    Examples
    --------
    >>> import numpy as np
    >>> from vtkmodules.vtkParallelCore import vtkDummyController  # one rank
    >>> from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> plane = vtkPlaneSource(); plane.SetResolution(8, 8)
    >>> tri = vtkTriangleFilter(); tri.SetInputConnection(plane.GetOutputPort()); _ = tri.Update()
    >>> curve = arrays_to_polydata(np.array([[-0.5, 0.1, 0], [0, -0.1, 0], [0.5, 0.1, 0]]),
    ...                            lines=[np.arange(3)])
    >>> out, annotated, line, result = insert_curve_mpi(
    ...     Comm(vtkDummyController()), tri.GetOutput(), curve, Options())
    >>> out.GetNumberOfCells(), result.statistics["MPIRanks"]
    (134, 1)
    """
    if options.crack:  # every rank has the same options: all raise, none waits
        msg = (
            "crack=True is not supported under MPI yet: run the insertion on one process "
            "(the crack vertices' stars may span several pieces)"
        )
        raise errors.InvalidOptionError(msg)
    t0 = time.perf_counter()
    phase = _Phases(comm)
    piece = phase(Piece, mesh)
    summaries = comm.allgather(phase(_piece_summary, piece))
    common = phase(_check_pieces, summaries)
    previous_max = _previous_max(comm, phase(_input_regions, piece, common))
    mine = phase(local_share, phase(_local_curves, curve), options)
    curves, options = phase(merged_curves, comm.allgather(mine), options)
    objs = phase(make_curves, curves, options)
    kept = _kept_rows(comm, phase, piece, mesh, constraints)
    published = comm.allgather(phase(_published_boundary, piece))
    inter = phase(_interfaces, comm, piece, published)
    ls = phase(exact_length_scale, piece, inter)
    typical = _typical(comm, piece, common)
    near = phase(_longest_near_edge, piece, _curve_samples(objs, typical), 2.0 * typical)
    h = max(comm.allgather(near)) or typical
    verdict = packets = None
    for attempt in range(_ATTEMPTS + 1):
        # Wider each time; the last attempt gathers every cell (always complete).
        radius = _FIRST_RADIUS * h * (2.0**attempt) if attempt < _ATTEMPTS else None
        samples = _curve_samples(objs, 0.5 * radius) if radius is not None else None
        share = phase(_band_share, piece, inter, ls, samples, radius)
        counts = comm.allgather(len(share["cells"]))
        if sum(counts) == 0:
            phase(_raise_outside)
        gather = int(np.argmax(counts))  # the rank holding most of them: the least to send
        verdict = None
        t = time.perf_counter()
        if comm.rank == gather:
            got = {r: comm.recv(r) for r in range(comm.size) if r != gather}
            got[gather] = share
            verdict = _engine([got[r] for r in range(comm.size)], common, curves, options, kept)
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
    boundary = published[comm.rank]["edges"]
    out = phase(_assemble_rank, piece, packet, ls, options.length_scale_factor, common, boundary)
    cut = merge_rows([verdict["curve_edges"], kept])  # the kept ones outside the band too
    part = phase(_label_piece, out, cut, previous_max is not None)
    every = comm.allgather(part["share"])
    phase(_set_regions, out, part, phase(global_ids, every, previous_max)[comm.rank])
    low = float(out[3][names.MIN_ANGLE].min()) if len(out[1]) else np.inf
    final_min = min(comm.allgather(low))
    n_unique = sum(comm.allgather(int(np.count_nonzero(inter.serial_key[:, 0] == comm.rank))))
    stats = _statistics(verdict, n_unique, common, final_min, comm.size, gather)
    stats["MPIAttempts"] = np.array([attempt + 1])
    stats.update({f"Time_mpi_{k}": np.array([v]) for k, v in phase.times.items()})
    for category, text in verdict["warnings"]:
        warnings.warn(text, _warning_class(category), stacklevel=2)
    curve_out = verdict["curve"] if comm.rank == 0 else None
    stats[names.CURVE_EDGES] = part["curve_edges"]
    return phase(_to_vtk, piece, mesh, out, stats, curve_out, time.perf_counter() - t0)


def _kept_rows(comm: Comm, phase, piece: Piece, mesh, constraints) -> dict:
    """The kept interfaces of all ranks as coordinate rows (see :mod:`.kept`): the
    pieces' records, then the Constraints lines numbered after the recorded ids."""
    recorded = merge_rows(comm.allgather(phase(record_rows, piece, mesh)))
    lines = phase(_local_lines, constraints)
    lines = phase(_unique_lines, comm.allgather(lines))
    if not lines:
        return recorded
    found = comm.allgather(phase(constraint_found, piece, lines))
    given = phase(constraint_rows, lines, found, next_id(recorded))
    return merge_rows([recorded, given])


def _local_lines(data) -> list:
    if data is None or data.GetNumberOfPoints() == 0:
        return []
    return _local_curves(data)


def _unique_lines(every: list[list]) -> list:
    """The constraint lines of all ranks, a line several ranks hold (same bytes) once."""
    out, seen = [], set()
    for lines in every:
        for c in lines:
            key = (c.shape, c.tobytes())
            if key not in seen:
                seen.add(key)
                out.append(c)
    return out


def _input_regions(piece: Piece, common: dict):
    """This rank's input ``Region`` checked (int64), if the ranks carry one; else None."""
    if names.REGION not in common["cell_arrays"]:
        return None
    return input_regions(piece.cell_data)


def _previous_max(comm: Comm, previous) -> int | None:
    """The largest input ``Region`` over all ranks (None without one): new ids start above."""
    highs = comm.allgather(None if previous is None else int(previous.max(initial=-(2**62))))
    if all(h is None for h in highs):
        return None
    return max(h for h in highs if h is not None)


def _label_piece(out, curve_edges: dict, carried: bool) -> dict:
    """This rank's local components (see :mod:`.regions`); the carried ids leave ``cd``."""
    points, tris, _, cd, _, _, maybe_boundary = out
    previous = cd.pop(PREVIOUS, None)
    if carried and previous is None:  # an empty piece
        previous = np.zeros(len(tris), dtype=np.int64)
    return label_piece(points, tris, previous, curve_edges, maybe_boundary)


def _set_regions(out, part: dict, component_ids: np.ndarray) -> None:
    out[3][names.REGION] = component_ids[part["component"]].astype(np.int32)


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
    """This rank's curves: a polydata (none if empty), or arrays as ``insert_curve`` takes."""
    if curve is None or (isinstance(curve, vtkPolyData) and curve.GetNumberOfPoints() == 0):
        return []
    return [np.array(c, dtype=np.float64) for c in curve_arrays(curve)]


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


def _assemble_rank(
    piece: Piece, packet: dict, ls: np.ndarray, factor: float, common: dict, boundary=None
):
    """This rank's output arrays: its own cells, less the dropped, plus the packet's;
    and the output points among which the output piece's boundary is (for the
    labelling): the input piece's boundary (``boundary``, its directed edges) and
    the corners of the dropped and of the received cells (the band)."""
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
        arr = prow.take(_column(piece.point_data, key, common["specs"]["points"][key]))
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
        arr = crow.take(_column(piece.cell_data, key, common["specs"]["cells"][key]))
        if len(tris_in):
            arr[crow.new] = packet["cell_data"][key]
        cd[key] = arr
    if names.REGION in common["cell_arrays"] and piece.m:  # the carried ids, for the labels
        prev = crow.take(input_regions(piece.cell_data))
        if len(tris_in):
            prev[crow.new] = packet["cell_data"][PREVIOUS]
        cd[PREVIOUS] = prev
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
    maybe = None
    if boundary is not None:
        kept = np.concatenate(
            [np.asarray(boundary).reshape(-1), piece.tris[drop_cells].reshape(-1)]
        )
        kept = kept[used[kept]]  # (removed points are not in the output)
        maybe = np.concatenate([where[kept], pmap[tris_in].reshape(-1)]).astype(np.int64)
    return points, tris, pd, cd, removed, scaled, maybe


def _column(data: dict, key: str, spec) -> np.ndarray:
    """``data[key]``, or an empty array of the common dtype and shape (an empty piece)."""
    if key in data:
        return np.asarray(data[key])
    dtype, shape = spec
    return np.zeros((0, *shape), dtype=np.dtype(dtype))


def _to_vtk(piece: Piece, mesh, out, stats: dict, curve: dict | None, seconds: float):
    """This rank's three outputs and its :class:`InsertionResult`."""
    points, tris, pd, cd, removed, scaled, _ = out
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
        curve_edges=stats[names.CURVE_EDGES][:, :2],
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
