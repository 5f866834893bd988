"""The fast paths of smoothing agree with the plain computations they replace.

Smoothing must give bit-for-bit the results of the straightforward method, so
each shortcut is checked against a plain version: the fan walk against
``TriMesh.star``, the shared-side angle/gradient evaluation against the
per-triangle formulas, the inlined orientation filter against ``orient2d``, and whole smoothing runs
with every shortcut switched off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import triangle
from kernel_reference import star_ring as _star_ring
from meshes_small import shake_interior

from pvcurveinsert.core import smooth
from pvcurveinsert.core.predicates import orient2d
from pvcurveinsert.core.trimesh import BOUNDARY, CURVE, NEXT, PREV, V_BOUNDARY, TriMesh


def _fan(n: int, rng: np.random.Generator) -> TriMesh:
    """A closed star of n triangles around a perturbed centre vertex."""
    step = 2.0 * math.pi / n
    a = step * np.arange(n) + rng.uniform(-0.3 * step, 0.3 * step, n)
    r = rng.uniform(0.6, 1.4, n)
    ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
    centre = rng.uniform(-0.2, 0.2, 2)
    tris = [[n, k, (k + 1) % n] for k in range(n)]
    return TriMesh(np.vstack([ring, centre]), tris)


def _coords(mesh: TriMesh, v: int):
    """(x, y, xs, ys) of v and its fan."""
    ((_, fan, _),) = smooth._fans(mesh, [v])
    return mesh.px[v], mesh.py[v], [mesh.px[w] for w in fan], [mesh.py[w] for w in fan]


def _reference_star_angles(x, y, xs, ys):
    """The per-triangle formulas: every vector and gradient computed afresh."""
    angles, gx, gy = [], [], []
    for ax, ay, bx, by in zip(xs[:-1], ys[:-1], xs[1:], ys[1:], strict=True):
        ux, uy = x - ax, y - ay
        wx, wy = x - bx, y - by
        ex, ey = bx - ax, by - ay
        uu = ux * ux + uy * uy
        ww = wx * wx + wy * wy
        ang_p = math.atan2(ex * uy - ey * ux, ex * ux + ey * uy)
        ang_q = math.atan2(wy * ex - wx * ey, -(wx * ex + wy * ey))
        gpx, gpy = -uy / uu, ux / uu
        gqx, gqy = wy / ww, -wx / ww
        angles += [math.pi - ang_p - ang_q, ang_p, ang_q]
        gx += [-gpx - gqx, gpx, gqx]
        gy += [-gpy - gqy, gpy, gqy]
    return angles, gx, gy


def _bits(values):
    return [float(v).hex() for v in values]


# ----------------------------------------------------------------- fan walk
@pytest.mark.parametrize("seed", range(20))
def test_fan_matches_star_walk(seed):
    rng = np.random.default_rng(seed)
    mesh = _fan(int(rng.integers(4, 10)), rng)
    v = mesh.n_points - 1
    ring = _star_ring(mesh, v)
    assert smooth._fans(mesh, [v]) == [(v, [ring[0][0]] + [q for _, q in ring], None)]


def test_fan_refuses_rim_constrained_and_pinned_vertices():
    mesh = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    assert smooth._fans(mesh, [0, 2, 7, -1]) == []  # rim vertices; out of range
    rng = np.random.default_rng(1)
    mesh = _fan(6, rng)
    mesh.mark_edge(mesh.find_edge(6, 2), CURVE, 0)
    assert smooth._fans(mesh, [6]) == []


def _strip() -> TriMesh:
    """Two rows of squares on y in [0, 2]; the bottom side is a BOUNDARY run."""
    pts = [[i, j] for j in range(3) for i in range(4)]
    tris = []
    for j in range(2):
        for i in range(3):
            a, b = 4 * j + i, 4 * j + i + 1
            c, d = b + 4, a + 4
            tris += [[a, b, c], [a, c, d]]
    mesh = TriMesh(pts, tris)
    for e in range(3 * mesh.n_triangles):
        if mesh.twin[e] < 0:
            mesh.cons[e] = BOUNDARY
    return mesh


def test_boundary_vertex_slides_along_its_side():
    mesh = _strip()
    mesh.vflag[1] |= V_BOUNDARY
    mesh.set_point(1, 1.3, 0.0)
    ((v, fan, axis),) = smooth._fans(mesh, [1])
    assert (v, axis) == (1, 0)  # x may change
    assert fan == [2, 6, 5, 0]  # counter-clockwise from the boundary neighbour after v
    assert smooth.smooth_vertices(mesh, [1]) == [1]
    x, y = mesh.point(1)
    assert y == 0.0 and abs(x - 1.0) < 0.05
    mesh.check_invariants()


# ------------------------------------------------------- angle evaluation
@pytest.mark.parametrize("seed", range(40))
def test_star_angles_match_the_per_triangle_formulas_exactly(seed):
    rng = np.random.default_rng(seed)
    mesh = _fan(int(rng.integers(3, 10)), rng)
    x, y, xs, ys = _coords(mesh, mesh.n_points - 1)
    links = smooth._links(xs, ys)
    got = smooth._star_angles(x, y, xs[0], ys[0], links)
    want = _reference_star_angles(x, y, xs, ys)
    assert [_bits(a) for a in got] == [_bits(a) for a in want]


@pytest.mark.parametrize("seed", range(40))
def test_star_angles_reject_exactly_when_an_angle_is_not_above_lim(seed):
    rng = np.random.default_rng(seed)
    mesh = _fan(int(rng.integers(3, 10)), rng)
    x, y, xs, ys = _coords(mesh, mesh.n_points - 1)
    links = smooth._links(xs, ys)
    angles, gx, gy = _reference_star_angles(x, y, xs, ys)
    for lim in sorted(angles)[:3] + [min(angles) - 1e-12, -math.inf]:
        got = smooth._star_angles(x, y, xs[0], ys[0], links, lim)
        if min(angles) > lim:
            assert got == (angles, gx, gy)
        else:
            assert got is None
        for k in range(len(links)):
            above = smooth._angles_above(x, y, xs[k], ys[k], links[k], lim)
            assert above == (min(angles[3 * k : 3 * k + 3]) > lim)


def test_star_angles_of_a_degenerate_star():
    xs, ys = [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]
    assert smooth._star_angles(0.0, 0.0, 0.0, 0.0, smooth._links(xs, ys), 0.0) is None


def _near_collinear_cases(rng: np.random.Generator, count: int):
    """(x, y, xs, ys) fans of 3 points whose triangles are nearly or exactly
    degenerate: v on or within a few ulps of the line p-q."""
    for _ in range(count):
        ax, ay, bx, by = rng.uniform(-1.0, 1.0, 4)
        s = rng.choice([0.5, 0.25, 2.0, rng.uniform(-1, 2)])
        x = ax + s * (bx - ax)
        y = ay + s * (by - ay)
        x += rng.integers(-3, 4) * math.ulp(x)
        y += rng.integers(-3, 4) * math.ulp(y)
        cx, cy = rng.uniform(-1.0, 1.0, 2)
        yield x, y, [ax, bx, cx], [ay, by, cy]


def test_inlined_orientation_filter_matches_orient2d():
    rng = np.random.default_rng(5)
    seen = set()
    for x, y, xs, ys in _near_collinear_cases(rng, 3000):
        links = smooth._links(xs, ys)
        want = all(
            orient2d(x, y, xs[k], ys[k], xs[k + 1], ys[k + 1]) > 0 for k in range(len(links))
        )
        assert smooth._all_ccw(x, y, xs, ys, links) == want
        seen.add(want)
    assert seen == {True, False}


def test_angles_above_sure_angle_imply_counter_clockwise():
    """The line search skips the orientation test when every angle exceeds a
    bound >= _SURE_ANGLE; near-degenerate triangles must not slip through."""
    rng = np.random.default_rng(6)
    checked = 0
    slipped = 0  # with a bound of 0 rounding lets some clockwise ones through
    for x, y, xs, ys in _near_collinear_cases(rng, 20000):
        links = smooth._links(xs, ys)
        for k in range(len(links)):
            ccw = orient2d(x, y, xs[k], ys[k], xs[k + 1], ys[k + 1]) > 0
            if smooth._angles_above(x, y, xs[k], ys[k], links[k], smooth._SURE_ANGLE):
                assert ccw
                checked += 1
            elif smooth._angles_above(x, y, xs[k], ys[k], links[k], 0.0):
                slipped += not ccw
    assert checked > 1000
    assert slipped > 0


# ----------------------------------------------------------------- filters
@pytest.mark.parametrize("seed", range(200))
def test_clearly_above_implies_exact_test(seed):
    rng = np.random.default_rng(seed)
    mesh = _fan(int(rng.integers(4, 10)), rng)
    x, y, xs, ys = _coords(mesh, mesh.n_points - 1)
    angles, _, _ = _reference_star_angles(x, y, xs, ys)
    low = math.degrees(min(angles))
    for threshold in (low - 1e-3, low, low + 1e-3, 20.0, 30.0):
        s2 = smooth._sin2_bound(threshold)
        if s2 is not None and smooth._clearly_above(x, y, xs, ys, s2):
            assert low >= threshold
    assert smooth._clearly_above(x, y, xs, ys, smooth._sin2_bound(low - 1e-3))
    assert not smooth._clearly_above(x, y, xs, ys, smooth._sin2_bound(low + 1e-3))


def test_clearly_above_refuses_inverted_triangles():
    # v outside its star: one triangle is clockwise, its angles look fine.
    xs, ys = [1.0, 0.0, -1.0, 0.0, 1.0], [0.0, 1.0, 0.0, -1.0, 0.0]
    s2 = smooth._sin2_bound(1.0)
    assert smooth._clearly_above(0.0, 0.0, xs, ys, s2)
    assert not smooth._clearly_above(1.5, 0.0, xs, ys, s2)


def test_sin2_bound_range():
    assert smooth._sin2_bound(None) is None
    assert smooth._sin2_bound(0.001) is None  # too small for the margin argument
    assert smooth._sin2_bound(90.0) is None
    assert smooth._sin2_bound(30.0) == pytest.approx(0.25)


def _perturbed_square(seed: int, scale: float) -> TriMesh:
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    out = triangle.triangulate({"vertices": pts}, "qa0.004")
    return shake_interior(TriMesh(out["vertices"], out["triangles"]), seed, scale)


def _run(mesh_factory, **kwargs):
    mesh = mesh_factory()
    interior = [v for v in range(mesh.n_points) if mesh.is_interior_vertex(v)]
    moved = smooth.smooth_vertices(mesh, interior, **kwargs)
    return moved, _bits(mesh.px), _bits(mesh.py)


@pytest.mark.parametrize("threshold", [None, 25.0, 33.0])
def test_shortcuts_do_not_change_the_result(monkeypatch, threshold):
    def factory():
        return _perturbed_square(11, 0.02)

    fast = _run(factory, threshold=threshold)
    assert fast[0]  # something moved
    with monkeypatch.context() as m:
        m.setattr(smooth, "_sin2_bound", lambda t: None)  # no filter: exact test only
        m.setattr(smooth, "_SURE_ANGLE", math.inf)  # always the orientation test
        m.setattr(smooth, "_angles_above", lambda *a: True)  # no suspect pre-test
        assert _run(factory, threshold=threshold) == fast


def test_vertex_hint_is_last_triangle():
    rng = np.random.default_rng(3)
    mesh = _fan(7, rng)
    expected = [-1] * mesh.n_points
    for t in range(mesh.n_triangles):
        for k in range(3):
            expected[mesh.tv[3 * t + k]] = t
    assert mesh.vtri == expected
    mesh.check_invariants()


def _grid(n: int) -> TriMesh:
    """A structured n x n grid of squares, each cut into two triangles."""
    ij = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b = ij[:-1, :-1].ravel(), ij[:-1, 1:].ravel()
    c, d = ij[1:, 1:].ravel(), ij[1:, :-1].ravel()
    tris = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0))
    return TriMesh(np.column_stack([x.ravel(), y.ravel()]), tris)


def test_star_walk_is_the_fan_in_order():
    mesh = _grid(4)
    for v in range(mesh.n_points):
        star = mesh.star(v)
        expected = {t for t in range(mesh.n_triangles) if v in mesh.tri(t)}
        assert sorted(star) == sorted(expected)
        for t, u in zip(star[:-1], star[1:], strict=True):
            j = mesh.local_index(t, v)
            assert mesh.twin[3 * t + NEXT[j]] // 3 == u  # counter-clockwise neighbour
        j = mesh.local_index(star[0], v)
        rim = mesh.twin[3 * star[0] + PREV[j]] < 0
        assert rim == (not mesh.is_interior_vertex(v))
