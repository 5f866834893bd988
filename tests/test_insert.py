"""Curve point insertion: 1->3, 2->4, boundary 1->2, reuse, tolerances, errors."""

from __future__ import annotations

import copy
import math

import meshes_small as ms
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.errors import CurveInsertError
from pvcurveinsert.core.insert import (
    _clear_inside,
    _near_edge,
    _near_vertex,
    insert_curve_points,
    insert_point,
)
from pvcurveinsert.core.predicates import orient2d
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    CURVE,
    RIM,
    V_BOUNDARY,
    V_CURVE,
    V_INSERTED,
    TriMesh,
)

TOL = {"vertex_tol": 0.05, "edge_tol": 1e-9, "wall_edge_tol": 0.05}


def star_size(mesh, v):
    return len(mesh.star(v))


def test_inside_triangle_splits_1_to_3():
    m = ms.square2()
    v, reused = insert_point(m, 0.7, 0.2, **TOL)
    m.check_invariants()
    assert (v, reused) == (4, False)
    assert m.n_alive == 4 and star_size(m, v) == 3
    assert m.vflag[v] == V_INSERTED | V_CURVE
    assert m.point(v) == (0.7, 0.2)
    assert math.isclose(ms.total_area2(m), 2.0, rel_tol=1e-12)


def test_on_interior_edge_splits_2_to_4():
    m = ms.square2()
    v, reused = insert_point(m, 0.25, 0.25, **TOL)
    m.check_invariants()
    assert not reused and m.n_alive == 4 and star_size(m, v) == 4
    assert m.is_interior_vertex(v)


def test_near_interior_edge_is_projected():
    m = ms.grid(2)  # diagonal 0-4 from (0, 0) to (1, 1)
    v, _ = insert_point(m, 0.5, 0.5 + 1e-12, **TOL)
    m.check_invariants()
    assert star_size(m, v) == 4
    x, y = m.point(v)
    assert abs(x - 0.5) < 1e-12 and abs(y - 0.5) < 1e-12
    # Beyond edge_tol it is an ordinary 1->3 split at the point itself.
    v, _ = insert_point(m, 1.5, 1.5 + 1e-6, **TOL)
    assert star_size(m, v) == 3 and m.point(v) == (1.5, 1.5 + 1e-6)
    m.check_invariants()


def test_on_boundary_edge_splits_1_to_2():
    m = ms.square2()
    before = ms.boundary_edges(m)
    v, _ = insert_point(m, 0.4, 0.0, **TOL)
    m.check_invariants()
    assert m.n_alive == 3 and star_size(m, v) == 2
    assert m.vflag[v] == V_INSERTED | V_CURVE | V_BOUNDARY
    after = ms.boundary_edges(m)
    assert after == (before - {(0, 1)}) | {(0, v), (v, 1)}
    assert m.cons[m.find_edge(0, v)] == BOUNDARY


def test_near_boundary_edge_is_projected_exactly():
    m = ms.square2()
    v, _ = insert_point(m, 0.6, 0.01, **TOL)  # within wall_edge_tol of y = 0
    m.check_invariants()
    assert m.point(v) == (0.6, 0.0)
    assert not m.is_interior_vertex(v)
    assert math.isclose(ms.total_area2(m), 2.0, rel_tol=1e-12)
    # A slanted boundary edge: projected onto its line (up to rounding).
    m = ms.hexagon_fan()
    x0, y0 = (np.array(m.point(1)) + m.point(2)) / 2
    v, _ = insert_point(m, 0.999 * x0, 0.999 * y0, **TOL)
    m.check_invariants()
    assert not m.is_interior_vertex(v)
    assert abs(m.orient(1, 2, v)) <= 1  # on the line or a rounding off it
    assert math.isclose(ms.total_area2(m), 3 * math.sqrt(3), rel_tol=1e-12)


def test_curve_edge_halves_keep_curve_and_id():
    m = ms.square2()
    m.mark_edge(m.find_edge(0, 2), CURVE, 7)
    v, _ = insert_point(m, 0.3, 0.3 + 1e-3, **TOL)  # near the curve edge: split it
    m.check_invariants()
    for a, b in ((0, v), (v, 2)):
        e = m.find_edge(a, b)
        assert m.cons[e] == CURVE and m.ecurve[e] == 7
        assert m.cons[m.twin[e]] == CURVE
    assert m.cons[m.edge_between(1, v)] == 0


def test_reuse_vertex_exact_and_near():
    m = ms.grid(2)
    v, reused = insert_point(m, 1.0, 1.0, **TOL)
    assert (v, reused) == (4, True)
    assert m.vflag[4] & V_CURVE
    v, reused = insert_point(m, 2.0 - 0.01, 0.02, **TOL)
    assert (v, reused) == (2, True)
    # Without vertex tolerance the point goes in.
    v, reused = insert_point(m, 1.01, 0.999, vertex_tol=0.0, edge_tol=0.0, wall_edge_tol=0.0)
    assert not reused
    m.check_invariants()


def test_outside_raises():
    m = ms.square2()
    with pytest.raises(CurveInsertError, match=r"\(1\.5, 0\.5\) is outside"):
        insert_point(m, 1.5, 0.5, **TOL)


def test_just_outside_is_snapped_onto_the_boundary():
    m = ms.square2()
    v, reused = insert_point(m, 0.3, -1e-12, **TOL)
    m.check_invariants()
    assert not reused and m.point(v) == (0.3, 0.0) and not m.is_interior_vertex(v)
    assert m.vflag[v] & V_BOUNDARY
    assert insert_point(m, 1.0 + 0.01, 1.0 + 0.01, **TOL) == (2, True)  # near corner 2
    with pytest.raises(CurveInsertError, match="outside"):
        insert_point(m, 0.5, 1.06, **TOL)  # beyond wall_edge_tol
    assert math.isclose(ms.total_area2(m), 2.0, rel_tol=1e-12)
    m.check_invariants()


def test_rim_edge_is_not_split():
    m = ms.square2()
    for e in range(6):
        if m.twin[e] < 0:
            m.cons[e] = RIM
    with pytest.raises(CurveInsertError, match="band is too small"):
        insert_point(m, 0.5, 0.0, **TOL)  # exactly on the rim
    with pytest.raises(CurveInsertError, match="band is too small"):
        insert_point(m, 0.5, 0.01, **TOL)  # next to it
    with pytest.raises(CurveInsertError, match="band is too small"):
        insert_point(m, 0.5, -0.01, **TOL)  # just beyond it
    m.check_invariants()
    assert m.n_alive == 2
    v, _ = insert_point(m, 0.5, 0.2, **TOL)  # far enough: fine
    m.check_invariants()


def test_insert_curve_points_chain_dedup_and_closed():
    m = ms.grid(3)
    xy = [(0.5, 0.5), (0.5, 0.5), (1.0, 1.0), (1.02, 1.0), (2.5, 1.5)]
    chain = insert_curve_points(m, xy, 1.0)
    m.check_invariants()
    assert chain == [16, 5, 17, 18]  # (1.02, 1) is off vertex 5: its own vertex
    assert insert_curve_points(m, [(0.5, 0.5), (2.5, 2.5), (0.5, 2.5)], 1.0, closed=True) == [
        16,
        19,
        20,
        16,
    ]
    # A closed chain whose last point repeats the first is not doubled.
    xy = [(0.4, 0.6), (1.6, 0.4), (0.4, 0.6)]
    chain = insert_curve_points(m, xy, np.array([1.0, 1.0, 1.0]), closed=True)
    assert chain[0] == chain[-1] and len(chain) == 3
    m.check_invariants()
    with pytest.raises(CurveInsertError, match="2 curve points but 3 length scales"):
        insert_curve_points(m, [(0.1, 0.1), (0.2, 0.1)], [1.0, 1.0, 1.0])


def test_insert_curve_points_never_moves_a_point():
    m = ms.grid(3)
    # 0.03 from vertex 5 (well within any length-scale tolerance): its own vertex.
    assert insert_curve_points(m, [(1.03, 1.0)], 1.0) == [16]
    assert (m.px[16], m.py[16]) == (1.03, 1.0)
    # A rounding error from vertex 5: on it to the checker's rule, reused.
    assert insert_curve_points(m, [(1.0 + 2e-16, 1.0)], 1.0) == [5]
    # A hair (1e-12) from a boundary edge, in the middle of the curve: kept off it.
    v = insert_curve_points(m, [(0.5, 1.0), (1.5, 1e-12), (2.5, 1.0)], 1.0)[1]
    assert (m.px[v], m.py[v]) == (1.5, 1e-12)
    # The same at an open curve's end (a boundary crossing to a tolerance): on the wall.
    v = insert_curve_points(m, [(2.5, 1e-12), (2.5, 1.5)], 1.0)[0]
    assert (m.px[v], m.py[v]) == (2.5, 0.0)
    m.check_invariants()


def test_triangle_mesh_many_points():
    m = ms.triangle_square(0.01)
    area = ms.total_area2(m)
    t = np.linspace(0.0, 1.0, 60)
    xy = np.column_stack([0.5 + 0.3 * np.cos(2 * np.pi * t), 0.5 + 0.3 * np.sin(2 * np.pi * t)])
    chain = insert_curve_points(m, xy[:-1], 0.05, closed=True)
    m.check_invariants()
    assert chain[0] == chain[-1] and len(set(chain)) == len(chain) - 1
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)


coord = st.integers(0, 64).map(lambda k: k / 64.0)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(coord, coord), min_size=0, max_size=20, unique=True),
    st.lists(
        st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.sampled_from([0, 1, 2])),
        min_size=1,
        max_size=25,
    ),
)
def test_random_insertions_keep_mesh_valid(lattice, inserts):
    pts = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)} | set(lattice)
    m = ms.delaunay(sorted(pts))
    area = ms.total_area2(m)
    for u, w, mode in inserts:
        if mode == 0:  # anywhere (possibly on lattice lines / edges)
            x, y = u, w
        else:  # on an edge of a live triangle, or at a vertex
            t = m.alive_triangles()[int(u * 0.999 * m.n_alive)]
            a, b, _ = m.tri(t)
            s = 0.5 if mode == 1 else round(w)
            x = (1 - s) * m.px[a] + s * m.px[b]
            y = (1 - s) * m.py[a] + s * m.py[b]
        n = m.n_points
        v, reused = insert_point(m, x, y, vertex_tol=1e-3, edge_tol=1e-9, wall_edge_tol=1e-3)
        m.check_invariants()
        assert reused == (v < n)
        assert math.hypot(m.px[v] - x, m.py[v] - y) <= 1e-3
        assert m.vflag[v] & V_CURVE
    assert math.isclose(ms.total_area2(m), area, rel_tol=1e-12)


def test_projection_that_would_invert_a_sliver_keeps_the_point():
    # Curve edge 0-1 with a sliver on its right: apex 3 lies one ulp off the
    # edge's line.  The rounded projection of the point onto 0-1 falls on the
    # wrong side of 3's cell, so the point goes in 1->3 where it is.
    bx, by = 0.9052895150672337, 2.664465020582245
    dx, dy = 0.47100715937274334, 1.3862770745768296
    m = ms.TriMesh([[0, 0], [bx, by], [-1, 2], [dx, dy]], [[0, 1, 2], [1, 0, 3]])
    m.mark_edge(m.find_edge(0, 1), CURVE, 0)
    assert m.orient(0, 1, 3) < 0  # 3 is (barely) right of 0->1
    x, y = 0.312551460148794, 0.9286546918506255
    v, reused = insert_point(m, x, y, **TOL)
    m.check_invariants()
    assert not reused and m.point(v) == (x, y) and len(m.star(v)) == 3
    assert m.cons[m.edge_between(0, 1)] == CURVE


def test_non_convex_mesh_walk_from_far_hint():
    # From the right arm's top cell the straight walk to the left arm leaves
    # the U through the notch; the point is inside all the same.
    m = ms.u_shape()
    t = next(t for t in m.alive_triangles() if set(m.tri(t)) == {6, 7, 8})
    v, reused = insert_point(m, 0.5, 1.8, hint=t, **TOL)
    m.check_invariants()
    assert not reused and m.point(v) == (0.5, 1.8)


def _walled_square(seed):
    """Triangle's mesh of the square with a random walk of curve edges."""
    m = ms.triangle_square(0.01)
    r = np.random.default_rng(seed)
    v = int(r.integers(m.n_points))
    for _ in range(12):
        nb = m.neighbors(v)
        w = nb[int(r.integers(len(nb)))]
        m.mark_edge(m.edge_between(v, w), CURVE, 0)
        v = w
    return m


def test_clear_inside_only_when_nothing_is_near():
    """insert_curve_points' fast path: _clear_inside says True only if the
    plain _near_vertex and _near_edge find nothing, for points right at the
    tolerances (just inside, just outside) of vertices, edges and walls."""
    m = _walled_square(3)
    rng = np.random.default_rng(5)
    tris = m.alive_triangles()
    seen = {True: 0, False: 0}
    found = 0
    for k in range(6000):
        t = tris[int(rng.integers(len(tris)))]
        pa, pb, pc = (np.array(m.point(v)) for v in m.tri(t))
        tols = [float(rng.choice(c)) for c in ([0.0, 0.004, 0.02], [0.0, 1e-9, 1e-3], [0.0, 0.02])]
        w = rng.dirichlet([1, 1, 1])
        p = w[0] * pa + w[1] * pb + w[2] * pc
        if k % 3 == 1:  # at a vertex's tolerance, from its side
            d = p - pa
            p = pa + d / np.linalg.norm(d) * tols[0] * (1 + rng.normal(0, 1e-7))
        elif k % 3 == 2:  # at an edge's tolerance (wall or not)
            u = (pb - pa) / np.linalg.norm(pb - pa)
            s = rng.uniform(0.05, 0.95) * np.linalg.norm(pb - pa)
            e = m.edge_between(*m.tri(t)[:2])
            tol = tols[2] if m.cons[e] else tols[1]
            p = pa + s * u + np.array([-u[1], u[0]]) * tol * (1 + rng.normal(0, 1e-7))
        x, y = float(p[0]), float(p[1])
        a, b, c = (m.point(v) for v in m.tri(t))
        if min(orient2d(*a, *b, x, y), orient2d(*b, *c, x, y), orient2d(*c, *a, x, y)) <= 0:
            continue  # strictly inside t only
        clear = _clear_inside(m, t, x, y, *tols)
        near = _near_vertex(m, t, 0, -1, x, y, tols[0]) >= 0
        near = near or _near_edge(m, t, 0, -1, x, y, tols[1], tols[2])[0] >= 0
        assert not (clear and near), (t, x, y, tols)
        seen[clear] += 1
        found += near
    assert seen[True] > 1000 and seen[False] > 1000 and found > 500


def _plain_insert_curve(mesh, xy, ls, closed=False):
    """insert_curve_points stated plainly: insert_point for every point."""
    chain, hint = [], -1
    for (x, y), h in zip(xy, ls, strict=True):
        v, _ = insert_point(
            mesh, x, y, hint=hint, vertex_tol=0.05 * h, edge_tol=1e-9 * h, wall_edge_tol=0.05 * h
        )
        hint = mesh.vtri[v]
        if not chain or chain[-1] != v:
            chain.append(v)
    if closed and chain and chain[-1] != chain[0]:
        chain.append(chain[0])
    return chain


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.booleans())
def test_insert_curve_points_matches_the_plain_loop(seed, closed):
    """Same chain, same slots, same points and flags as insert_point point by
    point: the fast path for points clear inside a triangle changes nothing,
    with points snapped near vertices and onto (curve) edges mixed in."""
    m = _walled_square(seed)
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 60))
    t = np.linspace(0, 2 * np.pi, n, endpoint=not closed)
    r = rng.uniform(0.1, 0.45)
    xy = np.column_stack([0.5 + r * np.cos(t), 0.5 + 0.8 * r * np.sin(t)])
    ls = rng.uniform(0.02, 0.08, n)
    for k in rng.choice(n, n // 4, replace=False):  # near a vertex, on an edge
        v = int(rng.integers(m.n_points))
        w = m.neighbors(v)[0]
        s = rng.choice([0.0, 0.5, rng.uniform()])
        xy[k] = (1 - s) * np.array(m.point(v)) + s * np.array(m.point(w)) + rng.normal(0, 1e-4, 2)
    ref = copy.deepcopy(m)
    want = _plain_insert_curve(ref, xy.tolist(), ls.tolist(), closed)
    got = insert_curve_points(
        m, xy, ls, closed=closed, vertex_factor=0.05, edge_factor=1e-9, wall_factor=0.05
    )
    assert got == want
    for name in ("tv", "twin", "cons", "ecurve", "alive", "tsrc", "vtri", "free", "px", "py"):
        assert getattr(m, name) == getattr(ref, name), name
    assert m.vflag == ref.vflag and m.vsrc == ref.vsrc


def _ring_grid(n=8):
    """An n x n lattice square with a square hole: walks leave it often."""
    pts = [[i, j] for j in range(n + 1) for i in range(n + 1)]
    tris = []
    for j in range(n):
        for i in range(n):
            if 2 <= i < n - 2 and 2 <= j < n - 2:
                continue
            a = j * (n + 1) + i
            tris += [[a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]]
    return TriMesh(pts, tris)


def test_locate_after_the_rim_matches_the_scan():
    """A walk that meets the rim is answered as the exhaustive scan would:
    inside a triangle, on an edge (the lower of its two triangles), at a
    vertex, outside; from every starting triangle."""
    m = _ring_grid()
    rng = np.random.default_rng(2)
    pts = [tuple(p) for p in rng.uniform(-0.5, 8.5, (40, 2)).tolist()]
    pts += [(i + 0.5, j) for i in range(8) for j in (0, 1, 5, 8)]  # on lattice edges
    pts += [(i + 0.25, i + 0.25) for i in range(8)]  # on diagonals
    pts += [(2.0, 3.0), (6.0, 6.0), (0.0, 0.0)]  # at vertices
    hit_rim = kinds = 0
    seen = set()
    for x, y in pts:
        want = m._locate_scan(x, y)
        for start in m.alive_triangles():
            if m.locate(x, y, start, retry=False)[0] < 0:
                hit_rim += 1
                assert m.locate(x, y, start) == want, (x, y, start)
            got = m.locate(x, y, start)
            assert got[0] == want[0] or want[1] != 0  # in a triangle: the only one
        assert m._locate_off_rim(x, y) == want
        seen.add(want[1] if want[0] >= 0 else -1)
        kinds += 1
    assert seen == {-1, 0, 1, 2} and hit_rim > 100
