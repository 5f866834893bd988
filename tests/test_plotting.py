"""Off-screen pictures: right size, not blank, what was asked is drawn, inputs untouched."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

from pvcurveinsert import insert_curve, panels, plotting
from pvcurveinsert.core.pipeline import run

pv.OFF_SCREEN = True

CURVE = np.array([[0.1, 0.27], [0.5, 0.41], [0.9, 0.33]])


def grid_mesh(n: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """A structured triangulation of the unit square, n x n squares cut in two."""
    g = np.linspace(0.0, 1.0, n + 1)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    v = (j * (n + 1) + i).ravel()
    tris = np.concatenate(
        [np.column_stack([v, v + 1, v + n + 2]), np.column_stack([v, v + n + 2, v + n + 1])]
    )
    return pts, tris


@pytest.fixture(scope="module")
def staged():
    pts, tris = grid_mesh()
    return run(pts, tris, [CURVE], keep_stages=True)


def pixels(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int64)


def count_color(image: np.ndarray, hex_color: str, tol: int = 40) -> int:
    rgb = np.array([int(hex_color[i : i + 2], 16) for i in (1, 3, 5)])
    return int(np.count_nonzero(np.abs(image - rgb).max(axis=2) <= tol))


def test_plot_mesh_writes_a_picture_of_the_requested_size_with_the_curve(tmp_path):
    pts, tris = grid_mesh()
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, pts)
    out = insert_curve(mesh, CURVE)
    path = tmp_path / "mesh.png"
    plotting.plot_mesh(out, curve=CURVE, title="inserted", window_size=(320, 280), filename=path)
    image = pixels(path)
    assert image.shape == (280, 320, 3)
    assert image.std() > 20.0  # not blank
    assert count_color(image, plotting.CURVE_COLOR) > 100  # the curve is drawn
    assert count_color(image, "#ffffff", tol=0) > 0.05 * 320 * 280  # white margins and title
    assert "_status" not in out.cell_data


def test_to_grid_flattens_a_copy_and_adds_min_angle():
    pts, tris = grid_mesh(2)
    pts[:, 2] = 2.0
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, pts)
    grid = plotting.to_grid(mesh)
    assert np.all(grid.points[:, 2] == 0.0) and np.all(mesh.points[:, 2] == 2.0)
    assert np.allclose(grid.cell_data["MinAngle"], 45.0)
    assert "MinAngle" not in mesh.cell_data


def test_render_grid_has_one_strip_for_the_shared_colour_bar(tmp_path, staged):
    panels = plotting.stage_panels(staged)[:2]
    path = tmp_path / "two.png"
    plotter = plotting.render(panels, panel_size=(200, 200), filename=path)
    assert plotter.shape == (2, 2)  # two panels over one merged colour-bar strip
    assert pixels(path).shape == (200 + 28, 400, 3)


def test_compare_by_cell_status_uses_two_colours_and_keeps_input(tmp_path):
    pts, tris = grid_mesh()
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, pts)
    out = insert_curve(mesh, CURVE)
    before = out.copy()
    path = tmp_path / "status.png"
    zoom = plotting.Panel(out, "zoom", scalars="CellStatus", bounds=(0.3, 0.7, 0.2, 0.6))
    plotting.render(
        [plotting.Panel(out, "all", scalars="CellStatus", curves=[CURVE]), zoom],
        panel_size=(240, 240),
        filename=path,
    )
    image = pixels(path)
    assert count_color(image, plotting.STATUS_COLORS[1], tol=10) > 50  # modified cells
    assert count_color(image, plotting.STATUS_COLORS[0], tol=10) > 50  # unchanged cells
    assert out.cell_data.keys() == before.cell_data.keys()
    assert out == before


def test_missing_cell_array_is_named():
    pts, tris = grid_mesh(2)
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, pts)
    with pytest.raises(KeyError, match="no point or cell array 'CellStatus'"):
        plotting.compare(mesh, mesh, scalars="CellStatus", off_screen=True)


@pytest.fixture(scope="module")
def inserted():
    pts, tris = grid_mesh()
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, pts)
    out, result = insert_curve(mesh, CURVE, return_result=True)
    return mesh, out, result


def test_point_status_is_drawn_as_dots_one_colour_per_category(tmp_path, inserted):
    _, out, result = inserted
    status = np.asarray(out.point_data["PointStatus"])
    path = tmp_path / "points.png"
    plotting.plot_mesh(out, "PointStatus", curve=result, window_size=(400, 400), filename=path)
    image = pixels(path)
    colours = {v: c for v, _, c in plotting.categories("PointStatus")}
    assert count_color(image, plotting.PLAIN_CELL_COLOR, tol=4) > 1000  # plain cells
    for value in (0, 1, 2):
        assert (status == value).any()
        assert count_color(image, colours[value], tol=12) > 20, value
    # The legend names the four categories: four swatches of their colours.
    legend = image[-60:]
    assert count_color(legend, colours[3], tol=12) > 100  # refinement: in the legend only
    assert not (status == 3).any()


def test_categorical_cell_arrays_use_only_their_category_colours(tmp_path, inserted):
    _, out, result = inserted
    grid = out.copy()
    grid.cell_data["Region"] = np.where(grid.cell_centers().points[:, 1] > 0.4, 7, 2)
    path = tmp_path / "region.png"
    plotting.plot_mesh(grid, "Region", curve=result, window_size=(300, 300), filename=path)
    image = pixels(path)
    (_, _, low), (_, _, high) = plotting.categories("Region", [2, 7])
    assert count_color(image, low, tol=6) > 2000 and count_color(image, high, tol=6) > 2000
    # No gradient between the two: nothing of the colour half-way between them.
    rgb = [np.array([int(c[i : i + 2], 16) for i in (1, 3, 5)]) for c in (low, high)]
    halfway = "#" + "".join(f"{int(v):02x}" for v in (rgb[0] + rgb[1]) // 2)
    assert count_color(image, halfway, tol=4) < 50
    assert "_category" not in grid.cell_data


def test_categories_of_region_follow_the_ids_present():
    cats = plotting.categories("Region", np.array([5, 1, 5, 3], dtype=np.int32))
    assert [v for v, _, _ in cats] == [1, 3, 5]
    assert [label for _, label, _ in cats] == ["region 1", "region 3", "region 5"]
    assert len({c for _, _, c in cats}) == 3


def test_continuous_point_array_gets_its_own_range(tmp_path, inserted):
    _, out, _ = inserted
    path = tmp_path / "ls.png"
    panel = plotting.Panel(out, scalars="LengthScale")
    ls = np.asarray(out.point_data["LengthScale"])
    assert panels.panel_clim(panel) == (ls.min(), ls.max())
    assert panels.panel_clim(plotting.Panel(out)) == plotting.DEFAULT_CLIM
    plotting.plot_mesh(out, "LengthScale", window_size=(200, 200), filename=path)
    assert pixels(path).std() > 20.0


def test_band_min_angles_are_the_replaced_and_the_new_cells(inserted):
    mesh, out, _ = inserted
    old, new = plotting.band_min_angles(mesh, out)
    status = np.asarray(out.cell_data["CellStatus"])
    assert len(new) == int((status == 1).sum())
    kept = np.asarray(out.cell_data["OriginalCellId"])[status == 0]
    assert len(old) == mesh.n_cells - len(np.unique(kept))
    assert np.allclose(new, np.asarray(out.cell_data["MinAngle"])[status == 1])
    with pytest.raises(KeyError, match="'CellStatus'"):
        plotting.band_min_angles(mesh, mesh)


def test_quality_report_draws_both_histograms(tmp_path, inserted):
    mesh, out, _ = inserted
    path = tmp_path / "report.png"
    fig = plotting.quality_report(mesh, out, filename=path)
    hist, cumulative = fig.axes
    assert len(hist.patches) > 10 and len(cumulative.lines) >= 2
    labels = [t.get_text() for t in hist.get_legend().get_texts()]
    assert labels[0].startswith("replaced input cells") and "target 25.65" in labels[2]
    image = pixels(path)
    assert image.shape[1] == 1500
    assert count_color(image, plotting.REPORT_AFTER_COLOR, tol=60) > 500


def test_compare_rejects_non_triangles():
    quads = pv.Plane(i_resolution=2, j_resolution=2)
    with pytest.raises(ValueError, match="only triangles"):
        plotting.compare(quads, quads, off_screen=True)


def test_stage_panels_show_each_stage(staged):
    panels = plotting.stage_panels(staged)
    stats = staged.statistics
    assert [p.title[:3] for p in panels] == ["(a)", "(b)", "(c)", "(d)", "(e)", "(f)"]
    white, black = panels[1].markers
    assert len(white.points) == len(black.points) == stats["Inserted"]
    assert len(panels[2].markers[0].points) == stats["Removed"]
    assert len(panels[3].markers[0].points) == stats["Inserted"]
    assert len(panels[4].curves) == stats["Inserted"] - 1  # recovered curve edges
    assert panels[5].mesh.n_points == stats["FinalVertices"]


def test_stage_panels_need_snapshots():
    pts, tris = grid_mesh(5)
    with pytest.raises(ValueError, match="keep_stages=True"):
        plotting.stage_panels(run(pts, tris, [CURVE]))


def test_region_outline_is_the_interface_only():
    pts, tris = grid_mesh(2)  # 8 triangles
    mask = np.zeros(len(tris), dtype=bool)
    mask[0] = True  # one corner triangle: two of its edges are interior
    outline = plotting.region_outline(pts, tris, mask)
    assert len(outline) == 2
    assert plotting.region_outline(pts, tris, np.ones(len(tris), dtype=bool)) == []


def test_changed_region_outline_separates_status(staged):
    lines = plotting.changed_region_outline(staged)
    assert lines
    status = np.asarray(staged.cell_data["CellStatus"])
    assert 0 < status.sum() < len(status)


def test_zoom_clips_to_its_box(tmp_path):
    pts, tris = grid_mesh()
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, pts)
    path = tmp_path / "zoom.png"
    plotting.plot_mesh(
        mesh, bounds=(0.25, 0.5, 0.25, 0.5), colorbar=False, window_size=(200, 200), filename=path
    )
    image = pixels(path)
    # Square box in a square window: the cells fill the middle row edge to edge,
    # but not beyond the margins.
    middle = image[100]
    assert (np.abs(middle[10:190] - 255).max(axis=1) > 0).all()
    assert (middle[:2] == 255).all()


def test_docstring_examples():
    result = doctest.testmod(plotting, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted >= 8


def test_cli_demo_writes_the_quality_report(tmp_path, capsys):
    from pvcurveinsert import cli

    report = tmp_path / "report.png"
    code = cli.main(["demo", "-o", str(tmp_path / "out.vtu"), "--report", str(report)])
    assert code == 0, capsys.readouterr().err
    assert f"wrote {report}" in capsys.readouterr().out
    assert pixels(report).shape[1] == 1500


def test_cli_report_into_a_missing_folder_is_one_line(tmp_path, capsys):
    from pvcurveinsert import cli

    target = tmp_path / "no-such-dir" / "report.png"
    code = cli.main(["demo", "-q", "-o", str(tmp_path / "out.vtu"), "--report", str(target)])
    err = capsys.readouterr().err
    assert code == cli.EXIT_ERROR
    assert err.startswith("pvcurveinsert: error: cannot write report") and err.count("\n") == 1
