"""The stages of the paper in order, on the band of cells near the curve.

``run`` validates the input, computes the length scale (eq. 1), cuts out the
band, runs the stages of §3 on the band's :class:`TriMesh` and stitches the
band back into the untouched rest of the mesh.  If a stage needs room beyond
the band it raises :class:`BandTooSmallError` and the whole insertion is
retried on a wider band (the input is never modified, so a retry is clean).

:data:`STAGES` is the whole run in the paper's order, one :class:`Stage` per
step; it is also the progress table (each stage's share of the bar is its
measured share of the time).  The stages on the band run on a
:class:`BandState`, which holds the band and what the stages hand on to each
other -- nothing of the whole mesh.  ``run`` changes no state of the process
(see :mod:`.pages` for the opt-in the command line and the benchmarks use).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .assemble import StitchInput, assemble
from .band import Band, build_band, curve_cells, curve_tube
from .clip import Domain, vertices_on_curve
from .closeapproach import band_walls, close_approach_caps
from .crossings import shell_crossings
from .curve import Curve
from .diagnose import quality_message
from .equidistribute import place_curve_points
from .errors import BandTooSmallError, CurveInsertError, InvalidCurveError, QualityWarning
from .insert import check_chain, insert_curve_points
from .lengthscale import LengthScaleField
from .options import Options
from .polish import poor_cells, raise_minimum
from .predicates import orient2d
from .prepare import (
    CheckedMesh,
    PreparedRun,
    chords_inside,
    keep_interfaces,
    prepare_run,
    recorded_cracks,
)
from .quality import tri_min_angle
from .recover import recover_chain
from .refine import refine
from .remove import remove_near_curves
from .result import InsertionResult
from .smooth import smooth_vertices
from .swap import delaunay_swap, modified_triangles
from .trimesh import (
    BOUNDARY,
    CURVE,
    RIM,
    V_BOUNDARY,
    V_CURVE,
    V_FROZEN,
    V_INSERTED,
    V_REMOVED,
    TriMesh,
)

Progress = Callable[[float, str], None]

RING_SCHEDULE = (3, 5, 8, 12)


@dataclass
class CurveRun:
    """What the stages record about one curve.

    ``points`` are the curve's points at ``s_final``, computed once by the
    placement: the insertion puts exactly these points in.
    """

    curve: Curve
    s_initial: np.ndarray
    s_final: np.ndarray
    sweeps: int
    points: np.ndarray
    chain: list = field(default_factory=list)
    spacing: np.ndarray | None = None  # the capped spacing at the points (chord error, closeness)
    close_cap: Callable | None = None  # arc length -> spacing where parts come close (or None)


@dataclass
class BandState:
    """What the stages on one band read and write.

    No whole-mesh array: the band's mesh, its frozen length-scale field
    (eq. 1 on the band's input vertices, the first ``n_input`` of the mesh),
    the band's smallest input angle and the domain's inside/outside tests;
    then what each stage hands on to the next.
    """

    mesh: TriMesh
    field: LengthScaleField
    options: Options
    inputs: list  # the Curve (or SubCurve) objects to insert
    n_input: int  # the band's input vertices: mesh vertices 0 .. n_input - 1
    input_min_angle: float  # smallest angle of the band's input cells
    domain: Domain  # inside/outside tests of the mesh's domain (for the placement's chords)
    first_id: int = 0  # curve id of the first curve (after the kept interfaces' ids)
    # Per curve, its junctions: (s, xy) where it meets a kept interface or another
    # curve of the call (see .junctions), each xy the same bits on every curve through it.
    crossings: list = field(default_factory=list)
    curves: list[CurveRun] = field(default_factory=list)  # filled by the placement
    sweeps: int = 0  # Gauss-Seidel sweeps of the placement, over all curves
    removed: list[int] = field(default_factory=list)  # band vertices, in removal order
    moved: list[int] = field(default_factory=list)  # vertices the smoothing moved
    refined: list[int] = field(default_factory=list)  # vertices the refinement added
    unresolved: list[int] = field(default_factory=list)  # live cells still below min_angle
    left_over: list[int] = field(default_factory=list)  # the refinement's unresolved cells
    retry: set[int] | None = None  # cells for the second refinement (None: no second round)


def place(state: BandState) -> None:
    """Initial placement and equidistribution of each curve's points (eq. 4)."""
    opt = state.options
    caps = close_caps(state)
    for k, c in enumerate(state.inputs):
        fixed = state.crossings[k] if k < len(state.crossings) else []
        fixed = fixed + _boundary_points(c, state.domain, [s for s, _ in fixed])
        placed = place_curve_points(
            _WithFixedPoints(c, [s for s, _ in fixed]) if fixed else c,
            state.field,
            method=opt.equidistribution,
            tol=opt.equidistribution_tolerance,
            max_sweeps=opt.max_sweeps,
            max_chord_error=opt.max_chord_error,
            spacing_cap=caps[k],
        )
        # Extra points where a chord would cut through a hole or a concave corner.
        s0, s1, points = chords_inside(c, placed.s_initial, placed.s_final, state.domain)
        for s, xy in fixed:  # exactly the junction's point, shared with every curve through it
            points[int(np.argmin(np.abs(s1 - s)))] = xy
        spacing = None if placed.spacing is None else placed.spacing(s1)
        run_ = CurveRun(c, s0, s1, placed.sweeps, points, spacing=spacing, close_cap=caps[k])
        state.curves.append(run_)
        state.sweeps += int(placed.sweeps)


def close_caps(state: BandState) -> list:
    """Per curve, the cap on its spacing where it comes close to another curve, a
    part of itself, a kept interface or the boundary (None: nowhere); see
    :mod:`.closeapproach`."""
    walls, kept = band_walls(state.mesh, state.first_id)
    return close_approach_caps(state.inputs, state.field, walls, kept)


def _boundary_points(curve, dom: Domain, taken) -> list:
    """The boundary vertices on the curve to rounding, as fixed points ``(s, (x, y))``.

    A curve along the boundary (or through a hole's vertex) goes through these
    vertices: each becomes a curve vertex where it is, so the chain runs along
    the boundary edges between them instead of beside them (issue 17: a
    curve point 1e-15 from such a vertex made a cell of no area).  The curve's
    own ends and the points already fixed are left out.
    """
    s, xy = vertices_on_curve(curve, dom)
    if not len(s):
        return []
    total = float(curve.length)
    gap = _FIXED_GAP * total
    keep = (s > gap) & (s < total - gap)  # a closed curve's start is a point already
    if len(taken):
        keep &= np.min(np.abs(s[:, None] - np.asarray(taken)[None, :]), axis=1) > gap
    return [(float(a), (float(p[0]), float(p[1]))) for a, p in zip(s[keep], xy[keep], strict=True)]


# Boundary vertices on the curve closer than this (relative to its length) to
# an end of it or to a point already fixed are that point (_boundary_points).
_FIXED_GAP = 1e-12


class _WithFixedPoints:
    """A curve whose corners, for the placement, include extra fixed points
    (its junctions with kept interfaces and the call's other curves): each
    piece between them is placed and equidistributed on its own, so each
    fixed point is a vertex."""

    def __init__(self, curve, fixed_s) -> None:
        self._curve = curve
        s = np.concatenate([np.asarray(curve.corner_s, dtype=float), fixed_s])
        if curve.closed:
            s = s[s < curve.length]  # the end is the start again
        self.corner_s = np.unique(s)

    def __getattr__(self, name):
        return getattr(self._curve, name)


def remove(state: BandState) -> None:
    """Removal of the band's vertices too near a curve (see :func:`.remove.remove_near_curves`)."""
    opt = state.options
    curves = [run_.curve for run_ in state.curves]
    state.removed = remove_near_curves(
        state.mesh,
        state.n_input,
        curves,
        state.field,
        opt.removal_factor,
        opt.length_scale_factor,
        caps=[run_.close_cap for run_ in state.curves],
    )


def insert(state: BandState) -> None:
    """Each placed point becomes a vertex (split a cell or an edge, or reuse a vertex).

    Where a curve crosses a kept interface, the kept edge is split at the
    crossing point first, so that the point is one vertex of both exactly
    (the insertion then finds it there).  A junction of two curves of the
    call is one vertex the same way: both place exactly the junction's
    point, and the second insertion finds the first one's vertex there.
    """
    for k in range(len(state.curves)):
        for _, (x, y) in state.crossings[k] if k < len(state.crossings) else []:
            v = _split_kept_at(state.mesh, x, y)
            if v >= 0:  # the crossing is a kept vertex to rounding: that vertex, exactly
                pts = state.curves[k].points
                pts[(pts[:, 0] == x) & (pts[:, 1] == y)] = (state.mesh.px[v], state.mesh.py[v])
    for k, run_ in enumerate(state.curves):
        pts = run_.points
        ls = state.field(pts)
        if run_.spacing is not None:  # points closer than LS: tolerances of their spacing
            ls = np.minimum(ls, run_.spacing)
        run_.chain = insert_curve_points(state.mesh, pts, ls, closed=run_.curve.closed)
        check_chain(run_.chain, pts, ls, closed=run_.curve.closed, curve=k)  # not all on 1 vertex


def _refuse_overlap(state: BandState, k: int, chain) -> None:
    """A chain edge of curve ``k`` that is already an edge of another interface
    (a kept one, or a curve of this call recovered before it) would merge the
    two (curve points put on the other's vertices by the insertion's reuse
    tolerance, where they run close or cross at a small angle): a clear error,
    never a silent merge."""
    mesh, own = state.mesh, state.first_id + k
    for a, b in zip(chain[:-1], chain[1:], strict=True):
        e = mesh.find_edge(a, b)
        if e < 0:
            e = mesh.find_edge(b, a)
        if e >= 0 and mesh.cons[e] & CURVE and 0 <= mesh.ecurve[e] != own:
            _raise_overlap(state, k, int(mesh.ecurve[e]), a, b)


def _raise_overlap(state: BandState, k: int, other: int, a: int, b: int) -> None:
    (ax, ay), (bx, by) = state.mesh.point(a), state.mesh.point(b)
    kept = other < state.first_id
    what = f"the kept interface {other}" if kept else f"curve {other - state.first_id}"
    msg = (
        f"curve {k} runs along {what} from ({ax:.10g}, {ay:.10g}) to ({bx:.10g}, {by:.10g}): "
        f"its points there were put on {what}'s vertices (closer than 0.05 length scale); "
        f"move the curve away from it or make it cross it at a clear angle"
    )
    raise InvalidCurveError(msg)


def _check_own_edges(state: BandState) -> None:
    """Every chain edge still carries its own curve's id: a later chain that
    ran along it (through vertices on its segment) would have taken it over."""
    mesh = state.mesh
    for k, run_ in enumerate(state.curves):
        own = state.first_id + k
        for a, b in zip(run_.chain[:-1], run_.chain[1:], strict=True):
            e = mesh.edge_between(a, b)
            if e >= 0 and mesh.ecurve[e] != own:
                _raise_overlap(state, int(mesh.ecurve[e]) - state.first_id, own, a, b)


# A crossing point within this many ulps of the coordinates' magnitude of a kept
# edge is on it (the crossing is exact, rounded once).
_ON_KEPT_ULPS = 64.0
# ... and within this many of a kept vertex is that vertex (which then lies on the
# new curve within the checker's 16 ulps).
_AT_KEPT_ULPS = 8.0


def _split_kept_at(mesh: TriMesh, x: float, y: float) -> int:
    """Split the kept interface edge through the crossing point (x, y) there
    (through the kernel: its halves keep the marks and the curve id).  Nothing
    to do when a vertex is there already or no kept edge passes (the point is
    then inserted like any other).  Returns the kept edge's end vertex the
    point is at to rounding (the crossing is that vertex), else -1."""
    t, kind, i = mesh.locate(x, y)
    if t < 0 or kind == 2:
        return -1
    best, dist = -1, 0.0
    for e in [3 * t + i] if kind == 1 else [3 * t, 3 * t + 1, 3 * t + 2]:
        if not mesh.cons[e] & CURVE or mesh.cons[e] & RIM:
            continue
        a, b = mesh.edge_vertices(e)
        ax, ay, bx, by = mesh.px[a], mesh.py[a], mesh.px[b], mesh.py[b]
        d = abs((bx - ax) * (y - ay) - (by - ay) * (x - ax)) / math.hypot(bx - ax, by - ay)
        if best < 0 or d < dist:
            best, dist = e, d
    scale = max(abs(x), abs(y), 1e-300)
    if best < 0 or dist > _ON_KEPT_ULPS * 2.0**-52 * scale:
        return -1
    a, b = mesh.edge_vertices(best)
    on = _AT_KEPT_ULPS * 2.0**-52 * scale
    for v in (a, b):
        if math.hypot(mesh.px[v] - x, mesh.py[v] - y) <= on:
            return v  # at an end of the edge to rounding: that vertex is the point (issue 17)
    apexes = [mesh.tv[best]] + ([mesh.tv[mesh.twin[best]]] if mesh.twin[best] >= 0 else [])
    for k, c in enumerate(apexes):  # the new cells must be strictly counter-clockwise
        u, w = (a, b) if k == 0 else (b, a)
        if orient2d(mesh.px[c], mesh.py[c], mesh.px[u], mesh.py[u], x, y) <= 0:
            return -1
        if orient2d(mesh.px[c], mesh.py[c], x, y, mesh.px[w], mesh.py[w]) <= 0:
            return -1
    flags = V_INSERTED | V_CURVE | (V_BOUNDARY if mesh.cons[best] & BOUNDARY else 0)
    mesh.split_edge(best, mesh.add_point(x, y, flags))
    return -1


def recover(state: BandState) -> None:
    """Flips until each pair of consecutive curve vertices is joined by an edge."""
    for k, run_ in enumerate(state.curves):
        _refuse_overlap(state, k, run_.chain)  # against kept edges (and chains recovered)
    for k, run_ in enumerate(state.curves):
        if k:
            _refuse_overlap(state, k, run_.chain)
        try:
            run_.chain = recover_chain(state.mesh, run_.chain, curve_id=state.first_id + k)
        except CurveInsertError as exc:
            _refuse_kept_crossed(state, k, exc)
            raise
    if len(state.curves) > 1:
        _check_own_edges(state)


def _refuse_kept_crossed(state: BandState, k: int, exc: CurveInsertError) -> None:
    """Recovery met a kept interface edge across a new curve segment: the curve
    runs closer to that interface than its point spacing (or touches it at a
    shallow angle) -- the caller's to fix, said as such."""
    mesh, e = state.mesh, getattr(exc, "crossed_edge", -1)
    if type(exc) is not CurveInsertError or e < 0 or not mesh.cons[e] & CURVE:
        return
    cid = int(mesh.ecurve[e])
    if not 0 <= cid < state.first_id:
        return
    msg = (
        f"curve {k} comes closer to the kept interface {cid} than its point spacing there, "
        f"without crossing it at a vertex ({exc}): move the curve away from the interface, "
        "make it cross at a clear angle, or use a smaller length_scale_factor"
    )
    raise InvalidCurveError(msg) from None


def swap(state: BandState) -> None:
    """Local Delaunay swaps among the cells the stages so far made."""
    delaunay_swap(state.mesh, modified_triangles(state.mesh))


def smooth(state: BandState) -> None:
    """Optimisation-based smoothing of the free vertices next to the curves."""
    if not state.options.smooth:
        return
    mesh = state.mesh
    todo: list[int] = []
    seen: set[int] = set()
    for run_ in state.curves:
        for v in run_.chain:
            _add_free_neighbours(mesh, v, todo, seen)
    state.moved = list(smooth_vertices(mesh, todo, threshold=_smoothing_threshold(state)))


def refinement(state: BandState) -> None:
    """Circumcentre refinement of the cells below ``min_angle``, seeded by the changed cells."""
    if not state.options.refine:
        return  # refinement off: no quality promise, no warning
    chains = [v for run_ in state.curves for v in run_.chain]
    state.refined.extend(shell_crossings(state.mesh, chains, state.options.min_angle))
    seeds = set(modified_triangles(state.mesh).tolist())
    for v in state.moved:
        seeds.update(state.mesh.star(v))
    _refine_once(state, seeds)
    state.left_over = list(state.unresolved)  # after polishing: ids of live cells


def smooth_left_over(state: BandState) -> None:
    """Smoothing round what the refinement could not fix (only if it left cells).

    It often frees them: the fixed curve vertices are not the only culprits.
    The cells it touches are refined once more by :func:`refine_again`.
    """
    if not (state.left_over and state.options.refine and state.options.smooth):
        return
    mesh = state.mesh
    todo: list[int] = []
    seen: set[int] = set()
    for t in state.left_over:
        if mesh.alive[t]:
            for v in mesh.tri(t):
                _add_free_neighbours(mesh, v, todo, seen)
                if not mesh.vflag[v] & (V_FROZEN | V_CURVE | V_REMOVED):
                    if v not in seen:
                        seen.add(v)
                        todo.append(v)
    moved = smooth_vertices(mesh, todo, threshold=state.options.min_angle)
    state.moved = sorted(set(state.moved) | set(moved))
    again = {t for t in state.left_over if mesh.alive[t]}
    for v in moved:
        again.update(mesh.star(v))
    state.retry = again


def refine_again(state: BandState) -> None:
    """The second refinement, of the cells the second smoothing round touched."""
    if state.retry is None:
        return
    _refine_once(state, state.retry)


@dataclass(frozen=True)
class Stage:
    """One step of a run: its name, its share of the progress bar and its work.

    ``run`` works on a :class:`BandState`; the whole-mesh steps before and
    after the band (checks and eq. 1, cutting the band out, stitching it back)
    have none: :func:`run` does them, around the band stages.
    """

    name: str  # also its key in ``InsertionResult.timings``
    weight: float  # share of a run's time: the progress bar advances by it
    run: Callable[[BandState], None] | None = None


# Each weight is the stage's share of the engine's time in percent: the mean of
# the six shares (40 k, 250 k and 1 M vertices, cubic and circle) printed by
#     python benchmarks/stages.py --sizes 40000 250000 1000000 --reps 5
# (see docs/benchmarks.md, "Architecture round").  The second smoothing and
# refinement round run only where the first refinement left cells too poor,
# which none of those runs did: a token weight.
STAGES: tuple[Stage, ...] = (
    Stage("validation and length scale", 32.4),  # whole mesh: checks, eq. (1), min angles
    Stage("band", 9.4),  # whole mesh: the cells near the curves
    Stage("placement", 9.0, place),  # §3.1: initial placement, equidistribution
    Stage("removal", 10.5, remove),  # §3.3: vertices too near the curve
    Stage("insertion", 3.8, insert),  # §3.3: the curve points as vertices
    Stage("recovery", 4.3, recover),  # §3.3: the curve edges, by flips
    Stage("swapping", 4.0, swap),  # §3.4: local Delaunay swaps
    Stage("smoothing", 13.7, smooth),  # §3.4: optimisation-based smoothing
    Stage("refinement", 2.3, refinement),  # §3.4: circumcentre refinement
    Stage("smoothing again", 0.1, smooth_left_over),  # round what refinement left too poor
    Stage("refinement again", 0.1, refine_again),
    Stage("stitching", 10.6),  # whole mesh: the band back into the rest
)
BAND_STAGES: tuple[Stage, ...] = tuple(s for s in STAGES if s.run is not None)


def progress_table(stages: Sequence[Stage] = STAGES) -> dict[str, float]:
    """The fraction of the run done when each stage starts (the weights, normalised).

    Examples
    --------
    >>> progress_table([Stage("a", 1.0), Stage("b", 3.0)])
    {'a': 0.0, 'b': 0.25}
    """
    total = float(sum(s.weight for s in stages))
    out, done = {}, 0.0
    for s in stages:
        out[s.name] = done / total
        done += s.weight
    return out


_FRACTION = progress_table()


def run(
    points: np.ndarray,
    triangles: np.ndarray,
    curves: Sequence[np.ndarray],
    options: Options | None = None,
    *,
    point_data: dict | None = None,
    cell_data: dict | None = None,
    progress: Progress | None = None,
    keep_stages: bool = False,
    checked: CheckedMesh | None = None,
    interfaces=None,
    constraints=None,
    cracks=None,
) -> InsertionResult:
    """Insert ``curves`` into a planar triangle mesh.

    Parameters
    ----------
    points : (n, 3) or (n, 2) float array
        Mesh points, all in one plane z = const.
    triangles : (m, 3) int array
        Triangles (all CCW or all CW).
    curves : sequence of (k, 2) or (k, 3) arrays
        Control points of each curve.
    options : Options, optional
        Algorithm options (defaults: the paper's choices).
    point_data, cell_data : dict of str to array, optional
        Arrays to carry over to the output.
    progress : callable, optional
        ``progress(fraction, stage)`` as each stage of :data:`STAGES` starts,
        and ``progress(1.0, "done")`` at the end; may raise to abort.
    keep_stages : bool, default: False
        Record the whole mesh after each stage in ``stage_snapshots``.
    checked : CheckedMesh, optional
        ``checked_mesh`` of an earlier result on the *same, unchanged* points
        and triangles: the whole-mesh checks and measures are not repeated
        (the ``ReusedMeshChecks`` statistic says so).  Only the sizes are
        compared; that nothing else changed is the caller's to guarantee.
    interfaces : (k, 3) int array, optional
        The interface record of an earlier run on this mesh (its field data
        ``CurveEdges``: point, point, curve id).  Each pair must still be a
        mesh edge; the edges are kept (never flipped, their vertices never
        removed or moved), and the output's record holds them with their ids.
    constraints : sequence of (k, 2) or (k, 3) arrays, optional
        Polylines whose segments are mesh edges (matched by exact
        coordinates), kept the same way, numbered after the recorded ids.
    cracks : (c,) int array, optional
        The curve ids of ``interfaces`` that are cracks (the field data
        ``CrackIds`` of an earlier run with ``crack=True``): their faces are
        boundary edges, and their coincident points are not refused as a
        crack in the mesh (see :mod:`.crack`).

    Returns
    -------
    InsertionResult

    Raises
    ------
    CurveInsertError
        With a message naming what is wrong with the input.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.linspace(0.0, 1.0, 9)
    >>> X, Y = np.meshgrid(g, g)
    >>> pts = np.column_stack([X.ravel(), Y.ravel()])
    >>> i, j = np.meshgrid(np.arange(8), np.arange(8))
    >>> v = (j * 9 + i).ravel()
    >>> tris = np.concatenate([np.column_stack([v, v + 1, v + 10]),
    ...                        np.column_stack([v, v + 10, v + 9])])
    >>> res = run(pts, tris, [np.array([[0.1, 0.33], [0.9, 0.41]])])
    >>> res.statistics["Inserted"] >= 2
    True
    """
    options = options or Options()
    t0 = time.perf_counter()
    _report(progress, "validation and length scale")
    # Validation, eq. (1), every cell's min angle, the curves: see prepare_run.
    crack_faces = recorded_cracks(interfaces, cracks)
    prepared = prepare_run(
        points, triangles, curves, options, RING_SCHEDULE[0], checked, crack_faces=crack_faces
    )
    keep_interfaces(prepared, interfaces, constraints, cracks=cracks)
    prep = time.perf_counter() - t0
    last_error: Exception | None = None
    for rings in RING_SCHEDULE:
        try:
            state, band, timings, snapshots = _run_stages(
                prepared, options, rings, progress, keep_stages
            )
        except BandTooSmallError as exc:
            last_error = exc
            continue
        timings[STAGES[0].name] = prep
        _report(progress, "stitching")
        t = time.perf_counter()
        result = assemble(
            _stitch_input(prepared, band, state),
            points=np.asarray(points, dtype=np.float64),
            z0=prepared.z0,
            orientation=prepared.measures.orientation,
            point_data=point_data or {},
            cell_data=cell_data or {},
            reused=prepared.reused,
        )
        result.checked_mesh = prepared.mesh
        result.band_vertices = band.vertices  # the input points the band held
        timings["stitching"] = time.perf_counter() - t
        result.timings = dict(timings)
        result.timings["total"] = time.perf_counter() - t0
        result.stage_snapshots = snapshots
        if progress is not None:
            progress(1.0, "done")
        if state.unresolved:  # after the last progress call: a bar is closed by then
            capped = len(state.refined) >= options.max_refinement_points
            msg = quality_message(state.mesh, state.unresolved, options.min_angle, capped)
            warnings.warn(msg, QualityWarning, stacklevel=2)
        return result
    msg = (
        f"the curve could not be inserted even in a band of {RING_SCHEDULE[-1]} rings: {last_error}"
    )
    raise CurveInsertError(msg)


def _report(progress: Progress | None, stage: str) -> None:
    if progress is not None:
        progress(_FRACTION[stage], stage)


def _run_stages(prepared: PreparedRun, options: Options, rings: int, progress, keep_stages):
    """One attempt on a band of ``rings`` rings around the prepared curves.

    Returns ``(state, band, timings, snapshots)``.
    """
    xy, tris, curves = prepared.xy, prepared.tris, prepared.curves
    timings: dict = {}
    snapshots: dict = {}
    t = time.perf_counter()
    _report(progress, "band")
    tube = prepared.tube
    if tube is None or rings != prepared.tube_rings:
        tube = curve_tube(xy, tris, curves, rings)  # the only whole-mesh passes of the band
    crossed = np.unique(np.concatenate([curve_cells(xy, tris, c, tube) for c in curves]))
    band = build_band(xy, tris, crossed, rings, tube, kept=prepared.kept)
    state = _band_state(prepared, band, options)
    timings["band"] = time.perf_counter() - t
    if keep_stages:
        snapshots["initial"] = _snapshot(prepared, band, state)
    for stage in BAND_STAGES:
        _report(progress, stage.name)
        t = time.perf_counter()
        stage.run(state)
        timings[stage.name] = time.perf_counter() - t
        if keep_stages:
            snapshots[stage.name] = _snapshot(prepared, band, state)
    if options.crack:
        _check_crack_star(state)
    return state, band, timings, snapshots


def _check_crack_star(state: BandState) -> None:
    """Every cell at a crack vertex must be a band cell (the opening works on
    those alone): a crack vertex on the band's rim needs a wider band."""
    flags = state.mesh.vflag
    for run_ in state.curves:
        if any(flags[v] & V_FROZEN for v in run_.chain):
            raise BandTooSmallError("a crack vertex is on the rim of the band")


def _band_state(prepared: PreparedRun, band: Band, options: Options) -> BandState:
    """The state the band stages start from: the band's mesh, field and input angles."""
    ls, input_min = prepared.measures.length_scale, prepared.measures.min_angle
    fld = LengthScaleField(
        prepared.xy[band.vertices],
        band.local,
        ls[band.vertices],
        factor=options.length_scale_factor,
    )
    state = BandState(
        mesh=band.mesh,
        field=fld,
        options=options,
        inputs=list(prepared.curves),
        n_input=len(band.vertices),
        input_min_angle=float(input_min[band.cells].min()),
        domain=prepared.domain,
        first_id=prepared.first_id,
        crossings=prepared.crossings,
    )
    return state


def _stitch_input(prepared: PreparedRun, band: Band, state: BandState) -> StitchInput:
    """What :func:`.assemble.assemble` reads of the input, the band and the stages."""
    return StitchInput(
        xy=prepared.xy,
        tris=prepared.tris,
        ls=prepared.measures.length_scale,
        input_min=prepared.measures.min_angle,
        band=band,
        field=state.field,
        curves=state.curves,
        options=state.options,
        sweeps=state.sweeps,
        boundary=prepared.mesh.boundary,
        kept=prepared.kept,
        first_id=prepared.first_id,
        crack_ids=prepared.crack_ids,
        memo=prepared.mesh.memo,
    )


def _snapshot(prepared: PreparedRun, band: Band, state: BandState) -> dict:
    """The whole mesh as it stands after a stage, for pictures (Fig. 3).

    ``points``/``triangles`` is the untouched rest of the mesh plus the band's
    current state (removed points stay in ``points``, unused).
    """
    xy, tris, mesh = prepared.xy, prepared.tris, state.mesh
    pts, tri, _ = mesh.arrays()
    outside = np.ones(len(tris), dtype=bool)
    outside[band.cells] = False
    n = len(xy)
    flags = np.asarray(mesh.vflag)
    on_curve = np.flatnonzero(flags & V_CURVE)
    return {
        "points": np.vstack([xy, pts]),
        "triangles": np.vstack([tris[outside], tri + n]),
        "curve_edges": np.asarray(mesh.constrained_edges(), dtype=np.int64).reshape(-1, 2) + n,
        "removed_points": xy[band.vertices[state.removed]] if state.removed else np.zeros((0, 2)),
        "curve_vertices": pts[on_curve],
        "initial_points": [c.curve.xy(c.s_initial) for c in state.curves],
        "final_points": [c.points.copy() for c in state.curves],
    }


def _add_free_neighbours(mesh: TriMesh, v: int, todo: list, seen: set) -> None:
    for w in mesh.neighbors(v):
        if w in seen or mesh.vflag[w] & (V_FROZEN | V_CURVE | V_REMOVED):
            continue
        seen.add(w)
        todo.append(w)


def _smoothing_threshold(state: BandState) -> float:
    """Smooth only stars worse than both the quality target and the band's
    original quality: vertices whose cells are already as good as the input
    keep their exact position (the paper's small "Smooth" counts), while on a
    poor input mesh everything below the target is still improved."""
    return max(state.options.min_angle, state.input_min_angle)


def _refine_once(state: BandState, seeds):
    res = refine(
        state.mesh,
        sorted(seeds),
        min_angle=state.options.min_angle,
        max_points=max(0, state.options.max_refinement_points - len(state.refined)),
        split_slivers=True,  # curve points kept a hair from the boundary (issue 17)
    )
    state.refined.extend(res.new_vertices)
    if state.input_min_angle > state.options.min_angle:  # keep the input's quality too
        polished = raise_minimum(
            state.mesh,
            state.input_min_angle,
            floor=state.options.min_angle,
            max_points=max(0, state.options.max_refinement_points - len(state.refined)),
        )
        state.refined.extend(polished.new_vertices)
    state.unresolved = _still_bad(state, res.unresolved_triangles)
    return res


def _still_bad(state: BandState, cells) -> list[int]:
    """The live cells below min_angle: of ``cells`` (the refinement's unresolved ones)
    and of those new or with a moved vertex (polishing replaces cells)."""
    mesh, floor = state.mesh, state.options.min_angle
    bad = [t for t in cells if mesh.alive[t] and tri_min_angle(mesh, t) < floor]
    return sorted(set(bad) | {t for t, _ in poor_cells(mesh, floor)})
