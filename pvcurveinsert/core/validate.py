"""Independent checks of a result: every promise of the output contract.

:func:`check_result` re-derives everything from the input and output arrays
(and, when given, the curves' own geometry); it shares no state with the
engine.  The tests, the fuzzer and a cautious user run it to verify that a
result is

* a valid conforming triangulation: every cell strictly oriented as the input
  (exact predicates), every interior edge in exactly two cells and every
  boundary edge in one, no cell degenerate (smallest angle at least
  :data:`MIN_CELL_ANGLE`);
* of the same domain: the same total area, and the boundary the same point
  set except for points added on it;
* bit-for-bit the input outside the modified region: every cell with
  ``CellStatus == 0`` is an input cell with the same points, connectivity and
  data;
* containing each curve as chains of edges: each chain simple, consecutive
  vertices joined by mesh edges, every vertex on its curve to rounding, in
  order along it, and the chains together covering every part of the curve
  inside the domain (a polyline's corners included);
* with several curves, every point where two of them meet (inside the domain
  or on its boundary, from :func:`.network.find_intersections` on the given
  curves) a vertex shared by the chains of all the curves through it.

Every failure raises :class:`InvalidResultError` with a message naming the
broken promise.  The whole-mesh parts are vectorised numpy; the per-chain and
boundary parts work on the curve and boundary vertices only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import names
from .errors import CurveInsertError, InvalidCurveError
from .network import find_intersections
from .predicates import orient2d_array
from .prepare import MIN_PIECE
from .trimesh import build_twins

#: A new cell whose smallest angle is below this (degrees) is degenerate.
MIN_CELL_ANGLE = 1e-6
#: Curve vertices lie within this many ulps of the coordinates' magnitude of their curve.
ON_CURVE_ULPS = 16.0
#: Points on the boundary lie within this many ulps of it (a point put on a
#: sloped edge is off it by the rounding of its coordinates).
ON_BOUNDARY_ULPS = 16.0
#: Parts of a curve inside the domain shorter than this many length scales
#: (eq. (1) of the input at their ends on the boundary, the larger one, times
#: ``length_scale_factor``) may be left out: the engine's own rule for the
#: slivers it drops, with a warning -- one constant for both.
DROPPED_PIECE = MIN_PIECE

_EPS = 2.0**-52


class InvalidResultError(CurveInsertError, AssertionError):
    """A result breaks the output contract (this is always an engine bug)."""


def _fail(msg: str) -> None:
    raise InvalidResultError(msg)


def boundary_edges(tris: np.ndarray) -> np.ndarray:
    """Directed boundary edges (k, 2) of a consistently oriented mesh.

    Examples
    --------
    >>> boundary_edges(np.array([[0, 1, 2], [0, 2, 3]])).tolist()
    [[0, 1], [1, 2], [2, 3], [3, 0]]
    """
    twin = build_twins(tris)
    org = np.asarray(tris)[:, [1, 2, 0]].reshape(-1)
    dst = np.asarray(tris)[:, [2, 0, 1]].reshape(-1)
    b = twin < 0
    out = np.column_stack([org[b], dst[b]])
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def signed_area(xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Signed area of every triangle (positive when counter-clockwise)."""
    a, b, c = xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]]
    return 0.5 * (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def smallest_angles(xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Smallest angle (degrees) of every triangle, accurate down to tiny angles.

    Each corner's angle is ``atan2(|cross|, dot)`` of its two edge vectors,
    which keeps its relative accuracy for needles and slivers alike (an
    ``arccos`` of the dot product would not).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> smallest_angles(xy, np.array([[0, 1, 2]])).round(6).tolist()
    [45.0]
    """
    p = xy[tris]
    out = np.full(len(tris), np.inf)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        v = p[:, (k + 2) % 3] - p[:, k]
        cross = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        dot = u[:, 0] * v[:, 0] + u[:, 1] * v[:, 1]
        out = np.minimum(out, np.degrees(np.arctan2(cross, dot)))
    return out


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
    >>> check_triangulation(xy, np.array([[0, 1, 2], [0, 3, 2]]))
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.validate.InvalidResultError: cell 1 [0, 3, 2] is inverted or flat
    """
    tris = np.asarray(tris, dtype=np.int64)
    if tris.ndim != 2 or tris.shape[1] != 3:
        _fail(f"the triangles are an array of shape {tris.shape}, not (m, 3)")
    if len(tris) and (tris.min() < 0 or tris.max() >= len(xy)):
        _fail(f"a triangle refers to a point outside 0..{len(xy) - 1}")
    if not np.isfinite(xy).all():
        _fail(f"point {int(np.flatnonzero(~np.isfinite(xy).all(axis=1))[0])} is not finite")
    sign = orient2d_array(xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]])
    bad = np.flatnonzero(sign != orientation)
    if len(bad):
        _fail(f"cell {int(bad[0])} {tris[bad[0]].tolist()} is inverted or flat")
    try:
        build_twins(tris)  # an edge in three cells, or twice one way, fails here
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
    in_interfaces=None,
    crack: bool = False,
) -> None:
    """Raise :class:`InvalidResultError` if ``result`` breaks the output contract.

    Parameters
    ----------
    in_points : (n, 2) or (n, 3) array
        The input points.
    in_tris : (m, 3) int array
        The input triangles (either orientation).
    result : InsertionResult
        What :func:`pvcurveinsert.core.pipeline.run` returned for them.
    in_point_data, in_cell_data : dict of str to array, optional
        The data arrays handed to the engine: each must come back with its
        dtype and shape, bit-identical on unchanged points and cells.
    curve : Curve or sequence of Curve, optional
        The inserted curve(s) as given (before any clipping).  Without them
        only the chains' topology is checked, not their geometry.
    curve_tolerance : float, optional
        Ignored (accepted for older callers): curve vertices must lie on the
        curve to rounding, ``ON_CURVE_ULPS`` ulps of the coordinates.
    in_interfaces : (k, 3) int array, optional
        The interfaces the input carried (its ``CurveEdges`` plus any
        ``constraints``, as rows of input point, input point, curve id): each
        must survive, as an output edge or a chain of output edges along the
        same segment, and be in the output's ``CurveEdges`` with its id.
    crack : bool, default: False
        The result was made with ``crack=True``: its boundary is the input's
        plus the crack faces recorded in ``CurveEdges`` (the ids in
        ``CrackIds``).  Every output boundary edge off the input boundary
        must be such a face, every recorded face a boundary edge, and the
        faces must come in pairs on each other (the two sides of the crack).
        An input interface edge may end at a copy of its point made by the
        opening (at the same place).

    Raises
    ------
    InvalidResultError
        Naming the first broken promise (see the module docstring).

    Examples
    --------
    >>> from pvcurveinsert.core.curve import Curve
    >>> from pvcurveinsert.core.pipeline import run
    >>> g = np.linspace(0.0, 1.0, 9)
    >>> X, Y = np.meshgrid(g, g)
    >>> pts = np.column_stack([X.ravel(), Y.ravel(), 0 * X.ravel()])
    >>> i, j = np.meshgrid(np.arange(8), np.arange(8))
    >>> v = (j * 9 + i).ravel()
    >>> tris = np.concatenate([np.column_stack([v, v + 1, v + 10]),
    ...                        np.column_stack([v, v + 10, v + 9])])
    >>> line = np.array([[0.1, 0.33], [0.9, 0.41]])
    >>> res = run(pts, tris, [line])
    >>> check_result(pts, tris, res, curve=Curve(line))
    """
    del curve_tolerance  # see the docstring: never a looser check
    in_points = np.asarray(in_points, dtype=np.float64)
    in_tris = np.asarray(in_tris, dtype=np.int64)
    in_xy = in_points[:, :2]
    out_xy = np.asarray(result.points, dtype=np.float64)[:, :2]
    tris = np.asarray(result.triangles, dtype=np.int64)
    # Areas from coordinates relative to a corner of the box: far from the
    # origin, absolute coordinates would cost the area sums their accuracy.
    origin = in_xy.min(axis=0)
    orient = 1 if signed_area(in_xy - origin, in_tris).sum() > 0 else -1
    _check_ids(in_xy, in_tris, result)
    opid = result.point_data[names.ORIGINAL_POINT_ID]
    in_used = np.zeros(len(in_xy), dtype=bool)
    in_used[in_tris.reshape(-1)] = True
    unused_ok = np.zeros(len(out_xy), dtype=bool)
    kept = opid >= 0
    unused_ok[kept] = ~in_used[opid[kept]]
    check_triangulation(out_xy, tris, orient, unused_ok)
    _check_not_degenerate(out_xy, tris, result.cell_data[names.CELL_STATUS])
    ccw_in = in_tris if orient > 0 else in_tris[:, ::-1]
    ccw_out = tris if orient > 0 else tris[:, ::-1]
    tol = ON_BOUNDARY_ULPS * _EPS * _magnitude(in_xy)
    be_in = boundary_edges(ccw_in)
    _check_area(in_xy - origin, ccw_in, out_xy - origin, ccw_out, be_in, tol)
    faces = _crack_faces(result, out_xy, ccw_out) if crack else None
    _check_boundary(in_xy, be_in, out_xy, ccw_out, opid, tol, faces)
    _check_locality(in_points, in_tris, result, in_point_data or {}, in_cell_data or {})
    chains = _check_chains(result)
    if in_interfaces is not None and len(in_interfaces):
        table = np.asarray(in_interfaces, dtype=np.int64)
        _check_interfaces(in_xy, result, table, tol, crack=crack)
    if curve is not None:
        curves = [curve] if not isinstance(curve, Sequence) else list(curve)
        boundary = (in_xy[be_in], tol)
        factor = float(np.asarray(result.field_data.get("Option_length_scale_factor", 1.0)).flat[0])
        ls = _boundary_length_scale(in_xy, ccw_in, be_in) * factor
        _check_curves(result, chains, curves, boundary, ls)


def _magnitude(xy: np.ndarray) -> float:
    """The size of the coordinates, for tolerances in ulps."""
    return max(float(np.abs(xy).max()), float(np.ptp(xy, axis=0).max()), np.finfo(float).tiny)


# ----------------------------------------------------------------------------- mesh
def _check_ids(in_xy, in_tris, result) -> None:
    """The id arrays exist, have the right sizes and name distinct input items."""
    n, m = len(result.points), len(result.triangles)
    for what, data, key, size, count in (
        ("point", result.point_data, names.ORIGINAL_POINT_ID, n, len(in_xy)),
        ("point", result.point_data, names.POINT_STATUS, n, None),
        ("cell", result.cell_data, names.ORIGINAL_CELL_ID, m, len(in_tris)),
        ("cell", result.cell_data, names.CELL_STATUS, m, None),
    ):
        if key not in data or np.shape(data[key]) != (size,):
            _fail(f"{what} array {key!r} is missing or not one value per {what}")
        if count is not None:
            ids = np.asarray(data[key])
            ids = ids[ids >= 0]
            if len(ids) and ids.max() >= count:
                _fail(f"{key} {int(ids.max())} is not an input {what} id")
            if len(ids) and np.bincount(ids, minlength=count).max() > 1:  # O(n), no sort
                _fail(f"two output {what}s have the same {key}")


def _check_not_degenerate(xy, tris, status) -> None:
    """No new or modified cell with an angle below MIN_CELL_ANGLE.

    Unchanged cells are the input's own (the locality check proves they are).
    """
    new = np.flatnonzero(np.asarray(status) != names.CELL_UNCHANGED)
    ang = smallest_angles(xy, tris[new])
    bad = np.flatnonzero(~(ang >= MIN_CELL_ANGLE))
    if len(bad):
        c = int(new[bad[0]])
        area = float(abs(signed_area(xy, tris[[c]])[0]))
        _fail(
            f"cell {c} {tris[c].tolist()} is degenerate: smallest angle {ang[bad[0]]:.3g} "
            f"degrees, area {area:.3g} (bound {MIN_CELL_ANGLE:g} degrees)"
        )


def _check_area(in_rel, in_tris, out_rel, tris, be, tol) -> None:
    """The same total area, to the rounding of points put on sloped boundary edges."""
    a_in = float(signed_area(in_rel, in_tris).sum())
    a_out = float(signed_area(out_rel, tris).sum())
    perimeter = float(np.linalg.norm(in_rel[be[:, 1]] - in_rel[be[:, 0]], axis=1).sum())
    if abs(a_in - a_out) > 1e-12 * abs(a_in) + 0.5 * tol * perimeter:
        _fail(f"total area changed from {a_in!r} to {a_out!r}")


def _crack_faces(result, xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """The output's crack faces as undirected keys ``min * n + max``, checked:
    recorded, boundary edges, and in pairs lying on each other."""
    n = len(xy)
    rec = np.asarray(result.field_data.get(names.CURVE_EDGES, np.zeros((0, 3))), dtype=np.int64)
    rec = rec.reshape(-1, 3)
    ids = np.asarray(result.field_data.get(names.CRACK_IDS, np.zeros(0)), dtype=np.int64)
    faces = rec[np.isin(rec[:, 2], ids.reshape(-1)), :2]
    if not len(faces):
        _fail(f"crack mode: the result records no crack faces ({names.CRACK_IDS} in CurveEdges)")
    be = boundary_edges(tris)
    bkeys = np.sort(be, axis=1)
    bkeys = bkeys[:, 0] * n + bkeys[:, 1]
    fs = np.sort(faces, axis=1)
    fkeys = np.unique(fs[:, 0] * n + fs[:, 1])
    inner = np.flatnonzero(~np.isin(fkeys, bkeys))
    if len(inner):
        e = [int(fkeys[inner[0]] // n), int(fkeys[inner[0]] % n)]
        _fail(f"crack face {e} is not a boundary edge: the crack is not open there")
    on = be[np.isin(bkeys, fkeys)]  # directed: each face's partner runs the other way
    fwd = np.column_stack([xy[on[:, 0]], xy[on[:, 1]]])
    back = np.column_stack([xy[on[:, 1]], xy[on[:, 0]]])
    _, inv = np.unique(np.concatenate([fwd, back]), axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    found = np.isin(inv[len(on) :], inv[: len(on)])
    if not found.all():
        e = on[np.flatnonzero(~found)[0]].tolist()
        _fail(f"crack face {e} has no face on the other side lying on it: the crack is one-sided")
    return fkeys


def _check_boundary(in_xy, be_in, out_xy, tris, opid, tol, faces=None) -> None:
    """The boundary is the same point set, up to points added on it.

    Each output boundary edge lies on the input boundary (its ends and its
    midpoint within ``tol``: a shortcut across a corner has its ends on the
    boundary, not its midpoint), and each input boundary vertex is an output
    boundary vertex or lies on an output boundary edge (a vertex of a
    straight run may be removed).  With every cell positively oriented and
    manifold, the output then covers the input's domain once: its direction
    and length need no check of their own.  ``faces`` (crack mode): the keys
    of the checked crack faces, which are boundary off the input's boundary.
    """
    be_all = be_out = boundary_edges(tris)
    if faces is not None:
        s = np.sort(be_out, axis=1)
        be_out = be_out[~np.isin(s[:, 0] * len(out_xy) + s[:, 1], faces)]
    a_in, b_in = in_xy[be_in[:, 0]], in_xy[be_in[:, 1]]
    a_out, b_out = out_xy[be_out[:, 0]], out_xy[be_out[:, 1]]
    vert = np.unique(be_out)
    far = np.flatnonzero(~within(out_xy[vert], a_in, b_in, tol))
    if len(far):
        v = int(vert[far[0]])
        d, _ = nearest_segment(out_xy[[v]], a_in, b_in)
        _fail(
            f"output boundary point {v} {out_xy[v].tolist()} is {d[0]:.3g} from the "
            "input boundary: the domain changed"
        )
    far = np.flatnonzero(~within(0.5 * (a_out + b_out), a_in, b_in, tol))
    if len(far):
        e = be_out[far[0]].tolist()
        _fail(f"output boundary edge {e} cuts across the domain: the domain changed")
    in_vert = np.unique(be_in)
    back = np.full(len(in_xy), -1, dtype=np.int64)
    kept = np.flatnonzero(opid >= 0)
    back[opid[kept]] = kept
    on_out = np.zeros(len(out_xy), dtype=bool)
    on_out[np.unique(be_all)] = True  # (crack faces too: an input crack stays one)
    mine = back[in_vert]
    lost = in_vert[(mine < 0) | ~on_out[np.maximum(mine, 0)]]
    if len(lost):
        a_all, b_all = out_xy[be_all[:, 0]], out_xy[be_all[:, 1]]
        far = np.flatnonzero(~within(in_xy[lost], a_all, b_all, tol))
        if len(far):
            v = int(lost[far[0]])
            d, _ = nearest_segment(in_xy[[v]], a_all, b_all)
            _fail(
                f"input boundary point {v} {in_xy[v].tolist()} is not on the output boundary "
                f"({d[0]:.3g} from it): the domain changed"
            )


def within(q: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float) -> np.ndarray:
    """Whether each point of ``q`` lies within ``tol`` of one of the segments ``a[k] b[k]``.

    The same answer as ``nearest_segment(q, a, b)[0] <= tol``, in about
    linear time: each segment is listed in the cells of a uniform grid that
    its box, padded by ``tol``, overlaps, and each point is tested against
    the segments of its cell only (a segment over more than 64 cells of a
    row or column is tested against every point instead).

    Examples
    --------
    >>> a, b = np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[1.0, 0.0], [1.0, 1.0]])
    >>> within(np.array([[0.5, 0.0], [1.0, 0.5], [0.5, 0.5]]), a, b, 1e-12).tolist()
    [True, True, False]
    """
    q = np.asarray(q, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(len(q), dtype=bool)
    if not len(q) or not len(a):
        return out
    lo, hi = np.minimum(a, b) - tol, np.maximum(a, b) + tol
    size = max(float(np.median(np.max(hi - lo, axis=1))), np.finfo(float).tiny)
    origin = lo.min(axis=0)
    i0 = np.floor((lo - origin) / size).astype(np.int64)
    i1 = np.floor((hi - origin) / size).astype(np.int64)
    span = i1 - i0 + 1
    long = np.flatnonzero((span > 64).any(axis=1))
    if len(long):
        out |= nearest_segment(q, a[long], b[long])[0] <= tol
    short = np.flatnonzero((span <= 64).all(axis=1))
    cells = span[short].prod(axis=1)
    seg = np.repeat(short, cells)
    k = np.arange(len(seg)) - np.repeat(np.cumsum(cells) - cells, cells)
    w = np.repeat(span[short, 1], cells)
    width = int(i1[:, 1].max()) + 2
    key = (i0[seg, 0] + k // w) * width + i0[seg, 1] + k % w
    order = np.argsort(key, kind="stable")
    key, seg = key[order], seg[order]
    c = np.floor((q - origin) / size).astype(np.int64)
    qkey = c[:, 0] * width + c[:, 1]
    inside = (c >= 0).all(axis=1) & (c[:, 1] < width)
    first = np.searchsorted(key, qkey, side="left")
    count = np.where(inside, np.searchsorted(key, qkey, side="right") - first, 0)
    pq = np.repeat(np.arange(len(q)), count)
    ps = seg[
        np.repeat(first, count) + np.arange(len(pq)) - np.repeat(np.cumsum(count) - count, count)
    ]
    ab = b[ps] - a[ps]
    t = np.sum((q[pq] - a[ps]) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    d = np.hypot(*(a[ps] + np.clip(t, 0.0, 1.0)[:, None] * ab - q[pq]).T)
    out[pq[d <= tol]] = True
    return out


def nearest_segment(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each point of ``q`` to the nearest segment ``a[k] b[k]``, and that ``k``.

    Brute force in blocks (the segments are boundary edges: about the square
    root of the mesh size).

    Examples
    --------
    >>> a, b = np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[1.0, 0.0], [1.0, 1.0]])
    >>> d, k = nearest_segment(np.array([[0.5, -1.0], [2.0, 0.5]]), a, b)
    >>> d.tolist(), k.tolist()
    ([1.0, 1.0], [0, 1])
    """
    q = np.asarray(q, dtype=np.float64).reshape(-1, 2)
    ab = b - a
    ab2 = np.maximum(np.sum(ab * ab, axis=1), np.finfo(float).tiny)
    dist = np.empty(len(q))
    idx = np.empty(len(q), dtype=np.int64)
    step = max(1, (1 << 22) // max(1, len(a)))
    for lo in range(0, len(q), step):
        p = q[lo : lo + step, None, :]
        t = np.clip(np.sum((p - a) * ab, axis=-1) / ab2, 0.0, 1.0)
        d = np.hypot(*np.moveaxis(a + t[..., None] * ab - p, -1, 0))
        k = np.argmin(d, axis=1)
        idx[lo : lo + step] = k
        dist[lo : lo + step] = d[np.arange(len(k)), k]
    return dist, idx


def _check_locality(in_points, in_tris, result, in_pd, in_cd) -> None:
    """Every unchanged cell is an input cell: same points (bit for bit), connectivity, data."""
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
    dim = min(in_points.shape[1], result.points.shape[1])
    now = result.points[result.triangles[same], :dim]
    then = in_points[in_tris[ocid[same]], :dim]
    differ = _bits_differ(now, then)
    if differ.any():
        row = int(np.flatnonzero(differ)[0])
        _fail(f"unchanged cell {int(same[row])} has a point that is not bit-identical to the input")
    kept = np.flatnonzero(opid >= 0)
    pstat = pd[names.POINT_STATUS]
    fixed = kept[pstat[kept] != names.MOVED]
    a, b = result.points[fixed, :dim], in_points[opid[fixed], :dim]
    if not np.array_equal(np.ascontiguousarray(a).view(np.uint64), b.view(np.uint64)):
        _fail("an input point not marked moved changed its coordinates")
    in_unchanged = np.zeros(len(result.points), dtype=bool)
    in_unchanged[result.triangles[same]] = True
    if (pstat[in_unchanged] == names.MOVED).any():
        _fail("a cell marked unchanged has a moved vertex")
    for what, ins, outs, count, rows, src in (
        ("point", in_pd, pd, len(result.points), fixed, opid[fixed]),
        ("cell", in_cd, cd, len(result.triangles), same, ocid[same]),
    ):
        for key, arr in ins.items():
            _check_array(what, key, np.asarray(arr), outs, count, rows, src)


def _bits_differ(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rows (cells) whose coordinates differ in their bits (-0.0 against 0.0 too)."""
    return (np.ascontiguousarray(a).view(np.uint64) != b.view(np.uint64)).any(axis=(1, 2))


def _check_array(what, key, arr, outs, count, rows, src) -> None:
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


# ----------------------------------------------------------------------------- chains
def _check_interfaces(in_xy, result, table: np.ndarray, tol: float, crack: bool = False) -> None:
    """Every input interface edge survives: the same two points (unmoved) joined by
    an output edge, or by a chain of output edges through new points on the
    segment; and the output's ``CurveEdges`` records it with its curve id."""
    out_xy = np.asarray(result.points, dtype=np.float64)[:, :2]
    tris = np.asarray(result.triangles, dtype=np.int64)
    n = len(out_xy)
    opid = np.asarray(result.point_data[names.ORIGINAL_POINT_ID], dtype=np.int64)
    back = np.full(len(in_xy), -1, dtype=np.int64)
    kept = np.flatnonzero(opid >= 0)
    back[opid[kept]] = kept
    ends = back[table[:, :2]]
    lost = np.flatnonzero((ends < 0).any(axis=1))
    if len(lost):
        a, b, c = (int(v) for v in table[lost[0]])
        _fail(f"interface {c}: the end of its input edge ({a}, {b}) is gone from the output")
    moved = np.flatnonzero((out_xy[ends.reshape(-1)] != in_xy[table[:, :2].reshape(-1)]).any(1))
    if len(moved):
        a, b, c = (int(v) for v in table[moved[0] // 2])
        _fail(f"interface {c}: a point of its input edge ({a}, {b}) moved")
    und = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    mesh_keys = np.unique(und[:, 0] * n + und[:, 1])
    rec = np.asarray(result.field_data.get(names.CURVE_EDGES, np.zeros((0, 3))), dtype=np.int64)
    rec = rec.reshape(-1, 3)
    top = int(max(rec[:, 2].max(initial=0), table[:, 2].max(initial=0))) + 1
    rs = np.sort(rec[:, :2], axis=1)
    rec_keys = np.unique((rs[:, 0] * n + rs[:, 1]) * top + rec[:, 2])
    es = np.sort(ends, axis=1)
    direct = np.isin(es[:, 0] * n + es[:, 1], mesh_keys)
    pieces, ids = [es[direct]], [table[direct, 2]]
    copies = _copies(out_xy, opid) if crack else {}
    for row in np.flatnonzero(~direct).tolist():  # split edges: few, one at a time
        oa, ob = (int(v) for v in ends[row])
        found = _opened_edge(copies, mesh_keys, n, out_xy, oa, ob) if crack else None
        if found is None:
            found = _interface_pieces(out_xy, opid, mesh_keys, oa, ob, tol)
        if found is None:
            a, b, c = (int(v) for v in table[row])
            _fail(
                f"interface {c}: its input edge ({a}, {b}) from {in_xy[a].tolist()} to "
                f"{in_xy[b].tolist()} is neither an output edge nor split into output edges "
                "along it"
            )
        pieces.append(np.sort(np.asarray(found, dtype=np.int64), axis=1))
        ids.append(np.full(len(found), table[row, 2]))
    pp, cc = np.concatenate(pieces), np.concatenate(ids)
    missing = np.flatnonzero(~np.isin((pp[:, 0] * n + pp[:, 1]) * top + cc, rec_keys))
    if len(missing):
        p, q = (int(v) for v in pp[missing[0]])
        _fail(
            f"interface {int(cc[missing[0]])}: the output edge ({p}, {q}) is not in its CurveEdges"
        )


def _copies(xy: np.ndarray, opid: np.ndarray) -> dict:
    """The new points (a crack's copies among them) by their exact place."""
    out: dict = {}
    for v in np.flatnonzero(opid < 0).tolist():
        out.setdefault((float(xy[v, 0]), float(xy[v, 1])), []).append(v)
    return out


def _opened_edge(copies: dict, mesh_keys, n: int, xy, a: int, b: int):
    """The edge a-b as an output edge between a or a copy of it and b or a copy
    (an interface edge at a crack vertex that the opening duplicated)."""
    alts_a = [a, *copies.get((float(xy[a, 0]), float(xy[a, 1])), [])]
    alts_b = [b, *copies.get((float(xy[b, 0]), float(xy[b, 1])), [])]
    for p in alts_a:
        for q in alts_b:
            key = min(p, q) * n + max(p, q)
            at = min(int(np.searchsorted(mesh_keys, key)), len(mesh_keys) - 1)
            if p != q and len(mesh_keys) and mesh_keys[at] == key:
                return [(p, q)]
    return None


def _interface_pieces(xy, opid, mesh_keys, a: int, b: int, tol: float):
    """The output edges joining a to b along the segment (None if there are none):
    the edge itself, or the chain through the new points on the segment in order."""
    n = len(xy)
    key = min(a, b) * n + max(a, b)
    at = min(int(np.searchsorted(mesh_keys, key)), len(mesh_keys) - 1)
    if len(mesh_keys) and mesh_keys[at] == key:
        return [(a, b)]
    new = np.flatnonzero(opid < 0)
    on = new[within(xy[new], xy[[a]].repeat(len(new), 0), xy[[b]].repeat(len(new), 0), tol)]
    d = xy[b] - xy[a]
    t = (xy[on] - xy[a]) @ d / float(d @ d)
    on = on[(t > 0.0) & (t < 1.0)]
    path = [a, *on[np.argsort(t[(t > 0.0) & (t < 1.0)])].tolist(), b]
    pieces = list(zip(path[:-1], path[1:], strict=True))
    keys = np.array([min(p, q) * n + max(p, q) for p, q in pieces])
    found = mesh_keys[np.minimum(np.searchsorted(mesh_keys, keys), len(mesh_keys) - 1)] == keys
    return pieces if len(on) and found.all() else None


def _check_chains(result) -> list[np.ndarray]:
    """Each curve line is a simple chain of mesh edges; they are the curve edges.

    Returns the chains as output point ids.
    """
    tris = result.triangles
    n = len(result.points)
    ids = np.asarray(result.curve_point_ids, dtype=np.int64)
    if len(result.curve_lines) == 0:
        _fail("the result has no curve")
    if len(ids) != len(result.curve_points) or (len(ids) and (ids.min() < 0 or ids.max() >= n)):
        _fail("curve_point_ids do not name one output point per curve point")
    if not np.array_equal(result.curve_points[:, :2], result.points[ids, :2]):
        _fail("a curve point is not where its output point is")
    ce = np.sort(np.asarray(result.curve_edges, dtype=np.int64).reshape(-1, 2), axis=1)
    if len(ce) and (ce.min() < 0 or ce.max() >= n):
        _fail("a curve edge names a point that does not exist")
    curve_keys = np.unique(ce[:, 0] * n + ce[:, 1])
    # The mesh edges at curve vertices only: one O(n) pass marks their cells.
    on_curve = np.zeros(n, dtype=bool)
    on_curve[ids] = True
    on_curve[ce.reshape(-1)] = True
    near = tris[on_curve[tris].any(axis=1)]
    und = np.sort(np.concatenate([near[:, [0, 1]], near[:, [1, 2]], near[:, [2, 0]]]), axis=1)
    mesh_keys = np.unique(und[:, 0] * n + und[:, 1])
    if not np.isin(curve_keys, mesh_keys).all():
        _fail("a curve edge is not an edge of the output mesh")
    chains, chain_keys = [], []
    for k, line in enumerate(result.curve_lines):
        chain = ids[np.asarray(line, dtype=np.int64)]
        _check_simple(k, chain)
        pair = np.sort(np.column_stack([chain[:-1], chain[1:]]), axis=1)
        keys = pair[:, 0] * n + pair[:, 1]
        gap = np.flatnonzero(~np.isin(keys, mesh_keys))
        if len(gap):
            a, b = int(chain[gap[0]]), int(chain[gap[0] + 1])
            _fail(f"curve {k}: consecutive vertices {a} and {b} are not joined by an edge")
        if not np.isin(keys, curve_keys).all():
            _fail(f"curve {k}: an edge of its chain is not among the curve edges")
        chains.append(chain)
        chain_keys.append(keys)
    every = np.concatenate(chain_keys)
    if not np.isin(curve_keys, every).all():
        _fail("a curve edge belongs to no curve chain")
    owner = np.repeat(np.arange(len(chains)), [len(k) for k in chain_keys])
    order = np.argsort(every, kind="stable")
    twice = np.flatnonzero(every[order][1:] == every[order][:-1])
    if len(twice):  # chains may share vertices (crossings), never an edge
        a, b = order[twice[0]], order[twice[0] + 1]
        e = [int(every[a] // n), int(every[a] % n)]
        _fail(
            f"curves {int(owner[a])} and {int(owner[b])} share the edge {e}: "
            "two parts of the curves were merged"
        )
    on = np.concatenate(chains)
    if (result.point_data[names.POINT_STATUS][on] != names.ON_CURVE).any():
        _fail(f"a curve vertex does not have PointStatus {names.ON_CURVE}")
    return chains


def _check_simple(k: int, chain: np.ndarray) -> None:
    """At least one edge; no vertex twice, except a closed chain's first = last."""
    if len(chain) < 2:
        _fail(f"curve {k} has fewer than two vertices")
    body = chain[:-1] if len(chain) > 3 and chain[0] == chain[-1] else chain
    uniq, count = np.unique(body, return_counts=True)
    if (count > 1).any():
        _fail(f"curve {k}: its chain visits vertex {int(uniq[count > 1][0])} more than once")


# ----------------------------------------------------------------------------- geometry
def _boundary_length_scale(xy: np.ndarray, tris: np.ndarray, be: np.ndarray) -> np.ndarray:
    """Eq. (1) of the paper at each end of each boundary edge: (k, 2).

    ``sqrt(4 sum(A_i / 3) / sum(theta_i))`` over the cells around the vertex,
    computed here from the input (one vectorised pass over the cells).
    """
    p = xy[tris]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    third = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]) / 6.0
    share = np.bincount(tris.reshape(-1), np.repeat(third, 3), minlength=len(xy))
    theta = np.zeros(len(xy))
    for k in range(3):
        a, b = p[:, (k + 1) % 3] - p[:, k], p[:, (k + 2) % 3] - p[:, k]
        cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        ang = np.arctan2(cross, a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])
        theta += np.bincount(tris[:, k], ang, minlength=len(xy))
    with np.errstate(divide="ignore", invalid="ignore"):
        ls = np.sqrt(4.0 * share / theta)
    return ls[be]


def _check_curves(result, chains, curves, boundary, ls) -> None:
    """Chains on the curves, in order, covering every part inside the domain.

    ``ls``: the length scale at the ends of the boundary edges (the dropped-
    sliver allowance).
    """
    xy = result.points[:, :2]
    scale = max(_magnitude(xy), max(float(c.length) for c in curves))
    tol = ON_CURVE_ULPS * _EPS * scale
    owner, params = _assign(result, chains, curves, tol, boundary)
    for j, c in enumerate(curves):
        mine = [k for k in range(len(chains)) if owner[k] == j]
        spans = [_chain_span(k, c, params[k], tol, chains[k], xy, boundary) for k in mine]
        _check_coverage(j, c, spans, boundary, ls, tol)
        if c.kind == "polyline":
            _check_corners(j, c, [(k, params[k], chains[k]) for k in mine], spans, tol, chains)
    if len(curves) > 1:
        _check_junctions(xy, chains, owner, curves, boundary, tol)


def _check_junctions(xy, chains, owner, curves, boundary, tol) -> None:
    """Each junction of the curves in the domain is one vertex of all their chains.

    The junctions come from the given (unclipped) curves; curves that
    :func:`.network.find_intersections` refuses (overlapping, tangent) are not
    checked here -- the engine refuses them before any work.
    """
    try:
        net = find_intersections(curves)
    except InvalidCurveError:
        return
    verts = np.concatenate(chains)
    who = np.repeat(np.asarray(owner), [len(c) for c in chains])
    for jn in net.junctions:
        through = sorted(set(jn.curves))
        p = np.array([jn.xy], dtype=np.float64)
        if len(through) < 2 or not (_inside(p, boundary) | _on_boundary(p, boundary))[0]:
            continue
        near = np.hypot(*(xy[verts] - p).T) <= 1e3 * tol  # a spline crossing: refined anew
        common = None
        for c in through:
            mine = set(verts[near & (who == c)].tolist())
            common = mine if common is None else common & mine
        if not common:
            _fail(
                f"curves {through} meet at {p[0].tolist()}, but no vertex there is on all "
                "their chains: a chain cuts past the junction"
            )


def _assign(result, chains, curves, tol, boundary):
    """Each chain's curve (the nearest, all vertices on it) and its vertices' arc lengths."""
    xy = result.points[:, :2]
    owner, params = [], []
    for k, chain in enumerate(chains):
        best = None
        for j, c in enumerate(curves):
            s, d = c.closest(xy[chain])
            if best is None or d.max() < best[0].max():
                best = (d, j, s)
        d, j, s = best
        off = int(np.argmax(d))
        if not d[off] <= tol:
            v, where = int(chain[off]), _describe(result, chain, off, boundary)
            _fail(
                f"curve {k}: vertex {v} {xy[v].tolist()} ({where})"
                f" is {d[off]:.3g} from the curve (limit {tol:.3g}, rounding)"
            )
        owner.append(j)
        params.append(np.asarray(s, dtype=np.float64))
    return owner, params


def _describe(result, chain, i, boundary) -> str:
    """Where vertex ``chain[i]`` is: chain end or not, on the boundary, an input point."""
    v = int(chain[i])
    what = ["chain end" if i in (0, len(chain) - 1) else "inner vertex"]
    if _on_boundary(result.points[[v], :2], boundary)[0]:
        what.append("on the boundary")
    opid = int(result.point_data[names.ORIGINAL_POINT_ID][v])
    what.append(f"input point {opid}" if opid >= 0 else "new point")
    return ", ".join(what)


def _chain_span(k, curve, s, tol, chain, xy, boundary) -> tuple[float, float]:
    """(start, end) arc length of a chain, checking that it runs along the curve in order.

    On a closed curve the end may exceed the length (the chain wraps through
    the start); a closed chain spans exactly one turn.  A chain end that is no
    end of the curve must lie on the domain boundary (where a clipped piece
    ends).
    """
    total = float(curve.length)
    closed_chain = len(chain) > 3 and chain[0] == chain[-1]
    pts = xy[chain[[0, -1]]]
    if curve.closed:
        step = np.mod(np.diff(s), total)
        start, length = float(np.mod(s[0], total)), float(step.sum())
        # A step backwards is a step of almost a whole turn: the steps then add
        # up to more than one turn (a closed chain goes round exactly once).
        turn = abs(length - total) <= 1e3 * tol * len(s) if closed_chain else length < total
        if (step <= 0.0).any() or not turn:
            _fail(f"curve {k}: its chain does not follow the curve in order, once round")
        if closed_chain:
            return 0.0, total
        span = (start, start + length)
    else:
        if not (np.diff(s) > 0.0).all():
            _fail(f"curve {k}: its chain does not follow the curve in order")
        span = (float(s[0]), float(s[-1]))
    for end, p in ((span[0], pts[0]), (span[1], pts[1])):
        at_curve_end = not curve.closed and min(end, total - end) <= tol
        if not at_curve_end and not _on_boundary(p[None, :], boundary)[0]:
            _fail(
                f"curve {k}: its chain ends at {p.tolist()}, which is neither an end of the "
                "curve nor on the domain boundary: part of the curve is missing"
            )
    return span


def _on_boundary(p: np.ndarray, boundary) -> np.ndarray:
    edges, tol = boundary
    return within(p, edges[:, 0], edges[:, 1], tol)


def _inside(p: np.ndarray, boundary) -> np.ndarray:
    """Strictly inside the domain (even-odd rule over the boundary edges; on it is not inside)."""
    edges, _ = boundary
    a, b = edges[:, 0], edges[:, 1]
    odd = np.zeros(len(p), dtype=bool)
    step = max(1, (1 << 22) // max(1, len(a)))
    for lo in range(0, len(p), step):
        q = p[lo : lo + step, None, :]
        up = (a[:, 1] > q[..., 1]) != (b[:, 1] > q[..., 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            x = a[:, 0] + (q[..., 1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        odd[lo : lo + step] = (np.sum(up & (x > q[..., 0]), axis=1) % 2) == 1
    return odd & ~_on_boundary(p, boundary)


def _check_coverage(j, curve, spans, boundary, ls, tol) -> None:
    """Every stretch of the curve that no chain covers lies outside the domain.

    A stretch is sampled densely (the samples of the curve's own sampling
    included); a run of inside samples is allowed only as a sliver the engine
    drops (and says so): shorter than ``DROPPED_PIECE`` times the length
    scale at its ends (``ls`` interpolated along the nearest boundary edge,
    the larger of the two ends), to one sample spacing.
    """
    total = float(curve.length)
    gaps = _gaps(spans, total, curve.closed, tol)
    if not gaps:
        return
    spacing = max(total / 4096.0, 1e3 * tol)
    s_all, p_all = curve.polyline(spacing)
    s = np.mod(s_all, total) if curve.closed else s_all
    for lo, hi in gaps:
        lo, hi = (lo % total, lo % total + hi - lo) if curve.closed else (lo, hi)
        w = (s > lo) & (s < hi) if hi <= total else (s > lo) | (s < hi - total)
        inner = np.flatnonzero(w)
        if not len(inner):
            continue
        inside = _inside(p_all[inner], boundary)
        for first, last in _runs(inside):
            ends = p_all[inner[[first, last]]]
            if not curve.closed:  # an end of the curve is no end on the boundary
                at_end = (s[inner[[first, last]]] <= spacing) | (
                    s[inner[[first, last]]] >= total - spacing
                )
                ends = ends[~at_end] if not at_end.all() else ends
            allowance = DROPPED_PIECE * float(np.max(_length_scale_at(ends, boundary, ls)))
            if (last - first + 1) * spacing > allowance + 2.0 * spacing:
                p = p_all[inner[first]]
                _fail(
                    f"curve {j}: its part from arc length {lo:.6g} to {hi:.6g} runs inside "
                    f"the domain (through {p.tolist()}) but is not in any chain"
                )


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in ``flags``.

    Examples
    --------
    >>> _runs(np.array([False, True, True, False, True]))
    [(1, 2), (4, 4)]
    """
    f = np.concatenate([[False], np.asarray(flags, dtype=bool), [False]])
    d = np.flatnonzero(f[1:] != f[:-1])
    return [(int(a), int(b) - 1) for a, b in zip(d[::2], d[1::2], strict=True)]


def _length_scale_at(p: np.ndarray, boundary, ls: np.ndarray) -> np.ndarray:
    """The length scale at points near the boundary: linear along the nearest edge."""
    edges, _ = boundary
    a, b = edges[:, 0], edges[:, 1]
    _, k = nearest_segment(p, a, b)
    ab = b[k] - a[k]
    t = np.clip(np.sum((p - a[k]) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300), 0, 1)
    return (1.0 - t) * ls[k, 0] + t * ls[k, 1]


def _gaps(spans, total, closed, tol) -> list[tuple[float, float]]:
    """The stretches of [0, total) (a circle when closed) that no span covers.

    Examples
    --------
    >>> _gaps([(0.2, 0.4)], 1.0, False, 1e-9)
    [(0.0, 0.2), (0.4, 1.0)]
    >>> _gaps([(0.5, 1.25), (0.125, 0.1875)], 1.0, True, 1e-9)  # one span wraps through 0
    [(0.25, 0.5)]
    """
    if any(hi - lo >= total - tol for lo, hi in spans):
        return []
    if closed:  # cut the circle at the start of the first span
        spans = sorted(spans)
        if not spans:
            return [(0.0, total)]
        base = spans[0][0]
        spans = [(lo - base, hi - base) for lo, hi in spans]
        spans += [(0.0, hi - total) for _, hi in spans if hi > total]  # wrapping through 0
        ends = [(total, total)]
    else:
        base, ends = 0.0, [(total, total)]
        spans = [(0.0, 0.0), *sorted(spans)]
    out, reach = [], 0.0
    for lo, hi in sorted(spans) + ends:
        if lo > reach + tol:
            out.append((reach + base, lo + base))
        reach = max(reach, hi)
    return out


def _check_corners(j, curve, chain_params, spans, tol, chains) -> None:
    """A polyline's corners inside the chains' spans are chain vertices.

    A missing corner means a chain edge cuts across it, off the curve; the
    message says so, and whether an end of that edge is also a vertex of
    another chain (a piece snapped onto another piece's vertex).
    """
    total = float(curve.length)
    corners = np.asarray(curve.corner_s, dtype=np.float64)
    for (lo, hi), (k, s, chain) in zip(spans, chain_params, strict=True):
        c = corners if not curve.closed else np.concatenate([corners, corners + total])
        inner = c[(c > lo + tol) & (c < hi - tol)]
        s = np.mod(s - lo, total) + lo if curve.closed else s
        near = np.abs(s[None, :] - inner[:, None]).min(axis=1, initial=np.inf) if len(s) else []
        missed = np.flatnonzero(~(np.asarray(near) <= 1e3 * tol))
        if len(missed):
            corner = inner[missed[0]]
            p = curve.xy(np.mod([corner], total))[0]
            i = int(np.clip(np.searchsorted(s, corner), 1, len(s) - 1))
            a, b = int(chain[i - 1]), int(chain[i])
            others = {int(v) for other in chains if other is not chain for v in other}
            shared = [v for v in (a, b) if v in others]
            why = f" (vertex {shared[0]} is also on another chain: parts merged)" if shared else ""
            _fail(
                f"curve {j}: its corner at {p.tolist()} is not a vertex of chain {k}: the edge "
                f"({a}, {b}) cuts across it{why}"
            )
