"""The stages of the paper in order, on the band of cells near the curve.

``run`` validates the input, computes the length scale (eq. 1), cuts out the
band, runs the stages of §3 on the band's :class:`TriMesh` and stitches the
band back into the untouched rest of the mesh.  If a stage needs room beyond
the band it raises :class:`BandTooSmallError` and the whole insertion is
retried on a wider band (the input is never modified, so a retry is clean).
"""

from __future__ import annotations

import gc
import time
import warnings
from collections.abc import Callable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from .assemble import assemble
from .band import Band, build_band, curve_cells, curve_tube, points_near
from .curve import Curve  # noqa: F401  (type of CurveRun.curve)
from .equidistribute import place_curve_points
from .errors import BandTooSmallError, CurveInsertError, QualityWarning
from .insert import check_chain, insert_curve_points
from .lengthscale import LengthScaleField
from .options import Options
from .pages import ordinary_pages
from .prepare import CheckedMesh, chords_inside, prepare_run
from .quality import tri_min_angle
from .recover import recover_chain
from .refine import refine
from .remove import remove_near_curve
from .result import InsertionResult
from .smooth import smooth_vertices
from .swap import delaunay_swap, modified_triangles
from .trimesh import V_CURVE, V_FROZEN, V_REMOVED, TriMesh

Progress = Callable[[float, str], None]

RING_SCHEDULE = (3, 5, 8, 12)

STAGES = (
    ("length scale", 0.03),
    ("band", 0.10),
    ("placement", 0.20),
    ("removal", 0.35),
    ("insertion", 0.45),
    ("recovery", 0.55),
    ("swapping", 0.65),
    ("smoothing", 0.75),
    ("refinement", 0.85),
    ("stitching", 0.95),
)
_FRACTION = dict(STAGES)


@dataclass
class CurveRun:
    """What the stages record about one curve."""

    curve: Curve
    s_initial: np.ndarray
    s_final: np.ndarray
    sweeps: int
    chain: list = field(default_factory=list)


@dataclass
class Context:
    """Everything the stages share for one attempt on one band."""

    xy: np.ndarray
    tris: np.ndarray
    ls: np.ndarray  # eq. (1) at every input point, unscaled
    input_min: np.ndarray  # every input cell's smallest angle
    options: Options
    band: Band
    field: LengthScaleField
    curves: list  # CurveRun per curve, filled by the placement
    inputs: list = field(default_factory=list)  # the Curve (or SubCurve) objects to insert
    removed: list = field(default_factory=list)
    moved: list = field(default_factory=list)
    refined: list = field(default_factory=list)
    unresolved: list = field(default_factory=list)
    sweeps: int = 0
    timings: dict = field(default_factory=dict)
    snapshots: dict = field(default_factory=dict)
    band_local_tris: np.ndarray | None = None
    band_min_angle: float | None = None

    @property
    def mesh(self) -> TriMesh:
        return self.band.mesh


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
        ``progress(fraction, stage)`` between stages; may raise to abort.
    keep_stages : bool, default: False
        Record the whole mesh after each stage in ``stage_snapshots``.
    checked : CheckedMesh, optional
        ``checked_mesh`` of an earlier result on the *same, unchanged* points
        and triangles: the whole-mesh checks and measures are not repeated
        (the ``ReusedMeshChecks`` statistic says so).  Only the sizes are
        compared; that nothing else changed is the caller's to guarantee.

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
    with _cyclic_gc_paused(), ordinary_pages():  # see .pages: huge pages stall here
        data = (point_data, cell_data)
        return _run(points, triangles, curves, options, data, progress, keep_stages, checked)


@contextmanager
def _cyclic_gc_paused():
    """Pause Python's cyclic garbage collector for the call.

    The band surgery allocates many small lists and tuples; none of them form
    reference cycles, but each allocation burst triggers a collection that
    walks every tracked object of the process (about a tenth of the run at
    1 M vertices).  Reference counting still frees everything at once; the
    collector resumes, as it was, when the call returns or raises.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _run(points, triangles, curves, options, data, progress, keep_stages, checked):
    point_data, cell_data = data
    options = options or Options()
    t0 = time.perf_counter()
    _report(progress, "length scale")
    # Validation, eq. (1), every cell's min angle, the curves: see prepare_run.
    prepared = prepare_run(points, triangles, curves, options, RING_SCHEDULE[0], checked)
    prep = time.perf_counter() - t0
    last_error: Exception | None = None
    for rings in RING_SCHEDULE:
        try:
            ctx = _run_stages(prepared, options, rings, progress, keep_stages)
        except BandTooSmallError as exc:
            last_error = exc
            continue
        ctx.timings["validation and length scale"] = prep
        _report(progress, "stitching")
        t = time.perf_counter()
        result = assemble(
            ctx,
            points=np.asarray(points, dtype=np.float64),
            z0=prepared.z0,
            orientation=prepared.measures.orientation,
            point_data=point_data or {},
            cell_data=cell_data or {},
            reused=prepared.reused,
        )
        result.checked_mesh = prepared.mesh
        result.band_vertices = ctx.band.vertices  # the input points the band held
        ctx.timings["stitching"] = time.perf_counter() - t
        result.timings = dict(ctx.timings)
        result.timings["total"] = time.perf_counter() - t0
        result.stage_snapshots = ctx.snapshots
        if ctx.unresolved:
            worst = min(tri_min_angle(ctx.mesh, t) for t in ctx.unresolved)
            msg = (
                f"{len(ctx.unresolved)} cell(s) near the curve stay below min_angle="
                f"{options.min_angle:g} degrees (smallest angle now {worst:.2f}); the curve's own "
                "geometry (sharp corners, features smaller than the mesh) prevents better"
            )
            warnings.warn(msg, QualityWarning, stacklevel=3)
        if progress is not None:
            progress(1.0, "done")
        return result
    msg = (
        f"the curve could not be inserted even in a band of {RING_SCHEDULE[-1]} rings: {last_error}"
    )
    raise CurveInsertError(msg)


def _report(progress: Progress | None, stage: str) -> None:
    if progress is not None:
        progress(_FRACTION.get(stage, 0.0), stage)


def _run_stages(prepared, options, rings, progress, keep_stages) -> Context:
    """One attempt on a band of ``rings`` rings around the prepared curves."""
    xy, tris, curves = prepared.xy, prepared.tris, prepared.curves
    ls, input_min = prepared.measures.length_scale, prepared.measures.min_angle
    timings: dict = {}
    t = time.perf_counter()
    _report(progress, "band")
    tube = prepared.tube
    if tube is None or rings != prepared.tube_rings:
        tube = curve_tube(xy, tris, curves, rings)  # the only whole-mesh passes of the band
    crossed = np.unique(np.concatenate([curve_cells(xy, tris, c, tube) for c in curves]))
    band = build_band(xy, tris, crossed, rings, tube)
    local = band.local
    fld = LengthScaleField(
        xy[band.vertices], local, ls[band.vertices], factor=options.length_scale_factor
    )
    timings["band"] = time.perf_counter() - t
    ctx = Context(
        xy=xy,
        tris=tris,
        ls=ls,
        input_min=input_min,
        options=options,
        band=band,
        field=fld,
        curves=[],
        inputs=list(curves),
        timings=timings,
        band_local_tris=local,
    )
    stages = (
        ("placement", _place),
        ("removal", _remove),
        ("insertion", _insert),
        ("recovery", _recover),
        ("swapping", _swap),
        ("smoothing", _smooth),
        ("refinement", _refine),
    )
    if keep_stages:
        ctx.snapshots["initial"] = _snapshot(ctx)
    for name, stage in stages:
        _report(progress, name)
        t = time.perf_counter()
        stage(ctx)
        timings[name] = time.perf_counter() - t
        if keep_stages:
            ctx.snapshots[name] = _snapshot(ctx)
    return ctx


def _snapshot(ctx: Context) -> dict:
    """The whole mesh as it stands after a stage, for pictures (Fig. 3).

    ``points``/``triangles`` is the untouched rest of the mesh plus the band's
    current state (removed points stay in ``points``, unused).
    """
    mesh = ctx.mesh
    pts, tri, _ = mesh.arrays()
    outside = np.ones(len(ctx.tris), dtype=bool)
    outside[ctx.band.cells] = False
    n = len(ctx.xy)
    flags = np.asarray(mesh.vflag)
    on_curve = np.flatnonzero(flags & V_CURVE)
    return {
        "points": np.vstack([ctx.xy, pts]),
        "triangles": np.vstack([ctx.tris[outside], tri + n]),
        "curve_edges": np.asarray(mesh.constrained_edges(), dtype=np.int64).reshape(-1, 2) + n,
        "removed_points": ctx.xy[ctx.band.vertices[ctx.removed]]
        if ctx.removed
        else np.zeros((0, 2)),
        "curve_vertices": pts[on_curve],
        "initial_points": [c.curve.xy(c.s_initial) for c in ctx.curves],
        "final_points": [c.curve.xy(c.s_final) for c in ctx.curves],
    }


def _place(ctx: Context) -> None:
    opt = ctx.options
    for c in ctx.inputs:
        placed = place_curve_points(
            c,
            ctx.field,
            method=opt.equidistribution,
            tol=opt.equidistribution_tolerance,
            max_sweeps=opt.max_sweeps,
        )
        # Extra points where a chord would cut through a hole or a concave corner.
        s0, s1 = chords_inside(c, placed.s_initial, placed.s_final, ctx.xy, ctx.tris)
        ctx.curves.append(CurveRun(c, s0, s1, placed.sweeps))
        ctx.sweeps += int(placed.sweeps)


def _remove(ctx: Context) -> None:
    mesh = ctx.mesh
    nbv = len(ctx.band.vertices)
    cand = np.flatnonzero((np.asarray(mesh.vflag[:nbv]) & V_FROZEN) == 0)
    if not len(cand) or ctx.options.removal_factor == 0:
        return
    pts = np.column_stack([np.asarray(mesh.px[:nbv])[cand], np.asarray(mesh.py[:nbv])[cand]])
    # No limit exceeds removal_factor * the band's largest length scale (the
    # field interpolates its vertex values): farther candidates stay whatever
    # their limit, so the field is evaluated only for the near ones.
    reach = ctx.options.removal_factor * ctx.options.length_scale_factor
    reach *= float(np.nanmax(ctx.ls[ctx.band.vertices])) * (1.0 + 1e-9)
    dist = np.full(len(cand), np.inf)
    limit = np.zeros(len(cand))
    for run_ in ctx.curves:
        # Samples h apart along the curve are within h / 2 of each of its
        # points: a candidate within reach of the curve is within reach + h / 2
        # of a sample, and only those need their exact distance (the others
        # stay farther than any limit, with or without it).
        h = max(reach, run_.curve.length / 65536.0)
        _, samples = run_.curve.polyline(h)
        maybe = np.flatnonzero(points_near(pts, samples, 1.01 * (reach + 0.5 * h)))
        s, d = run_.curve.closest(pts[maybe])
        closer = d < dist[maybe]
        dist[maybe[closer]] = d[closer]
        limit[maybe[closer]] = 0.0
        near = closer & (d < reach)
        limit[maybe[near]] = ctx.options.removal_factor * ctx.field(run_.curve.xy(s[near]))
    ctx.removed = list(remove_near_curve(mesh, cand.tolist(), dist, limit))


def _insert(ctx: Context) -> None:
    for k, run_ in enumerate(ctx.curves):
        pts = run_.curve.xy(run_.s_final)
        ls = ctx.field(pts)
        run_.chain = insert_curve_points(ctx.mesh, pts, ls, closed=run_.curve.closed)
        check_chain(run_.chain, pts, ls, closed=run_.curve.closed, curve=k)  # not all on 1 vertex


def _recover(ctx: Context) -> None:
    for k, run_ in enumerate(ctx.curves):
        run_.chain = recover_chain(ctx.mesh, run_.chain, curve_id=k)


def _swap(ctx: Context) -> None:
    delaunay_swap(ctx.mesh, modified_triangles(ctx.mesh))


def _smooth(ctx: Context) -> None:
    if not ctx.options.smooth:
        return
    mesh = ctx.mesh
    todo: list[int] = []
    seen: set[int] = set()
    for run_ in ctx.curves:
        for v in run_.chain:
            _add_free_neighbours(mesh, v, todo, seen)
    ctx.moved = list(smooth_vertices(mesh, todo, threshold=_smoothing_threshold(ctx)))


def _add_free_neighbours(mesh: TriMesh, v: int, todo: list, seen: set) -> None:
    for w in mesh.neighbors(v):
        if w in seen or mesh.vflag[w] & (V_FROZEN | V_CURVE | V_REMOVED):
            continue
        seen.add(w)
        todo.append(w)


def _smoothing_threshold(ctx: Context) -> float:
    """Smooth only stars worse than both the quality target and the band's
    original quality: vertices whose cells are already as good as the input
    keep their exact position (the paper's small "Smooth" counts), while on a
    poor input mesh everything below the target is still improved."""
    if ctx.band_min_angle is None:  # from the whole-mesh pass: no new pass over the band
        ctx.band_min_angle = float(ctx.input_min[ctx.band.cells].min())
    return max(ctx.options.min_angle, ctx.band_min_angle)


def _refine(ctx: Context) -> None:
    mesh = ctx.mesh
    if not ctx.options.refine:
        return  # refinement off: no quality promise, no warning
    seeds = set(modified_triangles(mesh).tolist())
    for v in ctx.moved:
        seeds.update(mesh.star(v))
    res = _refine_once(ctx, seeds)
    if res.unresolved_triangles and ctx.options.smooth:
        # One more round: smoothing around what refinement could not fix
        # often frees it (the fixed curve vertices are not the only culprits).
        todo: list[int] = []
        seen: set[int] = set()
        for t in res.unresolved_triangles:
            if mesh.alive[t]:
                for v in mesh.tri(t):
                    _add_free_neighbours(mesh, v, todo, seen)
                    if not mesh.vflag[v] & (V_FROZEN | V_CURVE | V_REMOVED):
                        if v not in seen:
                            seen.add(v)
                            todo.append(v)
        moved = smooth_vertices(mesh, todo, threshold=ctx.options.min_angle)
        ctx.moved = sorted(set(ctx.moved) | set(moved))
        again = {t for t in res.unresolved_triangles if mesh.alive[t]}
        for v in moved:
            again.update(mesh.star(v))
        res = _refine_once(ctx, again)


def _refine_once(ctx: Context, seeds):
    res = refine(
        ctx.mesh,
        sorted(seeds),
        min_angle=ctx.options.min_angle,
        max_points=max(0, ctx.options.max_refinement_points - len(ctx.refined)),
    )
    ctx.refined.extend(res.new_vertices)
    ctx.unresolved = [t for t in res.unresolved_triangles if ctx.mesh.alive[t]]
    return res
