"""Max-min-angle smoothing: finds the optimum, respects pins, never inverts."""

import copy
import math

import numpy as np
import pytest
import triangle
from hypothesis import given, settings
from hypothesis import strategies as st
from kernel_reference import plain_fan as _plain_fan
from meshes_small import shake_interior

from pvcurveinsert.core import smooth
from pvcurveinsert.core.quality import mesh_min_angle, tri_min_angle
from pvcurveinsert.core.smooth import min_norm_direction, smooth_vertices
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    CURVE,
    V_BOUNDARY,
    V_CURVE,
    V_FROZEN,
    V_MOVED,
    V_REMOVED,
    TriMesh,
)


def star_mesh(ring, centre):
    """Fan of triangles from `centre` (vertex n) to the closed polygon `ring`."""
    n = len(ring)
    return TriMesh(list(ring) + [centre], [[n, k, (k + 1) % n] for k in range(n)])


def hexagon(centre):
    ring = [[math.cos(k * math.pi / 3), math.sin(k * math.pi / 3)] for k in range(6)]
    return star_mesh(ring, centre)


@pytest.mark.parametrize("start", [(0.3, 0.1), (-0.55, 0.35), (0.0, -0.7), (0.02, 0.0)])
def test_displaced_hexagon_centre_returns_to_the_centre(start):
    m = hexagon(list(start))
    assert smooth_vertices(m, [6]) == [6]
    assert math.hypot(*m.point(6)) < 1e-3
    assert mesh_min_angle(m) > 59.9
    assert m.vflag[6] & V_MOVED
    m.check_invariants()


def test_optimal_star_does_not_move():
    m = hexagon([0.0, 0.0])
    assert smooth_vertices(m, [6]) == []
    assert m.point(6) == (0.0, 0.0)
    assert not m.vflag[6] & V_MOVED


@pytest.mark.parametrize("flag", [V_FROZEN, V_BOUNDARY, V_CURVE, V_REMOVED])
def test_pinned_vertices_do_not_move(flag):
    m = hexagon([0.3, 0.1])
    m.vflag[6] |= flag
    assert smooth_vertices(m, [6]) == []
    assert m.point(6) == (0.3, 0.1)


def test_vertex_on_a_constrained_edge_or_rim_does_not_move():
    m = hexagon([0.3, 0.1])
    m.mark_edge(m.find_edge(6, 0), CURVE, 0)
    assert smooth_vertices(m, [6, 0, 1, 99]) == []  # ring vertices lie on the rim
    assert m.point(6) == (0.3, 0.1)


def test_threshold_leaves_good_stars_alone():
    m = hexagon([0.1, 0.0])
    low = mesh_min_angle(m)
    assert 50 < low < 60
    assert smooth_vertices(m, [6], threshold=low) == []  # not below: keep it
    assert m.point(6) == (0.1, 0.0)
    assert smooth_vertices(m, [6], threshold=low + 0.01) == [6]
    assert mesh_min_angle(m) > 59.9


def test_min_norm_direction():
    assert min_norm_direction([(3.0, 4.0)]) == (3.0, 4.0)
    assert min_norm_direction([(1.0, 1.0), (1.0, -1.0)]) == pytest.approx((1.0, 0.0))
    assert min_norm_direction([(2.0, 0.0), (3.0, 1.0)]) == (2.0, 0.0)
    # Origin inside the triangle of gradients: the vertex is optimal.
    assert min_norm_direction([(1.0, 0.0), (-1.0, 1.0), (-1.0, -1.0)]) == (0.0, 0.0)
    # Four gradients in a half-plane: the closest hull edge wins.
    d = min_norm_direction([(1.0, 2.0), (1.0, -2.0), (3.0, 0.5), (2.0, -1.0)])
    assert d == pytest.approx((1.0, 0.0))


def test_smoothing_a_perturbed_mesh_raises_its_minimum_angle():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    out = triangle.triangulate({"vertices": pts}, "qa0.01")
    m = TriMesh(out["vertices"], out["triangles"])
    rng = np.random.default_rng(0)
    interior = [v for v in range(m.n_points) if m.is_interior_vertex(v)]
    for v in interior:  # shake each vertex a little inside its star
        x, y = m.point(v)
        for _ in range(20):
            dx, dy = rng.normal(scale=0.02, size=2)
            m.set_point(v, x + dx, y + dy)
            if all(tri_min_angle(m, t) > 1.0 and m.area2(t) > 0 for t in m.star(v)):
                break
            m.set_point(v, x, y)
    m.check_invariants()
    before = mesh_min_angle(m)
    moved = smooth_vertices(m, interior)
    m.check_invariants()
    assert moved and set(moved) <= set(interior)
    assert mesh_min_angle(m) > before + 5.0


@settings(max_examples=60, deadline=None)
@given(
    st.integers(3, 9),
    st.lists(st.floats(0.3, 3.0), min_size=9, max_size=9),
    st.lists(st.floats(-0.4, 0.4), min_size=9, max_size=9),
    st.floats(-0.6, 0.6),
    st.floats(-0.6, 0.6),
)
def test_random_stars_never_invert_and_never_get_worse(n, radii, jitter, cx, cy):
    step = 2 * math.pi / n
    ring = [
        [
            radii[k] * math.cos(k * step + jitter[k] * step),
            radii[k] * math.sin(k * step + jitter[k] * step),
        ]
        for k in range(n)
    ]
    centre = [cx * min(radii[:n]), cy * min(radii[:n])]
    m = star_mesh(ring, centre)
    if any(m.orient(n, k, (k + 1) % n) <= 0 for k in range(n)):
        return  # the centre is not in the kernel: not a valid mesh
    before = mesh_min_angle(m)
    moved = smooth_vertices(m, [n], max_iterations=30)
    m.check_invariants()
    after = mesh_min_angle(m)
    if moved:
        assert after > before
    else:
        assert after == before and m.point(n) == tuple(centre)


# ---------------------------------------------------------------- fast paths
# The sweeps skip work that cannot change the result: vertices whose stars
# are known to be at least the threshold, vertices tried before whose
# neighbours have not moved since, fans walked only when needed.  These
# tests compare the shortcuts with the plain computation.


def _shaken_square(seed: int, scale: float = 0.02) -> TriMesh:
    """Triangle's mesh of the unit square, boundary flagged, interior vertices shaken."""
    box = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    out = triangle.triangulate(
        {"vertices": box, "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}, "pq30a0.003"
    )
    m = TriMesh(out["vertices"], out["triangles"])
    for e in range(len(m.tv)):
        if m.twin[e] < 0:
            m.cons[e] = BOUNDARY
            for v in m.edge_vertices(e):
                m.vflag[v] |= V_BOUNDARY
    return shake_interior(m, seed, scale)


def _plain_sweeps(m: TriMesh, vertices, threshold, passes=3):
    """smooth_vertices without a shortcut: every free vertex tried in every sweep."""
    fans = [(v, *_plain_fan(m, v)) for v in dict.fromkeys(vertices)]
    moved = {}
    for _ in range(passes):
        changed = False
        for v, fan, axis in fans:
            if fan is not None and smooth._optimise(m, v, fan, 20, threshold, axis)[0]:
                changed = True
                moved.setdefault(v)
        if not changed:
            break
    return list(moved)


def _star_low(m: TriMesh, v: int) -> float:
    """Smallest angle (degrees) of v's star as the optimisation computes it."""
    fan, _ = _plain_fan(m, v)
    xs, ys = [m.px[w] for w in fan], [m.py[w] for w in fan]
    angles, _, _ = smooth._star_angles(m.px[v], m.py[v], xs[0], ys[0], smooth._links(xs, ys))
    return math.degrees(min(angles))


def _thresholds(m: TriMesh, vertices) -> list:
    """No threshold, one too small for the sine filter, and two exactly at a
    star's smallest angle (ties with the exact test)."""
    lows = sorted(_star_low(m, v) for v in vertices if _plain_fan(m, v)[0] is not None)
    return [None, 0.001, lows[len(lows) // 3], lows[len(lows) // 2]]


@pytest.mark.parametrize("seed", range(4))
def test_sweeps_match_the_plain_sweeps(seed):
    base = _shaken_square(seed)
    cands = list(range(base.n_points))
    for threshold in _thresholds(base, cands):
        fast, plain = copy.deepcopy(base), copy.deepcopy(base)
        assert smooth_vertices(fast, cands, threshold=threshold) == _plain_sweeps(
            plain, cands, threshold
        )
        assert [c.hex() for c in fast.px + fast.py] == [c.hex() for c in plain.px + plain.py]


def test_known_good_vertices_would_not_move(monkeypatch):
    """Whenever the set of skipped vertices changes, each of them has a star
    whose smallest angle passes the optimisation's own test."""
    checks = []

    class Checked(smooth._Good):
        def __init__(self, mesh, vertices, threshold):
            self.mesh = mesh
            super().__init__(mesh, vertices, threshold)
            self.check()

        def check(self):
            for u in self:
                assert _star_low(self.mesh, u) >= self.threshold
            checks.append(len(self))

        def stayed(self, v, low):
            super().stayed(v, low)
            self.check()

        def moved(self, v, fan, low):
            super().moved(v, fan, low)
            self.check()

    monkeypatch.setattr(smooth, "_Good", Checked)
    m = _shaken_square(5)
    interior = [v for v in range(m.n_points) if m.is_interior_vertex(v)]
    for threshold in _thresholds(m, interior)[2:]:
        assert smooth_vertices(copy.deepcopy(m), interior, threshold=threshold)
    assert len(checks) > 20 and max(checks) > 10


def test_clearly_good_stars_is_the_sine_test_of_each_live_triangle():
    m = _shaken_square(2)
    v = next(v for v in range(m.n_points) if m.is_interior_vertex(v))
    smooth_vertices(m, [v])  # moved: its old triangles are gone, the slots reused
    w = m.neighbors(v)[0]
    # A dead slot still holding a sliver at w must not count.
    m.free.append(m.n_triangles)
    m.tv.extend((w, v, m.neighbors(v)[1]))
    m.twin.extend((-1, -1, -1))
    m.cons.extend((0, 0, 0))
    m.ecurve.extend((-1, -1, -1))
    m.alive.append(False)
    m.tsrc.append(-1)
    cands = [u for u in range(m.n_points) if u != v]
    for threshold in (10.0, 25.0, 30.0, 35.0):
        s2 = smooth._sin2_bound(threshold)
        want = []
        for u in cands:
            ok = True
            for t in m.star(u):
                a, b, c = m.tri(t)
                pa, pb, pc = m.point(a), m.point(b), m.point(c)
                ok = ok and smooth._clearly_above(*pa, [pb[0], pc[0]], [pb[1], pc[1]], s2)
            want.append(ok)
        assert smooth._clearly_good_stars(m, cands, s2) == want
        assert any(want) and not all(want)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 9), st.floats(5.0, 45.0))
def test_triangles_above_tests_each_triangle_as_clearly_above(seed, n, threshold):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    r = rng.uniform(0.5, 1.5, n)
    xs = (r * np.cos(ang)).tolist()
    ys = (r * np.sin(ang)).tolist()
    xs.append(xs[0])
    ys.append(ys[0])
    x, y = rng.uniform(-0.3, 0.3, 2).tolist()
    s2 = smooth._sin2_bound(threshold)
    got = smooth._triangles_above(x, y, xs, ys, s2)
    assert got == [smooth._clearly_above(x, y, xs[k : k + 2], ys[k : k + 2], s2) for k in range(n)]
    assert all(got) == smooth._clearly_above(x, y, xs, ys, s2)


def test_fan_walk_stops_at_a_mark_on_any_edge_at_the_vertex():
    m = _shaken_square(1)
    v = next(v for v in range(m.n_points) if m.is_interior_vertex(v))
    assert smooth._fan(m, v) == _plain_fan(m, v) != (None, None)
    for w in m.neighbors(v):
        e = m.edge_between(v, w)
        m.mark_edge(e, CURVE, 0)
        assert smooth._fan(m, v) == (None, None) == _plain_fan(m, v)
        m.cons[e] = m.cons[m.twin[e]] = 0
    far = m.edge_between(*m.neighbors(v)[:2])  # opposite v: no wall for v
    m.mark_edge(far, CURVE, 0)
    assert smooth._fan(m, v) == _plain_fan(m, v) != (None, None)


def test_a_move_drops_the_neighbours_of_each_failing_triangle():
    m = hexagon([0.45, 0.1])  # triangles 0 (v, 0, 1) and 5 (v, 5, 0) are poor
    fan, _ = smooth._fan(m, 6)
    threshold = 40.0
    xs, ys = [m.px[w] for w in fan], [m.py[w] for w in fan]
    ok = smooth._triangles_above(m.px[6], m.py[6], xs, ys, smooth._sin2_bound(threshold))
    assert not all(ok) and any(ok)
    good = smooth._Good(m, [], threshold)
    good.update(range(7))
    good.moved(6, fan, math.radians(threshold) * 0.5)
    dropped = {fan[k] for k in range(6) if not ok[k]} | {fan[k + 1] for k in range(6) if not ok[k]}
    assert good == set(range(6)) - dropped
    # A star whose smallest angle clears the threshold by the margin keeps everyone.
    good.update(range(6))
    good.moved(6, fan, good.safe)
    assert good == set(range(7))
    good.moved(6, fan, good.safe * (1.0 - 1e-12))  # just below: each triangle is tested
    assert good == set(range(6)) - dropped


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 100_000), st.floats(1e-2, 60.0))
def test_angles_from_any_corner_agree_far_within_the_margin(seed, smallest):
    """The margin of 1e-9 that lets the angles computed from one vertex vouch
    for its neighbours: the same triangle's angles computed from each of its
    corners differ by far less."""
    rng = np.random.default_rng(seed)
    # A triangle with a prescribed smallest angle, anywhere, in any size.
    a = math.radians(smallest)
    b = rng.uniform(a, (math.pi - a) / 2 + a)
    scale = 10.0 ** rng.uniform(-4, 1)
    o = rng.uniform(-1, 1, 2) * 10.0 ** rng.uniform(-3, 0)
    p = o + scale * np.array([1.0, 0.0])
    q = o + scale * math.sin(b) / math.sin(a + b) * np.array([math.cos(a), math.sin(a)])
    pts = [tuple(o.tolist()), tuple(p.tolist()), tuple(q.tolist())]
    per_corner = {}
    for k in range(3):
        (x, y), (ax, ay), (bx, by) = pts[k], pts[(k + 1) % 3], pts[(k + 2) % 3]
        angles, _, _ = smooth._star_angles(x, y, ax, ay, smooth._links([ax, bx], [ay, by]))
        for j, angle in enumerate(angles):  # at the centre, p, q
            per_corner.setdefault((k + j) % 3, []).append(angle)
    for values in per_corner.values():
        assert max(values) - min(values) <= 1e-11 * min(values)
