"""Earlier interfaces are kept (issue 13 item 2): the interface record and ``constraints=``.

An output records every interface in its field data ``CurveEdges`` (point,
point, curve id); a later insertion on it keeps them with no extra argument,
and ``constraints=`` keeps polylines along mesh edges given explicitly.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
import pyvista as pv
import triangle
from shapes import grid

import pvcurveinsert
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import InvalidCurveError, InvalidMeshError, QualityWarning
from pvcurveinsert.core.interfaces import check_recorded, kept_chains, match_constraints
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.validate import InvalidResultError, check_result


def grid_mesh(n: int = 20) -> pv.PolyData:
    pts, tris = grid(n)
    return pv.PolyData.from_regular_faces(pts, tris)


def circle(cx, cy, r, n=16):
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def record_xy(mesh) -> dict[int, set]:
    """Each curve id of the mesh's record: the set of its edges as coordinate pairs."""
    ce = np.asarray(mesh.field_data["CurveEdges"]).reshape(-1, 3)
    out: dict[int, set] = {}
    for a, b, c in ce.tolist():
        pa, pb = tuple(mesh.points[a, :2].tolist()), tuple(mesh.points[b, :2].tolist())
        out.setdefault(c, set()).add(tuple(sorted((pa, pb))))
    return out


def insert_quietly(mesh, curve, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        return pvcurveinsert.insert_curve(mesh, curve, return_result=True, **kw)


# LS on the 20 x 20 grid (h = 0.05) is 0.7425 h = 0.037: a quarter of it is 0.0093.
QUARTER_LS = 0.25 * 0.7425 * 0.05
SEQUENCE = (
    # (curve, kind, regions after it)
    (np.array([[0.08, 0.3], [0.5, 0.26], [0.92, 0.31]]), "spline", 1),
    (np.array([[0.1, 0.3 + QUARTER_LS], [0.9, 0.3 + QUARTER_LS]]), "polyline", 1),
    (circle(0.5, 0.7, 0.15), "spline", 2),
    (circle(0.5, 0.7, 0.15 + 0.02), "spline", 3),
    # boundary to boundary, crossing all four (the first two 0.25 LS apart): each crossing
    # a vertex of both; the square's two halves, each circle's and the annulus' two halves
    (np.array([[0.5, 0.0], [0.5, 1.0]]), "polyline", 6),
)


def test_five_curves_in_sequence_keep_every_earlier_interface_unmoved():
    """Each earlier interface's edges stay, as coordinate pairs, or are split only
    where a later curve crosses them (at a vertex on the edge, shared by both)."""
    mesh = grid_mesh()
    records = []
    for step, (control, kind, n_regions) in enumerate(SEQUENCE):
        before = record_xy(mesh) if step else {}
        in_record = mesh.field_data["CurveEdges"] if step else None
        old_region = np.asarray(mesh.cell_data["Region"]) if step else None
        out, res = insert_quietly(mesh, control, kind=kind)
        check_result(
            mesh.points,
            mesh.regular_faces,
            res,
            curve=Curve(control, kind=kind),
            in_interfaces=in_record,
        )
        after = record_xy(out)
        assert sorted(after) == list(range(step + 1)), "curve ids: earlier kept, new after"
        for cid, edges in before.items():
            if step == len(SEQUENCE) - 1:  # split where crossed (check_result: along it)
                extra = _points(after[cid]) - _points(edges)
                assert _points(edges) <= _points(after[cid]), f"step {step}: {cid} moved"
                assert len(extra) == (1 if cid < 2 else 2), f"{cid}: crossed once or twice"
                assert all(p[0] == 0.5 for p in extra)
            else:
                assert after[cid] == edges, f"step {step}: interface {cid} changed"
        region = np.asarray(out.cell_data["Region"])
        assert len(np.unique(region)) == n_regions, f"step {step}"
        if old_region is not None:  # unchanged cells keep their id, or a new one (split)
            same = np.asarray(out.cell_data["CellStatus"]) == 0
            src = np.asarray(out.cell_data["OriginalCellId"])[same]
            kept = region[same] == old_region[src]
            assert (kept | (region[same] > old_region.max())).all()
        records.append(after)
        mesh = out
    assert len(records[-1][1]) > 0


def _points(edges: set) -> set:
    return {p for e in edges for p in e}


def test_the_second_of_two_parallel_curves_0005_apart_keeps_the_first():
    mesh = grid_mesh(16)
    first = np.array([[0.1, 0.3], [0.5, 0.6], [0.9, 0.4]])
    out1, _ = insert_quietly(mesh, first)
    out2, res = insert_quietly(out1, first + [0.0, 0.005])
    check_result(
        out1.points,
        out1.regular_faces,
        res,
        curve=Curve(first + [0.0, 0.005]),
        in_interfaces=out1.field_data["CurveEdges"],
    )
    assert record_xy(out2)[0] == record_xy(out1)[0]
    status = np.asarray(out2.point_data["PointStatus"])
    ce = out1.field_data["CurveEdges"]
    # the kept vertices are not moved and not counted as this call's curve vertices
    opid = np.asarray(out2.point_data["OriginalPointId"])
    back = np.full(out1.n_points, -1)
    back[opid[opid >= 0]] = np.flatnonzero(opid >= 0)
    assert (status[back[ce[:, :2].reshape(-1)]] == 0).all()


CROSSINGS = (
    ([[0.3, 0.2], [0.3, 0.8]], "polyline", 1),  # across, near a kept vertex (0.2995, 0.5)
    ([[0.2, 0.3], [0.5, 0.7], [0.8, 0.35]], "spline", 2),  # a spline crossing twice
    ([[0.313, 0.2], [0.37, 0.5]], "polyline", 1),  # ending on it: a T-junction
    ([[0.0, 0.3], [1.0, 0.7]], "polyline", 2),  # boundary to boundary, across
)


@pytest.mark.parametrize(("control", "kind", "n_regions"), CROSSINGS)
def test_a_curve_crossing_a_kept_interface_shares_the_crossing_vertex(control, kind, n_regions):
    mesh = grid_mesh()
    out1, _ = insert_quietly(mesh, [[0.1, 0.5], [0.9, 0.5]], kind="polyline")
    out2, res = insert_quietly(out1, control, kind=kind)
    rec = out1.field_data["CurveEdges"]
    check_result(
        out1.points, out1.regular_faces, res, curve=Curve(control, kind=kind), in_interfaces=rec
    )
    ce = out2.field_data["CurveEdges"]
    kept_vertices = set(ce[ce[:, 2] == 0, :2].reshape(-1).tolist())
    new_vertices = set(ce[ce[:, 2] == 1, :2].reshape(-1).tolist())
    shared = kept_vertices & new_vertices
    n_cross = 2 if kind == "spline" else 1
    assert len(shared) == n_cross
    for v in shared:  # on the kept segment y = 0.5, exactly
        assert out2.points[v, 1] == 0.5
    # the kept interface is now split there: one more edge per crossing
    assert (ce[:, 2] == 0).sum() == (rec[:, 2] == 0).sum() + n_cross
    assert len(np.unique(out2.cell_data["Region"])) == n_regions


def test_a_recorded_pair_that_is_no_edge_is_a_clear_error():
    mesh = grid_mesh()
    out, _ = insert_quietly(mesh, [[0.1, 0.5], [0.9, 0.5]], kind="polyline")
    ce = out.field_data["CurveEdges"].copy()
    ce[0, 1] = 0  # point 0 is the corner (0, 0): not joined to the curve
    out.field_data["CurveEdges"] = ce
    with pytest.raises(InvalidMeshError, match=r"recorded interface edge \(\d+, 0\) of curve 0"):
        insert_quietly(out, [[0.1, 0.2], [0.9, 0.2]])


def test_a_malformed_record_is_a_clear_error():
    xy, tris = grid(2)
    with pytest.raises(InvalidMeshError, match="rows of"):
        check_recorded(xy[:, :2], tris, np.zeros((2, 2), dtype=int))
    with pytest.raises(InvalidMeshError, match="outside"):
        check_recorded(xy[:, :2], tris, [[0, 99, 0]])
    with pytest.raises(InvalidMeshError, match="non-integer"):
        check_recorded(xy[:, :2], tris, [[0.5, 1, 0]])


def triangle_mesh_with_segments():
    """A Triangle mesh of the unit square with an inner polyline as segments."""
    inner = np.array([[0.2, 0.4], [0.5, 0.45], [0.8, 0.4]])
    box = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    v = np.vstack([box, inner])
    seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6]])
    t = triangle.triangulate({"vertices": v, "segments": seg}, "pq30a0.004")
    segs = t["segments"]
    inner_segs = segs[~np.isin(segs, [0, 1, 2, 3]).all(axis=1)]  # not a box side piece
    pts = np.column_stack([t["vertices"], np.zeros(len(t["vertices"]))])
    on_box = (np.isclose(pts[:, 0], 0) | np.isclose(pts[:, 0], 1)) | (
        np.isclose(pts[:, 1], 0) | np.isclose(pts[:, 1], 1)
    )
    inner_segs = inner_segs[~on_box[inner_segs].all(axis=1)]
    return pts, t["triangles"].astype(np.int64), inner_segs


def test_constraints_from_another_mesher_are_kept():
    pts, tris, segs = triangle_mesh_with_segments()
    polylines = [pts[s] for s in segs]  # each Triangle segment a 2-point polyline
    mesh = pv.PolyData.from_regular_faces(pts, tris)
    control = np.array([[0.2, 0.4 + 0.012], [0.5, 0.45 + 0.012], [0.8, 0.4 + 0.012]])
    out, res = insert_quietly(mesh, control, constraints=polylines)
    table = match_constraints(pts[:, :2], tris, polylines, 0)
    check_result(pts, tris, res, curve=Curve(control), in_interfaces=table)
    after = record_xy(out)
    assert len(after) == len(segs) + 1  # one id per constraint, the curve after them
    for k, s in enumerate(segs):
        assert after[k] == {tuple(sorted(map(tuple, pts[s, :2].tolist())))}
    # the constraints split the domain? no: an open polyline inside, one region
    assert len(np.unique(out.cell_data["Region"])) == 1


def test_constraints_across_the_domain_make_regions():
    mesh = grid_mesh()
    row = mesh.points[[21 * 10 + i for i in range(21)]]  # the grid row y = 0.5
    out, _ = insert_quietly(mesh, [[0.2, 0.7], [0.8, 0.72]], constraints=row, kind="polyline")
    assert len(np.unique(out.cell_data["Region"])) == 2
    assert sorted(record_xy(out)) == [0, 1]


def test_a_constraint_that_is_not_a_mesh_edge_names_constraint_segment_and_place():
    mesh = grid_mesh()
    bad = mesh.points[[0, 1, 43]]  # (0,0)-(0.05,0) is an edge; (0.05,0)-(0.05,0.1) is not
    with pytest.raises(InvalidCurveError, match=r"constraint 1, segment 1 from \(0\.05, 0\)"):
        insert_quietly(mesh, [[0.2, 0.7], [0.8, 0.72]], constraints=[mesh.points[[3, 4]], bad])


def test_a_constraint_point_that_is_not_a_mesh_point_is_a_clear_error():
    mesh = grid_mesh()
    with pytest.raises(InvalidCurveError, match="end point is not a point of the mesh"):
        insert_quietly(mesh, [[0.2, 0.7], [0.8, 0.72]], constraints=[[[0, 0], [0.0501, 0]]])


def test_kept_chains_join_edges_of_one_curve():
    xy = np.array([[0.0, 0], [1, 0], [2, 0], [2, 1], [5, 5]])
    chains = kept_chains(xy, np.array([[0, 1, 0], [1, 2, 0], [2, 3, 0]]))
    assert [(c, p.tolist()) for c, p in chains] == [(0, [[0, 0], [1, 0], [2, 0], [2, 1]])]


def test_check_result_refuses_a_lost_input_interface():
    pts, tris = grid(16)
    res1 = run(pts, tris, [np.array([[0.1, 0.3], [0.9, 0.35]])])
    rec = res1.field_data["CurveEdges"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        without = run(res1.points, res1.triangles, [np.array([[0.1, 0.305], [0.9, 0.355]])])
        with_record = run(
            res1.points, res1.triangles, [np.array([[0.1, 0.305], [0.9, 0.355]])], interfaces=rec
        )
    check_result(res1.points, res1.triangles, with_record, in_interfaces=rec)
    with pytest.raises(InvalidResultError, match="interface 0"):
        check_result(res1.points, res1.triangles, without, in_interfaces=rec)


def test_check_result_refuses_an_interface_missing_from_the_record():
    pts, tris = grid(8)
    row = pts[[9 * 4 + i for i in range(9)], :2]
    res = run(pts, tris, [np.array([[0.2, 0.8], [0.8, 0.8]])], constraints=[row])
    table = match_constraints(pts[:, :2], tris, [row], 0)
    check_result(pts, tris, res, in_interfaces=table)
    res.field_data["CurveEdges"] = res.field_data["CurveEdges"][1:]
    with pytest.raises(InvalidResultError, match="not in its CurveEdges"):
        check_result(pts, tris, res, in_interfaces=table)


def test_check_result_accepts_an_interface_split_along_its_segment():
    from pvcurveinsert.core.validate import _interface_pieces

    xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, 0.0]])
    n = 4
    keys = np.array(sorted([0 * n + 3, 1 * n + 3, 0 * n + 2, 1 * n + 2, 2 * n + 3]))
    opid = np.array([0, 1, 2, -1])
    assert _interface_pieces(xy, opid, keys, 0, 1, 1e-12) == [(0, 3), (3, 1)]
    xy_off = xy.copy()
    xy_off[3, 1] = 1e-3  # the new point is off the segment: not a split of it
    assert _interface_pieces(xy_off, opid, keys, 0, 1, 1e-12) is None


def test_the_recorded_interfaces_reach_the_core_with_options_unchanged():
    """constraints is data, not an option: no Option_constraints in the field data."""
    mesh = grid_mesh(8)
    out, _ = insert_quietly(mesh, [[0.2, 0.7], [0.8, 0.72]], constraints=mesh.points[[0, 1]])
    assert "Option_constraints" not in out.field_data
    assert Options().as_dict().keys() == {
        k[len("Option_") :] for k in out.field_data if k.startswith("Option_")
    }


# ---------------------------------------------------------------------------
# The VTK filter's third input and the command line


def test_vtk_filter_keeps_its_constraints_input_and_the_record_of_its_input():
    from pvcurveinsert.algorithm import CurveInsertFilter

    mesh = grid_mesh()
    row = mesh.points[[21 * 10 + i for i in range(21)]]
    f = CurveInsertFilter()
    f.SetKind("polyline")
    f.SetInputDataObject(0, mesh)
    f.SetInputDataObject(1, pv.lines_from_points(np.array([[0.2, 0.7, 0], [0.8, 0.72, 0]])))
    f.SetInputDataObject(2, pv.lines_from_points(row))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        f.Update()
    out = pv.wrap(f.GetOutput())
    assert sorted(record_xy(out)) == [0, 1]
    assert len(np.unique(out.cell_data["Region"])) == 2
    # a second filter on the first's output keeps both without a third input
    g = CurveInsertFilter()
    g.SetKind("polyline")
    g.SetInputDataObject(0, out)
    g.SetInputDataObject(1, pv.lines_from_points(np.array([[0.2, 0.3, 0], [0.8, 0.32, 0]])))
    g.Update()
    again = pv.wrap(g.GetOutput())
    assert record_xy(again)[0] == record_xy(out)[0]
    assert record_xy(again)[1] == record_xy(out)[1]
    assert f.GetNumberOfInputPorts() == 3
    # a third, a spline across the domain and all three: each split at one shared vertex
    h = CurveInsertFilter()
    h.SetInputDataObject(0, again)
    h.SetInputDataObject(1, pv.lines_from_points(np.array([[0.53, 0.0, 0], [0.56, 1.0, 0]])))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QualityWarning)
        h.Update()
    third = pv.wrap(h.GetOutput())
    rec2, rec3 = record_xy(again), record_xy(third)
    assert sorted(rec3) == [0, 1, 2, 3]
    for cid in (0, 1, 2):
        assert _points(rec2[cid]) <= _points(rec3[cid])
        assert len(_points(rec3[cid]) & _points(rec3[3])) == 1
    assert len(np.unique(third.cell_data["Region"])) == 4


def test_vtk_filter_reports_a_bad_constraint_and_gives_empty_outputs():
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand

    from pvcurveinsert.algorithm import CurveInsertFilter

    mesh = grid_mesh()
    f = CurveInsertFilter()
    messages = []

    @calldata_type(VTK_STRING)
    def observe(_obj, _event, text):
        messages.append(text)

    f.AddObserver(vtkCommand.ErrorEvent, observe)
    f.SetInputDataObject(0, mesh)
    f.SetInputDataObject(1, pv.lines_from_points(np.array([[0.2, 0.7, 0], [0.8, 0.72, 0]])))
    f.SetInputDataObject(2, pv.lines_from_points(mesh.points[[0, 43]]))
    f.Update()
    assert f.GetOutput().GetNumberOfCells() == 0
    assert len(messages) == 1 and "constraint 0, segment 0" in messages[0]
    assert "is not an edge of the mesh" in messages[0]


def test_cli_constraints_file(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    mesh = grid_mesh()
    mesh.save(tmp_path / "mesh.vtp")
    row = mesh.points[[21 * 10 + i for i in range(21)]]
    pv.lines_from_points(row).save(tmp_path / "row.vtp")
    (tmp_path / "curve.csv").write_text("x,y\n0.2,0.7\n0.8,0.72\n")
    command = [sys.executable, "-m", "pvcurveinsert.cli", "insert", "mesh.vtp", "curve.csv"]
    command += ["-o", "out.vtu", "--constraints", "row.vtp", "--kind", "polyline", "-q"]
    env = {"PYTHONPATH": str(root)}
    import os

    env = dict(os.environ, **env)
    done = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    out = pv.read(tmp_path / "out.vtu")
    assert sorted(record_xy(out)) == [0, 1]
    bad = [*command[:6], "-o", "bad.vtu", "--constraints", "curve.csv", "-q"]
    done = subprocess.run(bad, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode != 0
    assert "constraint 0, segment 0" in done.stderr


def test_a_curve_put_onto_a_kept_edge_beside_a_crossing_is_a_clear_error():
    """The fuzzer's case: next to the crossing, a point of the new curve lies a
    rounding away from a kept vertex.  It was once put on that vertex (the old 0.05
    LS reuse), so one new edge would have been a kept one; since the insertion
    never moves a curve point, recovery meets the kept edge instead.  Either way it
    is a clear error naming the curve edge, never a silent merge (a valid result
    here needs the crossing handling of curve networks, issue 13 item 1)."""
    import fuzzcases

    u = [0.183465, 0.171608, 0.436901, 0.780409, 0.096991, 0.721562, 0.347035, 0.163713]
    u += [0.910601, 0.683875, 0.878431, 0.140789, 0.412577, 0.815037, 0.305114, 0.980851]
    u += [0.791819, 0.656077, 0.704606, 0.901544, 0.438843, 0.04653, 0.740763, 0.4466]
    case = fuzzcases.Case(
        mesh="non_delaunay", h=0.14, mesh_seed=2120440215, transform="tiny", curve="corner",
        u=u, options={}, reverse=False, then="cross",
    )  # fmt: skip
    out = fuzzcases.run_case(case)
    assert out.verdict == "error", out.message
    assert re.search(
        r"runs along the kept interface 0 from \(|crosses a curve edge \(", out.message
    )


# ---------------------------------------------------------------------------
# Meeting points refined onto the kept edge as the mesh stores it


def test_a_crossing_lands_on_the_kept_edge_of_a_float32_chain():
    """A kept line stored in float32 kinks by rounding at every vertex; fitted as a
    polyline it loses those vertices.  The crossing is refined against the edge the
    mesh has: within rounding of it, and the curve's own point."""
    from pvcurveinsert.core.interfaces import kept_crossings
    from pvcurveinsert.core.predicates import orient2d

    chain = np.linspace([-0.5, 0.024166], [0.5, -0.034167], 20).astype(np.float32).astype(float)
    table = np.column_stack([np.arange(19), np.arange(1, 20), np.zeros(19, dtype=int)])
    curve = Curve([[0.3, -0.6], [0.32, 0.6]])
    ((s, (x, y)),) = kept_crossings([curve], chain, table)[0]
    k = int(np.searchsorted(chain[:, 0], x)) - 1
    a, b = chain[k], chain[k + 1]
    d = abs((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])) / np.hypot(*(b - a))
    assert d <= 4 * 2.0**-52 * max(abs(x), abs(y))
    np.testing.assert_array_equal(curve.xy([s])[0], [x, y])
    refit = Curve(chain, kind="polyline").control_points  # what the fit keeps
    assert len(refit) == 2 and orient2d(*refit[0], *refit[1], x, y) != 0 or d == 0


def test_a_curve_ending_a_hair_off_a_kept_edge_is_a_clear_error():
    from pvcurveinsert.core.interfaces import kept_crossings

    xy = np.array([[0.0, 0.5], [1.0, 0.5]])
    curve = Curve([[0.3, 0.2], [0.3, 0.5 - 1e-12]], kind="polyline")
    with pytest.raises(InvalidCurveError, match=r"curve 0 ends .* kept interface 7"):
        kept_crossings([curve], xy, np.array([[0, 1, 7]]))


def test_a_spline_through_a_kept_vertex_meets_it_there():
    from pvcurveinsert.core.interfaces import kept_crossings

    xy = np.array([[0.0, 0.5], [0.4, 0.5], [1.0, 0.55]])
    curve = Curve([[0.2, 0.1], [0.4, 0.5], [0.45, 0.9]])  # a control point on the vertex
    ((_, p),) = kept_crossings([curve], xy, np.array([[0, 1, 0], [1, 2, 0]]))[0]
    assert p == (0.4, 0.5)
