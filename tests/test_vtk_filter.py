"""CurveInsertFilter in real VTK pipelines: reader -> filter -> writers, and vtkio's conversions."""

from __future__ import annotations

import doctest
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonComputationalGeometry import vtkParametricSpline
from vtkmodules.vtkCommonCore import (
    vtkCommand,
    vtkOutputWindow,
    vtkPoints,
    vtkStringArray,
    vtkStringOutputWindow,
)
from vtkmodules.vtkCommonDataModel import (
    VTK_QUAD,
    VTK_TRIANGLE,
    vtkCellArray,
    vtkPolyData,
    vtkUnstructuredGrid,
)
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersSources import (
    vtkLineSource,
    vtkParametricFunctionSource,
    vtkPlaneSource,
    vtkPolyLineSource,
)
from vtkmodules.vtkIOXML import (
    vtkXMLPolyDataReader,
    vtkXMLPolyDataWriter,
    vtkXMLUnstructuredGridReader,
    vtkXMLUnstructuredGridWriter,
)

from pvcurveinsert import algorithm, vtkio
from pvcurveinsert.algorithm import CurveInsertFilter
from pvcurveinsert.core.errors import InternalError, InvalidCurveError, InvalidMeshError
from pvcurveinsert.core.options import Options
from pvcurveinsert.vtkio import cell_types, curves_from_polydata, insert_curve_vtk, mesh_to_arrays

DATA = Path(__file__).resolve().parents[1] / "pvcurveinsert" / "data"
EXAMPLE1_CURVE = [(0.0, 0.5), (0.3, 0.4), (0.7, 0.6), (1.0, 0.5)]
RESULT_POINT_ARRAYS = ("LengthScale", "PointStatus", "OriginalPointId")
RESULT_CELL_ARRAYS = ("MinAngle", "CellStatus", "OriginalCellId")


# ----------------------------------------------------------------------------- helpers


def read_vtu(path) -> vtkUnstructuredGrid:
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory) -> Path:
    """Example 1's coarse mesh plus a point array, a cell array, a string array, field data."""
    grid = read_vtu(DATA / "example1-coarse.vtu")
    xyz = vtk_to_numpy(grid.GetPoints().GetData())
    temperature = numpy_to_vtk(xyz[:, 0] + 2 * xyz[:, 1], deep=True)
    temperature.SetName("Temperature")
    grid.GetPointData().AddArray(temperature)
    material = numpy_to_vtk(np.arange(grid.GetNumberOfCells(), dtype=np.int32) % 3, deep=True)
    material.SetName("Material")
    grid.GetCellData().AddArray(material)
    labels = vtkStringArray()
    labels.SetName("Label")
    for i in range(grid.GetNumberOfPoints()):
        labels.InsertNextValue(f"p{i}")
    grid.GetPointData().AddArray(labels)
    origin = vtkStringArray()
    origin.SetName("Origin")
    origin.InsertNextValue("example1-coarse")
    grid.GetFieldData().AddArray(origin)
    path = tmp_path_factory.mktemp("mesh") / "example1.vtu"
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    assert writer.Write() == 1
    return path


def polyline_source(points) -> vtkPolyLineSource:
    source = vtkPolyLineSource()
    source.SetNumberOfPoints(len(points))
    for i, (x, y) in enumerate(points):
        source.SetPoint(i, x, y, 0.0)
    return source


def make_filter(mesh_source, curve_source) -> CurveInsertFilter:
    """The filter fed by two upstream algorithms (kept alive with it: an output port
    does not own its producer)."""
    f = CurveInsertFilter()
    f.SetInputConnection(0, mesh_source.GetOutputPort())
    f.SetInputConnection(1, curve_source.GetOutputPort())
    f.upstream = (mesh_source, curve_source)
    return f


def string_observer(messages: list):
    @calldata_type(VTK_STRING)
    def observe(_obj, _event, text):
        messages.append(text)

    return observe


def names(attributes) -> set[str]:
    return {attributes.GetArrayName(i) for i in range(attributes.GetNumberOfArrays())}


def array(attributes, name) -> np.ndarray:
    data = attributes.GetAbstractArray(name)
    assert data is not None, f"missing array {name}"
    return vtk_to_numpy(data)


def field_value(dataset, name) -> float:
    return float(vtk_to_numpy(dataset.GetFieldData().GetArray(name))[0])


def edges_of(dataset) -> set[tuple[int, int]]:
    cells = dataset.GetPolys() if dataset.IsA("vtkPolyData") else dataset.GetCells()
    tris = vtk_to_numpy(cells.GetConnectivityArray()).reshape(-1, 3)
    pairs = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    return {(int(min(a, b)), int(max(a, b))) for a, b in pairs}


def assert_curve_is_chain_of_edges(mesh, curve) -> None:
    mesh_xyz = vtk_to_numpy(mesh.GetPoints().GetData())
    lookup = {tuple(p): i for i, p in enumerate(mesh_xyz.tolist())}
    ids = [lookup[tuple(p)] for p in vtk_to_numpy(curve.GetPoints().GetData()).tolist()]
    edges = edges_of(mesh)
    lines = curve.GetLines()
    conn = vtk_to_numpy(lines.GetConnectivityArray())
    offsets = vtk_to_numpy(lines.GetOffsetsArray())
    for start, stop in pairwise(offsets):
        chain = [ids[k] for k in conn[start:stop]]
        for a, b in pairwise(chain):
            assert (min(a, b), max(a, b)) in edges, f"curve segment {a}-{b} is not a mesh edge"


# ----------------------------------------------------------------------------- the pipeline


@pytest.fixture(scope="module")
def pipeline_outputs(mesh_file, tmp_path_factory):
    """Reader -> CurveInsertFilter -> one XML writer per port; the files read back."""
    out = tmp_path_factory.mktemp("out")
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, polyline_source(EXAMPLE1_CURVE))
    writers = [vtkXMLUnstructuredGridWriter(), vtkXMLUnstructuredGridWriter()]
    writers.append(vtkXMLPolyDataWriter())
    files = [out / "result.vtu", out / "annotated.vtu", out / "curve.vtp"]
    for port, (writer, path) in enumerate(zip(writers, files, strict=True)):
        writer.SetInputConnection(f.GetOutputPort(port))
        writer.SetFileName(str(path))
        assert writer.Write() == 1, f"writing port {port} failed"
    curve_reader = vtkXMLPolyDataReader()
    curve_reader.SetFileName(str(files[2]))
    curve_reader.Update()
    reader.Update()
    return read_vtu(files[0]), read_vtu(files[1]), curve_reader.GetOutput(), reader.GetOutput()


def test_port0_is_a_triangle_grid_with_result_and_input_arrays(pipeline_outputs):
    result, _, _, source = pipeline_outputs
    assert result.GetNumberOfCells() > source.GetNumberOfCells()
    assert set(cell_types(result).tolist()) == {VTK_TRIANGLE}
    point_names, cell_names = names(result.GetPointData()), names(result.GetCellData())
    assert {*RESULT_POINT_ARRAYS, "Temperature"} <= point_names
    assert {*RESULT_CELL_ARRAYS, "Material"} <= cell_names
    # a string array is carried: kept points keep theirs, a new point takes a source point's
    labels = result.GetPointData().GetAbstractArray("Label")
    assert labels.IsA("vtkStringArray") and labels.GetNumberOfValues() == result.GetNumberOfPoints()
    opid = array(result.GetPointData(), "OriginalPointId")
    values = [labels.GetValue(k) for k in range(labels.GetNumberOfValues())]
    assert all(v == f"p{o}" for v, o in zip(values, opid.tolist(), strict=True) if o >= 0)
    n_in = source.GetNumberOfPoints()
    assert all(int(v[1:]) < n_in for v, o in zip(values, opid.tolist(), strict=True) if o < 0)
    assert array(result.GetPointData(), "LengthScale").dtype == np.float64
    assert array(result.GetPointData(), "PointStatus").dtype == np.uint8
    assert array(result.GetCellData(), "MinAngle").min() > 20.0
    assert field_value(result, "Inserted") >= 8
    assert result.GetFieldData().GetAbstractArray("Origin").GetValue(0) == "example1-coarse"


def test_port0_keeps_unchanged_points_and_their_data_exactly(pipeline_outputs):
    result, _, _, source = pipeline_outputs
    status = array(result.GetPointData(), "PointStatus")
    original = array(result.GetPointData(), "OriginalPointId")
    kept = (status == 0) & (original >= 0)
    assert kept.sum() > source.GetNumberOfPoints() // 2
    xyz = vtk_to_numpy(result.GetPoints().GetData())
    source_xyz = vtk_to_numpy(source.GetPoints().GetData())
    np.testing.assert_array_equal(xyz[kept], source_xyz[original[kept]])
    temperature = array(result.GetPointData(), "Temperature")
    np.testing.assert_array_equal(
        temperature[kept], array(source.GetPointData(), "Temperature")[original[kept]]
    )


def test_port0_contains_the_curve_of_port2_as_edges(pipeline_outputs):
    result, _, curve, _ = pipeline_outputs
    assert curve.GetNumberOfLines() == 1
    assert_curve_is_chain_of_edges(result, curve)
    curve_xyz = vtk_to_numpy(curve.GetPoints().GetData())
    np.testing.assert_allclose(curve_xyz[0, :2], EXAMPLE1_CURVE[0], atol=1e-12)
    np.testing.assert_allclose(curve_xyz[-1, :2], EXAMPLE1_CURVE[-1], atol=1e-12)


def test_port1_is_the_input_annotated(pipeline_outputs):
    result, annotated, _, source = pipeline_outputs
    assert annotated.GetNumberOfPoints() == source.GetNumberOfPoints()
    assert annotated.GetNumberOfCells() == source.GetNumberOfCells()
    assert {"LengthScale", "Removed", "Temperature"} <= names(annotated.GetPointData())
    assert {"MinAngle", "Material"} <= names(annotated.GetCellData())
    removed = array(annotated.GetPointData(), "Removed")
    assert removed.dtype == np.uint8
    assert int(removed.sum()) == field_value(result, "Removed")
    assert array(annotated.GetCellData(), "MinAngle").min() > 30.0  # the input is good
    assert "LengthScale" not in names(source.GetPointData())  # the input itself is untouched


def test_port2_is_the_curve_with_arc_lengths(pipeline_outputs):
    result, _, curve, _ = pipeline_outputs
    assert {"LengthScale", "ArcLength", "InitialArcLength"} <= names(curve.GetPointData())
    assert "CurveId" in names(curve.GetCellData())
    arc = array(curve.GetPointData(), "ArcLength")
    assert arc[0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(arc) > 0)
    assert curve.GetNumberOfPoints() == field_value(result, "Inserted")


def test_polydata_in_gives_polydata_out_with_line_source_curve():
    plane = vtkPlaneSource()
    plane.SetResolution(12, 12)
    triangulate = vtkTriangleFilter()
    triangulate.SetInputConnection(plane.GetOutputPort())
    line = vtkLineSource()
    line.SetPoint1(-0.5, -0.05, 0.0)
    line.SetPoint2(0.5, 0.1, 0.0)
    f = make_filter(triangulate, line)
    f.SetKind("polyline")
    f.Update()
    result, annotated, curve = (f.GetOutputDataObject(p) for p in range(3))
    assert [o.GetClassName() for o in (result, annotated, curve)] == ["vtkPolyData"] * 3
    assert result.GetNumberOfPolys() == result.GetNumberOfCells() > 288
    assert_curve_is_chain_of_edges(result, curve)


# ----------------------------------------------------------------------------- behaviour


def test_changing_an_option_reexecutes_and_setting_the_same_value_does_not(mesh_file):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, polyline_source(EXAMPLE1_CURVE))
    runs = []
    f.AddObserver(vtkCommand.StartEvent, lambda *_: runs.append(1))
    f.Update()
    f.Update()
    assert len(runs) == 1
    inserted = field_value(f.GetOutputDataObject(0), "Inserted")
    f.SetLengthScaleFactor(1.0)  # the default: no change, no Modified()
    f.Update()
    assert len(runs) == 1
    f.SetLengthScaleFactor(0.5)
    f.Update()
    assert len(runs) == 2
    assert field_value(f.GetOutputDataObject(0), "Inserted") > inserted


def _outputs(f) -> list:
    """Points, connectivity and every array of the three ports, for comparing runs."""
    out = []
    for port in range(3):
        data = f.GetOutputDataObject(port)
        cells = (
            data.GetLines()
            if port == 2
            else (data.GetCells() if data.IsA("vtkUnstructuredGrid") else data.GetPolys())
        )
        out.append(vtk_to_numpy(data.GetPoints().GetData()).copy())
        out.append(vtk_to_numpy(cells.GetConnectivityArray()).copy())
        for attrs in (data.GetPointData(), data.GetCellData()):
            numeric = sorted(n for n in names(attrs) if attrs.GetArray(n) is not None)
            out += [(n, array(attrs, n).copy()) for n in numeric]
    return out


def _assert_same_outputs(a: list, b: list) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, tuple):
            assert x[0] == y[0]
            np.testing.assert_array_equal(x[1], y[1])
        else:
            np.testing.assert_array_equal(x, y)


def test_a_moved_curve_reuses_the_mesh_checks_and_matches_a_fresh_filter(mesh_file):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    curve = polyline_source(EXAMPLE1_CURVE)
    f = make_filter(reader, curve)
    f.Update()
    assert field_value(f.GetOutputDataObject(0), "ReusedMeshChecks") == 0
    moved = [(x, y + 0.04) for x, y in EXAMPLE1_CURVE]
    for i, (x, y) in enumerate(moved):
        curve.SetPoint(i, x, y, 0.0)
    f.Update()
    assert field_value(f.GetOutputDataObject(0), "ReusedMeshChecks") == 1
    fresh = make_filter(reader, polyline_source(moved))
    fresh.Update()
    assert field_value(fresh.GetOutputDataObject(0), "ReusedMeshChecks") == 0
    _assert_same_outputs(_outputs(f), _outputs(fresh))
    f.SetMinAngle(20.0)  # another option: the same mesh, still no checks
    f.Update()
    assert field_value(f.GetOutputDataObject(0), "ReusedMeshChecks") == 1


def test_a_modified_mesh_is_checked_again(mesh_file):
    grid = read_vtu(mesh_file)
    f = CurveInsertFilter()
    f.SetInputDataObject(0, grid)
    curve = polyline_source(EXAMPLE1_CURVE)
    f.SetInputConnection(1, curve.GetOutputPort())
    f.upstream = curve
    f.Update()
    assert field_value(f.GetOutputDataObject(0), "ReusedMeshChecks") == 0
    # Move one interior point across its neighbours: a cell turns over.  With
    # Modified() the filter must see it and check the mesh again.
    xyz = vtk_to_numpy(grid.GetPoints().GetData())
    tris = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 3)
    inner = int(tris[0][np.argmax(np.abs(xyz[tris[0], 0] - 0.5) + np.abs(xyz[tris[0], 1] - 0.5))])
    centre = xyz[tris].mean(axis=1)
    far = int(np.argmax(np.linalg.norm(centre - xyz[inner], axis=1)))
    saved = xyz[inner].copy()
    xyz[inner] = centre[far]
    grid.GetPoints().Modified()
    messages = []
    f.AddObserver(vtkCommand.ErrorEvent, string_observer(messages))
    assert f.GetExecutive().Update() == 0
    assert messages and ("overlap" in messages[0] or "inverted" in messages[0]), messages
    xyz[inner] = saved  # back as it was: valid again, and checked again
    grid.GetPoints().Modified()
    f.Update()
    assert field_value(f.GetOutputDataObject(0), "ReusedMeshChecks") == 0


def test_progress_events_rise_to_one_and_name_the_stages(mesh_file):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, polyline_source(EXAMPLE1_CURVE))
    seen, stages = [], set()

    def on_progress(obj, _event):
        seen.append(obj.GetProgress())
        stages.add(obj.GetProgressText())

    f.AddObserver(vtkCommand.ProgressEvent, on_progress)
    f.Update()
    inside = [p for p in seen if 0.0 < p < 1.0]
    assert len(inside) >= 3
    assert seen == sorted(seen)
    assert seen[-1] == 1.0
    assert len(stages - {None, ""}) >= 3


def test_abort_during_execution_fails_with_empty_outputs(mesh_file):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, polyline_source(EXAMPLE1_CURVE))
    warnings: list[str] = []
    f.AddObserver(vtkCommand.WarningEvent, string_observer(warnings))

    def abort_when_started(obj, _event):
        if 0.0 < obj.GetProgress() < 1.0:
            obj.SetAbortExecute(1)

    f.AddObserver(vtkCommand.ProgressEvent, abort_when_started)
    assert f.GetExecutive().Update() == 0
    assert any("aborted" in w for w in warnings)
    assert all(f.GetOutputDataObject(p).GetNumberOfPoints() == 0 for p in range(3))


def short_curve() -> vtkPolyLineSource:
    return polyline_source([(-0.4, 0), (0.4, 0.1)])


def quad_plane() -> vtkPlaneSource:
    plane = vtkPlaneSource()
    plane.SetResolution(4, 4)
    return plane


def test_quad_mesh_gives_an_error_event_and_a_failed_update():
    f = make_filter(quad_plane(), short_curve())
    errors: list[str] = []
    f.AddObserver(vtkCommand.ErrorEvent, string_observer(errors))
    assert f.GetExecutive().Update() == 0
    assert len(errors) == 1
    assert "cell 0 is a VTK_QUAD" in errors[0]
    assert "Triangulate" in errors[0]
    assert all(f.GetOutputDataObject(p).GetNumberOfPoints() == 0 for p in range(3))
    assert f.LastResult is None


def test_without_observer_the_error_goes_to_the_vtk_output_window():
    f = make_filter(quad_plane(), short_curve())
    previous = vtkOutputWindow.GetInstance()
    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    try:
        assert f.GetExecutive().Update() == 0
    finally:
        vtkOutputWindow.SetInstance(previous)
    text = window.GetOutput()
    assert "ERROR: CurveInsertFilter: cell 0 is a VTK_QUAD" in text


def test_invalid_option_fails_the_update_with_the_option_message(mesh_file):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, polyline_source(EXAMPLE1_CURVE))
    errors: list[str] = []
    f.AddObserver(vtkCommand.ErrorEvent, string_observer(errors))
    f.SetMinAngle(50.0)
    assert f.GetExecutive().Update() == 0
    assert "min_angle must be in [0, 33], got 50.0" in errors[0]
    assert f.GetOutputDataObject(0).GetNumberOfCells() == 0


def test_engine_quality_warning_goes_to_the_vtk_warning_output(mesh_file):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    hairpin = [(0.1, 0.45), (0.9, 0.5), (0.1, 0.55)]  # a 7 degree corner no refinement can fix
    f = make_filter(reader, polyline_source(hairpin))
    f.SetKind("polyline")
    warnings: list[str] = []
    f.AddObserver(vtkCommand.WarningEvent, string_observer(warnings))
    assert f.GetExecutive().Update() == 1
    assert len(warnings) == 1
    assert "QualityWarning" in warnings[0] and "min_angle=25.65" in warnings[0]
    assert f.GetOutputDataObject(0).GetNumberOfCells() > 174


def test_every_option_has_a_setter_and_getter_with_modified_only_on_change():
    f = CurveInsertFilter()
    defaults = Options()
    assert f.GetOptions() == defaults
    new_values = {
        "Kind": "polyline",
        "Closed": 1,
        "LengthScaleFactor": 2.0,
        "MaxChordError": 0.05,
        "RemovalFactor": 0.25,
        "Equidistribution": "exact",
        "EquidistributionTolerance": 1e-4,
        "MaxSweeps": 50,
        "Smooth": 0,
        "Refine": 0,
        "MinAngle": 20.0,
        "MaxRefinementPoints": 10,
        "CellDataTransfer": "parent",
        "Crack": 1,
    }
    assert len(new_values) == len(Options.names())
    for name, value in new_values.items():
        setter, getter = getattr(f, f"Set{name}"), getattr(f, f"Get{name}")
        before = f.GetMTime()
        setter(value)
        assert f.GetMTime() > before, name
        after = f.GetMTime()
        setter(value)
        assert f.GetMTime() == after, name
        assert getter() == value, name
    options = f.GetOptions()
    assert options.closed is True and options.smooth is False and options.kind == "polyline"
    f.SetClosed(-1)
    assert f.GetClosed() is None
    f.SetOptions(defaults)
    assert f.GetOptions() == defaults


def test_insert_curve_vtk_leaves_the_input_untouched(mesh_file):
    grid = read_vtu(mesh_file)
    before = vtk_to_numpy(grid.GetPoints().GetData()).copy()
    arrays_before = names(grid.GetPointData()), names(grid.GetCellData())
    out, annotated, curve, result = insert_curve_vtk(grid, np.array(EXAMPLE1_CURVE))
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPoints().GetData()), before)
    assert (names(grid.GetPointData()), names(grid.GetCellData())) == arrays_before
    assert out.GetNumberOfPoints() == len(result.points)
    assert annotated.GetPoints() is not None and curve.GetNumberOfLines() == 1


# ----------------------------------------------------------------------------- vtkio


@pytest.mark.parametrize("module", [vtkio, algorithm])
def test_docstring_examples_run(module):
    failed, attempted = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert attempted > 0 and failed == 0


def test_mesh_to_arrays_reads_zero_copy_and_read_only(mesh_file):
    grid = read_vtu(mesh_file)
    points, triangles, point_data, cell_data = mesh_to_arrays(grid)
    assert points.shape == (104, 3) and triangles.shape == (174, 3)
    assert np.shares_memory(points, vtk_to_numpy(grid.GetPoints().GetData()))
    assert not points.flags.writeable and not triangles.flags.writeable
    assert set(point_data) == {"Temperature", "Label"} and set(cell_data) == {"Material"}
    assert not point_data["Temperature"].flags.writeable
    assert point_data["Label"].dtype.kind == "U" and point_data["Label"][3] == "p3"


def test_mesh_to_arrays_names_the_first_non_triangle_cell():
    grid = vtkUnstructuredGrid()
    points = vtkPoints()
    for xy in [(0, 0), (1, 0), (1, 1), (0, 1), (2, 0), (2, 1)]:
        points.InsertNextPoint(*xy, 0.0)
    grid.SetPoints(points)
    grid.InsertNextCell(VTK_TRIANGLE, 3, [0, 1, 2])
    grid.InsertNextCell(VTK_TRIANGLE, 3, [0, 2, 3])
    grid.InsertNextCell(VTK_QUAD, 4, [1, 4, 5, 2])
    with pytest.raises(InvalidMeshError, match="cell 2 is a VTK_QUAD.*Triangulate"):
        mesh_to_arrays(grid)
    poly = vtkPolyData()
    poly.SetPoints(points)
    cells = vtkCellArray()
    cells.InsertNextCell(3, [0, 1, 2])
    cells.InsertNextCell(4, [1, 4, 5, 2])
    poly.SetPolys(cells)
    with pytest.raises(InvalidMeshError, match="cell 1 is a VTK_QUAD"):
        mesh_to_arrays(poly)
    with pytest.raises(InvalidMeshError, match="no cells"):
        mesh_to_arrays(vtkUnstructuredGrid())


def test_curves_from_line_polyline_and_spline_sources():
    line = vtkLineSource()
    line.SetResolution(5)
    poly = polyline_source(EXAMPLE1_CURVE)
    spline = vtkParametricSpline()
    spline_points = vtkPoints()
    for x, y in EXAMPLE1_CURVE:
        spline_points.InsertNextPoint(x, y, 0.0)
    spline.SetPoints(spline_points)
    spline_source = vtkParametricFunctionSource()
    spline_source.SetParametricFunction(spline)
    spline_source.SetUResolution(40)
    shapes = []
    for source in (line, poly, spline_source):
        source.Update()
        (curve,) = curves_from_polydata(source.GetOutput())
        shapes.append(curve.shape)
    assert shapes == [(6, 3), (4, 3), (41, 3)]


def test_curves_from_points_only_closed_cells_and_chained_segments():
    points = vtkPoints()
    for xy in [(0, 0), (1, 0), (1, 1), (0, 1)]:
        points.InsertNextPoint(*xy, 0.0)
    cloud = vtkPolyData()
    cloud.SetPoints(points)
    (curve,) = curves_from_polydata(cloud)
    np.testing.assert_array_equal(curve[:, :2], [(0, 0), (1, 0), (1, 1), (0, 1)])
    segments = vtkPolyData()
    segments.SetPoints(points)
    lines = vtkCellArray()
    for a, b in [(0, 1), (1, 2), (2, 3), (3, 0)]:
        lines.InsertNextCell(2, [a, b])
    segments.SetLines(lines)
    (ring,) = curves_from_polydata(segments)
    assert len(ring) == 5 and np.array_equal(ring[0], ring[-1])  # closed: first point repeated
    two = vtkCellArray()
    two.InsertNextCell(2, [0, 1])
    two.InsertNextCell(3, [2, 3, 0])
    segments.SetLines(two)
    assert [len(c) for c in curves_from_polydata(segments)] == [2, 3]
    with pytest.raises(InvalidCurveError, match="no points"):
        curves_from_polydata(vtkPolyData())


def test_mesh_state_changes_with_every_array_the_checks_read(mesh_file):
    grid = read_vtu(mesh_file)
    state = vtkio.mesh_state(grid)
    assert vtkio.mesh_state(grid) == state  # reading changes nothing
    for touch in (
        lambda: grid.GetPoints().GetData().Modified(),
        lambda: grid.GetCells().GetConnectivityArray().Modified(),
        lambda: grid.GetCells().GetOffsetsArray().Modified(),
        lambda: vtkio._cell_types_array(grid).Modified(),
    ):
        touch()
        assert vtkio.mesh_state(grid) != state
        state = vtkio.mesh_state(grid)
    assert vtkio.mesh_state(read_vtu(mesh_file)) != state  # another object, same contents


# ----------------------------------------------------------------------------- bad curve input


def polyline_source_3d(points) -> vtkPolyLineSource:
    source = vtkPolyLineSource()
    source.SetNumberOfPoints(len(points))
    for i, point in enumerate(points):
        source.SetPoint(i, *point)
    return source


def _run_filter(mesh_file, curve_source):
    """Update a filter on the mesh file; (update status, error texts, warning texts)."""
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, curve_source)
    errors: list[str] = []
    warned: list[str] = []
    f.AddObserver(vtkCommand.ErrorEvent, string_observer(errors))
    f.AddObserver(vtkCommand.WarningEvent, string_observer(warned))
    return f, f.GetExecutive().Update(), errors, warned


def test_a_curve_off_the_mesh_plane_is_a_vtk_warning_with_the_distance(mesh_file):
    lifted = [(x, y, 0.3) for x, y in EXAMPLE1_CURVE]
    f, status, errors, warned = _run_filter(mesh_file, polyline_source_3d(lifted))
    assert status == 1 and errors == []
    assert len(warned) == 1
    assert "CurveOffPlaneWarning: curve 0 lies 0.3 off the mesh's plane" in warned[0]
    z = vtk_to_numpy(f.GetOutputDataObject(0).GetPoints().GetData())[:, 2]
    assert np.all(z == 0.0)


@pytest.mark.parametrize(
    ("points", "fragment"),
    [
        ([(0.0, 0.5, 0.0), (0.5, 0.4, 0.1), (1.0, 0.5, 0.0)], "curve 0 is not planar"),
        ([(0.0, 0.5, 0.0), (0.5, float("nan"), 0.0), (1.0, 0.5, 0.0)], "point 1 is not finite"),
    ],
)
def test_a_bad_curve_fails_the_update_with_its_message_not_an_internal_error(
    mesh_file, points, fragment
):
    f, status, errors, _ = _run_filter(mesh_file, polyline_source_3d(points))
    assert status == 0
    assert len(errors) == 1 and fragment in errors[0]
    assert "internal error" not in errors[0]
    assert all(f.GetOutputDataObject(p).GetNumberOfPoints() == 0 for p in range(3))


def _triangles() -> vtkPolyData:
    plane = vtkPlaneSource()
    plane.SetResolution(4, 4)
    tri = vtkTriangleFilter()
    tri.SetInputConnection(plane.GetOutputPort())
    tri.Update()
    return tri.GetOutput()


@pytest.mark.parametrize(
    ("curve", "fragment"),
    [
        ("0 0 1 1", "the curve is a string"),
        ([[-0.4, 0.0], [0.0, 0.1 + 1j], [0.4, 0.0]], "complex coordinates"),
        ([[-0.4, 0.0], [0.0], [0.4, 0.0]], "curve 0 is ragged"),
        (vtkUnstructuredGrid(), "the curve is a vtkUnstructuredGrid"),
    ],
)
def test_insert_curve_vtk_refuses_bad_curves_clearly(curve, fragment):
    with pytest.raises(InvalidCurveError, match=fragment):
        insert_curve_vtk(_triangles(), curve)


def test_insert_curve_vtk_refuses_an_array_as_mesh():
    with pytest.raises(InvalidMeshError, match="the mesh is a ndarray, not a VTK"):
        insert_curve_vtk(np.zeros((4, 3)), np.array(EXAMPLE1_CURVE))


@pytest.mark.parametrize(
    ("raised", "internal"),
    [
        (InvalidMeshError("the caller's mesh"), False),
        (ValueError("a caller's value"), False),
        (InternalError("an engine invariant"), True),
    ],
    ids=["curve-insert-error", "value-error", "internal-error"],
)
def test_only_an_internal_error_is_labelled_as_one(monkeypatch, raised, internal):
    """A caller's mistake is reported as itself; 'please report' is for engine bugs only."""

    def fail(*args, **kwargs):
        raise raised

    monkeypatch.setattr(algorithm, "insert_curve_vtk", fail)
    f = make_filter(quad_plane(), short_curve())
    errors: list[str] = []
    f.AddObserver(vtkCommand.ErrorEvent, string_observer(errors))
    assert f.GetExecutive().Update() == 0
    assert len(errors) == 1 and str(raised) in errors[0]
    assert ("internal error" in errors[0] and "please report" in errors[0]) == internal


# ----------------------------------------------------------------------------- curve networks

PLUS = ([(0.0, 0.47), (1.0, 0.53)], [(0.52, 0.0), (0.46, 1.0)])  # a '+' across the unit square
WAVE = [(0.0, 0.5), (0.3, 0.42), (0.6, 0.58), (1.0, 0.5)]
ZIGZAG = [(0.2, 0.0), (0.45, 0.3), (0.3, 0.6), (0.5, 1.0)]


class _Source:
    """A trivial producer of a fixed polydata (the filter's input 1 needs a port)."""

    def __init__(self, data) -> None:
        from vtkmodules.vtkFiltersCore import vtkPassThrough

        self.algorithm = vtkPassThrough()
        self.algorithm.SetInputDataObject(0, data)

    def GetOutputPort(self):
        return self.algorithm.GetOutputPort()


def curve_network(curves, kinds=None) -> vtkPolyData:
    """One polyline cell per curve; ``kinds``: a CurveKind cell array (numbers or strings)."""
    points = np.array([(x, y, 0.0) for c in curves for x, y in c])
    sizes = [len(c) for c in curves]
    starts = np.cumsum([0, *sizes[:-1]])
    lines = [np.arange(s, s + n) for s, n in zip(starts, sizes, strict=True)]
    cell_data = {"CurveKind": np.asarray(kinds)} if kinds is not None else None
    return vtkio.arrays_to_polydata(points, cell_data=cell_data, lines=lines)


def _network_filter(mesh_file, network, errors=None) -> CurveInsertFilter:
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, _Source(network))
    if errors is not None:
        f.AddObserver(vtkCommand.ErrorEvent, string_observer(errors))
    return f


def _assert_network_outputs(f, curves, kinds, n_regions: int) -> tuple:
    """Port 0 valid (``check_result`` of the run) with ``n_regions`` regions; port 2 every
    interface with its CurveId; the junction point shared by the two curves.  Returns
    port 0 and port 2."""
    from pvcurveinsert.core.curve import Curve
    from pvcurveinsert.core.validate import check_result

    points, tris, _, _ = mesh_to_arrays(f.upstream[0].GetOutput())
    objs = [Curve(np.asarray(c, dtype=float), kind=k) for c, k in zip(curves, kinds, strict=True)]
    check_result(points, tris, f.LastResult, curve=objs)
    mesh, curve = f.GetOutputDataObject(0), f.GetOutputDataObject(2)
    assert mesh.GetNumberOfCells() == len(f.LastResult.triangles)
    assert len(np.unique(array(mesh.GetCellData(), "Region"))) == n_regions
    assert curve.GetNumberOfLines() == 2
    assert array(curve.GetCellData(), "CurveId").tolist() == [0, 1]
    assert_curve_is_chain_of_edges(mesh, curve)
    xyz = vtk_to_numpy(curve.GetPoints().GetData())
    conn = vtk_to_numpy(curve.GetLines().GetConnectivityArray())
    offsets = vtk_to_numpy(curve.GetLines().GetOffsetsArray())
    chains = [{tuple(xyz[i]) for i in conn[a:b]} for a, b in pairwise(offsets)]
    assert len(chains[0] & chains[1]) == 1  # the crossing: one point of both interfaces
    return mesh, curve


def test_two_crossing_curves_in_one_call_give_four_regions(mesh_file):
    f = _network_filter(mesh_file, curve_network(PLUS))
    f.SetKind("polyline")
    assert f.GetExecutive().Update() == 1
    _assert_network_outputs(f, PLUS, ["polyline"] * 2, 4)


@pytest.mark.parametrize("kinds", [[0, 1], ["spline", "polyline"]], ids=["codes", "names"])
def test_curve_kind_cell_array_gives_each_line_its_kind(mesh_file, kinds):
    f = _network_filter(mesh_file, curve_network([WAVE, ZIGZAG], kinds))
    f.SetKind("spline")  # the option is overridden by the array, line by line
    assert f.GetExecutive().Update() == 1
    mesh, _ = _assert_network_outputs(f, [WAVE, ZIGZAG], ["spline", "polyline"], 4)
    xy = vtk_to_numpy(mesh.GetPoints().GetData())[:, :2]
    for corner in ZIGZAG[1:3]:  # the zig-zag went in as a polyline: its corners are vertices
        assert (np.abs(xy - corner).max(axis=1) < 1e-12).any()
    plain = _network_filter(mesh_file, curve_network([WAVE, ZIGZAG]))  # no array: all splines
    assert plain.GetExecutive().Update() == 1
    other = vtk_to_numpy(plain.GetOutputDataObject(0).GetPoints().GetData())[:, :2]
    assert not all((np.abs(other - c).max(axis=1) < 1e-12).any() for c in ZIGZAG[1:3])


@pytest.mark.parametrize(
    ("kinds", "message"),
    [
        ([0, 2], "CurveKind of line cell 1 of the curve input is '2'"),
        (["spline", "bezier"], "CurveKind of line cell 1 of the curve input is 'bezier'"),
    ],
)
def test_a_bad_curve_kind_fails_the_update_naming_the_line(mesh_file, kinds, message):
    errors: list[str] = []
    f = _network_filter(mesh_file, curve_network(PLUS, kinds), errors)
    assert f.GetExecutive().Update() == 0
    assert message in errors[0]
    assert f.GetOutputDataObject(0).GetNumberOfCells() == 0


def test_consecutive_segments_of_different_kinds_are_two_curves():
    points = np.array([(0.0, 0.0, 0.0), (0.5, 0.1, 0.0), (1.0, 0.0, 0.0)])
    poly = vtkio.arrays_to_polydata(
        points, cell_data={"CurveKind": np.array([1, 0])}, lines=[[0, 1], [1, 2]]
    )
    assert [c.shape for c in curves_from_polydata(poly)] == [(2, 3), (2, 3)]
    assert vtkio.polydata_kinds(poly) == ["polyline", "spline"]
    poly.GetCellData().RemoveArray("CurveKind")
    assert [c.shape for c in curves_from_polydata(poly)] == [(3, 3)]  # chained as before
    assert vtkio.polydata_kinds(poly) is None


def test_output_shares_the_results_arrays_and_outlives_them(mesh_file):
    """The filter hands its result's fresh arrays to the output without a copy; the
    output keeps them alive (and its cells are right) after the result is gone."""
    import gc

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(mesh_file))
    f = make_filter(reader, polyline_source([[0.1, 0.3], [0.5, 0.6], [0.9, 0.35]]))
    f.Update()
    out = f.GetOutputDataObject(0)
    ls = vtk_to_numpy(out.GetPointData().GetArray("LengthScale"))
    assert np.shares_memory(ls, f.LastResult.point_data["LengthScale"])
    expect = {
        "points": f.LastResult.points.copy(),
        "cells": f.LastResult.triangles.reshape(-1).copy(),
        "ls": ls.copy(),
    }
    f.LastResult = None
    gc.collect()
    junk = [np.full(len(expect["cells"]), -7, dtype=np.int64) for _ in range(20)]
    assert np.array_equal(vtk_to_numpy(out.GetPoints().GetData()), expect["points"])
    assert np.array_equal(vtk_to_numpy(out.GetCells().GetConnectivityArray()), expect["cells"])
    assert np.array_equal(vtk_to_numpy(out.GetPointData().GetArray("LengthScale")), expect["ls"])
    del junk


def test_a_cell_array_that_vtk_does_not_keep_is_copied(monkeypatch):
    """Where vtkCellArray keeps arrays of its own (VTK 9.2), the ids are copied."""
    cells = np.arange(12, dtype=np.int64).reshape(4, 3)
    monkeypatch.setattr(vtkio, "_same_object", lambda a, b: False)  # as VTK 9.2 answers
    copied = vtkio._cell_array(cells, deep=False)
    ids = vtk_to_numpy(copied.GetConnectivityArray())
    assert not np.shares_memory(ids, cells) and ids.tolist() == list(range(12))
    assert vtk_to_numpy(copied.GetOffsetsArray()).tolist() == [0, 3, 6, 9, 12]
