"""The removal stage's candidates and limits (remove.removal_limits, remove_near_curves)."""

from __future__ import annotations

import meshes_small as ms
import numpy as np
from shapes import EXAMPLE1_CUBIC, circle

from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.lengthscale import LengthScaleField
from pvcurveinsert.core.remove import removal_limits, remove_near_curve, remove_near_curves
from pvcurveinsert.core.trimesh import V_FROZEN

N = 12  # the grid's cells are unit squares: N x N of them


def _mesh_and_field(n=N):
    mesh = ms.grid(n)
    pts, tris, _ = mesh.arrays()
    rng = np.random.default_rng(3)
    ls = rng.uniform(0.7, 1.3, len(pts))
    return mesh, LengthScaleField(pts, tris, ls)


def _plain_limits(mesh, curves, field, factor):
    """Every free vertex measured exactly, every limit evaluated (the reference)."""
    n = len(mesh.px)
    cand = np.array([v for v in range(n) if not mesh.vflag[v] & V_FROZEN])
    pts = np.column_stack([np.asarray(mesh.px)[cand], np.asarray(mesh.py)[cand]])
    dist, limit = np.full(len(cand), np.inf), np.zeros(len(cand))
    for c in curves:
        s, d = c.closest(pts)
        closer = d < dist
        dist[closer] = d[closer]
        limit[closer] = factor * field(c.xy(s[closer]))
    return cand, dist, limit


def test_limits_are_the_plain_ones_where_they_matter():
    mesh, fld = _mesh_and_field()
    curves = [Curve(EXAMPLE1_CUBIC * [N, 0.9 * N]), Curve(N * circle(radius=0.2), closed=True)]
    factor = 0.5
    reach = factor * float(fld.vertex_ls.max()) * (1.0 + 1e-9)
    cand, dist, limit = removal_limits(mesh, len(mesh.px), curves, fld, factor, reach)
    ref_cand, ref_dist, ref_limit = _plain_limits(mesh, curves, fld, factor)
    np.testing.assert_array_equal(cand, ref_cand)
    near = ref_dist < reach
    assert near.any() and (~near).any()
    np.testing.assert_array_equal(dist[near], ref_dist[near])
    np.testing.assert_array_equal(limit[near], ref_limit[near])
    # Beyond the reach a vertex stays: its limit, if measured, is below its distance.
    assert np.all(dist[~near] >= limit[~near])
    assert np.array_equal(dist < limit, ref_dist < ref_limit)


def test_the_stage_removes_what_the_plain_limits_remove():
    curves = [Curve(EXAMPLE1_CUBIC * [N, 0.9 * N])]
    mesh, fld = _mesh_and_field()
    got = remove_near_curves(mesh, len(mesh.px), curves, fld, 0.5)
    plain_mesh, _ = _mesh_and_field()
    cand, dist, limit = _plain_limits(plain_mesh, curves, fld, 0.5)
    want = remove_near_curve(plain_mesh, cand.tolist(), dist, limit)
    assert got == list(want) and got
    assert plain_mesh.tv == mesh.tv


def test_a_zero_factor_removes_nothing():
    mesh, fld = _mesh_and_field()
    before = list(mesh.tv)
    assert remove_near_curves(mesh, len(mesh.px), [Curve(N * EXAMPLE1_CUBIC)], fld, 0.0) == []
    assert mesh.tv == before


def test_only_the_input_vertices_are_candidates():
    mesh, fld = _mesh_and_field()
    cand, _, _ = removal_limits(mesh, 10, [Curve(N * EXAMPLE1_CUBIC)], fld, 0.5, 1.0)
    assert cand.max() < 10


def _bottom_limits(curve, n=N):
    mesh, fld = _mesh_and_field(n)
    cand, dist, limit = removal_limits(mesh, len(mesh.px), [curve], fld, 0.5, 1e9)
    bottom = np.flatnonzero(np.asarray(mesh.py)[cand] == 0.0)
    return np.asarray(mesh.px)[cand][bottom], dist[bottom], limit[bottom]


def test_a_curve_beside_the_boundary_removes_no_boundary_vertex_there():
    """A line 0.1 above the bottom side: every bottom vertex is within the removal
    distance, none within twice its limit of an end of the line; all stay (issue 17)."""
    x, dist, limit = _bottom_limits(Curve([[2.0, 0.1], [10.0, 0.1]], kind="polyline"))
    beside = (x >= 4.0) & (x <= 8.0)  # farther than 2 x 0.65, the largest limit, from both ends
    assert (dist[beside] < 0.5 * 0.7).all()  # nearer than any limit the field could give
    assert (limit[beside] == 0.0).all()


def test_a_curve_reaching_the_boundary_removes_the_boundary_vertices_at_its_end():
    """A line ending 0.1 above the bottom side at x = 6: the vertex under the end is
    within twice its limit of the end, and keeps its limit; the far ones do not."""
    x, dist, limit = _bottom_limits(Curve([[6.0, 5.0], [6.0, 0.1]], kind="polyline"))
    under = x == 6.0
    assert limit[under] > dist[under]  # removed
    assert (limit[np.abs(x - 6.0) >= 2.0] == 0.0).all()
