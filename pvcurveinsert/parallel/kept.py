"""Kept interfaces under MPI: the pieces' interface records and the Constraints input.

A serial run keeps the interfaces of its input's ``CurveEdges`` record and of
``constraints=`` (:mod:`pvcurveinsert.core.interfaces`).  Under MPI each
rank's piece carries its own record (point ids of that piece: what an earlier
MPI run wrote), so the interfaces travel as *coordinates*: each rank turns its
record into rows of end points and curve id, every rank gets all rows, and
the gathering rank matches them to its gathered points by exact coordinates
(the kept edges inside the band are kept by the engine there).  The rows
outside the band come back unchanged: with the engine's curve edges they cut
the pieces' regions and make each piece's ``CurveEdges``.

A row table is a dict ``{"a": (k, 2), "b": (k, 2), "curve": (k,)}``, the form
of :func:`.regions.curve_edge_coordinates`.
"""

from __future__ import annotations

import numpy as np

from ..core import errors
from ..core.interfaces import _missing, _PointFinder, check_recorded
from ..vtkio import interface_record
from .pieces import Piece


def empty_rows() -> dict:
    return {"a": np.zeros((0, 2)), "b": np.zeros((0, 2)), "curve": np.zeros(0, dtype=np.int64)}


def record_rows(piece: Piece, mesh) -> dict:
    """This rank's interface record (field data ``CurveEdges``, ids of its input
    piece) as rows; the pairs with both ends in the owned cells must be edges of
    them (a record of another mesh, or of the whole mesh on a piece, is refused).

    Examples
    --------
    >>> from vtkmodules.vtkCommonDataModel import vtkPolyData
    >>> len(record_rows(Piece(vtkPolyData()), vtkPolyData())["curve"])
    0
    """
    record = interface_record(mesh)
    if record is None or np.asarray(record).size == 0:
        return empty_rows()
    table = np.asarray(record)
    n_in = mesh.GetNumberOfPoints()
    if table.ndim != 2 or table.shape[1] != 3 or table.dtype.kind not in "iuf":
        return _as_rows(piece, check_recorded(piece.xy, piece.tris, table))  # its error
    table = table.astype(np.int64)
    if ((table[:, :2] < 0) | (table[:, :2] >= n_in)).any() or (table[:, 2] < 0).any():
        msg = (
            "the input's 'CurveEdges' names a point outside this MPI rank's piece "
            f"(0..{n_in - 1}) or a negative curve id; {_WHOLE_MESH}"
        )
        raise errors.InvalidMeshError(msg)
    where = np.full(n_in, -1, dtype=np.int64)
    where[piece.point_in] = np.arange(piece.n)
    ids = where[table[:, :2]]
    mine = (ids >= 0).all(axis=1)  # pairs at ghost-only points: another rank's
    local = np.column_stack([ids[mine], table[mine, 2]])
    try:
        return _as_rows(piece, check_recorded(piece.xy, piece.tris, local))
    except errors.InvalidMeshError as exc:
        raise errors.InvalidMeshError(f"{exc}; {_WHOLE_MESH}") from None


# Why a piece's record can fail under MPI although the mesh is unchanged.
_WHOLE_MESH = (
    "under MPI each piece's record must hold that piece's own point ids (as an earlier MPI "
    "run writes it); a whole mesh's record does not survive its split into pieces: insert on "
    "one process, or give the interfaces as the Constraints input (port 2 of the earlier run)"
)


def _as_rows(piece: Piece, table: np.ndarray) -> dict:
    return {
        "a": piece.xy[table[:, 0]].copy(),
        "b": piece.xy[table[:, 1]].copy(),
        "curve": table[:, 2].astype(np.int64),
    }


def constraint_found(piece: Piece, polylines: list) -> list[np.ndarray]:
    """Per constraint, which of its segments are edges of this rank's cells
    (by exact coordinates); a repeated point is no segment (counted found)."""
    out = []
    for pts in polylines:
        xy = np.asarray(pts, dtype=np.float64)[:, :2]
        found = np.zeros(len(xy) - 1, dtype=bool)
        same = (xy[1:] == xy[:-1]).all(axis=1)
        if piece.n and len(xy) > 1:
            ids = _PointFinder(piece.xy, xy)(xy)
            segs = np.column_stack([ids[:-1], ids[1:]])
            here = np.flatnonzero((segs >= 0).all(axis=1) & ~same)
            gone = set(_missing(piece.tris, piece.n, segs[here]).tolist())
            found[[k for i, k in enumerate(here.tolist()) if i not in gone]] = True
        out.append(found | same)
    return out


def constraint_rows(polylines: list, every_found: list[list[np.ndarray]], first_id: int) -> dict:
    """The constraints' segments as rows, constraint ``j`` with curve id
    ``first_id + j``, once every segment is an edge on some rank.

    Raises
    ------
    InvalidCurveError
        Naming the constraint and its segment that is an edge on no rank.
    """
    parts = []
    for j, pts in enumerate(polylines):
        xy = np.asarray(pts, dtype=np.float64)[:, :2]
        found = np.logical_or.reduce([f[j] for f in every_found])
        if not found.all():
            k = int(np.flatnonzero(~found)[0])
            p, q = xy[k], xy[k + 1]
            msg = (
                f"constraint {j}, segment {k} from ({p[0]:.10g}, {p[1]:.10g}) to ({q[0]:.10g}, "
                f"{q[1]:.10g}) is not an edge of the mesh on any MPI rank: a constraint must "
                "run along mesh edges (matched by exact coordinates)"
            )
            raise errors.InvalidCurveError(msg)
        seg = ~(xy[1:] == xy[:-1]).all(axis=1)
        parts.append(
            {"a": xy[:-1][seg], "b": xy[1:][seg], "curve": np.full(int(seg.sum()), first_id + j)}
        )
    return merge_rows(parts)


def merge_rows(parts: list[dict]) -> dict:
    """The rows of all parts, each undirected edge once (its first row), sorted
    stably by curve id (the serial record lists kept ids first).

    Examples
    --------
    >>> r = {"a": np.array([[0.0, 0]]), "b": np.array([[1.0, 0]]), "curve": np.array([2])}
    >>> s = {"a": np.array([[1.0, 0]]), "b": np.array([[0.0, 0]]), "curve": np.array([2])}
    >>> merge_rows([r, s])["curve"].tolist()
    [2]
    """
    parts = [p for p in parts if len(p["curve"])]
    if not parts:
        return empty_rows()
    a = np.concatenate([p["a"] for p in parts])
    b = np.concatenate([p["b"] for p in parts])
    c = np.concatenate([p["curve"] for p in parts]).astype(np.int64)
    swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
    lo, hi = np.where(swap[:, None], b, a), np.where(swap[:, None], a, b)
    _, first = np.unique(np.column_stack([lo, hi]), axis=0, return_index=True)
    keep = np.sort(first)
    order = keep[np.argsort(c[keep], kind="stable")]
    return {"a": a[order], "b": b[order], "curve": c[order]}


def next_id(rows: dict) -> int:
    """The first curve id after the kept ones."""
    return int(rows["curve"].max()) + 1 if len(rows["curve"]) else 0


def gathered_table(xy: np.ndarray, tris: np.ndarray, rows: dict) -> np.ndarray:
    """The rows that are edges of the gathered cells, as (point, point, curve id)."""
    if not len(rows["curve"]) or not len(xy):
        return np.zeros((0, 3), dtype=np.int64)
    ends = np.concatenate([rows["a"], rows["b"]])
    ids = _PointFinder(xy, ends)(ends)
    k = len(rows["curve"])
    pairs = np.column_stack([ids[:k], ids[k:]])
    both = np.flatnonzero((pairs >= 0).all(axis=1))
    table = np.column_stack([pairs[both], rows["curve"][both]]).astype(np.int64)
    gone = _missing(tris, len(xy), table[:, :2])
    keep = np.ones(len(table), dtype=bool)
    keep[gone] = False
    return table[keep]


def renumber_new(ids: np.ndarray, local_first: int, first: int) -> np.ndarray:
    """The engine's curve ids with its new curves numbered from ``first`` (the
    gathered band may hold only some of the kept ids)."""
    ids = np.asarray(ids).copy()
    ids[ids >= local_first] += first - local_first
    return ids
