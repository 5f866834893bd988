"""The one reader of curve input: what it accepts, what it refuses and how it says so."""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest

from pvcurveinsert.core.curveinput import PLANE_TOLERANCE, as_curve_list, check_plane
from pvcurveinsert.core.errors import CurveOffPlaneWarning, InvalidCurveError

CUBIC = [[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]]

# (input, a fragment of the message): each refused with an InvalidCurveError naming the problem.
REFUSED = {
    "nothing": ([], "no curve was given"),
    "a string": ("0,0.5 1,0.5", "the curve is a string ('0,0.5 1,0.5')"),
    "a string curve in a list": ([CUBIC, "0 0 1 1"], "curve 1 is a string"),
    "a number": (5, "the curve is of type int"),
    "a dict": ({"x": [0, 1]}, "the curve is of type dict"),
    "ragged points": ([[0, 0.5], [0.5], [1, 0.5]], "curve 0 is ragged: point 0 has 2 coordinates"),
    "a ragged second curve": (
        [np.array(CUBIC), [[0, 0], [1, 1, 0]]],
        "curve 1 is ragged: point 0 has 2 coordinates but point 1 has 3",
    ),
    "strings": ([["a", "b"], ["c", "d"]], "curve 0 holds strings (for example 'a')"),
    "a string among numbers": ([[0, "b"], [1, 2]], "holds strings (for example 'b')"),
    "complex": (np.array(CUBIC) + 1j, "curve 0 has complex coordinates"),
    "complex in a list": ([[0, 0.5], [1, 0.5 + 1j]], "curve 0 has complex coordinates"),
    "None": ([[None, 0.5], [1, 0.5]], "not numbers (for example None of type NoneType)"),
    "booleans": (np.ones((3, 2), dtype=bool), "curve 0 has coordinates of dtype bool"),
    "dates": (np.zeros((2, 2), dtype="datetime64[D]"), "dtype datetime64[D]"),
    "NaN": ([[0, 0.5], [np.nan, 0.5]], "curve 0: curve point 1 is not finite: [nan, 0.5]"),
    "NaN in z": ([[0, 0.5, 0], [1, 0.5, np.nan]], "curve point 1 is not finite"),
    "infinity": ([[0, 0.5], [1, np.inf]], "curve point 1 is not finite"),
    "4 columns": (np.zeros((3, 4)), r"shape (k, 2) or (k, 3), got (3, 4)"),
    "flat numbers": ([0.0, 0.5, 1.0, 0.5], "got (4,)"),
    "one point": ([[0.5, 0.5]], "a curve needs at least 2 distinct points, got 1"),
    "no points": (np.zeros((0, 2)), "a curve needs at least 2 distinct points, got 0"),
}


@pytest.mark.parametrize("case", REFUSED)
def test_bad_curve_input_is_a_clear_value_error(case):
    given, fragment = REFUSED[case]
    with pytest.raises(InvalidCurveError) as caught:
        as_curve_list(given)
    assert isinstance(caught.value, ValueError)
    assert fragment in str(caught.value)


def test_no_numpy_message_leaks_through():
    for given, _ in REFUSED.values():
        with pytest.raises(InvalidCurveError) as caught:
            as_curve_list(given)
        assert "inhomogeneous" not in str(caught.value)
        assert "could not convert" not in str(caught.value)


@pytest.mark.parametrize(
    "given",
    [
        CUBIC,
        tuple(tuple(p) for p in CUBIC),
        np.array(CUBIC),
        [np.array(p) for p in CUBIC],
        [np.array(CUBIC)],
        np.array(CUBIC)[None],  # (1, n, 2): a stack of one curve
        [[Fraction(x).limit_denominator(), y] for x, y in CUBIC],
        (np.array(CUBIC) * 10).astype(np.int64) / 10,
    ],
)
def test_every_form_of_one_curve_gives_the_same_array(given):
    (curve,) = as_curve_list(given)
    assert curve.dtype == np.float64 and curve.shape == (4, 2)
    np.testing.assert_array_equal(curve, np.array(CUBIC))


def test_lists_of_curves_of_different_lengths_and_widths():
    curves = as_curve_list([CUBIC, np.zeros((2, 3)) + [[0, 0, 0], [1, 1, 0]]])
    assert [c.shape for c in curves] == [(4, 2), (2, 3)]
    ints = as_curve_list(np.array([[0, 0], [2, 1]], dtype=np.int32))
    assert ints[0].dtype == np.float64
    single = np.array(CUBIC, dtype=np.float32)
    (curve,) = as_curve_list(single)
    assert curve.dtype == np.float64 and np.array_equal(curve, single.astype(np.float64))


def test_the_arrays_are_read_only_and_share_float64_input():
    given = np.array(CUBIC)
    (curve,) = as_curve_list(given)
    assert np.shares_memory(curve, given)
    assert not curve.flags.writeable
    assert given.flags.writeable  # the caller's array is left as it was


def _plane(z, z0=0.0):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_plane([np.column_stack([np.array(CUBIC), z])], z0)
    return [w for w in caught if issubclass(w.category, CurveOffPlaneWarning)]


def test_a_curve_off_the_mesh_plane_is_a_warning_with_the_distance():
    (warning,) = _plane(np.full(4, 0.3))
    assert "curve 0 lies 0.3 off the mesh's plane" in str(warning.message)
    assert "the mesh at z = 0" in str(warning.message)


def test_a_curve_that_is_not_planar_is_refused():
    with pytest.raises(InvalidCurveError, match="curve 0 is not planar: its z runs from 0 to 0.2"):
        _plane(np.array([0.0, 0.1, 0.2, 0.0]))


def test_rounding_is_neither_off_plane_nor_non_planar():
    z0 = 0.1  # a float32 curve over a float64 mesh: z differs by 1.5e-9
    z = np.full(4, np.float32(z0), dtype=np.float64)
    assert z[0] != z0
    assert _plane(z, z0) == []
    assert _plane(np.array([0.0, 1e-9, 0.0, -1e-9])) == []
    tol = PLANE_TOLERANCE * 1.0  # the cubic spans 1 in x
    assert _plane(np.full(4, 2 * tol)) != []
    with pytest.raises(InvalidCurveError):
        _plane(np.array([0.0, 2 * tol, 0.0, 0.0]))


def test_curves_in_x_and_y_lie_in_every_plane():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_plane([np.array(CUBIC)], 5.0)
