"""pvpython networks.py PLUGIN OUTDIR

"Curve Insert" on a curve network in one call: Plane (8 x 8) + Triangulate,
and as the curve two Poly Line Sources joined by Append Geometry (one line
cell each):
1. "plus": two crossing straight lines (a '+'), Kind=polyline for both;
2. "kinds": a wave and a zig-zag, with a cell array CurveKind = (0, 1) made
   by a Programmable Filter: the wave a spline, the zig-zag a polyline, the
   filter's Kind left at its default.
Writes ports 0 and 2 of both to OUTDIR and OUTDIR/report.json.
"""

import os
import sys

import _common
from paraview import servermanager
from paraview.simple import (
    AppendGeometry,
    Delete,
    Plane,
    PolyLineSource,
    ProgrammableFilter,
    Triangulate,
)

PLUS = ([0.0, 0.47, 0.0, 1.0, 0.53, 0.0], [0.52, 0.0, 0.0, 0.46, 1.0, 0.0])
WAVE = [0.0, 0.5, 0.0, 0.3, 0.42, 0.0, 0.6, 0.58, 0.0, 1.0, 0.5, 0.0]
ZIGZAG = [0.2, 0.0, 0.0, 0.45, 0.3, 0.0, 0.3, 0.6, 0.0, 0.5, 1.0, 0.0]
KINDS = """
from vtkmodules.vtkCommonCore import vtkIntArray
out = self.GetPolyDataOutput()
out.ShallowCopy(self.GetPolyDataInput())
kinds = vtkIntArray()
kinds.SetName("CurveKind")
for value in (0, 1):
    kinds.InsertNextValue(value)
out.GetCellData().AddArray(kinds)
"""

plugin, out_dir = sys.argv[1:3]
report = {"loaded": _common.load_plugin(plugin, globals())}


def network(*point_lists):
    sources = []
    for points in point_lists:
        source = PolyLineSource()
        source.Points = points
        sources.append(source)
    return AppendGeometry(Input=sources)


def run(name, mesh, curve, **properties):
    f = CurveInsert(Mesh=mesh, Curve=curve)  # noqa: F821
    for key, value in properties.items():
        setattr(f, key, value)
    files = {}
    for port in (0, 2):
        data = servermanager.Fetch(f, idx=port)
        files[port] = _common.write_dataset(data, os.path.join(out_dir, f"{name}_port{port}"))
    Delete(f)
    return files


if report["loaded"]:
    plane = Plane(Origin=[0, 0, 0], Point1=[1, 0, 0], Point2=[0, 1, 0])
    plane.XResolution = plane.YResolution = 8
    mesh = Triangulate(Input=plane)
    report["plus"] = run("plus", mesh, network(*PLUS), Kind="polyline")
    kinds = ProgrammableFilter(Input=network(WAVE, ZIGZAG))
    kinds.OutputDataSetType = "Same as Input"
    kinds.Script = KINDS
    report["kinds"] = run("kinds", mesh, kinds)

_common.write_json(os.path.join(out_dir, "report.json"), report)
