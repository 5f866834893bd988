"""Off-screen pictures of meshes, insertion stages and comparisons (PyVista).

Every picture looks the same way: a planar mesh seen straight down the z axis
with parallel projection and tight framing, cells coloured by a cell array
(``MinAngle`` by default, on a fixed 20-60 degree range so that panels can be
compared), edges drawn thin, the curve drawn thick on top and points marked
with outlined dots.  A *panel* (:class:`Panel`) is one such view; a picture is
one panel (:func:`plot_mesh`) or a grid of them with one shared colour bar
(:func:`render`, :func:`plot_stages`, :func:`compare`).

Inputs can be a PyVista mesh (the output of :func:`pvcurveinsert.insert_curve`),
an :class:`~pvcurveinsert.core.result.InsertionResult`, or one of its
``stage_snapshots`` (see :func:`to_grid`).

Examples
--------
>>> import numpy as np
>>> from pvcurveinsert.plotting import to_grid
>>> grid = to_grid({"points": np.array([[0.0, 0], [1, 0], [0, 1]]), "triangles": [[0, 1, 2]]})
>>> round(float(grid.cell_data["MinAngle"][0]), 1)
45.0
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyvista as pv

from .core import names
from .core.quality import min_angles
from .core.result import InsertionResult

DEFAULT_CLIM = (20.0, 60.0)
"""MinAngle range of the colour bar, degrees: the same for every panel."""
DEFAULT_CMAP = "viridis"
"""A perceptually uniform colour map (dark = poor cells, yellow = equilateral)."""
PANEL_SIZE = (800, 800)
"""Pixels of a single-panel picture."""

CURVE_COLOR = "#e41a1c"
EDGE_COLOR = "#303030"
BACKGROUND = "white"
STATUS_COLORS = ("#d9d9d9", "#ff7f00")  # CellStatus 0 unchanged, 1 new or modified

# Heights above the mesh plane: later layers must win the depth test.
_Z_CURVE = 0.01
_Z_MARKERS = 0.02

# Fractions of the viewport kept free for the title (top) and colour bar (bottom).
_TITLE_FRACTION = 0.085
_MARGIN_FRACTION = 0.02
_BAR_FRACTION = 0.13

# Fig. 3's six panels: (stage snapshot, letter, caption).
STAGES = (
    ("initial", "a", "initial mesh and curve"),
    ("placement", "b", "initial (white) and final (black) points"),
    ("removal", "c", "vertices too close removed"),
    ("insertion", "d", "points inserted as vertices"),
    ("recovery", "e", "curve edges recovered"),
    ("final", "f", "final mesh"),
)


@dataclass
class Markers:
    """Points drawn as dots with a dark outline.

    Attributes
    ----------
    points : (k, 2) or (k, 3) array
        Positions (z is ignored).
    color : str
        Fill colour.
    size : float
        Dot diameter in pixels at the default panel size (scaled with it).
    """

    points: np.ndarray
    color: str = "black"
    size: float = 14.0


@dataclass
class Panel:
    """One view of a planar mesh: what to draw and how.

    Attributes
    ----------
    mesh : pyvista.DataSet
        Planar triangle mesh; coloured by its cell array ``scalars``.
    title : str
        Text at the top of the panel.
    scalars : str
        Cell array that colours the cells: ``"MinAngle"`` (continuous, fixed
        range ``clim``) or ``"CellStatus"`` (unchanged grey, modified orange).
    curves : list of (k, 2) arrays
        Polylines drawn thick on top of the mesh.
    thin_curves : list of (k, 2) arrays
        Polylines drawn thin and translucent (a curve not yet in the mesh).
    markers : list of Markers
        Point sets drawn on top of everything, in order.
    bounds : (xmin, xmax, ymin, ymax), optional
        Region to frame; default the whole mesh.
    clim : (float, float)
        Colour range of ``MinAngle``.
    """

    mesh: pv.DataSet
    title: str = ""
    scalars: str = names.MIN_ANGLE
    curves: list = field(default_factory=list)
    thin_curves: list = field(default_factory=list)
    markers: list = field(default_factory=list)
    bounds: tuple | None = None
    clim: tuple = DEFAULT_CLIM


# ---------------------------------------------------------------------------
# Inputs


def to_grid(mesh) -> pv.UnstructuredGrid:
    """A PyVista triangle grid with a ``MinAngle`` cell array, from any mesh-like input.

    Parameters
    ----------
    mesh : pyvista.DataSet, InsertionResult or dict
        A PyVista (or VTK) dataset of triangles; an
        :class:`~pvcurveinsert.core.result.InsertionResult` (its output mesh and
        arrays); or a stage snapshot (a dict with ``points`` and ``triangles``).

    Returns
    -------
    pyvista.UnstructuredGrid
        A new grid (the input is not modified); ``MinAngle`` is computed when
        the input has none.

    Examples
    --------
    >>> import numpy as np
    >>> snap = {"points": np.array([[0.0, 0], [2, 0], [0, 1], [9, 9]]), "triangles": [[0, 1, 2]]}
    >>> grid = to_grid(snap)
    >>> grid.n_cells, round(float(grid.cell_data["MinAngle"][0]), 2)
    (1, 26.57)
    """
    if isinstance(mesh, InsertionResult):
        grid = _grid(mesh.points, mesh.triangles)
        for key, values in mesh.cell_data.items():
            grid.cell_data[key] = np.asarray(values)
        for key, values in mesh.point_data.items():
            grid.point_data[key] = np.asarray(values)
    elif isinstance(mesh, dict):
        grid = _grid(mesh["points"], mesh["triangles"])
    else:
        grid = pv.wrap(mesh).cast_to_unstructured_grid()
    if names.MIN_ANGLE not in grid.cell_data:
        tris = grid.cells_dict.get(int(pv.CellType.TRIANGLE), np.zeros((0, 3), dtype=np.int64))
        if len(tris) != grid.n_cells:
            msg = f"only triangles can be plotted; {grid.n_cells - len(tris)} cell(s) are not"
            raise ValueError(msg)
        grid.cell_data[names.MIN_ANGLE] = min_angles(np.asarray(grid.points)[:, :2], tris)
    return grid


def _grid(points, triangles) -> pv.UnstructuredGrid:
    pts = np.asarray(points, dtype=np.float64)
    xyz = np.zeros((len(pts), 3))
    xyz[:, : min(pts.shape[1], 3)] = pts[:, :3]
    cells = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    return pv.UnstructuredGrid({pv.CellType.TRIANGLE: cells}, xyz)


def curve_lines(result: InsertionResult) -> list[np.ndarray]:
    """The inserted curves of ``result`` as polylines through their vertices.

    Examples
    --------
    >>> import numpy as np
    >>> from pvcurveinsert.core.result import InsertionResult
    >>> res = InsertionResult(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64),
    ...                       curve_points=np.eye(3), curve_lines=[np.array([0, 1, 2])])
    >>> [line.shape for line in curve_lines(res)]
    [(3, 2)]
    """
    pts = np.asarray(result.curve_points)[:, :2]
    return [pts[np.asarray(line, dtype=np.int64)] for line in result.curve_lines]


def _polylines(curve) -> list[np.ndarray]:
    """Normalise ``curve`` (None, an array, a list of arrays, PolyData) to 2D polylines."""
    if curve is None:
        return []
    if isinstance(curve, InsertionResult):
        return curve_lines(curve)
    if isinstance(curve, pv.PolyData) or hasattr(curve, "IsA"):
        poly = pv.wrap(curve)
        pts = np.asarray(poly.points)[:, :2]
        lines = poly.lines
        out, i = [], 0
        while i < len(lines):
            n = int(lines[i])
            out.append(pts[lines[i + 1 : i + 1 + n]])
            i += n + 1
        return out
    if isinstance(curve, (list, tuple)) and curve and np.ndim(curve[0]) == 2:
        return [np.asarray(c, dtype=np.float64)[:, :2] for c in curve]
    return [np.asarray(curve, dtype=np.float64)[:, :2]]


def _edge_lines(points: np.ndarray, edges: np.ndarray) -> list[np.ndarray]:
    """Mesh edges (pairs of point ids) as two-point polylines."""
    pts = np.asarray(points)[:, :2]
    return [pts[e] for e in np.asarray(edges, dtype=np.int64).reshape(-1, 2)]


# ---------------------------------------------------------------------------
# Panels of the stages


def stage_panels(result: InsertionResult, curve=None) -> list[Panel]:
    """The six panels of the paper's Fig. 3 (a-f) from a run with ``keep_stages=True``.

    Parameters
    ----------
    result : InsertionResult
        From :func:`pvcurveinsert.core.pipeline.run` with ``keep_stages=True``.
    curve : array_like or list of arrays, optional
        The exact curve, densely sampled, for panels (a) and (b); default the
        polyline through the inserted curve vertices.

    Returns
    -------
    list of Panel
        (a) initial mesh and curve; (b) initial (white) and final (black)
        points on the curve; (c) the mesh after removal with the removed
        vertices marked (magenta); (d) the curve points inserted as vertices;
        (e) the recovered curve edges; (f) the final mesh.

    Raises
    ------
    ValueError
        When ``result`` has no stage snapshots.

    Examples
    --------
    >>> import numpy as np
    >>> from pvcurveinsert.core.pipeline import run
    >>> g = np.linspace(0.0, 1.0, 6)
    >>> X, Y = np.meshgrid(g, g)
    >>> pts = np.column_stack([X.ravel(), Y.ravel()])
    >>> i, j = np.meshgrid(np.arange(5), np.arange(5))
    >>> v = (j * 6 + i).ravel()
    >>> tris = np.concatenate([np.column_stack([v, v + 1, v + 7]),
    ...                        np.column_stack([v, v + 7, v + 6])])
    >>> res = run(pts, tris, [np.array([[0.1, 0.33], [0.9, 0.41]])], keep_stages=True)
    >>> [p.title[:3] for p in stage_panels(res)]
    ['(a)', '(b)', '(c)', '(d)', '(e)', '(f)']
    """
    snaps = result.stage_snapshots
    if not snaps:
        msg = "the result has no stage snapshots; run the pipeline with keep_stages=True"
        raise ValueError(msg)
    exact = _polylines(curve) or curve_lines(result)
    titles = {stage: f"({letter}) {text}" for stage, letter, text in STAGES}
    place = snaps["placement"]
    removal = snaps["removal"]
    insertion = snaps["insertion"]
    recovery = snaps["recovery"]
    return [
        Panel(to_grid(snaps["initial"]), titles["initial"], curves=exact),
        Panel(
            to_grid(place),
            titles["placement"],
            thin_curves=exact,
            markers=[
                Markers(np.vstack(place["initial_points"]), "white"),
                Markers(np.vstack(place["final_points"]), "black", size=10.0),
            ],
        ),
        Panel(
            to_grid(removal),
            titles["removal"],
            thin_curves=exact,
            markers=[Markers(removal["removed_points"], "#ff00ff")],
        ),
        Panel(
            to_grid(insertion),
            titles["insertion"],
            thin_curves=exact,
            markers=[Markers(insertion["curve_vertices"], "black", size=10.0)],
        ),
        Panel(
            to_grid(recovery),
            titles["recovery"],
            curves=_edge_lines(recovery["points"], recovery["curve_edges"]),
            markers=[Markers(recovery["curve_vertices"], "black", size=8.0)],
        ),
        Panel(
            to_grid(result),
            titles["final"],
            curves=_edge_lines(result.points, result.curve_edges),
        ),
    ]


# ---------------------------------------------------------------------------
# Drawing


@contextlib.contextmanager
def _quiet_vtk() -> Iterator[None]:
    """Without a display VTK warns once before it falls back to off-screen EGL."""
    from vtkmodules.vtkCommonCore import vtkLogger

    verbosity = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
    try:
        yield
    finally:
        vtkLogger.SetStderrVerbosity(verbosity)


def _lines_polydata(lines: Sequence[np.ndarray], z: float) -> pv.PolyData:
    pts = np.vstack([np.asarray(line)[:, :2] for line in lines])
    xyz = np.column_stack([pts, np.full(len(pts), z)])
    sizes = [len(line) for line in lines]
    starts = np.cumsum([0, *sizes[:-1]])
    cells = np.concatenate([[n, *range(s, s + n)] for n, s in zip(sizes, starts, strict=True)])
    return pv.PolyData(xyz, lines=cells.astype(np.int64))


def _draw_panel(plotter: pv.Plotter, panel: Panel, scale: float, colorbar: bool):
    """Draw ``panel`` into the plotter's active renderer; return the mesh actor."""
    pixel = _frame(plotter, panel, colorbar)
    mesh = panel.mesh
    style = {
        "show_edges": True,
        "edge_color": EDGE_COLOR,
        "line_width": max(1.0, 0.8 * scale),
        "show_scalar_bar": False,
        "lighting": False,
    }
    if panel.scalars == names.CELL_STATUS:
        mesh = mesh.copy(deep=False)
        status = np.asarray(mesh.cell_data[names.CELL_STATUS]) != 0
        mesh.cell_data["_status"] = status.astype(np.float64)
        actor = plotter.add_mesh(
            mesh, scalars="_status", cmap=list(STATUS_COLORS), clim=(0.0, 1.0), **style
        )
    else:
        actor = plotter.add_mesh(
            mesh,
            scalars=panel.scalars,
            preference="cell",
            cmap=DEFAULT_CMAP,
            clim=panel.clim,
            **style,
        )
    if panel.thin_curves:
        plotter.add_mesh(
            _lines_polydata(panel.thin_curves, _Z_CURVE),
            color=CURVE_COLOR,
            line_width=2.5 * scale,
            opacity=0.8,
            lighting=False,
        )
    if panel.curves:
        plotter.add_mesh(
            _lines_polydata(panel.curves, _Z_CURVE),
            color=CURVE_COLOR,
            line_width=5.0 * scale,
            lighting=False,
        )
    for k, m in enumerate(panel.markers):
        _draw_markers(plotter, m, pixel * scale, _Z_MARKERS + 0.002 * k)
    if panel.title:
        plotter.add_text(
            panel.title, position="upper_edge", font_size=int(round(13 * scale)), color="black"
        )
    return actor


def _discs(centres: np.ndarray, radius: float, z: float, sides: int = 24) -> pv.PolyData:
    """Flat filled discs (polygons), crisp at any zoom unlike VTK point sprites."""
    phi = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = radius * np.column_stack([np.cos(phi), np.sin(phi)])
    pts = (centres[:, None, :2] + ring[None, :, :]).reshape(-1, 2)
    xyz = np.column_stack([pts, np.full(len(pts), z)])
    ids = np.arange(len(pts)).reshape(-1, sides)
    faces = np.column_stack([np.full(len(ids), sides), ids]).ravel()
    return pv.PolyData(xyz, faces=faces)


def _draw_markers(plotter: pv.Plotter, markers: Markers, pixel: float, z: float) -> None:
    """Dots of ``markers.size`` pixels; ``pixel`` is the world size of one pixel."""
    pts = np.asarray(markers.points, dtype=np.float64)
    if pts.size == 0:
        return
    pts = pts.reshape(len(pts), -1)
    radius = 0.5 * markers.size * pixel
    # A dark disc under a smaller coloured one: an outline visible on any cell colour.
    plotter.add_mesh(_discs(pts, radius + 1.8 * pixel, z), color="black", lighting=False)
    plotter.add_mesh(_discs(pts, radius, z + 0.001), color=markers.color, lighting=False)


def _frame(plotter: pv.Plotter, panel: Panel, colorbar: bool) -> float:
    """Look straight down z with parallel projection, the region filling the free band.

    Returns the world size of one pixel (to size markers in pixels).
    """
    if panel.bounds is not None:
        x0, x1, y0, y1 = panel.bounds
    else:
        x0, x1, y0, y1 = panel.mesh.bounds[:4]
    top = (_TITLE_FRACTION if panel.title else 0.0) + _MARGIN_FRACTION
    bottom = (_BAR_FRACTION if colorbar else 0.0) + _MARGIN_FRACTION
    side = _MARGIN_FRACTION
    width, height = _viewport_pixels(plotter)
    aspect = width / height
    # Visible height is 2*ps; the region gets the band between title and colour bar.
    ps = max(
        (y1 - y0) / (2.0 * (1.0 - top - bottom)), (x1 - x0) / (2.0 * aspect * (1.0 - 2 * side))
    )
    cx = 0.5 * (x0 + x1)
    cy = 0.5 * (y0 + y1) + ps * (top - bottom)
    cam = plotter.camera
    cam.parallel_projection = True
    cam.focal_point = (cx, cy, 0.0)
    cam.position = (cx, cy, 10.0)
    cam.up = (0.0, 1.0, 0.0)
    cam.parallel_scale = ps
    plotter.renderer.ResetCameraClippingRange()
    return 2.0 * ps / height


def _viewport_pixels(plotter: pv.Plotter) -> tuple[float, float]:
    """Pixel size of the active renderer's viewport."""
    w, h = plotter.window_size
    x0, y0, x1, y1 = plotter.renderer.GetViewport()
    return max(1.0, (x1 - x0) * w), max(1.0, (y1 - y0) * h)


def _add_colorbar(plotter: pv.Plotter, actor, scalars: str, scale: float, *, strip: bool) -> None:
    """The shared colour bar (or legend) in the active renderer: a panel or a bottom strip."""
    # Normalised viewport box of the bar: the whole strip, or the panel's bottom band.
    y, h = (0.25, 0.5) if strip else (0.03, 0.07)
    font = int(round((15 if not strip else 24) * scale))
    if scalars == names.CELL_STATUS:
        legend = [["unchanged input cell", STATUS_COLORS[0]], ["new or modified", STATUS_COLORS[1]]]
        plotter.add_legend(
            legend,
            bcolor="white",
            border=True,
            face="rectangle",
            loc="lower center",
            size=(0.5, h * 1.6) if not strip else (0.5, 0.9),
        )
        return
    plotter.add_text(
        "min angle",
        position=(0.04 if not strip else 0.1, y),
        viewport=True,
        font_size=int(round(0.8 * font)),
        color="black",
    )
    plotter.add_scalar_bar(
        "",
        mapper=actor.mapper,
        n_labels=5,
        fmt="%.0f\u00b0",
        vertical=False,
        color="black",
        label_font_size=font,
        unconstrained_font_size=True,
        position_x=0.25,
        position_y=y,
        width=0.68,
        height=h,
    )


def render(
    panels: Sequence[Panel],
    *,
    shape: tuple[int, int] | None = None,
    panel_size: tuple[int, int] | None = None,
    colorbar: bool = True,
    filename: str | Path | None = None,
    off_screen: bool | None = None,
) -> pv.Plotter:
    """Draw panels in a grid with one shared colour bar.

    Parameters
    ----------
    panels : sequence of Panel
        Drawn row by row.
    shape : (rows, cols), optional
        Default: one row.
    panel_size : (int, int), optional
        Pixels per panel; default :data:`PANEL_SIZE` for one panel, else
        a size that keeps the picture at most 1600 pixels wide.
    colorbar : bool, default: True
        One colour bar for all panels: inside a single panel, else in a strip
        under the grid.  All panels share the colour range of the first.
    filename : str or Path, optional
        Write the picture to this PNG and close the plotter.
    off_screen : bool, optional
        Default: off-screen when ``filename`` is given or ``pyvista.OFF_SCREEN``.

    Returns
    -------
    pyvista.Plotter
        Ready for ``show()`` or ``screenshot()`` (closed if ``filename`` was given).

    Examples
    --------
    >>> import pyvista as pv
    >>> mesh = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
    >>> pl = render([Panel(to_grid(mesh), "left"), Panel(to_grid(mesh), "right")])
    >>> pl.shape
    (2, 2)
    >>> pl.close()
    """
    rows, cols = shape or (1, len(panels))
    if rows * cols < len(panels):
        msg = f"a {rows}x{cols} grid cannot hold {len(panels)} panels"
        raise ValueError(msg)
    single = rows * cols == 1
    if panel_size is None:
        side = PANEL_SIZE[0] if single else min(PANEL_SIZE[0], 1600 // cols)
        panel_size = (side, side)
    scale = panel_size[0] / PANEL_SIZE[0]
    strip = colorbar and not single
    strip_height = int(round(0.14 * panel_size[1])) if strip else 0
    window = (cols * panel_size[0], rows * panel_size[1] + strip_height)
    if off_screen is None:
        off_screen = filename is not None or bool(pv.OFF_SCREEN)
    with _quiet_vtk():
        if strip:
            plotter = pv.Plotter(
                shape=(rows + 1, cols),
                row_weights=[panel_size[1]] * rows + [strip_height],
                groups=[(rows, np.s_[:])],
                window_size=window,
                off_screen=off_screen,
                border=False,
            )
        else:
            plotter = pv.Plotter(
                shape=(rows, cols), window_size=window, off_screen=off_screen, border=False
            )
        plotter.set_background(BACKGROUND)
        first = None
        for k, panel in enumerate(panels):
            plotter.subplot(k // cols, k % cols)
            actor = _draw_panel(plotter, panel, scale, colorbar and single)
            first = first or (actor, panel.scalars)
        if colorbar and first is not None:
            if strip:
                plotter.subplot(rows, 0)
            _add_colorbar(plotter, first[0], first[1], scale, strip=strip)
        if filename is not None:
            plotter.screenshot(str(filename))
            plotter.close()
    return plotter


# ---------------------------------------------------------------------------
# The three user-level pictures


def plot_mesh(
    mesh,
    scalars: str = names.MIN_ANGLE,
    *,
    curve=None,
    markers: Sequence[Markers] = (),
    title: str = "",
    clim: tuple[float, float] = DEFAULT_CLIM,
    bounds: tuple[float, float, float, float] | None = None,
    colorbar: bool = True,
    window_size: tuple[int, int] = PANEL_SIZE,
    filename: str | Path | None = None,
    off_screen: bool | None = None,
) -> pv.Plotter:
    """One mesh coloured by a cell array, edges thin, the curve thick on top.

    Parameters
    ----------
    mesh : pyvista.DataSet, InsertionResult or dict
        The mesh (see :func:`to_grid`).  For an ``InsertionResult`` without an
        explicit ``curve`` its inserted curve edges are drawn.
    scalars : {"MinAngle", "CellStatus"}, default: "MinAngle"
        ``MinAngle`` on the fixed range ``clim``; ``CellStatus`` in two colours
        (grey unchanged, orange new or modified).
    curve : array_like, list of arrays, pyvista.PolyData or InsertionResult, optional
        Polyline(s) drawn thick on top of the mesh.
    markers : sequence of Markers, optional
        Points drawn as outlined dots.
    title : str, optional
        Text at the top.
    clim : (float, float), default: (20, 60)
        Colour range of ``MinAngle`` in degrees.
    bounds : (xmin, xmax, ymin, ymax), optional
        Region to show (a zoom); default the whole mesh.
    colorbar : bool, default: True
        Draw the colour bar under the mesh.
    window_size : (int, int), default: (800, 800)
        Picture size in pixels.
    filename : str or Path, optional
        Write the picture to this PNG and close the plotter.
    off_screen : bool, optional
        Default: off-screen when ``filename`` is given or ``pyvista.OFF_SCREEN``.

    Returns
    -------
    pyvista.Plotter

    See Also
    --------
    plot_stages, compare, render

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> from pvcurveinsert.plotting import plot_mesh
    >>> mesh = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]])
    >>> plot_mesh(out, curve=[[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]],
    ...           title="inserted", filename="out.png")  # doctest: +SKIP
    """
    grid = to_grid(mesh)
    lines = _polylines(curve)
    if not lines and isinstance(mesh, InsertionResult):
        lines = _edge_lines(mesh.points, mesh.curve_edges)
    panel = Panel(
        grid, title, scalars=scalars, curves=lines, markers=list(markers), bounds=bounds, clim=clim
    )
    return render(
        [panel],
        shape=(1, 1),
        panel_size=tuple(window_size),
        colorbar=colorbar,
        filename=filename,
        off_screen=off_screen,
    )


def plot_stages(
    result: InsertionResult,
    *,
    curve=None,
    shape: tuple[int, int] = (2, 3),
    panel_size: tuple[int, int] | None = None,
    filename: str | Path | None = None,
    off_screen: bool | None = None,
) -> pv.Plotter:
    """The six stages of an insertion (the paper's Fig. 3 a-f) in one picture.

    Parameters
    ----------
    result : InsertionResult
        From :func:`pvcurveinsert.core.pipeline.run` with ``keep_stages=True``
        (or ``insert_curve(..., return_result=True)`` is not enough: it keeps
        no stages).
    curve : array_like or list of arrays, optional
        The exact curve, densely sampled (see :func:`stage_panels`).
    shape : (rows, cols), default: (2, 3)
        ``(2, 3)`` or ``(3, 2)``.
    panel_size : (int, int), optional
        Pixels per panel; default keeps the picture at most 1600 pixels wide.
    filename : str or Path, optional
        Write the picture to this PNG and close the plotter.
    off_screen : bool, optional
        Default: off-screen when ``filename`` is given or ``pyvista.OFF_SCREEN``.

    Returns
    -------
    pyvista.Plotter

    Examples
    --------
    >>> import numpy as np
    >>> from pvcurveinsert import datasets
    >>> from pvcurveinsert.core.options import Options
    >>> from pvcurveinsert.core.pipeline import run
    >>> mesh, (cp, kind) = datasets.example_inputs("example1-coarse")
    >>> tris = mesh.cells_dict[5]
    >>> res = run(mesh.points, tris, [cp], Options(kind=kind), keep_stages=True)
    >>> plot_stages(res, filename="stages.png")  # doctest: +SKIP
    """
    return render(
        stage_panels(result, curve),
        shape=shape,
        panel_size=panel_size,
        filename=filename,
        off_screen=off_screen,
    )


def compare(
    left,
    right,
    *,
    titles: tuple[str, str] = ("before", "after"),
    curves: tuple = (None, None),
    scalars: str = names.MIN_ANGLE,
    clim: tuple[float, float] = DEFAULT_CLIM,
    panel_size: tuple[int, int] | None = None,
    filename: str | Path | None = None,
    off_screen: bool | None = None,
) -> pv.Plotter:
    """Two meshes side by side on one colour bar (before/after, ours/another mesher).

    Parameters
    ----------
    left, right : pyvista.DataSet, InsertionResult or dict
        The meshes (see :func:`to_grid`).  An ``InsertionResult`` without an
        explicit curve gets its curve edges drawn.
    titles : (str, str), default: ("before", "after")
        Panel titles.
    curves : (curve, curve), optional
        Curve to draw on each panel (see :func:`plot_mesh`).
    scalars : {"MinAngle", "CellStatus"}, default: "MinAngle"
        The cell array that colours both panels.
    clim : (float, float), default: (20, 60)
        Colour range of ``MinAngle``.
    panel_size : (int, int), optional
        Pixels per panel; default 800 x 800.
    filename : str or Path, optional
        Write the picture to this PNG and close the plotter.
    off_screen : bool, optional
        Default: off-screen when ``filename`` is given or ``pyvista.OFF_SCREEN``.

    Returns
    -------
    pyvista.Plotter

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> from pvcurveinsert.plotting import compare
    >>> mesh = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    >>> curve = [[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]]
    >>> out = pvcurveinsert.insert_curve(mesh, curve)
    >>> compare(mesh, out, curves=(curve, curve), filename="cmp.png")  # doctest: +SKIP
    """
    panels = []
    for mesh, title, curve in zip((left, right), titles, curves, strict=True):
        lines = _polylines(curve)
        if not lines and isinstance(mesh, InsertionResult):
            lines = _edge_lines(mesh.points, mesh.curve_edges)
        panels.append(Panel(to_grid(mesh), title, scalars=scalars, curves=lines, clim=clim))
    return render(
        panels,
        shape=(1, 2),
        panel_size=panel_size or PANEL_SIZE,
        filename=filename,
        off_screen=off_screen,
    )
