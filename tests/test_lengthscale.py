"""Length scale: eq. (1) at vertices, the frozen field with eq. (2) and its point locator."""

from __future__ import annotations

import numpy as np
import pytest
import triangle

from pvcurveinsert.core.errors import InvalidMeshError
from pvcurveinsert.core.lengthscale import (
    LengthScaleField,
    TriangleLocator,
    _bucket_lists,
    corner_angles,
    vertex_length_scale,
)

EQUILATERAL_FACTOR = np.sqrt(np.sqrt(3.0) / np.pi)  # 0.74254...


def equilateral_lattice(n: int, m: int, h: float):
    """Rhombus of n x m cells of two equilateral triangles of edge h (all CCW)."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(m + 1), indexing="ij")
    pts = np.c_[((i + 0.5 * j) * h).ravel(), (j * h * np.sqrt(3) / 2).ravel()]
    vid = lambda a, b: a * (m + 1) + b  # noqa: E731
    ci, cj = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    ci, cj = ci.ravel(), cj.ravel()
    t1 = np.c_[vid(ci, cj), vid(ci + 1, cj), vid(ci, cj + 1)]
    t2 = np.c_[vid(ci + 1, cj), vid(ci + 1, cj + 1), vid(ci, cj + 1)]
    return pts, np.vstack([t1, t2])


def l_shape_mesh(max_area: float = 0.002):
    """Triangle quality mesh of an L-shaped (non-convex) domain."""
    v = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2.0]])
    seg = np.c_[np.arange(6), (np.arange(6) + 1) % 6]
    m = triangle.triangulate({"vertices": v, "segments": seg}, f"pq30a{max_area}")
    return m["vertices"], m["triangles"].astype(np.int64)


def test_equilateral_factor_value():
    assert EQUILATERAL_FACTOR == pytest.approx(0.7425, abs=1e-4)


def test_equilateral_mesh_interior_and_straight_boundary():
    h = 0.3
    pts, tris = equilateral_lattice(6, 5, h)
    ls = vertex_length_scale(pts, tris)
    m = 5 + 1
    interior = [a * m + b for a in range(1, 6) for b in range(1, 5)]
    bottom = [a * m for a in range(1, 6)]  # straight boundary, angle sum pi
    np.testing.assert_allclose(ls[interior], EQUILATERAL_FACTOR * h, rtol=1e-13)
    np.testing.assert_allclose(ls[bottom], EQUILATERAL_FACTOR * h, rtol=1e-13)
    # Every vertex of an all-equilateral mesh gets the same value (corners too).
    np.testing.assert_allclose(ls, EQUILATERAL_FACTOR * h, rtol=1e-13)


def test_hand_computed_right_triangles():
    # Unit square split along its diagonal 0-2: vertex 0 has both triangles,
    # areas 1/2 each, angles 45 + 45 degrees.
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    ls = vertex_length_scale(pts, tris)
    assert ls[0] == pytest.approx(np.sqrt(4 * (1 / 3) / (np.pi / 2)))
    assert ls[1] == pytest.approx(np.sqrt(4 * (1 / 6) / (np.pi / 2)))
    np.testing.assert_allclose(np.degrees(corner_angles(pts, tris)), [[45, 90, 45], [45, 45, 90]])


def test_subset_uses_only_the_given_cells():
    pts, tris = l_shape_mesh()
    full = vertex_length_scale(pts, tris)
    rng = np.random.default_rng(0)
    want = rng.choice(len(pts), 40, replace=False)
    np.testing.assert_allclose(vertex_length_scale(pts, tris, want), full[want], rtol=1e-14)
    # The cells of the stars suffice (a band).
    star = np.flatnonzero(np.isin(tris, want).any(axis=1))
    np.testing.assert_allclose(vertex_length_scale(pts, tris[star], want), full[want], rtol=1e-14)
    # Repeats and order are kept.
    np.testing.assert_allclose(vertex_length_scale(pts, tris, [5, 5, 2]), full[[5, 5, 2]])


def test_vertex_in_no_cell_is_nan():
    pts = np.array([[0, 0], [1, 0], [0, 1], [5, 5.0]])
    ls = vertex_length_scale(pts, [[0, 1, 2]])
    assert np.isnan(ls[3]) and np.all(np.isfinite(ls[:3]))


# ------------------------------------------------------------------ field
def test_linear_length_scale_reproduced_exactly_inside():
    pts, tris = l_shape_mesh()
    lin = lambda p: 0.1 + 0.2 * p[:, 0] - 0.03 * p[:, 1]  # noqa: E731
    f = LengthScaleField(pts, tris, lin(pts))
    rng = np.random.default_rng(1)
    q = rng.uniform(0, 2, (5000, 2))
    cell, _ = f.locate(q)
    inside = cell >= 0
    np.testing.assert_allclose(f(q[inside]), lin(q[inside]), atol=1e-14)
    f.factor = 2.5
    np.testing.assert_allclose(f(q[inside]), 2.5 * lin(q[inside]), atol=1e-14)


def brute_locate(pts, tris, q, tol=1e-12):
    a, b, c = pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    out = []
    for x in q:
        l1 = ((x[0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (x[1] - a[:, 1]) * (c[:, 0] - a[:, 0])) / det
        l2 = ((b[:, 0] - a[:, 0]) * (x[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (x[0] - a[:, 0])) / det
        lam = np.c_[1 - l1 - l2, l1, l2]
        out.append((set(np.flatnonzero(lam.min(axis=1) >= -tol).tolist()), lam))
    return out


def test_locate_matches_brute_force():
    pts, tris = l_shape_mesh(0.01)
    f = LengthScaleField(pts, tris, np.ones(len(pts)))
    rng = np.random.default_rng(2)
    q = rng.uniform(-0.1, 2.1, (1500, 2))
    cell, bary = f.locate(q)
    for k, (hits, lam) in enumerate(brute_locate(pts, tris, q)):
        if hits:
            assert cell[k] in hits
            np.testing.assert_allclose(bary[k], lam[cell[k]], atol=1e-12)
        else:
            assert cell[k] == -1 and np.all(np.isnan(bary[k]))
    # The notch of the L is outside.
    assert np.all(f.locate([[1.5, 1.5], [1.9, 1.9]])[0] == -1)


def test_points_on_edges_and_vertices_are_found():
    pts, tris = l_shape_mesh(0.01)
    f = LengthScaleField(pts, tris, np.arange(len(pts), dtype=float))
    mids = 0.5 * (pts[tris[:, 0]] + pts[tris[:, 1]])
    for q in (pts, mids):
        cell, bary = f.locate(q)
        assert np.all(cell >= 0)
        assert np.all(bary.min(axis=1) >= -1e-12)
    # At a vertex the interpolation returns that vertex's value.
    np.testing.assert_allclose(f(pts), np.arange(len(pts)), atol=1e-9)


def test_outside_points_take_the_nearest_boundary_value():
    pts = np.array([[0, 0], [1, 0], [0, 1.0]])
    f = LengthScaleField(pts, [[0, 1, 2]], [1.0, 3.0, 5.0], factor=2.0)
    # Below the edge 0-1 at x = 0.25: value on that edge is 1.5.
    # Beyond vertex 1: its value 3.  Beyond the hypotenuse midpoint: (3 + 5) / 2.
    np.testing.assert_allclose(f([[0.25, -1.0], [3.0, -0.5], [2.0, 2.0]]), [3.0, 6.0, 8.0])
    assert f.locate([[0.25, -1.0]])[0][0] == -1


def test_band_subset_with_unused_points():
    # The field may live on a subset of the cells while points holds the whole mesh.
    pts, tris = l_shape_mesh(0.01)
    ls = vertex_length_scale(pts, tris)
    sub = tris[: len(tris) // 3]
    ls_band = np.full(len(pts), np.nan)
    used = np.unique(sub)
    ls_band[used] = ls[used]
    f = LengthScaleField(pts, sub, ls_band)
    c = pts[sub].mean(axis=1)
    cell, _ = f.locate(c)
    np.testing.assert_array_equal(cell, np.arange(len(sub)))
    assert np.all(np.isfinite(f(c)))


def test_locate_many_points_is_vectorised():
    pts, tris = equilateral_lattice(150, 150, 0.01)  # 45 000 triangles
    f = LengthScaleField(pts, tris, np.ones(len(pts)))
    q = pts[tris].mean(axis=1)
    cell, _ = f.locate(q)
    np.testing.assert_array_equal(cell, np.arange(len(tris)))


def test_validation():
    pts = np.array([[0, 0], [1, 0], [0, 1.0]])
    with pytest.raises(InvalidMeshError, match="3 points"):
        LengthScaleField(pts, [[0, 1, 2]], [1.0, 1.0])
    with pytest.raises(InvalidMeshError, match="not finite"):
        LengthScaleField(pts, [[0, 1, 2]], [1.0, np.nan, 1.0])
    with pytest.raises(InvalidMeshError, match="factor"):
        LengthScaleField(pts, [[0, 1, 2]], [1.0] * 3, factor=0.0)
    with pytest.raises(InvalidMeshError, match="vertex ids"):
        LengthScaleField(pts, [[0, 1, 3]], [1.0] * 3)
    with pytest.raises(InvalidMeshError, match="at least one triangle"):
        LengthScaleField(pts, np.zeros((0, 3), dtype=int), [1.0] * 3)
    with pytest.raises(InvalidMeshError, match="integer"):
        vertex_length_scale(pts, [[0.0, 1.0, 2.0]])


# ------------------------------------------- points in sequence, sparse grid
def curve_samples(n: int, centre=(1.0, 1.0), radius=0.6):
    """n points in sequence along a circle (as the samples of a curve are)."""
    th = np.linspace(0.0, 2.0 * np.pi, n)
    return np.c_[centre[0] + radius * np.cos(th), centre[1] + radius * np.sin(th)]


def test_points_in_sequence_get_the_grid_search_answer_bit_for_bit():
    pts, tris = l_shape_mesh(0.002)
    f = LengthScaleField(pts, tris, np.random.default_rng(3).uniform(0.5, 2.0, len(pts)))
    grid = f._grid
    q = curve_samples(20_000, centre=(0.8, 0.8), radius=0.7)  # leaves the L at its notch
    # Vertices and edge midpoints on the way: ties between cells.
    q = np.vstack(
        [q, np.repeat(pts[:50], 3, axis=0), 0.5 * (pts[tris[:40, 0]] + pts[tris[:40, 1]])]
    )
    qx, qy = q[:, 0].copy(), q[:, 1].copy()
    step = grid._anchor_step(qx[:20_000], qy[:20_000])
    assert step >= 3  # the anchors are in use for these
    got = grid._find_sequence(qx, qy, step)
    ref = grid._find_grid(qx, qy)
    np.testing.assert_array_equal(got[0], ref[0])
    for a, b in zip(got[1:], ref[1:], strict=True):
        np.testing.assert_array_equal(a, b)
    assert np.any(ref[0] < 0) and np.any(ref[0] >= 0)
    # The public calls take the same path and give the same values.
    cell, bary = f.locate(q[:20_000])
    np.testing.assert_array_equal(cell, ref[0][:20_000])
    inside = cell >= 0
    expect = np.sum(bary[inside] * f.vertex_ls[tris[cell[inside]]], axis=1)
    np.testing.assert_array_equal(f(q[:20_000])[inside], expect)


def test_scattered_points_are_not_taken_for_a_sequence():
    pts, tris = l_shape_mesh(0.002)
    grid = LengthScaleField(pts, tris, np.ones(len(pts)))._grid
    q = np.random.default_rng(4).uniform(0.0, 2.0, (5000, 2))
    assert grid._anchor_step(q[:, 0].copy(), q[:, 1].copy()) == 0
    dense = curve_samples(5000)
    assert grid._anchor_step(dense[:, 0].copy(), dense[:, 1].copy()) >= 3


def test_thin_band_over_a_large_extent_is_located():
    # Cells along a long diagonal strip: the buckets of the grid are almost all
    # empty, and only the occupied ones are stored.
    pts, tris = equilateral_lattice(400, 400, 0.005)
    centre = pts[tris].mean(axis=1)
    strip = tris[np.abs(centre[:, 0] - 1.2 * centre[:, 1]) < 0.02]
    f = LengthScaleField(pts, strip, np.ones(len(pts)))
    assert len(f._grid.keys) < 0.05 * np.prod(f._grid.shape)
    c = pts[strip].mean(axis=1)
    np.testing.assert_array_equal(f.locate(c)[0], np.arange(len(strip)))
    rng = np.random.default_rng(5)
    q = np.vstack([c + rng.uniform(-0.004, 0.004, c.shape), rng.uniform(0, 3, (500, 2))])
    cell, bary = f.locate(q)
    for k in np.flatnonzero(cell >= 0)[:300]:
        assert bary[k].min() >= -1e-12
    a, b, cc = (pts[strip[:, i]] for i in range(3))
    for k in np.flatnonzero(cell < 0)[:200]:  # outside: in none of the strip's cells
        x = q[k]
        d1 = (b[:, 0] - a[:, 0]) * (x[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (x[0] - a[:, 0])
        d2 = (cc[:, 0] - b[:, 0]) * (x[1] - b[:, 1]) - (cc[:, 1] - b[:, 1]) * (x[0] - b[:, 0])
        d3 = (a[:, 0] - cc[:, 0]) * (x[1] - cc[:, 1]) - (a[:, 1] - cc[:, 1]) * (x[0] - cc[:, 0])
        assert not np.any((d1 > 1e-12) & (d2 > 1e-12) & (d3 > 1e-12))


# ------------------------------------------------- the locator's bucket lists
def _plain_bucket_lists(i0x, i0y, wx, wy, ncols):
    lists: dict[int, list[int]] = {}
    for t in range(len(i0x)):
        for dy in range(wy[t]):
            for dx in range(wx[t]):
                lists.setdefault(int((i0y[t] + dy) * ncols + i0x[t] + dx), []).append(t)
    keys = sorted(lists)
    start = np.cumsum([0] + [len(lists[k]) for k in keys])
    return keys, start.tolist(), [t for k in keys for t in lists[k]]


@pytest.mark.parametrize("widest", [3, 9], ids=["offsets", "written-out"])
@pytest.mark.parametrize("huge", [False, True], ids=["packed", "argsort"])
def test_bucket_lists_are_the_plain_lists(widest, huge):
    rng = np.random.default_rng(7)
    m = 400
    shape = np.array([2**40, 2**30]) if huge else np.array([60, 40])
    wx, wy = rng.integers(1, widest + 1, m), rng.integers(1, 4, m)
    i0x, i0y = rng.integers(0, 60 - widest, m), rng.integers(0, 37, m)
    keys, start, items = _bucket_lists(i0x, i0y, wx, wy, shape)
    want = _plain_bucket_lists(i0x, i0y, wx, wy, int(shape[0]))
    assert (keys.tolist(), start.tolist(), items.tolist()) == want
    assert items.dtype == keys.dtype == np.int64


def test_locator_of_corners_is_the_locator_of_the_mesh():
    pts, tris = l_shape_mesh(0.01)
    a = TriangleLocator.of_mesh(pts, tris)
    b = TriangleLocator(pts[tris.T, 0], pts[tris.T, 1])
    assert vars(a).keys() == vars(b).keys()
    for name, value in vars(a).items():
        np.testing.assert_array_equal(getattr(b, name), value)


def test_guessed_cells_give_the_grid_answer_bit_for_bit():
    pts, tris = l_shape_mesh(0.002)
    loc = TriangleLocator.of_mesh(pts, tris)
    rng = np.random.default_rng(8)
    q = np.vstack([rng.uniform(-0.1, 2.1, (3000, 2)), pts[:100], pts[tris[:100, :2]].mean(axis=1)])
    qx, qy = q[:, 0].copy(), q[:, 1].copy()
    ref = loc._find_grid(qx, qy)
    right = np.maximum(ref[0], 0)
    wrong = rng.integers(0, len(tris), len(q))
    none = np.full(len(q), -1)
    hit = 0
    for first, second in [
        (right, wrong),
        (wrong, right),
        (wrong, wrong),
        (none, right),
        (right, right),
    ]:
        got = loc.find_guessed(qx, qy, first, second)
        for a, b in zip(got, ref, strict=True):
            np.testing.assert_array_equal(a, b)
        hit += np.count_nonzero(got[0] == first)
    assert hit > 3000  # most points were found in their guessed cell
