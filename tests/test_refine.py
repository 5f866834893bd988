"""Local refinement: fixes bad cells, never splits walls, always terminates."""

import math
import random

import numpy as np
import pytest
import triangle
from hypothesis import given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.quality import mesh_min_angle, tri_min_angle
from pvcurveinsert.core.refine import RefineResult, refine
from pvcurveinsert.core.swap import delaunay_swap
from pvcurveinsert.core.trimesh import BOUNDARY, CURVE, V_BOUNDARY, V_INSERTED, V_REFINED, TriMesh

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)


def quality_mesh(area=0.004, angle=30):
    out = triangle.triangulate({"vertices": SQUARE}, f"q{angle}a{area}")
    return TriMesh(out["vertices"], out["triangles"])


def split_near_edge(m, x, y, frac=0.02):
    """1->3 split of the cell at (x, y) by a point very close to one of its edges."""
    t, _, _ = m.locate(x, y)
    a, b, c = m.tri(t)
    px = (1 - frac) * 0.5 * (m.px[a] + m.px[b]) + frac * m.px[c]
    py = (1 - frac) * 0.5 * (m.py[a] + m.py[b]) + frac * m.py[c]
    v = m.add_point(px, py)
    return m.replace([t], [(a, b, v), (b, c, v), (c, a, v)])


def wall_edges(m):
    return sorted(m.constrained_edges(CURVE | BOUNDARY))


def test_bad_cells_among_good_ones_get_fixed():
    m = quality_mesh()
    good = mesh_min_angle(m)
    assert good >= 30
    new = split_near_edge(m, 0.5, 0.5)
    assert mesh_min_angle(m) < 5
    walls = wall_edges(m)
    r = refine(m, new)
    m.check_invariants()
    assert isinstance(r, RefineResult)
    assert r.new_vertices and r.unresolved_triangles == [] and not r.capped
    assert mesh_min_angle(m) >= 25.65
    assert all(m.vflag[v] & V_INSERTED and m.vflag[v] & V_REFINED for v in r.new_vertices)
    assert all(m.alive[t] for t in r.created_triangles)
    assert wall_edges(m) == walls


def test_only_seeded_cells_are_refined():
    m = quality_mesh()
    near = split_near_edge(m, 0.3, 0.3)
    far = split_near_edge(m, 0.7, 0.7)
    far_tris = sorted(m.tri(t) for t in far)
    r = refine(m, near)
    assert r.unresolved_triangles == []
    assert sorted(m.tri(t) for t in far if m.alive[t]) == far_tris
    assert min(tri_min_angle(m, t) for t in far) < 5  # still bad: never seeded
    m.check_invariants()


def test_good_seeds_are_left_alone():
    m = quality_mesh()
    before = m.arrays()[1].tolist()
    r = refine(m, m.alive_triangles())
    assert r.new_vertices == [] and r.unresolved_triangles == []
    assert m.arrays()[1].tolist() == before


def corner_mesh(degrees):
    """Two curve edges from (0, 0) at `degrees` apart inside a larger square."""
    theta = math.radians(degrees)
    pts = np.array(
        [[-2, -2], [3, -2], [3, 3], [-2, 3], [0, 0], [1, 0], [math.cos(theta), math.sin(theta)]]
    )
    segs = [[0, 1], [1, 2], [2, 3], [3, 0]]
    out = triangle.triangulate({"vertices": pts, "segments": segs + [[4, 5], [4, 6]]}, "pa0.3")
    return TriMesh(out["vertices"], out["triangles"], constrained_edges=[[4, 5], [4, 6]])


def test_sharp_polyline_corner_stays_unresolved_without_looping():
    m = corner_mesh(10)
    curve = sorted(m.constrained_edges(CURVE))
    r = refine(m, m.alive_triangles())
    m.check_invariants()
    assert sorted(m.constrained_edges(CURVE)) == curve
    assert not r.capped and len(r.new_vertices) < 200
    corner = [t for t in r.unresolved_triangles if 4 in m.tri(t)]
    assert corner, "the 10 degree corner cell must be reported"
    t = corner[0]
    assert tri_min_angle(m, t) == pytest.approx(10, abs=1e-6)
    # Unresolved cells are live and really bad.
    assert all(m.alive[t] and tri_min_angle(m, t) < 25.65 for t in r.unresolved_triangles)


def test_protection_off_still_terminates_and_keeps_the_curve():
    m = corner_mesh(10)
    curve = sorted(m.constrained_edges(CURVE))
    r = refine(m, m.alive_triangles(), protect_input_angles=False)
    m.check_invariants()
    assert sorted(m.constrained_edges(CURVE)) == curve
    assert any(4 in m.tri(t) for t in r.unresolved_triangles)


def test_point_cap_is_respected():
    rng = np.random.default_rng(2)
    out = triangle.triangulate({"vertices": np.vstack([SQUARE, rng.random((60, 2))])}, "")
    m = TriMesh(out["vertices"], out["triangles"])
    r = refine(m, m.alive_triangles(), max_points=3)
    assert len(r.new_vertices) == 3 and r.capped and r.unresolved_triangles
    m.check_invariants()
    r = refine(m, m.alive_triangles(), max_points=0)
    assert r.new_vertices == [] and r.capped


def test_size_criterion_refines_large_cells():
    m = quality_mesh(area=0.05)
    n0 = m.n_points
    r = refine(m, m.alive_triangles(), size=lambda xy: 0.05)
    m.check_invariants()
    assert len(r.new_vertices) > n0  # much finer now
    assert mesh_min_angle(m) >= 25.65 or r.unresolved_triangles
    r2 = refine(quality_mesh(area=0.05), range(10))  # size off: nothing to do
    assert r2.new_vertices == []


def random_mesh(seed, n_points, n_curve):
    """Delaunay mesh of random points with a random chain of interior edges as curve."""
    rng = np.random.default_rng(seed)
    out = triangle.triangulate({"vertices": np.vstack([SQUARE, rng.random((n_points, 2))])}, "")
    m = TriMesh(out["vertices"], out["triangles"])
    r = random.Random(seed)
    v = r.randrange(4, m.n_points)
    for _ in range(n_curve):
        w = r.choice(m.neighbors(v))
        e = m.edge_between(v, w)
        if m.twin[e] >= 0:
            m.mark_edge(e, CURVE, 0)
        v = w
    return m


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 100_000), st.integers(5, 40), st.integers(0, 25), st.booleans())
def test_random_meshes_stay_valid_and_keep_their_walls(seed, n_points, n_curve, scramble):
    m = random_mesh(seed, n_points, n_curve)
    if scramble:  # not Delaunay any more: cavities may then be rejected
        r = random.Random(seed)
        for _ in range(3 * n_points):
            e = r.randrange(3 * m.n_triangles)
            if m.alive[e // 3] and m.flippable(e):
                m.flip(e)
    else:
        delaunay_swap(m, m.alive_triangles())
    walls = wall_edges(m)
    res = refine(m, m.alive_triangles(), max_points=500)
    m.check_invariants()
    assert wall_edges(m) == walls
    assert not res.capped
    bad = {t for t in m.alive_triangles() if tri_min_angle(m, t) < 25.65}
    assert set(res.unresolved_triangles) == bad  # everything bad is reported


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 100_000), st.integers(5, 40), st.integers(0, 25))
def test_never_worsen_keeps_the_minimum_angle(seed, n_points, n_curve):
    m = random_mesh(seed, n_points, n_curve)
    before = mesh_min_angle(m)
    walls = wall_edges(m)
    refine(m, m.alive_triangles(), never_worsen=True, max_points=500)
    m.check_invariants()
    assert wall_edges(m) == walls
    assert mesh_min_angle(m) >= min(before, 25.65) - 1e-9


def test_points_are_never_inserted_beyond_a_wall():
    # A long thin triangle under a curve edge: its circumcentre lies across
    # the curve, so the only candidates are blocked or encroaching.
    pts = [[-3, -3], [4, -3], [4, 3], [-3, 3], [0, 0], [1, 0], [0.5, -0.05]]
    out = triangle.triangulate(
        {"vertices": np.array(pts, float), "segments": [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5]]},
        "p",
    )
    m = TriMesh(out["vertices"], out["triangles"], constrained_edges=[[4, 5]])
    sliver = [t for t in m.alive_triangles() if set(m.tri(t)) == {4, 5, 6}]
    assert sliver
    r = refine(m, sliver)
    m.check_invariants()
    assert m.find_edge(4, 5) >= 0 or m.find_edge(5, 4) >= 0
    assert r.new_vertices == [] and r.rejected == 3  # circumcentre and both off-centres
    assert r.unresolved_triangles == sliver


def _jittered_grid(seed: int, n: int = 14) -> TriMesh:
    rng = random.Random(seed)
    pts = []
    for j in range(n):
        for i in range(n):
            inner = 0 < i < n - 1 and 0 < j < n - 1
            dx, dy = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)) if inner else (0.0, 0.0)
            pts.append([i + dx, j + dy])
    cells = [k for k in range(n * n - n) if k % n < n - 1]
    tris = [[k, k + 1, k + n + 1] for k in cells] + [[k, k + n + 1, k + n] for k in cells]
    return TriMesh(pts, tris)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_vectorised_seed_filter_changes_nothing(monkeypatch, seed):
    import pvcurveinsert.core.refine as refine_module

    results = []
    for vector_from in (refine_module._VECTOR_FROM, 10**9):
        monkeypatch.setattr(refine_module, "_VECTOR_FROM", vector_from)
        m = _jittered_grid(seed)
        r = refine(m, range(m.n_triangles), min_angle=25.0, max_points=200)
        results.append((r.new_vertices, r.unresolved_triangles, m.tv, m.px, m.py))
    assert len(results[0][0]) > 0  # the grid had bad triangles to refine
    assert results[0] == results[1]


def test_seed_filter_keeps_every_triangle_at_or_below_the_target():
    from pvcurveinsert.core.refine import _maybe_bad

    m = _jittered_grid(5)
    seeds = list(range(m.n_triangles))
    for target in sorted({tri_min_angle(m, t) for t in seeds})[::7]:
        # Triangles exactly at the target are not bad (strictly below is), so the
        # filter may keep them; it must keep every one strictly below.
        kept = set(_maybe_bad(m, seeds, target, None))
        assert {t for t in seeds if tri_min_angle(m, t) < target} <= kept
        assert all(tri_min_angle(m, t) <= target + 1e-6 for t in kept)
    assert _maybe_bad(m, [3, 3, -1, 10**6, 2], 25.0, lambda p: 1.0) == [3, 2]


def _boundary_sliver(height: float) -> TriMesh:
    """The unit square with vertex 4 at (0.5, height) over the bottom side: cell 3 a sliver."""
    pts = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, height]]
    return TriMesh(pts, [[0, 4, 3], [4, 1, 2], [4, 2, 3], [0, 1, 4]])


def test_a_sliver_on_a_boundary_side_gets_the_side_split():
    """A vertex 1e-9 over a boundary edge (a curve point kept where it is): the edge is
    halved towards it until no cell is near-degenerate; the new points lie on the side."""
    m = _boundary_sliver(1e-9)
    assert mesh_min_angle(m) < 1e-6
    assert refine(m, range(4)).new_vertices == []  # off by default: the walls stay whole
    r = refine(m, range(4), split_slivers=True)
    m.check_invariants()
    assert mesh_min_angle(m) > 1.0
    on_side = [v for v in r.new_vertices if m.py[v] == 0.0]
    assert on_side and all(0.0 < m.px[v] < 1.0 for v in on_side)
    assert all(m.vflag[v] & V_BOUNDARY for v in on_side)


def test_an_ordinary_bad_cell_on_the_boundary_keeps_the_boundary_whole():
    """A 5-degree cell is refined or reported; its boundary side is not split."""
    m = _boundary_sliver(0.5 * math.tan(math.radians(5.0)))
    r = refine(m, range(4), split_slivers=True)
    m.check_invariants()
    assert not [v for v in r.new_vertices if m.py[v] == 0.0]
