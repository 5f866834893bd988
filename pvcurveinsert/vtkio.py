"""Conversion between VTK datasets and the engine's numpy arrays.

Only ``vtkmodules.*`` and the core are imported, and only API that VTK 9.2 already
has, so this module runs unchanged in pip's VTK and in ParaView 5.11's Python.
Input arrays are read zero-copy (read-only numpy views of the VTK buffers);
output arrays are deep copies, so a VTK object never depends on the lifetime
of a numpy array -- except with ``deep=False`` (the PyVista front door), where
the VTK arrays share the result's numpy buffers (VTK keeps a reference to each
buffer): on a million cells that saves ~170 MB of copies.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Sequence

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonCore import VTK_FLOAT, vtkObjectBase, vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import (
    VTK_TRIANGLE,
    vtkCellArray,
    vtkDataSet,
    vtkFieldData,
    vtkPolyData,
    vtkUnstructuredGrid,
)

from .core import names
from .core.curveinput import as_curve_list
from .core.errors import DataWarning, InvalidCurveError, InvalidMeshError, InvalidOptionError
from .core.options import KINDS, Options
from .core.pipeline import run
from .core.result import InsertionResult

# Names of the VTK cell-type constants, for error messages ("cell 4 is a VTK_QUAD").
_CELL_TYPE_NAMES = (
    "VTK_EMPTY_CELL",
    "VTK_VERTEX",
    "VTK_POLY_VERTEX",
    "VTK_LINE",
    "VTK_POLY_LINE",
    "VTK_TRIANGLE",
    "VTK_TRIANGLE_STRIP",
    "VTK_POLYGON",
    "VTK_PIXEL",
    "VTK_QUAD",
    "VTK_TETRA",
    "VTK_VOXEL",
    "VTK_HEXAHEDRON",
    "VTK_WEDGE",
    "VTK_PYRAMID",
    "VTK_QUADRATIC_EDGE",
    "VTK_QUADRATIC_TRIANGLE",
    "VTK_QUADRATIC_QUAD",
    "VTK_BIQUADRATIC_TRIANGLE",
    "VTK_BIQUADRATIC_QUAD",
    "VTK_QUADRATIC_TETRA",
    "VTK_POLYHEDRON",
)


def cell_type_name(cell_type: int) -> str:
    """Return the VTK constant name of a cell type.

    Examples
    --------
    >>> cell_type_name(9)
    'VTK_QUAD'
    """
    from vtkmodules import vtkCommonDataModel as dm

    for name in _CELL_TYPE_NAMES:
        if getattr(dm, name, None) == cell_type:
            return name
    return f"VTK cell type {cell_type}"


# --------------------------------------------------------------------------- VTK -> numpy


def _readonly(array: np.ndarray) -> np.ndarray:
    # A view of a VTK buffer: the engine must never write into the caller's data.
    view = array.view()
    view.flags.writeable = False
    return view


def points_to_numpy(dataset: vtkDataSet) -> np.ndarray:
    """The points of ``dataset`` as an (n, 3) float64 array (a read-only view if possible).

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> plane = vtkPlaneSource(); _ = plane.Update()  # VTK >= 9.4 returns a flag
    >>> points_to_numpy(plane.GetOutput()).shape
    (4, 3)
    """
    vtk_points = dataset.GetPoints()
    if vtk_points is None or vtk_points.GetNumberOfPoints() == 0:
        return np.zeros((0, 3))
    coords = vtk_to_numpy(vtk_points.GetData())
    if coords.dtype != np.float64:
        return coords.astype(np.float64)
    return _readonly(coords)


def _numeric_arrays(attributes, skip: Sequence[str] = ()) -> dict[str, np.ndarray]:
    """Named arrays of a vtkPointData/vtkCellData as numpy arrays: numeric ones
    as read-only views, string arrays (one component) as numpy ``str`` arrays.

    Names in ``skip`` (arrays the engine writes itself) are left out silently;
    an array the engine cannot carry (unnamed, a bit array, a multi-component
    string array, any other kind) is left out with a :class:`DataWarning`
    naming it.
    """
    out = {}
    for i in range(attributes.GetNumberOfArrays()):
        array = attributes.GetAbstractArray(i)
        name = array.GetName()
        if name and name in skip:
            continue
        if name and array.IsA("vtkDataArray") and not array.IsA("vtkBitArray"):
            out[name] = _readonly(vtk_to_numpy(array))
        elif name and array.IsA("vtkStringArray") and array.GetNumberOfComponents() == 1:
            # VTK keeps strings in no buffer numpy can view: one call per value.
            values = [array.GetValue(k) for k in range(array.GetNumberOfValues())]
            out[name] = _readonly(np.array(values, dtype=str))
        else:
            what = f"'{name}'" if name else f"number {i} (unnamed)"
            msg = (
                f"the {_association(attributes)} array {what} ({array.GetClassName()}, "
                f"{array.GetNumberOfComponents()} component(s)) cannot be carried to the "
                "output and is left out"
            )
            warnings.warn(msg, DataWarning, stacklevel=4)
    return out


def _association(attributes) -> str:
    return "point" if attributes.IsA("vtkPointData") else "cell"


def _first_bad_polydata_cell(mesh: vtkPolyData) -> int | None:
    """Id of the first cell of a vtkPolyData that is not a triangle, or None."""
    # vtkPolyData numbers its cells verts, lines, polys, strips, in that order.
    n_vl = mesh.GetNumberOfVerts() + mesh.GetNumberOfLines()
    if n_vl:
        return 0
    bad = _first_cell_not_of_size(mesh.GetPolys(), 3)
    if bad is not None:
        return bad
    if mesh.GetNumberOfStrips():
        return mesh.GetNumberOfPolys()
    return None


_BLOCK = 1 << 15  # offsets compared per block: the temporaries stay in the cache


def _first_cell_not_of_size(cells: vtkCellArray, k: int) -> int | None:
    """Index of the first cell of ``cells`` that has not ``k`` points, or None."""
    n = cells.GetNumberOfCells()
    if n == 0:
        return None
    if getattr(cells, "IsStorageFixedSize", lambda: False)():
        # VTK >= 9.6 stores cells of one size without offsets (PyVista's
        # from_regular_faces does): the first cell tells the size of all.
        return None if cells.GetCellSize(0) == k else 0
    offsets = vtk_to_numpy(cells.GetOffsetsArray())
    step = k * np.arange(_BLOCK + 1, dtype=offsets.dtype)
    for lo in range(0, n, _BLOCK):
        part = offsets[lo : lo + _BLOCK + 1]
        if not np.array_equal(part - part[0], step[: len(part)]):
            return lo + int(np.flatnonzero(np.diff(part) != k)[0])
    return None


def _triangles_of_polydata(mesh: vtkPolyData) -> np.ndarray:
    bad = _first_bad_polydata_cell(mesh)
    if bad is not None:
        _raise_bad_cell(bad, mesh.GetCellType(bad))
    return vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)


def cell_types(grid: vtkUnstructuredGrid) -> np.ndarray:
    """The VTK cell type of every cell of an unstructured grid, as a uint8 array.

    Examples
    --------
    >>> grid = arrays_to_unstructured_grid(np.eye(3), np.array([[0, 1, 2]]))
    >>> cell_types(grid).tolist()
    [5]
    """
    types = _cell_types_array(grid)
    if types is None:
        return np.zeros(0, dtype=np.uint8)
    return vtk_to_numpy(types)


def _cell_types_array(grid: vtkUnstructuredGrid):
    try:
        return grid.GetCellTypes()  # VTK >= 9.6 (there GetCellTypesArray is deprecated)
    except TypeError:
        return grid.GetCellTypesArray()  # VTK 9.2 - 9.5: GetCellTypes needs an argument


def _triangles_of_unstructured_grid(mesh: vtkUnstructuredGrid) -> np.ndarray:
    types = cell_types(mesh)
    # Two reductions, no mesh-sized temporary: the mask only to name a bad cell.
    if types.size and not (types.min() == types.max() == VTK_TRIANGLE):
        bad = int(np.flatnonzero(types != VTK_TRIANGLE)[0])
        _raise_bad_cell(bad, int(types[bad]))
    return vtk_to_numpy(mesh.GetCells().GetConnectivityArray()).reshape(-1, 3)


def _raise_bad_cell(cell_id: int, cell_type: int) -> None:
    msg = (
        f"cell {cell_id} is a {cell_type_name(cell_type)}; only triangles (VTK_TRIANGLE) are "
        "supported - apply a Triangulate filter (vtkDataSetTriangleFilter or "
        "vtkTriangleFilter) to the mesh first"
    )
    raise InvalidMeshError(msg)


def _engine_names(on: str) -> set[str]:
    """Array names the engine writes on points or cells (input arrays of these names,
    left by an earlier run, are not carried over: the new values replace them),
    except those it reads back (``Region``: the earlier regions keep their ids)."""
    specs = names.RESULT_ARRAYS + names.ANNOTATED_INPUT_ARRAYS
    return {spec.name for spec in specs if spec.on == on} - set(names.CARRIED_INPUT_ARRAYS)


def interface_record(mesh) -> np.ndarray | None:
    """The interface record of an earlier run: the field data ``CurveEdges``
    of ``mesh`` as an array (None without one); the engine re-validates it.

    Examples
    --------
    >>> from vtkmodules.vtkCommonDataModel import vtkPolyData
    >>> interface_record(vtkPolyData()) is None
    True
    """
    getter = getattr(mesh, "GetFieldData", None)
    fd = getter() if getter is not None else None
    arr = fd.GetAbstractArray(names.CURVE_EDGES) if fd is not None else None
    if arr is None or not hasattr(arr, "GetNumberOfComponents"):
        return None
    if arr.IsA("vtkStringArray"):
        raise InvalidMeshError("the input's field data 'CurveEdges' must be numbers, not strings")
    values = vtk_to_numpy(arr)
    return values.reshape(-1, 3) if values.size % 3 == 0 else values


def crack_record(mesh) -> np.ndarray | None:
    """The curve ids of the cracks of an earlier run (field data ``CrackIds``,
    written with ``crack=True``; see docs/data.md), None without one.

    Examples
    --------
    >>> from vtkmodules.vtkCommonDataModel import vtkPolyData
    >>> crack_record(vtkPolyData()) is None
    True
    """
    getter = getattr(mesh, "GetFieldData", None)
    fd = getter() if getter is not None else None
    arr = fd.GetAbstractArray(names.CRACK_IDS) if fd is not None else None
    if arr is None or not hasattr(arr, "GetNumberOfComponents"):
        return None
    if arr.IsA("vtkStringArray"):
        raise InvalidMeshError("the input's field data 'CrackIds' must be numbers, not strings")
    return vtk_to_numpy(arr).reshape(-1)


def mesh_to_arrays(
    mesh: vtkDataSet,
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Split a triangle mesh into points, triangles and its numeric point and cell arrays.

    Parameters
    ----------
    mesh : vtkUnstructuredGrid or vtkPolyData
        Triangles only (``VTK_TRIANGLE`` cells, or three-point polygons).

    Returns
    -------
    points : (n, 3) float64
    triangles : (m, 3) int64
    point_data, cell_data : dict of str to ndarray
        Every named numeric array (read-only views where the VTK type allows);
        string and bit arrays are skipped, and so are arrays named like the
        engine's own outputs (they would be replaced anyway).

    Raises
    ------
    InvalidMeshError
        If the mesh is not a VTK dataset, has no cells, or a cell that is not a
        triangle (the message names the first such cell and its VTK type).

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    >>> tri = vtkTriangleFilter(); plane = vtkPlaneSource()
    >>> tri.SetInputConnection(plane.GetOutputPort()); _ = tri.Update()
    >>> points, triangles, pd, cd = mesh_to_arrays(tri.GetOutput())
    >>> points.shape, triangles.shape
    ((4, 3), (2, 3))
    """
    if not isinstance(mesh, vtkDataSet):
        msg = (
            f"the mesh is a {type(mesh).__name__}, not a VTK or PyVista dataset; give a "
            "pyvista.UnstructuredGrid or PolyData of triangles (from arrays: "
            "pyvista.PolyData.from_regular_faces(points, triangles))"
        )
        raise InvalidMeshError(msg)
    if mesh.GetNumberOfCells() == 0:
        msg = f"the mesh has no cells ({mesh.GetNumberOfPoints()} points); it must be triangles"
        raise InvalidMeshError(msg)
    if mesh.IsA("vtkPolyData"):
        triangles = _triangles_of_polydata(mesh)
    elif mesh.IsA("vtkUnstructuredGrid"):
        triangles = _triangles_of_unstructured_grid(mesh)
    else:
        # Image, rectilinear and structured grids are made of pixels, quads or voxels.
        _raise_bad_cell(0, mesh.GetCellType(0))
    if triangles.dtype != np.int64:
        triangles = triangles.astype(np.int64)
    point_data = _numeric_arrays(mesh.GetPointData(), _engine_names("points"))
    cell_data = _numeric_arrays(mesh.GetCellData(), _engine_names("cells"))
    return points_to_numpy(mesh), _readonly(triangles), point_data, cell_data


# The optional cell array of a curve polydata that gives each line's kind.
CURVE_KIND = "CurveKind"
_KIND_CODES = {0: "spline", 1: "polyline"}


def _polyline_chains(curve: vtkPolyData, labels=None) -> list[tuple[np.ndarray, int]]:
    """Point-id lists of the line cells of ``curve``, each with its first line cell's index;
    runs of 2-point segments are chained.

    Contour-like sources emit a curve as many consecutive VTK_LINE segments; a
    segment that starts where the previous one ended continues it -- unless
    ``labels`` (one per line cell: its kind) differ, which makes them two curves.
    """
    lines = curve.GetLines()
    offsets = vtk_to_numpy(lines.GetOffsetsArray()).astype(np.int64)
    conn = vtk_to_numpy(lines.GetConnectivityArray()).astype(np.int64)
    cells = [conn[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]
    chains: list[tuple[list[int], int]] = []
    previous_was_segment = False
    for k, ids in enumerate(cells):
        is_segment = len(ids) == 2
        same = labels is None or (k > 0 and labels[k] == labels[k - 1])
        if is_segment and previous_was_segment and same and chains[-1][0][-1] == ids[0]:
            chains[-1][0].append(int(ids[1]))
        else:
            chains.append(([int(i) for i in ids], k))
        previous_was_segment = is_segment
    return [(np.asarray(c, dtype=np.int64), k) for c, k in chains if len(c) > 0]


def _polyline_cells(curve: vtkPolyData, labels=None) -> list[np.ndarray]:
    """Point-id lists of the curves of ``curve`` (see :func:`_polyline_chains`)."""
    return [ids for ids, _ in _polyline_chains(curve, labels)]


def _line_kinds(curve: vtkPolyData) -> list[str] | None:
    """The ``CurveKind`` of each line cell, or None without that cell array (or lines).

    Numbers 0 (spline) and 1 (polyline), or the names themselves (a string
    array); anything else is refused, naming the line cell.
    """
    array = curve.GetCellData().GetAbstractArray(CURVE_KIND)
    n_lines = curve.GetNumberOfLines()
    if array is None or n_lines == 0:
        return None
    if array.GetNumberOfComponents() != 1:
        msg = (
            f"the curve input's cell array {CURVE_KIND} has {array.GetNumberOfComponents()} "
            "components; it needs one value per line: 0 (spline), 1 (polyline) or the name"
        )
        raise InvalidOptionError(msg)
    first = curve.GetNumberOfVerts()  # cell data: vertices first, then the lines
    values = [array.GetVariantValue(first + i) for i in range(n_lines)]
    return [_kind_of(i, v) for i, v in enumerate(values)]


def _kind_of(line: int, value) -> str:
    if value.IsString():
        text = value.ToString().strip().lower()
        if text in KINDS:
            return text
    elif value.IsNumeric():
        number = value.ToDouble()
        if number in _KIND_CODES:
            return _KIND_CODES[int(number)]
    shown = value.ToString()
    msg = (
        f"{CURVE_KIND} of line cell {line} of the curve input is {shown!r}; give 0 (spline), "
        "1 (polyline) or the name 'spline' or 'polyline'"
    )
    raise InvalidOptionError(msg)


def polydata_kinds(curve: vtkPolyData) -> list[str] | None:
    """Each curve's kind from the ``CurveKind`` cell array (None without it).

    One entry per curve of :func:`curves_from_polydata`, in that order: the
    kind of the curve's first line cell (consecutive segments of different
    kinds are not joined into one curve).

    Raises
    ------
    InvalidOptionError
        A value that is no kind (0, 1, "spline", "polyline"), or more than
        one component.

    Examples
    --------
    >>> poly = arrays_to_polydata(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]),
    ...                           cell_data={"CurveKind": np.array([1, 0])},
    ...                           lines=[np.array([0, 1]), np.array([2, 3])])
    >>> polydata_kinds(poly)
    ['polyline', 'spline']
    """
    labels = _line_kinds(curve)
    if labels is None:
        return None
    return [labels[k] for _, k in _polyline_chains(curve, labels)]


def with_curve_kinds(options: Options, curve) -> Options:
    """``options`` with the curve input's ``CurveKind`` array as the per-curve ``kind``.

    The array overrides a single ``kind`` (the filter's Kind is then the
    kind of nothing); a per-curve sequence given in Python wins over it.  A
    curve that is no polydata, or has no such array, leaves ``options`` as
    they are.
    """
    if not isinstance(curve, vtkObjectBase) or not curve.IsA("vtkPolyData"):
        return options
    if isinstance(options.kind, tuple):
        return options
    kinds = polydata_kinds(curve)
    if kinds is None:
        return options
    return dataclasses.replace(options, kind=tuple(kinds))


def curve_arrays(curve) -> list[np.ndarray]:
    """Curve input of any front as ``(n, 2|3)`` float64 arrays: polylines converted here,
    the rest read by :func:`~pvcurveinsert.core.curveinput.as_curve_list`.

    Examples
    --------
    >>> [c.shape for c in curve_arrays([[0.0, 0.0], [1.0, 0.5]])]
    [(2, 2)]
    """
    if isinstance(curve, vtkObjectBase):
        if not curve.IsA("vtkPolyData"):
            msg = (
                f"the curve is a {curve.GetClassName()}; give a vtkPolyData of lines or "
                "points, or control points as arrays"
            )
            raise InvalidCurveError(msg)
        return curves_from_polydata(curve)
    return as_curve_list(curve)


def curves_from_polydata(curve: vtkPolyData) -> list[np.ndarray]:
    """The curves of a polyline vtkPolyData, as (k, 3) float64 control-point arrays.

    Each line cell is one curve, in cell order (consecutive 2-point segments that
    continue each other are joined). A polydata with points but no lines (for
    example a cloud of picked points) is one curve through its points in order.
    A cell whose last point id equals its first is closed: the first point is
    repeated at the end.

    The arrays go through :func:`~pvcurveinsert.core.curveinput.as_curve_list`,
    the one reader of curve input, like every other front's.

    Raises
    ------
    InvalidCurveError
        If there are no points, a curve has fewer than two points or a
        coordinate that is not finite.

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkLineSource
    >>> line = vtkLineSource(); line.SetResolution(4); _ = line.Update()
    >>> [c.shape for c in curves_from_polydata(line.GetOutput())]
    [(5, 3)]
    """
    points = points_to_numpy(curve)
    if len(points) == 0:
        msg = "the curve input has no points"
        raise InvalidCurveError(msg)
    if curve.GetNumberOfLines() == 0:
        curves = [points]
    else:
        curves = [points[ids] for ids in _polyline_cells(curve, _line_kinds(curve))]
    return as_curve_list(curves)


# --------------------------------------------------------------------------- numpy -> VTK


def _vtk_array(name: str, values, deep: bool = True):
    """A VTK array named ``name``, deep-copied unless ``deep=False`` (then it
    shares the contiguous numpy buffer); strings become a vtkStringArray."""
    array = np.asarray(values)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.dtype.kind in "USO":
        out = vtkStringArray()
        for value in array.reshape(-1):
            out.InsertNextValue(str(value))
    else:
        if array.dtype.kind == "b":
            array = array.astype(np.uint8)
        # numpy_to_vtk keeps a reference to the array it is given: pass the
        # contiguous one, so a shallow VTK array never outlives its buffer.
        out = numpy_to_vtk(np.ascontiguousarray(array), deep=deep)
    out.SetName(name)
    return out


def _fill_attributes(attributes, arrays: dict | None, deep: bool = True) -> None:
    for name, values in (arrays or {}).items():
        attributes.AddArray(_vtk_array(name, values, deep))


def field_data_from_dict(values: dict, base: vtkFieldData | None = None) -> vtkFieldData:
    """A new vtkFieldData holding ``base``'s arrays (shared) plus ``values`` (deep copies).

    ``None`` values are skipped (an unset option has no number).

    Examples
    --------
    >>> fd = field_data_from_dict({"Removed": 7, "Kind": "spline"})
    >>> fd.GetNumberOfArrays()
    2
    """
    out = vtkFieldData()
    if base is not None:
        out.PassData(base)
    for name, value in values.items():
        if value is not None:
            out.AddArray(_vtk_array(name, value))
    return out


def _vtk_points(points: np.ndarray, deep: bool = True) -> vtkPoints:
    """Points of float32 or (anything else, converted) float64."""
    points = np.asarray(points)
    dtype = np.float32 if points.dtype == np.float32 else np.float64
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(points, dtype=dtype), deep=deep))
    return pts


def _cell_array(cells: Sequence[np.ndarray] | np.ndarray, deep: bool = True) -> vtkCellArray:
    """A vtkCellArray from an (m, k) array or a list of index arrays."""
    if isinstance(cells, np.ndarray):
        k = cells.shape[1] if cells.ndim == 2 else 0
        if k:  # written in one pass (not arange, then times k)
            offsets = np.arange(0, k * (len(cells) + 1), k, dtype=np.int64)
        else:
            offsets = np.zeros(len(cells) + 1, dtype=np.int64)
        connectivity = cells.reshape(-1)
    else:
        sizes = np.array([len(c) for c in cells], dtype=np.int64)
        connectivity = np.concatenate(cells) if len(cells) else np.zeros(0)
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    connectivity = np.ascontiguousarray(connectivity, dtype=np.int64)
    array = vtkCellArray()
    shared = numpy_to_vtkIdTypeArray(connectivity, deep=deep)
    array.SetData(numpy_to_vtkIdTypeArray(offsets, deep=deep), shared)
    if not deep and not _same_object(array.GetConnectivityArray(), shared):
        # This VTK (9.2, ParaView 5.11's) stores the ids in arrays of its own that
        # share our buffers without the reference that keeps them alive: copy.
        array.SetData(
            numpy_to_vtkIdTypeArray(offsets, deep=True),
            numpy_to_vtkIdTypeArray(connectivity, deep=True),
        )
    return array


def _same_object(a, b) -> bool:
    """Whether two VTK wrappers are of one VTK object."""
    return a is not None and a.GetAddressAsString("vtkObject") == b.GetAddressAsString("vtkObject")


def arrays_to_unstructured_grid(
    points: np.ndarray,
    triangles: np.ndarray,
    point_data: dict | None = None,
    cell_data: dict | None = None,
    field_data: vtkFieldData | None = None,
    *,
    deep: bool = True,
) -> vtkUnstructuredGrid:
    """A vtkUnstructuredGrid of VTK_TRIANGLE cells from arrays (deep-copied unless
    ``deep=False``: then the grid shares the numpy buffers).

    Examples
    --------
    >>> grid = arrays_to_unstructured_grid(
    ...     np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]),
    ...     cell_data={"MinAngle": [45.0]})
    >>> grid.GetNumberOfCells(), grid.GetCellType(0), grid.GetCellData().GetArray(0).GetName()
    (1, 5, 'MinAngle')
    """
    grid = vtkUnstructuredGrid()
    grid.SetPoints(_vtk_points(points, deep))
    grid.SetCells(VTK_TRIANGLE, _cell_array(np.asarray(triangles, dtype=np.int64), deep))
    _fill_attributes(grid.GetPointData(), point_data, deep)
    _fill_attributes(grid.GetCellData(), cell_data, deep)
    if field_data is not None:
        grid.SetFieldData(field_data)
    return grid


def arrays_to_polydata(
    points: np.ndarray,
    triangles: np.ndarray | None = None,
    point_data: dict | None = None,
    cell_data: dict | None = None,
    field_data: vtkFieldData | None = None,
    *,
    lines: Sequence[np.ndarray] | None = None,
    deep: bool = True,
) -> vtkPolyData:
    """A vtkPolyData of triangles (``triangles``) or of polylines (``lines``), deep-copied
    (unless ``deep=False``: then it shares the numpy buffers).

    Examples
    --------
    >>> pd = arrays_to_polydata(np.array([[0.0, 0, 0], [1, 0, 0], [2, 1, 0]]),
    ...                         lines=[np.array([0, 1, 2])])
    >>> pd.GetNumberOfLines(), pd.GetNumberOfPolys()
    (1, 0)
    """
    poly = vtkPolyData()
    poly.SetPoints(_vtk_points(points, deep))
    if triangles is not None:
        poly.SetPolys(_cell_array(np.asarray(triangles, dtype=np.int64), deep))
    if lines is not None:
        poly.SetLines(_cell_array([np.asarray(c, dtype=np.int64) for c in lines], deep))
    _fill_attributes(poly.GetPointData(), point_data, deep)
    _fill_attributes(poly.GetCellData(), cell_data, deep)
    if field_data is not None:
        poly.SetFieldData(field_data)
    return poly


def statistics_field_data(result: InsertionResult, base: vtkFieldData | None = None):
    """Field data for output 0: ``base``'s arrays, the statistics, options and timings."""
    values = dict(result.field_data)
    for stage, seconds in result.timings.items():
        values.setdefault(f"Time_{stage}", seconds)
    return field_data_from_dict(values, base)


def result_to_vtk(result: InsertionResult, like: vtkDataSet, *, deep: bool = True) -> vtkDataSet:
    """The result mesh (output port 0): a vtkPolyData if ``like`` is one, else a grid.

    ``like``'s field data is passed through; the statistics are added to it.
    With ``deep=False`` the output shares the result's numpy arrays.
    """
    field = statistics_field_data(result, like.GetFieldData())
    build = arrays_to_polydata if like.IsA("vtkPolyData") else arrays_to_unstructured_grid
    points = _points_like(result, like)
    return build(points, result.triangles, result.point_data, result.cell_data, field, deep=deep)


def _points_like(result: InsertionResult, like: vtkDataSet) -> np.ndarray:
    """The result's points in the precision of ``like``'s points.

    The engine computes in float64.  A float32 input gets float32 output
    points: every unchanged point rounds back to its input bits exactly, and
    the new and moved points are rounded to the nearest float32 -- unless
    that rounding would fold or flatten a changed cell; then the points stay
    float64, with a :class:`DataWarning`.
    """
    points = like.GetPoints() if like.IsA("vtkPointSet") else None
    if points is None or points.GetData().GetDataType() != VTK_FLOAT:
        return result.points
    single = result.points.astype(np.float32)
    changed = result.triangles[result.cell_data[names.CELL_STATUS] != names.CELL_UNCHANGED]
    if not len(changed):
        return single
    before = _doubled_areas(result.points, changed)
    after = _doubled_areas(single.astype(np.float64), changed)
    if np.all(np.sign(after) == np.sign(before)) and np.all(after != 0):
        return single
    msg = (
        "rounding the new points to the input's float32 precision would fold or flatten "
        f"{int(np.count_nonzero(np.sign(after) != np.sign(before)))} cell(s); the output "
        "points are float64"
    )
    warnings.warn(msg, DataWarning, stacklevel=3)
    return result.points


def _doubled_areas(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = (points[tris[:, k], :2] for k in range(3))
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def annotated_input(mesh: vtkDataSet, result: InsertionResult) -> vtkDataSet:
    """A shallow copy of the input mesh with ``LengthScale``, ``Removed``, ``MinAngle``.

    The input itself is not modified: the copy has its own attribute containers.
    """
    out = mesh.NewInstance()
    out.ShallowCopy(mesh)
    _fill_attributes(out.GetPointData(), result.input_point_data)
    _fill_attributes(out.GetCellData(), result.input_cell_data)
    return out


def curve_to_polydata(result: InsertionResult, like: vtkDataSet | None = None) -> vtkPolyData:
    """The inserted curves as polylines with their point and cell arrays (output port 2).

    With ``like`` (the input mesh) the points have the precision of port 0's,
    so that they equal the mesh's curve vertices exactly.
    """
    points = result.curve_points
    if like is not None and len(result.curve_point_ids) == len(points):
        points = _points_like(result, like)[result.curve_point_ids]
    return arrays_to_polydata(
        points,
        point_data=result.curve_point_data,
        cell_data=result.curve_cell_data,
        lines=result.curve_lines,
    )


# --------------------------------------------------------------------------- one call


def mesh_state(mesh: vtkDataSet) -> tuple:
    """What stays the same exactly while ``mesh``'s points and cells do.

    The VTK object's address and the modification times of the dataset, its
    points and its cell arrays: VTK stamps every ``Modified()`` with a new,
    larger time, so an equal state means nothing was modified since (data
    changed behind VTK's back, without ``Modified()``, is not seen -- by this
    or by any VTK pipeline).  :class:`~pvcurveinsert.algorithm.CurveInsertFilter`
    reuses its last run's mesh checks while the state of its input stays equal.

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> plane = vtkPlaneSource(); _ = plane.Update(); poly = plane.GetOutput()
    >>> before = mesh_state(poly)
    >>> before == mesh_state(poly)
    True
    >>> poly.GetPoints().Modified()
    >>> before == mesh_state(poly)
    False
    """
    state = [mesh.__this__, mesh.GetMTime(), mesh.GetNumberOfPoints(), mesh.GetNumberOfCells()]
    points = mesh.GetPoints() if mesh.IsA("vtkPointSet") else None
    if points is not None:
        state += [points.GetMTime(), points.GetData().GetMTime()]
    if mesh.IsA("vtkUnstructuredGrid"):
        cell_arrays = [mesh.GetCells()]
        types = _cell_types_array(mesh)
        state.append(types.GetMTime() if types is not None else None)
    elif mesh.IsA("vtkPolyData"):
        cell_arrays = [mesh.GetVerts(), mesh.GetLines(), mesh.GetPolys(), mesh.GetStrips()]
    else:
        cell_arrays = []
    for cells in cell_arrays:
        if cells is None:
            state.append(None)
            continue
        offsets, connectivity = cells.GetOffsetsArray(), cells.GetConnectivityArray()
        state += [cells.GetMTime(), offsets.GetMTime(), connectivity.GetMTime()]
    return tuple(state)


def insert_curve_vtk(
    mesh: vtkDataSet,
    curve: vtkPolyData | np.ndarray | Sequence[np.ndarray],
    options: Options | None = None,
    *,
    progress: Callable[[float, str], None] | None = None,
    checked=None,
    constraints=None,
    deep: bool = True,
) -> tuple[vtkDataSet, vtkDataSet, vtkPolyData, InsertionResult]:
    """Insert ``curve`` into a VTK triangle mesh; exceptions reach the caller.

    Parameters
    ----------
    mesh : vtkUnstructuredGrid or vtkPolyData
        The triangle mesh (not modified).
    curve : vtkPolyData, (k, 2|3) array or list of such arrays
        The control points of one or more curves.
    options : Options, optional
        Defaults to ``Options()``.
    progress : callable(fraction, stage), optional
        Called between stages; may raise to abort.
    checked : CheckedMesh, optional
        ``result.checked_mesh`` of an earlier call on this mesh, unmodified
        since (see :func:`mesh_state`): its checks are not repeated.
    constraints : vtkPolyData, (k, 2|3) array or list of such arrays, optional
        Polylines along mesh edges to keep (matched by exact coordinates);
        the mesh's own interface record (field data ``CurveEdges``) is kept
        without them.
    deep : bool
        Copy the result's arrays into the result mesh (default).  ``False``
        shares them (VTK keeps a reference to each numpy buffer): the arrays
        are the engine's fresh output, so only ``result`` sees them too; at a
        million cells that saves a whole-mesh copy (~100 ms).

    Returns
    -------
    result_mesh : same type as ``mesh`` (vtkUnstructuredGrid for other datasets)
    annotated : the input mesh with ``LengthScale``, ``Removed`` and ``MinAngle``
    curve_polydata : vtkPolyData
    result : InsertionResult
        The engine's arrays and statistics.

    Examples
    --------
    >>> from vtkmodules.vtkFiltersSources import vtkPlaneSource
    >>> from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    >>> plane = vtkPlaneSource(); plane.SetResolution(8, 8)
    >>> tri = vtkTriangleFilter(); tri.SetInputConnection(plane.GetOutputPort())
    >>> _ = tri.Update()
    >>> curve = np.array([[-0.5, 0.1], [0.0, -0.1], [0.5, 0.1]])
    >>> out, annotated, line, result = insert_curve_vtk(tri.GetOutput(), curve)
    >>> out.GetClassName(), out.GetNumberOfCells() > 128, result.statistics["Inserted"] > 5
    ('vtkPolyData', True, True)
    """
    points, triangles, point_data, cell_data = mesh_to_arrays(mesh)
    curves = curve_arrays(curve)
    kept = curve_arrays(constraints) if constraints is not None else None
    result = run(
        points,
        triangles,
        curves,
        with_curve_kinds(options if options is not None else Options(), curve),
        point_data=point_data,
        cell_data=cell_data,
        progress=progress,
        checked=checked,
        interfaces=interface_record(mesh),
        constraints=kept,
        cracks=crack_record(mesh),
    )
    return (
        result_to_vtk(result, mesh, deep=deep),
        annotated_input(mesh, result),
        curve_to_polydata(result, mesh),
        result,
    )
