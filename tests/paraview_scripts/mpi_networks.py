"""mpirun -np N pvbatch --mpi mpi_networks.py PLUGIN OUTDIR CASES.json

Curve networks through "Curve Insert" under MPI: each case of CASES.json (a list of
{"name", "file", "curves": [flat xyz lists], "kinds": [0|1 per curve] or null,
"where": "rank0"|"every"}) splits the mesh file with
RedistributeDataSet and makes the curves, one line cell each (with a CurveKind
cell array when "kinds" is given), by a Programmable Source on rank 0 only or on
every rank.  Writes, in OUTDIR/<name>/, what mpi_cases.py writes (input.pvtu,
curve.pvtp, port0.pvtu, port1.pvtu, port2.pvtp), so that mpi_serial.py makes the
serial reference (the filter's properties stay at their defaults, as there), and
OUTDIR/report.json with each case's output cell count.
"""

import json
import os
import sys

import paraview.simple as pvs

plugin, out_dir, cases_file = sys.argv[1:4]
pvs.LoadPlugin(plugin, remote=True, ns=globals())
cases = json.load(open(cases_file))

# The curves as line cells (and CurveKind), on the ranks the case names.
SOURCE = """
from vtkmodules.vtkCommonCore import vtkIntArray, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
from vtkmodules.vtkParallelCore import vtkMultiProcessController
controller = vtkMultiProcessController.GetGlobalController()
rank = controller.GetLocalProcessId() if controller is not None else 0
curves, kinds, where = %r, %r, %r
out = self.GetPolyDataOutput()
if where == "every" or rank == 0:
    points, cells = vtkPoints(), vtkCellArray()
    for flat in curves:
        cells.InsertNextCell(len(flat) // 3)
        for i in range(0, len(flat), 3):
            cells.InsertCellPoint(points.InsertNextPoint(*flat[i : i + 3]))
    out.SetPoints(points)
    out.SetLines(cells)
    if kinds is not None:
        array = vtkIntArray()
        array.SetName("CurveKind")
        for value in kinds:
            array.InsertNextValue(value)
        out.GetCellData().AddArray(array)
"""


def write(proxy, port, path):
    kind = pvs.XMLPPolyDataWriter if path.endswith(".pvtp") else pvs.XMLPUnstructuredGridWriter
    writer = kind(Input=pvs.OutputPort(proxy, port), FileName=path)
    writer.UpdatePipeline()
    pvs.Delete(writer)


def run_case(case):
    folder = os.path.join(out_dir, case["name"])
    os.makedirs(folder, exist_ok=True)
    mesh = pvs.RedistributeDataSet(Input=pvs.OpenDataFile(case["file"]))
    script = SOURCE % (case["curves"], case["kinds"], case["where"])
    curve = pvs.ProgrammableSource(OutputDataSetType="vtkPolyData", Script=script)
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


report = {case["name"]: run_case(case) for case in cases}
with open(os.path.join(out_dir, "report.json"), "w") as stream:
    json.dump(report, stream)
