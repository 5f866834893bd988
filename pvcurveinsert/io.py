"""Tagged export of an insertion's result: interfaces as line elements, regions as cell sets.

What is written, and from where (see docs/data.md):

* the triangles, tagged by the ``Region`` cell array;
* line elements on the interfaces: every curve edge of the run that made the
  mesh (the field-data array ``CurveEdges``: point, point, curve id), as one
  group per curve (``curve0``, ``curve1``, ...), and every other edge between
  cells of different ``Region`` (interfaces of earlier runs) as ``interface``.

Formats, by the extension of ``path``:

``.msh``
    gmsh 4.1 (ASCII), written here: one entity per curve and per region, each
    in a physical group named after it (physical tags: curve ``k`` -> ``k + 1``,
    ``interface`` -> the next; region ``r`` -> ``r + 1``, shifted up when
    some id is negative: gmsh reserves tag 0).  Point and cell arrays become
    ``$NodeData``/``$ElementData`` (gmsh holds 1, 3 or 9 components: others
    are padded with zeros to the next of these; string arrays are left out).
``.inp`` (Abaqus), ``.xdmf``/``.xmf`` and the other formats meshio writes
    Through meshio: a ``line`` block and a ``triangle`` block; cell sets
    named as above (the formats that store sets, such as Abaqus' ``*ELSET``),
    and cell data ``Region`` and ``CurveId`` (-1 where they do not apply) plus
    the input's numeric arrays (the line block padded with NaN or -1).
``.vtu``, ``.vtp``, ``.vtk``
    The mesh as it is (triangles only: a VTK mesh stays a valid input for a
    later insertion; ``Region`` and ``CurveEdges`` travel with it).

Arrays a format cannot hold are left out or padded with a
:class:`~pvcurveinsert.core.errors.DataWarning` naming them.  Field data
(statistics, options) is written only to the VTK formats.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .core import names
from .core.errors import DataWarning, InvalidOptionError

VTK_SUFFIXES = (".vtu", ".vtp", ".vtk")
# meshio's own gmsh tags: stale after an insertion (the regions replace them).
_GMSH_TAGS = ("gmsh:dim_tags", "gmsh:physical", "gmsh:geometrical")
_GMSH_COMPONENTS = (1, 3, 9)
_NO_DATA_FORMATS = ("abaqus",)  # meshio writers that store no point or cell data


class ExportFormatError(InvalidOptionError):
    """The output path's extension names no format :func:`write` can write."""


def check_format(path) -> str:
    """The format :func:`write` would use for ``path``, or an :class:`ExportFormatError`.

    Cheap: call it before a long insertion to fail early.

    Examples
    --------
    >>> check_format("out.msh"), check_format("out.inp"), check_format("out.vtu")
    ('gmsh', 'abaqus', 'vtk')
    >>> check_format("out.docx")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pvcurveinsert.io.ExportFormatError: cannot write 'out.docx': unknown extension '.docx' ...
    """
    suffix = _suffix(path)
    if suffix == ".msh":
        return "gmsh"
    if suffix in VTK_SUFFIXES:
        return "vtk"
    fmt = _meshio_format(suffix)
    if fmt is None:
        msg = (
            f"cannot write '{path}': unknown extension '{suffix}' (known: .msh, .inp, .xdmf, "
            ".vtu, .vtp, .vtk and the other extensions meshio writes)"
        )
        raise ExportFormatError(msg)
    if fmt == "xdmf" and not _has_module("h5py"):  # meshio's XDMF writer needs it
        msg = f"cannot write '{path}': XDMF needs the h5py package (pip install h5py)"
        raise ExportFormatError(msg)
    return fmt


def write(path, result) -> None:
    """Write an insertion's result with its interfaces and regions tagged.

    Parameters
    ----------
    path : str or Path
        The output file; its extension picks the format (see the module doc).
    result : pyvista.DataSet or (pyvista.DataSet, InsertionResult)
        What :func:`pvcurveinsert.insert_curve` returned (with or without
        ``return_result=True``).

    Raises
    ------
    ExportFormatError
        For an extension no writer handles (checked before anything is written).

    Examples
    --------
    >>> import os, tempfile, warnings
    >>> import pyvista as pv, pvcurveinsert, pvcurveinsert.io
    >>> mesh = pv.Plane(i_resolution=10, j_resolution=10).triangulate()
    >>> out = pvcurveinsert.insert_curve(mesh, [[-0.3, 0.05], [0.0, -0.1], [0.3, 0.05]])
    >>> path = os.path.join(tempfile.mkdtemp(), "result.msh")
    >>> with warnings.catch_warnings():  # TextureCoordinates: 2 components, padded to 3
    ...     warnings.simplefilter("ignore")
    ...     pvcurveinsert.io.write(path, out)
    >>> open(path).read().count('"curve0"'), open(path).read().count('"region0"')
    (1, 1)
    """
    fmt = check_format(path)
    mesh, res = result if isinstance(result, tuple) else (result, None)
    if fmt == "vtk":
        _write_vtk(Path(path), mesh)
        return
    pieces = tagged_pieces(mesh, res)
    if fmt == "gmsh":
        write_gmsh(Path(path), pieces)
    else:
        _write_meshio(Path(path), pieces, fmt)


class TaggedMesh:
    """The arrays an export writes: points, triangles, interface lines and their groups.

    Attributes
    ----------
    points : (n, 3) float array
    triangles : (m, 3) int64
    region : (m,) int64
        ``Region`` of each triangle.
    lines : (k, 2) int64
        Interface edges.
    line_group : (k,) int64
        Group of each line: ``0 .. n_curves - 1`` a curve, ``n_curves`` the
        other interfaces.
    line_names : list of str
        Name of each group.
    point_data, cell_data : dict
        The mesh's arrays (cell data on the triangles).
    """

    def __init__(self, points, triangles, region, lines, line_group, line_names, pd, cd):
        self.points, self.triangles, self.region = points, triangles, region
        self.lines, self.line_group, self.line_names = lines, line_group, line_names
        self.point_data, self.cell_data = pd, cd


def tagged_pieces(mesh, res=None) -> TaggedMesh:
    """Points, triangles, ``Region`` and the interface lines of an output mesh.

    The curve edges come from the field-data array ``CurveEdges`` (or, if the
    mesh lost it, from ``res.field_data``); the other interfaces are the
    edges between cells of different ``Region``.
    """
    tris = _triangles(mesh)
    m = len(tris)
    region = (
        np.asarray(mesh.cell_data[names.REGION], dtype=np.int64)
        if names.REGION in mesh.cell_data
        else np.zeros(m, dtype=np.int64)
    )
    curve = _curve_edges(mesh, res)
    n_curves = int(curve[:, 2].max()) + 1 if len(curve) else 0
    n = mesh.n_points
    other = _region_interfaces(tris, region, n)
    if len(curve):
        ckey = np.minimum(curve[:, 0], curve[:, 1]) * n + np.maximum(curve[:, 0], curve[:, 1])
        okey = np.minimum(other[:, 0], other[:, 1]) * n + np.maximum(other[:, 0], other[:, 1])
        other = other[~np.isin(okey, ckey)]
    lines = np.concatenate([curve[:, :2], other]).astype(np.int64)
    group = np.concatenate([curve[:, 2], np.full(len(other), n_curves)]).astype(np.int64)
    line_names = [f"curve{k}" for k in range(n_curves)] + ["interface"]
    pd = {k: np.asarray(mesh.point_data[k]) for k in mesh.point_data.keys()}
    cd = {k: np.asarray(mesh.cell_data[k]) for k in mesh.cell_data.keys()}
    for data in (pd, cd):
        for key in _GMSH_TAGS:
            if key in data:
                del data[key]
                _warn(f"the array '{key}' is left out: the Region groups replace gmsh's tags")
    return TaggedMesh(np.asarray(mesh.points), tris, region, lines, group, line_names, pd, cd)


# ------------------------------------------------------------------ gmsh 4.1


def write_gmsh(path: Path, t: TaggedMesh) -> None:
    """Write ``t`` as an ASCII gmsh 4.1 file with physical groups."""
    line_groups = [g for g in range(len(t.line_names)) if np.any(t.line_group == g)]
    regions = np.unique(t.region)
    shift = 1 - min(0, int(regions.min())) if len(regions) else 1
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
        fh.write(f"$PhysicalNames\n{len(line_groups) + len(regions)}\n")
        for g in line_groups:
            fh.write(f'1 {g + 1} "{t.line_names[g]}"\n')
        for r in regions.tolist():
            fh.write(f'2 {r + shift} "region{r}"\n')
        fh.write("$EndPhysicalNames\n")
        _gmsh_entities(fh, t, line_groups, regions, shift)
        _gmsh_nodes(fh, t.points, int(regions[0]) + shift if len(regions) else 1)
        tri_order = _gmsh_elements(fh, t, line_groups, regions, shift)
        first_tri = len(t.lines) + 1
        for name, values in t.point_data.items():
            _gmsh_data(fh, "NodeData", name, values, np.arange(1, len(t.points) + 1))
        # Element data covers every element, in element order (readers such as
        # meshio expect it so): the lines hold NaN for float arrays, -1 for others.
        tags = np.arange(1, first_tri + len(tri_order))
        for name, values in t.cell_data.items():
            values = np.asarray(values)[tri_order]
            _gmsh_data(fh, "ElementData", name, _pad_lines(values, len(t.lines)), tags)


def _pad_lines(values: np.ndarray, k: int) -> np.ndarray:
    """``values`` preceded by ``k`` rows of NaN (floats) or -1 (others), for the lines."""
    if values.dtype.kind not in "biuf":
        return values
    fill = np.nan if values.dtype.kind == "f" else -1
    pad = np.full((k,) + values.shape[1:], fill, dtype=np.float64)
    return np.concatenate([pad, values.astype(np.float64)])


def _bbox_text(points: np.ndarray) -> str:
    if not len(points):
        return "0 0 0 0 0 0"
    lo, hi = points.min(axis=0), points.max(axis=0)
    return " ".join(repr(float(v)) for v in np.concatenate([lo, hi]))


def _gmsh_entities(fh, t: TaggedMesh, line_groups, regions, shift) -> None:
    pts = _xyz(t.points)
    fh.write(f"$Entities\n0 {len(line_groups)} {len(regions)} 0\n")
    for g in line_groups:
        box = _bbox_text(pts[t.lines[t.line_group == g].reshape(-1)])
        fh.write(f"{g + 1} {box} 1 {g + 1} 0\n")
    for r in regions.tolist():
        box = _bbox_text(pts[t.triangles[t.region == r].reshape(-1)])
        fh.write(f"{r + shift} {box} 1 {r + shift} 0\n")
    fh.write("$EndEntities\n")


def _gmsh_nodes(fh, points: np.ndarray, entity: int) -> None:
    """Every node in one block, classified on the first region's surface."""
    n = len(points)
    fh.write(f"$Nodes\n1 {n} 1 {n}\n2 {entity} 0 {n}\n")
    np.savetxt(fh, np.arange(1, n + 1)[:, None], fmt="%d")
    # 17 digits: every float64 (and float32) reads back as the same number
    np.savetxt(fh, _xyz(points).astype(np.float64), fmt="%.17g")
    fh.write("$EndNodes\n")


def _gmsh_elements(fh, t: TaggedMesh, line_groups, regions, shift) -> np.ndarray:
    """Lines by group, then triangles by region (stable: in cell order within a
    region); returns the cell order of the triangles as written."""
    tri_order = np.argsort(t.region, kind="stable")
    line_order = np.argsort(t.line_group, kind="stable")
    total = len(t.lines) + len(t.triangles)
    fh.write(f"$Elements\n{len(line_groups) + len(regions)} {total} 1 {total}\n")
    tag = 1
    for g in line_groups:
        rows = line_order[t.line_group[line_order] == g]
        fh.write(f"1 {g + 1} 1 {len(rows)}\n")
        block = np.column_stack([tag + np.arange(len(rows)), t.lines[rows] + 1])
        np.savetxt(fh, block, fmt="%d")
        tag += len(rows)
    for r in regions.tolist():
        rows = tri_order[t.region[tri_order] == r]
        fh.write(f"2 {r + shift} 2 {len(rows)}\n")
        block = np.column_stack([tag + np.arange(len(rows)), t.triangles[rows] + 1])
        np.savetxt(fh, block, fmt="%d")
        tag += len(rows)
    fh.write("$EndElements\n")
    return tri_order


def _gmsh_data(fh, section: str, name: str, values, tags: np.ndarray) -> None:
    values = np.asarray(values)
    what = "point" if section == "NodeData" else "cell"
    if values.dtype.kind not in "biuf":
        _warn(f"the {what} array '{name}' ({values.dtype}) is left out: gmsh holds numbers only")
        return
    flat = values.reshape(len(values), -1).astype(np.float64)
    k = flat.shape[1]
    fit = next((c for c in _GMSH_COMPONENTS if c >= k), None)
    if fit is None:
        _warn(f"the {what} array '{name}' ({k} components) is left out: gmsh holds 1, 3 or 9")
        return
    if fit != k:
        _warn(f"the {what} array '{name}' ({k} components) is padded with zeros to {fit}")
        flat = np.column_stack([flat, np.zeros((len(flat), fit - k))])
    fh.write(f'${section}\n1\n"{name}"\n1\n0.0\n3\n0\n{fit}\n{len(flat)}\n')
    block = np.column_stack([tags.astype(np.float64), flat])
    np.savetxt(fh, block, fmt=["%d"] + ["%.17g"] * fit)
    fh.write(f"$End{section}\n")


# ------------------------------------------------------------------ meshio


def _write_meshio(path: Path, t: TaggedMesh, fmt: str) -> None:
    import meshio

    cells, sets = [], {}
    blocks = []
    if len(t.lines):
        blocks.append(("line", t.lines))
    blocks.append(("triangle", t.triangles))
    cells = [(kind, data) for kind, data in blocks]
    has_lines = len(t.lines) > 0
    for g, name in enumerate(t.line_names):
        rows = np.flatnonzero(t.line_group == g)
        if len(rows):
            sets[name] = [rows, np.zeros(0, dtype=np.int64)]
    for r in np.unique(t.region).tolist():
        rows = np.flatnonzero(t.region == r)
        sets[f"region{r}"] = ([np.zeros(0, dtype=np.int64)] if has_lines else []) + [rows]
    if not has_lines:
        sets = {k: v[-1:] for k, v in sets.items()}
    cell_data, point_data = {}, {}
    left_out = []
    if fmt in _NO_DATA_FORMATS:
        left_out = [*t.point_data, *t.cell_data]
    else:
        for name, values in t.point_data.items():
            if np.asarray(values).dtype.kind in "biuf":
                point_data[name] = np.asarray(values)
            else:
                left_out.append(name)
        tags = {
            names.REGION: (np.full(len(t.lines), -1), t.region),
            names.CURVE_ID: (t.line_group, np.full(len(t.triangles), -1)),
        }
        for name, values in t.cell_data.items():
            values = np.asarray(values)
            if name == names.REGION:
                continue
            if values.dtype.kind not in "biuf":
                left_out.append(name)
                continue
            padded = _pad_lines(values, len(t.lines))[: len(t.lines)]
            if values.dtype.kind != "f":
                padded = padded.astype(np.int64)
            tags[name] = (padded, values)
        for name, (line_values, tri_values) in tags.items():
            cell_data[name] = ([line_values] if has_lines else []) + [tri_values]
    if left_out:
        _warn(f"the arrays {', '.join(map(repr, left_out))} are left out: {fmt} cannot hold them")
    out = meshio.Mesh(
        _xyz(t.points), cells, point_data=point_data, cell_data=cell_data, cell_sets=sets
    )
    out.write(path, file_format=fmt)


def _has_module(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


def _meshio_format(suffix: str) -> str | None:
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio comes with pyvista's io extra
        return None
    kinds = meshio.extension_to_filetypes.get(suffix)
    return kinds[0] if kinds else None


# ------------------------------------------------------------------ helpers


def _write_vtk(path: Path, mesh) -> None:
    import pyvista as pv

    suffix = path.suffix.lower()
    if suffix == ".vtu" and isinstance(mesh, pv.PolyData):
        mesh = mesh.cast_to_unstructured_grid()
    elif suffix == ".vtp" and not isinstance(mesh, pv.PolyData):
        mesh = mesh.extract_surface()
    mesh.save(path)


def _suffix(path) -> str:
    return Path(path).suffix.lower()


def _xyz(points) -> np.ndarray:
    points = np.asarray(points)
    if points.shape[1] == 3:
        return points
    return np.column_stack([points, np.zeros(len(points), dtype=points.dtype)])


def _triangles(mesh) -> np.ndarray:
    import pyvista as pv

    if isinstance(mesh, pv.PolyData):
        faces = np.asarray(mesh.faces).reshape(-1, 4)
        return faces[:, 1:].astype(np.int64)
    return np.asarray(mesh.cells).reshape(-1, 4)[:, 1:].astype(np.int64)


def _curve_edges(mesh, res) -> np.ndarray:
    if names.CURVE_EDGES in mesh.field_data:
        table = np.asarray(mesh.field_data[names.CURVE_EDGES])
    elif res is not None and names.CURVE_EDGES in res.field_data:
        table = np.asarray(res.field_data[names.CURVE_EDGES])
    else:
        return np.zeros((0, 3), dtype=np.int64)
    return table.reshape(-1, 3).astype(np.int64)


def _region_interfaces(tris: np.ndarray, region: np.ndarray, n: int) -> np.ndarray:
    """Edges between two cells of different ``region``, each once (point ids)."""
    a = tris.reshape(-1)
    b = tris[:, [1, 2, 0]].reshape(-1)
    key = np.minimum(a, b) * n + np.maximum(a, b)
    cell = np.repeat(np.arange(len(tris)), 3)
    order = np.argsort(key, kind="stable")
    key, cell = key[order], cell[order]
    twin = np.flatnonzero(key[1:] == key[:-1])
    differ = region[cell[twin]] != region[cell[twin + 1]]
    k = key[twin[differ]]
    return np.column_stack([k // n, k % n]).astype(np.int64)


def _warn(message: str) -> None:
    warnings.warn(message, DataWarning, stacklevel=4)
