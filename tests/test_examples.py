"""Every example script runs at its coarse size and gives its headline numbers."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def stat(mesh, key):
    return np.asarray(mesh.field_data[key]).reshape(-1)[0].item()


@pytest.mark.filterwarnings("ignore::pvcurveinsert.QualityWarning")
@pytest.mark.parametrize(
    ("script", "inserted", "min_angle"),
    [("example1", (9, 16), 25.65), ("example2", (6, 10), 25.65), ("example3", (100, 150), 20.0)],
)
def test_example_headline_numbers(script, inserted, min_angle, capsys):
    module = load(script)
    out, curve = module.run("coarse")
    assert inserted[0] <= stat(out, "Inserted") <= inserted[1]
    assert stat(out, "FinalMinAngle") >= min_angle
    assert stat(out, "FinalVertices") == out.n_points
    assert curve.n_lines >= 1 and curve.n_points >= inserted[0]
    assert module.main([]) == 0
    assert "paper" in capsys.readouterr().out


@pytest.mark.filterwarnings("ignore::pvcurveinsert.QualityWarning")
def test_example3_refines_no_more_than_the_paper():
    out, _ = load("example3").run("coarse")
    assert stat(out, "RefinementPoints") <= 11


@pytest.mark.filterwarnings("ignore::pvcurveinsert.QualityWarning")
@pytest.mark.parametrize("mesh", ["uniform", "graded"])
def test_example4_improves_the_cells_near_the_curve(mesh):
    module = load("example4")
    out, _, annotated = module.run(mesh)
    before, after = module.near_curve_quality(out, annotated)
    assert after > before + 10.0
    kept = out.cell_data["CellStatus"] == 0
    ids = out.cell_data["OriginalCellId"][kept]
    before_angles = annotated.cell_data["MinAngle"][ids]
    np.testing.assert_array_equal(out.cell_data["MinAngle"][kept], before_angles)


@pytest.mark.filterwarnings("ignore::pvcurveinsert.QualityWarning")
def test_table1_writes_markdown(tmp_path, capsys):
    target = tmp_path / "table1.md"
    assert load("table1").main(["--sizes", "coarse", "--output", str(target)]) == 0
    text = target.read_text(encoding="utf-8")
    assert "| example1-coarse | paper |" in text and "| example3-coarse | ours" in text
    assert "Targets" in text


def test_make_meshes_rewrites_the_shipped_files(tmp_path, capsys):
    from pvcurveinsert import datasets

    assert load("make_meshes").main(["-o", str(tmp_path)]) == 0
    for name in datasets.mesh_names():
        if datasets.is_shipped(name):
            assert (tmp_path / f"{name}.vtu").exists()


def test_interfaces_figure_keeps_every_interface_and_counts_the_regions(tmp_path, capsys):
    """The README's Region figure: circle, then the two sides of a layer across it."""
    module = load("interfaces_figure")
    mesh, counts = module.run("example1-coarse")
    assert counts == [2, 4, 7]
    assert sorted(module.vertices_by_curve(mesh)) == [0, 1, 2]
    assert module.main(["--out", str(tmp_path), "--mesh", "example1-coarse"]) == 0
    assert (tmp_path / "interfaces_region.png").stat().st_size > 10_000
    assert "7 regions" in capsys.readouterr().out
