"""Curve edge recovery by flips (Sloan), with the degenerate cases."""

from __future__ import annotations

import copy
import math
import random
from collections import deque

import meshes_small as ms
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.errors import CurveInsertError
from pvcurveinsert.core.insert import insert_curve_points, insert_point
from pvcurveinsert.core.recover import recover_chain, recover_segment
from pvcurveinsert.core.trimesh import BOUNDARY, CURVE, NEXT, PREV, RIM, V_CURVE, TriMesh

TOL = {"vertex_tol": 0.05, "edge_tol": 1e-9, "wall_edge_tol": 0.05}


def assert_curve_chain(mesh, chain, curve_id=0):
    for a, b in zip(chain[:-1], chain[1:], strict=True):
        e = mesh.edge_between(a, b)
        assert e >= 0, f"({a}, {b}) is not an edge"
        assert mesh.cons[e] & CURVE and mesh.ecurve[e] == curve_id
        if mesh.twin[e] >= 0:
            assert mesh.cons[mesh.twin[e]] & CURVE


def count_flippable(mesh):
    """Wrap mesh.flippable to count (unflippable, flippable) answers."""
    counts = [0, 0]
    original = mesh.flippable

    def counted(e):
        ok = original(e)
        counts[ok] += 1
        return ok

    mesh.flippable = counted
    return counts


def test_existing_edge_is_only_marked():
    m = ms.square2()
    assert recover_segment(m, 0, 2, curve_id=3) == [0, 2]
    m.check_invariants()
    assert_curve_chain(m, [0, 2], 3)
    assert m.constrained_edges(CURVE) == [(0, 2)]


def test_single_flip():
    m = ms.square2()
    assert recover_segment(m, 3, 1) == [3, 1]
    m.check_invariants()
    assert m.find_edge(0, 2) < 0
    assert_curve_chain(m, [3, 1])


def test_segment_through_vertex_exactly():
    m = ms.square4()
    assert recover_segment(m, 0, 2) == [0, 4, 2]
    m.check_invariants()
    assert_curve_chain(m, [0, 4, 2])
    # The vertex hit after crossing edges (not a neighbour of the start).
    m = ms.grid(4)
    chain = recover_segment(m, 1, 13)  # (1, 0) -> (3, 2) through (2, 1) = vertex 7
    m.check_invariants()
    assert chain == [1, 7, 13]
    assert_curve_chain(m, chain)
    m = ms.grid(4)
    chain = recover_segment(m, 0, 22)  # (0, 0) -> (2, 4) through (1, 2) = vertex 11
    m.check_invariants()
    assert chain == [0, 11, 22]
    assert_curve_chain(m, chain)


def test_segment_along_existing_edges():
    m = ms.grid(3)
    assert recover_segment(m, 0, 3) == [0, 1, 2, 3]  # along the boundary
    assert recover_segment(m, 4, 7) == [4, 5, 6, 7]  # along interior edges
    assert recover_segment(m, 0, 15) == [0, 5, 10, 15]  # along the diagonals
    m.check_invariants()
    for chain in ([0, 1, 2, 3], [4, 5, 6, 7], [0, 5, 10, 15]):
        assert_curve_chain(m, chain)
    assert m.cons[m.find_edge(0, 1)] == BOUNDARY | CURVE
    assert m.n_alive == 18  # nothing flipped
    # Against the boundary's direction: only the reversed half-edges exist.
    m = ms.grid(3)
    assert recover_segment(m, 3, 0, curve_id=4) == [3, 2, 1, 0]
    assert_curve_chain(m, [3, 2, 1, 0], 4)
    m.check_invariants()


def test_long_segment_needs_repeated_passes():
    m = ms.cap_fan(9)
    area = ms.total_area2(m)
    crossing = [(1, v) for v in range(2, 11)]
    assert sum(m.flippable(m.find_edge(a, b)) for a, b in crossing) == 1
    counts = count_flippable(m)
    assert recover_segment(m, 0, 11) == [0, 11]
    m.check_invariants()
    assert counts[0] > 9  # several passes over unflippable edges
    assert counts[1] == 8  # each crossing edge flipped once; the last one is not tested
    assert_curve_chain(m, [0, 11])
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)
    # From the other end one pass is enough.
    m = ms.cap_fan(9)
    counts = count_flippable(m)
    assert recover_segment(m, 11, 0) == [11, 0]
    assert counts == [0, 8]
    m.check_invariants()


def test_flip_loop_is_bounded():
    m = ms.cap_fan(5)
    m.flippable = lambda e: False
    with pytest.raises(CurveInsertError, match="did not converge: 5 edges still cross"):
        recover_segment(m, 0, 7)
    m.check_invariants()


def test_long_segment_through_random_mesh():
    rng = np.random.default_rng(3)
    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], rng.random((200, 2))])
    m = ms.delaunay(pts)
    area = ms.total_area2(m)
    chain = recover_segment(m, 0, 2)  # the whole diagonal
    m.check_invariants()
    assert chain[0] == 0 and chain[-1] == 2
    assert_curve_chain(m, chain)
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)


def test_points_on_boundary_edges():
    m = ms.grid(3)
    chain = insert_curve_points(m, [(0.0, 1.5), (1.5, 1.3), (3.0, 1.5)], 1.0)
    assert all(not m.is_interior_vertex(v) for v in (chain[0], chain[-1]))
    full = recover_chain(m, chain, curve_id=2)
    m.check_invariants()
    assert full == chain
    assert_curve_chain(m, full, 2)
    # A curve running along a boundary edge between two boundary points.
    chain = insert_curve_points(m, [(0.5, 0.0), (2.5, 0.0)], 1.0)
    full = recover_chain(m, chain, curve_id=1)
    assert full == [chain[0], 1, 2, chain[1]]
    assert_curve_chain(m, full, 1)
    m.check_invariants()


def test_crossing_a_curve_edge_raises():
    m = ms.grid(3)
    recover_segment(m, 1, 13, curve_id=0)  # (1, 0) -> (1, 3), vertical
    m.check_invariants()
    with pytest.raises(CurveInsertError, match=r"crosses a curve edge \(1, 1\) - \(1, 2\)"):
        recover_segment(m, 8, 6)  # (0, 2) -> (2, 1)
    m.check_invariants()


def test_crossing_a_boundary_edge_raises():
    m = ms.u_shape()
    with pytest.raises(
        CurveInsertError, match=r"\(0, 2\) - \(3, 0\) crosses a boundary edge \(1, 1\) - \(1, 2\)"
    ):
        recover_segment(m, 5, 2)
    m.check_invariants()
    with pytest.raises(CurveInsertError, match="leaves the mesh at vertex 4"):
        recover_segment(m, 4, 7)


def test_crossing_a_rim_edge_raises():
    m = ms.u_shape()
    for e, f in enumerate(m.twin):
        if f < 0:
            m.cons[e] = RIM
    with pytest.raises(CurveInsertError, match="crosses a band edge"):
        recover_segment(m, 5, 2)


def test_recover_chain_closed_and_trivial():
    m = ms.triangle_square(0.01)
    t = np.linspace(0.0, 2 * np.pi, 25)[:-1]
    xy = np.column_stack([0.5 + 0.3 * np.cos(t), 0.5 + 0.25 * np.sin(t)])
    chain = insert_curve_points(m, xy, 0.08, closed=True)
    full = recover_chain(m, chain, curve_id=5)
    m.check_invariants()
    assert full[0] == full[-1]
    assert_curve_chain(m, full, 5)
    assert len(m.constrained_edges(CURVE)) == len(full) - 1
    assert recover_chain(m, []) == []
    assert recover_chain(m, [full[0]]) == [full[0]]
    assert recover_segment(m, full[0], full[0]) == [full[0]]


def test_segment_through_inserted_point_on_edge():
    m = ms.square2()
    v, _ = insert_point(m, 0.5, 0.5, **TOL)  # on the diagonal 0-2
    assert recover_segment(m, 1, 3) == [1, v, 3]
    assert recover_segment(m, 0, 2) == [0, v, 2]
    m.check_invariants()


coord = st.integers(0, 32).map(lambda k: k / 32.0)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(coord, coord), min_size=0, max_size=40, unique=True),
    st.lists(st.floats(0.02, 0.98), min_size=2, max_size=8, unique=True),
    st.lists(st.floats(0.02, 0.98), min_size=8, max_size=8),
)
def test_random_recoveries_keep_mesh_valid(lattice, xs, ys):
    # An x-monotone polyline never crosses itself, so every recovery must work.
    pts = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)} | set(lattice)
    m = ms.delaunay(sorted(pts))
    area = ms.total_area2(m)
    xs = sorted(xs)
    xy = list(zip(xs, ys, strict=False))
    chain = insert_curve_points(m, xy, 0.05)
    m.check_invariants()
    full = recover_chain(m, chain, curve_id=1)
    m.check_invariants()
    assert full[0] == chain[0] and full[-1] == chain[-1]
    assert set(chain) <= set(full)
    assert_curve_chain(m, full, 1)
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)


def _plain_recover_segment(mesh, a, b, curve_id):
    """Recovery stated plainly (star walk, every queued edge looked up again,
    checked flips): the reference recover_segment must match flip for flip."""

    def ahead(u, w, p):
        px, py = mesh.px, mesh.py
        if px[u] != px[w]:
            return (px[p] > px[u]) == (px[w] > px[u]) and px[p] != px[u]
        return (py[p] > py[u]) == (py[w] > py[u]) and py[p] != py[u]

    chain, cur = [a], a
    while cur != b:
        crossing, stop = [], None
        for t in mesh.star(cur):
            j = mesh.local_index(t, cur)
            p, q = mesh.tv[3 * t + NEXT[j]], mesh.tv[3 * t + PREV[j]]
            sp, sq = mesh.orient(cur, b, p), mesh.orient(cur, b, q)
            if sp == 0 and ahead(cur, b, p):
                stop = p
                break
            if sq == 0 and ahead(cur, b, q):
                stop = q
                break
            if sp < 0 < sq:
                e = 3 * t + j
                while True:
                    assert not mesh.cons[e]
                    crossing.append(mesh.edge_vertices(e))
                    f = mesh.twin[e]
                    r = mesh.tv[f]
                    s = 0 if r == b else mesh.orient(cur, b, r)
                    if s == 0:
                        stop = r
                        break
                    k = f % 3
                    e = f - k + (PREV[k] if s < 0 else NEXT[k])
                break
        queue = deque(crossing)
        while queue:
            u, w = queue.popleft()
            e = mesh.find_edge(u, w)
            if not mesh.flippable(e):
                queue.append((u, w))
                continue
            c, d = mesh.edge_vertices(mesh.flip(e)[0])
            if c in (cur, stop) or d in (cur, stop):
                continue
            sc, sd = mesh.orient(cur, stop, c), mesh.orient(cur, stop, d)
            if sc * sd < 0:
                queue.append((c, d) if sc < 0 else (d, c))
        e = mesh.edge_between(cur, stop)
        mesh.mark_edge(e, CURVE, curve_id)
        mesh.vflag[stop] |= V_CURVE
        chain.append(stop)
        cur = stop
    return chain


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(coord, coord), min_size=0, max_size=60, unique=True),
    st.integers(0, 10_000),
)
def test_recovery_matches_the_plain_loop(lattice, seed):
    """Same chain, same flips in the same slots; lattice points make exactly
    collinear vertices (chains through them) and exact predicate fallbacks."""
    pts = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)} | set(lattice)
    m = ms.delaunay(sorted(pts))
    r = random.Random(seed)
    for _ in range(5):
        a, b = r.sample(range(m.n_points), 2)
        ref = copy.deepcopy(m)
        try:
            want = _plain_recover_segment(ref, a, b, 2)
        except AssertionError:  # crosses an earlier curve edge
            with pytest.raises(CurveInsertError):
                recover_segment(m, a, b, 2)
            return
        assert recover_segment(m, a, b, 2) == want
        for name in ("tv", "twin", "cons", "ecurve", "alive", "tsrc", "vtri", "free", "vflag"):
            assert getattr(m, name) == getattr(ref, name), name


def test_flippable_matches_the_orientations():
    """TriMesh.flippable (its orientation filters written out along the
    line a -> d) against the plain statement with orient2d, on lattice
    meshes where many quads have three collinear corners."""
    from pvcurveinsert.core.predicates import orient2d

    rng = np.random.default_rng(9)
    answers = set()
    for k in range(30):
        pts = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}
        pts |= {tuple(p) for p in (rng.integers(0, 9, (25, 2)) / 8.0).tolist()}
        m = ms.delaunay(sorted(pts))
        for _ in range(3 * k):  # flip some, so that non-convex quads appear
            e = int(rng.integers(3 * m.n_triangles))
            if m.alive[e // 3] and m.flippable(e):
                m.flip(e)
        px, py = m.px, m.py
        for e in range(3 * m.n_triangles):
            if not m.alive[e // 3]:
                continue
            f = m.twin[e]
            want = False
            if f >= 0 and not m.cons[e]:
                a, d = m.tv[e], m.tv[f]
                b, c = m.edge_vertices(e)
                want = (
                    orient2d(px[a], py[a], px[b], py[b], px[d], py[d]) > 0
                    and orient2d(px[a], py[a], px[d], py[d], px[c], py[c]) > 0
                )
            assert m.flippable(e) == want
            answers.add(want)
    assert answers == {True, False}


def _notch(y0: float) -> TriMesh:
    """A domain above a V-shaped bottom whose top vertex 1 is at (1, y0)."""
    pts = [[0, -1], [1, y0], [2, -1], [2, 1], [0, 1], [0, 0], [2, 0]]
    return TriMesh(pts, [[0, 1, 5], [5, 1, 4], [1, 3, 4], [1, 6, 3], [1, 2, 6]])


def test_a_boundary_vertex_on_the_segment_to_rounding_joins_the_chain():
    """The segment (0, 0)-(2, 0) passes 1e-17 below the notch's tip: through it, not across."""
    m = _notch(1e-17)
    assert recover_segment(m, 5, 6) == [5, 1, 6]
    assert m.vflag[1] & V_CURVE
    m.check_invariants()


def test_a_boundary_vertex_farther_than_rounding_still_refuses_the_segment():
    m = _notch(1e-9)
    with pytest.raises(CurveInsertError, match="crosses a boundary edge"):
        recover_segment(m, 5, 6)
