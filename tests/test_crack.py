"""``crack=True``: the curve opened into two boundary faces (core/crack.py), on every front."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapes import circle, square_mesh

import pvcurveinsert
from pvcurveinsert import cli
from pvcurveinsert.core import names
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import (
    CurveInsertError,
    InvalidCurveError,
    InvalidMeshError,
    InvalidOptionError,
)
from pvcurveinsert.core.meshcheck import boundary_from_keys, edge_keys
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.regions import label_regions
from pvcurveinsert.core.validate import (
    InvalidResultError,
    boundary_edges,
    check_result,
    signed_area,
)

ROOT = Path(__file__).resolve().parents[1]
B2B = np.array([[0.0, 0.37], [1.0, 0.52]])  # boundary to boundary
ONE_TIP = np.array([[0.0, 0.4], [0.6, 0.55]])  # from the boundary to a tip inside
TWO_TIPS = np.array([[0.2, 0.4], [0.7, 0.6]])  # both ends inside


@pytest.fixture(scope="module")
def square():
    return square_mesh("pqa0.002")


def length(line) -> float:
    return float(np.linalg.norm(np.diff(np.asarray(line)[:, :2], axis=0), axis=1).sum())


def boundary_length(points, tris) -> float:
    be = boundary_edges(np.asarray(tris))
    p = np.asarray(points)[:, :2]
    return float(np.linalg.norm(p[be[:, 1]] - p[be[:, 0]], axis=1).sum())


def pieces(tris, n_points) -> int:
    """Cells connected through shared edges: how many pieces the mesh has."""
    return len(np.unique(label_regions(np.asarray(tris), n_points, np.zeros((0, 2), np.int64))))


def at(points, xy) -> int:
    """How many points are exactly at ``xy``."""
    return int(np.count_nonzero((np.asarray(points)[:, :2] == xy).all(axis=1)))


def polydata(points, tris):
    return pv.PolyData.from_regular_faces(np.asarray(points), np.asarray(tris))


def faces(out) -> np.ndarray:
    return np.asarray(out.faces).reshape(-1, 4)[:, 1:]


def crack_run(square, line, **options):
    pts, tris = square
    opts = Options(kind="polyline", crack=True, **options)
    return run(pts, tris, [line], opts, point_data={"T": pts[:, 0] * 10.0})


# ----------------------------------------------------------------------------- one insertion


def test_a_crack_from_boundary_to_boundary_cuts_the_mesh_in_two(square):
    pts, tris = square
    res = crack_run(square, B2B)
    check_result(pts, tris, res, curve=Curve(B2B, kind="polyline"), crack=True)
    grown = boundary_length(res.points, res.triangles) - boundary_length(pts, tris)
    assert grown == pytest.approx(2.0 * length(B2B), rel=1e-12)
    assert pieces(res.triangles, len(res.points)) == 2
    assert len(np.unique(res.cell_data[names.REGION])) == 2
    area = signed_area(res.points[:, :2], res.triangles).sum()
    assert area == pytest.approx(signed_area(pts[:, :2], tris).sum(), rel=1e-12)
    # Both ends are on the boundary: every crack vertex is two points.
    for end in B2B:
        assert at(res.points, end) == 2


def test_a_cracked_result_breaks_the_plain_contract_and_a_tampered_one_the_crack_mode(square):
    pts, tris = square
    res = crack_run(square, B2B)
    with pytest.raises(InvalidResultError, match="the domain changed"):
        check_result(pts, tris, res)  # the crack faces are off the input's boundary
    record = res.field_data[names.CURVE_EDGES]
    half = len(record) // 2
    res.field_data[names.CURVE_EDGES] = record[:half]  # one face only
    with pytest.raises(InvalidResultError, match="one-sided"):
        check_result(pts, tris, res, crack=True)
    res.field_data[names.CURVE_EDGES] = record
    del res.field_data[names.CRACK_IDS]
    with pytest.raises(InvalidResultError, match="records no crack faces"):
        check_result(pts, tris, res, crack=True)


def test_crack_mode_refuses_a_face_that_is_not_open(square):
    pts, tris = square
    plain = run(pts, tris, [B2B], Options(kind="polyline"))
    plain.field_data[names.CRACK_IDS] = np.array([0])  # claims a crack that is not open
    with pytest.raises(InvalidResultError, match="is not a boundary edge"):
        check_result(pts, tris, plain, crack=True)


@pytest.mark.parametrize("line", [ONE_TIP, TWO_TIPS], ids=["one tip", "two tips"])
def test_a_crack_with_interior_tips_keeps_the_tips_single_and_the_mesh_one_piece(square, line):
    pts, tris = square
    res = crack_run(square, line)
    check_result(pts, tris, res, curve=Curve(line, kind="polyline"), crack=True)
    grown = boundary_length(res.points, res.triangles) - boundary_length(pts, tris)
    assert grown == pytest.approx(2.0 * length(line), rel=1e-12)
    assert pieces(res.triangles, len(res.points)) == 1
    assert len(np.unique(res.cell_data[names.REGION])) == 1
    inside = [p for p in line if 0.0 < p[0] < 1.0]
    for tip in inside:
        assert at(res.points, tip) == 1  # a tip is not duplicated
    # Every other crack vertex is two points.
    chain = res.curve_point_ids
    body = [v for v in chain if not any((res.points[v, :2] == t).all() for t in inside)]
    assert all(at(res.points, res.points[v, :2]) == 2 for v in body)


def test_duplicated_points_copy_the_point_data_and_are_new_points(square):
    res = crack_run(square, B2B)
    opid = res.point_data[names.ORIGINAL_POINT_ID]
    assert int(res.field_data["FinalVertices"][0]) == len(res.points)  # copies counted
    xy = res.points[:, :2]
    for v in res.curve_point_ids.tolist():
        twins = np.flatnonzero((xy == xy[v]).all(axis=1))
        assert len(twins) == 2
        a, b = twins
        for key in ("T", names.LENGTH_SCALE, names.POINT_STATUS):
            assert res.point_data[key][a] == res.point_data[key][b]
        assert min(opid[a], opid[b]) == -1  # the copy is a new point


def test_the_record_holds_both_faces_and_the_crack_ids(square):
    res = crack_run(square, B2B)
    record = res.field_data[names.CURVE_EDGES]
    assert res.field_data[names.CRACK_IDS].tolist() == [0]
    assert len(record) == 2 * len(res.curve_edges)
    be = np.sort(boundary_edges(res.triangles), axis=1)
    rec = np.sort(record[:, :2], axis=1)
    n = len(res.points)
    assert np.isin(rec[:, 0] * n + rec[:, 1], be[:, 0] * n + be[:, 1]).all()


def test_a_closed_crack_cuts_the_inclusion_out(square):
    pts, tris = square
    ring = circle()
    res = run(pts, tris, [ring], Options(crack=True))
    check_result(pts, tris, res, curve=Curve(ring), crack=True)
    assert pieces(res.triangles, len(res.points)) == 2
    assert len(np.unique(res.cell_data[names.REGION])) == 2
    grown = boundary_length(res.points, res.triangles) - boundary_length(pts, tris)
    chain = res.points[np.append(res.curve_point_ids, res.curve_point_ids[0])]
    assert grown == pytest.approx(2.0 * length(chain), rel=1e-12)


def test_a_one_edge_crack_between_two_tips_is_refused(square):
    with pytest.raises(InvalidCurveError, match="cannot open it"):
        crack_run(square, np.array([[0.5, 0.5], [0.52, 0.51]]))


@pytest.mark.parametrize("line", [[[0.0, 0.0], [1.0, 0.0]], [[0.0, 0.0], [0.0, 1.0]]])
def test_a_crack_along_the_boundary_is_refused(square, line):
    with pytest.raises(InvalidCurveError, match="runs along the domain boundary"):
        crack_run(square, np.array(line))


def test_a_crack_touching_the_boundary_at_an_inner_vertex_is_refused(square):
    with pytest.raises(InvalidCurveError, match="touches the domain boundary"):
        crack_run(square, np.array([(0.3, 0.3), (0.5, 1.0), (0.7, 0.3)]))


def test_crack_false_changes_nothing(square):
    pts, tris = square
    a = run(pts, tris, [B2B], Options(kind="polyline"))
    b = run(pts, tris, [B2B], Options(kind="polyline", crack=False))
    assert np.array_equal(a.triangles, b.triangles) and np.array_equal(a.points, b.points)
    assert names.CRACK_IDS not in a.field_data


coordinate = st.integers(-10, 110).map(lambda k: k / 100.0)  # corners and sides hit too


@pytest.mark.filterwarnings("ignore")  # clipped curves, quality: not what is tested
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.tuples(coordinate, coordinate), min_size=2, max_size=4),
    st.sampled_from(["spline", "polyline"]),
)
def test_random_cracks_are_valid_and_grow_the_boundary_by_twice_their_length(square, control, kind):
    """Random open curves, clipped where they leave the square: a valid cracked
    mesh whose boundary grows by twice the chains' length, or a clear error."""
    pts, tris = square
    ctrl = np.array(control)
    try:  # what the crack adds is tested: the plain insertion must be valid first
        check_result(pts, tris, run(pts, tris, [ctrl], Options(kind=kind)), crack=False)
    except CurveInsertError:
        assume(False)
    try:
        res = run(pts, tris, [ctrl], Options(kind=kind, crack=True))
    except CurveInsertError as exc:  # a self-crossing or degenerate curve: said so
        assert not isinstance(exc, InvalidResultError)
        return
    check_result(pts, tris, res, curve=Curve(ctrl, kind=kind), crack=True)
    chains = sum(length(res.curve_points[np.asarray(line)]) for line in res.curve_lines)
    grown = boundary_length(res.points, res.triangles) - boundary_length(pts, tris)
    assert grown == pytest.approx(2.0 * chains, rel=1e-9, abs=1e-12)


# ----------------------------------------------------------------------------- sequential


@pytest.fixture(scope="module")
def cracked(square):
    """A crack from the left side to a tip at (0.5, 0.5), through the PyVista front."""
    pts, tris = square
    line = np.array([[0.0, 0.4], [0.5, 0.5]])
    return pvcurveinsert.insert_curve(polydata(pts, tris), line, kind="polyline", crack=True)


def test_a_cracked_mesh_passes_the_mesh_checks_only_with_its_record(cracked):
    pts, tris = np.asarray(cracked.points), faces(cracked)
    record = cracked.field_data[names.CURVE_EDGES]
    ccw = tris  # the cells of a counter-clockwise input stay counter-clockwise
    with pytest.raises(InvalidMeshError, match="a crack in the mesh"):
        boundary_from_keys(pts[:, :2], ccw, edge_keys(ccw, len(pts)))
    be = boundary_from_keys(pts[:, :2], ccw, edge_keys(ccw, len(pts)), crack_faces=record[:, :2])
    assert len(be) > 0
    # Coincident points that are no recorded crack's are still refused.
    other = record[: len(record) // 4, :2]
    with pytest.raises(InvalidMeshError):
        boundary_from_keys(pts[:, :2], ccw, edge_keys(ccw, len(pts)), crack_faces=other)


def test_without_its_crack_ids_a_cracked_mesh_is_refused_as_having_duplicate_points(cracked):
    plain = cracked.copy()
    del plain.field_data[names.CRACK_IDS]
    with pytest.raises(InvalidMeshError, match="merge duplicate points"):
        pvcurveinsert.insert_curve(plain, [[0.1, 0.8], [0.9, 0.85]], kind="polyline")


def test_a_second_crack_from_the_tip_extends_it(cracked):
    ext = np.array([[0.5, 0.5], [0.8, 0.45]])
    out, res = pvcurveinsert.insert_curve(
        cracked, ext, kind="polyline", crack=True, return_result=True
    )
    before = (np.asarray(cracked.points), faces(cracked))
    check_result(
        *before,
        res,
        curve=Curve(ext, kind="polyline"),
        crack=True,
        in_interfaces=cracked.field_data[names.CURVE_EDGES],
    )
    grown = boundary_length(out.points, faces(out)) - boundary_length(*before)
    assert grown == pytest.approx(2.0 * length(ext), rel=1e-12)
    assert at(out.points, [0.5, 0.5]) == 2  # the old tip is opened now
    assert at(out.points, ext[1]) == 1  # the new one is the tip
    assert out.field_data[names.CRACK_IDS].tolist() == [0, 1]
    assert len(np.unique(out.cell_data[names.REGION])) == 1
    # Reaching the boundary cuts the mesh in two: a new Region id.
    last = np.array([[0.8, 0.45], [1.0, 0.45]])
    out2 = pvcurveinsert.insert_curve(out, last, kind="polyline", crack=True)
    assert len(np.unique(out2.cell_data[names.REGION])) == 2
    assert pieces(faces(out2), out2.n_points) == 2


def test_a_plain_curve_extending_the_tip_is_an_interface_and_the_tip_stays_single(cracked):
    ext = np.array([[0.5, 0.5], [0.9, 0.5]])
    out, res = pvcurveinsert.insert_curve(cracked, ext, kind="polyline", return_result=True)
    before = (np.asarray(cracked.points), faces(cracked))
    check_result(*before, res, in_interfaces=cracked.field_data[names.CURVE_EDGES])
    assert at(out.points, [0.5, 0.5]) == 1
    assert boundary_length(out.points, faces(out)) == pytest.approx(boundary_length(*before))


def test_a_later_plain_insertion_keeps_the_crack(cracked):
    line = np.array([[0.1, 0.8], [0.9, 0.85]])
    out, res = pvcurveinsert.insert_curve(cracked, line, kind="polyline", return_result=True)
    before = (np.asarray(cracked.points), faces(cracked))
    check_result(
        *before, res, curve=Curve(line, kind="polyline"),
        in_interfaces=cracked.field_data[names.CURVE_EDGES],
    )  # fmt: skip
    assert out.field_data[names.CRACK_IDS].tolist() == [0]
    assert boundary_length(out.points, faces(out)) == pytest.approx(boundary_length(*before))
    record = out.field_data[names.CURVE_EDGES]
    assert np.count_nonzero(record[:, 2] == 0) == np.count_nonzero(
        cracked.field_data[names.CURVE_EDGES][:, 2] == 0
    )


@pytest.mark.parametrize(
    "curve",
    [[[0.3, 0.1], [0.3, 0.9]], [[0.3, 0.1], [0.3, 0.46]]],
    ids=["crossing", "ending on a face"],
)
def test_a_curve_meeting_a_crack_off_its_tip_is_refused(cracked, curve):
    with pytest.raises(InvalidCurveError, match="not a tip"):
        pvcurveinsert.insert_curve(cracked, curve, kind="polyline")


def test_a_curve_ending_a_hair_off_a_tip_is_refused_with_the_tip(cracked):
    start = [0.5 + 2e-8, 0.5]  # e.g. a tip rounded to float32
    with pytest.raises(InvalidCurveError, match="start the curve exactly at the tip"):
        pvcurveinsert.insert_curve(cracked, [start, [0.8, 0.45]], kind="polyline", crack=True)


def test_bad_crack_ids_are_refused(cracked):
    bad = cracked.copy()
    bad.field_data[names.CRACK_IDS] = np.array([-1])
    with pytest.raises(InvalidMeshError, match="CrackIds"):
        pvcurveinsert.insert_curve(bad, [[0.1, 0.8], [0.9, 0.85]], kind="polyline")


# ----------------------------------------------------------------------------- fronts


def test_crack_under_mpi_is_a_clear_option_error():
    from vtkmodules.vtkParallelCore import vtkDummyController

    from pvcurveinsert.parallel.comm import Comm
    from pvcurveinsert.parallel.driver import insert_curve_mpi

    with pytest.raises(InvalidOptionError, match="not supported under MPI"):
        insert_curve_mpi(Comm(vtkDummyController()), None, None, Options(crack=True))


def test_the_cli_crack_flag(square, tmp_path, capsys):
    pts, tris = square
    mesh = tmp_path / "square.vtu"
    pv.UnstructuredGrid(polydata(pts, tris)).save(mesh)
    curve = tmp_path / "crack.csv"
    curve.write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in B2B))
    out = tmp_path / "out.vtu"
    argv = ["insert", str(mesh), str(curve), "-o", str(out), "--kind", "polyline", "--crack"]
    assert cli.main([*argv, "--no-progress"]) == 0, capsys.readouterr().err
    res = pv.read(out)
    assert res.field_data[names.CRACK_IDS].tolist() == [0]
    tris_out = res.cells.reshape(-1, 4)[:, 1:]
    grown = boundary_length(res.points, tris_out) - boundary_length(pts, tris)
    assert grown == pytest.approx(2.0 * length(B2B), rel=1e-6)
    assert len(np.unique(res.cell_data[names.REGION])) == 2


VTK_CURVES = [[(0.0, 0.4375), (0.5, 0.5)], [(0.5, 0.5), (1.0, 0.5625)]]  # float32-exact


def _vtk_filter(mesh_port, curve_points, crack: bool):
    from vtkmodules.vtkFiltersSources import vtkPolyLineSource

    from pvcurveinsert.algorithm import CurveInsertFilter

    line = vtkPolyLineSource()
    line.SetNumberOfPoints(len(curve_points))
    for k, (x, y) in enumerate(curve_points):
        line.SetPoint(k, x, y, 0.0)
    f = CurveInsertFilter()
    f.SetInputConnection(0, mesh_port)
    f.SetInputConnection(1, line.GetOutputPort())
    f.SetKind("polyline")
    f.SetCrack(crack)
    return f, line


def test_the_vtk_filter_cracks_and_a_downstream_filter_extends_the_crack():
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    from vtkmodules.vtkFiltersSources import vtkPlaneSource

    plane = vtkPlaneSource()
    plane.SetOrigin(0.0, 0.0, 0.0)
    plane.SetPoint1(1.0, 0.0, 0.0)
    plane.SetPoint2(0.0, 1.0, 0.0)
    plane.SetResolution(12, 12)
    tri = vtkTriangleFilter()
    tri.SetInputConnection(plane.GetOutputPort())
    # vtkPlaneSource's points are float32: the tip (0.5, 0.5) is one of them exactly.
    first, _keep1 = _vtk_filter(tri.GetOutputPort(), VTK_CURVES[0], True)
    assert first.GetCrack() is True or first.GetCrack() == 1
    second, _keep2 = _vtk_filter(first.GetOutputPort(0), VTK_CURVES[1], True)
    second.Update()
    tri.Update()

    def bl(data):
        xyz = vtk_to_numpy(data.GetPoints().GetData())
        cells = vtk_to_numpy(data.GetPolys().GetConnectivityArray()).reshape(-1, 3)
        return boundary_length(xyz, cells), cells, len(xyz)

    b0, _, _ = bl(tri.GetOutput())
    b1, _, _ = bl(first.GetOutputDataObject(0))
    b2, cells, n = bl(second.GetOutputDataObject(0))
    l1, l2 = length(VTK_CURVES[0]), length(VTK_CURVES[1])
    assert b1 - b0 == pytest.approx(2 * l1, rel=1e-6)
    assert b2 - b0 == pytest.approx(2 * (l1 + l2), rel=1e-6)
    out = second.GetOutputDataObject(0)
    ids = vtk_to_numpy(out.GetFieldData().GetArray(names.CRACK_IDS))
    assert ids.tolist() == [0, 1]
    assert pieces(cells, n) == 2
    regions = vtk_to_numpy(out.GetCellData().GetArray(names.REGION))
    assert len(np.unique(regions)) == 2


@pytest.mark.paraview
def test_the_paraview_plugin_crack_property(tmp_path):
    from test_paraview import PLUGIN, SCRIPTS, _tool, read_dataset, run_pvpython

    pvpython = _tool("pvpython")
    package = tmp_path / "pvpath"
    package.mkdir()
    (package / "pvcurveinsert").symlink_to(ROOT / "pvcurveinsert", target_is_directory=True)
    done = run_pvpython([pvpython], package, SCRIPTS / "crack.py", PLUGIN, tmp_path)
    report_file = tmp_path / "report.json"
    assert report_file.exists(), f"pvpython wrote no report:\n{done.stdout}\n{done.stderr}"
    report = json.loads(report_file.read_text())
    assert report["loaded"], done.stderr
    assert "ERROR" not in done.stderr, done.stderr
    assert report["property"] == [0, 1]  # the default, then as set
    from vtkmodules.util.numpy_support import vtk_to_numpy

    lengths = []
    for key in ("mesh", "first", "second"):
        data = read_dataset(report[key])
        xyz = vtk_to_numpy(data.GetPoints().GetData())
        cells = vtk_to_numpy(data.GetPolys().GetConnectivityArray()).reshape(-1, 3)
        lengths.append(boundary_length(xyz, cells))
    l1, l2 = length(report["curves"][0]), length(report["curves"][1])
    assert lengths[1] - lengths[0] == pytest.approx(2 * l1, rel=1e-6)
    assert lengths[2] - lengths[0] == pytest.approx(2 * (l1 + l2), rel=1e-6)
    second = read_dataset(report["second"])
    regions = vtk_to_numpy(second.GetCellData().GetArray(names.REGION))
    assert len(np.unique(regions)) == 2
    assert vtk_to_numpy(second.GetFieldData().GetArray(names.CRACK_IDS)).tolist() == [0, 1]


def test_docs_describe_the_crack_record():
    text = (ROOT / "docs" / "data.md").read_text()
    assert "CrackIds" in text
    readme = (ROOT / "README.md").read_text()
    assert readme.index("### Cracks") < readme.index("**Sequential insertion.**")
