"""Open engine bugs that the contract checker exposes (issues 13 and 17): one reproducer each.

Every test is a minimal insertion -- the exact mesh and curve -- that should
give a result passing :func:`~pvcurveinsert.core.validate.check_result`, and
today does not.  They are marked ``xfail(strict=True)``: each must fail in the
way its reason names, and the day the engine is fixed it passes and the strict
mark fails the suite, so the fix is noticed and the mark removed.  The fuzzer
(``fuzzcases.KNOWN_BUGS``) recognises the same failures by their messages;
``docs/robustness.md`` lists them under "Known failures (open)".
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from fuzzcases import Case, boundary_loops, build, lost_edges, make_mesh, transform
from shapes import grid, holed_grid

from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveClippedWarning, QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.validate import InvalidResultError, check_result


def insert_and_check(points, tris, control, breaks: str = "", interfaces=None, **opts):
    """Insert and run the contract check; the result.

    ``breaks``: the pattern the checker's message must match when it fails
    (a reproducer failing some other way fails for real, not as expected).
    """
    options = Options(**opts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        warnings.simplefilter("ignore", CurveClippedWarning)
        res = run(points, tris, [control], options, interfaces=interfaces)
    curve = Curve(control, kind=options.kind, closed=options.closed)
    try:
        check_result(points, tris, res, curve=curve, in_interfaces=interfaces)
    except InvalidResultError as exc:
        if not re.search(breaks, str(exc)):
            pytest.fail(f"fails otherwise than the known bug ({breaks!r}): {exc}")
        raise
    return res


def circle(cx, cy, r, n=12):
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


ON_BOUNDARY = r"\(inner vertex, on the boundary, new point\) is \S+ from the curve"


def bug(reason: str):
    return pytest.mark.xfail(strict=True, raises=InvalidResultError, reason=f"issue 17: {reason}")


def test_a_circle_tangent_to_the_boundary_keeps_its_vertices_on_it():
    insert_and_check(*grid(16), circle(0.3, 0.5, 0.3), closed=True, breaks=ON_BOUNDARY)


def test_a_circle_tangent_to_the_bottom_side_keeps_its_vertices_on_it():
    insert_and_check(*grid(16), circle(0.5, 0.25, 0.25), closed=True, breaks=ON_BOUNDARY)


def test_a_curve_hugging_a_hole_keeps_its_vertices_on_it():
    insert_and_check(
        *holed_grid(), np.array([[0.2, 0.399], [0.5, 0.399], [0.8, 0.399]]), breaks=ON_BOUNDARY
    )


def test_a_spline_touching_a_hole_keeps_its_vertices_on_it():
    insert_and_check(
        *holed_grid(), np.array([[0.2, 0.35], [0.5, 0.399], [0.8, 0.35]]), breaks=ON_BOUNDARY
    )


def test_a_curve_end_near_a_vertex_stays_where_it_is():
    insert_and_check(
        *grid(16),
        np.array([[0.2, 0.3], [0.501, 0.5]]),
        breaks=r"input point \d+\) is",
        removal_factor=0.0,
    )


def test_a_one_degree_corner_keeps_both_legs():
    t = np.radians(1.0)
    corner = np.array([[0.8, 0.5], [0.2, 0.5], [0.8, 0.5 + 0.6 * np.tan(t)]])
    insert_and_check(*grid(16), corner, breaks="visits vertex .* more than once", kind="polyline")


def test_a_hairpin_leaving_the_domain_keeps_its_two_pieces_apart():
    xy, tris = make_mesh("islands", 0.14, 0)  # two squares, x < 0.45 and x > 0.55
    points = np.column_stack([xy, np.zeros(len(xy))])
    hairpin = np.array(
        [[0.325, 0.3], [0.475, 0.3], [0.32502285, 0.29738214], [0.44502285, 0.29738214]]
    )
    insert_and_check(points, tris, hairpin, breaks="share the edge", kind="polyline")


ROTATED_SIDE = [
    [0.7745150553580905, 0.8627249336711559],
    [0.7681059406484344, 0.8901099455141052],
    [0.7610143609411445, 0.9205028916359714],
    [0.7184458732181002, 0.9105307119741246],
    [0.6758469659068458, 0.9005609779813264],
    [0.6332480585955914, 0.8905912439885281],
    [0.590649151284337, 0.8806215099957297],
    [0.5480502439730827, 0.8706517760029314],
    [0.5054513366618283, 0.8606820420101331],
    [0.46285242935057397, 0.8507123080173348],
    [0.4202535220393196, 0.8407425740245364],
    [0.3776546147280652, 0.8307728400317381],
    [0.33505570741681084, 0.8208031060389398],
    [0.29245680010555647, 0.8108333720461415],
    [0.24985789279430207, 0.8008636380533432],
]


def test_a_polyline_along_a_rotated_boundary_leaves_no_zero_area_cell():
    xy, tris = make_mesh("rotated", 0.05, 348267117)  # Triangle pq30, the square turned
    points = np.column_stack([xy, np.zeros(len(xy))])
    insert_and_check(points, tris, np.array(ROTATED_SIDE), breaks="is degenerate", kind="polyline")


def test_a_spline_across_a_non_delaunay_mesh_leaves_no_zero_area_cell():
    xy, tris = make_mesh("non_delaunay", 0.1, 1042839250)  # pq30 with a third of the quads flipped
    points = np.column_stack([xy, np.zeros(len(xy))])
    spline = np.array([[0.098506, 0.0], [0.6438158, 0.6764388], [0.451346, 1.0]])
    insert_and_check(points, tris, spline, breaks="is degenerate")


def test_a_curve_re_entering_beside_where_it_left_starts_on_itself():
    xy, tris = make_mesh("islands", 0.14, 0)
    points = np.column_stack([xy, np.zeros(len(xy))])
    corner = np.array(
        [
            [0.85, 0.3],
            [0.7, 0.3],
            [1.0999390780625564, 0.3069809625749134],
            [0.9799390780625564, 0.3069809625749134],
        ]
    )
    insert_and_check(points, tris, corner, breaks=r"parts merged\)", kind="polyline")


def float32_line(a, b, k: int) -> np.ndarray:
    """k + 1 samples of the segment a-b stored in float32, as VTK's line source makes them."""
    w = np.arange(k + 1)[:, None] / k
    return ((1.0 - w) * np.asarray(a) + w * np.asarray(b)).astype(np.float32).astype(np.float64)


# Fixed (rounding kinks of float32 samples are no longer corners): kept as a regression test.
def test_a_float32_line_is_inserted_to_its_end():
    line = float32_line([0.5079, 0.2195], [0.4777, 0.1093], 57)
    insert_and_check(
        *grid(16), line, breaks="neither an end of the curve nor on the", kind="polyline"
    )


# Fixed (rounding kinks of float32 samples are no longer corners): kept as a regression test.
def test_a_float32_line_keeps_its_corners():
    case = Case("islands", 0.05, 531445782, "unit", "float32_line", ISLANDS_LINE_U)
    points, tris, line, opts = build(case)  # the fuzzer's exact mesh and line
    insert_and_check(points, tris, line, breaks="cuts across it$", kind="polyline")


ISLANDS_LINE_U = [0.969384, 0.284755, 0.801104, 0.272686, 0.828672, 0.79747, 0.444441, 0.819225]
ISLANDS_LINE_U += [0.443514, 0.291469, 0.948072, 0.342791, 0.18239, 0.998921, 0.027967, 0.856742]
ISLANDS_LINE_U += [0.586928, 0.826655, 0.931827, 0.880574, 0.582598, 0.400542, 0.670903, 0.15924]


WIGGLY_FAR_ANNULUS = Case(
    "annulus",
    0.05,
    1946991080,
    "far",
    "wiggly",
    [
        0.121762,
        0.234231,
        0.610312,
        0.900945,
        0.010512,
        0.307104,
        0.09644,
        0.017836,
        0.591468,
        0.728203,
        0.256378,
        0.045727,
        0.130183,
        0.73045,
        0.662391,
        0.902535,
        0.131134,
        0.639406,
        0.342769,
        0.992564,
        0.81541,
        0.447835,
        0.327876,
        0.014788,
    ],
    {"smooth": False},
)


# Fixed once the crossing and insertion fixes met (it failed on each branch alone).
def test_a_wiggly_curve_far_from_the_origin_keeps_its_order():
    points, tris, control, opts = build(WIGGLY_FAR_ANNULUS)
    insert_and_check(
        points,
        tris,
        control,
        breaks="does not follow the curve in order",
        kind=opts.kind,
        closed=opts.closed,
        smooth=False,
    )


def test_a_second_curve_close_to_the_first_keeps_the_first():
    # Fixed (issue 13 item 2): the first curve's record (the output's CurveEdges,
    # which insert_curve reads from the mesh's field data) keeps its edges.
    points, tris = grid(16)
    first = np.array([[0.1, 0.3], [0.5, 0.6], [0.9, 0.4]])
    res1 = insert_and_check(points, tris, first)
    record = res1.field_data["CurveEdges"]
    res2 = insert_and_check(res1.points, res1.triangles, first + [0.0, 0.005], interfaces=record)
    lost = lost_edges(res1, res2)
    assert lost == 0, f"{lost} of the first curve's {len(res1.curve_edges)} edges lost"


ON_BOUNDARY_END = r"\(chain end, on the boundary, new point\) is \S+ from the curve"


@bug(
    "a spline along a sloped boundary at 1e6 crosses it almost tangentially; the crossing "
    "(on the curve) is 3.6e-9 outside the boundary and the insertion puts it onto the edge, "
    "off the curve by 31 ulps"
)
def test_a_spline_along_a_rotated_boundary_far_from_the_origin_keeps_its_ends_on_it():
    xy, tris = make_mesh("rotated", 0.05, 1)
    points = transform(xy, "far")
    run_ = boundary_loops(xy, tris)[0]
    insert_and_check(points, tris, points[run_[: len(run_) // 3], :2], breaks=ON_BOUNDARY_END)
