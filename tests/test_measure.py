"""The whole-mesh passes: the chunked cell pass, the band's tube search, the stitching runs,
and the PyVista front door's shallow output."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from shapes import EXAMPLE1_CUBIC, circle, square_mesh

from pvcurveinsert.core import assemble, band, measure
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import InvalidCurveError, InvalidMeshError
from pvcurveinsert.core.lengthscale import corner_angles, vertex_length_scale
from pvcurveinsert.core.meshcheck import check_triangles, planar_coordinates
from pvcurveinsert.core.quality import min_angles, triangle_angles


@pytest.fixture(scope="module")
def square():
    points, tris = square_mesh("pq30a0.002")
    return points[:, :2], tris


@pytest.fixture
def small_chunks(monkeypatch):
    """Chunks of 7 cells, so that every test crosses many chunk boundaries."""
    monkeypatch.setattr(measure, "CHUNK", 7)
    monkeypatch.setattr(band, "CHUNK", 7)


def _reference_ls(xy, tris):
    """Eq. (1) written out plainly: sqrt(4 sum(A/3) / sum(theta))."""
    ang = corner_angles(xy, tris)
    u, v = xy[tris[:, 1]] - xy[tris[:, 0]], xy[tris[:, 2]] - xy[tris[:, 0]]
    area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    a_sum = np.bincount(tris.ravel(), np.repeat(area / 3.0, 3), len(xy))
    t_sum = np.bincount(tris.ravel(), ang.ravel(), len(xy))
    return np.sqrt(4.0 * a_sum / t_sum)


@pytest.mark.parametrize("fast_at", [True, False])
def test_measures_agree_with_the_plain_formulas(square, small_chunks, monkeypatch, fast_at):
    monkeypatch.setattr(measure, "_FAST_UFUNC_AT", fast_at)  # numpy >= 1.25 and older
    xy, tris = square
    m = measure.measure_mesh(xy, tris)
    assert m.orientation == 1
    np.testing.assert_allclose(m.length_scale, _reference_ls(xy, tris), rtol=1e-13)
    np.testing.assert_allclose(m.min_angle, triangle_angles(xy, tris).min(axis=1), atol=1e-10)
    assert np.array_equal(m.min_angle, min_angles(xy, tris))  # the same computation
    # subsets of vertices: the same sums, bit for bit
    want = np.arange(0, len(xy), 5)
    assert np.array_equal(vertex_length_scale(xy, tris, want), m.length_scale[want])
    assert np.array_equal(vertex_length_scale(xy, tris), m.length_scale)


def test_clockwise_mesh_gives_the_same_measures(square, small_chunks):
    xy, tris = square
    ccw, cw = measure.measure_mesh(xy, tris), measure.measure_mesh(xy, tris[:, ::-1])
    assert (ccw.orientation, cw.orientation) == (1, -1)
    # (the same values up to rounding: the determinant pivots on another corner)
    np.testing.assert_allclose(ccw.min_angle, cw.min_angle, rtol=1e-13)
    np.testing.assert_allclose(ccw.length_scale, cw.length_scale, rtol=1e-13)


def test_equilateral_length_scale_and_unused_vertex():
    h = math.sqrt(3) / 2
    pts = np.array([[0.0, 0], [1, 0], [0.5, h], [5.0, 5.0]])  # vertex 3 is in no cell
    m = measure.measure_mesh(pts, [[0, 1, 2]])
    assert m.length_scale[:3] == pytest.approx([math.sqrt(math.sqrt(3) / math.pi)] * 3)
    assert np.isnan(m.length_scale[3])
    assert m.min_angle == pytest.approx([60.0])


def test_uncertain_orientation_is_decided_exactly():
    # Nearly collinear: the floating-point filter cannot tell, the exact test can.
    eps = 2.0**-50
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.5 + eps], [3.0, 0.0]])
    assert check_triangles(pts, np.array([[0, 1, 2], [0, 3, 1]])) == 1
    assert check_triangles(pts, np.array([[0, 2, 1], [0, 1, 3]])) == -1
    flat = np.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.5], [3.0, 0.0]])
    with pytest.raises(InvalidMeshError, match=r"cell 1 has zero area \(points \[0, 1, 2\]"):
        check_triangles(flat, np.array([[0, 3, 1], [0, 1, 2]]))


@pytest.mark.parametrize(
    ("tris", "match"),
    [
        ([[0, 1, 2], [1, 3, 9]], r"cell 1 refers to point ids \[1, 3, 9\] outside 0\.\.3"),
        ([[0, 1, 2], [-1, 3, 2]], r"cell 1 refers to point ids \[-1, 3, 2\]"),
        ([[0, 1, 2], [1, 3, 3]], r"cell 1 repeats a point: \[1, 3, 3\]"),
        ([[0, 1, 2], [1, 2, 3]], r"cell 1 is inverted: its orientation differs from 1 of the 2"),
        ([[0, 1], [1, 2]], r"triangles must be an \(m, 3\) array, got shape \(2, 2\)"),
        (np.zeros((0, 3), int), "the mesh is empty"),
    ],
)
def test_bad_cells_are_named(tris, match, small_chunks):
    pts = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]])
    with pytest.raises(InvalidMeshError, match=match):
        measure.measure_mesh(pts, np.asarray(tris))


def test_degenerate_cells_measure_silently():
    pts = np.array([[0, 0], [1, 0], [2, 0], [0, 0], [0, 0]], dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        low = measure.smallest_angles(pts, np.array([[0, 1, 2], [0, 1, 3], [0, 3, 4]]))
    assert low.tolist() == [0.0, 0.0, 0.0]


def test_planar_coordinates_checks_with_two_reductions():
    pts = np.array([[0.0, 0, 2], [1, 0, 2], [0, 1, 2]])
    xy, z0 = planar_coordinates(pts)
    assert z0 == 2.0 and xy.shape == (3, 2)
    bad = pts.copy()
    bad[2, 1] = np.nan
    with pytest.raises(InvalidMeshError, match=r"point 2 has a non-finite coordinate"):
        planar_coordinates(bad)
    bad = pts.copy()
    bad[1, 2] = 2.5
    with pytest.raises(InvalidMeshError, match="not planar in z: point 1 has z = 2.5"):
        planar_coordinates(bad)


# ------------------------------------------------------------------------ band


@pytest.mark.parametrize("control", [EXAMPLE1_CUBIC, circle()])
def test_tube_search_matches_a_whole_mesh_search(square, small_chunks, monkeypatch, control):
    xy, tris = square
    curve = Curve(control)
    crossed = band.curve_cells(xy, tris, curve)
    everywhere = np.arange(len(tris))  # the same sampling, searched in the whole mesh
    whole = band._locate_crossed(xy, tris, everywhere, curve, raise_outside=True)
    assert np.array_equal(crossed, whole) and len(crossed) > 10
    # A far too narrow first tube must widen to the same answer.
    monkeypatch.setattr(band, "_typical_edge", lambda xy, m: 1e-4)
    assert np.array_equal(band.curve_cells(xy, tris, curve), crossed)


def test_band_grows_exactly_like_whole_mesh_rings(square, small_chunks, monkeypatch):
    xy, tris = square
    crossed = band.curve_cells(xy, tris, Curve(EXAMPLE1_CUBIC))
    for rings in (1, 3, 8):
        seed = np.zeros(len(tris), dtype=bool)
        seed[crossed] = True
        whole = band.grow_rings(tris, seed, len(xy), rings)
        b = band.build_band(xy, tris, crossed, rings)
        assert np.array_equal(b.cells, np.flatnonzero(whole))
    monkeypatch.setattr(band, "_longest_edge", lambda xy, t: 1e-9)  # forces widening
    again = band.build_band(xy, tris, crossed, 8)
    assert np.array_equal(again.cells, b.cells)
    assert again.mesh.cons == b.mesh.cons and again.mesh.vflag == b.mesh.vflag


def test_curve_outside_the_mesh_is_refused(square):
    xy, tris = square
    with pytest.raises(InvalidCurveError, match="entirely outside"):
        band.curve_cells(xy, tris, Curve([[2.0, 2.0], [3.0, 2.5]]))
    with pytest.raises(InvalidCurveError, match=r"leaves the mesh: the point \(1\.0"):
        band.curve_cells(xy, tris, Curve([[0.5, 0.5], [1.1, 0.5]]))


# --------------------------------------------------------------------- stitching


@pytest.mark.parametrize("extra", [0, 2, 7, 12])
def test_slots_keep_every_kept_row_at_its_index_unless_it_must_move(extra):
    rng = np.random.default_rng(3)
    n = 50
    drop = np.array([0, 1, 7, 8, 9, 30, 47, 49])
    keep = np.ones(n, dtype=bool)
    keep[drop] = False
    slots = assemble.Slots(n, drop, extra)
    assert slots.n_out == n - len(drop) + extra
    vals = rng.random((n, 3))
    out = slots.take(vals)
    ids = slots.original_ids()
    # every output row is a kept input row (by its original id) or a new one
    assert sorted(ids[ids >= 0].tolist()) == np.flatnonzero(keep).tolist()
    assert np.array_equal(np.sort(np.flatnonzero(ids < 0)), np.sort(slots.new))
    assert len(slots.new) == extra
    assert np.array_equal(out[ids >= 0], vals[ids[ids >= 0]])
    # rows move only when fewer rows come than leave, and then only from the end
    stay = np.flatnonzero(keep)
    stay = stay[stay < slots.n_out]
    assert np.array_equal(ids[stay], stay)
    assert (len(slots.movers) > 0) == (extra < len(drop) and extra < len(drop) - 1)
    assert np.array_equal(slots.position(slots.movers), slots.targets)
    assert np.array_equal(ids[slots.position(np.flatnonzero(keep))], np.flatnonzero(keep))


# --------------------------------------------------------------------- front door


def test_pyvista_output_shares_no_memory_with_the_input_and_outlives_the_result(square):
    import gc

    import pyvista as pv

    import pvcurveinsert

    xy, tris = square
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, np.column_stack([xy, 0 * xy[:, 0]]))
    mesh.point_data["p"] = xy[:, 0].copy()
    before = mesh.copy(deep=True)
    out, res = pvcurveinsert.insert_curve(mesh, EXAMPLE1_CUBIC, return_result=True)
    expected = {k: np.array(out.point_data[k]) for k in out.point_data.keys()}
    pts = np.array(out.points)
    del res
    gc.collect()
    junk = [np.full(len(pts) * 3, -7.0) for _ in range(20)]  # reuse any freed memory
    assert np.array_equal(out.points, pts) and junk[0][0] == -7.0
    assert all(np.array_equal(out.point_data[k], v) for k, v in expected.items())
    out.points[:] = 0.0  # writing into the output leaves the input alone
    out.point_data["p"][:] = 0.0
    assert np.array_equal(mesh.points, before.points)
    assert np.array_equal(mesh.point_data["p"], before.point_data["p"])


def _holed_l_shape():
    """An L-shaped domain (a reflex corner of 3 pi / 2) with a square hole, by Triangle."""
    import triangle

    outer = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]
    hole = [[0.3, 0.3], [0.6, 0.3], [0.6, 0.6], [0.3, 0.6]]
    pts = np.array(outer + hole, dtype=float)
    seg = [[i, (i + 1) % 6] for i in range(6)] + [[6 + i, 6 + (i + 1) % 4] for i in range(4)]
    geo = {"vertices": pts, "segments": np.array(seg), "holes": np.array([[0.45, 0.45]])}
    t = triangle.triangulate(geo, "pq30a0.01")
    return t["vertices"], t["triangles"].astype(np.int64)


@pytest.mark.parametrize("fast_at", [True, False])
def test_area_sums_are_the_plain_sums(square, small_chunks, monkeypatch, fast_at):
    monkeypatch.setattr(measure, "_FAST_UFUNC_AT", fast_at)
    xy, tris = square
    m = measure.measure_mesh(xy, tris, length_scale=False, area_sums=True)
    u, v = xy[tris[:, 1]] - xy[tris[:, 0]], xy[tris[:, 2]] - xy[tris[:, 0]]
    area2 = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    np.testing.assert_allclose(m.area_sums, np.bincount(tris.ravel(), np.repeat(area2, 3)))
    assert m.length_scale is None and measure.measure_mesh(xy, tris).area_sums is None


@pytest.mark.parametrize("mesh", ["square", "holed L"])
def test_conforming_length_scale_is_eq1(square, mesh):
    """2 pi inside, the domain's angle (convex, straight, reflex, around a hole) on the
    boundary: the angle sums of eq. (1) without measuring a corner."""
    from pvcurveinsert.core.meshcheck import check_conforming

    xy, tris = square if mesh == "square" else _holed_l_shape()
    xy = np.vstack([xy, [[9.0, 9.0]]])  # a point in no cell
    m = measure.measure_mesh(xy, tris, area_sums=True)
    boundary = check_conforming(xy, tris)
    ls = measure.conforming_length_scale(xy, m.area_sums, boundary)
    np.testing.assert_allclose(ls, m.length_scale, rtol=1e-13)
    assert np.isnan(ls[-1]) and np.isfinite(ls[:-1]).all()
    angles = measure._boundary_angles(xy, boundary)
    expect = 4 * np.pi / 2 + (len(boundary) - 4) * np.pi  # the square's corners, the rest straight
    if mesh == "holed L":  # 5 convex + 1 reflex corner outside, 4 reflex corners of the hole
        expect = 5 * np.pi / 2 + 3 * np.pi / 2 + 4 * 3 * np.pi / 2 + (len(boundary) - 10) * np.pi
    assert angles.sum() == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("n", [1, 511, 512, 1000, 5000])
def test_column_extremes_in_blocks(n):
    from pvcurveinsert.core.meshcheck import _column_extremes

    rng = np.random.default_rng(n)
    pts = rng.normal(size=(n, 3))
    lo, hi = _column_extremes(pts)
    assert np.array_equal(lo, pts.min(axis=0)) and np.array_equal(hi, pts.max(axis=0))
    pts[n // 2, 1] = np.nan  # nan propagates: planar_coordinates relies on it
    assert np.isnan(_column_extremes(pts)[0][1]) and np.isnan(_column_extremes(pts)[1][1])
    lo, hi = _column_extremes(np.asfortranarray(pts[:, :2]))  # not C-contiguous
    assert np.isnan(lo[1]) and lo[0] == pts[:, 0].min()
