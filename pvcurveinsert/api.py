"""The PyVista front door: :func:`insert_curve`."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pyvista as pv

from .core.options import Options
from .core.pipeline import run
from .core.result import InsertionResult
from .progress import ProgressBar
from .vtkio import curves_from_polydata, mesh_to_arrays, result_to_vtk


def insert_curve(
    mesh: pv.DataSet,
    curve,
    *,
    kind: str = "spline",
    closed: bool | None = None,
    length_scale_factor: float = 1.0,
    removal_factor: float = 0.5,
    equidistribution: str = "gauss-seidel",
    equidistribution_tolerance: float = 0.01,
    max_sweeps: int = 10_000,
    smooth: bool = True,
    refine: bool = True,
    min_angle: float = 25.65,
    cell_data_transfer: str = "conservative",
    progress_bar: bool = False,
    return_result: bool = False,
):
    """Insert a curve into a planar triangle mesh as a chain of edges.

    Only the cells near the curve change; the rest of the mesh, its points,
    cells and data, is copied bit for bit.  The input is never modified.

    Parameters
    ----------
    mesh : pyvista.UnstructuredGrid or pyvista.PolyData (or the raw VTK types)
        Triangles in one plane z = const, with any point and cell data.
    curve : array_like or pyvista.PolyData
        ``(n, 2)`` or ``(n, 3)`` control points, a list of such arrays (one
        per curve), or a polyline dataset (one curve per line cell).
    kind : {"spline", "polyline"}, default: "spline"
        ``"spline"`` interpolates a parametric cubic spline through the control
        points; ``"polyline"`` keeps every control point as a corner vertex.
    closed : bool, optional
        Default: closed exactly when the first and last points coincide.
    length_scale_factor : float, default: 1.0
        Multiplies the length scale of eq. (1) (the target spacing on the curve).
    removal_factor : float, default: 0.5
        Vertices closer to the curve than this times the length scale go.
    equidistribution : {"gauss-seidel", "exact"}, default: "gauss-seidel"
        The paper's iteration of eq. (4), or an exact equidistribution.
    equidistribution_tolerance : float, default: 0.01
        Stop Gauss–Seidel when the total relative movement is below this.
    max_sweeps : int, default: 10000
        Cap on the Gauss–Seidel sweeps.
    smooth : bool, default: True
        Optimisation-based smoothing of the vertices next to the curve.
    refine : bool, default: True
        Local circumcentre refinement of cells below ``min_angle``.
    min_angle : float, default: 25.65
        Quality target of the refinement, degrees.
    cell_data_transfer : {"conservative", "parent"}, default: "conservative"
        Cell data of the new cells: ``"conservative"`` intersects them exactly
        with the input cells, float arrays get the area-weighted mean (the sum
        of value times area is kept), other arrays the value of the largest
        overlap (always on the cell's own side of the curve); ``"parent"``
        copies the input cell under the centroid (see docs/data.md).
    progress_bar : bool, default: False
        Show a progress bar on stderr.
    return_result : bool, default: False
        Also return the engine's :class:`~pvcurveinsert.core.result.InsertionResult`.

    Returns
    -------
    pyvista.UnstructuredGrid or pyvista.PolyData
        Same type as the input.  Point arrays ``LengthScale``, ``PointStatus``,
        ``OriginalPointId``; cell arrays ``MinAngle``, ``CellStatus``,
        ``OriginalCellId``, ``Region``; the input's own arrays; statistics
        and the curve edges (``CurveEdges``) in field data.

    Raises
    ------
    InvalidMeshError, InvalidCurveError, InvalidOptionError, CurveInsertError
        With a message that names what is wrong.

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.5, 0.05], [0.0, -0.1], [0.5, 0.05]])
    >>> int(out.field_data["Inserted"][0]) > 5
    True
    """
    options = Options(
        kind=kind,
        closed=closed,
        length_scale_factor=length_scale_factor,
        removal_factor=removal_factor,
        equidistribution=equidistribution,
        equidistribution_tolerance=equidistribution_tolerance,
        max_sweeps=max_sweeps,
        smooth=smooth,
        refine=refine,
        min_angle=min_angle,
        cell_data_transfer=cell_data_transfer,
    )
    curves = _curves(curve)
    points, triangles, point_data, cell_data = mesh_to_arrays(mesh)
    with ProgressBar(enabled=progress_bar) as bar:
        result = run(
            points,
            triangles,
            curves,
            options,
            point_data=point_data,
            cell_data=cell_data,
            progress=bar,
        )
    # Conversion costs matter on large meshes: the output shares the result's
    # arrays instead of copying them (deep=False), and the annotated input and
    # the curve polyline of the VTK filter's other ports are not built.
    wrapped = pv.wrap(result_to_vtk(result, mesh, deep=False))
    _restore_bools(mesh, wrapped)
    return (wrapped, result) if return_result else wrapped


def _restore_bools(mesh, out) -> None:
    """PyVista keeps bool arrays in VTK as uint8 and remembers them by name on the
    Python object: the output, a new object, is told again (values 0/1 as they were)."""
    if not isinstance(mesh, pv.DataSet):
        return
    for source, target in ((mesh.point_data, out.point_data), (mesh.cell_data, out.cell_data)):
        for name in source.keys():
            if name in target.keys() and source[name].dtype == np.bool_:
                target[name] = np.asarray(target[name]).astype(bool)


def _curves(curve) -> list[np.ndarray]:
    if hasattr(curve, "IsA") and curve.IsA("vtkPolyData"):
        return curves_from_polydata(curve)
    if isinstance(curve, (list, tuple)) and curve and np.ndim(curve[0]) == 2:
        return [np.asarray(c, dtype=np.float64) for c in curve]
    return [np.asarray(curve, dtype=np.float64)]


def annotated_input(mesh: pv.DataSet, result: InsertionResult) -> pv.DataSet:
    """The input mesh with ``LengthScale``, ``Removed`` and ``MinAngle`` arrays."""
    from .vtkio import annotated_input as _annotated

    return pv.wrap(_annotated(mesh, result))


def curve_polydata(result: InsertionResult) -> pv.PolyData:
    """The inserted curves as a polyline with their arrays."""
    from .vtkio import curve_to_polydata

    return pv.wrap(curve_to_polydata(result))


class CurveInsertAccessor:
    """``mesh.curveinsert``: :func:`insert_curve` as a method of PyVista meshes.

    Registered on :class:`pyvista.DataSet` when :mod:`pvcurveinsert` is imported
    after PyVista, or when this module is imported (PyVista >= 0.48).

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert.api
    >>> mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    >>> out = mesh.curveinsert.insert([[-0.5, 0.05], [0.0, -0.1], [0.5, 0.05]])
    >>> out.n_points > mesh.n_points - 10
    True
    """

    def __init__(self, mesh: pv.DataSet) -> None:
        self._mesh = mesh

    def insert(self, curve, **options):
        """Same as ``insert_curve(mesh, curve, **options)``."""
        return insert_curve(self._mesh, curve, **options)


if hasattr(pv, "register_dataset_accessor"):
    pv.register_dataset_accessor("curveinsert", pv.DataSet)(CurveInsertAccessor)


__all__: Sequence[str] = [
    "insert_curve",
    "annotated_input",
    "curve_polydata",
    "CurveInsertAccessor",
]
