"""Shared by the MPI test scripts (ParaView's Python) and tests/test_mpi.py (any VTK).

Only vtkmodules, numpy and pvcurveinsert: the same functions run in pvbatch and in
the test process.
"""

import json

import numpy as np
from vtkmodules.vtkIOXML import (
    vtkXMLPolyDataReader,
    vtkXMLPolyDataWriter,
    vtkXMLUnstructuredGridReader,
    vtkXMLUnstructuredGridWriter,
)

from pvcurveinsert.vtkio import arrays_to_unstructured_grid, mesh_to_arrays

# The curve of example 1 (DESIGN.md), as the Spline Source's control points.
CURVE = [0.0, 0.5, 0.0, 0.3, 0.4, 0.0, 0.7, 0.6, 0.0, 1.0, 0.5, 0.0]
# A curve inside the right half of the unit square only.
INNER = [0.6, 0.3, 0.0, 0.75, 0.5, 0.0, 0.9, 0.45, 0.0]
# A curve crossing itself: an error on every rank.
CROSSING = [0.1, 0.1, 0.0, 0.9, 0.9, 0.0, 0.9, 0.1, 0.0, 0.1, 0.9, 0.0]


def read(path):
    """A .vtu or .vtp file."""
    reader = (
        vtkXMLPolyDataReader() if str(path).endswith(".vtp") else vtkXMLUnstructuredGridReader()
    )
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def write(dataset, path):
    writer = (
        vtkXMLPolyDataWriter() if dataset.IsA("vtkPolyData") else vtkXMLUnstructuredGridWriter()
    )
    writer.SetFileName(str(path))
    writer.SetInputData(dataset)
    writer.Write()


def appended(pieces):
    """The serial mesh a parallel run must match: the owned cells of the pieces in rank
    order, points merged by exact coordinates (the first piece's copy of a point first)."""
    blocks, seen, order = [], {}, []
    for piece in pieces:
        if piece.GetNumberOfCells() == 0:
            continue
        pts, tris, pd, cd = mesh_to_arrays(piece)
        cd = dict(cd)
        ghost = cd.pop("vtkGhostType", None)
        pd = {k: v for k, v in pd.items() if k != "vtkGhostType"}
        keep = np.ones(len(tris), dtype=bool) if ghost is None else (ghost & 1) == 0
        tris = tris[keep]
        ids = np.full(len(pts), -1, dtype=np.int64)
        for i in np.unique(tris.reshape(-1)).tolist():  # test-sized meshes
            key = pts[i, :2].tobytes()
            if key not in seen:
                seen[key] = len(order)
                order.append((len(blocks), i))
            ids[i] = seen[key]
        blocks.append((pts, pd, ids[tris], {k: np.asarray(v)[keep] for k, v in cd.items()}))
    points = np.array([blocks[b][0][i] for b, i in order])
    pdata = {k: np.array([np.asarray(blocks[b][1][k])[i] for b, i in order]) for k in blocks[0][1]}
    cdata = {k: np.concatenate([b[3][k] for b in blocks]) for k in blocks[0][3]}
    tris = np.concatenate([b[2] for b in blocks])
    return arrays_to_unstructured_grid(points, tris, pdata, cdata)


def write_pvtu(pieces, path):
    """``pieces`` (vtkUnstructuredGrid) as a multi-piece .pvtu and its .vtu files."""
    from pathlib import Path

    path = Path(path)
    folder = path.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    sources = []
    for k, piece in enumerate(pieces):
        name = folder / f"{folder.name}_{k}.vtu"
        write(piece, name)
        sources.append(f'<Piece Source="{folder.name}/{name.name}"/>')
    first = next(p for p in pieces if p.GetNumberOfCells())

    def declare(attributes, tag):
        out = [f"<{tag}>"]
        for i in range(attributes.GetNumberOfArrays()):
            a = attributes.GetArray(i)
            kind = a.GetDataTypeAsString()
            vtk_type = {
                "double": "Float64",
                "float": "Float32",
                "int": "Int32",
                "long long": "Int64",
                "long": "Int64",
                "unsigned char": "UInt8",
                "vtkIdType": "Int64",
                "idtype": "Int64",
            }.get(kind, "Float64")
            out.append(
                f'<PDataArray type="{vtk_type}" Name="{a.GetName()}" '
                f'NumberOfComponents="{a.GetNumberOfComponents()}"/>'
            )
        out.append(f"</{tag}>")
        return "".join(out)

    text = (
        '<?xml version="1.0"?><VTKFile type="PUnstructuredGrid" version="0.1" '
        'byte_order="LittleEndian" header_type="UInt64"><PUnstructuredGrid GhostLevel="0">'
        + declare(first.GetPointData(), "PPointData")
        + declare(first.GetCellData(), "PCellData")
        + '<PPoints><PDataArray type="Float64" NumberOfComponents="3"/></PPoints>'
        + "".join(sources)
        + "</PUnstructuredGrid></VTKFile>"
    )
    path.write_text(text)


def pieces_of(pvtu, ranks=None):
    """The pieces of a .pvtu/.pvtp that a parallel writer made, in rank order (a rank
    with an empty piece writes no file: an empty dataset stands in for it)."""
    from pathlib import Path

    from vtkmodules.vtkCommonDataModel import vtkPolyData, vtkUnstructuredGrid

    pvtu = Path(pvtu)
    folder = pvtu.with_suffix("")
    ext = ".vtp" if pvtu.suffix == ".pvtp" else ".vtu"
    files = {int(p.stem.rsplit("_", 1)[1]): p for p in folder.glob(f"*{ext}")}
    count = ranks if ranks is not None else max(files) + 1
    empty = vtkPolyData if ext == ".vtp" else vtkUnstructuredGrid
    return [read(files[k]) if k in files else empty() for k in range(count)]


def write_json(path, data):
    with open(path, "w") as stream:
        json.dump(data, stream, indent=1)
