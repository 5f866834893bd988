"""The ``pvcurveinsert`` command line: end to end in a subprocess, and its parts in-process."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

from pvcurveinsert import cli, datasets
from pvcurveinsert.core.options import OPTIONS

ROOT = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run the command line as a user would, in a fresh interpreter."""
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    )
    command = [sys.executable, "-m", "pvcurveinsert.cli", *args]
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


def assert_one_line_error(proc: subprocess.CompletedProcess, *fragments: str) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("pvcurveinsert: error: ")
    for fragment in fragments:
        assert fragment in lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Example 1's coarse mesh and the cubic in a few file formats."""
    folder = tmp_path_factory.mktemp("inputs")
    mesh = datasets.example_mesh("example1-coarse")
    mesh.point_data["Temperature"] = mesh.points[:, 0] * 10.0
    paths = {"vtu": folder / "mesh.vtu", "csv": folder / "cubic.csv", "vtp": folder / "leaf.vtp"}
    mesh.save(paths["vtu"])
    points, _ = datasets.example_curve("example1")
    paths["csv"].write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in points))
    leaf, _ = datasets.example_curve("maple-leaf")
    # one polyline cell, float64 points (pv.MultipleLines would round them to float32)
    line = pv.PolyData(np.c_[leaf, np.zeros(len(leaf))], lines=[len(leaf), *range(len(leaf))])
    line.save(paths["vtp"])
    return paths


# ---------------------------------------------------------------------------
# End to end


def test_demo_writes_the_result_and_prints_table1(tmp_path):
    proc = run_cli("demo", "--screenshot", "shot.png", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = pv.read(tmp_path / "example1_result.vtu")
    for header in ("Initial Verts", "Remove", "Insert", "Smooth", "Refine", "Unchanged Verts"):
        assert header in proc.stdout
    ours = next(line for line in proc.stdout.splitlines() if line.startswith("this run"))
    paper = next(line for line in proc.stdout.splitlines() if line.startswith("paper"))
    assert ours.split()[3:5] == ["104", "34.14"]  # initial vertices and min angle
    assert paper.split()[3:5] == ["104", "34.02"]
    assert f"wrote example1_result.vtu ({out.n_points} points" in proc.stdout
    assert int(out.field_data["FinalVertices"][0]) == out.n_points
    assert int(out.field_data["Inserted"][0]) > 5
    assert {"MinAngle", "CellStatus"} <= set(out.cell_data)
    assert (tmp_path / "shot.png").read_bytes()[:8] == PNG_MAGIC


def test_insert_reads_csv_and_writes_the_format_of_the_extension(files, tmp_path):
    out_path = tmp_path / "result.vtk"
    args = ("insert", str(files["vtu"]), str(files["csv"]), "-o", str(out_path), "--progress")
    proc = run_cli(*args, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "curve insertion" in proc.stderr  # the progress bar
    out = pv.read(out_path)
    assert out.n_points == int(out.field_data["FinalVertices"][0])
    assert "Temperature" in out.point_data  # input data carried over
    row = next(line for line in proc.stdout.splitlines() if line.startswith("mesh.vtu"))
    assert row.split()[1] == "104"
    assert row.split()[7] == str(out.n_points)


def test_insert_polyline_from_vtp_into_a_gmsh_file(files, tmp_path):
    # The mesh goes through meshio both ways (.msh), the curve is a VTK polyline.
    msh = tmp_path / "mesh.msh"
    pv.save_meshio(msh, datasets.example_mesh("example3-coarse"), file_format="gmsh")
    out_path = tmp_path / "leaf.msh"
    proc = run_cli(
        "insert",
        str(msh),
        str(files["vtp"]),
        "--kind",
        "polyline",
        "-o",
        str(out_path),
        "--quiet",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    assert out_path.read_text(errors="replace").startswith("$MeshFormat")  # gmsh, not ANSYS
    out = pv.read(out_path)
    assert out.n_points > datasets.example_mesh("example3-coarse").n_points
    assert "PointStatus" in out.point_data


def test_missing_mesh_file_is_a_one_line_error(files, tmp_path):
    proc = run_cli("insert", "nowhere.vtu", str(files["csv"]), "-o", "out.vtu", cwd=tmp_path)
    assert_one_line_error(proc, "mesh file 'nowhere.vtu' does not exist")
    assert not (tmp_path / "out.vtu").exists()


def test_unreadable_mesh_file_is_a_one_line_error(files, tmp_path):
    (tmp_path / "junk.vtu").write_text("this is not a mesh\n")
    proc = run_cli("insert", "junk.vtu", str(files["csv"]), "-o", "out.vtu", cwd=tmp_path)
    assert_one_line_error(proc, "junk.vtu")


def test_bad_curve_file_is_a_one_line_error(files, tmp_path):
    (tmp_path / "curve.txt").write_text("x y\n0.1 0.2\n0.3 oops\n")
    proc = run_cli("insert", str(files["vtu"]), "curve.txt", "-o", "out.vtu", cwd=tmp_path)
    assert_one_line_error(proc, "curve.txt' line 3", "0.3 oops")


def test_curve_outside_the_mesh_is_a_one_line_error(files, tmp_path):
    (tmp_path / "far.csv").write_text("2,2\n3,3\n4,2\n")
    proc = run_cli("insert", str(files["vtu"]), "far.csv", "-o", "out.vtu", cwd=tmp_path)
    assert_one_line_error(proc, "outside")
    assert not (tmp_path / "out.vtu").exists()


def test_non_planar_curve_file_is_a_one_line_error(files, tmp_path):
    (tmp_path / "bent.csv").write_text("0,0.5,0\n0.5,0.4,0.2\n1,0.5,0\n")
    proc = run_cli("insert", str(files["vtu"]), "bent.csv", "-o", "out.vtu", cwd=tmp_path)
    assert_one_line_error(proc, "curve 0 is not planar", "from 0 to 0.2")
    assert not (tmp_path / "out.vtu").exists()


def test_curve_off_the_mesh_plane_is_inserted_with_a_warning(files, tmp_path, capsys):
    (tmp_path / "lifted.csv").write_text("0,0.5,0.3\n0.3,0.4,0.3\n0.7,0.6,0.3\n1,0.5,0.3\n")
    argv = [str(files["vtu"]), str(tmp_path / "lifted.csv"), "-o", str(tmp_path / "o.vtu")]
    assert cli.main(["insert", *argv, "-q"]) == 0  # quiet: not a word
    assert capsys.readouterr().err == ""
    assert cli.main(["insert", *argv]) == 0
    err = capsys.readouterr().err
    assert "pvcurveinsert: warning: curve 0 lies 0.3 off the mesh's plane" in err
    assert np.all(pv.read(tmp_path / "o.vtu").points[:, 2] == 0.0)


def test_non_finite_point_of_a_vtk_curve_file_is_a_one_line_error(tmp_path, capsys):
    mesh = tmp_path / "m.vtu"
    datasets.example_mesh("example1-coarse").save(mesh)
    points = np.array([[0.0, 0.5, 0.0], [0.5, np.nan, 0.0], [1.0, 0.5, 0.0]])
    pv.PolyData(points, lines=[3, 0, 1, 2]).save(tmp_path / "nan.vtp")
    assert cli.main(["insert", str(mesh), str(tmp_path / "nan.vtp"), "-o", "o.vtu"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "pvcurveinsert: error: curve 0: curve point 1 is not finite: [0.5, nan, 0.0]"


def test_out_of_range_max_refinement_points_is_a_one_line_error(files, tmp_path, capsys):
    argv = ["insert", str(files["vtu"]), str(files["csv"]), "-o", str(tmp_path / "o.vtu")]
    assert cli.main([*argv, "--max-refinement-points", "-1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "pvcurveinsert: error: max_refinement_points must be an integer >= 0, got -1"


# ---------------------------------------------------------------------------
# In-process: options, parsing, writing


def test_every_insertion_flag_reaches_insert_curve(files, tmp_path, monkeypatch, capsys):
    import pvcurveinsert.api as api

    seen = {}
    real = api.insert_curve

    def spy(mesh, curve, **kwargs):
        seen.update(kwargs)
        return real(mesh, curve, **kwargs)

    monkeypatch.setattr(api, "insert_curve", spy)
    code = cli.main(
        [
            "insert",
            str(files["vtu"]),
            str(files["csv"]),
            "-o",
            str(tmp_path / "o.vtu"),
            "--kind",
            "polyline",
            "--open",
            "--length-scale-factor",
            "1.3",
            "--max-chord-error",
            "0.02",
            "--removal-factor",
            "0.4",
            "--equidistribution",
            "exact",
            "--tolerance",
            "0.001",
            "--max-sweeps",
            "50",
            "--no-smooth",
            "--no-refine",
            "--min-angle",
            "20",
            "--max-refinement-points",
            "7",
            "--cell-data-transfer",
            "parent",
            "--crack",
            "--no-progress",
        ]
    )
    assert code == 0, capsys.readouterr().err
    expected = {
        "kind": "polyline",
        "closed": False,
        "length_scale_factor": 1.3,
        "max_chord_error": 0.02,
        "removal_factor": 0.4,
        "equidistribution": "exact",
        "equidistribution_tolerance": 0.001,
        "max_sweeps": 50,
        "smooth": False,
        "refine": False,
        "min_angle": 20.0,
        "max_refinement_points": 7,
        "cell_data_transfer": "parent",
        "crack": True,
        "progress_bar": False,
    }
    assert {k: seen[k] for k in expected} == expected
    assert {spec.name for spec in OPTIONS} <= set(expected)  # every option has a flag here


def test_defaults_are_those_of_insert_curve():
    from pvcurveinsert.api import insert_curve

    defaults = {name: p.default for name, p in inspect.signature(insert_curve).parameters.items()}
    for argv in (["insert", "m.vtu", "c.csv", "-o", "o.vtu"], ["demo"]):
        args = vars(cli.build_parser().parse_args(argv))
        for spec in OPTIONS:
            if spec.name in args:
                assert args[spec.name] == defaults[spec.name], spec.name


def test_bad_arguments_exit_with_code_2(capsys):
    for argv in (
        ["insert", "m.vtu", "c.csv", "-o", "o.vtu", "--closed", "--open"],
        ["insert"],
        ["demo", "--size", "huge"],
        [],
    ):
        with pytest.raises(SystemExit) as exc:
            cli.main(argv)
        assert exc.value.code == 2
    capsys.readouterr()


def test_invalid_option_value_is_a_one_line_error(files, tmp_path, capsys):
    argv = ["insert", str(files["vtu"]), str(files["csv"]), "-o", str(tmp_path / "o.vtu")]
    assert cli.main([*argv, "--min-angle", "40"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("pvcurveinsert: error: min_angle") and "40" in err


@pytest.mark.parametrize(
    "text",
    [
        "x,y\n0,0.5\n0.5,0.25\n1,0.5\n",
        "# a comment\n0 0.5\n# no blank: a new curve\n0.5\t0.25   # inline\n1 0.5\n",
        "0;0.5;0\n0.5;0.25;0\n1;0.5;0\n",
        "X Y Z\n0, 0.5, 0\n0.5, 0.25, 0\n1, 0.5, 0\n",
    ],
)
def test_curve_text_formats(text):
    points = cli.parse_curve_text(text)
    np.testing.assert_array_equal(points[:, :2], [[0, 0.5], [0.5, 0.25], [1, 0.5]])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0 0\n1\n", "line 2: expected 2 columns, got 1"),
        ("0 0 0 0\n1 1 1 1\n", "line 1: expected 2 or 3 columns, got 4"),
        ("0 0\n1 nan\n", "line 2: coordinates must be finite"),
        ("x,y\n0.5,0.5\n", "has 1 points; a curve needs at least 2"),
        ("x,y\n", "has 0 points"),
        ("0 0\nx y\n", "line 2: expected numbers"),
    ],
)
def test_bad_curve_text_is_rejected_with_the_line(text, message):
    with pytest.raises(cli.CommandLineError, match=message):
        cli.parse_curve_text(text, "c.txt")


def test_vtk_polyline_curve_file(files):
    curve = cli.read_curve(files["vtp"])
    assert isinstance(curve, pv.PolyData) and curve.n_lines == 1 and curve.n_points == 34


def test_vtk_curve_files_of_other_shapes(tmp_path):
    points = np.array([[0.1, 0.2, 0.0], [0.5, 0.6, 0.0], [0.9, 0.2, 0.0]])
    pv.PolyData(points, lines=[3, 0, 1, 2]).cast_to_unstructured_grid().save(tmp_path / "lines.vtu")
    curve = cli.read_curve(tmp_path / "lines.vtu")
    assert isinstance(curve, pv.PolyData) and curve.n_lines == 1
    np.testing.assert_array_equal(curve.points, points)
    pv.PolyData(points).save(tmp_path / "cloud.vtp")  # bare points: a curve through them
    np.testing.assert_array_equal(cli.read_curve(tmp_path / "cloud.vtp"), points)
    pv.Plane().save(tmp_path / "plane.vtp")
    with pytest.raises(cli.CommandLineError, match="surface cells"):
        cli.read_curve(tmp_path / "plane.vtp")
    datasets.example_mesh("example2-coarse").save(tmp_path / "mesh.vtu")
    with pytest.raises(cli.CommandLineError, match="cells other than lines"):
        cli.read_curve(tmp_path / "mesh.vtu")


def test_save_converts_between_grid_and_polydata(tmp_path):
    grid = datasets.example_mesh("example2-coarse")
    grid.cell_data["Id"] = np.arange(grid.n_cells)
    cli.save_mesh(grid, tmp_path / "a.vtp")
    poly = pv.read(tmp_path / "a.vtp")
    assert isinstance(poly, pv.PolyData)
    np.testing.assert_array_equal(poly.points, grid.points)
    np.testing.assert_array_equal(poly.cell_data["Id"], grid.cell_data["Id"])
    cli.save_mesh(poly, tmp_path / "b.vtu")
    assert isinstance(pv.read(tmp_path / "b.vtu"), pv.UnstructuredGrid)
    with pytest.raises(cli.CommandLineError, match="cannot write"):
        cli.save_mesh(grid, tmp_path / "no-such-dir" / "c.vtu")


def test_gmsh_line_cells_are_dropped_from_the_input(tmp_path, capsys):
    import meshio

    points, triangles = datasets.generate_mesh("example1-coarse")
    boundary = [("line", np.array([[0, 1]])), ("triangle", triangles)]
    meshio.Mesh(np.c_[points, np.zeros(len(points))], boundary).write(
        tmp_path / "m.msh", file_format="gmsh22", binary=False
    )
    mesh = cli.read_mesh(tmp_path / "m.msh")
    assert mesh.n_cells == len(triangles)
    assert set(mesh.celltypes) == {pv.CellType.TRIANGLE}
    assert "ignored 1 vertex/line cells" in capsys.readouterr().err


def test_format_table_aligns_columns_and_marks_missing_values():
    table = cli.format_table(
        [("ours", {"InitialVertices": 104, "InitialMinAngle": 34.137}), ("paper", {})]
    )
    header, ours, paper = table.splitlines()
    assert ours.split() == ["ours", "104", "34.14"] + ["-"] * 8
    assert paper.split() == ["paper"] + ["-"] * 10
    assert header.index("Initial Verts") + len("Initial Verts") == ours.index("104") + 3


# ---------------------------------------------------------------------------
# Several curves in one call (issue 13, item 6)

PLUS = ([[0.0, 0.47], [1.0, 0.53]], [[0.52, 0.0], [0.46, 1.0]])  # a '+' across the unit square


def _text(points) -> str:
    return "".join(f"{x} {y}\n" for x, y in points)


def _regions(path: Path) -> int:
    return len(np.unique(pv.read(path).cell_data["Region"]))


def _curve_ids(path: Path) -> list[int]:
    edges = np.asarray(pv.read(path).field_data["CurveEdges"]).reshape(-1, 3)
    return sorted(set(edges[:, 2].tolist()))


def test_two_crossing_curves_from_two_files(files, tmp_path):
    for k, points in enumerate(PLUS):
        (tmp_path / f"c{k}.txt").write_text(_text(points))
    out = tmp_path / "plus.vtu"
    argv = ("insert", str(files["vtu"]), "c0.txt", "c1.txt", "-o", str(out), "--kind", "polyline")
    proc = run_cli(*argv, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert _regions(out) == 4
    assert _curve_ids(out) == [0, 1]


def test_two_crossing_curves_from_one_text_file_of_two_blocks(files, tmp_path):
    text = "x y\n" + _text(PLUS[0]) + "\n\n# the second curve\n" + _text(PLUS[1])
    (tmp_path / "plus.txt").write_text(text)
    out = tmp_path / "plus.vtu"
    argv = ("insert", str(files["vtu"]), "plus.txt", "-o", str(out), "--kind", "polyline")
    proc = run_cli(*argv, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert _regions(out) == 4
    assert _curve_ids(out) == [0, 1]


def test_kind_once_per_curve_reaches_insert_curve_in_order(files, tmp_path, monkeypatch, capsys):
    import pvcurveinsert.api as api

    seen = {}
    real = api.insert_curve

    def spy(mesh, curve, **kwargs):
        seen["kind"], seen["curves"] = kwargs["kind"], len(curve)
        return real(mesh, curve, **kwargs)

    monkeypatch.setattr(api, "insert_curve", spy)
    wave = [[0.0, 0.5], [0.3, 0.42], [0.6, 0.58], [1.0, 0.5]]
    (tmp_path / "net.txt").write_text(_text(wave) + "\n" + _text(PLUS[1]))
    argv = ["insert", str(files["vtu"]), str(tmp_path / "net.txt"), "-o", str(tmp_path / "o.vtu")]
    assert cli.main([*argv, "--kind", "spline", "--kind", "polyline", "-q"]) == 0
    assert seen == {"kind": ("spline", "polyline"), "curves": 2}
    assert _regions(tmp_path / "o.vtu") == 4
    capsys.readouterr()
    assert cli.main([*argv, "--kind", "polyline", "-q"]) == 0  # once: for every curve
    assert seen["kind"] == "polyline"
    assert cli.main([*argv, "--kind", "spline", "--kind", "polyline", "--kind", "spline"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("pvcurveinsert: error: kind has 3 values (one per curve) but 2 curves")


def test_a_multi_line_vtp_with_curve_kinds_is_several_curves(files, tmp_path):
    zig = [[0.2, 0.0], [0.45, 0.3], [0.3, 0.6], [0.5, 1.0]]
    wave = [[0.0, 0.5], [0.3, 0.42], [0.6, 0.58], [1.0, 0.5]]
    points = np.array([(x, y, 0.0) for x, y in wave + zig])
    lines = [4, 0, 1, 2, 3, 4, 4, 5, 6, 7]
    net = pv.PolyData(points, lines=lines)
    net.cell_data["CurveKind"] = np.array(["spline", "polyline"])
    net.save(tmp_path / "net.vtp")
    curve = cli.read_curve(tmp_path / "net.vtp")
    assert isinstance(curve, pv.PolyData) and curve.n_lines == 2
    out = tmp_path / "net.vtu"
    proc = run_cli("insert", str(files["vtu"]), "net.vtp", "-o", str(out), "-q", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert _regions(out) == 4
    result = pv.read(out)
    xy = result.points[:, :2]
    for corner in zig[1:3]:  # the zig-zag went in as a polyline: its corners are vertices
        assert (np.abs(xy - corner).max(axis=1) < 1e-12).any()


def test_curve_text_blocks_are_curves():
    curves = cli.parse_curve_text("x,y\n0,0\n1,1\n\n \n\n0,1\n1,0\n2,0\n\n")
    assert [c.shape for c in curves] == [(2, 2), (3, 2)]
    one = cli.parse_curve_text("\n\n0 0\n1 1\n\n# only a comment\n\n")
    assert isinstance(one, np.ndarray) and one.shape == (2, 2)
    with pytest.raises(cli.CommandLineError, match=r"curve 1 \(line 4\) has 1 points"):
        cli.parse_curve_text("0 0\n1 1\n\n0.5 0.5\n")
    with pytest.raises(cli.CommandLineError, match="line 5: expected numbers"):
        cli.parse_curve_text("x y\n0 0\n1 1\n\nx y\n0 1\n1 0\n")  # a header only at the top


def test_curve_kind_of_a_vtp_among_several_files(files, tmp_path, monkeypatch, capsys):
    """Several CURVE files: a .vtp's CurveKind still gives its lines' kinds (the text
    file's curve takes --kind's default), unless --kind is given."""
    import pvcurveinsert.api as api

    seen = []
    real = api.insert_curve

    def spy(mesh, curve, **kwargs):
        seen.append(kwargs["kind"])
        return real(mesh, curve, **kwargs)

    monkeypatch.setattr(api, "insert_curve", spy)
    zig = [[0.2, 0.0], [0.45, 0.3], [0.3, 0.6], [0.5, 1.0]]
    line = pv.PolyData(np.array([(x, y, 0.0) for x, y in zig]), lines=[4, 0, 1, 2, 3])
    line.cell_data["CurveKind"] = np.array([1], dtype=np.int32)
    line.save(tmp_path / "zig.vtp")
    (tmp_path / "wave.txt").write_text(_text([[0.0, 0.5], [0.3, 0.42], [0.6, 0.58], [1.0, 0.5]]))
    argv = ["insert", str(files["vtu"]), str(tmp_path / "wave.txt"), str(tmp_path / "zig.vtp")]
    argv += ["-o", str(tmp_path / "o.vtu"), "-q"]
    assert cli.main(argv) == 0, capsys.readouterr().err
    assert cli.main([*argv, "--kind", "polyline"]) == 0, capsys.readouterr().err
    assert seen == [("spline", "polyline"), "polyline"]
    line.cell_data["CurveKind"] = np.array([7], dtype=np.int32)
    line.save(tmp_path / "zig.vtp")
    assert cli.main(argv) == 2
    assert "CurveKind of line cell 0 of the curve input is '7'" in capsys.readouterr().err
