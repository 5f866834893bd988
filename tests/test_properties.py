"""Property-based: random meshes of several generators x random curves.

Every insertion either gives a result that passes the independent contract
check (valid, conforming, same domain, every curve vertex on the curve to
rounding, local) or raises a clear CurveInsertError — never an invalid mesh,
never another exception.  An invalid result showing one of the open engine
bugs of ``fuzzcases.KNOWN_BUGS`` (strict xfail reproducers in
``tests/test_known_bugs.py``) is an event, not a failure.
"""

from __future__ import annotations

import warnings

import numpy as np
from fuzzcases import known_bug, make_curve, make_mesh_data
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from shapes import square_mesh

from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveClippedWarning, CurveInsertError, QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.quality import min_angles
from pvcurveinsert.core.validate import InvalidResultError, check_result

unit = st.floats(min_value=0.05, max_value=0.95)


@st.composite
def meshes(draw):
    area = draw(st.floats(min_value=0.0008, max_value=0.02))
    n_extra = draw(st.integers(min_value=0, max_value=6))
    extra = np.array([[draw(unit), draw(unit)] for _ in range(n_extra)]).reshape(-1, 2)
    return square_mesh(f"pq30a{area:.6f}", extra if n_extra else None)


OTHER_MESHES = ("delaunay", "pv_plane", "pv_disc", "gmsh", "triangle_other", "rotated")
OTHER_CURVES = ("tangent", "hug", "corner", "float32_line")


@st.composite
def other_insertions(draw):
    """A mesh of another generator and a curve drawn against it (fuzzcases' builders)."""
    h = draw(st.sampled_from((0.07, 0.1, 0.14)))
    xy, tris, data = make_mesh_data(
        draw(st.sampled_from(OTHER_MESHES)), h, draw(st.integers(0, 10_000))
    )
    u = draw(st.lists(st.floats(0.0, 1.0), min_size=24, max_size=24))
    control, kind, closed = make_curve(draw(st.sampled_from(OTHER_CURVES)), u, xy, tris, h)
    points = np.column_stack([np.asarray(xy, np.float64), np.zeros(len(xy))])
    return points, tris, control, Options(kind=kind, closed=closed), data


@st.composite
def curves(draw):
    kind = draw(st.sampled_from(["open", "closed", "boundary"]))
    if kind == "open":
        n = draw(st.integers(min_value=2, max_value=5))
        pts = np.array([[draw(unit), draw(unit)] for _ in range(n)])
        return pts, None
    if kind == "closed":
        cx, cy = draw(st.floats(0.35, 0.65)), draw(st.floats(0.35, 0.65))
        rx, ry = draw(st.floats(0.08, 0.3)), draw(st.floats(0.08, 0.3))
        k = draw(st.integers(min_value=5, max_value=12))
        phase = draw(st.floats(0, 2 * np.pi))
        a = phase + np.linspace(0, 2 * np.pi, k, endpoint=False)
        pts = np.column_stack([cx + rx * np.cos(a), cy + ry * np.sin(a)])
        return np.vstack([pts, pts[:1]]), True
    y0, y1 = draw(st.floats(0.2, 0.8)), draw(st.floats(0.2, 0.8))
    ym = draw(st.floats(0.3, 0.7))
    pts = np.array([[0.0, y0], [0.5, ym], [1.0, y1]])
    return pts, None


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(meshes(), curves())
def test_random_insertions_are_valid_or_refused(mesh, curve):
    points, tris = mesh
    control, closed = curve
    pd = {"x": points[:, 0].copy()}
    res = _valid_or_refused(points, tris, control, Options(closed=closed), pd)
    if res is None:
        return
    assert res.statistics["FinalMinAngle"] > 0.0
    input_min = float(min_angles(points[:, :2], tris).min())
    assert res.statistics["InitialMinAngle"] == input_min


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(other_insertions())
def test_other_generators_and_awkward_curves_are_valid_or_refused(insertion):
    """Delaunay, PyVista (float32 points, 2-component TextureCoordinates) and gmsh meshes;
    curves tangent to or along the boundary, 1-degree corners, float32 lines."""
    points, tris, control, opts, data = insertion
    _valid_or_refused(points, tris, control, opts, {"x": points[:, 0].copy(), **data})


def _valid_or_refused(points, tris, control, opts, pd):
    """The result if it passes the contract check; None if refused or a known bug."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", QualityWarning)
            warnings.simplefilter("ignore", CurveClippedWarning)  # boundary-to-boundary curves
            res = run(points, tris, [control], opts, point_data=pd)
    except CurveInsertError as exc:
        assert str(exc)  # a message that says something
        event("refused")
        return None
    try:
        check_result(
            points,
            tris,
            res,
            in_point_data=pd,
            curve=Curve(control, kind=opts.kind, closed=opts.closed),
        )
    except InvalidResultError as exc:
        if not known_bug(str(exc)):
            raise
        event(f"known bug: {known_bug(str(exc))}")
        return None
    event("valid")
    return res


def _run_quietly(points, tris, control, opts, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        warnings.simplefilter("ignore", CurveClippedWarning)
        return run(points, tris, [control], opts, **kwargs)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(meshes(), curves(), curves(), st.booleans())
def test_reusing_the_mesh_checks_gives_what_a_fresh_run_gives(mesh, first, second, clockwise):
    points, tris = mesh
    if clockwise:
        tris = tris[:, ::-1].copy()
    try:
        checked = _run_quietly(points, tris, first[0], Options(closed=first[1])).checked_mesh
    except CurveInsertError:
        event("first curve refused")
        return  # the mesh is fine, the first curve was not: nothing to reuse
    opts = Options(closed=second[1])
    outcomes = []
    for reuse in (None, checked):
        try:
            outcomes.append(_run_quietly(points, tris, second[0], opts, checked=reuse))
        except CurveInsertError as exc:
            outcomes.append(str(exc))
    fresh, again = outcomes
    if isinstance(fresh, str):
        event("second curve refused")
        assert again == fresh  # the same refusal, with the same message
        return
    event("results compared")
    np.testing.assert_array_equal(again.points, fresh.points)
    np.testing.assert_array_equal(again.triangles, fresh.triangles)
    for key, values in fresh.cell_data.items():
        np.testing.assert_array_equal(again.cell_data[key], values)
    for key, values in fresh.point_data.items():
        np.testing.assert_array_equal(again.point_data[key], values)
    assert again.statistics == {**fresh.statistics, "ReusedMeshChecks": 1}
