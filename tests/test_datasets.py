"""The paper's example meshes and curves: sizes, quality, validity, determinism."""

from __future__ import annotations

import sys
from fractions import Fraction

import numpy as np
import pytest
import pyvista as pv

from pvcurveinsert import datasets

SHIPPED = [name for name in datasets.mesh_names() if datasets.is_shipped(name)]
UNIT_SQUARE_MESHES = [name for name in datasets.mesh_names() if not name.startswith("example4")]

# name: (vertex count target, relative tolerance, lowest min angle, highest min angle)
TARGETS = {
    "example1-coarse": (104, 0.05, 34.0, 60.0),
    "example1-medium": (8315, 0.03, 30.0, 35.0),
    "example1-fine": (40000, 0.03, 30.0, 35.0),
    "example2-coarse": (49, 0.05, 30.0, 35.0),
    "example2-medium": (8200, 0.03, 30.0, 35.0),
    "example2-fine": (33952, 0.03, 30.0, 35.0),
    "example3-coarse": (614, 0.03, 30.0, 35.0),
    "example3-medium": (14601, 0.03, 30.0, 35.0),
    "example3-fine": (57077, 0.03, 30.0, 35.0),
    "example4-uniform": (104, 0.05, 1.0, 6.0),
    "example4-graded": (49, 0.05, 1.0, 6.0),
}


def arrays(grid: pv.UnstructuredGrid) -> tuple[np.ndarray, np.ndarray]:
    assert set(grid.cells_dict) == {pv.CellType.TRIANGLE}
    return np.asarray(grid.points), grid.cells_dict[pv.CellType.TRIANGLE]


def signed_areas(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    p = points[triangles, :2]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def min_angle(points: np.ndarray, triangles: np.ndarray) -> float:
    p = points[triangles, :2]
    lengths = [np.linalg.norm(p[:, (i + 2) % 3] - p[:, (i + 1) % 3], axis=1) for i in range(3)]
    a, b, c = lengths  # a opposite vertex 0, ...
    cosines = [(b * b + c * c - a * a) / (2 * b * c), (a * a + c * c - b * b) / (2 * a * c)]
    cosines.append((a * a + b * b - c * c) / (2 * a * b))
    return float(np.degrees(np.arccos(np.clip(np.max(cosines), -1, 1))))


def edge_counts(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    edges = np.concatenate([triangles[:, [1, 2]], triangles[:, [2, 0]], triangles[:, [0, 1]]])
    return np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)


def mesh(name: str) -> pv.UnstructuredGrid:
    return datasets.example_mesh(name)


@pytest.mark.parametrize("name", datasets.mesh_names())
def test_size_and_quality_match_the_paper(name):
    points, triangles = arrays(mesh(name))
    target, tol, low, high = TARGETS[name]
    assert abs(len(points) - target) <= tol * target, len(points)
    assert low <= min_angle(points, triangles) <= high


@pytest.mark.parametrize("name", datasets.mesh_names())
def test_mesh_is_a_valid_ccw_triangulation_of_the_unit_square(name):
    points, triangles = arrays(mesh(name))
    assert points.dtype == np.float64
    assert np.all(points[:, 2] == 0.0)
    areas = signed_areas(points, triangles)
    assert np.all(areas > 0.0), "every triangle counter-clockwise"
    assert abs(areas.sum() - 1.0) < 1e-12
    edges, counts = edge_counts(triangles)
    assert set(counts.tolist()) == {1, 2}
    rim = points[edges[counts == 1].reshape(-1), :2]
    on_side = np.isclose(rim, 0.0, atol=0.0) | np.isclose(rim, 1.0, atol=0.0)
    assert on_side.any(axis=1).all(), "edges used once lie on the square's sides"
    # Euler characteristic of a disc: V - E + F = 1, so no vertex is unused.
    assert len(points) - len(edges) + len(triangles) == 1


@pytest.mark.parametrize("name", UNIT_SQUARE_MESHES)
def test_meshes_keep_triangles_vertices_on_the_cubic(name):
    # Triangle puts vertices exactly at (0, 0.5), (0.5, 0.5), (1, 0.5), all on the
    # Example 1 cubic: a degenerate case the engine must handle, so keep it.
    points, _ = arrays(mesh(name))
    for x, y in [(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)]:
        assert np.any((points[:, 0] == x) & (points[:, 1] == y)), (x, y)


@pytest.mark.parametrize("name", ["example2-coarse", "example2-medium"])
def test_graded_meshes_cluster_at_the_right_edge(name):
    points, _ = arrays(mesh(name))
    assert np.count_nonzero(points[:, 0] > 0.75) > 0.5 * len(points)
    assert np.count_nonzero(points[:, 0] < 0.25) < 0.15 * len(points)


@pytest.mark.parametrize(
    ("name", "base"),
    [("example4-uniform", "example1-coarse"), ("example4-graded", "example2-coarse")],
)
def test_example4_perturbs_only_interior_vertices(name, base):
    points, triangles = arrays(mesh(name))
    base_points, base_triangles = arrays(mesh(base))
    np.testing.assert_array_equal(triangles, base_triangles)
    edges, counts = edge_counts(triangles)
    boundary = np.zeros(len(points), dtype=bool)
    boundary[edges[counts == 1].reshape(-1)] = True
    np.testing.assert_array_equal(points[boundary], base_points[boundary])
    moved = np.any(points != base_points, axis=1)
    assert np.count_nonzero(moved) >= 0.5 * np.count_nonzero(~boundary)
    assert min_angle(points, triangles) < min_angle(base_points, base_triangles) - 20.0


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_meshes_are_bit_identical_to_a_fresh_generation(name):
    points, triangles = datasets.generate_mesh(name)
    shipped_points, shipped_triangles = arrays(mesh(name))
    assert shipped_points[:, :2].tobytes() == np.ascontiguousarray(points).tobytes()
    np.testing.assert_array_equal(shipped_triangles, triangles)


def test_generation_is_deterministic_across_calls():
    datasets._generated.cache_clear()
    first = datasets.generate_mesh("example2-coarse")
    datasets._generated.cache_clear()
    second = datasets.generate_mesh("example2-coarse")
    for a, b in zip(first, second, strict=True):
        assert a.tobytes() == b.tobytes()


def test_example_mesh_returns_a_fresh_grid_each_call():
    grid = datasets.example_mesh("example1-fine")
    grid.points[:] = 0.0
    assert datasets.example_mesh("example1-fine").points[:, 0].max() == 1.0


def test_unknown_names_are_rejected_with_the_choices():
    with pytest.raises(ValueError, match="unknown example mesh 'example9'.*example1-coarse"):
        datasets.example_mesh("example9")
    with pytest.raises(ValueError, match="unknown example curve 'leaf'.*maple-leaf"):
        datasets.example_curve("leaf")


def test_fine_meshes_need_triangle(monkeypatch):
    datasets._generated.cache_clear()
    monkeypatch.setitem(sys.modules, "triangle", None)  # makes `import triangle` fail
    with pytest.raises(ImportError, match="pip install triangle"):
        datasets.example_mesh("example3-fine")
    assert datasets.example_mesh("example3-coarse").n_points > 0  # shipped: no triangle
    datasets._generated.cache_clear()


def test_example1_curve_is_the_papers_cubic():
    points, kind = datasets.example_curve("example1")
    assert kind == "spline"
    np.testing.assert_array_equal(points, [[0, 0.5], [0.3, 0.4], [0.7, 0.6], [1, 0.5]])


def segments_cross(p, q, r, s) -> bool:
    """Closed segments pq and rs intersect (exact rational arithmetic)."""

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def within(a, b, c):  # c collinear with ab: is it between them?
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(
            a[1], b[1]
        )

    d1, d2, d3, d4 = orient(r, s, p), orient(r, s, q), orient(p, q, r), orient(p, q, s)
    if ((d1 > 0) != (d2 > 0)) and d1 != 0 and d2 != 0 and ((d3 > 0) != (d4 > 0)) and d3 and d4:
        return True
    return any(
        d == 0 and within(a, b, c)
        for d, a, b, c in [(d1, r, s, p), (d2, r, s, q), (d3, p, q, r), (d4, p, q, s)]
    )


def test_maple_leaf_is_a_simple_closed_polyline_of_33_lines():
    points, kind = datasets.example_curve("maple-leaf")
    assert kind == "polyline"
    assert points.shape == (34, 2)
    np.testing.assert_array_equal(points[0], points[-1])
    corners = datasets.maple_leaf()
    assert len(np.unique(corners, axis=0)) == 33
    exact = [(Fraction(x), Fraction(y)) for x, y in corners]
    segments = [(exact[i], exact[(i + 1) % 33]) for i in range(33)]
    for i in range(33):
        for j in range(i + 1, 33):
            if j == i + 1 or (i == 0 and j == 32):
                continue  # neighbours share a corner
            assert not segments_cross(*segments[i], *segments[j]), (i, j)


def test_maple_leaf_fits_in_the_unit_square_and_has_a_stem():
    corners = datasets.maple_leaf()
    assert corners.min() >= 0.1 and corners.max() <= 0.9
    x, y = corners[:, 0], corners[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area > 0.1, "counter-clockwise and leaf-sized"
    bottom = np.flatnonzero(y == y.min())
    assert len(bottom) == 2  # the stem's two bottom corners
    width = abs(x[bottom[0]] - x[bottom[1]])
    assert 0.02 <= width <= 0.04
    # the stem's sides are vertical lines from each bottom corner
    for b in bottom:
        neighbours = [(b - 1) % 33, (b + 1) % 33]
        assert any(x[k] == x[b] and y[k] > y[b] + 0.1 for k in neighbours)
