"""The band on the gathering rank: what each rank sends, the engine's run, what goes back.

Each rank sends its cells near the curve with their data, the exact length
scale and, per point, whether all the cells around it came along.  The
gathering rank numbers the points in serial order, runs the serial engine with
the ranks' checks taken as done, and accepts the run only if every vertex of
the band the stages used has its whole star gathered.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..core import errors, names
from ..core.band import points_near
from ..core.clip import Domain
from ..core.lengthscale import TriangleLocator
from ..core.measure import MeshMeasures
from ..core.meshcheck import _check_boundary_loops as check_boundary_loops
from ..core.options import Options
from ..core.pipeline import run
from ..core.prepare import CheckedMesh
from ..core.result import InsertionResult
from .kept import gathered_table, next_id, renumber_new
from .pieces import Interfaces, Piece
from .regions import PREVIOUS, curve_edge_coordinates, input_regions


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
        shape = (len(xy), len(self.tris))
        domain = Domain(xy, self.boundary)
        return CheckedMesh(xy, self.z0, self.ccw, measures, self.boundary, shape, domain)


def _engine(shares: list[dict], common: dict, curves: list, options: Options, kept=None) -> dict:
    """On the gathering rank: run the engine on the gathered band and check it.

    ``kept`` are the kept interfaces as coordinate rows (:mod:`.kept`): those
    that are edges of the gathered cells are kept by the engine; its new curves
    are numbered after all the kept ids (not only the gathered ones).

    ``"wider"`` when the band reached a point whose star is not all gathered
    (or an error might come from the edge of the gathered cells), ``"error"``
    with the message, or ``"ok"`` with everything the ranks need.
    """
    try:
        gat = Gathered(shares, common, common["orientation"], common["z0"])
        # The serial checks of the whole mesh's boundary, on the whole boundary
        # (pinches, T-junctions, cracks, overlaps, nesting): the ranks sent all of it.
        if len(gat.boundary):
            check_boundary_loops(np.ascontiguousarray(gat.points[:, :2]), gat.boundary)
    except errors.CurveInsertError as exc:
        return {"status": "error", "error": (type(exc).__name__, str(exc))}
    except Exception as exc:  # noqa: BLE001 - reported on every rank
        return {"status": "error", "error": ("InternalError", f"internal error {exc!r}")}
    try:
        everything = len(gat.tris) == common["cells"]
        cell_data = dict(gat.cell_data)
        if names.REGION in cell_data:  # carried as the serial run carries it, for the ranks
            cell_data[PREVIOUS] = input_regions(cell_data)
        table = gathered_table(np.ascontiguousarray(gat.points[:, :2]), gat.tris, kept)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = run(
                gat.points,
                gat.tris,
                curves,
                options,
                point_data=gat.point_data,
                cell_data=cell_data,
                checked=gat.checked(),
                interfaces=table if len(table) else None,
            )
        _renumber(res, int(table[:, 2].max()) + 1 if len(table) else 0, kept)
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
        "curve_edges": curve_edge_coordinates(res.points, res.field_data[names.CURVE_EDGES]),
        "warnings": [(w.category.__name__, str(w.message)) for w in caught],
        "curve": {
            "points": res.curve_points,
            "lines": res.curve_lines,
            "point_data": res.curve_point_data,
            "cell_data": res.curve_cell_data,
        },
    }


def _renumber(res: InsertionResult, local_first: int, kept) -> None:
    """The new curves' ids after every kept id of all ranks (the band's run
    numbered them after the kept ids it saw)."""
    first = next_id(kept) if kept is not None else 0
    if first == local_first:
        return
    table = res.field_data[names.CURVE_EDGES].copy()
    table[:, 2] = renumber_new(table[:, 2], local_first, first)
    res.field_data[names.CURVE_EDGES] = table
    if names.CURVE_ID in res.curve_cell_data:
        ids = res.curve_cell_data[names.CURVE_ID]
        res.curve_cell_data[names.CURVE_ID] = renumber_new(ids, local_first, first).astype(
            ids.dtype
        )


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


def _warning_class(name: str):
    cls = getattr(errors, name, None)
    return cls if isinstance(cls, type) and issubclass(cls, Warning) else UserWarning
