"""Live editing: the spline widget's callback, driven off-screen as a drag would drive it."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

import pvcurveinsert
from pvcurveinsert import live as live_module
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.live import LiveInsertion
from pvcurveinsert.panels import CURVE_COLOR

CUBIC = [[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]]


@pytest.fixture
def mesh():
    return pvcurveinsert.datasets.example_mesh("example1-coarse")


@pytest.fixture
def editor(mesh):
    live = pvcurveinsert.interactive(mesh, CUBIC, show=False, off_screen=True)
    yield live
    live.close()


def drag(live: LiveInsertion, handle: int, x: float, y: float) -> None:
    """What releasing a dragged handle does: move it, then the widget's end event."""
    live.widget.SetHandlePosition(handle, x, y, 0.0)
    live.widget.InvokeEvent("EndInteractionEvent")


def red_pixels(image: np.ndarray) -> int:
    rgb = np.array([int(CURVE_COLOR[i : i + 2], 16) for i in (1, 3, 5)])
    return int(np.count_nonzero(np.abs(image[..., :3].astype(int) - rgb).max(axis=2) <= 40))


def test_opening_inserts_once_with_the_widget_on_the_control_points(editor, mesh):
    assert editor.updates == 1 and editor.reused_checks == 0  # no second run on creation
    assert editor.widget.GetNumberOfHandles() == len(CUBIC)
    assert np.allclose(editor.widget.GetHandlePosition(1)[:2], CUBIC[1])
    assert editor.output.n_points == editor.result.points.shape[0]
    assert editor.output.cell_data["MinAngle"].min() > 25.0


def test_dragging_a_handle_reinserts_into_the_input_reusing_the_checks(editor, mesh):
    before = mesh.copy(deep=True)
    drag(editor, 1, 0.3, 0.25)
    assert editor.updates == 2 and editor.reused_checks == 1
    assert editor.error is None
    assert np.allclose(editor.control_points[1], [0.3, 0.25])
    # The same as a fresh insertion of the moved curve into the unchanged input.
    points = np.asarray(mesh.points)
    fresh = run(points, mesh.cells_dict[5], [np.asarray(editor.control_points)])
    assert np.array_equal(editor.result.points, fresh.points)
    assert np.array_equal(editor.result.triangles, fresh.triangles)
    assert np.array_equal(editor.output.cell_data["MinAngle"], fresh.cell_data["MinAngle"])
    assert mesh == before  # the input is never modified
    assert "mesh checks reused" in editor.status()


def test_a_refused_curve_keeps_the_last_good_mesh_and_says_why(editor):
    drag(editor, 1, 0.3, 0.25)
    good = editor.output.copy()
    # Handles in a bow tie: the spline crosses itself.
    for handle, (x, y) in enumerate([(0.2, 0.2), (0.8, 0.8), (0.2, 0.8), (0.8, 0.2)]):
        editor.widget.SetHandlePosition(handle, x, y, 0.0)
    editor.widget.InvokeEvent("EndInteractionEvent")
    assert editor.error is not None and "intersects itself" in editor.error
    assert editor.output == good
    assert editor.status().startswith("not inserted")
    drag(editor, 0, 0.0, 0.5)  # any later good curve is inserted again
    for handle, (x, y) in enumerate(CUBIC):
        editor.widget.SetHandlePosition(handle, x, y, 0.0)
    editor.widget.InvokeEvent("EndInteractionEvent")
    assert editor.error is None


def test_a_frame_of_the_editor_shows_mesh_curve_and_status(editor, tmp_path):
    drag(editor, 2, 0.7, 0.75)
    path = tmp_path / "live.png"
    editor.screenshot(path)
    image = np.asarray(Image.open(path).convert("RGB"))
    assert image.shape == (*live_module.WINDOW_SIZE[::-1], 3)
    assert red_pixels(image) > 300  # the inserted curve
    assert image.std() > 30


def test_a_closed_curve_stays_closed_through_updates(mesh):
    ring = [[0.3, 0.3], [0.7, 0.3], [0.7, 0.7], [0.3, 0.7], [0.3, 0.3]]
    live = LiveInsertion(mesh, ring, off_screen=True)
    try:
        assert live.closed and live.widget.GetClosed()
        assert live.widget.GetNumberOfHandles() == 4
        drag(live, 0, 0.25, 0.25)
        assert live.error is None
        edges = np.asarray(live.result.curve_edges)
        assert len(np.unique(edges)) == len(edges)  # a loop: as many vertices as edges
    finally:
        live.close()


def test_options_are_checked_before_any_window_opens(mesh):
    with pytest.raises(pvcurveinsert.InvalidOptionError):
        LiveInsertion(mesh, CUBIC, off_screen=True, min_angle=-1.0)


def test_a_one_curve_sequence_of_closed_or_kind_is_that_curve_s_value(mesh):
    """The editor holds one curve: ``closed=[False]`` is False (a 1-tuple is no True)."""
    ring = [[0.3, 0.3], [0.7, 0.3], [0.7, 0.7], [0.3, 0.7], [0.25, 0.3]]
    live = LiveInsertion(mesh, ring, off_screen=True, closed=[False], kind=["polyline"])
    try:
        assert not live.closed and not live.widget.GetClosed()
        assert live.error is None
    finally:
        live.close()
    with pytest.raises(pvcurveinsert.InvalidOptionError, match="closed has 2 values"):
        LiveInsertion(mesh, CUBIC, off_screen=True, closed=[False, True])


def test_docstring_examples():
    pv.OFF_SCREEN = True
    result = doctest.testmod(live_module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted >= 3
