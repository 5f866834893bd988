"""The fast paths of smoothing and TriMesh construction agree with the plain ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pvcurveinsert.core import smooth
from pvcurveinsert.core.trimesh import NEXT, PREV, TriMesh


def _fan(n: int, rng: np.random.Generator) -> TriMesh:
    """A closed star of n triangles around a perturbed centre vertex."""
    step = 2.0 * math.pi / n
    a = step * np.arange(n) + rng.uniform(-0.3 * step, 0.3 * step, n)
    r = rng.uniform(0.6, 1.4, n)
    ring = np.column_stack([r * np.cos(a), r * np.sin(a)])
    centre = rng.uniform(-0.2, 0.2, 2)
    tris = [[n, k, (k + 1) % n] for k in range(n)]
    return TriMesh(np.vstack([ring, centre]), tris)


def _star_ring(mesh: TriMesh, v: int) -> list[tuple[int, int]]:
    out = []
    for t in mesh.star(v):
        j = mesh.local_index(t, v)
        out.append((mesh.tv[3 * t + NEXT[j]], mesh.tv[3 * t + PREV[j]]))
    return out


@pytest.mark.parametrize("seed", range(20))
def test_free_ring_matches_star_walk(seed):
    rng = np.random.default_rng(seed)
    mesh = _fan(int(rng.integers(4, 10)), rng)
    v = mesh.n_points - 1
    assert smooth._free_ring(mesh, v) == _star_ring(mesh, v)


def test_free_ring_refuses_rim_vertex():
    mesh = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    assert smooth._free_ring(mesh, 0) is None


@pytest.mark.parametrize("seed", range(200))
def test_clearly_above_implies_exact_test(seed):
    rng = np.random.default_rng(seed)
    mesh = _fan(int(rng.integers(4, 10)), rng)
    v = mesh.n_points - 1
    px, py = mesh.px, mesh.py
    ring = [(px[p], py[p], px[q], py[q]) for p, q in smooth._free_ring(mesh, v)]
    angles, _ = smooth._star_angles(px[v], py[v], ring)
    low = math.degrees(min(angles))
    for threshold in (low - 1e-3, low, low + 1e-3, 20.0, 30.0):
        if smooth._clearly_above(px[v], py[v], ring, threshold):
            assert low >= threshold
    assert smooth._clearly_above(px[v], py[v], ring, low - 1e-3)
    assert not smooth._clearly_above(px[v], py[v], ring, low + 1e-3)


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
