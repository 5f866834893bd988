"""Stitch the band back into the untouched rest of the mesh.

Unchanged points and cells are copied by slicing, in input order; new points
and cells are appended.  Every array follows the same index maps, so outside
the band the output is bit-for-bit the input.

The input is copied as runs of consecutive kept rows (one ``memcpy`` each:
only a few rows per run are dropped, all in the band) rather than through
boolean masks over the whole mesh; the one unavoidable whole-mesh gather,
renumbering the kept cells' points, writes straight into the output.
"""

from __future__ import annotations

import numpy as np

from . import names
from .quality import min_angles
from .result import InsertionResult
from .transfer import interpolate_point_array
from .trimesh import CURVE, V_CURVE, V_MOVED, V_REFINED, V_REMOVED

_MASK_ABOVE = 20_000  # more dropped rows than this: a boolean mask beats the Python loop


class Runs:
    """The rows ``0..n-1`` without the sorted, unique ``drop``, as slices.

    Examples
    --------
    >>> r = Runs(6, np.array([1, 4]))
    >>> r.n_kept, r.take(np.arange(6) * 10).tolist(), r.kept().tolist()
    (4, [0, 20, 30, 50], [0, 2, 3, 5])
    """

    def __init__(self, n: int, drop: np.ndarray) -> None:
        drop = np.asarray(drop, dtype=np.int64)
        self.n, self.drop = n, drop
        self.n_kept = n - len(drop)
        lo = np.concatenate([[0], drop + 1])
        hi = np.concatenate([drop, [n]])
        some = hi > lo
        self.lo, self.hi = lo[some], hi[some]
        self.dst = np.concatenate([[0], np.cumsum(self.hi - self.lo)[:-1]]).astype(np.int64)
        self.slices = list(zip(self.lo.tolist(), self.hi.tolist(), self.dst.tolist(), strict=True))
        self.mask = None
        if len(drop) > _MASK_ABOVE:
            self.mask = np.ones(n, dtype=bool)
            self.mask[drop] = False

    def take(self, values: np.ndarray, extra: int = 0) -> np.ndarray:
        """The kept rows of ``values`` in order, with room for ``extra`` rows after."""
        values = np.asarray(values)
        out = np.empty((self.n_kept + extra,) + values.shape[1:], dtype=values.dtype)
        if self.mask is not None:
            out[: self.n_kept] = values[self.mask]
            return out
        for a, b, d in self.slices:
            out[d : d + b - a] = values[a:b]
        return out

    def kept(self, extra: int = 0, fill: int = -1) -> np.ndarray:
        """Ids of the kept rows (int64), then ``extra`` entries of ``fill``."""
        out = np.empty(self.n_kept + extra, dtype=np.int64)  # each entry written once
        out[self.n_kept :] = fill
        for a, b, d in self.slices:
            out[d : d + b - a] = np.arange(a, b)
        return out

    def position(self, rows: np.ndarray) -> np.ndarray:
        """Where kept input rows ``rows`` land in the output."""
        return rows - np.searchsorted(self.drop, rows)

    def renumbered(self, tris: np.ndarray, new_id: np.ndarray, extra: int) -> np.ndarray:
        """The kept rows of ``tris`` through the point map ``new_id`` (int64), with
        room for ``extra`` rows after; the gather writes straight into the output."""
        out = np.empty((self.n_kept + extra, 3), dtype=np.int64)
        if self.mask is not None:
            out[: self.n_kept] = new_id[tris[self.mask]]
            return out
        for a, b, d in self.slices:
            np.take(new_id, tris[a:b], out=out[d : d + b - a], mode="clip")  # ids are valid
        return out


def assemble(ctx, *, points, z0, orientation, input_min, point_data, cell_data) -> InsertionResult:
    """Build the :class:`InsertionResult` of a finished run."""
    mesh, band, xy, tris = ctx.mesh, ctx.band, ctx.xy, ctx.tris
    n, m, nbv = len(xy), len(tris), len(band.vertices)
    flags = np.asarray(mesh.vflag, dtype=np.int64)
    lpts, ltri, lids = mesh.arrays()

    # ---- points: kept input points in order, then the new ones
    removed_local = np.flatnonzero(flags[:nbv] & V_REMOVED)
    removed_global = band.vertices[removed_local]  # sorted: band.vertices is
    prow = Runs(n, removed_global)
    n_kept = prow.n_kept
    new_local = np.arange(nbv, mesh.n_points)
    new_local = new_local[(flags[nbv:] & V_REMOVED) == 0]
    nq = len(new_local)
    out_of_old = np.cumsum(_keep_mask(n, removed_global))
    out_of_old -= 1  # (in place: one fresh mesh-sized array, not two)
    local_to_out = np.full(mesh.n_points, -1, dtype=np.int64)
    band_kept = (flags[:nbv] & V_REMOVED) == 0
    local_to_out[:nbv] = np.where(band_kept, out_of_old[band.vertices], -1)
    local_to_out[new_local] = n_kept + np.arange(nq)
    moved_local = np.flatnonzero((flags[:nbv] & V_MOVED) & ~(flags[:nbv] & V_REMOVED))
    moved_out = local_to_out[moved_local]

    out_points = prow.take(np.asarray(points, dtype=np.float64), nq)
    out_points[n_kept:, :2] = lpts[new_local]
    out_points[moved_out, :2] = lpts[moved_local]
    if points.shape[1] == 3:
        out_points[n_kept:, 2] = z0
    # ---- cells: surviving input cells in order, then the new ones
    src = np.asarray(mesh.tsrc, dtype=np.int64)[lids]
    survive = src >= 0
    gone = np.ones(len(band.cells), dtype=bool)
    gone[src[survive]] = False
    crow = Runs(m, band.cells[gone])  # band.cells is sorted
    new_tris = local_to_out[ltri[~survive]]
    if (new_tris < 0).any():  # pragma: no cover - would be an engine bug
        raise RuntimeError("a new triangle uses a removed vertex")
    if orientation < 0:
        new_tris = new_tris[:, ::-1]
    input_tris = tris if orientation > 0 else tris[:, ::-1]
    out_tris = crow.renumbered(input_tris, out_of_old, len(new_tris))
    out_tris[crow.n_kept :] = new_tris
    n_keep_cells = crow.n_kept

    # ---- where new and moved points and new cells come from in the input
    query_local = np.concatenate([new_local, moved_local])
    qxy = lpts[query_local]
    qcell, qbary = ctx.field.locate(qxy)
    qcell = _nearest_cell_fallback(ctx, qxy, qcell, qbary)
    qverts = band.vertices[ctx.band_local_tris[qcell]]
    new_cell_pts = lpts[ltri[~survive]]
    centroid = new_cell_pts.mean(axis=1)
    ccell, cbary = ctx.field.locate(centroid)
    ccell = _nearest_cell_fallback(ctx, centroid, ccell, cbary)
    source_cells = band.cells[ccell]

    # ---- result arrays
    status = np.zeros(len(out_points), dtype=np.uint8)
    status[moved_out] = names.MOVED
    cur = local_to_out[np.flatnonzero(flags & V_CURVE)]
    cur = cur[cur >= 0]
    status[cur] = names.ON_CURVE
    ref = local_to_out[np.flatnonzero(flags & V_REFINED)]
    status[ref[ref >= 0]] = names.REFINED
    opid = prow.kept(nq)

    factor = ctx.options.length_scale_factor
    scaled_ls = ctx.ls if factor == 1.0 else ctx.ls * factor
    ls_out = prow.take(scaled_ls, nq)
    if nq:
        ls_out[n_kept:] = ctx.field(lpts[new_local])
    if len(moved_local):
        ls_out[moved_out] = ctx.field(lpts[moved_local])

    cell_status = np.zeros(len(out_tris), dtype=np.uint8)
    cell_status[n_keep_cells:] = names.CELL_MODIFIED
    min_ang = crow.take(input_min, len(new_tris))
    min_ang[n_keep_cells:] = min_angles(out_points[:, :2], new_tris)
    # Kept cells with a moved point: all in the band (a moved point is never on
    # its rim, so its whole star is band cells), found among the survivors.
    kept_local = ltri[survive]
    moved_flag = (flags & V_MOVED) != 0
    touched_cells = band.cells[src[survive][moved_flag[kept_local].any(axis=1)]]
    if len(touched_cells):
        rows = crow.position(np.sort(touched_cells))
        cell_status[rows] = names.CELL_MODIFIED
        min_ang[rows] = min_angles(out_points[:, :2], out_tris[rows])
    ocid = crow.kept(len(new_tris))

    pd = {}
    for key, arr in point_data.items():
        arr = np.asarray(arr)
        vals = interpolate_point_array(arr, qverts, qbary)
        out = prow.take(arr, nq)
        out[n_kept:] = vals[:nq].astype(arr.dtype, copy=False)
        if len(moved_out):
            out[moved_out] = vals[nq:]
        pd[key] = out
    cd = {}
    for key, arr in cell_data.items():
        arr = np.asarray(arr)
        out = crow.take(arr, len(source_cells))
        out[n_keep_cells:] = arr[source_cells]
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
    ce = np.asarray(mesh.constrained_edges(CURVE), dtype=np.int64).reshape(-1, 2)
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


def _keep_mask(n: int, drop: np.ndarray) -> np.ndarray:
    keep = np.ones(n, dtype=bool)
    keep[drop] = False
    return keep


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
