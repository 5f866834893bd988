"""The chord-error bound ``max_chord_error``: the spacing shrinks where the curve bends tightly."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pvcurveinsert as pci
from pvcurveinsert import datasets
from pvcurveinsert.core.chorderror import GRADING, curvature, graded, spacing_cap
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.equidistribute import (
    CurveLengthScale,
    chord_capped,
    place_curve_points,
)
from pvcurveinsert.core.errors import InvalidOptionError
from pvcurveinsert.core.lengthscale import LengthScaleField
from pvcurveinsert.core.options import Options

# A hairpin: a gentle sweep with one tight bend, where the mesh's spacing cuts the corner.
HAIRPIN = np.array([[0.0, 0.0], [0.6, 0.05], [0.8, 0.15], [0.6, 0.25], [0.0, 0.3]])


def flat(ls: float):
    return lambda p: np.full(len(p), ls)


def chord_deviations(curve, s: np.ndarray, n: int = 400) -> np.ndarray:
    """Largest distance of the curve from each chord between consecutive ``s``, densely sampled."""
    out = []
    for a, b in zip(s[:-1], s[1:], strict=True):
        x = curve.xy(np.linspace(a, b, n))
        p, q = x[0], x[-1]
        d = q - p
        cross = d[0] * (x[:, 1] - p[1]) - d[1] * (x[:, 0] - p[0])
        out.append(np.max(np.abs(cross)) / np.hypot(*d))
    return np.array(out)


def test_curvature_of_a_straight_spline_and_of_a_polyline_is_zero():
    assert np.all(curvature(Curve([[0, 0], [1, 1], [2, 2]]), np.linspace(0, 2.8, 50)) < 1e-9)
    bent = Curve([[0, 0], [1, 0], [1, 1]], kind="polyline")
    assert np.all(curvature(bent, np.linspace(0, 2, 50)) == 0.0)


def test_graded_limits_the_slope_and_stays_below():
    rng = np.random.default_rng(3)
    s = np.sort(rng.uniform(0, 10, 300))
    h = rng.uniform(0.1, 5.0, 300)
    g = graded(s, h, 0.3)
    assert np.all(g <= h)
    assert np.all(np.abs(np.diff(g)) <= 0.3 * np.diff(s) + 1e-12)
    # the largest such function: where h itself is already graded it is kept
    assert np.allclose(graded(s, 1.0 + 0.1 * s, 0.3), 1.0 + 0.1 * s, rtol=1e-13, atol=0)


@pytest.mark.parametrize("method", ["gauss-seidel", "exact"])
@pytest.mark.parametrize("bound", [0.02, 0.005])
def test_every_chord_is_within_the_bound(method, bound):
    c = Curve(HAIRPIN)
    ls = 0.1
    off = place_curve_points(c, flat(ls), method=method)
    assert chord_deviations(c, off.s_final).max() > bound * ls  # the bound has work to do
    on = place_curve_points(c, flat(ls), method=method, max_chord_error=bound)
    assert chord_deviations(c, on.s_final).max() <= bound * ls
    assert len(on.s_final) > len(off.s_final)


def test_the_bound_is_relative_to_the_local_length_scale():
    c = Curve(HAIRPIN)
    field = lambda p: 0.05 + 0.1 * p[:, 0]  # noqa: E731
    on = place_curve_points(c, field, max_chord_error=0.01)
    s = on.s_final
    mid = c.xy(0.5 * (s[1:] + s[:-1]))
    assert np.all(chord_deviations(c, s) <= 0.01 * field(mid))


def test_closed_curve_is_bounded_through_its_start():
    t = np.linspace(0.0, 2 * np.pi, 13)
    ellipse = Curve(np.c_[0.5 * np.cos(t), 0.08 * np.sin(t)])  # tight ends at (+-0.5, 0)
    on = place_curve_points(ellipse, flat(0.1), max_chord_error=0.01)
    s = np.append(on.s_final, ellipse.length)
    assert chord_deviations(ellipse, s).max() <= 0.01 * 0.1


def test_spacing_grades_smoothly():
    c = Curve(HAIRPIN)
    on = place_curve_points(c, flat(0.1), max_chord_error=0.002)
    h = np.diff(on.s_final)
    ratio = np.maximum(h[1:] / h[:-1], h[:-1] / h[1:])
    # graded at slope g, neighbours differ by (1 + g/2) / (1 - g/2) = 1.22; Gauss-Seidel's
    # 1 % stop and the placement's last interval add a little
    assert ratio.max() <= 1.0 + 2.5 * GRADING
    assert h.min() < 0.5 * h.max()  # it did shrink somewhere


def test_capped_table_is_below_the_length_scale_and_finer_where_needed():
    c = Curve(HAIRPIN)
    base = CurveLengthScale(c, flat(0.1))
    capped = chord_capped(base, flat(0.1), 0.001)
    assert np.all(capped.ls <= 0.1)
    assert capped.ls.min() < 0.05
    assert np.max(np.diff(capped.s)) <= capped.ls.min() / 32 * 1.1
    cap = spacing_cap(c, capped.s, np.full(len(capped.s), 0.1), 0.001)
    assert np.array_equal(capped.ls, np.minimum(0.1, cap))


def test_polyline_is_not_capped():
    c = Curve(HAIRPIN, kind="polyline")
    off = place_curve_points(c, flat(0.1))
    on = place_curve_points(c, flat(0.1), max_chord_error=0.001)
    assert np.array_equal(off.s_final, on.s_final)


def test_off_is_bit_identical():
    c = Curve(HAIRPIN)
    default = place_curve_points(c, flat(0.1))
    zero = place_curve_points(c, flat(0.1), max_chord_error=0.0)
    assert np.array_equal(default.s_final, zero.s_final)
    assert zero.spacing is None


def test_option_is_validated():
    with pytest.raises(InvalidOptionError, match="max_chord_error"):
        Options(max_chord_error=-0.1)
    with pytest.raises(InvalidOptionError, match="max_chord_error"):
        Options(max_chord_error=float("nan"))


def _insert(mesh, curve, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pci.insert_curve(mesh, curve.points, kind=curve.kind, return_result=True, **kw)


def test_example2_coarse_chords_within_the_bound():
    mesh, ec = datasets.example_inputs("example2-coarse")
    c = Curve(ec.points, kind=ec.kind)
    bound = 0.01
    out0, res0 = _insert(mesh, ec)
    out1, res1 = _insert(mesh, ec, max_chord_error=bound)
    cm = res1.checked_mesh
    field = LengthScaleField(cm.xy, cm.tris, cm.measures.length_scale)
    for res, within in ((res0, False), (res1, True)):
        s = np.sort(c.closest(res.curve_points[:, :2])[0])
        mid = c.xy(0.5 * (s[1:] + s[:-1]))
        assert bool(np.all(chord_deviations(c, s) <= bound * field(mid))) is within
    assert out1.field_data["Option_max_chord_error"][0] == bound
    # the default is the paper's: the same output as not giving the option
    out2, _ = _insert(mesh, ec, max_chord_error=0.0)
    assert np.array_equal(out0.points, out2.points)
    assert np.array_equal(out0.cells, out2.cells)


def test_the_chord_error_example_reports_both(tmp_path, capsys):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "chord_error.py"
    spec = importlib.util.spec_from_file_location("chord_error_example", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    runs = module.run(0.01)
    assert runs[0.0]["deviation"].max() > 5 * runs[0.01]["deviation"].max()
    assert np.all(runs[0.01]["deviation"] <= runs[0.01]["allowed"])
    assert module.main(["--screenshot", str(tmp_path / "c.png")]) == 0
    assert (tmp_path / "c.png").stat().st_size > 10_000
    assert "max chord deviation" in capsys.readouterr().out


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(3, 7),
    closed=st.booleans(),
    bound=st.sampled_from([0.05, 0.01, 0.003]),
    method=st.sampled_from(["gauss-seidel", "exact"]),
)
def test_random_splines_keep_every_chord_within_the_bound(seed, n, closed, bound, method):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 1.0, (n, 2))
    closed = closed and n >= 4
    if closed:
        pts = np.vstack([pts, pts[:1]])
    c = Curve(pts)
    assume(not c.self_intersects())
    lo, hi = rng.uniform(0.02, 0.2, 2)
    field = lambda p: lo + (hi - lo) * np.clip(p[:, 0], 0.0, 1.0)  # noqa: E731
    s = place_curve_points(c, field, method=method, max_chord_error=bound).s_final
    if c.closed:
        s = np.append(s, c.length)
    mid = c.xy(0.5 * (s[1:] + s[:-1]))
    assert np.all(chord_deviations(c, s, 200) <= bound * field(mid))
