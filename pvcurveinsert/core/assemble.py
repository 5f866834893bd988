"""Stitch the band back into the untouched rest of the mesh.

Unchanged points and cells are copied by slicing, in input order; new points
and cells are appended.  Every array follows the same index maps, so outside
the band the output is bit-for-bit the input.
"""

from __future__ import annotations

import numpy as np

from . import names
from .quality import min_angles
from .result import InsertionResult
from .transfer import assemble_cell_array, assemble_point_array, interpolate_point_array
from .trimesh import CURVE, V_CURVE, V_MOVED, V_REFINED, V_REMOVED


def assemble(ctx, *, points, z0, orientation, input_min, point_data, cell_data) -> InsertionResult:
    """Build the :class:`InsertionResult` of a finished run."""
    mesh, band, xy, tris = ctx.mesh, ctx.band, ctx.xy, ctx.tris
    n, m, nbv = len(xy), len(tris), len(band.vertices)
    flags = np.asarray(mesh.vflag, dtype=np.int64)
    lpts, ltri, lids = mesh.arrays()

    # ---- points: kept input points in order, then the new ones
    removed_local = np.flatnonzero(flags[:nbv] & V_REMOVED)
    keep_pt = np.ones(n, dtype=bool)
    keep_pt[band.vertices[removed_local]] = False
    out_of_old = np.cumsum(keep_pt) - 1
    n_kept = int(keep_pt.sum())
    new_local = np.arange(nbv, mesh.n_points)
    new_local = new_local[(flags[nbv:] & V_REMOVED) == 0]
    local_to_out = np.full(mesh.n_points, -1, dtype=np.int64)
    local_to_out[:nbv] = np.where(keep_pt[band.vertices], out_of_old[band.vertices], -1)
    local_to_out[new_local] = n_kept + np.arange(len(new_local))
    moved_local = np.flatnonzero((flags[:nbv] & V_MOVED) & ~(flags[:nbv] & V_REMOVED))

    out_points = np.empty((n_kept + len(new_local), points.shape[1]), dtype=np.float64)
    out_points[:n_kept] = points[keep_pt]
    out_points[n_kept:, :2] = lpts[new_local]
    moved_out = local_to_out[moved_local]
    out_points[moved_out, :2] = lpts[moved_local]
    if points.shape[1] == 3:
        out_points[n_kept:, 2] = z0
    # ---- cells: surviving input cells in order, then the new ones
    src = np.asarray(mesh.tsrc, dtype=np.int64)[lids]
    survive = src >= 0
    keep_cell = np.ones(m, dtype=bool)
    keep_cell[band.cells] = False
    keep_cell[band.cells[src[survive]]] = True
    new_tris = local_to_out[ltri[~survive]]
    if (new_tris < 0).any():  # pragma: no cover - would be an engine bug
        raise RuntimeError("a new triangle uses a removed vertex")
    input_tris = tris if orientation > 0 else tris[:, ::-1]
    kept_tris = out_of_old[input_tris[keep_cell]]
    if orientation < 0:
        new_tris = new_tris[:, ::-1]
    out_tris = np.concatenate([kept_tris, new_tris]).astype(np.int64)
    n_keep_cells = len(kept_tris)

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
    opid = np.concatenate([np.flatnonzero(keep_pt), np.full(len(new_local), -1)]).astype(np.int64)

    scaled_ls = ctx.ls * ctx.options.length_scale_factor
    new_ls = ctx.field(lpts[new_local]) if len(new_local) else np.zeros(0)
    moved_ls = ctx.field(lpts[moved_local]) if len(moved_local) else np.zeros(0)
    ls_out = np.concatenate([scaled_ls[keep_pt], new_ls])
    ls_out[moved_out] = moved_ls

    cell_status = np.zeros(len(out_tris), dtype=np.uint8)
    cell_status[n_keep_cells:] = names.CELL_MODIFIED
    moved_mark = np.zeros(n, dtype=bool)
    moved_mark[band.vertices[moved_local]] = True
    touched = moved_mark[tris[keep_cell]].any(axis=1)
    cell_status[:n_keep_cells][touched] = names.CELL_MODIFIED
    min_ang = np.concatenate([input_min[keep_cell], min_angles(out_points[:, :2], new_tris)])
    if touched.any():
        rows = np.flatnonzero(touched)
        min_ang[rows] = min_angles(out_points[:, :2], kept_tris[rows])
    ocid = np.concatenate([np.flatnonzero(keep_cell), np.full(len(new_tris), -1)])

    pd = {}
    nq = len(new_local)
    for key, arr in point_data.items():
        arr = np.asarray(arr)
        vals = interpolate_point_array(arr, qverts, qbary)
        pd[key] = assemble_point_array(arr, keep_pt, vals[:nq], moved_out, vals[nq:])
    cd = {
        key: assemble_cell_array(np.asarray(a), keep_cell, source_cells)
        for key, a in cell_data.items()
    }
    pd[names.LENGTH_SCALE] = ls_out
    pd[names.POINT_STATUS] = status
    pd[names.ORIGINAL_POINT_ID] = opid
    cd[names.MIN_ANGLE] = min_ang
    cd[names.CELL_STATUS] = cell_status
    cd[names.ORIGINAL_CELL_ID] = ocid.astype(np.int64)

    removed_global = band.vertices[removed_local]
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
