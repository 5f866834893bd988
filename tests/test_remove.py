"""Vertex removal: the flag and geometry policy, ear clipping, Delaunay ears."""

from __future__ import annotations

import copy
import math

import meshes_small as ms
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from kernel_reference import plain_ear_clip as _plain_ear_clip
from kernel_reference import plain_remove as _plain_remove
from kernel_reference import plain_star_polygon as _plain_star_polygon

from pvcurveinsert.core.errors import CurveInsertError, InvalidOptionError
from pvcurveinsert.core.predicates import incircle, orient2d
from pvcurveinsert.core.remove import (
    _closest_first,
    _ears,
    _power,
    _rescore,
    _star_polygon,
    can_remove,
    ear_clip,
    remove_near_curve,
    remove_vertex,
)
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    CURVE,
    RIM,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    V_REMOVED,
    TriMesh,
)


def non_delaunay_edges(mesh) -> int:
    bad = 0
    for t in mesh.alive_triangles():
        a, b, c = mesh.tri(t)
        for i in (0, 1, 2):
            f = mesh.twin[3 * t + i]
            if f >= 0:
                d = mesh.tv[f]
                pts = (*mesh.point(a), *mesh.point(b), *mesh.point(c), *mesh.point(d))
                bad += incircle(*pts) > 0
    return bad


def test_remove_interior_vertex_of_hexagon():
    m = ms.hexagon_fan()
    area = ms.total_area2(m)
    new = remove_vertex(m, 0)
    m.check_invariants()
    assert len(new) == 4 and m.n_alive == 4
    assert m.vflag[0] & V_REMOVED and m.vtri[0] == -1
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)
    assert all(0 not in m.tri(t) for t in m.alive_triangles())
    assert not can_remove(m, 0)
    with pytest.raises(CurveInsertError, match="already removed"):
        remove_vertex(m, 0)


def test_remove_keeps_marks_of_polygon_edges():
    m = ms.grid(3)
    m.mark_edge(m.find_edge(6, 10), CURVE, 3)
    remove_vertex(m, 5)
    m.check_invariants()
    e = m.edge_between(6, 10)
    assert m.cons[e] == CURVE and m.ecurve[e] == 3


def test_non_convex_star_polygon():
    m = ms.star_fan(6, inner=0.35)
    area = ms.total_area2(m)
    new = remove_vertex(m, 0)
    m.check_invariants()
    assert len(new) == 10
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)


def test_collinear_cocircular_star_polygon():
    # Three collinear vertices on every side, corners cocircular: many ears
    # are degenerate or tie on their power.
    m = ms.union_jack()
    remove_vertex(m, 0)
    m.check_invariants()
    assert m.n_alive == 6
    assert math.isclose(ms.total_area2(m), 8.0, rel_tol=1e-12)


def test_flag_policy():
    m = ms.grid(3)
    unused = m.add_point(5.0, 5.0, 0)  # in no triangle
    assert not can_remove(m, unused)
    assert can_remove(m, 5)
    for flag in (V_FROZEN, V_CORNER, V_CURVE, V_REMOVED):
        m.vflag[5] |= flag
        assert not can_remove(m, 5)
        m.vflag[5] &= ~flag
    assert can_remove(m, 5)
    assert not can_remove(m, 0) and not can_remove(m, 3)  # corners


def test_incident_constrained_edge_blocks_removal():
    m = ms.grid(3)
    m.mark_edge(m.find_edge(5, 6), CURVE, 0)
    assert not can_remove(m, 5) and not can_remove(m, 6)
    with pytest.raises(CurveInsertError, match="cannot be removed"):
        remove_vertex(m, 5)
    assert can_remove(m, 9)


def test_boundary_vertex_on_straight_run():
    m = ms.grid(3)
    before = ms.boundary_edges(m)
    assert can_remove(m, 1)
    new = remove_vertex(m, 1)
    m.check_invariants()
    assert len(new) == 2  # star of 1 had 3 triangles, polygon 0-4-5-2 has 4 vertices
    assert math.isclose(ms.total_area2(m), 18.0, rel_tol=1e-12)
    after = ms.boundary_edges(m)
    assert (0, 2) in after and (0, 1) not in after and (1, 2) not in after
    assert after - {(0, 2)} == before - {(0, 1), (1, 2)}
    # The new boundary vertex 2 now sits on the straight run 0-2-3.
    assert can_remove(m, 2)
    remove_vertex(m, 2)
    m.check_invariants()
    assert (0, 3) in ms.boundary_edges(m)


def test_boundary_vertex_on_rim_or_bent_boundary_stays():
    m = ms.grid(3)
    e = m.find_edge(1, 2)
    m.cons[e] = RIM
    assert not can_remove(m, 1) and not can_remove(m, 2)
    # Bent boundary: move 1 slightly off the line 0-2.
    m = ms.grid(3)
    m.set_point(1, 1.0, -1e-9)
    assert not can_remove(m, 1)
    # A vertex that is only on a boundary because of a curve edge stays too.
    m = ms.grid(3)
    assert m.cons[m.edge_between(1, 2)] == BOUNDARY
    m.mark_edge(m.edge_between(1, 2), CURVE, 0)
    assert not can_remove(m, 1)


def test_slit_vertex_is_not_a_straight_run():
    # Vertex 0's fan turns through 360 degrees: its boundary neighbours 1 and 5
    # are collinear with it but on the same side (a zero-width slit).
    #
    #        2
    #      /   \
    #     3  0==5==1      (edges 0-1 and 5-0 overlap along y = 1)
    #      \   /
    #        4
    pts = [[1, 1], [3, 1], [1, 2], [0, 1], [1, 0], [2, 1]]
    m = ms.TriMesh(pts, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]])
    m.check_invariants()
    assert m.orient(5, 0, 1) == 0
    assert not can_remove(m, 0)


def test_ear_clip_without_point_and_failure():
    m = ms.square2()
    assert ear_clip(m, [0, 1, 2, 3]) == [(3, 0, 1), (1, 2, 3)]
    # Ear 0 (4, 0, 1) is convex but holds vertex 3: it must be skipped.
    #
    #   4       2
    #   | \ 3 / |
    #   |       |
    #   0-------1
    pts = [[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]]
    notch = ms.TriMesh(pts, [[1, 2, 3], [0, 1, 3], [0, 3, 4]])
    tris = ear_clip(notch, [0, 1, 2, 3, 4])
    assert (4, 0, 1) not in tris and len(tris) == 3
    assert all(notch.orient(*t) > 0 for t in tris)
    # A clockwise "polygon" has no valid ear.
    with pytest.raises(CurveInsertError, match="no valid ear"):
        ear_clip(m, [0, 3, 2, 1])
    with pytest.raises(CurveInsertError, match="degenerate"):
        ear_clip(m, [0, 2, 1])


def test_removal_from_delaunay_stays_delaunay():
    rng = np.random.default_rng(7)
    for _ in range(20):
        m = ms.delaunay(rng.random((30, 2)))
        assert non_delaunay_edges(m) == 0
        for v in [v for v in range(m.n_points) if can_remove(m, v)][:6]:
            remove_vertex(m, v)
            m.check_invariants()
        assert non_delaunay_edges(m) == 0


def test_boundary_removal_on_lattice_stays_delaunay():
    # Lattice points: straight boundary runs with many cocircular quads.
    m = ms.delaunay([[i, j] for i in range(5) for j in range(4)])
    removable = [v for v in range(m.n_points) if can_remove(m, v)]
    boundary = [v for v in removable if not m.is_interior_vertex(v)]
    assert boundary
    area = ms.total_area2(m)
    for v in removable:
        if can_remove(m, v):
            remove_vertex(m, v)
            m.check_invariants()
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)
    assert non_delaunay_edges(m) == 0
    # Only the four corners are left.
    assert m.n_alive == 2


def test_remove_near_curve_closest_first_and_limits():
    m = ms.grid(3)
    # Curve along y = 1.1: row y = 1 is 0.1 away, row y = 2 is 0.9 away.
    cand = [4, 5, 6, 7, 9, 10]
    dist = [0.1, 0.1, 0.05, 0.1, 0.9, 0.9]
    limit = [0.5] * 6
    removed = remove_near_curve(m, cand, dist, limit)
    m.check_invariants()
    # 6 first (closest); then 4, 5, 7 in id order; 4 and 7 are on the
    # straight sides x = 0 and x = 3, so they may go as well.
    assert removed == [6, 4, 5, 7]
    assert m.vflag[9] & V_REMOVED == 0
    assert math.isclose(ms.total_area2(m), 18.0, rel_tol=1e-12)


def test_remove_near_curve_numpy_inputs():
    m = ms.hexagon_fan()
    removed = remove_near_curve(m, np.array([0, 1]), np.array([0.2, 0.0]), np.array([0.3, 0.3]))
    assert removed == [0]  # 1 is a corner of the hexagon
    assert isinstance(removed[0], int)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 16), st.integers(0, 16)), min_size=3, max_size=40, unique=True
    ),
    st.randoms(use_true_random=False),
)
def test_random_removals_keep_mesh_valid(lattice, rnd):
    # Lattice points (exact collinearity, cocircularity) inside the unit square
    # with its corners: straight boundary runs and degenerate stars abound.
    pts = {(0, 0), (16, 0), (16, 16), (0, 16)} | set(lattice)
    m = ms.delaunay(np.array(sorted(pts), dtype=float) / 16.0)
    area = ms.total_area2(m)
    order = list(range(m.n_points))
    rnd.shuffle(order)
    for v in order[: rnd.randint(1, len(order))]:
        if can_remove(m, v):
            remove_vertex(m, v)
            m.check_invariants()
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)
    assert non_delaunay_edges(m) == 0


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 12), st.booleans())
def test_ear_clip_cuts_the_ears_of_the_plain_loop(seed, n, snapped):
    """Random star-shaped (mostly non-convex) polygons around a point, some on
    a coarse lattice so that powers tie exactly and the index order decides."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    ang += np.linspace(0, 0.5, n)  # keep them increasing, apart
    ang = ang[ang < 2 * np.pi]
    r = rng.uniform(0.3, 1.0, len(ang))
    pts = np.column_stack([r * np.cos(ang), r * np.sin(ang)])
    if snapped:
        pts = np.round(pts * 4) / 4
    pts = np.vstack([pts, rng.uniform(-0.05, 0.05, (1, 2))])
    k = len(pts) - 1
    tris = [[k, i, (i + 1) % k] for i in range(k)]
    m = TriMesh(pts, tris)
    if len(set(map(tuple, pts.tolist()))) < len(pts) or any(m.orient(*t) <= 0 for t in tris):
        return  # not a valid star (points merged by the snapping)
    ring = list(range(k))
    try:
        want = _plain_ear_clip(m, ring, k)
    except AssertionError:
        with pytest.raises(CurveInsertError):
            ear_clip(m, ring, k)
        return
    assert ear_clip(m, ring, k) == want


# ---------------------------------------------------------------- fast paths
# Removal walks the star by half-edges, scores ears from cached corners, and
# for a certified convex polygon wires the new triangles while cutting them.
# Each test compares the result with the plain computation: TriMesh.star,
# _power per ear, the ear loop above and TriMesh.replace.


def _state(m):
    return (m.tv, m.twin, m.cons, m.ecurve, m.alive, m.tsrc, m.vtri, m.vflag, m.free)


def _marked_delaunay(seed: int, snapped: bool):
    """A Delaunay mesh of the unit square with marks on a few edges (both
    twins) and spare slots in the free list."""
    rng = np.random.default_rng(seed)
    pts = rng.random((60, 2))
    if snapped:  # cocircular and collinear points: tied powers, flat ears
        pts = np.round(pts * 5) / 5
    pts = np.unique(np.vstack([pts, [[0, 0], [1, 0], [1, 1], [0, 1]]]), axis=0)
    m = ms.delaunay(pts)
    for e in rng.choice(len(m.tv), len(m.tv) // 30, replace=False).tolist():
        m.mark_edge(e, CURVE, int(rng.integers(3)))
    for _ in range(2):
        m.free.append(m.n_triangles)
        m.tv.extend((-1, -1, -1))
        m.twin.extend((-1, -1, -1))
        m.cons.extend((0, 0, 0))
        m.ecurve.extend((-1, -1, -1))
        m.alive.append(False)
        m.tsrc.append(-1)
    return m


@pytest.mark.parametrize("seed", range(16))
def test_fast_removal_does_what_the_plain_removal_does(seed):
    m = _marked_delaunay(seed, snapped=seed % 2 == 1)
    ref = copy.deepcopy(m)
    kinds = set()
    for v in np.random.default_rng(seed).permutation(m.n_points).tolist():
        if m.vflag[v] & (V_CORNER | V_REMOVED):
            continue
        found = _plain_star_polygon(ref, v)
        got = _star_polygon(m, v)
        assert (got is None) == (found is None)
        if found is None:
            continue
        star, ring, chord, link = got
        assert (star, ring, chord) == found
        assert link == {  # the rim fill_cavity gets: every polygon edge but the chord
            (a, b): (ref.twin[e], ref.cons[e], ref.ecurve[e])
            for t in star
            for e in [3 * t + ref.local_index(t, v)]
            for a, b in [ref.edge_vertices(e)]
        }
        convex = _ears(m, ring, v)[2]
        kinds.add((convex, chord is not None))
        want = _plain_remove(ref, v)
        assert remove_vertex(m, v) == want
        assert _state(m) == _state(ref)
    m.check_invariants()
    assert (True, False) in kinds and (False, False) in kinds
    if seed % 2:
        assert any(chord for _, chord in kinds)  # straight boundary runs on the lattice


def test_star_walk_refuses_what_the_plain_walk_refuses():
    m = ms.grid(4)
    inner = [v for v in range(m.n_points) if m.is_interior_vertex(v)]
    for v in inner:
        for w in m.neighbors(v):  # a mark on each edge at v in turn
            e = m.edge_between(v, w)
            m.mark_edge(e, CURVE, 0)
            assert m.removal_star(v) is None and _plain_star_polygon(m, v) is None
            m.cons[e] = m.cons[m.twin[e]] = 0
        assert m.removal_star(v) is not None
    # A mark on the far side of the star only moves with the removal.
    m.mark_edge(m.edge_between(6, 7), CURVE, 2)
    assert m.removal_star(12) is not None


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 12), st.booleans())
def test_cached_ear_powers_are_the_plain_powers(seed, n, snapped):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    pts = np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0.3, 1.0, (n, 1))
    if snapped:
        pts = np.round(pts * 4) / 4
    m = TriMesh(np.vstack([pts, rng.uniform(-0.1, 0.1, (1, 2))]), np.zeros((0, 3), dtype=int))
    poly = list(range(n))
    corner, power, convex = _ears(m, poly, n)
    bits = [float(p).hex() for p in power]
    assert bits == [float(_power(m, poly, i, n)).hex() for i in range(n)]
    # The certificate: every ear is strictly counter-clockwise (exactly, and
    # its floating-point determinant, which the power divides by, positive).
    ccw = []
    for i in range(n):
        a, b, c = m.point(poly[i - 1]), m.point(poly[i]), m.point(poly[(i + 1) % n])
        left, right = (b[0] - a[0]) * (c[1] - a[1]), (b[1] - a[1]) * (c[0] - a[0])
        ccw.append(left - right > 0.0 and orient2d(*a, *b, *c) > 0)
    assert convex == all(ccw)
    # After a cut, the two changed ears again score as _power says.
    while len(poly) > 4:
        i = int(rng.integers(len(poly)))
        del poly[i], corner[i], power[i]
        i %= len(poly)
        _rescore(corner, power, i)
        assert [float(p).hex() for p in power] == [
            float(_power(m, poly, k, n)).hex() for k in range(len(poly))
        ]


def test_closest_first_is_the_plain_sort():
    rng = np.random.default_rng(3)
    d = np.round(rng.random(200), 1)  # many ties: the id decides
    d[::17] = np.nan
    lim = rng.random(200)
    lim[::5] = d[::5]  # exactly at the limit: stays
    ids = rng.permutation(1000)[:200]
    want = sorted((float(a), int(v)) for v, a, b in zip(ids, d, lim, strict=True) if a < b)
    for cand in (ids, ids.tolist(), iter(ids.tolist())):
        assert _closest_first(cand, d, lim) == want
    assert _closest_first(ids.tolist(), d.tolist(), lim.tolist()) == want
    with pytest.raises(InvalidOptionError, match="3 candidates, 2 distances"):
        remove_near_curve(ms.grid(3), [4, 5, 6], [0.1, 0.2], [0.5, 0.5, 0.5])
