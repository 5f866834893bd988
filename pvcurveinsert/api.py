"""The PyVista front door: :func:`insert_curve`."""

from __future__ import annotations

import inspect
from collections.abc import Sequence

import numpy as np
import pyvista as pv

from .core.options import OPTIONS, Options, numpydoc_parameters
from .core.pipeline import run
from .core.result import InsertionResult
from .progress import ProgressBar
from .vtkio import (
    crack_record,
    curve_arrays,
    interface_record,
    mesh_to_arrays,
    result_to_vtk,
    with_curve_kinds,
)

# Where insert_curve's docstring lists the options, made from the schema.
_OPTIONS_MARK = "    (the options: filled in from pvcurveinsert.core.options.OPTIONS on import)\n"


def insert_curve(
    mesh: pv.DataSet,
    curve,
    *,
    constraints=None,
    kind: str | Sequence[str] = "spline",
    closed: bool | None | Sequence[bool | None] = None,
    length_scale_factor: float = 1.0,
    max_chord_error: float = 0.0,
    removal_factor: float = 0.5,
    equidistribution: str = "gauss-seidel",
    equidistribution_tolerance: float = 0.01,
    max_sweeps: int = 10_000,
    smooth: bool = True,
    refine: bool = True,
    min_angle: float = 25.65,
    max_refinement_points: int = 100_000,
    cell_data_transfer: str = "conservative",
    crack: bool = False,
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
        per curve), or a polyline dataset (one curve per line cell).  Given z,
        a curve must be planar; one off the mesh's plane is projected onto it
        (with a ``CurveOffPlaneWarning`` that gives the distance).
    constraints : array_like or pyvista.PolyData, optional
        Interfaces to keep: polylines (the same forms as ``curve``: port 2
        of an earlier run, or edges from another mesher) whose segments are
        edges of the mesh, matched by exact coordinates.  They are never
        flipped, their points never removed or moved, and the output's
        ``CurveEdges`` records them.  The interfaces an earlier run recorded
        in the mesh's field data ``CurveEdges`` are kept without this.
    (the options: filled in from pvcurveinsert.core.options.OPTIONS on import)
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
        With a message that names what is wrong (the first three are also
        ``ValueError``): for example a mesh that is not a dataset, a curve of
        strings, complex numbers, NaN or ragged points, a non-planar curve.

    Warns
    -----
    QualityWarning, CurveClippedWarning, CurveOffPlaneWarning
        A quality target missed, part of the curve outside the mesh dropped,
        the curve projected onto the mesh's plane.

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvcurveinsert
    >>> mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.5, 0.05], [0.0, -0.1], [0.5, 0.05]])
    >>> int(out.field_data["Inserted"][0]) > 5
    True
    """
    given = locals()  # the keywords are the schema's (tests/test_options.py checks them)
    options = Options(**{spec.name: given[spec.name] for spec in OPTIONS})
    options = with_curve_kinds(options, curve)  # a polyline's CurveKind cell array
    curves = curve_arrays(curve)
    kept = curve_arrays(constraints) if constraints is not None else None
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
            interfaces=interface_record(mesh),
            constraints=kept,
            cracks=crack_record(mesh),
        )
    # Conversion costs matter on large meshes: the output shares the result's
    # arrays instead of copying them (deep=False), and the annotated input and
    # the curve polyline of the VTK filter's other ports are not built.
    wrapped = pv.wrap(result_to_vtk(result, mesh, deep=False))
    _restore_bools(mesh, wrapped)
    return (wrapped, result) if return_result else wrapped


if insert_curve.__doc__:  # None under python -OO
    insert_curve.__doc__ = insert_curve.__doc__.replace(_OPTIONS_MARK, numpydoc_parameters() + "\n")


def _restore_bools(mesh, out) -> None:
    """PyVista keeps bool arrays in VTK as uint8 and remembers them by name on the
    Python object: the output, a new object, is told again (values 0/1 as they were)."""
    if not isinstance(mesh, pv.DataSet):
        return
    for source, target in ((mesh.point_data, out.point_data), (mesh.cell_data, out.cell_data)):
        for name in source.keys():
            if name in target.keys() and source[name].dtype == np.bool_:
                target[name] = np.asarray(target[name]).astype(bool)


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

    ``mesh.curveinsert.insert(curve, **options)`` is
    ``insert_curve(mesh, curve, **options)``.  PyVista versions that read the
    ``pyvista.accessors`` entry points (``register_dataset_accessor``, 0.48
    and later) find it whatever the import order, even before
    :mod:`pvcurveinsert` is imported; older ones get it when
    :mod:`pvcurveinsert.api` is imported (or :mod:`pvcurveinsert` after
    PyVista).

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
        return insert_curve(self._mesh, curve, **options)

    insert.__doc__ = (
        "``mesh.curveinsert.insert(curve, **options)`` is ``insert_curve(mesh, curve, "
        "**options)``:\n\n    " + (insert_curve.__doc__ or "").strip()
    )
    insert.__signature__ = inspect.signature(insert_curve).replace(
        parameters=[
            inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD),
            *list(inspect.signature(insert_curve).parameters.values())[1:],
        ]
    )


def _register_accessor() -> None:
    """Attach ``curveinsert`` to PyVista's datasets (registering the same class twice is a no-op).

    Only ``vars()`` looks at the class: ``getattr`` on a PyVista class would
    ask PyVista to resolve the pending entry point, that is to import this
    module again while it is being imported.
    """
    if hasattr(pv, "register_dataset_accessor"):
        pv.register_dataset_accessor("curveinsert", pv.DataSet)(CurveInsertAccessor)
    elif "curveinsert" not in vars(pv.DataSet):
        # Older PyVista: a plain property does the same.
        pv.DataSet.curveinsert = property(CurveInsertAccessor, doc=CurveInsertAccessor.__doc__)


_register_accessor()


__all__: Sequence[str] = [
    "insert_curve",
    "annotated_input",
    "curve_polydata",
    "CurveInsertAccessor",
]
