"""The ParaView plugin in Debian's real ParaView 5.11, driven headless through pvpython.

Each test runs a script of ``tests/paraview_scripts`` in a pvpython subprocess,
with only the ``pvcurveinsert`` package on its PYTHONPATH (a venv's
site-packages would shadow ParaView's VTK). pvpython exits 0 even when a filter
fails, so the tests check what the scripts write (JSON reports and the fetched
datasets) and ParaView's error output, never the exit code alone.

Needs ``apt-get install paraview python3-paraview python3-scipy xvfb xauth``.
Outside CI a missing pvpython skips these tests; with ``CI`` set it fails them.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.vtkIOXML import vtkXMLGenericDataObjectReader

pytestmark = pytest.mark.paraview

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "paraview_plugin" / "CurveInsertPlugin.py"
SCRIPTS = ROOT / "tests" / "paraview_scripts"
MESH = ROOT / "pvcurveinsert" / "data" / "example1-coarse.vtu"
SCREENSHOT = ROOT / "docs" / "images" / "paraview_curve_insert.png"
TIMEOUT = 180


def _tool(name: str, packages: str = "paraview python3-paraview xvfb xauth") -> str:
    """The path of a ParaView tool: missing, it fails the test under CI, else skips it."""
    path = shutil.which(name)
    if path is None:
        msg = f"{name} not found: apt-get install {packages}"
        if os.environ.get("CI", "").lower() not in ("", "0", "false", "no"):
            pytest.fail(msg)
        pytest.skip(msg)
    return path


@pytest.fixture(scope="module")
def pvpython() -> str:
    return _tool("pvpython")


@pytest.fixture(scope="module")
def package_path(tmp_path_factory) -> Path:
    """A folder holding only a link to the pvcurveinsert package: ParaView's PYTHONPATH."""
    folder = tmp_path_factory.mktemp("pvpath")
    (folder / "pvcurveinsert").symlink_to(ROOT / "pvcurveinsert", target_is_directory=True)
    return folder


def paraview_env(python_path: Path | None) -> dict[str, str]:
    """The caller's environment without anything that points at this venv."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    venv = env.pop("VIRTUAL_ENV", None)
    if venv:
        parts = env.get("PATH", "").split(os.pathsep)
        env["PATH"] = os.pathsep.join(p for p in parts if not p.startswith(venv))
    if python_path is not None:
        env["PYTHONPATH"] = str(python_path)
    return env


def run_pvpython(command, python_path, *args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [*command, *map(str, args)],
        env=paraview_env(python_path),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )


def read_dataset(path):
    reader = vtkXMLGenericDataObjectReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def array_names(attributes) -> set[str]:
    return {attributes.GetArrayName(i) for i in range(attributes.GetNumberOfArrays())}


def curve_edges_missing(mesh, curve) -> list[tuple[int, int]]:
    """Consecutive curve points (port 2) that are not joined by an edge of the mesh (port 0)."""
    xyz = vtk_to_numpy(mesh.GetPoints().GetData())
    lookup = {tuple(p): i for i, p in enumerate(xyz.tolist())}
    ids = [lookup[tuple(p)] for p in vtk_to_numpy(curve.GetPoints().GetData()).tolist()]
    cells = mesh.GetPolys() if mesh.IsA("vtkPolyData") else mesh.GetCells()
    tris = vtk_to_numpy(cells.GetConnectivityArray()).reshape(-1, 3)
    edges = {
        tuple(sorted(e)) for t in tris.tolist() for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))
    }
    conn = vtk_to_numpy(curve.GetLines().GetConnectivityArray())
    chain = [ids[k] for k in conn]
    return [
        (a, b)
        for a, b in zip(chain[:-1], chain[1:], strict=True)
        if tuple(sorted((a, b))) not in edges
    ]


# ----------------------------------------------------------------------------- the main pipeline


@pytest.fixture(scope="module")
def fetched(pvpython, package_path, tmp_path_factory):
    """Run insert_and_fetch.py once; its report and the fetched datasets."""
    out = tmp_path_factory.mktemp("fetched")
    done = run_pvpython(
        [pvpython], package_path, SCRIPTS / "insert_and_fetch.py", PLUGIN, MESH, out
    )
    report_file = out / "report.json"
    assert report_file.exists(), f"pvpython wrote no report:\n{done.stdout}\n{done.stderr}"
    report = json.loads(report_file.read_text())
    assert report["loaded"], f"the plugin did not load:\n{done.stderr}"
    assert "ERROR" not in done.stderr, done.stderr
    return report


def test_plugin_describes_the_filter_to_paraview(fetched):
    proxy = fetched["proxy"]
    assert proxy["label"] == "Curve Insert"
    assert proxy["menu"] == "pvcurveinsert"
    assert proxy["output_ports"] == ["Mesh", "Annotated Input", "Curve"]
    assert proxy["kind_values"] == ["spline", "polyline"]
    assert proxy["defaults"] == {
        "Kind": "spline",
        "Closed": -1,
        "MinAngle": 25.65,
        "MaxSweeps": 10000,
        "Equidistribution": "gauss-seidel",
    }
    assert proxy["visibility"]["MinAngle"] == "default"
    assert proxy["visibility"]["MaxSweeps"] == "advanced"
    assert proxy["has_docs"]


def test_spline_source_curve_into_a_read_grid_gives_all_ports(fetched):
    ports = fetched["spline"]["ports"]
    assert [p["class"] for p in ports] == [
        "vtkUnstructuredGrid",
        "vtkUnstructuredGrid",
        "vtkPolyData",
    ]
    mesh, annotated, curve = (read_dataset(p["file"]) for p in ports)
    assert {"LengthScale", "PointStatus", "OriginalPointId"} <= array_names(mesh.GetPointData())
    assert {"MinAngle", "CellStatus", "OriginalCellId"} <= array_names(mesh.GetCellData())
    assert {"LengthScale", "Removed"} <= array_names(annotated.GetPointData())
    assert "MinAngle" in array_names(annotated.GetCellData())
    assert annotated.GetNumberOfPoints() == 104
    assert {"LengthScale", "ArcLength", "InitialArcLength"} <= array_names(curve.GetPointData())
    assert curve.GetNumberOfLines() == 1
    assert curve_edges_missing(mesh, curve) == []
    min_angle = vtk_to_numpy(mesh.GetCellData().GetArray("MinAngle"))
    stats = fetched["spline"]["statistics"]
    assert stats["FinalMinAngle"] == pytest.approx(min_angle.min())
    assert stats["Inserted"] == curve.GetNumberOfPoints()
    assert fetched["spline"]["fetched_statistics"] == stats  # field data survives Fetch


def test_moving_the_curve_reexecutes_on_the_checked_mesh_as_a_fresh_filter_would(fetched):
    assert fetched["spline"]["statistics"]["ReusedMeshChecks"] == 0
    assert fetched["moved"]["statistics"]["ReusedMeshChecks"] == 1
    assert fetched["moved_fresh"]["statistics"]["ReusedMeshChecks"] == 0
    moved, fresh = (
        {k: read_dataset(p["file"]) for k, p in enumerate(fetched[name]["ports"])}
        for name in ("moved", "moved_fresh")
    )
    assert curve_edges_missing(moved[0], moved[2]) == []
    for port in range(3):
        a, b = moved[port], fresh[port]
        np.testing.assert_array_equal(
            vtk_to_numpy(a.GetPoints().GetData()), vtk_to_numpy(b.GetPoints().GetData())
        )
        for attrs in ("GetPointData", "GetCellData"):
            da, db = getattr(a, attrs)(), getattr(b, attrs)()
            assert array_names(da) == array_names(db)
            for name in array_names(da):
                np.testing.assert_array_equal(
                    vtk_to_numpy(da.GetArray(name)), vtk_to_numpy(db.GetArray(name))
                )
    cells = moved[0].GetCells().GetConnectivityArray()
    np.testing.assert_array_equal(
        vtk_to_numpy(cells), vtk_to_numpy(fresh[0].GetCells().GetConnectivityArray())
    )
    stats = {k: v for k, v in fetched["moved"]["statistics"].items() if not k.startswith("Time_")}
    ref = {
        k: v for k, v in fetched["moved_fresh"]["statistics"].items() if not k.startswith("Time_")
    }
    assert {**stats, "ReusedMeshChecks": 0} == ref


def test_polyline_source_into_triangulated_plane_stays_polydata(fetched):
    ports = fetched["polyline"]["ports"]
    assert [p["class"] for p in ports] == ["vtkPolyData"] * 3
    mesh, annotated, curve = (read_dataset(p["file"]) for p in ports)
    assert mesh.GetNumberOfPolys() == mesh.GetNumberOfCells()
    assert annotated.GetNumberOfCells() == 200
    assert curve_edges_missing(mesh, curve) == []
    curve_xy = vtk_to_numpy(curve.GetPoints().GetData())[:, :2]
    # polyline kind keeps the corner of the Poly Line Source as a vertex (in the
    # plane's float32, like the mesh: the nearest float32 to the corner)
    assert curve_xy.dtype == np.float32
    corner = np.array([0.5, 0.62], dtype=np.float32)
    assert np.min(np.linalg.norm(curve_xy - corner, axis=1)) == 0.0


def test_documented_install_pth_file_and_pv_plugin_path(pvpython, package_path, tmp_path):
    """docs/paraview.md: a .pth in ParaView's user site-packages + PV_PLUGIN_PATH."""
    home = tmp_path / "home"
    env = paraview_env(None) | {"HOME": str(home), "PV_PLUGIN_PATH": str(PLUGIN.parent)}
    ask = [pvpython, "-c", "import site; print(site.getusersitepackages())"]
    where = subprocess.run(ask, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    site = Path(where.stdout.strip().splitlines()[-1])
    assert site.is_relative_to(home), where.stdout
    site.mkdir(parents=True)
    (site / "pvcurveinsert-paraview.pth").write_text(
        f"{package_path}\n"
        'import inspect; inspect.getargspec = getattr(inspect, "getargspec", '
        "inspect.getfullargspec)\n"
    )
    report_file = tmp_path / "autoloaded.json"
    done = subprocess.run(
        [pvpython, str(SCRIPTS / "autoloaded.py"), str(MESH), str(report_file)],
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )
    assert report_file.exists(), done.stderr
    report = json.loads(report_file.read_text())
    assert report["autoloaded"], done.stderr
    assert report["cells"] > 174


# ----------------------------------------------------------------------------- failures


def test_quad_mesh_reports_the_message_and_gives_empty_outputs(pvpython, package_path, tmp_path):
    report_file = tmp_path / "bad.json"
    done = run_pvpython([pvpython], package_path, SCRIPTS / "bad_input.py", PLUGIN, report_file)
    report = json.loads(report_file.read_text())
    assert report["loaded"], done.stderr
    assert "ERROR: CurveInsert: cell 0 is a VTK_QUAD" in done.stderr
    assert "Triangulate" in done.stderr
    assert "Traceback" not in done.stderr
    assert report["cells"] == [0, 0, 0] and report["points"] == [0, 0, 0]


def test_plugin_without_the_package_fails_to_load_with_one_sentence(pvpython, tmp_path):
    report_file = tmp_path / "noload.json"
    done = run_pvpython([pvpython], None, SCRIPTS / "bad_input.py", PLUGIN, report_file)
    assert json.loads(report_file.read_text()) == {"loaded": False}
    assert "the Python package 'pvcurveinsert' is not importable from ParaView's Python" in (
        done.stderr
    )
    assert "PYTHONPATH" in done.stderr


# ----------------------------------------------------------------------------- the picture


def test_screenshot_coloured_by_min_angle_with_the_curve(pvpython, package_path, tmp_path):
    """ParaView renders the picture of docs/paraview.md; checked (and copied to
    docs/images with PVCURVEINSERT_UPDATE_IMAGES=1: a test run leaves the checkout clean)."""
    xvfb = _tool("xvfb-run")
    image_file = tmp_path / SCREENSHOT.name
    command = [xvfb, "-a", pvpython]
    failures = []
    for attempt in range(3):  # xvfb-run -a can lose a race for a display to another X server
        done = run_pvpython(
            command, package_path, SCRIPTS / "screenshot.py", PLUGIN, MESH, image_file
        )
        if image_file.exists():
            break
        failures.append(f"attempt {attempt + 1}: exit {done.returncode}\n{done.stderr[-1500:]}")
        time.sleep(2)
    assert image_file.exists(), "no screenshot:\n" + "\n".join(failures)
    reader = vtkPNGReader()
    reader.SetFileName(str(image_file))
    reader.Update()
    image = reader.GetOutput()
    assert image.GetDimensions()[:2] == (1200, 1000)
    rgb = vtk_to_numpy(image.GetPointData().GetScalars())[:, :3].astype(int)
    colours = np.unique(rgb[:, 0] * 65536 + rgb[:, 1] * 256 + rgb[:, 2])
    assert len(colours) > 50  # a coloured mesh, not a blank frame
    red = (rgb[:, 0] > 120) & (rgb[:, 1] < 60) & (rgb[:, 2] < 60)
    assert red.sum() > 1500  # the curve drawn on top
    if os.environ.get("PVCURVEINSERT_UPDATE_IMAGES"):  # refresh the docs' picture on request
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        staged = SCREENSHOT.with_name(f".{SCREENSHOT.name}.{os.getpid()}")
        shutil.copyfile(image_file, staged)
        os.replace(staged, SCREENSHOT)  # atomic: a concurrent run never sees half a file


# ----------------------------------------------------------------------------- the engine


def test_engine_on_a_large_mesh_in_paraviews_python(pvpython, package_path, tmp_path):
    """ParaView's own numpy (1.24 on Debian 12) runs the engine's two-core checks and the
    whole insertion on 51 200 cells, clockwise and counter-clockwise, contract checked."""
    report_file = tmp_path / "report.json"
    done = run_pvpython([pvpython], package_path, SCRIPTS / "engine_large.py", report_file)
    assert report_file.exists(), f"no report:\n{done.stdout}\n{done.stderr}"
    report = json.loads(report_file.read_text())
    assert "error" not in report, report["error"]
    assert report["threaded"] and report["cells"] == 51200
    ccw, cw = report["runs"]
    for run in (ccw, cw):
        assert run["Inserted"] > 100 and run["FinalMinAngle"] > 25.0
    # The same insertion whichever way the cells turn.  A cell's smallest angle is
    # computed from its corners in their order, so it may differ in the last bit.
    angles = ("orientation", "InitialMinAngle", "FinalMinAngle")
    assert {k: v for k, v in ccw.items() if k not in angles} == {
        k: v for k, v in cw.items() if k not in angles
    }
    for k in angles[1:]:
        assert ccw[k] == pytest.approx(cw[k], rel=1e-13)


# ----------------------------------------------------------------------------- help and colours


@pytest.fixture(scope="module")
def help_and_colours(pvpython, package_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("help")
    report_file = out / "report.json"
    done = run_pvpython(
        [pvpython], package_path, SCRIPTS / "help_and_colours.py", PLUGIN, MESH, report_file
    )
    assert report_file.exists(), f"pvpython wrote no report:\n{done.stdout}\n{done.stderr}"
    report = json.loads(report_file.read_text())
    assert report["loaded"], done.stderr
    return report


def test_filter_documentation_comes_from_the_docstring(help_and_colours):
    report = help_and_colours
    description = " ".join(report["description"].split())
    assert report["short_help"] == report["description"].splitlines()[0]
    assert report["short_help"].startswith("Insert a curve into a 2D triangle mesh")
    assert report["long_help"].startswith("Inserts the curve of the Curve input")
    assert "Annotated Input" in description and "MinAngle" in description
    # pvpython's help(CurveInsert): the description, then paraview.simple's own lines.
    assert " ".join(report["help_text"].split()).startswith(description)
    assert report["panel_hint"]  # shown at the top of the Properties panel


def test_status_arrays_are_categorical_with_labels_and_min_angle_keeps_its_range(
    help_and_colours,
):
    luts = help_and_colours["luts"]
    assert luts["CellStatus"]["categorical"] == 1
    assert luts["CellStatus"]["annotations"] == ["0", "unchanged", "1", "new or modified"]
    assert luts["PointStatus"]["categorical"] == 1
    assert luts["PointStatus"]["annotations"][1::2] == [
        "unchanged",
        "moved",
        "on curve",
        "refinement",
    ]
    assert len(luts["PointStatus"]["indexed_colors"]) == 12
    # The quality check's low end: 20-60 degrees, not the data range (30-60 here).
    assert luts["MinAngle"]["range"] == [20.0, 60.0]
    assert luts["MinAngle"]["categorical"] == 0
    assert "Never" in luts["MinAngle"]["rescale"]


def test_constraints_input_is_kept_and_a_later_filter_keeps_the_record(
    pvpython, package_path, tmp_path
):
    done = run_pvpython([pvpython], package_path, SCRIPTS / "constraints.py", PLUGIN, tmp_path)
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["loaded"], done.stderr
    assert "ERROR" not in done.stderr, done.stderr
    assert report["inputs"] == ["Mesh", "Curve", "Constraints"]
    first, second = read_dataset(report["first"]), read_dataset(report["second"])
    edges = [vtk_to_numpy(m.GetFieldData().GetArray("CurveEdges")) for m in (first, second)]
    xyz = [vtk_to_numpy(m.GetPoints().GetData()) for m in (first, second)]
    row = edges[0][edges[0][:, 2] == 0]  # the Constraints input: the row y = 0.5
    assert len(row) == 4 and np.all(xyz[0][row[:, :2], 1] == 0.5)
    assert sorted(set(edges[1][:, 2].tolist())) == [0, 1, 2]
    for cid in (0, 1):  # both earlier interfaces unmoved in the second filter's output
        a, b = (e[e[:, 2] == cid] for e in edges)
        # The same edges by their coordinates; the record's row order follows
        # the band of each run, which is no promise.
        assert len(a) == len(b) and np.array_equal(
            np.unique(np.sort(xyz[0][a[:, :2]].tolist(), axis=1), axis=0),
            np.unique(np.sort(xyz[1][b[:, :2]].tolist(), axis=1), axis=0),
        )
    regions = vtk_to_numpy(first.GetCellData().GetArray("Region"))
    assert len(np.unique(regions)) == 2
    # The third filter: a spline across the row and both lines, each crossing a vertex
    # of both (the kept edge split there), every earlier vertex still there, unmoved.
    third = read_dataset(report["third"])
    e3 = vtk_to_numpy(third.GetFieldData().GetArray("CurveEdges"))
    p3 = vtk_to_numpy(third.GetPoints().GetData())
    new = set(e3[e3[:, 2] == 3, :2].reshape(-1).tolist())
    for cid in (0, 1, 2):
        was = {tuple(p) for p in xyz[1][edges[1][edges[1][:, 2] == cid][:, :2].reshape(-1)]}
        mine = e3[e3[:, 2] == cid]
        now = {tuple(p) for p in p3[mine[:, :2].reshape(-1)]}
        assert was <= now and len(now - was) == 1, cid
        assert len(set(mine[:, :2].reshape(-1).tolist()) & new) == 1, cid
    r3 = vtk_to_numpy(third.GetCellData().GetArray("Region"))
    assert len(np.unique(r3)) == 4  # the halves the row makes, each cut by the spline


# ----------------------------------------------------------------------------- curve networks


@pytest.fixture(scope="module")
def networks(pvpython, package_path, tmp_path_factory):
    """Run networks.py once: two curves in one call, with and without CurveKind."""
    out = tmp_path_factory.mktemp("networks")
    done = run_pvpython([pvpython], package_path, SCRIPTS / "networks.py", PLUGIN, out)
    report_file = out / "report.json"
    assert report_file.exists(), f"pvpython wrote no report:\n{done.stdout}\n{done.stderr}"
    report = json.loads(report_file.read_text())
    assert report["loaded"], done.stderr
    assert "ERROR" not in done.stderr, done.stderr
    return report


def _network_ports(files):
    """Port 0 and port 2 read back, checked: port 0 triangles with 4 regions, port 2 two
    interfaces with CurveId 0 and 1, each a chain of mesh edges, sharing one point."""
    mesh, curve = read_dataset(files["0"]), read_dataset(files["2"])
    cells = mesh.GetPolys() if mesh.IsA("vtkPolyData") else mesh.GetCells()
    tris = vtk_to_numpy(cells.GetConnectivityArray()).reshape(-1, 3)
    assert mesh.GetNumberOfCells() == len(tris) > 128
    assert len(np.unique(tris, axis=0)) == len(tris)
    assert len(np.unique(vtk_to_numpy(mesh.GetCellData().GetArray("Region")))) == 4
    assert curve.GetNumberOfLines() == 2
    assert vtk_to_numpy(curve.GetCellData().GetArray("CurveId")).tolist() == [0, 1]
    assert _lines_off_the_mesh(mesh, curve, tris) == []
    xyz = vtk_to_numpy(curve.GetPoints().GetData())
    conn = vtk_to_numpy(curve.GetLines().GetConnectivityArray())
    offsets = vtk_to_numpy(curve.GetLines().GetOffsetsArray())
    chains = [
        {tuple(xyz[i]) for i in conn[a:b]} for a, b in zip(offsets[:-1], offsets[1:], strict=True)
    ]
    assert len(chains[0] & chains[1]) == 1  # the crossing: one point of both interfaces
    return mesh, curve


def _lines_off_the_mesh(mesh, curve, tris) -> list[tuple[int, int]]:
    """Consecutive points of each line of port 2 that are not an edge of port 0."""
    lookup = {tuple(p): i for i, p in enumerate(vtk_to_numpy(mesh.GetPoints().GetData()).tolist())}
    ids = [lookup[tuple(p)] for p in vtk_to_numpy(curve.GetPoints().GetData()).tolist()]
    edges = {tuple(sorted(e)) for t in tris.tolist() for e in zip(t, t[1:] + t[:1], strict=True)}
    conn = vtk_to_numpy(curve.GetLines().GetConnectivityArray())
    offsets = vtk_to_numpy(curve.GetLines().GetOffsetsArray())
    missing = []
    for a, b in zip(offsets[:-1], offsets[1:], strict=True):
        chain = [ids[k] for k in conn[a:b]]
        missing += [
            (u, w)
            for u, w in zip(chain[:-1], chain[1:], strict=True)
            if tuple(sorted((u, w))) not in edges
        ]
    return missing


def test_two_crossing_curves_in_one_call_in_paraview(networks):
    _network_ports(networks["plus"])


def test_curve_kind_array_gives_each_line_its_kind_in_paraview(networks):
    mesh, _ = _network_ports(networks["kinds"])
    xy = vtk_to_numpy(mesh.GetPoints().GetData())[:, :2]
    for corner in ([0.45, 0.3], [0.3, 0.6]):  # the zig-zag as a polyline: corners are vertices
        assert (np.abs(xy - corner).max(axis=1) < 1e-6).any()
