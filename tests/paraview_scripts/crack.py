"""pvpython crack.py PLUGIN OUTDIR

"Curve Insert" with its Crack property: Plane (12 x 12) + Triangulate, a
Poly Line Source from the left side to a tip inside inserted with Crack on,
then a second Curve Insert on the first's mesh output that extends the crack
from its tip to the right side.  Writes the mesh and port 0 of both filters
to OUTDIR and OUTDIR/report.json (with the property's default and set value).
"""

import os
import sys

import _common
from paraview import servermanager
from paraview.simple import Delete, Plane, PolyLineSource, Triangulate

plugin, out_dir = sys.argv[1:3]
report = {"loaded": _common.load_plugin(plugin, globals())}
# Plane's points are float32: the tip (0.5, 0.5) is one of them exactly.
CURVES = [[[0.0, 0.4375], [0.5, 0.5]], [[0.5, 0.5], [1.0, 0.5625]]]

if report["loaded"]:
    plane = Plane(Origin=[0, 0, 0], Point1=[1, 0, 0], Point2=[0, 1, 0])
    plane.XResolution = plane.YResolution = 12
    mesh = Triangulate(Input=plane)
    data = servermanager.Fetch(mesh)
    report["mesh"] = _common.write_dataset(data, os.path.join(out_dir, "mesh"))
    report["curves"] = CURVES
    filters = []
    source = mesh
    report["property"] = []
    for k, points in enumerate(CURVES):
        line = PolyLineSource()
        line.Points = [v for x, y in points for v in (x, y, 0.0)]
        f = CurveInsert(Mesh=source, Curve=line)  # noqa: F821
        f.Kind = "polyline"
        if k == 0:
            report["property"].append(int(f.Crack))
        f.Crack = 1
        if k == 0:
            report["property"].append(int(f.Crack))
        data = servermanager.Fetch(f, idx=0)
        report["first" if k == 0 else "second"] = _common.write_dataset(
            data, os.path.join(out_dir, f"out{k}")
        )
        filters.append(f)
        source = f
    for f in reversed(filters):
        Delete(f)

_common.write_json(os.path.join(out_dir, "report.json"), report)
