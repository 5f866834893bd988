"""Live editing in PyVista: drag the curve's handles, see the insertion at once.

:func:`interactive` opens a PyVista window (or a Jupyter cell, through
PyVista's trame backend when it is installed) showing the mesh with the curve
inserted, cells coloured by ``MinAngle``, and a spline widget whose handles are
the curve's control points.  Releasing a handle re-inserts the curve into the
*input* mesh and redraws the result.  The mesh never changes between updates,
so every update after the first reuses the first run's whole-mesh checks and
measures (:class:`~pvcurveinsert.core.prepare.CheckedMesh` through
``pipeline.run(..., checked=)``) and only inserts.

The module is named ``live`` (not ``interactive``) so that importing it can
never shadow the function :func:`pvcurveinsert.interactive`.

Examples
--------
>>> import pyvista as pv
>>> from pvcurveinsert.live import LiveInsertion
>>> mesh = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
>>> live = LiveInsertion(mesh, [[-0.4, 0.1], [0.0, -0.1], [0.4, 0.1]], off_screen=True)
>>> live.update([[-0.4, 0.2], [0.0, 0.0], [0.4, 0.2]]) is not None
True
>>> live.reused_checks, live.updates
(1, 2)
>>> live.close()
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence

import numpy as np
import pyvista as pv

from .core import names
from .core.errors import CurveInsertError
from .core.options import Options, per_curve_value
from .core.pipeline import run
from .core.result import InsertionResult
from .panels import (
    CURVE_COLOR,
    DEFAULT_CLIM,
    DEFAULT_CMAP,
    EDGE_COLOR,
    LIGHT_EDGE_COLOR,
    quiet_vtk,
)
from .vtkio import mesh_to_arrays, result_to_vtk

ERROR_COLOR = "#b2182b"
HANDLE_COLOR = "yellow"
WINDOW_SIZE = (900, 900)


class LiveInsertion:
    """A mesh shown with a curve re-inserted whenever the curve's control points move.

    Parameters
    ----------
    mesh : pyvista.DataSet
        The input triangle mesh (never modified).
    curve : (n, 2) or (n, 3) array_like
        The initial control points; they become the widget's handles.  A
        curve whose first and last points coincide is closed.
    plotter : pyvista.Plotter, optional
        Draw into this plotter; default a new one.
    off_screen : bool, optional
        For a new plotter: render off-screen (tests, screenshots).
    clim : (float, float), default: (20, 60)
        ``MinAngle`` colour range, degrees: the low end shows poor cells.
    **options
        Keywords of :class:`~pvcurveinsert.core.options.Options` (``kind``,
        ``min_angle``, ``length_scale_factor``, ...), as for
        :func:`pvcurveinsert.insert_curve`.

    Attributes
    ----------
    result : InsertionResult or None
        The last successful insertion.
    output : pyvista.UnstructuredGrid
        The mesh on screen (the last successful insertion's).
    error : str or None
        Why the last update failed (shown in the window), None after a success.
    updates, reused_checks : int
        Insertions run, and how many of them reused the mesh checks.
    widget : vtkSplineWidget
        The spline widget.
    """

    def __init__(
        self,
        mesh,
        curve,
        *,
        plotter: pv.Plotter | None = None,
        off_screen: bool | None = None,
        clim: tuple[float, float] = DEFAULT_CLIM,
        **options,
    ) -> None:
        self.options = Options(**options)
        closed = per_curve_value(self.options, "closed", 0, 1)  # one curve: a 1-sequence at most
        per_curve_value(self.options, "kind", 0, 1)
        self.mesh = pv.wrap(mesh)
        self._arrays = mesh_to_arrays(self.mesh)
        self._z = float(np.asarray(self._arrays[0])[:, 2].mean()) if len(self._arrays[0]) else 0.0
        points = np.asarray(curve, dtype=np.float64)[:, :2]
        self.closed = bool(closed) or (
            closed is None and len(points) > 2 and np.array_equal(points[0], points[-1])
        )
        self.control_points = points[:-1] if self.closed else points
        self.result: InsertionResult | None = None
        self.error: str | None = None
        self.updates = 0
        self.reused_checks = 0
        self.seconds = 0.0
        self._notes: list[str] = []
        self._checked = None
        self.output = pv.UnstructuredGrid()
        self._curve = pv.PolyData()
        with quiet_vtk():
            self.plotter = plotter or pv.Plotter(off_screen=off_screen, window_size=WINDOW_SIZE)
        self._insert(self.control_points)
        self._draw(clim)

    # -- the insertion -----------------------------------------------------------

    def update(self, control_points) -> InsertionResult | None:
        """Insert the curve through ``control_points`` into the input mesh and redraw.

        Returns the new result, or None when the insertion refused this curve
        (the reason is :attr:`error` and is shown in the window; the last
        good mesh stays on screen).
        """
        points = np.asarray(control_points, dtype=np.float64)[:, :2]
        self.control_points = points
        result = self._insert(points)
        self._refresh()
        return result

    def _insert(self, points: np.ndarray) -> InsertionResult | None:
        xyz, tris, point_data, cell_data = self._arrays
        curve = np.vstack([points, points[:1]]) if self.closed else points
        start = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                result = run(
                    xyz,
                    tris,
                    [curve],
                    self.options,
                    point_data=point_data,
                    cell_data=cell_data,
                    checked=self._checked,
                )
        except CurveInsertError as exc:
            self.error = " ".join(str(exc).split())
            return None
        finally:
            self.seconds = time.perf_counter() - start
            self.updates += 1
        self.reused_checks += int(result.statistics.get("ReusedMeshChecks", 0))
        self._checked = result.checked_mesh  # the mesh is the same for every update
        self.result = result
        notes = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
        self.error = None
        self._notes = notes
        grid = pv.wrap(result_to_vtk(result, self.mesh))
        self.output.copy_from(grid.cast_to_unstructured_grid())
        self._curve.copy_from(_edges_polydata(result, self._z))
        return result

    # -- drawing -------------------------------------------------------------------

    def _draw(self, clim) -> None:
        plotter = self.plotter
        plotter.set_background("white")
        plotter.add_mesh(
            self.output,
            scalars=names.MIN_ANGLE,
            preference="cell",
            cmap=DEFAULT_CMAP,
            clim=tuple(clim),
            show_edges=True,
            # Dark edges would blacken a large mesh at window size.
            edge_color=EDGE_COLOR if self.mesh.n_cells < 5000 else LIGHT_EDGE_COLOR,
            lighting=False,
            scalar_bar_args={
                "title": "MinAngle (degrees)",
                "color": "black",
                "fmt": "%.0f",
                "n_labels": 5,
                "position_x": 0.2,
                "position_y": 0.04,
                "width": 0.6,
            },
        )
        plotter.add_mesh(self._curve, color=CURVE_COLOR, line_width=4, lighting=False)
        plotter.view_xy()
        plotter.enable_parallel_projection()
        plotter.reset_camera()
        handles = np.column_stack([self.control_points, np.full(len(self.control_points), self._z)])
        self.widget = plotter.add_spline_widget(
            self._on_spline,
            n_handles=len(handles),
            initial_points=handles,
            resolution=max(50, 10 * len(handles)),
            color=HANDLE_COLOR,
            pass_widget=True,
        )
        self.widget.SetClosed(self.closed)
        # The widget's own spline only guides the eye: the red edges are the inserted curve.
        self.widget.GetLineProperty().SetLineWidth(1.0)
        self.widget.GetLineProperty().SetOpacity(0.6)
        # Handles stay in the mesh plane whatever the view.
        self.widget.SetProjectToPlane(True)
        self.widget.SetProjectionNormalToZAxes()
        self.widget.SetProjectionPosition(self._z)
        self._refresh()

    def _on_spline(self, _polyline, widget) -> None:
        """The widget's callback: its handles are the new control points."""
        handles = [widget.GetHandlePosition(i)[:2] for i in range(widget.GetNumberOfHandles())]
        handles = np.array(handles)
        if self.updates and np.array_equal(handles, self.control_points):
            return  # PyVista calls back once on creation; nothing moved
        self.update(handles)

    def _refresh(self) -> None:
        self.plotter.add_text(
            self.status(),
            position="upper_left",
            font_size=10,
            color=ERROR_COLOR if self.error else "black",
            name="status",
        )
        self.plotter.render()

    def status(self) -> str:
        """The one-line summary shown at the top of the window."""
        if self.error:
            return f"not inserted (last good mesh shown): {_wrap(self.error)}"
        stats = self.result.statistics
        text = (
            f"{stats['Inserted']} curve points, {stats['Removed']} removed, "
            f"{stats['RefinementPoints']} refinement points; min angle "
            f"{stats['FinalMinAngle']:.2f}\u00b0; {1000 * self.seconds:.0f} ms"
            + (" (mesh checks reused)" if stats.get("ReusedMeshChecks") else "")
        )
        if self._notes:
            text += "\n" + _wrap("warning: " + self._notes[0])
        return text

    def show(self, **kwargs):
        """Open the window (or the Jupyter cell); keywords go to :meth:`pyvista.Plotter.show`."""
        return self.plotter.show(**kwargs)

    def screenshot(self, filename) -> np.ndarray:
        """Save what the window shows to a PNG; return the image."""
        return self.plotter.screenshot(str(filename))

    def close(self) -> None:
        """Close the plotter."""
        self.plotter.close()


def interactive(mesh, curve, *, show: bool = True, **options) -> LiveInsertion:
    """Edit a curve live: a PyVista window re-inserting it whenever a handle is dragged.

    Parameters
    ----------
    mesh : pyvista.DataSet
        The input triangle mesh (never modified).
    curve : (n, 2) or (n, 3) array_like
        The initial control points: one spline-widget handle each.
    show : bool, default: True
        Open the window (blocks until it is closed; in Jupyter it shows the
        cell through PyVista's configured backend, ``trame`` when installed).
        With False, return at once: call ``.show()`` later, or drive the
        :class:`LiveInsertion` from code.
    **options
        As for :func:`pvcurveinsert.insert_curve` (``kind``, ``min_angle``,
        ``length_scale_factor``, ...), and ``off_screen``, ``plotter``,
        ``clim`` of :class:`LiveInsertion`.

    Returns
    -------
    LiveInsertion
        Its ``result`` and ``output`` hold the last insertion.

    Examples
    --------
    >>> import pvcurveinsert
    >>> mesh = pvcurveinsert.datasets.example_mesh("example1-medium")
    >>> live = pvcurveinsert.interactive(
    ...     mesh, [[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]])  # doctest: +SKIP
    """
    live = LiveInsertion(mesh, curve, **options)
    if show:
        live.show()
    return live


def _edges_polydata(result: InsertionResult, z: float) -> pv.PolyData:
    """The inserted curve edges as lines just above the mesh plane."""
    xyz = np.array(result.points, dtype=np.float64)
    xyz[:, 2] = z + 1e-3 * _extent(xyz)
    edges = np.asarray(result.curve_edges, dtype=np.int64).reshape(-1, 2)
    lines = np.column_stack([np.full(len(edges), 2), edges]).ravel()
    return pv.PolyData(xyz, lines=lines)


def _extent(xyz: np.ndarray) -> float:
    return float(np.ptp(xyz[:, :2], axis=0).max()) if len(xyz) else 1.0


def _wrap(text: str, width: int = 110) -> str:
    words: Sequence[str] = text.split()
    lines, line = [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    lines.append(line)
    return "\n".join(lines[:3])
