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

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv

from .categories import CATEGORIES, REGION_COLORS, STATUS_COLORS
from .core import names
from .core.quality import min_angles
from .core.result import InsertionResult
from .panels import (
    BACKGROUND,
    CURVE_COLOR,
    DEFAULT_CLIM,
    DEFAULT_CMAP,
    MARKER_COLORS,
    PANEL_SIZE,
    PLAIN_CELL_COLOR,
    REMOVED_COLOR,
    Markers,
    Panel,
    add_colorbar,
    categories,
    draw_panel,
    quiet_vtk,
)

__all__ = [
    "CATEGORIES",
    "CURVE_COLOR",
    "DEFAULT_CLIM",
    "DEFAULT_CMAP",
    "MARKER_COLORS",
    "PANEL_SIZE",
    "PLAIN_CELL_COLOR",
    "REGION_COLORS",
    "STAGES",
    "STATUS_COLORS",
    "Markers",
    "Panel",
    "changed_region_outline",
    "compare",
    "curve_lines",
    "edge_lines",
    "plot_mesh",
    "band_min_angles",
    "categories",
    "plot_stages",
    "quality_report",
    "rectangle",
    "region_outline",
    "render",
    "stage_panels",
    "to_grid",
]

# Fig. 3's six panels: (stage snapshot, letter, caption).
STAGES = (
    ("initial", "a", "initial mesh and curve"),
    ("placement", "b", "initial (white) and final (black) points"),
    ("removal", "c", "vertices near the curve removed"),
    ("insertion", "d", "points inserted as vertices"),
    ("recovery", "e", "curve edges recovered"),
    ("final", "f", "final mesh"),
)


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
        A new grid in the plane z = 0 (the input is not modified); ``MinAngle``
        is computed when the input has none.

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
        # A shallow copy shares the input's points: give it its own, flattened.
        grid = pv.wrap(mesh).cast_to_unstructured_grid().copy(deep=False)
        xyz = np.array(grid.points, dtype=np.float64)
        xyz[:, 2] = 0.0  # the curve and markers are drawn just above z = 0
        grid.SetPoints(pv.vtk_points(xyz))  # a new vtkPoints: assigning .points would write through
    if names.MIN_ANGLE not in grid.cell_data:
        tris = grid.cells_dict.get(int(pv.CellType.TRIANGLE), np.zeros((0, 3), dtype=np.int64))
        if len(tris) != grid.n_cells:
            msg = f"only triangles can be plotted; {grid.n_cells - len(tris)} cell(s) are not"
            raise ValueError(msg)
        grid.cell_data[names.MIN_ANGLE] = min_angles(np.asarray(grid.points)[:, :2], tris)
    return grid


def _grid(points, triangles) -> pv.UnstructuredGrid:
    pts = np.asarray(points, dtype=np.float64)
    xyz = np.zeros((len(pts), 3))  # z = 0: the curve and markers are drawn just above it
    xyz[:, :2] = pts[:, :2]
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


def edge_lines(points: np.ndarray, edges: np.ndarray) -> list[np.ndarray]:
    """Mesh edges (pairs of point ids) as two-point polylines, for :attr:`Panel.curves`.

    Examples
    --------
    >>> import numpy as np
    >>> edge_lines(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]]), [[0, 1], [1, 2]])[1].tolist()
    [[1.0, 0.0], [1.0, 1.0]]
    """
    pts = np.asarray(points)[:, :2]
    return [pts[e] for e in np.asarray(edges, dtype=np.int64).reshape(-1, 2)]


def region_outline(points, triangles, mask) -> list[np.ndarray]:
    """Edges between the triangles selected by ``mask`` and the others, as 2-point polylines.

    The domain boundary is not part of it: the outline only separates the
    selected cells from the rest.

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> region_outline(pts, [[0, 1, 2], [0, 2, 3]], [True, False])[0].tolist()
    [[0.0, 0.0], [1.0, 1.0]]
    """
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    inside = np.repeat(np.asarray(mask, dtype=bool), 3)
    edges = np.sort(np.stack([tris, np.roll(tris, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    unique, index, counts = np.unique(edges, axis=0, return_inverse=True, return_counts=True)
    selected = np.bincount(index.reshape(-1), weights=inside, minlength=len(unique))
    # An interior edge (two cells) with exactly one selected cell is on the border.
    return edge_lines(points, unique[(counts == 2) & (selected == 1)])


def changed_region_outline(result: InsertionResult) -> list[np.ndarray]:
    """Border between the cells the insertion created or modified and the unchanged ones.

    Outside it the output is the input, bit for bit; drawn over the input mesh
    it encloses the input cells that were replaced.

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
    >>> res = run(pts, tris, [np.array([[0.1, 0.27], [0.5, 0.41], [0.9, 0.33]])])
    >>> len(changed_region_outline(res)) > 4
    True
    """
    changed = np.asarray(result.cell_data[names.CELL_STATUS]) != names.CELL_UNCHANGED
    return region_outline(result.points, result.triangles, changed)


def rectangle(bounds: tuple[float, float, float, float]) -> np.ndarray:
    """The closed polyline around ``(xmin, xmax, ymin, ymax)``, e.g. to mark a zoom.

    Examples
    --------
    >>> rectangle((0, 1, 0, 2)).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0], [0.0, 0.0]]
    """
    x0, x1, y0, y1 = (float(b) for b in bounds)
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])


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
    >>> curve = np.array([[0.1, 0.27], [0.5, 0.41], [0.9, 0.33]])
    >>> res = run(pts, tris, [curve], keep_stages=True)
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
                Markers(np.vstack(place["initial_points"]), "white", size=17.0),
                Markers(np.vstack(place["final_points"]), "black", size=10.0),
            ],
        ),
        Panel(
            to_grid(removal),
            titles["removal"],
            thin_curves=exact,
            markers=[Markers(removal["removed_points"], REMOVED_COLOR)],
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
            curves=edge_lines(recovery["points"], recovery["curve_edges"]),
            markers=[Markers(recovery["curve_vertices"], "black", size=8.0)],
        ),
        Panel(
            to_grid(result),
            titles["final"],
            curves=edge_lines(result.points, result.curve_edges),
        ),
    ]


# ---------------------------------------------------------------------------
# Pictures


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
        under the grid.  It shows the first panel's colours, so give every
        panel the same ``scalars`` and ``clim``.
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
    with quiet_vtk():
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
        try:
            _draw_all(plotter, panels, cols, scale, colorbar=colorbar, single=single, strip=strip)
            if filename is not None:
                plotter.screenshot(str(filename))
        except Exception:
            plotter.close()  # free the render window; the caller gets the error only
            raise
        if filename is not None:
            plotter.close()
    return plotter


def _draw_all(plotter, panels, cols, scale, *, colorbar, single, strip) -> None:
    plotter.set_background(BACKGROUND)
    first = None
    for k, panel in enumerate(panels):
        plotter.subplot(k // cols, k % cols)
        actor = draw_panel(plotter, panel, scale, colorbar and single)
        first = first or (actor, panel)
    if colorbar and first is not None:
        if strip:
            plotter.subplot(plotter.shape[0] - 1, 0)  # the merged bottom row
        add_colorbar(plotter, first[0], first[1], scale, strip=strip)


# ---------------------------------------------------------------------------
# The three user-level pictures


def plot_mesh(
    mesh,
    scalars: str = names.MIN_ANGLE,
    *,
    curve=None,
    markers: Sequence[Markers] = (),
    title: str = "",
    clim: tuple[float, float] | None = None,
    bounds: tuple[float, float, float, float] | None = None,
    colorbar: bool = True,
    window_size: tuple[int, int] = PANEL_SIZE,
    filename: str | Path | None = None,
    off_screen: bool | None = None,
) -> pv.Plotter:
    """One mesh coloured by a point or cell array, edges thin, the curve thick on top.

    Parameters
    ----------
    mesh : pyvista.DataSet, InsertionResult or dict
        The mesh (see :func:`to_grid`).  For an ``InsertionResult`` without an
        explicit ``curve`` its inserted curve edges are drawn.
    scalars : str, default: "MinAngle"
        A cell or point array of the mesh.  ``MinAngle`` on the fixed range
        ``clim``; the categorical arrays as categories with a legend:
        ``CellStatus`` (unchanged, new or modified), ``PointStatus`` (dots:
        unchanged, moved, on curve, refinement) and ``Region`` (one colour per
        id); any other array continuous.
    curve : array_like, list of arrays, pyvista.PolyData or InsertionResult, optional
        Polyline(s) drawn thick on top of the mesh: the control points, or the
        ``InsertionResult`` of ``insert_curve(..., return_result=True)`` for
        the inserted curve edges.
    markers : sequence of Markers, optional
        Points drawn as outlined dots.
    title : str, optional
        Text at the top.
    clim : (float, float), optional
        Colour range of a continuous array; default 20-60 degrees for
        ``MinAngle``, the data range for others.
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

    Raises
    ------
    KeyError
        When the mesh has no point or cell array ``scalars`` (the message lists those it has).

    See Also
    --------
    plot_stages, compare, render, quality_report

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> from pvcurveinsert.plotting import plot_mesh
    >>> mesh = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]])
    >>> plot_mesh(out, curve=[[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]],
    ...           title="inserted", filename="out.png")  # doctest: +SKIP
    >>> plot_mesh(out, "PointStatus", filename="status.png")  # doctest: +SKIP
    """
    grid = to_grid(mesh)
    lines = _polylines(curve)
    if not lines and isinstance(mesh, InsertionResult):
        lines = edge_lines(mesh.points, mesh.curve_edges)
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
        (the result of ``insert_curve(..., return_result=True)`` has no stages).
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
    clim: tuple[float, float] | None = None,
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
    scalars : str, default: "MinAngle"
        The point or cell array that colours both panels (see :func:`plot_mesh`).
    clim : (float, float), optional
        Colour range of a continuous array (default 20-60 degrees for ``MinAngle``).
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
            lines = edge_lines(mesh.points, mesh.curve_edges)
        panels.append(Panel(to_grid(mesh), title, scalars=scalars, curves=lines, clim=clim))
    return render(
        panels,
        shape=(1, 2),
        panel_size=panel_size or PANEL_SIZE,
        filename=filename,
        off_screen=off_screen,
    )


# ---------------------------------------------------------------------------
# Quality report

REPORT_BEFORE_COLOR = "#969696"
REPORT_AFTER_COLOR = STATUS_COLORS[1]


def band_min_angles(before, after) -> tuple[np.ndarray, np.ndarray]:
    """Smallest angles of the input cells the insertion replaced, and of the cells replacing them.

    Parameters
    ----------
    before : pyvista.DataSet or dict
        The input mesh (see :func:`to_grid`).
    after : pyvista.DataSet or InsertionResult
        The result of the insertion into ``before``, with its ``CellStatus``
        and ``OriginalCellId`` arrays.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Degrees: the replaced input cells' (every input cell that is not kept
        unchanged), and the new or modified output cells'.

    Raises
    ------
    KeyError
        When ``after`` lacks ``CellStatus`` or ``OriginalCellId``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> mesh = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]])
    >>> old, new = band_min_angles(mesh, out)
    >>> len(old) > 0 and len(new) > 0, float(new.min()) > 25.0
    (True, True)
    """
    grid_before, grid_after = to_grid(before), to_grid(after)
    for key in (names.CELL_STATUS, names.ORIGINAL_CELL_ID):
        if key not in grid_after.cell_data:
            msg = f"'after' has no cell array {key!r}: give the result of insert_curve"
            raise KeyError(msg)
    status = np.asarray(grid_after.cell_data[names.CELL_STATUS])
    kept = np.asarray(grid_after.cell_data[names.ORIGINAL_CELL_ID])[status == names.CELL_UNCHANGED]
    replaced = np.ones(grid_before.n_cells, dtype=bool)
    replaced[kept[(kept >= 0) & (kept < grid_before.n_cells)]] = False
    old = np.asarray(grid_before.cell_data[names.MIN_ANGLE], dtype=np.float64)[replaced]
    new = np.asarray(grid_after.cell_data[names.MIN_ANGLE], dtype=np.float64)
    return old, new[status != names.CELL_UNCHANGED]


def quality_report(
    before,
    after,
    *,
    curve=None,
    min_angle: float | None = 25.65,
    title: str | None = None,
    bin_width: float = 2.5,
    filename: str | Path | None = None,
):
    """The band's minimum angles before and after the insertion, as a figure (matplotlib).

    Left, the histograms of the smallest angle of the input cells the
    insertion replaced (grey) and of the cells that replaced them (orange);
    right, the same as cumulative fractions, which shows at a glance how many
    cells lie below a quality threshold.  The dashed line is the refinement
    target ``min_angle``.  Cells outside the band are the input's, bit for bit,
    and are left out.

    Parameters
    ----------
    before : pyvista.DataSet or dict
        The input mesh.
    after : pyvista.DataSet or InsertionResult
        The result of inserting into ``before`` (see :func:`band_min_angles`).
    curve : optional
        Unused by the plot; accepted so that callers can pass what they pass
        to :func:`plot_mesh`.
    min_angle : float or None, default: 25.65
        The refinement target to mark, degrees; None for no mark.
    title : str, optional
        Default: a summary of the two minimum angles.
    bin_width : float, default: 2.5
        Histogram bin width, degrees.
    filename : str or Path, optional
        Write the figure to this file (PNG at 150 dpi).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ImportError
        When matplotlib is not installed.

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> from pvcurveinsert.plotting import quality_report
    >>> mesh = pv.Plane(i_resolution=8, j_resolution=8).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]])
    >>> fig = quality_report(mesh, out, filename="report.png")  # doctest: +SKIP
    """
    del curve  # see the docstring
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:
        msg = "the quality report needs matplotlib: pip install matplotlib"
        raise ImportError(msg) from exc
    old, new = band_min_angles(before, after)
    top = max(60.0, float(np.max(np.concatenate([old, new, [0.0]]))))
    bins = np.arange(0.0, top + bin_width, bin_width)
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    hist, cumulative = fig.subplots(1, 2)
    series = (
        (old, REPORT_BEFORE_COLOR, "replaced input cells"),
        (new, REPORT_AFTER_COLOR, "new or modified cells"),
    )
    for values, color, label in series:
        text = f"{label} ({len(values)}, min {_min_text(values)})"
        hist.hist(values, bins=bins, color=color, alpha=0.55, label=text, edgecolor=color)
        if len(values):
            xs = np.sort(values)
            ys = np.arange(1, len(xs) + 1) / len(xs)
            cumulative.step(np.r_[0.0, xs], np.r_[0.0, ys], where="post", color=color, lw=2)
    for axes in (hist, cumulative):
        if min_angle is not None:
            axes.axvline(min_angle, color="black", ls="--", lw=1)
        axes.set_xlim(0.0, top)
        axes.set_xlabel("smallest angle of the cell (degrees)")
        axes.grid(alpha=0.3)
    if min_angle is not None:
        hist.plot([], [], color="black", ls="--", lw=1, label=f"target {min_angle:g}\u00b0")
    hist.set_ylabel("cells")
    hist.legend(loc="upper left", fontsize=9)
    cumulative.set_ylabel("fraction of cells below")
    cumulative.set_ylim(0.0, 1.02)
    fig.suptitle(
        title or f"cells near the curve: min angle {_min_text(old)} before, {_min_text(new)} after"
    )
    if filename is not None:
        fig.savefig(filename, dpi=150)
    return fig


def _min_text(values: np.ndarray) -> str:
    return f"{float(np.min(values)):.2f}\u00b0" if len(values) else "-"
