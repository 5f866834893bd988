"""The optional compiled kernels give bit for bit the numpy path's results.

Every test runs the same call with ``PVCURVEINSERT_ACCEL=0`` (numpy, the
reference) and ``=1`` (numba) and compares the bytes.  A counting wrapper
around each kernel proves the compiled path really ran.  Skipped only where
numba is not installed (it is in the ``test`` extra, so CI has it), except
the test that the numpy path runs where numba cannot be imported.
"""

from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest
from shapes import EXAMPLE1_CUBIC, circle, square_mesh
from test_benchmarks import load_script

import pvcurveinsert.core
from pvcurveinsert.core import _accel, _accel_numba, band, measure
from pvcurveinsert.core.errors import InvalidMeshError

needs_numba = pytest.mark.skipif(
    importlib.util.find_spec("numba") is None,
    reason="numba is not installed (pip install -e '.[fast]')",
)
KERNELS = ("measure_chunk", "points_near", "cells_touching")


@pytest.fixture
def calls(monkeypatch):
    """Calls of each kernel, counted while the test runs."""
    count = dict.fromkeys(KERNELS, 0)
    for name in KERNELS:
        kernel = getattr(_accel_numba, name)

        def counted(*args, _kernel=kernel, _name=name):
            count[_name] += 1
            return _kernel(*args)

        monkeypatch.setattr(_accel_numba, name, counted)
    return count


def both(monkeypatch, fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` with numpy, then with the compiled kernels."""
    out = []
    for mode in ("0", "1"):
        monkeypatch.setenv(_accel.ENV, mode)
        out.append(fn(*args, **kwargs))
    return out


def same_bytes(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@needs_numba
def test_switch(monkeypatch):
    monkeypatch.setenv(_accel.ENV, "0")
    assert _accel.kernels() is None
    monkeypatch.setenv(_accel.ENV, "1")
    assert _accel.kernels() is _accel_numba
    assert _accel.available()


def test_switch_default_is_numpy(monkeypatch):
    monkeypatch.delenv(_accel.ENV, raising=False)
    assert _accel.kernels() is None  # opt-in: numba's start-up costs more than it saves


@needs_numba
def test_fingerprint_cases_bit_identical(monkeypatch, calls):
    """The 20 insertions of benchmarks/fingerprint.py, hashed array by array."""
    monkeypatch.syspath_prepend(str(load_script.__globals__["ROOT"] / "benchmarks"))
    fp = load_script("fingerprint")
    cases = list(fp.cases())
    numpy_prints, numba_prints = both(
        monkeypatch, lambda: [fp.fingerprint(m, c, kind, o) for _, m, c, kind, o in cases]
    )
    for (label, *_), a, b in zip(cases, numpy_prints, numba_prints, strict=True):
        assert a == b, label
    assert all(calls[k] > 0 for k in KERNELS), calls


@needs_numba
@pytest.mark.parametrize("flip", [False, True])
def test_measure_mesh_bit_identical(monkeypatch, calls, flip):
    pts, tris = square_mesh("pq30a0.0005")
    rng = np.random.default_rng(5)
    tris = tris[rng.permutation(len(tris))]
    if flip:  # clockwise cells: the same sums, the other orientation
        tris = tris[:, ::-1]
    for kw in ({}, {"length_scale": False, "area_sums": True}, {"min_angle": False}):
        a, b = both(monkeypatch, measure.measure_mesh, pts, tris, **kw)
        assert a.orientation == b.orientation == (-1 if flip else 1)
        for name in ("min_angle", "length_scale", "area_sums"):
            x, y = getattr(a, name), getattr(b, name)
            assert (x is None and y is None) or same_bytes(x, y), (kw, name)
    assert calls["measure_chunk"] > 0


@needs_numba
def test_measure_uncertain_cells(monkeypatch, calls):
    """Slivers whose orientation the error bound leaves open are decided exactly
    (the same count either way), on a mesh larger than one chunk."""
    n = measure.CHUNK + 10
    x = np.arange(n + 2, dtype=float)
    pts = np.column_stack([x, np.where(np.arange(n + 2) % 2 == 1, 1e-17 * x, 0.0)])
    pts = np.vstack([pts, [[0.0, 1.0]]])
    tris = np.column_stack([np.full(n, n + 2), np.arange(n), np.arange(n) + 1])
    tris = np.vstack([tris, [[0, 2, 1]]])  # a sliver of tiny, exactly decided area
    a, b = both(monkeypatch, lambda: _error_or_measures(pts, tris))
    assert a == b
    assert calls["measure_chunk"] > 0


def _error_or_measures(pts, tris):
    try:
        m = measure.measure_mesh(pts, tris, length_scale=False, area_sums=True)
    except (InvalidMeshError, ValueError) as exc:  # NaN: the exact test's own error
        return f"{type(exc).__name__}: {exc}"
    return m.orientation, m.min_angle.tobytes(), m.area_sums.tobytes()


@needs_numba
@pytest.mark.parametrize(
    "tris",
    [
        [[0, 1, 2], [1, 3, 2], [1, 3, 7]],  # an id out of range
        [[0, 1, 2], [1, 3, 2], [1, -1, 2]],  # a negative id
        [[0, 1, 2], [1, 3, 1]],  # a repeated point
        [[0, 1, 2], [1, 2, 3]],  # inverted
        [[0, 1, 2], [0, 1, 4]],  # zero area
    ],
)
def test_measure_errors_identical(monkeypatch, calls, tris):
    pts = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1], [2, 0]])
    a, b = both(monkeypatch, lambda: _error_or_measures(pts, np.array(tris)))
    assert isinstance(a, str) and a == b


@needs_numba
def test_measure_non_finite_coordinates(monkeypatch, calls):
    pts = np.array([[0.0, 0], [1, 0], [0, 1], [np.nan, 1], [np.inf, 2]])
    tris = np.array([[0, 1, 2], [1, 3, 2], [1, 4, 2]])
    a, b = both(monkeypatch, lambda: _error_or_measures(pts, tris))
    assert a == b


@needs_numba
def test_other_id_types_take_the_numpy_path(monkeypatch, calls):
    pts, tris = square_mesh("pq30a0.01")
    a, b = both(monkeypatch, measure.smallest_angles, pts, tris.astype(np.int32))
    assert same_bytes(a, b) and calls["measure_chunk"] == 0


@needs_numba
def test_smallest_angles_bit_identical(monkeypatch, calls):
    pts, tris = square_mesh("pq20a0.001")
    shuffled = tris[np.random.default_rng(1).permutation(len(tris))][:, ::-1]
    a, b = both(monkeypatch, measure.smallest_angles, pts, shuffled)
    assert same_bytes(a, b) and calls["measure_chunk"] > 0
    bad = np.vstack([tris, [[0, 1, len(pts)]]])
    for mode in ("0", "1"):  # an id out of range: numpy's own error either way
        monkeypatch.setenv(_accel.ENV, mode)
        with pytest.raises(IndexError):
            measure.smallest_angles(pts, bad)


@needs_numba
def test_tube_passes_bit_identical(monkeypatch, calls):
    pts, tris = square_mesh("pq30a0.0005")
    xy = np.ascontiguousarray(pts[:, :2])
    rng = np.random.default_rng(2)
    for centres in (EXAMPLE1_CUBIC, circle(), rng.random((40, 2)) * 1.4 - 0.2):
        for radius in (0.01, 0.05, 0.3):
            a, b = both(monkeypatch, band.points_near, xy, centres, radius)
            assert same_bytes(a, b) and 0 < a.sum() <= len(xy)
            c, d = both(monkeypatch, band._cells_touching, tris, a)
            assert same_bytes(c, d) and len(c)
    assert calls["points_near"] > 0 and calls["cells_touching"] > 0


@needs_numba
def test_cells_touching_bad_ids_take_the_numpy_path(monkeypatch):
    tris = np.array([[0, 1, 2], [1, 2, 5]])
    mark = np.array([False, True, False, False])
    for mode in ("0", "1"):
        monkeypatch.setenv(_accel.ENV, mode)
        with pytest.raises(IndexError):
            band._cells_touching(tris, mark)


def test_without_numba_the_numpy_path_runs(monkeypatch):
    """As in Debian's ParaView: switched on, but numba cannot be imported."""
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba raises ImportError
    monkeypatch.delitem(sys.modules, "pvcurveinsert.core._accel_numba")
    monkeypatch.delattr(pvcurveinsert.core, "_accel_numba")
    monkeypatch.setattr(_accel, "_loaded", [])
    monkeypatch.setenv(_accel.ENV, "1")
    with pytest.warns(RuntimeWarning, match="numba is not installed"):
        assert _accel.kernels() is None
    assert not _accel.available()
    pts = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]])
    m = measure.measure_mesh(pts, [[0, 1, 2], [1, 3, 2]], length_scale=False, area_sums=True)
    assert m.orientation == 1 and m.area_sums.tolist() == [1.0, 2.0, 2.0, 1.0]


@needs_numba
@pytest.mark.filterwarnings("ignore:invalid value encountered in cast")  # numpy's, on the NaN
def test_points_near_nan_takes_the_numpy_path(monkeypatch, calls):
    xy = np.array([[0.0, 0.0], [np.nan, 0.1], [0.1, 0.0]])
    for mode in ("0", "1"):  # numpy's gather of the NaN's square fails either way
        monkeypatch.setenv(_accel.ENV, mode)
        with pytest.raises(IndexError):
            band.points_near(xy, np.array([[0.0, 0.05]]), 0.2)
    assert calls["points_near"] == 1
