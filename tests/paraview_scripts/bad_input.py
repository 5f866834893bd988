"""pvpython bad_input.py PLUGIN REPORT.json

Feeds "Curve Insert" a quad mesh (a Plane without Triangulate). The filter must
fail with its message in ParaView's output (stderr here) and empty outputs.
Also usable without pvcurveinsert on PYTHONPATH: then the plugin must not load.
"""

import sys

import _common
from paraview import servermanager
from paraview.simple import Plane, SplineSource

plugin, report_file = sys.argv[1:3]
report = {"loaded": _common.load_plugin(plugin, globals())}
if report["loaded"]:
    spline = SplineSource()
    spline.ParametricFunction = "Spline"
    spline.ParametricFunction.Points = [-0.4, 0.0, 0.0, 0.0, 0.1, 0.0, 0.4, 0.0, 0.0]
    insert = CurveInsert(Mesh=Plane(), Curve=spline)  # noqa: F821 (made by LoadPlugin)
    insert.UpdatePipeline()
    report["cells"] = [servermanager.Fetch(insert, idx=p).GetNumberOfCells() for p in range(3)]
    report["points"] = [servermanager.Fetch(insert, idx=p).GetNumberOfPoints() for p in range(3)]
_common.write_json(report_file, report)
