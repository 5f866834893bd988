"""Curve input as the caller gives it, turned into the engine's one form, or a clear error.

Every front hands its curve input here (:func:`pvcurveinsert.insert_curve`,
the VTK layer after it has turned polylines into arrays, the engine's
:func:`~.pipeline.run`): :func:`as_curve_list` makes a list of ``(n, 2)`` or
``(n, 3)`` float64 arrays, one per curve, and refuses with an
:class:`~.errors.InvalidCurveError` that names the curve, and the point where
it helps, whatever is not control points: strings, ragged lists, complex,
boolean or other non-numeric values, NaN or infinite coordinates, fewer than
two points.

Given z, a curve must be planar (its z constant, to ``PLANE_TOLERANCE``
relative to its size): a curve that is not is refused, since projecting it
would insert another curve than the one given.  A planar curve in another
plane than the mesh's is inserted projected onto the mesh's plane, with a
:class:`~.errors.CurveOffPlaneWarning` that gives the distance
(:func:`check_plane`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from .errors import CurveOffPlaneWarning, InvalidCurveError

# Relative tolerance of "the same z": far above float32 rounding (6e-8), which
# curves sampled by VTK sources carry, far below any offset a user means.
PLANE_TOLERANCE = 1e-6

_WHAT = (
    "give control points as an (n, 2) or (n, 3) array of numbers, a list of such arrays "
    "(one per curve), or a polyline dataset"
)


def as_curve_list(curves) -> list[np.ndarray]:
    """The curves as a list of ``(n, 2)`` or ``(n, 3)`` float64 arrays, validated.

    A single ``(n, 2|3)`` array, or a list of n points, is one curve; a list
    of such arrays (they may differ in length) or an ``(m, n, 2|3)`` array is
    m curves.  The arrays returned are read-only; they share memory with the
    input where its dtype already is float64.

    Raises
    ------
    InvalidCurveError
        Naming the curve and what is wrong: no curve, a string, ragged
        points, non-numeric or complex values, a shape other than
        ``(n, 2|3)``, fewer than two points, a NaN or infinite coordinate.

    Examples
    --------
    >>> [c.shape for c in as_curve_list([[0, 0], [1, 0.5]])]
    [(2, 2)]
    >>> [c.shape for c in as_curve_list([[[0, 0], [1, 0]], [[0, 1], [1, 1], [2, 1]]])]
    [(2, 2), (3, 2)]
    >>> as_curve_list([[0, 0], [1 + 2j, 0]])
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidCurveError: curve 0 has complex coordinates; coordinates \
must be real numbers
    """
    items = _split(curves)
    return [_curve_array(k, item) for k, item in enumerate(items)]


def _split(curves) -> list:
    """The per-curve items of ``curves`` (not yet converted)."""
    if isinstance(curves, (str, bytes)):
        msg = f"the curve is a string ({_short(curves)}); {_WHAT}"
        raise InvalidCurveError(msg)
    if isinstance(curves, np.ndarray) and curves.dtype != object:
        if curves.ndim == 3:
            return list(curves)
        return [curves]
    if not _is_sequence(curves):
        msg = f"the curve is of type {type(curves).__name__}; {_WHAT}"
        raise InvalidCurveError(msg)
    items = list(curves)
    if not items:
        raise InvalidCurveError("no curve was given")
    # A list whose first item is a point (depth 1) or a number is one curve;
    # one whose first item is a list of points is a list of curves.
    return [items] if _depth(items[0]) <= 1 else items


def _is_sequence(value) -> bool:
    return isinstance(value, (Sequence, np.ndarray)) and not isinstance(value, (str, bytes))


def _depth(value, limit: int = 4) -> int:
    """Nesting depth of sequences (a number 0, a point 1, a curve 2), without numpy's parse."""
    depth = 0
    while depth < limit and _is_sequence(value):
        if isinstance(value, np.ndarray) and value.dtype != object:
            return depth + value.ndim
        depth += 1
        if len(value) == 0:
            break
        value = value[0]
    return depth


def _curve_array(k: int, item) -> np.ndarray:
    """One curve's control points as a read-only ``(n, 2|3)`` float64 array."""
    if isinstance(item, (str, bytes)):
        msg = f"curve {k} is a string ({_short(item)}); {_WHAT}"
        raise InvalidCurveError(msg)
    arr = _numbers(k, _as_array(k, item))
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        msg = f"curve {k}: control points must have shape (k, 2) or (k, 3), got {arr.shape}"
        raise InvalidCurveError(msg)
    if len(arr) < 2:
        msg = f"curve {k}: a curve needs at least 2 distinct points, got {len(arr)}"
        raise InvalidCurveError(msg)
    finite = np.isfinite(arr).all(axis=1)
    if not finite.all():
        bad = int(np.flatnonzero(~finite)[0])
        msg = f"curve {k}: curve point {bad} is not finite: {arr[bad].tolist()}"
        raise InvalidCurveError(msg)
    view = arr.view()
    view.flags.writeable = False  # the engine never writes the caller's points
    return view


def _as_array(k: int, item) -> np.ndarray:
    try:
        return np.asarray(item)
    except (TypeError, ValueError):
        pass
    # numpy refuses nested lists of unequal lengths ("inhomogeneous shape").
    lengths = [len(p) if _is_sequence(p) else 0 for p in item] if _is_sequence(item) else []
    if lengths and len(set(lengths)) > 1:
        first = lengths[0]
        other = next(i for i, n in enumerate(lengths) if n != first)
        msg = (
            f"curve {k} is ragged: point 0 has {first} coordinates but point {other} has "
            f"{lengths[other]}; every point needs the same 2 or 3 coordinates"
        )
    else:
        msg = f"curve {k} is not an array of points (numpy cannot read it as one); {_WHAT}"
    raise InvalidCurveError(msg)


def _numbers(k: int, arr: np.ndarray) -> np.ndarray:
    """``arr`` as float64, refusing what is not real numbers."""
    kind = arr.dtype.kind
    if kind in "fiu":
        return arr.astype(np.float64, copy=False)
    if kind == "O":  # numpy would turn None into NaN and drop imaginary parts with a warning
        odd = [v for v in arr.ravel() if not _is_real(v)][:1]
        if not odd:
            return arr.astype(np.float64)
        odd = odd[0]
        if not isinstance(odd, (complex, np.complexfloating)):
            msg = (
                f"curve {k} holds values that are not numbers (for example {_short(odd)} "
                f"of type {type(odd).__name__}); {_WHAT}"
            )
            raise InvalidCurveError(msg)
    if kind in "cO":
        msg = f"curve {k} has complex coordinates; coordinates must be real numbers"
        raise InvalidCurveError(msg)
    if kind in "US":  # numpy makes [[0, "b"], ...] all strings: show one that is no number
        values = arr.ravel().tolist()
        example = _short(next((v for v in values if not _parses(v)), values[0]))
        msg = f"curve {k} holds strings (for example {example}); coordinates must be numbers"
        raise InvalidCurveError(msg)
    msg = f"curve {k} has coordinates of dtype {arr.dtype}; coordinates must be real numbers"
    raise InvalidCurveError(msg)


def _is_real(value) -> bool:
    """A real number (int, float, numpy scalars, Fraction ...); not a bool, string or None."""
    if isinstance(value, (str, bytes, bool, np.bool_, complex, np.complexfloating)):
        return False
    return _parses(value)


def _parses(value) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def _short(value) -> str:
    text = repr(str(value) if isinstance(value, (str, np.str_)) else value)
    return text if len(text) <= 40 else text[:37] + "..."


def check_plane(curves: Sequence[np.ndarray], z0: float) -> None:
    """Refuse a curve that is not planar; warn when a planar curve lies off ``z = z0``.

    Curves given in x and y only lie in every plane.  The tolerance is
    ``PLANE_TOLERANCE`` times the largest of the curve's extent in x and y,
    ``|z0|`` and the curve's ``|z|``.

    Raises
    ------
    InvalidCurveError
        If a curve's z is not constant (the message gives its range).

    Warns
    -----
    CurveOffPlaneWarning
        If a planar curve lies off the mesh's plane; it is inserted projected
        onto it (the message gives the distance).

    Examples
    --------
    >>> check_plane([np.array([[0.0, 0, 0], [1, 0, 0]])], 0.0)
    >>> check_plane([np.array([[0.0, 0, 0], [1, 0, 0.5]])], 0.0)
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidCurveError: curve 0 is not planar: its z runs from 0 \
to 0.5; a curve must lie in one plane z = const (the mesh lies in z = 0)
    """
    for k, c in enumerate(curves):
        if c.shape[1] < 3:
            continue
        z = c[:, 2]
        lo, hi = float(z.min()), float(z.max())
        extent = float(np.max(np.ptp(c[:, :2], axis=0)))
        tol = PLANE_TOLERANCE * max(extent, abs(z0), abs(lo), abs(hi))
        if hi - lo > tol:
            msg = (
                f"curve {k} is not planar: its z runs from {lo:.6g} to {hi:.6g}; a curve must "
                f"lie in one plane z = const (the mesh lies in z = {z0:.6g})"
            )
            raise InvalidCurveError(msg)
        off = max(abs(lo - z0), abs(hi - z0))
        if off > tol:
            msg = (
                f"curve {k} lies {off:.6g} off the mesh's plane (the curve at z = {lo:.6g}, "
                f"the mesh at z = {z0:.6g}); it is inserted projected onto the mesh's plane"
            )
            warnings.warn(msg, CurveOffPlaneWarning, stacklevel=2)
