"""mpirun -np N pvbatch --mpi mpi_cases.py PLUGIN OUTDIR CASES.json
   pvpython mpi_cases.py PLUGIN OUTDIR CASES.json HOST:PORT   (a client of mpirun pvserver)

Runs each case of CASES.json (a list of {"name", "mesh": "redistribute"|"pvtu",
"file", "curve": "spline"|"every", "points"}) through "Curve Insert" in
ParaView, on every rank, and writes, in OUTDIR/<name>/: the mesh the filter got
(input.pvtu), its three outputs (port0.pvtu, port1.pvtu, port2.pvtp) and the curve
(curve.pvtp). pvbatch runs this script on rank 0 only; the filter runs on all.
OUTDIR/report.json says which cases the filter ran on.
"""

import json
import os
import sys

import paraview.simple as pvs

plugin, out_dir, cases_file = sys.argv[1:4]
if len(sys.argv) > 4:  # a client: the pipeline runs on the server's ranks
    host, port = sys.argv[4].rsplit(":", 1)
    pvs.Connect(host, int(port))
pvs.LoadPlugin(plugin, remote=True, ns=globals())
cases = json.load(open(cases_file))

# A curve made on every rank (a Programmable Source runs on each).
EVERY = """
import numpy as np
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyLine, vtkCellArray
pts = np.array(%r, dtype=float).reshape(-1, 3)
out = self.GetPolyDataOutput()
p = vtkPoints()
for q in pts:
    p.InsertNextPoint(*q)
cells = vtkCellArray()
cells.InsertNextCell(len(pts))
for i in range(len(pts)):
    cells.InsertCellPoint(i)
out.SetPoints(p)
out.SetLines(cells)
"""


def write(proxy, port, path):
    """One file per rank: the pieces as they are on the ranks."""
    kind = pvs.XMLPPolyDataWriter if path.endswith(".pvtp") else pvs.XMLPUnstructuredGridWriter
    writer = kind(Input=pvs.OutputPort(proxy, port), FileName=path)
    writer.UpdatePipeline()
    pvs.Delete(writer)


def run_case(case):
    """One case; a function, since the Programmable Source runs its script in this
    module's namespace (with numpy's names: ``insert`` among them)."""
    folder = os.path.join(out_dir, case["name"])
    os.makedirs(folder, exist_ok=True)
    mesh = pvs.OpenDataFile(case["file"])  # a .pvtu: piece k on rank k
    if case["mesh"] == "redistribute":  # one .vtu, split by ParaView
        mesh = pvs.RedistributeDataSet(Input=mesh)
    if case["curve"] == "spline":  # its points on rank 0 only
        curve = pvs.SplineSource()
        curve.ParametricFunction.Points = case["points"]
    else:
        curve = pvs.ProgrammableSource(
            OutputDataSetType="vtkPolyData", Script=EVERY % case["points"]
        )
    curve_insert = CurveInsert(Mesh=mesh, Curve=curve)  # noqa: F821 (made by LoadPlugin)
    curve_insert.UpdatePipeline()
    write(mesh, 0, os.path.join(folder, "input.pvtu"))
    write(curve, 0, os.path.join(folder, "curve.pvtp"))
    for port, ext in ((0, "pvtu"), (1, "pvtu"), (2, "pvtp")):
        write(curve_insert, port, os.path.join(folder, f"port{port}.{ext}"))
    cells = curve_insert.GetDataInformation().GetNumberOfCells()
    for proxy in (curve_insert, curve, mesh):
        pvs.Delete(proxy)
    print(f"case {case['name']} done", file=sys.stderr, flush=True)
    return cells


def local_filter():
    """The filter as a plain VTK algorithm on this rank alone (one piece): it must run
    serially here, not wait for ranks that never execute it."""
    from vtkmodules.vtkFiltersCore import vtkTriangleFilter
    from vtkmodules.vtkFiltersSources import vtkLineSource, vtkPlaneSource

    from pvcurveinsert.algorithm import CurveInsertFilter

    plane = vtkPlaneSource()
    plane.SetResolution(12, 12)
    triangles = vtkTriangleFilter()
    triangles.SetInputConnection(plane.GetOutputPort())
    line = vtkLineSource()
    line.SetPoint1(-0.4, -0.1, 0.0)
    line.SetPoint2(0.4, 0.2, 0.0)
    f = CurveInsertFilter()
    f.SetInputConnection(0, triangles.GetOutputPort())
    f.SetInputConnection(1, line.GetOutputPort())
    f.Update()
    return f.GetOutputDataObject(0).GetNumberOfCells()


def main():
    report = {case["name"]: run_case(case) for case in cases}
    report["local"] = local_filter()
    with open(os.path.join(out_dir, "report.json"), "w") as stream:
        json.dump(report, stream)


main()
if len(sys.argv) > 4:
    pvs.Disconnect()
