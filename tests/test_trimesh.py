"""The half-edge structure: construction, queries, replace and flip."""

import numpy as np
import pytest

from pvcurveinsert.core.errors import CurveInsertError
from pvcurveinsert.core.trimesh import BOUNDARY, CURVE, TriMesh, build_twins

#  3 ----- 2
#  | \  1  |
#  |  \    |
#  | 0  \  |
#  0 ----- 1      two triangles sharing the diagonal 0-2
SQUARE = ([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])

# A 3 x 3 grid of points (0..8), each square cut by its rising diagonal.
#  6 - 7 - 8
#  | / | / |
#  3 - 4 - 5
#  | / | / |
#  0 - 1 - 2
GRID_PTS = [[x, y] for y in range(3) for x in range(3)]
GRID_TRIS = [
    [0, 1, 4],
    [0, 4, 3],
    [1, 2, 5],
    [1, 5, 4],
    [3, 4, 7],
    [3, 7, 6],
    [4, 5, 8],
    [4, 8, 7],
]


def test_build_twins_matches_shared_edges():
    twin = build_twins(np.array(SQUARE[1]))
    # Edge 0 of triangle 0 is 1->2 (boundary); edge 1 of triangle 0 is 2->0,
    # edge 2 of triangle 1 is 0->2.
    assert twin[1] == 5 and twin[5] == 1
    assert (twin[[0, 2, 3, 4]] == -1).all()


def test_build_twins_refuses_duplicated_directed_edge():
    with pytest.raises(CurveInsertError, match="used twice"):
        build_twins(np.array([[0, 1, 2], [0, 1, 3]]))


def test_boundary_marks_and_invariants():
    m = TriMesh(*GRID_PTS and (GRID_PTS, GRID_TRIS))
    m.check_invariants()
    n_boundary = sum(1 for c in m.cons if c & BOUNDARY)
    assert n_boundary == 8


def test_star_of_interior_and_corner_vertex():
    m = TriMesh(GRID_PTS, GRID_TRIS)
    assert sorted(m.star(4)) == [0, 1, 3, 4, 6, 7]
    assert m.neighbors(4) == [1, 5, 8, 7, 3, 0] or sorted(m.neighbors(4)) == [0, 1, 3, 5, 7, 8]
    nb = m.neighbors(4)
    # counter-clockwise: angles increase
    ang = np.unwrap([np.arctan2(GRID_PTS[v][1] - 1, GRID_PTS[v][0] - 1) for v in nb])
    assert np.all(np.diff(ang) > 0)
    assert m.is_interior_vertex(4) and not m.is_interior_vertex(0)
    assert m.neighbors(0) == [1, 4, 3]


def test_find_edge_and_locate():
    m = TriMesh(GRID_PTS, GRID_TRIS)
    e = m.find_edge(0, 4)
    assert m.edge_vertices(e) == (0, 4)
    assert m.find_edge(0, 8) == -1
    t, kind, i = m.locate(1.7, 0.2)
    assert kind == 0 and m.tri(t) == (1, 2, 5)
    t, kind, i = m.locate(0.5, 0.5)  # on the diagonal 0-4
    assert kind == 1 and set(m.edge_vertices(3 * t + i)) == {0, 4}
    t, kind, i = m.locate(1.0, 1.0)
    assert kind == 2 and m.tv[3 * t + i] == 4
    assert m.locate(3.0, 0.5)[0] == -1


def test_flip_and_replace_keep_invariants_and_marks():
    m = TriMesh(GRID_PTS, GRID_TRIS)
    e = m.find_edge(4, 8)
    m.mark_edge(m.find_edge(4, 5), CURVE, 3)
    d1, d2 = m.flip(e)
    m.check_invariants()
    assert {m.edge_vertices(d1), m.edge_vertices(d2)} == {(5, 7), (7, 5)}
    e45 = m.find_edge(4, 5)
    assert m.cons[e45] & CURVE and m.ecurve[e45] == 3
    with pytest.raises(CurveInsertError):
        m.flip(e45)  # constrained


def test_flip_refuses_non_convex_quad():
    pts = [[0, 0], [2, 0], [1, 0.2], [1, 3]]
    #   the quad 0-1-3 / 0-2-1 ... reflex at 2
    m = TriMesh(pts, [[0, 2, 3], [2, 1, 3], [0, 1, 2]])
    m.check_invariants()
    e = m.find_edge(2, 3)
    assert not m.flippable(e)
    with pytest.raises(CurveInsertError, match="invert"):
        m.flip(e)


def test_replace_split_triangle_in_three():
    m = TriMesh(*SQUARE)
    p = m.add_point(0.7, 0.2)
    a, b, c = m.tri(0)
    new = m.replace([0], [(a, b, p), (b, c, p), (c, a, p)])
    m.check_invariants()
    assert len(new) == 3 and m.n_alive == 4
    assert sorted(m.neighbors(p)) == [0, 1, 2]


def test_replace_split_boundary_edge_needs_marks():
    m = TriMesh(*SQUARE)
    p = m.add_point(0.5, 0.0)
    with pytest.raises(CurveInsertError, match="no neighbour and no marks"):
        m.replace([0], [(0, p, 2), (p, 1, 2)])


def test_replace_split_boundary_edge_with_marks():
    m = TriMesh(*SQUARE)
    p = m.add_point(0.5, 0.0)
    marks = {(0, p): (BOUNDARY, -1), (p, 1): (BOUNDARY, -1)}
    m.replace([0], [(0, p, 2), (p, 1, 2)], marks)
    m.check_invariants()
    assert m.n_alive == 3


def test_check_invariants_detects_corruption():
    m = TriMesh(*SQUARE)
    m.twin[1] = 4
    with pytest.raises(CurveInsertError):
        m.check_invariants()
    m = TriMesh(*SQUARE)
    m.px[1], m.px[3] = m.px[3], m.px[1]
    m.py[1], m.py[3] = m.py[3], m.py[1]
    with pytest.raises(CurveInsertError, match="CCW"):
        m.check_invariants()
