"""Property-based: random quality meshes x random smooth curves.

Every insertion either gives a result that passes the independent contract
check (valid, conforming, same domain, curve present, local) or raises a
clear CurveInsertError — never an invalid mesh, never another exception.
"""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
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
