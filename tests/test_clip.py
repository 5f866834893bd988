"""Clipping a curve to the domain: the crossing points are on the curve and on the boundary.

A crossing point becomes a curve vertex that splits a boundary edge, so it
must lie on the curve to rounding (``validate.ON_CURVE_ULPS``) and on the
boundary edge's line to rounding, and never on its outside (its chord to the
next curve point would cross the boundary edge).  Issue 17: it used to be the
last bisection sample inside, up to ``1e-12`` of the curve length off both.
"""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest

from pvcurveinsert.core.clip import Domain, SubCurve, clip_curve, crossing
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveClippedWarning, QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.predicates import orient2d_array
from pvcurveinsert.core.prepare import domain, prepare_mesh
from pvcurveinsert.core.validate import ON_CURVE_ULPS, check_result

EPS = 2.0**-52
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
RING = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])


def square_domain(scale: float = 1.0, shift=(0.0, 0.0)) -> Domain:
    return Domain(SQUARE * scale + np.asarray(shift), RING)


def grid(n: int, scale: float = 1.0, shift=(0.0, 0.0)):
    """The structured n x n mesh of the square [0, scale]^2 moved by ``shift``."""
    g = np.linspace(0.0, 1.0, n + 1)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel()]) * scale + np.asarray(shift)
    pts = np.column_stack([pts, np.zeros(len(pts))])
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    v = (j * (n + 1) + i).ravel()
    tris = np.concatenate(
        [np.column_stack([v, v + 1, v + n + 2]), np.column_stack([v, v + n + 2, v + n + 1])]
    )
    return pts, tris.astype(np.int64)


def on_curve_tol(curve: Curve, pts: np.ndarray) -> float:
    """The checker's limit: 16 ulps of max(|coordinates|, curve length)."""
    return ON_CURVE_ULPS * EPS * max(float(np.abs(pts).max()), curve.length)


def line_distance(p, a, b) -> float:
    """The distance of p from the line a-b, computed exactly and rounded once."""
    fa, fb, fp = ([Fraction(float(x)) for x in q] for q in (a, b, p))
    cross = (fb[0] - fa[0]) * (fp[1] - fa[1]) - (fb[1] - fa[1]) * (fp[0] - fa[0])
    return abs(float(cross)) / float(np.hypot(*(np.asarray(b) - np.asarray(a))))


def nearest_side(dom: Domain, p):
    """(a, b) of the boundary edge nearest to p."""
    e, _ = dom.nearest_edge(p[None])
    return dom.a[e[0]], dom.b[e[0]]


def cut_ends(result) -> np.ndarray:
    ends = result.ends.reshape(-1, 2)
    return ends[~np.isnan(ends[:, 0])]


def assert_on_curve_and_boundary(curve: Curve, dom: Domain, ends: np.ndarray) -> None:
    assert len(ends)
    tol = on_curve_tol(curve, ends)
    _, d = curve.closest(ends)
    assert (d <= tol).all(), (d, tol)
    mag = float(np.abs(ends).max())
    for p in ends:
        a, b = nearest_side(dom, p)
        assert line_distance(p, a, b) <= 2 * EPS * mag  # an ulp or two off the line at most
    assert dom.contains(ends).all()


# --------------------------------------------------------------- the crossing points
@pytest.mark.parametrize("kind", ["polyline", "spline"])
@pytest.mark.parametrize(
    ("scale", "shift"), [(1.0, (0.0, 0.0)), (1e-6, (0.0, 0.0)), (1.0, (1e6, -3e5))]
)
def test_crossing_points_are_on_the_curve_and_the_boundary(kind, scale, shift):
    control = np.array([[-0.2, 0.3], [0.5, 0.55], [1.2, 0.4]]) * scale + np.asarray(shift)
    curve = Curve(control, kind=kind)
    dom = square_domain(scale, shift)
    res = clip_curve(curve, dom)
    assert len(res.pieces) == 1
    assert_on_curve_and_boundary(curve, dom, cut_ends(res))


@pytest.mark.parametrize("kind", ["polyline", "spline"])
def test_closed_curve_crossing_twice_wraps_through_its_start(kind):
    t = np.linspace(0.0, 2 * np.pi, 17)
    ring = np.column_stack([0.9 + 0.3 * np.cos(t), 0.5 + 0.3 * np.sin(t)])
    curve = Curve(ring, kind=kind, closed=True)
    dom = square_domain()
    res = clip_curve(curve, dom)
    assert len(res.pieces) == 1
    ends = cut_ends(res)
    assert len(ends) == 2
    assert_on_curve_and_boundary(curve, dom, ends)


def test_a_polyline_crossing_is_the_exact_intersection_rounded_once():
    # Through x = 1 at y = 0.25 + 0.75 * (0.7 - 0.25) / (1.3 - 0.25): not a float.
    c = Curve([[0.25, 0.25], [1.3, 0.7]], kind="polyline")
    (piece,) = clip_curve(c, square_domain()).pieces
    p = piece.xy([piece.length])[0]
    exact = Fraction(1, 4) + (Fraction(1) - Fraction(1, 4)) * (
        (Fraction(0.7) - Fraction(1, 4)) / (Fraction(1.3) - Fraction(1, 4))
    )
    assert p[0] == 1.0
    assert abs(Fraction(float(p[1])) - exact) <= Fraction(np.spacing(float(exact)))


def test_a_crossing_point_is_never_outside_the_edge():
    """Rounded outside, the point moves to the next float inside: its chord stays inside."""
    rng = np.random.default_rng(17)
    # A sloped boundary edge: its points are mostly not floats.
    tri = np.array([[0.0, 0.0], [1.0, 0.1], [0.3, 1.0]])
    dom = Domain(tri, np.array([[0, 1], [1, 2], [2, 0]]))
    a, b = tri[1], tri[2]
    for _ in range(50):
        p0 = np.array([0.3, 0.3]) + 0.05 * rng.random(2)
        p1 = np.array([1.2, 0.9]) + 0.2 * rng.random(2)
        c = Curve([p0, p1], kind="polyline")
        res = clip_curve(c, dom)
        (end,) = cut_ends(res)
        o = orient2d_array(a[None], b[None], end[None])[0]
        inside = orient2d_array(a[None], b[None], p0[None])[0]
        assert o in (0, inside)
        assert line_distance(end, a, b) <= 2 * EPS
        assert dom.crossings(p0[None], end[None])[0] == 0


def test_crossing_finds_the_edge_when_the_inside_sample_is_a_rounding_outside():
    """A sample within the on-boundary tolerance outside counts as inside: the
    bracket grows back to the true crossing."""
    c = Curve([[0.5, 0.5], [1.5, 0.5]], kind="polyline")
    dom = square_domain()
    s_in = 0.5 + 1e-15  # x = 1 + 1e-15: outside, but within on_tol of x = 1
    assert dom.contains(c.xy([s_in]))[0]
    s, p = crossing(c, dom, s_in, 0.5 + 1e-13)
    assert p.tolist() == [1.0, 0.5]
    assert abs(s - 0.5) <= 4 * EPS


def test_crossing_without_any_edge_keeps_the_sample():
    c = Curve([[0.5, 0.5], [1.5, 0.5]], kind="polyline")
    dom = Domain(np.zeros((0, 2)), np.zeros((0, 2), dtype=np.int64))
    s, p = crossing(c, dom, 0.2, 0.3)
    assert s == 0.2 and p.tolist() == c.xy([0.2])[0].tolist()


def test_a_piece_returns_its_crossing_points_at_its_ends_exactly():
    c = Curve([[-0.2, 0.3], [0.5, 0.55], [1.2, 0.4]])
    (piece,) = clip_curve(c, square_domain()).pieces
    ends = cut_ends(clip_curve(c, square_domain()))
    assert np.array_equal(piece.xy([0.0, piece.length]), ends)
    assert np.array_equal(piece.xy([-1.0, 2 * piece.length]), ends)  # clipped to the ends
    s, p = piece.polyline(piece.length / 10)
    assert np.array_equal(p[[0, -1]], ends)
    # Inner points are the parent's.
    assert np.array_equal(piece.xy([0.5]), c.xy([piece.s_start + 0.5]))


def test_a_subcurve_without_end_points_is_the_parents():
    c = Curve([[0, 0], [2, 0], [2, 2]], kind="polyline")
    piece = SubCurve(c, 1.0, 3.0)
    assert np.array_equal(piece.xy([0.0, 2.0]), c.xy([1.0, 3.0]))


# --------------------------------------------------------------- through the insertion
def insert_checked(points, tris, control, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        warnings.simplefilter("ignore", CurveClippedWarning)
        res = run(points, tris, [control], Options(**kw))
    check_result(points, tris, res, curve=Curve(control, kind=kw.get("kind", "spline")))
    return res


@pytest.mark.parametrize("kind", ["polyline", "spline"])
@pytest.mark.parametrize(("scale", "shift"), [(1.0, (0.0, 0.0)), (1.0, (1e6, -3e5))])
def test_a_crossing_point_lies_on_the_curve(kind, scale, shift):
    """The reproducer of issue 17: the chain's ends on the boundary are on the curve."""
    points, tris = grid(16, scale, shift)
    control = np.array([[-0.2, 0.3], [0.5, 0.55], [1.2, 0.4]]) * scale + np.asarray(shift)
    res = insert_checked(points, tris, control, kind=kind)
    (line,) = res.curve_lines
    ends = res.curve_points[line[[0, -1]], :2]
    curve = Curve(control, kind=kind)
    _, d = curve.closest(ends)
    assert (d <= on_curve_tol(curve, ends)).all()
    assert ends[0, 0] == shift[0] and ends[1, 0] == shift[0] + scale  # on the sides x = 0, 1
    # The vertices are the crossing points clip found, bit for bit: the placement keeps
    # them as the piece's fixed ends and the insertion puts exactly them in.
    xy, _, work, _ = prepare_mesh(points, tris)
    clipped = clip_curve(curve, domain(xy, work))
    assert np.array_equal(ends, cut_ends(clipped))


@pytest.mark.parametrize("kind", ["polyline", "spline"])
@pytest.mark.parametrize("shift", [(0.0, 0.0), (1e6, -3e5)])
def test_crossings_of_sloped_boundary_edges_are_on_the_curve(kind, shift):
    """A rotated square: the crossing points are not floats on the sloped sides; the
    vertices the insertion makes of them are on the curve and the boundary to rounding."""
    points, tris = grid(12)
    c, s = np.cos(0.5), np.sin(0.5)
    xy = (points[:, :2] - 0.5) @ np.array([[c, s], [-s, c]]) + 0.5 + np.asarray(shift)
    points = np.column_stack([xy, np.zeros(len(xy))])
    control = np.array([[-0.3, 0.35], [0.5, 0.6], [1.3, 0.45]]) + np.asarray(shift)
    res = insert_checked(points, tris, control, kind=kind)  # check_result: on curve, same domain
    assert len(res.curve_lines) == 1


@pytest.mark.parametrize("kind", ["polyline", "spline"])
def test_a_closed_curve_touching_the_boundary_from_outside_has_no_piece(kind):
    """Its one sample on the boundary is a run whose two crossings meet: not a piece
    (taken the long way round, it would be almost the whole curve)."""
    if kind == "polyline":
        ring = np.array([[1.0, 0.5], [1.5, 0.2], [1.5, 0.8], [1.0, 0.5]])
    else:
        t = np.linspace(0.0, 2 * np.pi, 13)
        ring = np.column_stack([1.25 - 0.25 * np.cos(t), 0.5 - 0.25 * np.sin(t)])
    curve = Curve(ring, kind=kind, closed=True)
    res = clip_curve(curve, square_domain())
    assert sum(p.length for p in res.pieces) < 1e-6 * curve.length  # a sliver at most
    assert res.outside > 0.999 * curve.length
