"""Curves inserted one after another (issue 13): every earlier interface is kept.

Each step inserts one curve into the previous step's output, crossing or
running near the earlier curves (down to a quarter of the length scale away).
After every step:

* the result passes :func:`~pvcurveinsert.core.validate.check_result` with the
  input's interfaces (each survives, as an edge or a chain of edges along the
  same segment, and is in ``CurveEdges`` with its id);
* every earlier interface is complete and unmoved: its vertices of the step
  before are all still its vertices, with the same coordinates (so, step by
  step, those of its own insertion, which ``check_result`` found on its
  curve), and it only gains vertices where a later curve meets it (a vertex of
  both, on the kept edge it split: ``check_result``);
* ``Region`` ids are kept: an unchanged cell keeps its id or takes a new one
  (its region was split), no earlier id disappears, and new ids are above the
  largest earlier one.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapes import grid

import pvcurveinsert
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import CurveInsertError, QualityWarning
from pvcurveinsert.core.validate import check_result

# LS on the 20 x 20 grid (h = 0.05) is 0.7425 h = 0.037: a quarter of it is 0.0093.
H = 0.05
QUARTER_LS = 0.25 * 0.7425 * H


def grid_mesh(n: int = 20) -> pv.PolyData:
    pts, tris = grid(n)
    return pv.PolyData.from_regular_faces(pts, tris)


def circle(cx, cy, r, n=16):
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


FIVE = (
    # (control points, kind): an inclusion, a layer across it, a second layer a
    # quarter LS above the first, a spline across all three, a ring round the first
    (circle(0.5, 0.5, 0.25), "spline"),
    (np.array([[0.0, 0.41], [1.0, 0.46]]), "polyline"),
    (np.array([[0.03, 0.41 + QUARTER_LS], [0.97, 0.46 + QUARTER_LS]]), "polyline"),
    (np.array([[0.32, 0.04], [0.37, 0.5], [0.31, 0.96]]), "spline"),
    (circle(0.5, 0.5, 0.25 + 0.5 * H), "spline"),
)


def quietly(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        return fn(*args, **kw)


def interface_points(mesh) -> dict[int, dict[int, tuple]]:
    """Per curve id of the record: its vertices, point id -> (x, y)."""
    ce = np.asarray(mesh.field_data["CurveEdges"]).reshape(-1, 3)
    out: dict[int, dict[int, tuple]] = {}
    for a, b, c in ce.tolist():
        for v in (a, b):
            out.setdefault(c, {})[v] = tuple(mesh.points[v, :2].tolist())
    return out


def check_step(before, out, res, curves: list[tuple[np.ndarray, str]]) -> None:
    """The promises of one step (see the module docstring); ``curves`` are all curves
    inserted so far, the last one this step's."""
    control, kind = curves[-1]
    record = before.field_data["CurveEdges"] if "CurveEdges" in before.field_data else None
    check_result(
        before.points,
        before.regular_faces,
        res,
        curve=Curve(control, kind=kind),
        in_interfaces=record,
    )
    after = interface_points(out)
    assert sorted(after) == list(range(len(curves))), "earlier ids kept, the new one after"
    if record is None:
        return
    prior = interface_points(before)
    new_vertices = set(after[len(curves) - 1].values())
    for cid, pts in prior.items():
        now = set(after[cid].values())
        old = set(pts.values())
        assert old <= now, f"interface {cid} lost or moved a vertex"
        assert now - old <= new_vertices, f"interface {cid} gained a vertex no new curve meets"
    check_regions(before, out)


def check_regions(before, out) -> None:
    old = np.asarray(before.cell_data["Region"])
    new = np.asarray(out.cell_data["Region"])
    same = np.asarray(out.cell_data["CellStatus"]) == 0
    src = np.asarray(out.cell_data["OriginalCellId"])[same]
    top = int(old.max())
    kept = new[same] == old[src]
    assert (kept | (new[same] > top)).all(), "an unchanged cell changed to an earlier id"
    assert set(np.unique(old).tolist()) <= set(np.unique(new).tolist()), "an id disappeared"
    fresh = np.setdiff1d(np.unique(new), np.unique(old))
    assert (fresh > top).all(), "a new id reuses an earlier one"


def insert_sequence(curves, n: int = 20):
    mesh = grid_mesh(n)
    done = []
    for control, kind in curves:
        done.append((control, kind))
        out, res = quietly(pvcurveinsert.insert_curve, mesh, control, kind=kind, return_result=True)
        check_step(mesh, out, res, done)
        mesh = out
    return mesh


def test_five_curves_crossing_and_running_near_keep_every_earlier_interface():
    mesh = insert_sequence(FIVE)
    # the square, cut by the two layers (3 bands), the spline (6 pieces), and the
    # inclusion and the ring (each band piece they cross split again)
    assert len(np.unique(mesh.cell_data["Region"])) >= 12
    ce = np.asarray(mesh.field_data["CurveEdges"])
    for cid in range(len(FIVE)):  # every interface is still there as edges
        assert (ce[:, 2] == cid).sum() > 5


def test_the_checks_catch_a_moved_interface():
    """The step check is a test: an earlier interface vertex moved is caught."""
    mesh = grid_mesh()
    out1 = quietly(pvcurveinsert.insert_curve, mesh, FIVE[1][0], kind="polyline")
    out2, res = quietly(
        pvcurveinsert.insert_curve, out1, FIVE[3][0], kind="spline", return_result=True
    )
    check_step(out1, out2, res, [FIVE[1], FIVE[3]])
    moved = out2.copy()
    ce = np.asarray(moved.field_data["CurveEdges"])
    v = int(ce[ce[:, 2] == 0][3, 0])
    moved.points[v, 1] += 1e-3
    with pytest.raises(AssertionError, match="interface 0"):
        check_step(out1, moved, res, [FIVE[1], FIVE[3]])


def test_the_checks_catch_a_renumbered_region():
    mesh = grid_mesh()
    out1 = quietly(pvcurveinsert.insert_curve, mesh, FIVE[0][0])
    out2 = quietly(pvcurveinsert.insert_curve, out1, FIVE[1][0], kind="polyline")
    check_regions(out1, out2)
    swapped = out2.copy()
    region = np.asarray(swapped.cell_data["Region"]).copy()
    swapped.cell_data["Region"] = np.where(region == 0, 1, np.where(region == 1, 0, region))
    with pytest.raises(AssertionError, match="earlier id"):
        check_regions(out1, swapped)


# ---------------------------------------------------------------- random sequences


@st.composite
def sequences(draw):
    """Three curves: a line or a circle, then curves across it or beside it (offset
    by a quarter to one length scale), each a line, a spline or a circle."""
    out = []
    for _ in range(3):
        shape = draw(st.sampled_from(["line", "spline", "circle", "beside"]))
        if shape == "beside" and out and out[-1][1] == "polyline":
            prev = out[-1][0]
            d = prev[-1] - prev[0]
            normal = np.array([-d[1], d[0]]) / np.hypot(*d)
            off = draw(st.floats(0.25, 1.0)) * 0.7425 * H * draw(st.sampled_from([-1, 1]))
            shrink = 0.1 * d  # not to the boundary: the offset may leave the square
            out.append((np.array([prev[0] + shrink, prev[-1] - shrink]) + off * normal, "polyline"))
            continue
        if shape == "circle":
            c = draw(st.tuples(st.floats(0.35, 0.65), st.floats(0.35, 0.65)))
            out.append((circle(c[0], c[1], draw(st.floats(0.12, 0.3))), "spline"))
            continue
        ys = draw(st.tuples(st.floats(0.1, 0.9), st.floats(0.1, 0.9), st.floats(0.1, 0.9)))
        horizontal = draw(st.booleans())
        xs = (0.05, 0.5, 0.95)
        pts = np.array([(x, y) if horizontal else (y, x) for x, y in zip(xs, ys, strict=True)])
        if shape == "line":
            out.append((pts[[0, 2]], "polyline"))
        else:
            out.append((pts, "spline"))
    return out


@settings(
    max_examples=12,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(sequences())
def test_random_sequences_keep_every_earlier_interface(curves):
    """A random sequence: each step valid with every earlier interface kept, or a
    clear error the caller can fix (a ValueError naming the cause)."""
    mesh = grid_mesh()
    done = []
    for control, kind in curves:
        done.append((control, kind))
        try:
            out, res = quietly(
                pvcurveinsert.insert_curve, mesh, control, kind=kind, return_result=True
            )
        except CurveInsertError as exc:
            assert isinstance(exc, ValueError), f"not the caller's to fix? {exc}"
            return
        check_step(mesh, out, res, done)
        mesh = out
