"""mpirun -np N pvbatch --mpi mpi_kept.py PLUGIN OUTDIR PIECES.pvtu ROW.json LINE.json

Kept interfaces under MPI in ParaView: the .pvtu holds an earlier MPI run's output
(piece k, with its own interface record ``CurveEdges``, on rank k); "Curve Insert"
runs on it with a Poly Line Source as the curve and another as the "Constraints"
input.  Writes port 0 as OUTDIR/port0.pvtu (one piece per rank) and OUTDIR/report.json.
"""

import json
import os
import sys

import paraview.simple as pvs

plugin, out_dir, pieces, row_file, line_file = sys.argv[1:6]
pvs.LoadPlugin(plugin, remote=True, ns=globals())
mesh = pvs.OpenDataFile(pieces)
row = pvs.PolyLineSource()
row.Points = [x for p in json.load(open(row_file)) for x in p]
line = pvs.PolyLineSource()
line.Points = [x for p in json.load(open(line_file)) for x in p]
curve_insert = CurveInsert(Mesh=mesh, Curve=line, Constraints=row)  # noqa: F821
curve_insert.Kind = "polyline"
curve_insert.UpdatePipeline()
writer = pvs.XMLPUnstructuredGridWriter(
    Input=curve_insert, FileName=os.path.join(out_dir, "port0.pvtu")
)
writer.UpdatePipeline()
cells = curve_insert.GetDataInformation().GetNumberOfCells()
with open(os.path.join(out_dir, "report.json"), "w") as stream:
    json.dump({"cells": cells}, stream)
