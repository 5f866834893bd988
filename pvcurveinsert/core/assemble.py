"""Stitch the band back into the untouched rest of the mesh.

Every input point and cell that stays keeps its index: the output arrays
start as one copy of the input's, the new points and cells take the slots
of the removed ones (and, if there are more of them, the rows past the end).
Only when fewer new rows than removed ones come back do the last rows move
down into the slots left over.  So outside the band the output is the input
bit for bit -- coordinates, connectivity, ids and data -- and the whole-mesh
work is a copy of each array, with no renumbering pass over the cells
unless some points had to move.

At a million cells the copies' page faults and memory traffic are most of
the cost, so nothing else touches every row: the input's smallest angle is
read while its copy is in the cache, and the output's comes from the band
unless the input's smallest angle was in a changed cell.  The band-sized
work is kept to one pass too: each list of the band mesh is converted once,
one location query gives the length scale and the point data at the new and
moved points and the curve vertices, and the new cells' source cells are
searched only if some cell array varies over the band.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from . import names
from .crack import open_cracks
from .errors import InternalError
from .meshcheck import _loops
from .overlap import triangle_overlaps
from .quality import min_angles
from .regions import closes_no_loop, label_regions, mesh_components, previous_regions
from .result import InsertionResult
from .transfer import interpolate_point_array, is_density, largest_overlap, overlap_mean
from .trimesh import CURVE, NEXT, PREV, V_BOUNDARY, V_CURVE, V_MOVED, V_REFINED, V_REMOVED

if TYPE_CHECKING:
    from .band import Band
    from .lengthscale import LengthScaleField
    from .options import Options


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
            raise InternalError("the rows to move do not fill the free slots")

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


_CHUNK = 1 << 16  # rows per chunk of _take_with_min: a chunk stays in the cache


def _take_with_min(slots: Slots, values: np.ndarray) -> tuple[np.ndarray, float]:
    """``slots.take(values)`` and ``values.min()`` in one pass over memory: each
    chunk's minimum is read just after the chunk is copied, while it is in the cache."""
    values = np.asarray(values)
    k = min(slots.n, slots.n_out)
    if k < _CHUNK:
        return slots.take(values), float(values.min())
    out = np.empty((slots.n_out,) + values.shape[1:], dtype=values.dtype)
    mins = [values[k:].min()] if k < slots.n else []
    for lo in range(0, k, _CHUNK):
        hi = min(lo + _CHUNK, k)
        part = out[lo:hi]
        part[...] = values[lo:hi]
        mins.append(part.min())
    if len(slots.movers):
        out[slots.targets] = values[slots.movers]
    low = float(np.min(mins))
    if low == 0.0:  # which zero (+0 or -0) a minimum returns depends on the order
        low = float(values.min())
    return out, low


def _in_sorted(sorted_ids: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Mask of the ``ids`` found in ``sorted_ids``."""
    if not len(sorted_ids):
        return np.zeros(len(ids), dtype=bool)
    pos = np.minimum(np.searchsorted(sorted_ids, ids), len(sorted_ids) - 1)
    return sorted_ids[pos] == ids


@dataclass(frozen=True)
class StitchInput:
    """What :func:`assemble` reads: the checked input mesh, the band and the stages' record.

    ``xy``, ``tris`` (counter-clockwise), ``ls`` (eq. 1, unscaled) and
    ``input_min`` (every input cell's smallest angle) are the whole input;
    ``band`` holds the finished band mesh, ``field`` its frozen length-scale
    field, ``curves`` the :class:`~.pipeline.CurveRun` of each curve (chain,
    placement), ``sweeps`` the placement's Gauss-Seidel sweeps.
    """

    xy: np.ndarray
    tris: np.ndarray
    ls: np.ndarray
    input_min: np.ndarray
    band: Band
    field: LengthScaleField
    curves: list
    options: Options
    sweeps: int
    boundary: np.ndarray  # the input's boundary edges (from the mesh checks)
    # kept interfaces: (point, point, curve id) in input ids; this run's first curve id
    kept: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    first_id: int = 0
    crack_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # the checked mesh's memo (:class:`~.prepare.CheckedMesh`): facts of the input alone
    memo: dict = field(default_factory=dict)

    @property
    def mesh(self):
        """The band's :class:`~.trimesh.TriMesh`, as the stages left it."""
        return self.band.mesh

    @property
    def band_local_tris(self) -> np.ndarray:
        """The band's input cells in band-local vertex ids."""
        return self.band.local


def assemble(
    ctx: StitchInput, *, points, z0, orientation, point_data, cell_data, reused: bool = False
) -> InsertionResult:
    """Build the :class:`InsertionResult` of a finished run (``ctx``: see :class:`StitchInput`)."""
    input_min = ctx.input_min
    band, tris = ctx.band, ctx.tris
    n, m, nbv = len(ctx.xy), len(tris), len(band.vertices)
    bm = _BandArrays(ctx.mesh)
    flags, lpts, ltri = bm.flags, bm.points, bm.tris

    # ---- points: kept input points keep their index; new ones take the removed slots
    removed_local = np.flatnonzero(flags[:nbv] & V_REMOVED)
    removed_global = band.vertices[removed_local]  # sorted: band.vertices is
    new_local = nbv + np.flatnonzero((flags[nbv:] & V_REMOVED) == 0)
    nq = len(new_local)
    prow = Slots(n, removed_global, nq)
    local_to_out = np.full(len(flags), -1, dtype=np.int64)
    band_kept = (flags[:nbv] & V_REMOVED) == 0
    local_to_out[:nbv] = np.where(band_kept, prow.position(band.vertices), -1)
    local_to_out[new_local] = prow.new
    # (smoothing never moves a removed vertex: the removal came first)
    moved_local = np.flatnonzero((flags[:nbv] & (V_MOVED | V_REMOVED)) == V_MOVED)  # not gone
    moved_out = local_to_out[moved_local]

    out_points = prow.take(np.asarray(points, dtype=np.float64))
    out_points[prow.new, :2] = lpts[new_local]
    out_points[moved_out, :2] = lpts[moved_local]
    if points.shape[1] == 3:
        out_points[prow.new, 2] = z0
    # ---- cells: the same, for the input cells that survive and the new ones
    src = bm.tsrc
    survive = src >= 0
    gone = np.ones(len(band.cells), dtype=bool)
    gone[src[survive]] = False
    new_local_tris = ltri[~survive]
    crow = Slots(m, band.cells[gone], len(new_local_tris))  # band.cells is sorted
    new_tris = local_to_out[new_local_tris]
    if (new_tris < 0).any():  # pragma: no cover - would be an engine bug
        raise InternalError("a new triangle uses a removed vertex")
    if orientation < 0:
        new_tris = new_tris[:, ::-1]
    input_tris = tris if orientation > 0 else tris[:, ::-1]
    out_tris = crow.take(input_tris)
    _renumber_movers(out_tris, input_tris, prow, crow, band.cells[gone])
    out_tris[crow.new] = new_tris

    # ---- where the new and moved points and the curve vertices lie in the input
    chains = [np.asarray(r.chain, dtype=np.int64) for r in ctx.curves]
    qlocal = _query_vertices(new_local, moved_local, chains, len(flags))
    qxy = lpts[qlocal]
    qcell, qbary = ctx.field.locate(qxy)
    q_ls = _field_at(ctx.field, qcell, qbary, qxy)  # before the fallback changes the cells
    nqm = nq + len(moved_local)
    qcell = _nearest_cell_fallback(ctx, qxy[:nqm], qcell[:nqm], qbary[:nqm])
    qbary = qbary[:nqm]
    qverts = band.vertices[ctx.band_local_tris[qcell]]

    # ---- result arrays
    status = np.zeros(prow.n_out, dtype=np.uint8)
    status[moved_out] = names.MOVED
    cur = local_to_out[_curve_vertices(flags, band.kept_vertices, chains)]
    status[cur[cur >= 0]] = names.ON_CURVE
    ref = local_to_out[np.flatnonzero(flags & V_REFINED)]
    status[ref[ref >= 0]] = names.REFINED
    opid = prow.original_ids()

    factor = ctx.options.length_scale_factor
    scaled_ls = ctx.ls if factor == 1.0 else ctx.ls * factor
    ls_out = prow.take(scaled_ls)
    ls_out[prow.new] = q_ls[:nq]
    ls_out[moved_out] = q_ls[nq:nqm]

    cell_status = np.zeros(crow.n_out, dtype=np.uint8)
    cell_status[crow.new] = names.CELL_MODIFIED
    min_ang, initial_min = _take_with_min(crow, input_min)
    new_min = min_angles(lpts, new_local_tris if orientation > 0 else new_local_tris[:, ::-1])
    min_ang[crow.new] = new_min  # (from the band's copy of the points)
    # Kept cells with a moved point: all in the band (a moved point is never on
    # its rim, so its whole star is band cells), found among the survivors.
    moved_flag = (flags & V_MOVED) != 0
    kept_local = ltri[survive]
    hit = moved_flag[kept_local].any(axis=1)
    touched = band.cells[src[survive][hit]]
    touched_min = np.zeros(0)
    if len(touched):
        rows = crow.position(touched)
        cell_status[rows] = names.CELL_MODIFIED
        local = kept_local[hit] if orientation > 0 else kept_local[hit][:, ::-1]
        touched_min = min_angles(lpts, local)
        min_ang[rows] = touched_min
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
    arrays = {key: np.asarray(arr) for key, arr in cell_data.items()}
    previous = None
    if names.REGION in arrays:  # an earlier run's regions: carried like a material id
        previous = arrays[names.REGION] = previous_regions(arrays[names.REGION])
    changed_cells = _ChangedCells(
        ctx,
        crow,
        gone=band.cells[gone],
        new_tris=lpts[new_local_tris],
        touched=touched,
        touched_tris=lpts[kept_local[hit]] if len(touched) else np.zeros((0, 3, 2)),
    )
    cd = _cell_data(ctx, arrays, crow, changed_cells, lpts, new_local_tris)
    pd[names.LENGTH_SCALE] = ls_out
    pd[names.POINT_STATUS] = status
    pd[names.ORIGINAL_POINT_ID] = opid
    cd[names.MIN_ANGLE] = min_ang
    cd[names.CELL_STATUS] = cell_status
    cd[names.ORIGINAL_CELL_ID] = ocid
    curve_edges = _curve_edge_table(ctx, local_to_out, prow, bm)
    # Kept interfaces take the general labelling (the geometric one sees this call's curves).
    connected = previous is None and not len(ctx.kept) and _input_connected(ctx)
    if connected and _closes_no_loop(ctx, flags):
        cd[names.REGION] = np.zeros(len(out_tris), dtype=np.int32)
    else:
        cd[names.REGION] = label_regions(
            out_tris,
            len(out_points),
            curve_edges[:, :2],
            previous=cd.get(names.REGION) if previous is not None else None,
            xy=out_points[:, :2],
            previous_max=int(previous.max()) if previous is not None and len(previous) else None,
            # connected: loops and chords are labelled by geometry (core/loopfaces.py)
            connected=connected,
            boundary_points=(
                _boundary_points(ctx, flags, prow, removed_global, local_to_out)
                if connected
                else None
            ),
            domain=(ctx.xy, ctx.boundary),
        )

    opened = None
    if ctx.options.crack and ctx.curves:  # after the regions: those see the closed mesh
        band_rows = np.concatenate([crow.new, crow.position(band.cells[src[survive]])])
        opened, out_points, curve_edges = _open_cracks(
            ctx, out_tris, out_points, band_rows, chains, local_to_out, curve_edges, orientation
        )
        cd[names.CELL_STATUS][opened.changed] = names.CELL_MODIFIED
        for key, arr in pd.items():
            pd[key] = np.concatenate([arr, arr[opened.copied]])
        pd[names.ORIGINAL_POINT_ID][len(pd[names.ORIGINAL_POINT_ID]) - len(opened.copied) :] = -1

    removed_flag = np.zeros(n, dtype=np.uint8)
    removed_flag[removed_global] = 1
    n_moved = len(moved_local)
    curve_vertices = np.unique(np.concatenate(chains))
    changed = np.concatenate([band.cells[gone], touched])
    stats = {
        "InitialVertices": n,
        "InitialMinAngle": initial_min,
        "Removed": len(removed_local),
        "Inserted": len(curve_vertices),
        "ReusedVertices": int(np.count_nonzero(curve_vertices < nbv)),
        "Smoothed": n_moved,
        "RefinementPoints": int(np.count_nonzero((flags & (V_REFINED | V_REMOVED)) == V_REFINED)),
        "FinalVertices": len(out_points),
        "FinalMinAngle": _final_min_angle(
            min_ang, input_min, initial_min, changed, new_min, touched_min
        ),
        "UnchangedVertices": n - len(removed_local) - n_moved,
        "EquidistributionSweeps": ctx.sweeps,
        "BandCells": len(band.cells),
        "ReusedMeshChecks": int(reused),
    }
    field_data = {k: np.array([v]) for k, v in stats.items()}
    field_data[names.CURVE_EDGES] = curve_edges
    cracks = _crack_ids(ctx)
    if len(cracks):
        field_data[names.CRACK_IDS] = cracks
    for k, v in ctx.options.as_dict().items():
        field_data[f"Option_{k}"] = np.array([str(v) if not isinstance(v, (int, float)) else v])

    q_row = np.full(len(flags), -1, dtype=np.int64)
    q_row[qlocal] = np.arange(len(qlocal))
    curve_pts, curve_ids, lines, cpd, ccd = _curve_output(
        ctx, local_to_out, lpts, out_points, q_ls[q_row[np.concatenate(chains)]]
    )
    ce = _curve_edges(bm)
    if len(band.kept_vertices):
        ce = _without_kept(ce, ctx)
    ce = local_to_out[ce]
    if opened is not None:  # port 2 and the curve edges: the faces on the chains' left
        curve_ids = np.concatenate([_open_ends(c) for c in opened.chains_left])
        curve_pts = out_points[curve_ids]
        ce = _left_faces(opened)  # (with crack=True every curve of the call is a crack)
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
        curve_edges=ce,
        curve_point_ids=curve_ids,
    )


def _open_cracks(ctx, out_tris, out_points, band_rows, chains, local_to_out, table, orientation):
    """Open this call's curves as cracks (:mod:`.crack`): the cells change in place;
    returns the opening, the points with the copies appended and the interface
    record with every edge as it now is and both faces of each crack edge."""
    out_chains = [local_to_out[c] for c in chains]
    ids = [ctx.first_id + k for k in range(len(chains))]
    opened = open_cracks(
        out_tris, len(out_points), band_rows, out_chains, ids, orientation, points=out_points
    )
    points = np.concatenate([out_points, out_points[opened.copied]])
    mine = np.isin(table[:, 2], ids)
    table = np.concatenate([opened.remap_edges(table[~mine]), opened.faces])
    return opened, points, table


def _crack_ids(ctx) -> np.ndarray:
    """The curve ids of the output's cracks (field data ``CrackIds``): the kept
    ones of the input that are still recorded, and this call's if it cracked."""
    kept = np.asarray(ctx.crack_ids, dtype=np.int64).reshape(-1)
    kept = kept[np.isin(kept, ctx.kept[:, 2])] if len(kept) else kept
    if ctx.options.crack and ctx.curves:
        kept = np.concatenate([kept, ctx.first_id + np.arange(len(ctx.curves))])
    return np.unique(kept).astype(np.int64)


def _open_ends(chain: np.ndarray) -> np.ndarray:
    """A chain's vertices without the repeated first one of a closed chain."""
    return chain[:-1] if len(chain) > 2 and chain[0] == chain[-1] else chain


def _left_faces(opened) -> np.ndarray:
    """The crack edges on the chains' left faces, (k, 2) output ids."""
    parts = [np.column_stack([c[:-1], c[1:]]) for c in opened.chains_left]
    return np.concatenate(parts).astype(np.int64)


def _renumber_movers(out_tris, input_tris, prow: Slots, crow: Slots, gone: np.ndarray) -> None:
    """Kept cells that use a point which moved to a new index get that index
    (one comparison over the cells; only when some points had to move).

    The movers are the kept points at or past the output's end, and a kept
    cell uses no removed point: so the kept cells using a point past the end
    are exactly those using a mover.
    """
    if not len(prow.movers):
        return
    cells = np.flatnonzero(input_tris >= prow.n_out) // 3  # sorted, with repeats
    cells = cells[np.concatenate([[True], cells[1:] != cells[:-1]])] if len(cells) else cells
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


class _ChangedCells:
    """The band cells whose geometry changed, before and after, for the
    conservative transfer: the input cells dropped or touched (a kept cell
    with a smoothed vertex), and the output's new and touched cells -- the two
    sets tile the same polygon, since no vertex on its rim moved."""

    def __init__(self, ctx, crow: Slots, *, gone, new_tris, touched, touched_tris) -> None:
        self.old = np.concatenate([gone, touched]).astype(np.int64)
        self.rows = np.concatenate([crow.new, crow.position(touched)]).astype(np.int64)
        self.n_new = len(new_tris)  # the first n_new rows are the new cells
        self.tris = np.concatenate([new_tris, touched_tris]).reshape(-1, 3, 2)
        self.ctx = ctx

    def overlaps(self):
        """(index into ``rows``, input cell, area) of every overlap, sorted by the first.

        The overlaps of a cell add up to its area, up to the rounding of the
        clipping (relative to the band's cells, not to the cell: a sliver of
        area 1e-31 is clipped as accurately as its coordinates allow).  A cell
        with no measurable overlap takes the input cell under its centroid
        with all the weight (its area is then rounding anyway).
        """
        ctx = self.ctx
        if not len(self.rows):  # the curve ran along existing edges: nothing changed
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty, np.zeros(0)
        old_tris = ctx.xy[ctx.tris[self.old]]
        i, j, w = triangle_overlaps(self.tris, old_tris)
        j = self.old[j]
        total = np.bincount(i, weights=w, minlength=len(self.rows))
        area = _areas(self.tris)
        slack = 1e-3 * area + 1e-9 * float(np.mean(area))
        if not np.all(np.abs(total - area) <= slack):
            bad = int(np.argmax(np.abs(total - area) - slack))
            msg = (
                f"the input cells covered by new cell {int(self.rows[bad])} add up to "
                f"{total[bad]:.6g} of its area {area[bad]:.6g}"
            )
            raise InternalError(msg)
        empty = np.flatnonzero(total <= 0.0)
        if len(empty):
            centre = self.tris[empty].mean(axis=1)
            cell, bary = ctx.field.locate(centre)
            cell = _nearest_cell_fallback(ctx, centre, cell, bary)
            i = np.concatenate([i, empty])
            j = np.concatenate([j, ctx.band.cells[cell]])
            w = np.concatenate([w, np.maximum(area[empty], np.finfo(float).tiny)])
            order = np.argsort(i, kind="stable")
            i, j, w = i[order], j[order], w[order]
        return i, j, w


def _areas(tris: np.ndarray) -> np.ndarray:
    d1, d2 = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def _cell_data(ctx, arrays: dict, crow: Slots, changed: _ChangedCells, lpts, new_local_tris):
    """The input's cell arrays on the output (see :mod:`.transfer` for the rules)."""
    cd = {}
    if not arrays:
        return cd
    if ctx.options.cell_data_transfer == "conservative":
        # Every overlap of a new or touched cell is with one of changed.old: an
        # array that holds one value there (a material id, say) keeps it, and
        # the exact overlaps are computed only if some array varies.
        constant = {key: _band_constant(arr, changed.old) for key, arr in arrays.items()}
        overlaps = None
        winner = None
        for key, arr in arrays.items():
            out = crow.take(arr)
            rows = changed.rows if is_density(arr) else crow.new
            if constant[key] is not None:
                out[rows] = constant[key]
                cd[key] = out
                continue
            if overlaps is None:
                overlaps = changed.overlaps()
            new, old, w = overlaps
            if is_density(arr):  # new and touched cells: the overlap-weighted mean
                out[rows] = overlap_mean(arr, new, old, w, len(changed.rows))
            else:  # new cells: the largest overlap; touched cells keep their own
                if winner is None:
                    winner = largest_overlap(new, old, w, len(changed.rows))[: changed.n_new]
                out[rows] = arr[winner]
            cd[key] = out
        return cd
    new_values = {key: _band_constant(arr, ctx.band.cells) for key, arr in arrays.items()}
    if any(v is None for v in new_values.values()):
        source_cells = _source_cells(ctx, lpts, new_local_tris)
    for key, arr in arrays.items():
        out = crow.take(arr)
        out[crow.new] = arr[source_cells] if new_values[key] is None else new_values[key]
        cd[key] = out
    return cd


def _closes_no_loop(ctx, flags: np.ndarray) -> bool:
    """Whether this call's curves close no loop (:func:`.regions.closes_no_loop`)."""
    chains = [np.asarray(r.chain, dtype=np.int64) for r in ctx.curves]
    parts = [np.column_stack([c[:-1], c[1:]]) for c in chains if len(c) > 1]
    edges = np.concatenate(parts) if parts else np.zeros((0, 2), dtype=np.int64)
    return closes_no_loop(edges, (flags & V_BOUNDARY) != 0)


def _boundary_points(ctx, flags, prow, removed_global, local_to_out) -> np.ndarray:
    """Output ids of every boundary point: the input's that stay, and the band's
    (boundary-sized)."""
    kept = np.unique(ctx.boundary.reshape(-1))
    kept = kept[~_in_sorted(removed_global, kept)]
    band = local_to_out[np.flatnonzero(flags & V_BOUNDARY)]
    return np.concatenate([prow.position(kept), band[band >= 0]])


def _input_connected(ctx) -> bool:
    """Whether the input mesh is one piece (Euler's formula on its boundary);
    remembered with the mesh's checks, so a re-execution skips the pass."""
    if "connected" not in ctx.memo:
        ctx.memo["connected"] = _count_components(ctx) == 1
    return ctx.memo["connected"]


def _count_components(ctx) -> int | None:
    boundary = ctx.boundary
    used = np.zeros(len(ctx.xy), dtype=bool)
    used[ctx.tris.reshape(-1)] = True
    loops = len(_loops(boundary)[0]) if len(boundary) else 0
    return mesh_components(int(np.count_nonzero(used)), len(ctx.tris), loops, len(boundary))


def _curve_edge_table(ctx, local_to_out: np.ndarray, prow: Slots, bm) -> np.ndarray:
    """Every interface of the output as (point, point, curve id) output ids, int64
    (the field-data array ``CurveEdges``): the kept ones first, with their ids
    (their points are never removed, so only the movers change index; those in
    the band as the band now has them, split where a new curve crossed), then
    this call's curve edges in curve order, numbered from ``ctx.first_id``."""
    parts = []
    if len(ctx.kept):
        band = ctx.band
        rows = band.kept_rows if len(band.kept_rows) else np.zeros(len(ctx.kept), dtype=bool)
        kept = ctx.kept[~rows].copy()
        kept[:, :2] = prow.position(kept[:, :2].reshape(-1)).reshape(-1, 2)
        parts.append(kept)
        ce = _curve_edges(bm)
        ids = _edge_curve_ids(ctx.mesh, ce)
        mine = ids < ctx.first_id
        inner = np.empty((int(mine.sum()), 3), dtype=np.int64)
        inner[:, :2] = local_to_out[ce[mine]]
        inner[:, 2] = ids[mine]
        parts.append(inner)
    for k, run_ in enumerate(ctx.curves):
        chain = local_to_out[np.asarray(run_.chain, dtype=np.int64)]
        part = np.empty((max(len(chain) - 1, 0), 3), dtype=np.int64)
        part[:, 0], part[:, 1], part[:, 2] = chain[:-1], chain[1:], ctx.first_id + k
        parts.append(part)
    return np.concatenate(parts) if parts else np.zeros((0, 3), dtype=np.int64)


def _source_cells(ctx, lpts: np.ndarray, new_local_tris: np.ndarray) -> np.ndarray:
    """Input cell (global id) containing the centroid of each new cell."""
    centroid = lpts[new_local_tris].mean(axis=1)
    ccell, cbary = ctx.field.locate(centroid)
    ccell = _nearest_cell_fallback(ctx, centroid, ccell, cbary)
    return ctx.band.cells[ccell]


def _band_constant(values: np.ndarray, cells: np.ndarray) -> np.ndarray | None:
    """The value of ``values`` on all of ``cells`` if it is one (the same bytes on
    each), as a (1, ...) array; else None.

    A new cell takes the value of the input cell under its centroid, always one
    of ``cells``: when they all hold the same value (a material id, say), the
    search for those cells can be skipped.
    """
    if len(cells) == 0 or values.dtype.kind not in "biufc":
        return None
    vals = np.ascontiguousarray(values[cells])
    raw = vals.view(np.uint8).reshape(len(vals), vals.nbytes // len(vals))
    return vals[:1] if bool((raw == raw[0]).all()) else None


def _query_vertices(new_local, moved_local, chains, n_local: int) -> np.ndarray:
    """Band vertices located in the input: the new ones, the moved ones, then the
    curve vertices that are neither (reused input vertices), each once."""
    other = np.zeros(n_local, dtype=bool)
    if chains:
        other[np.concatenate(chains)] = True
    other[new_local] = False
    other[moved_local] = False
    return np.concatenate([new_local, moved_local, np.flatnonzero(other)])


def _field_at(field, cell: np.ndarray, bary: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """``field(xy)`` from ``cell, bary = field.locate(xy)``, without locating again.

    A point's cell and barycentric coordinates do not depend on the other
    points of the query, and this is the arithmetic of
    :meth:`.LengthScaleField.__call__` (the same products, summed in the same
    order, times the factor), so the values are the same to the bit.  Points
    outside every cell go to ``field`` itself.
    """
    out = np.empty(len(cell))
    inside = cell >= 0
    c, b = cell[inside], bary[inside]
    corner = field.vertex_ls[field.triangles[c]]
    val = (b[:, 0] * corner[:, 0] + b[:, 1] * corner[:, 1]) + b[:, 2] * corner[:, 2]
    out[inside] = field.factor * val
    if not inside.all():
        out[~inside] = field(xy[~inside])
    return out


def _final_min_angle(min_ang, input_min, initial_min: float, changed, new_min, touched_min):
    """``min_ang.min()``, without that pass when the input's smallest angle is in a
    cell that stays as it was (then it is the output's too, unless a new or
    touched cell is smaller); ``changed`` are the input cells dropped or touched."""
    if initial_min == 0.0 or (len(changed) and not input_min[changed].min() > initial_min):
        return float(min_ang.min())  # (zero: the sign of a zero depends on the order)
    return float(np.concatenate([[initial_min], new_min, touched_min]).min())


class _BandArrays:
    """The band mesh's lists as numpy arrays, each list converted once.

    ``flags`` and ``cons`` hold bit flags below 256: a bytearray reads such a
    list several times faster than ``np.asarray``.
    """

    def __init__(self, mesh) -> None:
        self.flags = _byte_array(mesh.vflag)
        self.alive = _byte_array(mesh.alive) != 0
        self.tv = np.fromiter(mesh.tv, dtype=np.int64, count=len(mesh.tv))
        ids = np.flatnonzero(self.alive)
        self.tris = self.tv.reshape(-1, 3)[ids]
        self.tsrc = np.fromiter(mesh.tsrc, dtype=np.int64, count=len(mesh.tsrc))[ids]
        k = len(mesh.px)
        self.points = np.empty((k, 2))
        self.points[:, 0] = mesh.px
        self.points[:, 1] = mesh.py
        self.cons = _byte_array(mesh.cons)
        self.twin = mesh.twin


def _byte_array(values) -> np.ndarray:
    """A list of small non-negative ints (or bools) as an array (uint8 if they fit)."""
    try:
        return np.frombuffer(bytearray(values), dtype=np.uint8)
    except ValueError:  # a value past 255
        return np.asarray(values, dtype=np.int64)


def _curve_output(ctx, local_to_out, lpts, out_points, chain_ls):
    """The curves as polylines with arc-length and length-scale arrays
    (``chain_ls``: the field at the vertices of the chains, concatenated)."""
    pts, ids_out, lines, arc, arc0, lsv, cid = [], [], [], [], [], [], []
    offset = at = 0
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
        lsv.append(chain_ls[at : at + len(verts)])
        at += len(chain)
        ids = offset + np.arange(len(verts))
        if closed:
            ids = np.append(ids, offset)
        lines.append(ids.astype(np.int64))
        cid.append(ctx.first_id + k)
        offset += len(verts)
    cpd = {
        names.LENGTH_SCALE: np.concatenate(lsv),
        names.ARC_LENGTH: np.concatenate(arc),
        names.INITIAL_ARC_LENGTH: np.concatenate(arc0),
    }
    ccd = {names.CURVE_ID: np.asarray(cid, dtype=np.int32)}
    return np.concatenate(pts), np.concatenate(ids_out), lines, cpd, ccd


def _curve_edges(bm: _BandArrays) -> np.ndarray:
    """The curve edges of the band as (k, 2) local ids, each once (vectorised
    :meth:`~.trimesh.TriMesh.constrained_edges`)."""
    e = np.flatnonzero(bm.cons & CURVE)
    e = e[bm.alive[e // 3]]
    t, i = e - e % 3, e % 3
    a = bm.tv[t + np.take(NEXT, i)]
    b = bm.tv[t + np.take(PREV, i)]
    # An edge is listed from the half-edge with a < b, or from its only one: the
    # twins are read (from the list) just where a > b.
    once = a < b
    down = np.flatnonzero(~once)
    twin = np.fromiter(map(bm.twin.__getitem__, e[down].tolist()), dtype=np.int64, count=len(down))
    once[down[twin < 0]] = True
    return np.column_stack([a[once], b[once]])


def _curve_vertices(flags: np.ndarray, kept_vertices: np.ndarray, chains) -> np.ndarray:
    """Band vertices on this call's curves: the curve-flagged ones, less the
    vertices of kept interfaces that no new chain passes through (those stay
    unchanged input points)."""
    on = (flags & V_CURVE) != 0
    if len(kept_vertices):
        on[kept_vertices] = False
        if chains:
            on[np.concatenate(chains)] = True
    return np.flatnonzero(on)


def _edge_curve_ids(mesh, ce: np.ndarray) -> np.ndarray:
    """The curve id of each band edge ``ce`` (local ids; band-sized loop)."""
    out = np.empty(len(ce), dtype=np.int64)
    for k, (a, b) in enumerate(ce.tolist()):
        e = mesh.find_edge(a, b)
        out[k] = mesh.ecurve[e if e >= 0 else mesh.find_edge(b, a)]
    return out


def _without_kept(ce: np.ndarray, ctx) -> np.ndarray:
    """The band's curve edges ``ce`` (local ids) less the kept interfaces' edges
    (curve ids below ``first_id``): ``InsertionResult.curve_edges`` holds this
    call's curves only."""
    return ce[_edge_curve_ids(ctx.mesh, ce) >= ctx.first_id]
