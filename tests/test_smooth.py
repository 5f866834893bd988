"""Max-min-angle smoothing: finds the optimum, respects pins, never inverts."""

import math

import numpy as np
import pytest
import triangle
from hypothesis import given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.quality import mesh_min_angle, tri_min_angle
from pvcurveinsert.core.smooth import min_norm_direction, smooth_vertices
from pvcurveinsert.core.trimesh import (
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
