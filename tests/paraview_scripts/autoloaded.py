"""pvpython autoloaded.py MESH.vtu REPORT.json

The documented install, as a user's pvpython sees it: no LoadPlugin and no
getargspec line here. ``PV_PLUGIN_PATH`` must have loaded the plugin at start-up
and a ``.pth`` file must have made pvcurveinsert importable and patched inspect.
"""

import json
import os
import sys

import paraview.simple as simple
from paraview import servermanager

mesh_file, report_file = sys.argv[1:3]
report = {"autoloaded": hasattr(simple, "CurveInsert")}
if report["autoloaded"]:
    spline = simple.SplineSource()
    spline.ParametricFunction = "Spline"
    spline.ParametricFunction.Points = [0.0, 0.5, 0, 0.3, 0.4, 0, 0.7, 0.6, 0, 1.0, 0.5, 0]
    mesh = simple.XMLUnstructuredGridReader(FileName=[mesh_file])
    insert = simple.CurveInsert(Mesh=mesh, Curve=spline)
    report["cells"] = servermanager.Fetch(insert).GetNumberOfCells()
    report["package"] = os.path.dirname(os.path.realpath(sys.modules["pvcurveinsert"].__file__))
with open(report_file, "w") as stream:
    json.dump(report, stream)
