"""Curve networks in one call (issue 13, item 1): curves that cross, meet at end
points, end on another curve (T-junctions) or lie inside closed curves.

Each case is checked three ways: :func:`validate.check_result` with the curves
(chains simple, on their curves, covering them; every junction a vertex of
all the chains through it); here again, the junctions by hand (the vertices
the chains share, each on both curves); and the ``Region`` count against the
faces of the curves' planar arrangement inside the square, counted by hand in
each test (Euler: F = E - V + C for the arrangement graph with the square's
boundary, outer face not counted).
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
import pyvista as pv
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from shapes import circle, grid

import pvcurveinsert
from pvcurveinsert.core import junctions, validate
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import (
    CurveClippedWarning,
    CurveInsertError,
    InternalError,
    InvalidCurveError,
    QualityWarning,
)
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run

PTS, TRIS = grid(24)
WAVE = np.array([[0.0, 0.5], [0.3, 0.42], [0.6, 0.58], [1.0, 0.5]])  # a spline across
BOWL = [[0.1, 0.66], [0.3, 0.54], [0.5, 0.5], [0.7, 0.54], [0.9, 0.66]]  # lowest at (0.5, 0.5)


def _insert(curves, kind="spline", pts=PTS, tris=TRIS, **kw):
    """Insert ``curves`` in one call and check the result; return it and the Curves."""
    arrays = [np.asarray(c, dtype=np.float64) for c in curves]
    res = run(pts, tris, arrays, Options(kind=kind), **kw)
    objs = [Curve(c, kind=kind) for c in arrays]
    validate.check_result(pts, tris, res, curve=objs, in_interfaces=kw.get("interfaces"))
    assert len(res.curve_lines) == len(arrays)  # nothing clipped: chain k is curve k
    return res, objs


def _chain(res, k) -> np.ndarray:
    return res.curve_point_ids[np.asarray(res.curve_lines[k])]


def _shared(res, objs, i, j) -> list[int]:
    """Output vertices on the chains of both curve i and curve j, each checked on both curves."""
    both = sorted(set(_chain(res, i).tolist()) & set(_chain(res, j).tolist()))
    xy = res.points[both, :2]
    for c in (objs[i], objs[j]):
        assert (c.closest(xy)[1] <= 1e-12).all() if both else True
    return both


def _regions(res) -> int:
    return len(np.unique(res.cell_data["Region"]))


def _line_crossing(a, b):
    (p, q), (r, s) = np.asarray(a, float), np.asarray(b, float)
    u, v, w = q - p, s - r, r - p
    t = (w[0] * v[1] - w[1] * v[0]) / (u[0] * v[1] - u[1] * v[0])
    return p + t * u


def test_hash_of_four_lines():
    lines = [
        [[0.3, 0.0], [0.32, 1.0]],
        [[0.7, 0.0], [0.66, 1.0]],
        [[0.0, 0.31], [1.0, 0.28]],
        [[0.0, 0.72], [1.0, 0.69]],
    ]
    res, objs = _insert(lines, kind="polyline")
    for i in (0, 1):
        assert _shared(res, objs, 0, 1) == []  # the two verticals do not meet
        for j in (2, 3):
            (v,) = _shared(res, objs, i, j)  # one vertex per crossing, at the crossing
            np.testing.assert_allclose(res.points[v, :2], _line_crossing(lines[i], lines[j]))
    assert _shared(res, objs, 2, 3) == []
    # V = 4 corners + 8 ends on the boundary + 4 crossings = 16; E = 4 + 8 square
    # sides + 4 x 3 line pieces = 24; F = 24 - 16 + 1 = 9.
    assert _regions(res) == 9


@pytest.mark.parametrize("rays", [False, True])
def test_star_of_five_curves_through_one_point(rays):
    """Five lines crossing at the centre, or five rays ending there (shared ends)."""
    lines = []
    for a in np.pi / 2 + 0.1 + 2.0 * np.pi * np.arange(5) / 5:
        d = np.array([np.cos(a), np.sin(a)])
        p = 0.5 + 0.5 / np.max(np.abs(d)) * d  # on the boundary
        lines.append([p, [0.5, 0.5]] if rays else [p, 1.0 - p])  # through (0.5, 0.5) exactly
    res, objs = _insert(lines, kind="polyline")
    centre = {v for i in range(5) for j in range(i + 1, 5) for v in _shared(res, objs, i, j)}
    (v,) = centre  # all ten pairs share one vertex: the centre
    assert res.points[v, :2].tolist() == [0.5, 0.5]
    assert _regions(res) == (5 if rays else 10)  # the wedges round the centre


def test_circle_crossed_by_a_line():
    res, objs = _insert([circle((0.5, 0.5), 0.3, 24), [[0.0, 0.52], [1.0, 0.55]]])
    assert len(_shared(res, objs, 0, 1)) == 2
    # V = 4 + 2 ends + 2 crossings = 8; E = 4 + 2 sides + 2 circle arcs + 3 line
    # pieces = 11 ... counted: square sides 6 (two split), arcs 2, line 3: E = 11;
    # F = 11 - 8 + 1 = 4 (inside above/below, outside above/below).
    assert _regions(res) == 4


def test_circle_crossed_by_a_polyline():
    res, objs = _insert([circle((0.5, 0.5), 0.3, 24), [[0.0, 0.52], [1.0, 0.55]]], "polyline")
    assert len(_shared(res, objs, 0, 1)) == 2
    assert _regions(res) == 4


def test_two_overlapping_circles():
    res, objs = _insert([circle((0.4, 0.5), 0.25, 24), circle((0.62, 0.5), 0.25, 24)])
    assert len(_shared(res, objs, 0, 1)) == 2
    # V = 4 + 2 = 6; E = 4 + 4 arcs = 8; C = 2 (square, circles): F = 8 - 6 + 2 = 4
    # (outside, lens, two crescents).
    assert _regions(res) == 4


def test_nested_circles_and_a_chord_inside_a_circle():
    res, objs = _insert([circle((0.5, 0.5), 0.35, 24), circle((0.5, 0.5), 0.15, 24)])
    assert _shared(res, objs, 0, 1) == []
    assert _regions(res) == 3  # outside, ring, disc
    ring = Curve(circle((0.5, 0.5), 0.3, 24))
    a, b = ring.xy([0.1 * ring.length, 0.45 * ring.length])  # both ends on the circle
    res, objs = _insert([circle((0.5, 0.5), 0.3, 24), [a, 0.5 * (a + b) + [0.02, -0.03], b]])
    assert len(_shared(res, objs, 0, 1)) == 2
    # V = 4 + 2 = 6; E = 4 + 2 arcs + 1 chord = 7; C = 2: F = 7 - 6 + 2 = 3.
    assert _regions(res) == 3


@pytest.mark.parametrize("f", [0.12, 0.3, 0.47, 0.62, 0.85])
def test_spline_t_junction(f):
    """A spline ending on another spline's interior at several arc-length fractions."""
    wave = Curve(WAVE)
    end = wave.xy([f * wave.length])[0]
    stem = [[0.15 + 0.6 * f, 0.0], [0.2 + 0.6 * f, 0.2], end]
    res, objs = _insert([WAVE, stem])
    (v,) = _shared(res, objs, 0, 1)
    chain0, chain1 = _chain(res, 0), _chain(res, 1)
    assert v == chain1[-1] and v in chain0[1:-1]  # the stem's end, inside the wave's chain
    assert res.points[v, :2].tolist() == end.tolist()  # the end point itself, bit for bit
    assert _regions(res) == 3  # above the wave, below it left and right of the stem


@pytest.mark.parametrize("kind", ["polyline", "spline"])
def test_curves_meeting_at_end_points(kind):
    hub = [0.45, 0.55]
    curves = [[[0.0, 0.2], [0.2, 0.45], hub], [hub, [0.5, 0.8], [0.6, 1.0]], [[1.0, 0.4], hub]]
    res, objs = _insert(curves, kind)
    (v,) = {v for i in range(3) for j in range(i + 1, 3) for v in _shared(res, objs, i, j)}
    assert res.points[v, :2].tolist() == hub
    assert _regions(res) == 3  # three curves from the boundary to one hub


def test_spline_crossing_a_straight_line():
    """Spline with a straight curve (a 2-point spline: the spline search, not the
    exact polyline one).  A polyline with a spline in one call (per-curve
    ``kind``): :func:`test_a_spline_wave_crossing_a_polyline_zigzag_in_one_call`."""
    res, objs = _insert([WAVE, [[0.2, 0.0], [0.45, 1.0]]])
    assert len(_shared(res, objs, 0, 1)) == 1
    assert _regions(res) == 4


def test_network_across_a_kept_interface():
    """Two new lines crossing each other on a kept line: one vertex of all three."""
    pts, tris = grid(15)  # y = 0.5 is no grid line
    first = run(pts, tris, [np.array([[0.0, 0.5], [1.0, 0.5]])], Options(kind="polyline"))
    out_pts, out_tris = first.points, first.triangles
    record = first.field_data["CurveEdges"]
    lines = [[[0.2, 0.0], [0.8, 1.0]], [[0.8, 0.0], [0.2, 1.0]]]
    res, objs = _insert(lines, "polyline", out_pts, out_tris, interfaces=record)
    (v,) = _shared(res, objs, 0, 1)
    assert res.points[v, :2].tolist() == [0.5, 0.5]
    kept = np.asarray(res.field_data["CurveEdges"]).reshape(-1, 3)
    assert v in kept[kept[:, 2] == 0, :2]  # the kept line was split there
    assert _regions(res) == 6


@pytest.mark.parametrize("kind", ["polyline", "spline"])
def test_a_network_crosses_a_kept_line_of_a_float32_mesh(kind):
    """Two curves in one call across a kept line of a float32 mesh (PyVista's plane): each
    meeting point is refined onto the kept edge as the mesh stores it, as for one curve
    alone (it failed with "comes closer to the kept interface 0 than its point spacing")."""
    plane = pv.Plane(i_resolution=20, j_resolution=20).triangulate()
    pts = np.asarray(plane.points, dtype=np.float64)
    tris = plane.faces.reshape(-1, 4)[:, 1:].astype(np.int64)
    first = run(pts, tris, [np.array([[-0.5, -0.1], [0.5, 0.1]])], Options(kind="polyline"))
    record = first.field_data["CurveEdges"]
    out_pts = first.points.astype(np.float32).astype(np.float64)  # as the VTK output stores them
    if kind == "polyline":
        curves = [[[-0.1, -0.5], [0.1, 0.5]], [[0.2, -0.5], [0.25, 0.5]]]
    else:
        curves = [
            [[-0.3, -0.5], [-0.1, 0.05], [0.05, 0.5]],
            [[0.2, -0.5], [0.22, 0.0], [0.25, 0.5]],
        ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        res, objs = _insert(curves, kind, out_pts, first.triangles, interfaces=record)
    kept = np.asarray(res.field_data["CurveEdges"]).reshape(-1, 3)
    for k in (0, 1):  # each new chain has one vertex on the kept line, a vertex of it
        assert len(set(_chain(res, k).tolist()) & set(kept[kept[:, 2] == 0, :2].ravel())) == 1
    assert _regions(res) == 6


def test_public_api_takes_a_network():
    mesh = pv.PolyData.from_regular_faces(PTS, TRIS)
    a, b = np.array([[0.1, 0.2], [0.9, 0.8]]), np.array([[0.0, 0.8], [1.0, 0.2]])
    out = pvcurveinsert.insert_curve(mesh, [a, b], kind="polyline")
    assert len(np.unique(out.cell_data["Region"])) == 2  # b cuts the square; a ends inside
    ce = np.asarray(out.field_data["CurveEdges"]).reshape(-1, 3)
    ends = [set(ce[ce[:, 2] == k, :2].ravel().tolist()) for k in (0, 1)]
    (v,) = ends[0] & ends[1]
    np.testing.assert_allclose(out.points[v, :2], _line_crossing(a, b))


# ------------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("kind", "curves", "pattern"),
    [
        (
            "polyline",
            [[[0.1, 0.5], [0.6, 0.5]], [[0.4, 0.5], [0.9, 0.5]]],
            r"curve 0 and curve 1 overlap along 0\.2 of length near \(0\.5, 0\.5\)",
        ),
        (
            "spline",  # symmetric: the spline's tangent at (0.5, 0.5) is the line's
            [BOWL, [[0.1, 0.5], [0.9, 0.5]]],
            r"curve 0 and curve 1 touch tangentially at \(0\.5, 0\.5\)",
        ),
        (
            "spline",
            [circle((0.4, 0.5), 0.2), circle((0.4, 0.5), 0.2)[::-1]],
            r"curve 0 and curve 1 overlap along",
        ),
    ],
)
def test_overlapping_or_tangent_curves_are_refused(kind, curves, pattern):
    arrays = [np.asarray(c, dtype=np.float64) for c in curves]
    with pytest.raises(InvalidCurveError, match=pattern):
        run(PTS, TRIS, arrays, Options(kind=kind))
    mesh = pv.PolyData.from_regular_faces(PTS, TRIS)
    with pytest.raises(ValueError, match=pattern):
        pvcurveinsert.insert_curve(mesh, arrays, kind=kind)


def test_the_two_curves_are_named_among_several():
    lines = [[[0.1, 0.2], [0.9, 0.3]], [[0.5, 0.0], [0.5, 1.0]], [[0.5, 0.6], [0.5, 0.8]]]
    with pytest.raises(InvalidCurveError, match=r"^curve 1 and curve 2 overlap along 0\.2"):
        run(PTS, TRIS, [np.asarray(c, float) for c in lines], Options(kind="polyline"))


def test_a_kept_interface_is_named_in_the_message():
    pts, tris = grid(15)
    first = run(pts, tris, [np.array([[0.0, 0.5], [1.0, 0.5]])], Options(kind="polyline"))
    lines = [np.array([[0.2, 0.5], [0.6, 0.5]]), np.array([[0.5, 0.0], [0.5, 1.0]])]
    with pytest.raises(InvalidCurveError, match=r"curve 0 and kept interface 0 overlap"):
        run(
            first.points,
            first.triangles,
            lines,
            Options(kind="polyline"),
            interfaces=first.field_data["CurveEdges"],
        )


def test_check_result_finds_a_chain_cutting_past_a_junction(monkeypatch):
    """Negative test of the junction check: with the T-junction not made a fixed
    point of the wave (the engine before issue 13), the wave's chain cuts past
    the stem's end vertex, and check_result must say so."""
    wave = Curve(WAVE)
    end = wave.xy([0.3 * wave.length])[0]
    stem = np.array([[0.33, 0.0], [0.38, 0.2], end])
    real = junctions.call_fixed_points

    def without_wave(curves, xy, table):
        return [[]] + real(curves, xy, table)[1:]

    monkeypatch.setattr("pvcurveinsert.core.prepare.call_fixed_points", without_wave)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = run(PTS, TRIS, [WAVE, stem])
    with pytest.raises(validate.InvalidResultError, match=r"chain cuts past the junction"):
        validate.check_result(PTS, TRIS, res, curve=[wave, Curve(stem)])


# ------------------------------------------------------------------------ random networks
def _random_curve(draw, kind):
    """A curve across the square: from a point on one side to one on another."""
    side = st.sampled_from(["left", "right", "bottom", "top"])
    t = st.floats(0.1, 0.9)

    def on(s, u):
        return {"left": [0.0, u], "right": [1.0, u], "bottom": [u, 0.0], "top": [u, 1.0]}[s]

    s0 = draw(side)
    s1 = draw(side.filter(lambda s: s != s0))
    p, q = np.array(on(s0, draw(t))), np.array(on(s1, draw(t)))
    if kind == "polyline" or draw(st.booleans()):
        return np.array([p, q])
    mid = 0.5 * (p + q) + draw(st.floats(-0.08, 0.08)) * np.array([q[1] - p[1], p[0] - q[0]])
    return np.array([p, mid, q])


@st.composite
def networks(draw):
    kind = draw(st.sampled_from(["polyline", "spline"]))
    return kind, [_random_curve(draw, kind) for _ in range(draw(st.integers(2, 4)))]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(networks())
def test_random_networks_are_valid_or_refused_clearly(net):
    """Random lines/splines across the square: a valid result (check_result with
    the curves) or a clear error -- never an engine error, never a wrong mesh."""
    kind, curves = net
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = run(PTS, TRIS, curves, Options(kind=kind))
    except InternalError:
        raise
    except CurveInsertError as exc:  # only the refusals the network promises
        if not re.search(r"overlap along|touch tangentially|runs along", str(exc)):
            raise
        event(f"refused: {str(exc)[:60]}")  # equal curves drawn twice, ends on one point
        return
    validate.check_result(PTS, TRIS, res, curve=[Curve(c, kind=kind) for c in curves])


@pytest.mark.parametrize(
    ("curves", "shared", "regions"),
    [
        # a line through the other's corner: one junction there; 4 quarters
        ([[[0.0, 0.2], [0.5, 0.5], [1.0, 0.2]], [[0.5, 0.0], [0.5, 1.0]]], 1, 4),
        # two corners touching from either side: above, left, right, below
        ([[[0.0, 0.2], [0.5, 0.5], [1.0, 0.2]], [[0.0, 0.8], [0.5, 0.5], [1.0, 0.8]]], 1, 4),
        # two closed squares overlapping: outside, the overlap, two L's
        (
            [
                [[0.2, 0.2], [0.7, 0.2], [0.7, 0.7], [0.2, 0.7], [0.2, 0.2]],
                [[0.4, 0.4], [0.9, 0.4], [0.9, 0.9], [0.4, 0.9], [0.4, 0.4]],
            ],
            2,
            4,
        ),
    ],
)
def test_polyline_corners_as_junctions(curves, shared, regions):
    res, objs = _insert(curves, "polyline")
    assert len(_shared(res, objs, 0, 1)) == shared
    assert _regions(res) == regions


def test_clipped_curves_cross_inside():
    """Curves running out of the square are clipped first; their pieces cross."""
    lines = [[[-0.2, 0.3], [0.5, 0.4], [1.2, 0.6]], [[0.3, -0.2], [0.5, 0.5], [0.6, 1.2]]]
    arrays = [np.asarray(c, dtype=np.float64) for c in lines]
    with pytest.warns(CurveClippedWarning):
        res = run(PTS, TRIS, arrays, Options())
    validate.check_result(PTS, TRIS, res, curve=[Curve(c) for c in arrays])
    assert len(set(_chain(res, 0).tolist()) & set(_chain(res, 1).tolist())) == 1
    assert _regions(res) == 4


def test_an_edge_taken_by_two_chains_is_refused():
    """The guards of the recovery (unit level: the insertion keeps the points of
    different curves apart, so no whole run reaches them): a chain edge that is
    already another curve's, or one a later chain took over."""
    from types import SimpleNamespace

    from pvcurveinsert.core.pipeline import _check_own_edges, _refuse_overlap
    from pvcurveinsert.core.trimesh import CURVE, TriMesh

    m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    m.mark_edge(m.edge_between(0, 2), CURVE, 5)  # curve 0 of a call whose first id is 5
    state = SimpleNamespace(mesh=m, first_id=5, curves=[SimpleNamespace(chain=[0, 2])])
    _refuse_overlap(state, 0, [0, 2])  # its own edge
    with pytest.raises(InvalidCurveError, match=r"curve 1 runs along curve 0 from \(0, 0\)"):
        _refuse_overlap(state, 1, [3, 0, 2])
    with pytest.raises(InvalidCurveError, match=r"curve 0 runs along the kept interface 5"):
        _refuse_overlap(SimpleNamespace(mesh=m, first_id=6), 0, [2, 0])
    _check_own_edges(state)
    m.mark_edge(m.edge_between(0, 2), CURVE, 6)  # taken over by curve 1
    with pytest.raises(InvalidCurveError, match=r"curve 1 runs along curve 0"):
        _check_own_edges(state)


def test_check_result_finds_a_curve_of_the_network_missing():
    """Negative test: a network result checked against one curve more than was
    inserted; that curve is covered by no chain."""
    lines = [np.array([[0.1, 0.2], [0.9, 0.8]]), np.array([[0.1, 0.8], [0.9, 0.2]])]
    res = run(PTS, TRIS, lines, Options(kind="polyline"))
    objs = [Curve(c, kind="polyline") for c in lines]
    validate.check_result(PTS, TRIS, res, curve=objs)
    extra = Curve([[0.2, 0.1], [0.3, 0.9]], kind="polyline")
    with pytest.raises(
        validate.InvalidResultError, match=r"^curve 2: its part .* not in any chain"
    ):
        validate.check_result(PTS, TRIS, res, curve=[*objs, extra])


# ----------------------------------------------------------------------------- per-curve kind
ZIGZAG = [[0.2, 0.0], [0.45, 0.3], [0.3, 0.6], [0.5, 1.0]]  # a polyline with two corners
SWELL = [[0.0, 0.5], [0.25, 0.4], [0.5, 0.6], [0.75, 0.4], [1.0, 0.5]]  # a spline wave


def _insert_kinds(curves, kinds, pts=PTS, tris=TRIS):
    """Like :func:`_insert`, with one kind per curve."""
    arrays = [np.asarray(c, dtype=np.float64) for c in curves]
    res = run(pts, tris, arrays, Options(kind=kinds))
    objs = [Curve(c, kind=k) for c, k in zip(arrays, kinds, strict=True)]
    validate.check_result(pts, tris, res, curve=objs)
    assert len(res.curve_lines) == len(arrays)
    return res, objs


def test_a_spline_wave_crossing_a_polyline_zigzag_in_one_call():
    """Issue 13 item 1, spline with polyline: each curve keeps its own kind (the
    zig-zag's corners are vertices, the wave is no polyline through its points)."""
    res, objs = _insert_kinds([SWELL, ZIGZAG], ["spline", "polyline"])
    (v,) = _shared(res, objs, 0, 1)
    assert _regions(res) == 4  # the wave cuts the square in two, the zig-zag both halves
    zig = res.points[_chain(res, 1), :2]
    for corner in ZIGZAG[1:3]:  # polyline corners are vertices of its chain exactly
        assert (zig == corner).all(axis=1).any()
    wave = res.points[_chain(res, 0), :2]
    assert objs[0].closest(wave)[1].max() <= 1e-12  # on the spline ...
    assert (
        Curve(np.asarray(SWELL), kind="polyline").closest(wave)[1].max() > 1e-3
    )  # ... not the polyline
    # The same curves with the kinds the other way round are other curves: other vertices.
    with warnings.catch_warnings():  # the zig-zag as a spline bends tightly: may miss 25.65
        warnings.simplefilter("ignore", QualityWarning)
        swapped, _ = _insert_kinds([SWELL, ZIGZAG], ["polyline", "spline"])
    assert not np.array_equal(swapped.points, res.points)


def test_one_kind_for_all_is_the_same_as_that_kind_per_curve():
    curves = [np.asarray(c, dtype=np.float64) for c in ([[0.1, 0.2], [0.9, 0.8]], ZIGZAG)]
    one = run(PTS, TRIS, curves, Options(kind="polyline"))
    each = run(PTS, TRIS, curves, Options(kind=("polyline", "polyline")))
    assert np.array_equal(one.points, each.points)
    assert np.array_equal(one.triangles, each.triangles)


def test_per_curve_closed_and_kind_through_insert_curve():
    mesh = pv.PolyData.from_regular_faces(PTS, TRIS)
    ring = circle((0.5, 0.5), 0.3, 24)
    line = np.array([[0.0, 0.45], [0.4, 0.52], [1.0, 0.55]])
    out = pvcurveinsert.insert_curve(
        mesh, [ring, line], kind=["spline", "polyline"], closed=[True, False]
    )
    assert len(np.unique(out.cell_data["Region"])) == 4  # a disc and a line across it


@pytest.mark.parametrize(
    ("options", "pattern"),
    [
        ({"kind": ["spline"]}, r"kind has 1 value \(one per curve\) but 2 curves were given"),
        ({"kind": ["spline"] * 3}, r"kind has 3 values \(one per curve\) but 2 curves"),
        ({"closed": [False]}, r"closed has 1 value \(one per curve\) but 2 curves"),
        ({"kind": ["spline", "bezier"]}, r"kind\[1\] \(curve 1\): kind must be one of"),
        ({"kind": ["spline", None]}, r"kind\[1\] \(curve 1\)"),
        ({"closed": [False, "yes"]}, r"closed\[1\] \(curve 1\): closed must be None, True"),
        ({"kind": []}, "kind is an empty sequence"),
    ],
)
def test_bad_per_curve_values_are_refused_naming_the_option(options, pattern):
    from pvcurveinsert.core.errors import InvalidOptionError

    mesh = pv.PolyData.from_regular_faces(PTS, TRIS)
    curves = [np.array([[0.1, 0.2], [0.9, 0.8]]), np.array([[0.0, 0.8], [1.0, 0.2]])]
    with pytest.raises(InvalidOptionError, match=pattern):
        pvcurveinsert.insert_curve(mesh, curves, **options)


def test_per_curve_kinds_count_the_curves_as_given_and_survive_clipping():
    """A polyline V that dips out of the square (two pieces inside) with a spline
    wave: the kinds are one per given curve, and each piece keeps its curve's."""
    vee = np.array([[0.1, 0.6], [0.5, -0.2], [0.9, 0.6]])
    wave = np.array([[0.0, 0.3], [0.3, 0.22], [0.6, 0.38], [1.0, 0.3]])
    with pytest.warns(CurveClippedWarning, match="curve 0 leaves the mesh"):
        res = run(PTS, TRIS, [vee, wave], Options(kind=["polyline", "spline"]))
    assert len(res.curve_lines) == 3  # two pieces of the V, the wave
    objs = [Curve(vee, kind="polyline"), Curve(wave, kind="spline")]
    validate.check_result(PTS, TRIS, res, curve=objs)
    assert _regions(res) == 4  # above the wave; below it, left of, between and right of the V
