"""Check and prepare the inputs of a run: the mesh arrays and the curves.

Everything the engine refuses is refused here, before any work, with a
message that names the problem: the cell checks of :mod:`.meshcheck`
(shape, indices, finite and planar points, orientation, zero area), the
topology (non-manifold edges, cracks from duplicate points, T-junctions),
and the curves (read by :mod:`.curveinput`: numbers, shape, finite points,
planarity; then at least two distinct points, no self-intersection).  A
curve that runs outside the domain is clipped to it (:mod:`.clip`) with a
:class:`~.errors.CurveClippedWarning`; each piece inside becomes a curve of
its own.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .background import INLINE_BELOW, Job
from .band import Tube, curve_tube
from .clip import ClipResult, Domain, clip_curve, points_inside
from .curve import Curve
from .curveinput import as_curve_list, check_plane
from .errors import (
    CurveClippedWarning,
    CurveInsertError,
    InternalError,
    InvalidCurveError,
    InvalidMeshError,
)
from .interfaces import check_recorded, kept_crossings, match_constraints
from .junctions import call_fixed_points
from .lengthscale import vertex_length_scale
from .measure import MeshMeasures, conforming_length_scale, measure_mesh
from .meshcheck import boundary_from_keys, check_conforming, edge_keys, planar_coordinates
from .options import Options, per_curve_value

# A piece of a clipped curve shorter than this many length scales (at its
# ends on the boundary) is dropped: its end points would merge into one vertex.
MIN_PIECE = 0.25

# Cells per block of the edge keys made on the second core (see _topology).
_KEY_BLOCK = 1 << 18


def prepare_mesh(points, triangles) -> tuple[np.ndarray, float, np.ndarray, int]:
    """Validate the mesh; return (xy, z0, CCW triangles, input orientation).

    The conformity check runs on a second core beside the orientation pass
    of :mod:`.measure` (see :func:`prepare_run`, which also measures).

    Raises
    ------
    InvalidMeshError
        Naming the offending point, cell or edge.

    Examples
    --------
    >>> xy, z0, tris, orientation = prepare_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 2, 1]])
    >>> tris.tolist(), orientation
    ([[1, 2, 0]], -1)
    """
    xy, z0, tris = _mesh_arrays(points, triangles)
    conforming = Job(check_conforming, xy, tris, inline=_small(tris))
    try:
        orientation = measure_mesh(xy, tris, min_angle=False, length_scale=False).orientation
    except BaseException:
        conforming.wait()  # its verdict on invalid cells means nothing
        raise
    work, _ = _counter_clockwise(tris, conforming.result(), orientation)
    return xy, z0, work, orientation


@dataclass(frozen=True)
class CheckedMesh:
    """A mesh that passed every check of :func:`prepare_run`, with its whole-mesh measures.

    A run returns it (``InsertionResult.checked_mesh``); a later run on the
    *same, unchanged* arrays may take it back (``pipeline.run(..., checked=)``)
    and skip the whole-mesh checks and measures: only the curves are then
    prepared.  Whether the arrays are unchanged is the caller's to know -- the
    VTK filter compares its input's modification times.  The arrays the
    engine made for it (the measures, the boundary, a counter-clockwise copy
    of clockwise cells) are read-only, also where a result hands them out, so
    no later step can change what a following run relies on; views of the
    caller's own arrays are left as they are.
    """

    xy: np.ndarray  # (n, 2) coordinates
    z0: float  # the plane's z
    tris: np.ndarray  # (m, 3) counter-clockwise triangles
    measures: MeshMeasures  # orientation, every cell's min angle, eq. (1)
    boundary: np.ndarray  # the directed boundary edges of ``tris``
    shape: tuple[int, int]  # (points, cells) of the input it was made from
    domain: Domain  # inside/outside tests against ``boundary`` (for clipping, chords)
    # Facts of the mesh alone that a run found on the way (e.g. "connected"), for reuse.
    memo: dict = field(default_factory=dict, compare=False, repr=False)

    def matches(self, points, triangles) -> bool:
        """The sizes agree with these inputs (a sanity check, not a proof of sameness)."""
        return (len(points), len(triangles)) == self.shape


@dataclass
class PreparedRun:
    """The checked inputs of a run: what every attempt on a band starts from."""

    xy: np.ndarray  # (n, 2) coordinates
    z0: float  # the plane's z
    tris: np.ndarray  # (m, 3) counter-clockwise triangles
    measures: MeshMeasures  # orientation, every cell's min angle, eq. (1)
    curves: list  # the Curve/SubCurve objects to insert, clipped to the domain
    tube: Tube | None  # cells around the curves for the first band (None: search anew)
    tube_rings: int  # the ring count the tube was made for
    mesh: CheckedMesh  # what a later run on the same arrays may reuse
    reused: bool = False  # the checks came from an earlier run's CheckedMesh
    # Kept interfaces (see :mod:`.interfaces`): rows of (point, point, curve id)
    # in input ids, and the id of this run's first curve (after theirs).
    kept: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    first_id: int = 0
    # Per curve, where it meets a kept interface or another curve of the call:
    # (arc length, (x, y)) fixed points, the same (x, y) on every curve through it.
    crossings: list = field(default_factory=list)
    # The curve ids of the kept interfaces that are cracks (see :mod:`.crack`).
    crack_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def domain(self) -> Domain:
        """The domain of ``tris`` (its boundary's inside/outside tests)."""
        return self.mesh.domain


def prepare_run(
    points,
    triangles,
    curves: Sequence,
    options: Options,
    rings: int,
    checked: CheckedMesh | None = None,
    *,
    crack_faces=None,
) -> PreparedRun:
    """Check the mesh and the curves, measure the mesh, find the tube around the curves.

    Two shares of the whole-mesh work run side by side on two cores: a
    second thread makes the edge keys of the conformity check, sorts them
    (one numpy call that releases the GIL) and checks the topology, while
    this one measures the cells (orientation, smallest angles and the area
    sums of eq. (1), see :mod:`.measure`) and then finds the tube of cells
    around the unclipped curves (see :class:`~.band.Tube`).  With
    the boundary known, eq. (1) needs no angle per corner (see
    :func:`~.measure.conforming_length_scale`).  Then the curves, built and
    checked for self-intersection first, are clipped to the domain.  Errors
    come in a fixed order: the cells', the topology's, the curves'.

    With ``checked`` (from an earlier run on the same, unchanged arrays) the
    mesh is not checked or measured again; only the curves are prepared.
    ``crack_faces`` (point pairs, see :func:`recorded_cracks`) are the faces
    of recorded cracks, which the topology check admits.

    Examples
    --------
    >>> pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> run = prepare_run(pts, [[0, 1, 2], [0, 2, 3]], [[[0.1, 0.5], [0.9, 0.5]]], Options(), 3)
    >>> run.measures.orientation, len(run.curves), run.tube.cells.tolist()
    (1, 1, [0, 1])
    >>> run.measures.length_scale.round(4).tolist()
    [0.9213, 0.6515, 0.9213, 0.6515]
    >>> again = prepare_run(pts, [[0, 1, 2], [0, 2, 3]], [[[0.1, 0.4], [0.9, 0.6]]], Options(), 3,
    ...                     checked=run.mesh)
    >>> again.reused, again.tris is run.tris
    (True, True)
    """
    if checked is not None:
        return _prepare_curves_only(checked, points, triangles, curves, options, rings)
    xy, z0, tris = _mesh_arrays(points, triangles)
    curve_error = None
    try:
        arrays = as_curve_list(curves)
        objs = make_curves(arrays, options)
    except CurveInsertError as exc:  # raised once the mesh has passed its checks
        arrays, objs, curve_error = [], [], exc
    small = _small(tris)
    checks = Job(_topology, xy, tris, small, crack_faces, inline=small)
    try:
        measures = measure_mesh(xy, tris, length_scale=False, area_sums=True)
    except BaseException:
        checks.wait()  # its verdict on invalid cells means nothing
        raise
    # The tube needs only valid ids: it overlaps the sort still running.
    try:
        tube = curve_tube(xy, tris, objs, rings) if objs else None
    except BaseException:
        checks.result()  # a topology error comes first
        raise
    boundary = checks.result()
    work, boundary = _counter_clockwise(tris, boundary, measures.orientation)
    ls = conforming_length_scale(xy, measures.area_sums, boundary)
    measures = replace(measures, length_scale=ls, area_sums=None)
    mesh = _checked_mesh(xy, z0, work, measures, boundary, (points, triangles))
    if curve_error is not None:
        raise curve_error
    check_plane(arrays, z0)
    if tube is not None and measures.orientation < 0:
        tube.local = np.ascontiguousarray(tube.local[:, ::-1])  # as cells of ``work``
    curves_in = clip_curves(objs, options, xy, work, mesh.domain)
    return PreparedRun(xy, z0, work, measures, curves_in, tube, rings, mesh)


def _checked_mesh(xy, z0, work, measures, boundary, inputs) -> CheckedMesh:
    """The run's checks as a :class:`CheckedMesh`, the arrays it made read-only
    (the caller's own arrays, or views of them, are left as they are)."""
    points, triangles = inputs
    mine = [measures.min_angle, measures.length_scale, boundary]
    mine += [a for a, given in ((xy, points), (work, triangles)) if not _shares(a, given)]
    for a in mine:
        a.flags.writeable = False
    dom = Domain(xy, boundary)
    return CheckedMesh(xy, z0, work, measures, boundary, (len(xy), len(work)), dom)


def _shares(a: np.ndarray, given) -> bool:
    return isinstance(given, np.ndarray) and np.may_share_memory(a, given)


def _prepare_curves_only(checked: CheckedMesh, points, triangles, curves, options, rings):
    """:func:`prepare_run` for a mesh checked by an earlier run: the curves alone."""
    if np.ndim(triangles) != 2 or not checked.matches(points, triangles):
        msg = (
            f"the checked mesh has {checked.shape[0]} points and {checked.shape[1]} cells, the "
            f"input {len(points)} and {len(triangles)}: it was made from another mesh"
        )
        raise InvalidMeshError(msg)
    arrays = as_curve_list(curves)
    objs = make_curves(arrays, options)
    check_plane(arrays, checked.z0)
    xy, tris = checked.xy, checked.tris
    tube = curve_tube(xy, tris, objs, rings)
    curves_in = clip_curves(objs, options, xy, tris, checked.domain)
    return PreparedRun(
        xy, checked.z0, tris, checked.measures, curves_in, tube, rings, checked, reused=True
    )


def _small(tris: np.ndarray) -> bool:
    """Too few cells for a thread to pay (or not even an array of cells)."""
    return np.ndim(tris) != 2 or len(tris) < INLINE_BELOW


def _topology(xy: np.ndarray, tris: np.ndarray, small: bool, crack_faces=None):
    """The second core's share of :func:`prepare_run`: the conformity check.

    None for cells that the measuring pass refuses by their shape or type
    alone (its message is the one to give).  Run on a second core, the
    passes work in large blocks: each numpy call hands the GIL over between
    the threads, and the sort in the middle is one call that releases it.
    """
    if tris.ndim != 2 or tris.shape[1] != 3 or not len(tris) or tris.dtype.kind not in "iu":
        return None
    keys = edge_keys(tris, len(xy), chunk=0 if small else _KEY_BLOCK)
    chunk = 0 if small else 1 << 20
    return boundary_from_keys(xy, tris, keys, chunk=chunk, crack_faces=crack_faces)


def _mesh_arrays(points, triangles) -> tuple[np.ndarray, float, np.ndarray]:
    """(xy, z0, triangles as int64): the checks that need no pass over the cells."""
    xy, z0 = planar_coordinates(points)
    tris = np.asarray(triangles)
    if tris.dtype.kind == "f" and tris.size and not np.array_equal(tris, np.round(tris)):
        msg = f"triangles must be integer vertex ids, got non-integer values of {tris.dtype}"
        raise InvalidMeshError(msg)
    tris = np.asarray(tris, dtype=np.int64) if tris.dtype.kind in "fiu" else tris
    return xy, z0, tris


def _counter_clockwise(tris: np.ndarray, boundary: np.ndarray, orientation: int):
    """The CCW triangles and their boundary."""
    work = tris
    if orientation < 0:  # clockwise: work on the reversed cells
        work = np.ascontiguousarray(tris[:, ::-1])
        boundary = boundary[:, ::-1]
        boundary = boundary[np.lexsort((boundary[:, 1], boundary[:, 0]))]
    return work, boundary


def boundary_edges(xy: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Directed boundary edges of the CCW triangles (checked by :func:`check_conforming`).

    A run keeps the boundary it found (``CheckedMesh.boundary``); this
    function finds it anew.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> boundary_edges(xy, np.array([[0, 1, 2]])).tolist()
    [[0, 1], [1, 2], [2, 0]]
    """
    return check_conforming(xy, tris)


def domain(xy: np.ndarray, tris: np.ndarray) -> Domain:
    """The inside/outside tests of the domain of ``tris`` (a run keeps its own mesh's).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [0, 1]])
    >>> domain(xy, np.array([[0, 1, 2]])).contains(np.array([[0.2, 0.2], [1.0, 1.0]])).tolist()
    [True, False]
    """
    return Domain(xy, boundary_edges(xy, tris))


def chords_inside(curve, s_initial, s_final, dom: Domain):
    """The placed points of ``curve`` plus those that keep its chords inside ``dom``.

    See :func:`.clip.keep_chords_inside`; returns ``(s_initial, s_final,
    points)``, the points at ``s_final`` (the ones whose chords were tested).

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> dom = domain(xy, np.array([[0, 1, 2], [0, 2, 3]]))
    >>> c = Curve([[0.2, 0.2], [0.8, 0.7]])
    >>> s0, s1, p = chords_inside(c, [0.0, c.length], [0.0, c.length], dom)
    >>> len(s1), p.shape
    (2, (2, 2))
    """
    return points_inside(curve, s_initial, s_final, dom)


def prepare_curves(
    curves: Sequence, options: Options, xy: np.ndarray, tris: np.ndarray | None
) -> list:
    """The curves to insert, validated and clipped to the domain.

    Parameters
    ----------
    curves : sequence of (k, 2) or (k, 3) arrays
        Control points of each curve (a single array is one curve).
    options : Options
        ``kind``, ``closed`` and ``length_scale_factor`` matter here.
    xy : (n, 2) float array
    tris : (m, 3) int array or None
        The CCW triangles from :func:`prepare_mesh`; None skips clipping.

    Returns
    -------
    list of Curve or SubCurve
        One per curve inside the domain, one per piece of a clipped curve.

    Warns
    -----
    CurveClippedWarning
        When part of a curve lies outside the domain (the message says how
        much was dropped and into how many pieces the rest was split).

    Raises
    ------
    InvalidCurveError
        A bad shape, non-finite points, fewer than two distinct points, a
        self-intersecting curve, or a curve with nothing inside the domain.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> [c.kind for c in prepare_curves([[[0.2, 0.2], [0.8, 0.7]]], Options(), xy, tris)]
    ['spline']
    """
    objs = make_curves(curves, options)
    if tris is None:
        return objs
    return clip_curves(objs, options, xy, tris)


def make_curves(curves: Sequence, options: Options) -> list:
    """The curves as :class:`~.curve.Curve` objects, checked (see :func:`prepare_curves`).

    Examples
    --------
    >>> [c.kind for c in make_curves([[[0.2, 0.2], [0.8, 0.7]]], Options())]
    ['spline']
    """
    arrays = as_curve_list(curves)
    objs = [_make_curve(k, c, options, len(arrays)) for k, c in enumerate(arrays)]
    for k, c in enumerate(objs):
        if c.self_intersects():
            msg = (
                f"curve {k} intersects itself: a curve inserted as a chain of edges must be "
                "simple (split it into pieces that do not cross)"
            )
            raise InvalidCurveError(msg)
    return objs


def clip_curves(
    objs: list, options: Options, xy: np.ndarray, tris: np.ndarray, dom: Domain | None = None
) -> list:
    """The pieces of the curves inside the domain of the CCW ``tris`` (see :func:`prepare_curves`).

    ``dom``: that domain, if the caller has it.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> len(clip_curves(make_curves([[[0.2, 0.2], [0.8, 0.7]]], Options()), Options(), xy, tris))
    1
    """
    dom = domain(xy, tris) if dom is None else dom
    out: list = []
    for k, c in enumerate(objs):
        clipped = clip_curve(c, dom)
        if not clipped.clipped:
            out.extend(clipped.pieces)
            continue
        out.extend(_keep_pieces(k, c, clipped, dom, xy, tris, options, first_id=len(out)))
    return out


def _make_curve(k: int, points, options: Options, n: int) -> Curve:
    """Curve ``k`` of ``n``, with its own ``kind`` and ``closed`` (one value for all,
    or the ``k``-th of a per-curve sequence, see :func:`.options.per_curve_value`)."""
    kind = per_curve_value(options, "kind", k, n)
    closed = per_curve_value(options, "closed", k, n)
    try:
        return Curve(points, kind=kind, closed=closed)
    except InvalidCurveError as exc:
        raise InvalidCurveError(f"curve {k}: {exc}") from None


def _keep_pieces(k, curve, clipped: ClipResult, dom, xy, tris, options, first_id: int):
    """The pieces long enough to insert; warn about what is dropped."""
    if not clipped.pieces:
        lo, hi = curve.bbox
        mlo, mhi = xy.min(axis=0), xy.max(axis=0)
        msg = (
            f"curve {k} lies entirely outside the mesh (curve box [{lo[0]:.10g}, {hi[0]:.10g}] x "
            f"[{lo[1]:.10g}, {hi[1]:.10g}], mesh box [{mlo[0]:.10g}, {mhi[0]:.10g}] x "
            f"[{mlo[1]:.10g}, {mhi[1]:.10g}])"
        )
        raise InvalidCurveError(msg)
    scale = _end_length_scale(clipped.ends, dom, xy, tris) * options.length_scale_factor
    keep = [p for p, ls in zip(clipped.pieces, scale, strict=True) if p.length >= MIN_PIECE * ls]
    short = sum(p.length for p in clipped.pieces if p not in keep)
    if not keep:
        msg = (
            f"only {len(clipped.pieces)} sliver(s) of curve {k}, {short:.3g} long in all, lie "
            f"inside the mesh (each shorter than {MIN_PIECE:g} length scale): nothing to insert"
        )
        raise InvalidCurveError(msg)
    ids = list(range(first_id, first_id + len(keep)))
    total = curve.length
    msg = (
        f"curve {k} leaves the mesh: {clipped.outside:.4g} of its length {total:.4g} "
        f"({100.0 * clipped.outside / total:.1f}%) lies outside and was dropped"
    )
    if short > 0.0:
        msg += f", and {short:.3g} inside in pieces too short to insert"
    if len(keep) > 1:
        msg += f"; the {len(keep)} pieces inside are inserted as curves {ids}"
    else:
        msg += f"; the piece inside is inserted as curve {ids[0]}"
    warnings.warn(msg, CurveClippedWarning, stacklevel=5)  # at the caller of pipeline.run
    return keep


def _end_length_scale(ends: np.ndarray, dom: Domain, xy, tris) -> np.ndarray:
    """The length scale of eq. (1) at the crossing ends of each piece (the larger one).

    Interpolated along the boundary edge nearest to each end; a piece end
    that is an end of the curve itself does not count.
    """
    flat = ends.reshape(-1, 2)
    real = np.flatnonzero(np.isfinite(flat[:, 0]))
    out = np.zeros(len(flat))
    if len(real):
        edge, w = dom.nearest_edge(flat[real])
        a, b = dom.edges[edge, 0], dom.edges[edge, 1]
        ls = vertex_length_scale(xy, tris, np.concatenate([a, b]))
        out[real] = (1.0 - w) * ls[: len(a)] + w * ls[len(a) :]
    if not np.all(np.isfinite(out)):  # pragma: no cover - boundary vertices have cells
        raise InternalError("the length scale at a boundary point is not finite")
    return out.reshape(-1, 2).max(axis=1)


def keep_interfaces(prepared: PreparedRun, record, constraints, *, cracks=None) -> None:
    """Read the kept interfaces into ``prepared`` (``kept``, ``first_id``).

    ``record`` is the input's ``CurveEdges`` (an earlier run's interfaces, re-
    validated: each pair must still be a mesh edge), ``constraints`` the
    polylines given explicitly (matched by exact coordinates, numbered after
    the recorded curve ids).  This run's curves are numbered after both.
    Where a new curve crosses, touches or ends on a kept interface or, with
    two or more curves, on another curve of the call, the point becomes a
    fixed point of the curve (``crossings``, see :mod:`.junctions`).
    ``cracks`` are the recorded ids that are cracks (field data ``CrackIds``):
    a new curve may meet a crack only at a tip (to extend it).

    Raises
    ------
    InvalidMeshError
        A recorded pair that is not an edge of the mesh.
    InvalidCurveError
        A constraint segment that is not a mesh edge; a curve overlapping or
        tangent to a kept interface; a curve meeting a crack elsewhere than at
        a tip.

    Examples
    --------
    >>> pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> run = prepare_run(pts, [[0, 1, 2], [0, 2, 3]], [[[0.1, 0.6], [0.4, 0.9]]], Options(), 3)
    >>> keep_interfaces(run, [[0, 2, 4]], [[[0, 0], [1, 0]]])
    >>> run.kept.tolist(), run.first_id
    ([[0, 2, 4], [0, 1, 5]], 6)
    """
    recorded = check_recorded(prepared.xy, prepared.tris, record)
    after = int(recorded[:, 2].max()) + 1 if len(recorded) else 0
    given = match_constraints(prepared.xy, prepared.tris, constraints, after)
    table = np.concatenate([recorded, given])
    if len(given) and len(recorded):  # a constraint along a recorded edge: once
        lo, hi = table[:, :2].min(axis=1), table[:, :2].max(axis=1)
        _, first = np.unique(np.column_stack([lo, hi]), axis=0, return_index=True)
        table = table[np.sort(first)]
    prepared.kept = table
    prepared.first_id = int(table[:, 2].max()) + 1 if len(table) else 0
    ids = crack_id_array(cracks)
    ids = ids[np.isin(ids, recorded[:, 2])]
    prepared.crack_ids = ids
    if not len(ids):
        prepared.crossings = _crossings(prepared, table)
        return
    # The two faces of a crack lie on each other: the crossings see one of them.
    crack = np.isin(table[:, 2], ids)
    one_face = _one_face(prepared.xy, table[crack])
    prepared.crossings = _crossings(prepared, np.concatenate([table[~crack], one_face]))
    _refuse_crack_crossings(prepared, table[crack], one_face)


def crack_id_array(cracks) -> np.ndarray:
    """The ``CrackIds`` record as int64 curve ids (empty for None).

    Raises
    ------
    InvalidMeshError
        For anything but non-negative integers.
    """
    if cracks is None:
        return np.zeros(0, dtype=np.int64)
    arr = np.asarray(cracks).reshape(-1)
    if arr.dtype.kind not in "iuf" or (arr.dtype.kind == "f" and not np.all(arr == np.round(arr))):
        msg = f"the input's field data 'CrackIds' must be integer curve ids, got {arr.dtype}"
        raise InvalidMeshError(msg)
    if (arr < 0).any():
        raise InvalidMeshError("the input's field data 'CrackIds' holds a negative curve id")
    return np.unique(arr.astype(np.int64))


def recorded_cracks(record, cracks) -> np.ndarray | None:
    """The point pairs of the recorded crack faces: the rows of ``record``
    (``CurveEdges``) whose curve id is in ``cracks`` (``CrackIds``); None if there
    are none.  A malformed record gives None here (its own check names it).

    Examples
    --------
    >>> recorded_cracks([[0, 1, 0], [2, 3, 1], [4, 5, 1]], [1]).tolist()
    [[2, 3], [4, 5]]
    """
    ids = crack_id_array(cracks)
    if record is None or not len(ids):
        return None
    arr = np.asarray(record)
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.dtype.kind not in "iuf":
        return None
    arr = arr.astype(np.int64)
    return arr[np.isin(arr[:, 2], ids), :2]


def _one_face(xy: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Of the crack face rows, one per pair of places (the first)."""
    a, b = xy[rows[:, 0]], xy[rows[:, 1]]
    swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
    lo, hi = np.where(swap[:, None], b, a), np.where(swap[:, None], a, b)
    _, first = np.unique(np.column_stack([lo, hi, rows[:, 2]]), axis=0, return_index=True)
    return rows[np.sort(first)]


def _refuse_crack_crossings(prepared: PreparedRun, faces: np.ndarray, one_face) -> None:
    """A new curve may meet a crack only at a tip (a crack vertex that is one
    point: the open end inside the domain), where it extends the crack; and a
    curve end a hair off a tip (rounded coordinates: a float32 mesh) would
    start a second crack beside it, so it is refused with the tip's place."""
    xy = prepared.xy
    ids = np.unique(faces[:, :2])
    _, first, inverse, count = np.unique(
        xy[ids], axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    tip_ids = ids[first[count == 1]]  # elsewhere on a crack two or more points coincide
    tips = xy[tip_ids]
    met = kept_crossings(prepared.curves, xy, one_face)
    for k, found in enumerate(met):
        for _, (x, y) in found:
            if ((tips[:, 0] == x) & (tips[:, 1] == y)).any():
                continue
            msg = (
                f"curve {k} meets a crack at ({x:.10g}, {y:.10g}), which is not a tip of it: a "
                "crack's faces are boundary, and a curve may start or end on a crack only at "
                "its tip (to extend it); crossing a crack or ending on its face is not supported"
            )
            raise InvalidCurveError(msg)
    if not len(tips):
        return
    near = _NEAR_TIP * prepared.measures.length_scale[tip_ids]
    for k, c in enumerate(prepared.curves):
        if c.closed:
            continue
        for end in c.xy(np.array([0.0, c.length])):
            d = np.hypot(tips[:, 0] - end[0], tips[:, 1] - end[1])
            j = int(np.argmin(d))
            if 0.0 < d[j] < near[j]:
                msg = (
                    f"curve {k} ends at ({end[0]:.17g}, {end[1]:.17g}), {d[j]:.3g} from the crack "
                    f"tip at ({tips[j, 0]:.17g}, {tips[j, 1]:.17g}) but not on it: to extend the "
                    "crack, start the curve exactly at the tip (a float32 mesh rounds it)"
                )
                raise InvalidCurveError(msg)


# A curve end closer than this many length scales to a crack tip, but not on
# it, is refused (the insertion's vertex reuse distance).
_NEAR_TIP = 0.05


def _crossings(prepared: PreparedRun, table: np.ndarray) -> list:
    """Per curve, its fixed points where it meets a kept interface of ``table``
    or, with two or more curves, another curve of the call (see :mod:`.junctions`)."""
    if len(prepared.curves) > 1:
        return call_fixed_points(prepared.curves, prepared.xy, table)
    return kept_crossings(prepared.curves, prepared.xy, table)
