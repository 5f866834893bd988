"""Independent checks of a result: the promises of the output contract.

:func:`check_result` re-derives everything from the output arrays alone (it
shares no state with the engine), so the tests, the fuzzer and a cautious
user can verify that a result is a valid conforming triangulation of the same
domain that contains the curve as a chain of edges and is bit-for-bit the
input outside the modified region.
"""

from __future__ import annotations

import numpy as np

from . import names
from .errors import CurveInsertError
from .predicates import orient2d_array
from .trimesh import build_twins


class InvalidResultError(CurveInsertError, AssertionError):
    """A result breaks the output contract (this is always an engine bug)."""


def _fail(msg: str) -> None:
    raise InvalidResultError(msg)


def boundary_edges(tris: np.ndarray) -> np.ndarray:
    """Directed boundary edges (k, 2) of a consistently oriented mesh."""
    twin = build_twins(tris)
    org = tris[:, [1, 2, 0]].reshape(-1)
    dst = tris[:, [2, 0, 1]].reshape(-1)
    b = twin < 0
    return np.column_stack([org[b], dst[b]])


def signed_area(xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]]
    return 0.5 * (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def check_triangulation(
    xy: np.ndarray, tris: np.ndarray, orientation: int = 1, unused_ok: np.ndarray | None = None
) -> None:
    """Strictly oriented cells, manifold edges, no unused points.

    ``unused_ok`` (bool, one per point) marks points that may be used by no
    cell (input points that no input cell used either).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> check_triangulation(xy, np.array([[0, 1, 2], [0, 2, 3]]))
    """
    tris = np.asarray(tris, dtype=np.int64)
    sign = orient2d_array(xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]])
    bad = np.flatnonzero(sign != orientation)
    if len(bad):
        _fail(f"cell {int(bad[0])} {tris[bad[0]].tolist()} is inverted or flat")
    try:
        build_twins(tris)
    except CurveInsertError as exc:
        _fail(f"non-conforming output: {exc}")
    used = np.zeros(len(xy), dtype=bool)
    used[tris.reshape(-1)] = True
    if unused_ok is not None:
        used |= unused_ok
    if not used.all():
        _fail(f"point {int(np.flatnonzero(~used)[0])} is used by no cell")


def check_result(
    in_points: np.ndarray,
    in_tris: np.ndarray,
    result,
    *,
    in_point_data: dict | None = None,
    in_cell_data: dict | None = None,
    curve=None,
    curve_tolerance: float | None = None,
) -> None:
    """Raise :class:`InvalidResultError` if ``result`` breaks the contract.

    Checks orientation, conformity, same area and same boundary, that the
    curve edges form chains of output edges close to ``curve`` (a
    :class:`~pvcurveinsert.core.curve.Curve`), and locality: every output
    cell with ``CellStatus == 0`` is an input cell with the same points (bit
    for bit) and the same data.
    """
    in_points = np.asarray(in_points, dtype=np.float64)
    in_tris = np.asarray(in_tris, dtype=np.int64)
    in_xy = in_points[:, :2]
    out_xy = result.points[:, :2]
    tris = result.triangles
    # Areas from coordinates relative to a corner of the box: far from the
    # origin, absolute coordinates would cost the area sums their accuracy.
    origin = in_xy.min(axis=0)
    in_rel, out_rel = in_xy - origin, out_xy - origin
    orient = 1 if signed_area(in_rel, in_tris).sum() > 0 else -1
    in_used = np.zeros(len(in_xy), dtype=bool)
    in_used[in_tris.reshape(-1)] = True
    opid = result.point_data[names.ORIGINAL_POINT_ID]
    unused_ok = np.zeros(len(out_xy), dtype=bool)
    kept = opid >= 0
    unused_ok[kept] = ~in_used[opid[kept]]
    check_triangulation(out_xy, tris, orient, unused_ok)
    a_in = abs(signed_area(in_rel, in_tris).sum())
    a_out = abs(signed_area(out_rel, tris).sum())
    # A point inserted on a sloped boundary edge is off it by the rounding of
    # its coordinates (an ulp of 1e6 is 1e-10): allow that along the whole boundary.
    magnitude = float(np.abs(in_xy).max())
    be = boundary_edges(in_tris if orient > 0 else in_tris[:, ::-1])
    perimeter = float(np.linalg.norm(in_rel[be[:, 1]] - in_rel[be[:, 0]], axis=1).sum())
    if abs(a_in - a_out) > 1e-12 * a_in + 4.0 * 2.0**-53 * magnitude * perimeter:
        _fail(f"total area changed from {a_in!r} to {a_out!r}")
    _check_boundary(in_xy, in_tris, out_xy, tris)
    _check_locality(in_points, in_tris, result, in_point_data or {}, in_cell_data or {})
    _check_curve(result, curve, curve_tolerance)


def _check_boundary(in_xy, in_tris, out_xy, tris) -> None:
    def length(xy, t):
        be = boundary_edges(t)
        return np.linalg.norm(xy[be[:, 1]] - xy[be[:, 0]], axis=1).sum(), be

    l_in, _ = length(in_xy, in_tris)
    l_out, be_out = length(out_xy, tris)
    if abs(l_in - l_out) > 1e-9 * l_in:
        _fail(f"boundary length changed from {l_in!r} to {l_out!r}: the domain changed")
    _, be_in = length(in_xy, in_tris)
    # Every output boundary vertex lies on the input boundary.
    p = out_xy[np.unique(be_out)]
    a, b = in_xy[be_in[:, 0]], in_xy[be_in[:, 1]]
    scale = float(np.ptp(in_xy, axis=0).max())
    for k in range(0, len(p), 256):
        q = p[k : k + 256, None, :]
        ab = b - a
        t = np.clip(((q - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
        d = np.linalg.norm(a + t[..., None] * ab - q, axis=-1).min(axis=1)
        far = np.flatnonzero(d > 1e-9 * scale)
        if len(far):
            _fail(f"output boundary point {q[far[0], 0].tolist()} is not on the input boundary")


def _check_locality(in_points, in_tris, result, in_pd, in_cd) -> None:
    cd, pd = result.cell_data, result.point_data
    status = cd[names.CELL_STATUS]
    ocid = cd[names.ORIGINAL_CELL_ID]
    opid = pd[names.ORIGINAL_POINT_ID]
    same = np.flatnonzero(status == names.CELL_UNCHANGED)
    if (ocid[same] < 0).any():
        _fail("an unchanged cell has no original cell id")
    mapped = opid[result.triangles[same]]
    if not np.array_equal(mapped, in_tris[ocid[same]]):
        row = int(np.flatnonzero((mapped != in_tris[ocid[same]]).any(1))[0])
        _fail(f"unchanged cell {int(same[row])} has different connectivity from its input cell")
    kept = np.flatnonzero(opid >= 0)
    pstat = pd[names.POINT_STATUS]
    fixed = kept[pstat[kept] != names.MOVED]
    if not np.array_equal(result.points[fixed], in_points[opid[fixed]]):
        _fail("an unmoved input point changed its coordinates")
    in_unchanged = np.unique(result.triangles[same].reshape(-1))
    if (pstat[in_unchanged] == names.MOVED).any():
        _fail("a cell marked unchanged has a moved vertex")
    for what, ins, outs, count, rows, src in (
        ("point", in_pd, pd, len(result.points), fixed, opid[fixed]),
        ("cell", in_cd, cd, len(result.triangles), same, ocid[same]),
    ):
        for key, arr in ins.items():
            arr = np.asarray(arr)
            if key not in outs:
                _fail(f"{what} array {key!r} is missing from the result")
            out = np.asarray(outs[key])
            if out.dtype != arr.dtype or out.shape != (count,) + arr.shape[1:]:
                _fail(
                    f"{what} array {key!r} is {out.dtype} {out.shape}, expected {arr.dtype} "
                    f"{(count,) + arr.shape[1:]}"
                )
            if not np.array_equal(out[rows], arr[src], equal_nan=arr.dtype.kind in "fc"):
                _fail(f"{what} array {key!r} changed on unchanged {what}s")


def _check_curve(result, curve, tol) -> None:
    edges = result.curve_edges
    if len(edges) == 0:
        _fail("the result has no curve edges")
    tris = result.triangles
    und = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    n = len(result.points)
    keys = np.unique(und[:, 0] * n + und[:, 1])
    ce = np.sort(edges, axis=1)
    ck = ce[:, 0] * n + ce[:, 1]
    if not np.isin(ck, keys).all():
        _fail("a curve edge is not an edge of the output mesh")
    ids = result.curve_point_ids
    for line in result.curve_lines:
        if len(line) < 2:
            _fail("a curve has fewer than two vertices")
        pair = np.sort(np.column_stack([ids[line[:-1]], ids[line[1:]]]), axis=1)
        if (pair[:, 0] == pair[:, 1]).any():
            _fail("a curve has a zero-length segment")
        if not np.isin(pair[:, 0] * n + pair[:, 1], ck).all():
            _fail("two consecutive curve vertices are not joined by a curve edge")
    if curve is not None:
        _, d = curve.closest(result.curve_points[:, :2])
        limit = tol if tol is not None else 1e-6 * curve.length
        if d.max() > limit:
            _fail(f"a curve vertex is {d.max():.3g} from the curve (limit {limit:.3g})")
