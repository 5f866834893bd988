"""Data transfer: exact overlaps, conservative cell data, dtypes kept."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapes import EXAMPLE1_CUBIC, circle, square_mesh

from pvcurveinsert.core import pipeline
from pvcurveinsert.core.errors import InvalidOptionError
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.overlap import clip_areas, triangle_overlaps
from pvcurveinsert.core.transfer import largest_overlap, overlap_mean


def areas(points, tris):
    p = np.asarray(points)[tris, :2]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def ccw(t):
    t = np.array(t, dtype=float)
    return t if areas(t.reshape(-1, 2), np.array([[0, 1, 2]]))[0] > 0 else t[[0, 2, 1]]


# ------------------------------------------------------------------ clipping


def test_clip_areas_of_known_configurations():
    big = ccw([[0, 0], [4, 0], [0, 4]])
    small = ccw([[0.5, 0.5], [1, 0.5], [0.5, 1]])
    far = ccw([[10, 10], [11, 10], [10, 11]])
    neighbour = ccw([[4, 0], [4, 4], [0, 4]])  # shares the hypotenuse
    flipped = ccw([[0, 2], [2, 0], [2, 2]])  # inside big, on its hypotenuse: area 2
    got = clip_areas(
        np.array([big, small, big, big, big]), np.array([small, big, far, neighbour, flipped])
    )
    assert got[0] == pytest.approx(0.125, abs=1e-15) and got[1] == pytest.approx(0.125, abs=1e-15)
    assert got[2] == 0.0 and got[3] == pytest.approx(0.0, abs=1e-15)
    # big ∩ flipped: the triangle (2,0) (2,2) (0,2) clipped by x + y <= 4: itself, area 2
    assert got[4] == pytest.approx(2.0, abs=1e-14)


def test_clip_areas_make_a_hexagon():
    # two opposite triangles of a star of David: the hexagon, 2/3 of each
    r = 1.0
    up = ccw([[r * np.cos(a), r * np.sin(a)] for a in np.pi / 2 + np.arange(3) * 2 * np.pi / 3])
    down = -up
    tri_area = areas(up, np.array([[0, 1, 2]]))[0]
    assert clip_areas(up[None], down[None])[0] == pytest.approx(2 / 3 * tri_area, rel=1e-13)


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_overlaps_tile_every_triangle(seed):
    # two independent triangulations of the same square: each triangle's
    # overlaps add up to its area, and A∩B equals B∩A
    rng = np.random.default_rng(seed)
    a_pts, a_tris = square_mesh(f"qa{rng.uniform(0.01, 0.1):.4f}", rng.random((5, 2)))
    b_pts, b_tris = square_mesh(f"qa{rng.uniform(0.01, 0.1):.4f}", rng.random((7, 2)))
    ta, tb = a_pts[a_tris, :2], b_pts[b_tris, :2]
    i, j, w = triangle_overlaps(ta, tb)
    np.testing.assert_allclose(np.bincount(i, w, len(ta)), areas(a_pts, a_tris), rtol=1e-12)
    np.testing.assert_allclose(np.bincount(j, w, len(tb)), areas(b_pts, b_tris), rtol=1e-12)
    np.testing.assert_allclose(clip_areas(tb[j], ta[i]), w, rtol=1e-9, atol=1e-15)


def test_overlap_mean_and_largest_overlap():
    vals = np.array([[1.0, 10.0], [3.0, 30.0], [5.0, 50.0]])
    new, old = np.array([0, 0, 1, 1]), np.array([0, 1, 1, 2])
    w = np.array([1.0, 3.0, 2.0, 2.0])
    np.testing.assert_allclose(overlap_mean(vals, new, old, w, 2), [[2.5, 25], [4.0, 40]])
    assert largest_overlap(new, old, w, 2).tolist() == [1, 1]  # tie: the smaller id
    # one value under all of a cell's overlaps: that value to the bit
    third = np.array([0.1, 0.1, 0.7])
    got = overlap_mean(
        third, np.array([0, 0, 0]), np.array([0, 1, 0]), np.array([0.3, 0.3, 0.4]), 1
    )
    assert got[0] == 0.1


def test_the_option_is_validated():
    assert Options().cell_data_transfer == "conservative"
    with pytest.raises(InvalidOptionError, match="cell_data_transfer must be one of"):
        Options(cell_data_transfer="nearest")


# ------------------------------------------------------------------ whole insertions


def _run(pts, tris, curves, cell_data, point_data=None, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # quality and clipping notes
        warnings.simplefilter("error", RuntimeWarning)  # numpy's: an empty mean, a 0/0
        return pipeline.run(
            pts, tris, curves, Options(**options), cell_data=cell_data, point_data=point_data
        )


def _sum(res_or_pts, tris, values):
    a = areas(res_or_pts, tris)
    return (values * (a if values.ndim == 1 else a[:, None])).sum(axis=0)


CURVES = {
    "cubic": [EXAMPLE1_CUBIC],
    "circle": [circle(radius=0.25, n=24)],
    "line": [np.array([[0.0, 0.13], [1.0, 0.71]])],
}


@pytest.mark.parametrize("curve", sorted(CURVES))
def test_conservative_transfer_conserves_sums_over_the_band(medium_square, curve):
    pts, tris = medium_square
    rng = np.random.default_rng(3)
    m = len(tris)
    cell_data = {
        "rho": rng.random(m),
        "momentum": rng.normal(size=(m, 2)),
        "rho32": rng.random(m).astype(np.float32),
        "material": rng.integers(0, 4, m).astype(np.int16),
    }
    res = _run(pts, tris, CURVES[curve], cell_data)
    ocid = res.cell_data["OriginalCellId"]
    changed_out = res.cell_data["CellStatus"] == 1
    # the input cells the band changed: gone, or kept with a smoothed vertex
    kept = ocid[~changed_out]
    changed_in = np.ones(m, dtype=bool)
    changed_in[kept] = False
    assert changed_in.sum() > 10
    for name in ("rho", "momentum"):
        before = _sum(pts, tris[changed_in], cell_data[name][changed_in])
        after = _sum(res.points, res.triangles[changed_out], res.cell_data[name][changed_out])
        scale = _sum(pts, tris[changed_in], np.abs(cell_data[name][changed_in]))
        assert np.all(np.abs(after - before) <= 1e-12 * scale), name
        # and outside the band, the input's values to the bit
        assert res.cell_data[name][~changed_out].tobytes() == cell_data[name][kept].tobytes()
    # float32: conserved to its own precision, and still float32
    assert res.cell_data["rho32"].dtype == np.float32
    before = _sum(pts, tris[changed_in], cell_data["rho32"][changed_in].astype(float))
    after = _sum(res.points, res.triangles[changed_out], res.cell_data["rho32"][changed_out])
    assert abs(after - before) <= 1e-6 * abs(before)
    # integers: one of the values the cell overlaps, dtype kept
    assert res.cell_data["material"].dtype == np.int16
    assert set(np.unique(res.cell_data["material"])) <= set(range(4))


def test_parent_transfer_is_not_conservative_but_stays_available(medium_square):
    pts, tris = medium_square
    rho = np.random.default_rng(0).random(len(tris))
    cons = _run(pts, tris, CURVES["circle"], {"rho": rho})
    par = _run(pts, tris, CURVES["circle"], {"rho": rho}, cell_data_transfer="parent")
    total = _sum(pts, tris, rho)
    assert abs(_sum(cons.points, cons.triangles, cons.cell_data["rho"]) - total) < 1e-12 * total
    assert abs(_sum(par.points, par.triangles, par.cell_data["rho"]) - total) > 1e-8 * total
    # the same geometry either way: only the cell data differ
    assert par.points.tobytes() == cons.points.tobytes()


def test_a_two_valued_field_split_by_the_curve_stays_two_valued_on_each_side():
    # a structured mesh whose column of edges at x = 0.5 carries the field's jump;
    # the curve is inserted along it: each side keeps exactly its value
    k = 10
    g = np.linspace(0.0, 1.0, k + 1)
    X, Y = np.meshgrid(g, g)
    pts = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    i, j = np.meshgrid(np.arange(k), np.arange(k))
    v = (j * (k + 1) + i).ravel()
    tris = np.concatenate([np.c_[v, v + 1, v + k + 2], np.c_[v, v + k + 2, v + k + 1]])
    cent = pts[tris, :2].mean(axis=1)
    left = cent[:, 0] < 0.5
    data = {"rho": np.where(left, 1.5, 7.25), "mat": np.where(left, 1, 2).astype(np.int32)}
    for mode in ("conservative", "parent"):
        res = _run(
            pts,
            tris,
            [np.array([[0.5, 0.0], [0.5, 1.0]])],
            data,
            kind="polyline",
            cell_data_transfer=mode,
        )
        c = res.points[res.triangles, :2].mean(axis=1)
        side = c[:, 0] < 0.5
        assert set(res.cell_data["rho"][side].tolist()) == {1.5}, mode
        assert set(res.cell_data["rho"][~side].tolist()) == {7.25}, mode
        assert set(res.cell_data["mat"][side].tolist()) == {1}, mode
        assert set(res.cell_data["mat"][~side].tolist()) == {2}, mode
        # the two sides are the two regions
        assert len(np.unique(res.cell_data["Region"])) == 2
        assert len(np.unique(res.cell_data["Region"][side])) == 1


def test_a_material_of_an_earlier_interface_never_leaks_across_the_new_curve(coarse_square):
    # first run: a circle; its Region is the material. A second curve crossing the
    # circle: every new cell's material is the one of the old region it lies in.
    pts, tris = coarse_square
    first = _run(pts, tris, [circle(radius=0.25, n=24)], {})
    material = first.cell_data["Region"].astype(np.int32) + 10
    second = _run(
        first.points,
        first.triangles,
        [np.array([[0.0, 0.45], [1.0, 0.55]])],
        {"material": material},
        kind="polyline",
    )
    c = second.points[second.triangles, :2].mean(axis=1)
    inside = np.hypot(c[:, 0] - 0.5, c[:, 1] - 0.5)
    inner = material[np.argmin(np.hypot(*(first.points[first.triangles, :2].mean(1) - 0.5).T))]
    got = second.cell_data["material"]
    # well inside and well outside the circle (away from its chords): the right material
    assert (got[inside < 0.22] == inner).all()
    assert (got[inside > 0.28] != inner).all()


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.integers(0, 10_000),
    st.floats(0.1, 0.9),
    st.floats(0.1, 0.9),
    st.floats(-0.8, 0.8),
    st.booleans(),
)
def test_random_insertions_conserve_and_take_overlapped_values(seed, x0, y0, slope, closed):
    rng = np.random.default_rng(seed)
    pts, tris = square_mesh(f"q30a{rng.uniform(0.001, 0.004):.5f}")
    m = len(tris)
    rho = rng.random(m)
    label = rng.integers(0, 1000, m)
    if closed:
        r = min(x0, y0, 1 - x0, 1 - y0, 0.3) * 0.8
        if r < 0.06:
            return
        curves = [circle((x0, y0), r, 18)]
    else:
        curves = [np.array([[0.0, y0], [0.5, y0 + 0.2 * slope], [1.0, y0 + slope * 0.4]])]
    try:
        res = _run(pts, tris, curves, {"rho": rho, "label": label})
    except Exception as exc:  # a refusal must be one of ours, never silent
        from pvcurveinsert.core.errors import CurveInsertError

        assert isinstance(exc, CurveInsertError)
        return
    total = _sum(pts, tris, rho)
    assert abs(_sum(res.points, res.triangles, res.cell_data["rho"]) - total) <= 1e-12 * total
    # every new cell's label is that of an input cell it overlaps
    new = np.flatnonzero(res.cell_data["OriginalCellId"] < 0)
    i, j, w = triangle_overlaps(res.points[res.triangles[new], :2], pts[tris, :2])
    overlapped = set(zip(i.tolist(), label[j].tolist(), strict=True))
    assert all((k, int(v)) in overlapped for k, v in enumerate(res.cell_data["label"][new]))


def test_a_curve_along_an_existing_edge_changes_no_cell_and_no_value():
    k = 10
    g = np.linspace(0.0, 1.0, k + 1)
    X, Y = np.meshgrid(g, g)
    pts = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    i, j = np.meshgrid(np.arange(k), np.arange(k))
    v = (j * (k + 1) + i).ravel()
    tris = np.concatenate([np.c_[v, v + 1, v + k + 2], np.c_[v, v + k + 2, v + k + 1]])
    rho = np.random.default_rng(1).random(len(tris))
    res = _run(
        pts,
        tris,
        [np.array([[0.5, 0.5], [0.6, 0.5]])],
        {"rho": rho},
        kind="polyline",
        length_scale_factor=2.0,
        removal_factor=0.0,
        smooth=False,
        refine=False,
    )
    assert (res.cell_data["CellStatus"] == 0).all()
    assert res.cell_data["rho"].tobytes() == rho.tobytes()
    assert len(res.field_data["CurveEdges"]) == 1
