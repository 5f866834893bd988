"""Tagged export (pvcurveinsert.io) and arrays kept with their dtype through the VTK layer."""

from __future__ import annotations

import doctest
import subprocess
import sys
import time
import warnings

import meshio
import numpy as np
import pytest
import pyvista as pv
from shapes import circle
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkBitArray, vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import vtkPolyData

import pvcurveinsert
from pvcurveinsert import io as export
from pvcurveinsert import vtkio
from pvcurveinsert.core.errors import DataWarning
from pvcurveinsert.core.result import InsertionResult


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


@pytest.fixture(scope="module")
def two_runs():
    """A plane with a circle, then a line across it: 4 regions, one earlier interface
    known from ``Region`` only (the circle's record, ``CurveEdges``, is dropped first)."""
    mesh = pv.Plane(i_resolution=14, j_resolution=14).triangulate()
    mesh.cell_data["rho"] = np.linspace(0.0, 1.0, mesh.n_cells)
    mesh.cell_data["name"] = np.array(["steel", "oak"])[np.arange(mesh.n_cells) % 2]
    first = _quiet(pvcurveinsert.insert_curve, mesh, circle((0.0, 0.0), 0.25, 24))
    first.field_data.remove("CurveEdges")
    out, res = _quiet(
        pvcurveinsert.insert_curve,
        first,
        np.array([[-0.6, 0.03], [0.6, -0.04]]),
        return_result=True,
    )
    return first, out, res


def tri_array(mesh) -> np.ndarray:
    if isinstance(mesh, pv.PolyData):
        return np.asarray(mesh.faces).reshape(-1, 4)[:, 1:]
    return np.asarray(mesh.cells).reshape(-1, 4)[:, 1:]


def _edge_set(edges) -> set:
    return {tuple(sorted(e)) for e in np.asarray(edges).reshape(-1, 2).tolist()}


def _interfaces(mesh) -> set:
    """Edges between cells of different Region (an independent computation)."""
    tris = tri_array(mesh)
    region = np.asarray(mesh.cell_data["Region"])
    owner: dict = {}
    out = set()
    for c, t in enumerate(tris.tolist()):
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            key = (min(a, b), max(a, b))
            if key in owner and region[owner[key]] != region[c]:
                out.add(key)
            owner[key] = c
    return out


def test_docstring_examples_run():
    failed, attempted = doctest.testmod(export, optionflags=doctest.ELLIPSIS)
    assert attempted > 0 and failed == 0


def test_check_format_refuses_unknown_extensions():
    assert export.check_format("a.MSH") == "gmsh"
    assert export.check_format("a.xdmf") == "xdmf"
    with pytest.raises(export.ExportFormatError, match="unknown extension '.docx'"):
        export.check_format("out.docx")
    with pytest.raises(ValueError):  # the caller's to fix
        export.check_format("out")


def test_gmsh_round_trip_through_meshio(two_runs, tmp_path):
    _, out, res = two_runs
    path = tmp_path / "r.msh"
    with pytest.warns(DataWarning) as record:
        export.write(path, out)
    text = " ".join(str(w.message) for w in record)
    assert "'TextureCoordinates' (2 components) is padded with zeros to 3" in text
    assert "'name'" in text and "left out" in text  # a string array: gmsh holds numbers
    back = meshio.read(path)
    assert path.read_text().startswith("$MeshFormat\n4.1 0 8\n")
    np.testing.assert_array_equal(back.points, np.asarray(out.points))
    # lines: exactly the curve edges (group curve0) and the earlier circle (interface)
    tags = {name: tuple(v) for name, v in back.field_data.items()}
    assert set(tags) == {"curve0", "interface"} | {f"region{r}" for r in range(4)}
    lines = {}
    for block, phys in zip(back.cells, back.cell_data["gmsh:physical"], strict=True):
        if block.type == "line":
            name = next(n for n, (t, d) in tags.items() if d == 1 and t == phys[0])
            lines.setdefault(name, set()).update(_edge_set(block.data))
    assert lines["curve0"] == _edge_set(res.curve_edges)
    assert lines["curve0"] | lines["interface"] == _interfaces(out) | _edge_set(res.curve_edges)
    # triangles: tagged by Region (physical tag Region + 1, named region<Region>)
    region = np.asarray(out.cell_data["Region"])
    tris = tri_array(out)
    by_cell = {tuple(sorted(t)): r for t, r in zip(tris.tolist(), region.tolist(), strict=True)}
    n_tri = 0
    for block, phys, data in zip(
        back.cells, back.cell_data["gmsh:physical"], back.cell_data["Region"], strict=True
    ):
        if block.type != "triangle":
            continue
        name = next(n for n, (t, d) in tags.items() if d == 2 and t == phys[0])
        for t in block.data.tolist():
            assert by_cell[tuple(sorted(t))] == int(name[6:]) == phys[0] - 1
            n_tri += 1
        assert (data == phys - 1).all()  # the Region element data agrees
    assert n_tri == out.n_cells


def test_gmsh_opens_the_file_with_its_groups(two_runs, tmp_path):
    gmsh = pytest.importorskip("gmsh")
    _, out, res = two_runs
    path = tmp_path / "r.msh"
    _quiet(export.write, path, out)
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        groups = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            count = 0
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, elements, _ = gmsh.model.mesh.getElements(dim, entity)
                count += sum(len(e) for e in elements)
            groups[gmsh.model.getPhysicalName(dim, tag)] = count
    finally:
        gmsh.finalize()
    region = np.asarray(out.cell_data["Region"])
    assert groups["curve0"] == len(res.curve_edges)
    for r in range(4):
        assert groups[f"region{r}"] == int(np.count_nonzero(region == r))


def test_abaqus_cell_sets(two_runs, tmp_path):
    _, out, res = two_runs
    path = tmp_path / "r.inp"
    with pytest.warns(DataWarning, match="'rho'.*left out: abaqus"):
        export.write(path, out)
    back = meshio.read(path)
    kinds = [b.type for b in back.cells]
    assert kinds == ["line", "triangle"]
    lines, tris = back.cells[0].data, back.cells[1].data
    assert _edge_set(lines[back.cell_sets["curve0"][0]]) == _edge_set(res.curve_edges)
    region = np.asarray(out.cell_data["Region"])
    for r in range(4):
        rows = back.cell_sets[f"region{r}"][1]
        np.testing.assert_array_equal(np.sort(rows), np.flatnonzero(region == r))
    np.testing.assert_array_equal(tris, tri_array(out))


def test_xdmf_tag_arrays(two_runs, tmp_path):
    pytest.importorskip("h5py")
    _, out, res = two_runs
    path = tmp_path / "r.xdmf"
    with pytest.warns(DataWarning, match="'name'"):
        export.write(path, out)
    back = meshio.read(path)
    line_block = [b for b in back.cells if b.type == "line"]
    assert len(line_block) == 1
    k = [i for i, b in enumerate(back.cells) if b.type == "line"][0]
    t = [i for i, b in enumerate(back.cells) if b.type == "triangle"][0]
    curve_id = back.cell_data["CurveId"][k]
    assert _edge_set(back.cells[k].data[curve_id == 0]) == _edge_set(res.curve_edges)
    np.testing.assert_array_equal(back.cell_data["Region"][t], out.cell_data["Region"])
    assert (back.cell_data["Region"][k] == -1).all()
    np.testing.assert_array_equal(back.cell_data["rho"][t], out.cell_data["rho"])
    assert np.isnan(back.cell_data["rho"][k]).all()  # the lines padded


def test_vtk_formats_keep_the_mesh_as_it_is(two_runs, tmp_path):
    _, out, _ = two_runs
    export.write(tmp_path / "r.vtu", out)
    back = pv.read(tmp_path / "r.vtu")
    assert back.n_cells == out.n_cells and set(back.celltypes.tolist()) == {pv.CellType.TRIANGLE}
    np.testing.assert_array_equal(back.field_data["CurveEdges"], out.field_data["CurveEdges"])
    np.testing.assert_array_equal(back.cell_data["Region"], out.cell_data["Region"])


def test_a_vtk_file_read_back_takes_a_crossing_insertion(two_runs, tmp_path):
    _, out, _ = two_runs
    export.write(tmp_path / "r.vtu", out)
    back = pv.read(tmp_path / "r.vtu")
    # a later insertion reads it back as a mesh carrying regions and interfaces
    again = _quiet(pvcurveinsert.insert_curve, back, np.array([[0.3, -0.6], [0.32, 0.6]]))
    assert set(np.unique(again.cell_data["Region"]).tolist()) >= {0, 1, 2, 3}


def test_an_insertion_result_tuple_and_a_mesh_without_curve_edges(two_runs, tmp_path):
    _, out, res = two_runs
    bare = out.copy()
    bare.field_data.clear()
    _quiet(export.write, tmp_path / "a.msh", (bare, res))  # CurveEdges from the result
    _quiet(export.write, tmp_path / "b.msh", bare)  # only the Region interfaces
    a, b = meshio.read(tmp_path / "a.msh"), meshio.read(tmp_path / "b.msh")
    assert "curve0" in a.field_data and "curve0" not in b.field_data
    lines_b = set().union(*(_edge_set(c.data) for c in b.cells if c.type == "line"))
    assert lines_b == _interfaces(out)


def test_recorded_interfaces_are_exported_as_curves_with_their_ids(tmp_path):
    mesh = pv.Plane(i_resolution=14, j_resolution=14).triangulate()
    first = _quiet(pvcurveinsert.insert_curve, mesh, circle((0.0, 0.0), 0.25, 24))
    out = _quiet(pvcurveinsert.insert_curve, first, np.array([[-0.6, 0.03], [0.6, -0.04]]))
    _quiet(export.write, tmp_path / "r.msh", out)
    back = meshio.read(tmp_path / "r.msh")
    assert set(back.field_data) == {"curve0", "curve1"} | {f"region{r}" for r in range(4)}


def test_cli_checks_the_output_format_before_inserting(tmp_path):
    mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    mesh.cast_to_unstructured_grid().save(tmp_path / "m.vtu")
    (tmp_path / "c.csv").write_text("-0.4,0.1\n0.4,-0.1\n")
    t = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "pvcurveinsert", "insert", "m.vtu", "c.csv", "-o", "out.docx"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "unknown extension '.docx'" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert not (tmp_path / "out.docx").exists()
    assert time.perf_counter() - t < 60  # (no insertion ran: see the monkeypatched test)


def test_cli_refuses_before_reading_the_mesh(monkeypatch, tmp_path, capsys):
    from pvcurveinsert import cli

    def fail(*a, **k):
        raise AssertionError("the mesh was read")

    monkeypatch.setattr(cli, "read_mesh", fail)
    assert cli.main(["insert", "m.vtu", "c.csv", "-o", str(tmp_path / "x.docx")]) == 2
    assert "unknown extension" in capsys.readouterr().err


def test_cli_writes_a_plane_mesh_as_gmsh(tmp_path):
    mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    mesh.cast_to_unstructured_grid().save(tmp_path / "m.vtu")
    (tmp_path / "c.csv").write_text("-0.6,0.1\n0.6,-0.1\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pvcurveinsert",
            "insert",
            "m.vtu",
            "c.csv",
            "-o",
            "out.msh",
            "--kind",
            "polyline",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "TextureCoordinates" in proc.stderr  # padded, and said so
    back = meshio.read(tmp_path / "out.msh")
    assert {"curve0", "region0", "region1"} <= set(back.field_data)


# ------------------------------------------------------------------ dtypes


def test_strings_bools_and_float32_points_keep_their_type():
    mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    assert mesh.points.dtype == np.float32
    mesh.point_data["flag"] = np.arange(mesh.n_points) % 3 == 0
    mesh.cell_data["wet"] = np.arange(mesh.n_cells) % 2 == 0
    mesh.point_data["tag"] = np.array([f"p{i}" for i in range(mesh.n_points)])
    mesh.cell_data["mat"] = np.array(["steel", "oak", "glass"])[np.arange(mesh.n_cells) % 3]
    out = _quiet(pvcurveinsert.insert_curve, mesh, [[-0.4, 0.05], [0.0, -0.1], [0.4, 0.05]])
    assert out.points.dtype == np.float32
    assert out.point_data["flag"].dtype == np.bool_ and out.cell_data["wet"].dtype == np.bool_
    opid = np.asarray(out.point_data["OriginalPointId"])
    ocid = np.asarray(out.cell_data["OriginalCellId"])
    status = np.asarray(out.point_data["PointStatus"])
    same = (opid >= 0) & (status == 0)
    # unchanged points: the input's float32 bits
    assert out.points[same].tobytes() == mesh.points[opid[same]].tobytes()
    kept = opid >= 0
    assert out.point_data["tag"][kept].tolist() == mesh.point_data["tag"][opid[kept]].tolist()
    assert (out.point_data["flag"][kept] == mesh.point_data["flag"][opid[kept]]).all()
    # new points: a string of one of the input points
    assert set(out.point_data["tag"][~kept].tolist()) <= set(mesh.point_data["tag"].tolist())
    kc = ocid >= 0
    assert out.cell_data["mat"][kc].tolist() == mesh.cell_data["mat"][ocid[kc]].tolist()
    assert set(out.cell_data["mat"][~kc].tolist()) <= {"steel", "oak", "glass"}
    # the curve output (port 2) is in the same precision, equal to the mesh's vertices
    grid, _, line, res = _quiet(vtkio.insert_curve_vtk, mesh, np.array([[-0.4, 0.05], [0.4, 0.05]]))
    mesh_pts = vtk_to_numpy(grid.GetPoints().GetData())
    line_pts = vtk_to_numpy(line.GetPoints().GetData())
    assert mesh_pts.dtype == line_pts.dtype == np.float32
    assert line_pts.tobytes() == mesh_pts[res.curve_point_ids].tobytes()


def test_a_bit_array_is_left_out_with_a_warning_naming_it():
    mesh = pv.Plane(i_resolution=6, j_resolution=6).triangulate()
    bits = vtkBitArray()
    bits.SetName("Visited")
    bits.SetNumberOfValues(mesh.n_points)
    mesh.GetPointData().AddArray(bits)
    with pytest.warns(DataWarning, match="point array 'Visited' \\(vtkBitArray"):
        vtkio.mesh_to_arrays(mesh)
    mesh.GetPointData().RemoveArray("Visited")
    strings = vtkStringArray()
    strings.SetName("Pairs")
    strings.SetNumberOfComponents(2)
    mesh.GetCellData().AddArray(strings)
    with pytest.warns(DataWarning, match="cell array 'Pairs'"):
        vtkio.mesh_to_arrays(mesh)


def test_float32_rounding_that_would_fold_a_cell_keeps_float64():
    # a new point 1e-6 from a vertex at x = 1e4 rounds onto it in float32
    pts = np.array([[1e4, 0.0, 0.0], [1e4 + 1e-6, 0.0, 0.0], [1e4, 1e-6, 0.0]])
    res = InsertionResult(points=pts, triangles=np.array([[0, 1, 2]]))
    res.cell_data["CellStatus"] = np.array([1], dtype=np.uint8)
    like = vtkPolyData()
    vp = vtkPoints()
    vp.SetData(numpy_to_vtk(pts.astype(np.float32), deep=True))
    like.SetPoints(vp)
    with pytest.warns(DataWarning, match="fold or flatten 1 cell"):
        got = vtkio._points_like(res, like)
    assert got.dtype == np.float64
    res.cell_data["CellStatus"] = np.array([0], dtype=np.uint8)  # unchanged: rounded
    assert vtkio._points_like(res, like).dtype == np.float32
