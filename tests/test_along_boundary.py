"""Curves on, along and beside the domain boundary (issue 17): valid results, no zero-area cell.

A curve that coincides with boundary edges goes through the boundary
vertices on it and uses those edges; a curve through a boundary vertex has
that vertex as a curve vertex (no points 1e-9 from it); a curve running
beside the boundary, closer than the removal distance, keeps the boundary
vertices there (removing them left one long boundary edge under a fan of
needles).  Each case is checked by the independent contract check, which
refuses cells below ``validate.MIN_CELL_ANGLE``.  The fuzz cases are those
of ``benchmarks/fuzz.py --seed 2026`` that showed each bug.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from fuzzcases import Case, boundary_loops, build, make_mesh, run_case, transform
from shapes import holed_grid

from pvcurveinsert.core import names
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveClippedWarning, QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.validate import boundary_edges, check_result


def insert_checked(points, tris, control, **opts):
    options = Options(**opts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        warnings.simplefilter("ignore", CurveClippedWarning)
        res = run(points, tris, [control], options)
    check_result(points, tris, res, curve=Curve(control, kind=options.kind, closed=options.closed))
    return res


def _curve_edges_on_boundary(res) -> bool:
    xy = res.points[:, :2]
    t = res.triangles
    u, w = xy[t[:, 1]] - xy[t[:, 0]], xy[t[:, 2]] - xy[t[:, 0]]
    area = float(np.sum(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]))
    be = boundary_edges(t if area > 0 else t[:, ::-1])
    keys = {tuple(e) for e in np.sort(be, axis=1).tolist()}
    return all(tuple(e) in keys for e in np.sort(res.curve_edges, axis=1).tolist())


@pytest.mark.parametrize("reverse", [False, True], ids=["as_loop", "reversed"])
def test_a_closed_polyline_equal_to_a_holes_boundary_is_the_holes_edges(reverse):
    points, tris = holed_grid()
    hole = min(boundary_loops(points[:, :2], tris), key=len)
    hole = hole[::-1] if reverse else hole
    ring = np.vstack([points[hole, :2], points[hole[:1], :2]])
    res = insert_checked(points, tris, ring, kind="polyline", closed=True)
    assert len(res.curve_lines) == 1
    assert _curve_edges_on_boundary(res)
    # The hole's vertices are the curve's: kept where they are, none added between.
    assert np.array_equal(
        np.sort(res.point_data[names.ORIGINAL_POINT_ID][np.unique(res.curve_point_ids)]),
        np.sort(hole),
    )


@pytest.mark.parametrize("where", ["unit", "tiny", "far"])
@pytest.mark.parametrize("kind", ["closed", "open"])
def test_a_polyline_along_a_rotated_square_boundary_uses_its_edges(where, kind):
    xy, tris = make_mesh("rotated", 0.05, 348267117)
    points = transform(xy, where)
    loop = boundary_loops(xy, tris)[0]
    if kind == "closed":
        line = np.vstack([points[loop, :2], points[loop[:1], :2]])
        res = insert_checked(points, tris, line, kind="polyline", closed=True)
    else:
        line = points[loop[: len(loop) // 3], :2]  # round a corner of the square
        res = insert_checked(points, tris, line, kind="polyline")
    assert _curve_edges_on_boundary(res)


@pytest.mark.parametrize(("mesh", "loop"), [("holes", 2), ("l_shape", 0)])
def test_a_spline_along_the_boundary_far_from_the_origin_leaves_no_zero_area_cell(mesh, loop):
    """Its bulges between the boundary vertices leave and re-enter the domain; the boundary
    splits of the refinement once graded the edges there down to 1e-7 (cells of 1e-7 degrees)."""
    xy, tris = make_mesh(mesh, 0.1, 0)
    points = transform(xy, "far")
    run_ = boundary_loops(xy, tris)[loop]
    insert_checked(points, tris, points[run_[: max(3, len(run_) // 3)], :2])


def _u(*values):
    return [float(v) for v in values]


FUZZ = {
    # A closed polyline 0.05 h inside the outer boundary: every boundary vertex beside it
    # was removed, the bottom side one edge under a fan of needles, halved into 1e-15 edges.
    "hug_beside": Case(
        "triangle_other", 0.07, 1525838944, "unit", "hug",
        _u(0.253017, 0.551523, 0.046838, 0.111457, 0.583201, 0.802765, 0.764544, 0.284633,
           0.863654, 0.861125, 0.044285, 0.12954, 0.807474, 0.965262, 0.974244, 0.747172,
           0.627614, 0.317708, 0.60239, 0.529757, 0.034995, 0.854837, 0.069861, 0.597905),
    ),
    # A spline through a disc's boundary vertex: chords beside it halved onto it.
    "through_boundary_vertex": Case(
        "pv_disc", 0.07, 623843424, "unit", "through_vertices",
        _u(0.675932, 0.270042, 0.427221, 0.645277, 0.932313, 0.613267, 0.269462, 0.548176,
           0.484852, 0.89185, 0.369719, 0.501923, 0.589167, 0.452713, 0.427434, 0.987947,
           0.935153, 0.665892, 0.148586, 0.850285, 0.817972, 0.461731, 0.288539, 0.126324),
    ),
    # A polyline along mesh edges, one of them a boundary edge: the boundary vertex on it
    # was left out of the chain (a cell of 1e-14 degrees beside the curve edge).
    "along_a_boundary_edge": Case(
        "triangle_other", 0.07, 697070869, "unit", "vertices",
        _u(0.631515, 0.951614, 0.750461, 0.096309, 0.803467, 0.739027, 0.263178, 0.983463,
           0.774371, 0.004305, 0.297957, 0.760153, 0.597929, 0.970538, 0.827517, 0.998823,
           0.099593, 0.171285, 0.411819, 0.642692, 0.17543, 0.711425, 0.600287, 0.26761),
        {"min_angle": 15.0},
    ),
    # A second curve crossing the first 5.5e-17 from a vertex of it: the kept edge was
    # split there instead of the vertex being the crossing.
    "crossing_at_a_kept_vertex": Case(
        "gmsh", 0.1, 1340218289, "unit", "closed",
        _u(0.383357, 0.957608, 0.95172, 0.600441, 0.275928, 0.24903, 0.608933, 0.763968,
           0.958865, 0.357878, 0.152941, 0.649862, 0.425697, 0.948465, 0.919579, 0.489215,
           0.796046, 0.86117, 0.907319, 0.666172, 0.395892, 0.829569, 0.485175, 0.559665),
        then="cross",
    ),
    # A spline on the rotated square's boundary at 1e-6: rounding cut it into pieces
    # between the boundary vertices, each crossing 1e-21 from a vertex.
    "on_a_rotated_boundary_tiny": Case(
        "rotated", 0.1, 957117269, "tiny", "hug",
        _u(0.984894, 0.08193, 0.885165, 0.924298, 0.593799, 0.550965, 0.077635, 0.37105,
           0.37823, 0.0634, 0.853574, 0.718751, 0.929605, 0.429842, 0.23215, 0.459058,
           0.710633, 0.628166, 0.199467, 0.287866, 0.697436, 0.578759, 0.314168, 0.437443),
    ),
    "on_a_rotated_boundary": Case(
        "rotated", 0.07, 723148822, "unit", "hug",
        _u(0.024112, 0.0068, 0.382196, 0.687635, 0.30078, 0.710829, 0.925724, 0.892397,
           0.130667, 0.129934, 0.818797, 0.508395, 0.458515, 0.417337, 0.258322, 0.392191,
           0.744189, 0.207276, 0.32535, 0.305714, 0.401792, 0.367207, 0.163105, 0.049106),
    ),
}  # fmt: skip


@pytest.mark.parametrize("name", list(FUZZ))
def test_the_fuzz_cases_of_the_boundary_are_valid(name):
    outcome = run_case(FUZZ[name])
    assert outcome.verdict == "valid", outcome.message


def test_a_curve_beside_the_boundary_keeps_the_boundary_vertices_there():
    """The hugging polyline 0.05 h inside: the boundary vertices beside it stay."""
    points, tris, control, opts = build(FUZZ["hug_beside"])
    res = insert_checked(points, tris, control, kind=opts.kind, closed=opts.closed)
    removed = res.input_point_data[names.REMOVED].astype(bool)
    on_boundary = np.zeros(len(points), dtype=bool)
    on_boundary[np.unique(boundary_edges(tris))] = True
    near = Curve(control, kind=opts.kind, closed=True).closest(points[:, :2])[1] < 0.01
    assert (near & on_boundary).sum() > 10  # the test is about something
    assert not removed[near & on_boundary].any()
