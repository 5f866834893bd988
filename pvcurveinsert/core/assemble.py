"""Stitch the band back into the untouched rest of the mesh.

Every input point and cell that stays keeps its index: the output arrays
start as one copy of the input's, the new points and cells take the slots
of the removed ones (and, if there are more of them, the rows past the end).
Only when fewer new rows than removed ones come back do the last rows move
down into the slots left over.  So outside the band the output is the input
bit for bit -- coordinates, connectivity, ids and data -- and the whole-mesh
work is a copy of each array, with no renumbering pass over the cells
unless some points had to move.
"""

from __future__ import annotations

import numpy as np

from . import names
from .quality import min_angles
from .result import InsertionResult
from .transfer import interpolate_point_array
from .trimesh import CURVE, NEXT, PREV, V_CURVE, V_MOVED, V_REFINED, V_REMOVED


class Slots:
    """Where the rows go when ``drop`` rows of ``n`` leave and ``extra`` new rows come.

    Kept rows keep their index, except the ``movers`` (kept rows at or past
    the output's end when fewer rows come than leave), which move into the
    slots left free; ``new`` are the output rows of the new rows, in order.

    Examples
    --------
    >>> s = Slots(6, np.array([1, 4]), 1)
    >>> s.n_out, s.new.tolist(), s.movers.tolist(), s.targets.tolist()
    (5, [1], [5], [4])
    >>> s.take(np.arange(6) * 10).tolist()[0], s.take(np.arange(6) * 10).tolist()[4]
    (0, 50)
    >>> s.original_ids().tolist(), s.position(np.array([0, 5])).tolist()
    ([0, -1, 2, 3, 5], [0, 4])
    """

    def __init__(self, n: int, drop: np.ndarray, extra: int) -> None:
        drop = np.asarray(drop, dtype=np.int64)
        self.n, self.n_out = n, n - len(drop) + extra
        free = np.concatenate([drop[drop < self.n_out], np.arange(n, self.n_out)])
        self.new = free[:extra]
        tail = np.arange(self.n_out, n)
        self.movers = tail[~_in_sorted(drop, tail)]  # sorted
        self.targets = free[extra:]  # where the movers go
        if len(self.movers) != len(self.targets):  # pragma: no cover - counting guarantees it
            raise RuntimeError("the rows to move do not fill the free slots")

    def take(self, values: np.ndarray) -> np.ndarray:
        """``values`` (n, ...) laid out for the output; the ``new`` rows are left unset."""
        values = np.asarray(values)
        out = np.empty((self.n_out,) + values.shape[1:], dtype=values.dtype)
        k = min(self.n, self.n_out)
        out[:k] = values[:k]
        if len(self.movers):
            out[self.targets] = values[self.movers]
        return out

    def position(self, rows: np.ndarray) -> np.ndarray:
        """Output row of kept input rows ``rows``."""
        rows = np.asarray(rows, dtype=np.int64)
        if not len(self.movers):
            return rows
        out = rows.copy()
        moved = _in_sorted(self.movers, rows)
        out[moved] = self.targets[np.searchsorted(self.movers, rows[moved])]
        return out

    def original_ids(self) -> np.ndarray:
        """Input row of every output row (int64), -1 for the new ones."""
        out = np.arange(self.n_out, dtype=np.int64)
        out[self.new] = -1
        out[self.targets] = self.movers
        return out


def _in_sorted(sorted_ids: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Mask of the ``ids`` found in ``sorted_ids``."""
    if not len(sorted_ids):
        return np.zeros(len(ids), dtype=bool)
    pos = np.minimum(np.searchsorted(sorted_ids, ids), len(sorted_ids) - 1)
    return sorted_ids[pos] == ids


def assemble(ctx, *, points, z0, orientation, point_data, cell_data) -> InsertionResult:
    """Build the :class:`InsertionResult` of a finished run."""
    input_min = ctx.input_min
    mesh, band, xy, tris = ctx.mesh, ctx.band, ctx.xy, ctx.tris
    n, m, nbv = len(xy), len(tris), len(band.vertices)
    flags = np.asarray(mesh.vflag, dtype=np.int64)
    lpts, ltri, lids = mesh.arrays()

    # ---- points: kept input points keep their index; new ones take the removed slots
    removed_local = np.flatnonzero(flags[:nbv] & V_REMOVED)
    removed_global = band.vertices[removed_local]  # sorted: band.vertices is
    new_local = np.arange(nbv, mesh.n_points)
    new_local = new_local[(flags[nbv:] & V_REMOVED) == 0]
    nq = len(new_local)
    prow = Slots(n, removed_global, nq)
    local_to_out = np.full(mesh.n_points, -1, dtype=np.int64)
    band_kept = (flags[:nbv] & V_REMOVED) == 0
    local_to_out[:nbv] = np.where(band_kept, prow.position(band.vertices), -1)
    local_to_out[new_local] = prow.new
    moved_local = np.flatnonzero((flags[:nbv] & V_MOVED) & ~(flags[:nbv] & V_REMOVED))
    moved_out = local_to_out[moved_local]

    out_points = prow.take(np.asarray(points, dtype=np.float64))
    out_points[prow.new, :2] = lpts[new_local]
    out_points[moved_out, :2] = lpts[moved_local]
    if points.shape[1] == 3:
        out_points[prow.new, 2] = z0
    # ---- cells: the same, for the input cells that survive and the new ones
    src = np.asarray(mesh.tsrc, dtype=np.int64)[lids]
    survive = src >= 0
    gone = np.ones(len(band.cells), dtype=bool)
    gone[src[survive]] = False
    new_local_tris = ltri[~survive]
    crow = Slots(m, band.cells[gone], len(new_local_tris))  # band.cells is sorted
    new_tris = local_to_out[new_local_tris]
    if (new_tris < 0).any():  # pragma: no cover - would be an engine bug
        raise RuntimeError("a new triangle uses a removed vertex")
    if orientation < 0:
        new_tris = new_tris[:, ::-1]
        new_local_tris = new_local_tris[:, ::-1]
    input_tris = tris if orientation > 0 else tris[:, ::-1]
    out_tris = crow.take(input_tris)
    _renumber_movers(out_tris, input_tris, prow, crow, band.cells[gone])
    out_tris[crow.new] = new_tris

    # ---- where new and moved points and new cells come from in the input
    query_local = np.concatenate([new_local, moved_local])
    qxy = lpts[query_local]
    qcell, qbary = ctx.field.locate(qxy)
    qcell = _nearest_cell_fallback(ctx, qxy, qcell, qbary)
    qverts = band.vertices[ctx.band_local_tris[qcell]]
    centroid = lpts[ltri[~survive]].mean(axis=1)
    ccell, cbary = ctx.field.locate(centroid)
    ccell = _nearest_cell_fallback(ctx, centroid, ccell, cbary)
    source_cells = band.cells[ccell]

    # ---- result arrays
    status = np.zeros(prow.n_out, dtype=np.uint8)
    status[moved_out] = names.MOVED
    cur = local_to_out[np.flatnonzero(flags & V_CURVE)]
    status[cur[cur >= 0]] = names.ON_CURVE
    ref = local_to_out[np.flatnonzero(flags & V_REFINED)]
    status[ref[ref >= 0]] = names.REFINED
    opid = prow.original_ids()

    factor = ctx.options.length_scale_factor
    scaled_ls = ctx.ls if factor == 1.0 else ctx.ls * factor
    ls_out = prow.take(scaled_ls)
    ls_out[prow.new] = ctx.field(lpts[new_local]) if nq else 0.0
    if len(moved_local):
        ls_out[moved_out] = ctx.field(lpts[moved_local])

    cell_status = np.zeros(crow.n_out, dtype=np.uint8)
    cell_status[crow.new] = names.CELL_MODIFIED
    min_ang = crow.take(input_min)
    min_ang[crow.new] = min_angles(lpts, new_local_tris)  # the band's copy of the points
    # Kept cells with a moved point: all in the band (a moved point is never on
    # its rim, so its whole star is band cells), found among the survivors.
    moved_flag = (flags & V_MOVED) != 0
    kept_local = ltri[survive]
    hit = moved_flag[kept_local].any(axis=1)
    touched = band.cells[src[survive][hit]]
    if len(touched):
        rows = crow.position(touched)
        cell_status[rows] = names.CELL_MODIFIED
        local = kept_local[hit] if orientation > 0 else kept_local[hit][:, ::-1]
        min_ang[rows] = min_angles(lpts, local)
    ocid = crow.original_ids()

    pd = {}
    for key, arr in point_data.items():
        arr = np.asarray(arr)
        vals = interpolate_point_array(arr, qverts, qbary)
        out = prow.take(arr)
        out[prow.new] = vals[:nq].astype(arr.dtype, copy=False)
        if len(moved_out):
            out[moved_out] = vals[nq:]
        pd[key] = out
    cd = {}
    for key, arr in cell_data.items():
        arr = np.asarray(arr)
        out = crow.take(arr)
        out[crow.new] = arr[source_cells]
        cd[key] = out
    pd[names.LENGTH_SCALE] = ls_out
    pd[names.POINT_STATUS] = status
    pd[names.ORIGINAL_POINT_ID] = opid
    cd[names.MIN_ANGLE] = min_ang
    cd[names.CELL_STATUS] = cell_status
    cd[names.ORIGINAL_CELL_ID] = ocid

    removed_flag = np.zeros(n, dtype=np.uint8)
    removed_flag[removed_global] = 1
    n_moved = len(moved_local)
    curve_vertices = np.unique(
        np.concatenate([np.asarray(r.chain, dtype=np.int64) for r in ctx.curves])
    )
    stats = {
        "InitialVertices": n,
        "InitialMinAngle": float(input_min.min()),
        "Removed": len(removed_local),
        "Inserted": len(curve_vertices),
        "ReusedVertices": int(np.count_nonzero(curve_vertices < nbv)),
        "Smoothed": n_moved,
        "RefinementPoints": int(np.count_nonzero(flags & V_REFINED)),
        "FinalVertices": len(out_points),
        "FinalMinAngle": float(min_ang.min()),
        "UnchangedVertices": n - len(removed_local) - n_moved,
        "EquidistributionSweeps": ctx.sweeps,
        "BandCells": len(band.cells),
    }
    field_data = {k: np.array([v]) for k, v in stats.items()}
    for k, v in ctx.options.as_dict().items():
        field_data[f"Option_{k}"] = np.array([str(v) if not isinstance(v, (int, float)) else v])

    curve_pts, curve_ids, lines, cpd, ccd = _curve_output(ctx, local_to_out, lpts, out_points)
    ce = _curve_edges(mesh)
    return InsertionResult(
        points=out_points,
        triangles=out_tris,
        point_data=pd,
        cell_data=cd,
        field_data=field_data,
        input_point_data={names.LENGTH_SCALE: scaled_ls, names.REMOVED: removed_flag},
        input_cell_data={names.MIN_ANGLE: input_min},
        curve_points=curve_pts,
        curve_lines=lines,
        curve_point_data=cpd,
        curve_cell_data=ccd,
        curve_edges=local_to_out[ce],
        curve_point_ids=curve_ids,
    )


def _renumber_movers(out_tris, input_tris, prow: Slots, crow: Slots, gone: np.ndarray) -> None:
    """Kept cells that use a point which moved to a new index get that index
    (one byte gather over the cells; only when some points had to move)."""
    if not len(prow.movers):
        return
    mark = np.zeros(prow.n, dtype=bool)
    mark[prow.movers] = True
    g = np.take(mark, input_tris)
    cells = np.flatnonzero(g[:, 0] | g[:, 1] | g[:, 2])
    cells = cells[~_in_sorted(gone, cells)]  # dropped cells are replaced anyway
    out_tris[crow.position(cells)] = prow.position(input_tris[cells].reshape(-1)).reshape(-1, 3)


def _nearest_cell_fallback(ctx, qxy, cell, bary):
    """Query points that the frozen field cannot place (round-off at the rim
    of the band) take the band cell whose centroid is nearest."""
    bad = np.flatnonzero(cell < 0)
    if len(bad) == 0:
        return cell
    cent = ctx.xy[ctx.band.vertices][ctx.band_local_tris].mean(axis=1)
    for k in bad.tolist():
        j = int(np.argmin(((cent - qxy[k]) ** 2).sum(axis=1)))
        cell[k] = j
        bary[k] = (1 / 3, 1 / 3, 1 / 3)
    return cell


def _curve_output(ctx, local_to_out, lpts, out_points):
    """The curves as polylines with arc-length and length-scale arrays."""
    pts, ids_out, lines, arc, arc0, lsv, cid = [], [], [], [], [], [], []
    offset = 0
    for k, run_ in enumerate(ctx.curves):
        chain = list(run_.chain)
        closed = len(chain) > 2 and chain[0] == chain[-1]
        verts = chain[:-1] if closed else chain
        xy = lpts[verts]
        s, _ = run_.curve.closest(xy)
        if closed and len(s) > 0:
            s[0] = 0.0
        s0 = np.interp(s, run_.s_final, run_.s_initial)
        pts.append(out_points[local_to_out[verts]])
        ids_out.append(local_to_out[verts])
        arc.append(s)
        arc0.append(s0)
        lsv.append(ctx.field(xy))
        ids = offset + np.arange(len(verts))
        if closed:
            ids = np.append(ids, offset)
        lines.append(ids.astype(np.int64))
        cid.append(k)
        offset += len(verts)
    cpd = {
        names.LENGTH_SCALE: np.concatenate(lsv),
        names.ARC_LENGTH: np.concatenate(arc),
        names.INITIAL_ARC_LENGTH: np.concatenate(arc0),
    }
    ccd = {names.CURVE_ID: np.asarray(cid, dtype=np.int32)}
    return np.concatenate(pts), np.concatenate(ids_out), lines, cpd, ccd


def _curve_edges(mesh) -> np.ndarray:
    """The curve edges of the band as (k, 2) local ids, each once (vectorised
    :meth:`~.trimesh.TriMesh.constrained_edges`)."""
    e = np.flatnonzero(np.asarray(mesh.cons, dtype=np.int64) & CURVE)
    e = e[np.asarray(mesh.alive, dtype=bool)[e // 3]]
    tv = np.asarray(mesh.tv, dtype=np.int64)
    t, i = e - e % 3, e % 3
    a = tv[t + np.take(NEXT, i)]
    b = tv[t + np.take(PREV, i)]
    once = (np.asarray(mesh.twin, dtype=np.int64)[e] < 0) | (a < b)
    return np.column_stack([a[once], b[once]])
