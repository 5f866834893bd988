"""The checks before the band: two whole-mesh passes side by side, the tube, error order."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import EXAMPLE1_CUBIC, circle, square_mesh

from pvcurveinsert.core import background, band, pipeline, prepare
from pvcurveinsert.core.background import Job
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import InvalidCurveError, InvalidMeshError
from pvcurveinsert.core.measure import measure_mesh
from pvcurveinsert.core.meshcheck import check_conforming
from pvcurveinsert.core.options import Options

SELF_CROSSING = np.array([[0.2, 0.2], [0.8, 0.8], [0.8, 0.2], [0.2, 0.8]])


@pytest.fixture(scope="module")
def square():
    points, tris = square_mesh("pq30a0.002")
    return points[:, :2].copy(), tris


@pytest.fixture(params=[True, False], ids=["inline", "thread"])
def threaded(request, monkeypatch):
    """Run every test both ways: the conformity check inline and on a thread."""
    monkeypatch.setattr(background, "INLINE_BELOW", 10**12 if request.param else 0)
    monkeypatch.setattr(prepare, "INLINE_BELOW", 10**12 if request.param else 0)
    return not request.param


def test_job_returns_or_raises_in_the_caller():
    assert Job(sorted, [3, 1, 2], inline=False).result() == [1, 2, 3]
    job = Job(int, "not a number", inline=False)
    job.wait()  # waiting does not raise ...
    with pytest.raises(ValueError, match="not a number"):
        job.result()  # ... the result does, in this thread


@pytest.mark.parametrize("flip", [False, True], ids=["ccw", "cw"])
def test_prepare_run_matches_the_sequential_checks(square, threaded, flip):
    xy, tris = square
    tris = tris[:, ::-1].copy() if flip else tris
    run = prepare.prepare_run(xy, tris, [EXAMPLE1_CUBIC], Options(), 3)
    want = tris[:, ::-1] if flip else tris
    assert run.measures.orientation == (-1 if flip else 1)
    assert np.array_equal(run.tris, want)
    assert np.array_equal(prepare.boundary_edges(xy, run.tris), check_conforming(xy, want))
    # The tube's cells are in the orientation of the work triangles.
    assert np.array_equal(run.tube.verts[run.tube.local], run.tris[run.tube.cells])
    assert [c.length for c in run.curves] == [Curve(EXAMPLE1_CUBIC).length]
    # eq. (1) from the area sums and the boundary: the measured angle sums, to rounding
    plain = measure_mesh(xy, tris)
    np.testing.assert_allclose(run.measures.length_scale, plain.length_scale, rtol=1e-13)
    assert np.array_equal(run.measures.min_angle, plain.min_angle)


def test_cell_errors_come_before_topology_errors(square, threaded):
    xy, tris = square
    bad = tris.copy()
    bad[5] = bad[5, ::-1]  # inverted, which also makes its edges non-conforming
    with pytest.raises(InvalidMeshError, match="cell 5 is inverted"):
        prepare.prepare_run(xy, bad, [EXAMPLE1_CUBIC], Options(), 3)
    out_of_range = tris.copy()
    out_of_range[7, 1] = len(xy) + 3  # the conformity thread may fail any way it likes
    with pytest.raises(InvalidMeshError, match="cell 7 refers to point ids"):
        prepare.prepare_run(xy, out_of_range, [EXAMPLE1_CUBIC], Options(), 3)


def test_mesh_errors_come_before_curve_errors(square, threaded):
    xy, tris = square
    doubled = np.vstack([tris, tris[:1]])  # a cell twice: edges used twice on one side
    with pytest.raises(InvalidMeshError, match="same side|non-manifold"):
        prepare.prepare_run(xy, doubled, [SELF_CROSSING], Options(), 3)
    with pytest.raises(InvalidCurveError, match="intersects itself"):
        prepare.prepare_run(xy, tris, [SELF_CROSSING], Options(), 3)


def test_clipped_curve_warns_once_at_the_caller_of_run(square, threaded):
    xy, tris = square
    with pytest.warns(UserWarning, match="leaves the mesh") as rec:
        res = pipeline.run(xy, tris, [[[-0.5, 0.5], [0.5, 0.45]]])
    assert len(rec) == 1 and rec[0].filename == __file__
    assert res.statistics["Inserted"] >= 2


@pytest.mark.parametrize("control", [EXAMPLE1_CUBIC, circle()], ids=["cubic", "circle"])
def test_band_in_the_tube_is_the_whole_mesh_band(square, monkeypatch, control):
    xy, tris = square
    curve = Curve(control)
    tube = band.curve_tube(xy, tris, [curve], 3)
    crossed = band.curve_cells(xy, tris, curve, tube)
    assert np.array_equal(crossed, band.curve_cells(xy, tris, curve))
    b_tube = band.build_band(xy, tris, crossed, 3, tube)
    b_whole = band.build_band(xy, tris, crossed, 3)
    assert np.array_equal(b_tube.cells, b_whole.cells)
    assert np.array_equal(b_tube.vertices, b_whole.vertices)
    assert b_tube.mesh.tv == b_whole.mesh.tv and b_tube.mesh.cons == b_whole.mesh.cons
    # A tube far too narrow (as on a graded mesh): both searches fall back, same band.
    thin = band.curve_tube(xy, tris, [curve], 0)
    monkeypatch.setattr(thin, "near", thin.near & False)
    crossed_thin = band.curve_cells(xy, tris, curve, thin)
    assert np.array_equal(crossed_thin, crossed)
    assert np.array_equal(band.build_band(xy, tris, crossed, 3, thin).cells, b_whole.cells)


def test_wider_bands_find_their_own_tube(square, monkeypatch):
    xy, tris = square
    made = []
    real = pipeline.curve_tube

    def spy(*args):
        made.append(args[-1])
        return real(*args)

    monkeypatch.setattr(pipeline, "curve_tube", spy)
    monkeypatch.setattr(prepare, "curve_tube", spy)
    monkeypatch.setattr(pipeline, "RING_SCHEDULE", (3, 5))
    calls = []
    real_stages = pipeline._run_stages

    def first_fails(*args):
        calls.append(args[2])  # (prepared, options, rings, ...)
        if len(calls) == 1:
            raise pipeline.BandTooSmallError("the test's band is too small")
        return real_stages(*args)

    monkeypatch.setattr(pipeline, "_run_stages", first_fails)
    res = pipeline.run(xy, tris, [EXAMPLE1_CUBIC])
    assert calls == [3, 5] and made == [3, 5]
    assert res.statistics["Inserted"] > 2


@pytest.mark.parametrize("enabled", [True, False])
def test_a_run_leaves_the_cyclic_collector_alone(square, enabled):
    """The library changes no process state; the opt-in of a program pauses the collector."""
    import gc

    from pvcurveinsert.core.pages import batch_process

    xy, tris = square
    seen = []
    real = pipeline.prepare_run

    def spy(*args, **kwargs):
        seen.append(gc.isenabled())
        return real(*args, **kwargs)

    was = gc.isenabled()
    (gc.enable if enabled else gc.disable)()
    try:
        pipeline.prepare_run, saved = spy, pipeline.prepare_run
        try:
            pipeline.run(xy, tris, [EXAMPLE1_CUBIC])
            assert gc.isenabled() == enabled
            with batch_process():
                pipeline.run(xy, tris, [EXAMPLE1_CUBIC])
            assert gc.isenabled() == enabled
            with pytest.raises(InvalidCurveError), batch_process():
                pipeline.run(xy, tris, [SELF_CROSSING])
            assert gc.isenabled() == enabled  # restored after an error too
        finally:
            pipeline.prepare_run = saved
    finally:
        (gc.enable if was else gc.disable)()
    assert seen == [enabled, False, False]


def test_the_domain_is_a_field_of_the_checked_mesh(square):
    """No module-level cache: each checked mesh owns its boundary's domain, and a run
    on another mesh in between changes nothing a later reuse relies on."""
    xy, tris = square
    first = prepare.prepare_run(xy, tris, [EXAMPLE1_CUBIC], Options(), 3)
    assert first.domain is first.mesh.domain
    assert np.array_equal(first.domain.edges, first.mesh.boundary)
    other = prepare.prepare_run(xy[:3], [[0, 1, 2]], [[[0.2, 0.1], [0.8, 0.1]]], Options(), 3)
    assert other.domain is not first.domain and len(other.domain.edges) == 3
    again = prepare.prepare_run(xy, tris, [EXAMPLE1_CUBIC], Options(), 3, checked=first.mesh)
    assert again.domain is first.domain


def test_split_conformity_check_is_the_plain_one(square):
    """The keys and the pass after the sort in large blocks (as on the second core)
    give what the cache-sized blocks give."""
    from pvcurveinsert.core import meshcheck

    xy, tris = square
    keys = meshcheck.edge_keys(tris, len(xy))
    assert np.array_equal(meshcheck.edge_keys(tris, len(xy), chunk=1000), keys)
    got = meshcheck.boundary_from_keys(xy, tris, keys.copy(), chunk=777)
    assert np.array_equal(got, check_conforming(xy, tris))
    doubled = np.vstack([tris, tris[:1]])
    with pytest.raises(InvalidMeshError, match="same side|non-manifold"):
        meshcheck.boundary_from_keys(xy, doubled, meshcheck.edge_keys(doubled, len(xy)), 50)


def test_length_scale_is_the_same_bit_for_bit_in_both_orientations(threaded):
    """On a grid every cell's area is exact either way round, so the area sums --
    added cell by cell, whichever way the corners turn -- and eq. (1) are equal."""
    k = 40
    g = np.linspace(0.0, 1.0, k + 1)
    x, y = np.meshgrid(g, g)
    xy = np.column_stack([x.ravel(), y.ravel()])
    i, j = np.meshgrid(np.arange(k), np.arange(k))
    v = (j * (k + 1) + i).ravel()
    tris = np.concatenate(
        [np.column_stack([v, v + 1, v + k + 2]), np.column_stack([v, v + k + 2, v + k + 1])]
    )
    ccw = prepare.prepare_run(xy, tris, [EXAMPLE1_CUBIC], Options(), 3).measures
    cw = prepare.prepare_run(xy, tris[:, ::-1].copy(), [EXAMPLE1_CUBIC], Options(), 3).measures
    assert np.array_equal(ccw.length_scale, cw.length_scale)
    assert np.array_equal(ccw.min_angle, cw.min_angle)


def test_topology_errors_come_before_a_failing_tube(square, threaded, monkeypatch):
    xy, tris = square

    def broken_tube(*args):
        raise RuntimeError("the tube failed")

    monkeypatch.setattr(prepare, "curve_tube", broken_tube)
    doubled = np.vstack([tris, tris[:1]])
    with pytest.raises(InvalidMeshError, match="same side|non-manifold"):
        prepare.prepare_run(xy, doubled, [EXAMPLE1_CUBIC], Options(), 3)
    with pytest.raises(RuntimeError, match="the tube failed"):
        prepare.prepare_run(xy, tris, [EXAMPLE1_CUBIC], Options(), 3)


# ----------------------------------------------------------------------------- reusing the checks


def _same_result(a, b) -> None:
    """Two results equal in every array and statistic (timings and the reuse flag aside)."""
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    for name in ("point_data", "cell_data", "input_point_data", "input_cell_data"):
        da, db = getattr(a, name), getattr(b, name)
        assert da.keys() == db.keys()
        for key in da:
            np.testing.assert_array_equal(da[key], db[key])
    np.testing.assert_array_equal(a.curve_points, b.curve_points)
    sa = {**a.statistics, "ReusedMeshChecks": 0}
    assert sa == b.statistics


@pytest.mark.parametrize("flip", [False, True], ids=["ccw", "cw"])
def test_a_checked_mesh_gives_what_a_fresh_run_gives_without_the_checks(square, flip, monkeypatch):
    xy, tris = square
    tris = tris[:, ::-1].copy() if flip else tris
    first = pipeline.run(xy, tris, [EXAMPLE1_CUBIC])
    assert first.statistics["ReusedMeshChecks"] == 0
    moved = EXAMPLE1_CUBIC + [0.0, 0.03]
    fresh = pipeline.run(xy, tris, [moved])

    def no_check(*args, **kwargs):
        raise AssertionError("a whole-mesh check ran again")

    for name in ("edge_keys", "measure_mesh", "check_conforming"):
        monkeypatch.setattr(prepare, name, no_check)
    again = pipeline.run(xy, tris, [moved], checked=first.checked_mesh)
    assert again.statistics["ReusedMeshChecks"] == 1
    assert again.checked_mesh is first.checked_mesh
    _same_result(again, fresh)
    twice = pipeline.run(xy, tris, [moved], checked=again.checked_mesh)  # and again
    _same_result(twice, fresh)


def test_a_checked_mesh_of_another_size_is_refused(square):
    xy, tris = square
    checked = pipeline.run(xy, tris, [EXAMPLE1_CUBIC]).checked_mesh
    with pytest.raises(ValueError, match="made from another mesh"):
        pipeline.run(xy, tris[:-1], [EXAMPLE1_CUBIC], checked=checked)


def test_curve_errors_still_come_with_a_checked_mesh(square):
    xy, tris = square
    checked = pipeline.run(xy, tris, [EXAMPLE1_CUBIC]).checked_mesh
    with pytest.raises(InvalidCurveError, match="intersects itself"):
        pipeline.run(xy, tris, [SELF_CROSSING], checked=checked)
    with pytest.raises(InvalidCurveError, match="outside the mesh"):
        pipeline.run(xy, tris, [[[2.0, 2.0], [3.0, 2.5]]], checked=checked)


def test_the_checked_arrays_are_read_only_but_the_callers_are_not_touched(square):
    xy, tris = square
    xy, tris = xy.copy(), tris[:, ::-1].copy()  # clockwise: the engine keeps its own CCW copy
    res = pipeline.run(xy, tris, [EXAMPLE1_CUBIC])
    checked = res.checked_mesh
    assert xy.flags.writeable and tris.flags.writeable  # the caller's arrays as they were
    for a in (checked.tris, checked.boundary, checked.measures.min_angle):
        assert not a.flags.writeable
    assert not checked.measures.length_scale.flags.writeable
    # what the result hands out of them cannot change the checks behind the caller's back
    with pytest.raises(ValueError, match="read-only"):
        res.input_cell_data["MinAngle"][0] = 0.0
    ccw_tris = tris[:, ::-1].copy()  # counter-clockwise: the engine works on the caller's array
    ccw = pipeline.run(xy, ccw_tris, [EXAMPLE1_CUBIC]).checked_mesh
    assert ccw.tris is ccw_tris and ccw_tris.flags.writeable
