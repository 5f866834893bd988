"""How one panel is drawn: framing, cells, curves, markers and the colour bar (PyVista).

:mod:`pvcurveinsert.plotting` decides *what* to show (meshes, stages,
comparisons); this module decides *how*: a planar mesh seen straight down the
z axis with parallel projection, framed tightly between the title and the
colour bar, cells coloured by a cell array, edges thin (lighter, then hidden,
as cells shrink on screen), curves thick on top and points as outlined dots
sized in pixels.  Everything lies in the plane z = 0; later layers are lifted
a little so that they win the depth test.

Examples
--------
>>> p = Panel(mesh=None, title="a", curves=[[[0, 0], [1, 1]]])
>>> p.scalars, p.curve_width
('MinAngle', 5.0)
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
import pyvista as pv

from .categories import CATEGORIES, REGION, STATUS_COLORS, region_categories  # noqa: F401 (re-exported)
from .core import names

DEFAULT_CLIM = (20.0, 60.0)
"""MinAngle range of the colour bar, degrees: the same for every panel."""
DEFAULT_CMAP = "viridis"
"""A perceptually uniform colour map (dark = poor cells, yellow = equilateral)."""
PANEL_SIZE = (800, 800)
"""Pixels of a single-panel picture."""

CURVE_COLOR = "#e41a1c"
EDGE_COLOR = "#303030"
LIGHT_EDGE_COLOR = "#8c8c8c"  # for cells only a few pixels wide
OUTLINE_COLOR = "white"
BACKGROUND = "white"
REMOVED_COLOR = "#ff00ff"
MARKER_COLORS = ("#ffffff", "#000000", REMOVED_COLOR)
PLAIN_CELL_COLOR = "#f2f2f2"  # cells under a point array drawn as dots

_MAX_LEGEND = 6  # legend entries shown; more regions are summarised

# Heights above the mesh plane: later layers must win the depth test.
_Z_CURVE = 0.01
_Z_MARKERS = 0.02

# Fractions of the viewport kept free for the title (top) and colour bar (bottom).
_TITLE_FRACTION = 0.085
_MARGIN_FRACTION = 0.02
_BAR_FRACTION = 0.13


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
        Point or cell array that colours the mesh.  ``MinAngle`` on the fixed
        range ``clim``; the categorical arrays (``CellStatus``,
        ``PointStatus``, ``Region``, see :func:`categories`) one colour per
        category with a legend (point categories as dots on plain cells); any
        other array continuous, on ``clim`` or its own range.
    curves : list of (k, 2) arrays
        Polylines drawn thick on top of the mesh.
    thin_curves : list of (k, 2) arrays
        Polylines drawn thin and translucent (a curve not yet in the mesh).
    outlines : list of (k, 2) arrays
        Polylines drawn in ``outline_color`` over the cells (say, the border
        of the region that changed, see :func:`changed_region_outline`, or
        the frame of a zoom).
    outline_color : str
        Colour of the outlines, default white.
    markers : list of Markers
        Point sets drawn on top of everything, in order.
    bounds : (xmin, xmax, ymin, ymax), optional
        Region to show (a zoom): the mesh and curves are clipped to it.
        Default the whole mesh.
    clim : (float, float), optional
        Colour range of a continuous array; default 20-60 degrees for
        ``MinAngle``, the data range otherwise.
    curve_width : float
        Width of ``curves`` in pixels at the default panel size.
    """

    mesh: pv.DataSet
    title: str = ""
    scalars: str = names.MIN_ANGLE
    curves: list = field(default_factory=list)
    thin_curves: list = field(default_factory=list)
    outlines: list = field(default_factory=list)
    outline_color: str = OUTLINE_COLOR
    markers: list = field(default_factory=list)
    bounds: tuple | None = None
    clim: tuple | None = None
    curve_width: float = 5.0


def categories(name: str, values=None) -> tuple[tuple[int, str, str], ...] | None:
    """``(value, label, colour)`` of each category of array ``name``, or None if continuous.

    ``CellStatus`` and ``PointStatus`` have fixed categories; ``Region`` one
    per id present in ``values``.

    Examples
    --------
    >>> [label for _, label, _ in categories("PointStatus")]
    ['unchanged', 'moved', 'on curve', 'refinement']
    >>> categories("Region", [4, 2, 4])
    ((2, 'region 2', '#8dd3c7'), (4, 'region 4', '#fdb462'))
    >>> categories("MinAngle") is None
    True
    """
    if name in CATEGORIES:
        return CATEGORIES[name]
    if name == REGION:
        ids = np.unique(np.asarray(values if values is not None else [], dtype=np.int64))
        return region_categories(ids.tolist())
    return None


def association(mesh: pv.DataSet, name: str) -> str:
    """``"cell"`` or ``"point"``: where ``mesh`` holds array ``name`` (cells first).

    Raises
    ------
    KeyError
        Naming the arrays the mesh has.
    """
    if name in mesh.cell_data:
        return "cell"
    if name in mesh.point_data:
        return "point"
    have = ", ".join([*mesh.cell_data.keys(), *mesh.point_data.keys()]) or "none"
    msg = f"the mesh has no point or cell array {name!r} to colour by (it has: {have})"
    raise KeyError(msg)


def panel_categories(panel: Panel):
    """The categories the panel's mesh is coloured by (see :func:`categories`), or None."""
    where = association(panel.mesh, panel.scalars)
    data = panel.mesh.cell_data if where == "cell" else panel.mesh.point_data
    return categories(panel.scalars, data[panel.scalars])


def panel_clim(panel: Panel) -> tuple[float, float]:
    """The colour range of a continuous array: ``clim``, else MinAngle's or the data's."""
    if panel.clim is not None:
        return tuple(panel.clim)
    if panel.scalars == names.MIN_ANGLE:
        return DEFAULT_CLIM
    where = association(panel.mesh, panel.scalars)
    data = panel.mesh.cell_data if where == "cell" else panel.mesh.point_data
    values = np.asarray(data[panel.scalars], dtype=np.float64)
    if values.size == 0:
        return (0.0, 1.0)
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    return (low, high) if high > low else (low - 0.5, high + 0.5)


# ---------------------------------------------------------------------------
# Drawing


@contextlib.contextmanager
def quiet_vtk() -> Iterator[None]:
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


def _clip(data: pv.DataSet, bounds) -> pv.DataSet:
    """The part of ``data`` inside the zoom box (cells cut at its sides)."""
    x0, x1, y0, y1 = bounds
    return data.clip_box((x0, x1, y0, y1, -1.0, 1.0), invert=False)


def draw_panel(plotter: pv.Plotter, panel: Panel, scale: float, colorbar: bool):
    """Draw ``panel`` into the plotter's active renderer; return the mesh actor."""
    where = association(panel.mesh, panel.scalars)
    cats = panel_categories(panel)
    pixel = _frame(plotter, panel, colorbar)
    mesh = panel.mesh if panel.bounds is None else _clip(panel.mesh, panel.bounds)
    style = {"show_scalar_bar": False, "lighting": False, **_edge_style(mesh, pixel, scale)}
    dots = []
    if cats is not None and where == "point":
        # A point category is a property of a vertex: a dot, not a blend across cells.
        actor = plotter.add_mesh(mesh, color=PLAIN_CELL_COLOR, **style)
        values = np.asarray(panel.mesh.point_data[panel.scalars])
        inside = _inside(np.asarray(panel.mesh.points), panel.bounds)
        for value, _, color in cats:
            chosen = (values == value) & inside
            size = 6.0 if value == names.UNCHANGED else 11.0
            if chosen.any():
                dots.append(Markers(np.asarray(panel.mesh.points)[chosen], color, size))
    elif cats is not None:
        mesh = mesh.copy(deep=False)
        values = np.asarray(mesh.cell_data[panel.scalars])
        index = np.full(len(values), -1.0)
        for k, (value, _, _) in enumerate(cats):
            index[values == value] = k
        mesh.cell_data["_category"] = index
        actor = plotter.add_mesh(
            mesh,
            scalars="_category",
            preference="cell",
            cmap=[color for _, _, color in cats],
            clim=(-0.5, len(cats) - 0.5),
            n_colors=len(cats),
            **style,
        )
    else:
        actor = plotter.add_mesh(
            mesh,
            scalars=panel.scalars,
            preference=where,
            cmap=DEFAULT_CMAP,
            clim=panel_clim(panel),
            **style,
        )
    layers = (
        (panel.outlines, panel.outline_color, 3.0, 1.0, 0.5 * _Z_CURVE),
        (panel.thin_curves, CURVE_COLOR, 2.5, 0.8, _Z_CURVE),
        (panel.curves, CURVE_COLOR, panel.curve_width, 1.0, _Z_CURVE),
    )
    for lines, color, width, opacity, z in layers:
        if not lines:
            continue
        poly = _lines_polydata(lines, z)
        if panel.bounds is not None:
            poly = _clip(poly, panel.bounds)
        if poly.n_points:
            plotter.add_mesh(
                poly, color=color, line_width=width * scale, opacity=opacity, lighting=False
            )
    for k, m in enumerate([*dots, *panel.markers]):
        _draw_markers(plotter, m, pixel * scale, _Z_MARKERS + 0.002 * k)
    if panel.title:
        plotter.add_text(
            panel.title, position="upper_edge", font_size=int(round(13 * scale)), color="black"
        )
    return actor


def _inside(points: np.ndarray, bounds) -> np.ndarray:
    """Which points lie in the zoom box (all without one)."""
    if bounds is None:
        return np.ones(len(points), dtype=bool)
    x0, x1, y0, y1 = bounds
    x, y = points[:, 0], points[:, 1]
    return (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)


def _edge_style(mesh: pv.DataSet, pixel: float, scale: float) -> dict:
    """Dark edges on cells big on screen; lighter ones, then none, as cells shrink.

    ``pixel`` is the world size of one pixel; the typical cell spans
    sqrt(2 * mean area) / pixel pixels.
    """
    if mesh.n_cells == 0:
        return {"show_edges": False}
    area = np.asarray(mesh.compute_cell_sizes(length=False, volume=False).cell_data["Area"])
    cell_pixels = float(np.sqrt(2.0 * np.mean(np.abs(area)))) / pixel
    if cell_pixels < 4.0:
        return {"show_edges": False}
    color = EDGE_COLOR if cell_pixels >= 14.0 else LIGHT_EDGE_COLOR
    return {"show_edges": True, "edge_color": color, "line_width": max(1.0, 0.8 * scale)}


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


def add_colorbar(plotter: pv.Plotter, actor, panel: Panel, scale: float, *, strip: bool) -> None:
    """The shared colour bar (or legend) in the active renderer: a panel or a bottom strip."""
    # Normalised viewport box of the bar: the whole strip, or the panel's bottom band.
    y, h = (0.25, 0.5) if strip else (0.03, 0.07)
    font = int(round((20 if not strip else 24) * scale))
    cats = panel_categories(panel)
    if cats is not None:
        _legend(plotter, [(label, color) for _, label, color in cats], y, h, font)
        return
    title = "min angle" if panel.scalars == names.MIN_ANGLE else panel.scalars
    plotter.add_text(
        title,
        position=(0.04 if not strip else 0.1, y),
        viewport=True,
        font_size=int(round(0.6 * font)),
        color="black",
    )
    plotter.add_scalar_bar(
        "",
        mapper=actor.mapper,
        n_labels=5,
        fmt="%.0f\u00b0" if panel.scalars == names.MIN_ANGLE else "%.3g",
        vertical=False,
        color="black",
        label_font_size=font,
        unconstrained_font_size=True,
        position_x=0.25,
        position_y=y,
        width=0.68,
        height=h,
    )


def _legend(plotter: pv.Plotter, entries, y: float, h: float, font: int) -> None:
    """Outlined colour swatches with their labels, in one row: a categorical array's legend."""
    if len(entries) > _MAX_LEGEND:
        hidden = len(entries) - (_MAX_LEGEND - 1)
        entries = [*entries[: _MAX_LEGEND - 1], (f"+{hidden} more", "#ffffff")]
    width, height = _viewport_pixels(plotter)
    side = 0.8 * h * height  # square swatches, in pixels
    step = 0.92 / len(entries)
    # The labels must fit beside their swatch: a 0.6 * font character is ~1/57 of the width.
    room = step - side / width - 0.025
    longest = max(len(label) for label, _ in entries)
    size = int(round(min(0.6, 0.6 * room * 57.0 / longest) * font))
    for k, (label, color) in enumerate(entries):
        x = 0.05 + k * step
        pad = 1.5 / width, 1.5 / height
        w = side / width
        _swatch(plotter, (x - pad[0], y - pad[1], w + 2 * pad[0], h + 2 * pad[1]), "black")
        _swatch(plotter, (x, y, w, h), color)
        plotter.add_text(
            label,
            position=(x + w + 0.01, y),
            viewport=True,
            font_size=size,
            color="black",
        )


def _swatch(plotter: pv.Plotter, box: tuple, color: str) -> None:
    """A filled rectangle ``(x, y, w, h)`` in normalised viewport coordinates."""
    from vtkmodules.vtkRenderingCore import vtkActor2D, vtkCoordinate, vtkPolyDataMapper2D

    x, y, w, h = box
    corners = np.array([[x, y, 0.0], [x + w, y, 0.0], [x + w, y + h, 0.0], [x, y + h, 0.0]])
    coordinate = vtkCoordinate()
    coordinate.SetCoordinateSystemToNormalizedViewport()
    mapper = vtkPolyDataMapper2D()
    mapper.SetInputData(pv.PolyData(corners, faces=[4, 0, 1, 2, 3]))
    mapper.SetTransformCoordinate(coordinate)
    actor = vtkActor2D()
    actor.SetMapper(mapper)
    actor.GetProperty().SetColor(pv.Color(color).float_rgb)
    plotter.add_actor(actor, reset_camera=False)
