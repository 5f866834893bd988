"""Property-based: random quality meshes x random smooth curves.

Every insertion either gives a result that passes the independent contract
check (valid, conforming, same domain, curve present, local) or raises a
clear CurveInsertError — never an invalid mesh, never another exception.
"""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from shapes import square_mesh

from pvcurveinsert.core import names
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveClippedWarning, CurveInsertError, QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.quality import min_angles
from pvcurveinsert.core.validate import check_result

unit = st.floats(min_value=0.05, max_value=0.95)


@st.composite
def meshes(draw):
    area = draw(st.floats(min_value=0.0008, max_value=0.02))
    n_extra = draw(st.integers(min_value=0, max_value=6))
    extra = np.array([[draw(unit), draw(unit)] for _ in range(n_extra)]).reshape(-1, 2)
    return square_mesh(f"pq30a{area:.6f}", extra if n_extra else None)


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
    opts = Options(closed=closed)
    pd = {"x": points[:, 0].copy()}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", QualityWarning)
            warnings.simplefilter("ignore", CurveClippedWarning)  # boundary-to-boundary curves
            res = run(points, tris, [control], opts, point_data=pd)
    except CurveInsertError as exc:
        assert str(exc)  # a message that says something
        return
    c = Curve(control, closed=closed)
    ls = res.curve_point_data[names.LENGTH_SCALE]
    check_result(points, tris, res, in_point_data=pd, curve=c, curve_tolerance=0.06 * ls.max())
    assert res.statistics["FinalMinAngle"] > 0.0
    input_min = float(min_angles(points[:, :2], tris).min())
    assert res.statistics["InitialMinAngle"] == input_min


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
