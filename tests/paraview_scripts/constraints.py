"""pvpython constraints.py PLUGIN OUTDIR

"Curve Insert" with its optional third input: Plane (4 x 4) + Triangulate, a
Poly Line Source along the mesh row y = 0.5 as "Constraints", a line near it
as the curve; then a second Curve Insert on the first's mesh output (the
interfaces recorded in it are kept with no Constraints input), and a third on
the second's, a spline across the domain and all three interfaces.  Writes port 0 of each to
OUTDIR and OUTDIR/report.json.
"""

import os
import sys

import _common
from paraview import servermanager
from paraview.simple import Delete, Plane, PolyLineSource, Triangulate

plugin, out_dir = sys.argv[1:3]
report = {"loaded": _common.load_plugin(plugin, globals())}

if report["loaded"]:
    plane = Plane(Origin=[0, 0, 0], Point1=[1, 0, 0], Point2=[0, 1, 0])
    plane.XResolution = plane.YResolution = 4
    mesh = Triangulate(Input=plane)
    row = PolyLineSource()
    row.Points = [x for k in range(5) for x in (0.25 * k, 0.5, 0.0)]
    curve = PolyLineSource()
    curve.Points = [0.1, 0.6, 0.0, 0.9, 0.62, 0.0]
    first = CurveInsert(Mesh=mesh, Curve=curve, Constraints=row)  # noqa: F821
    first.Kind = "polyline"
    sm = first.SMProxy
    report["inputs"] = [p for p in ("Mesh", "Curve", "Constraints") if sm.GetProperty(p)]
    data = servermanager.Fetch(first, idx=0)
    report["first"] = _common.write_dataset(data, os.path.join(out_dir, "first"))
    later = PolyLineSource()
    later.Points = [0.1, 0.4, 0.0, 0.9, 0.38, 0.0]
    second = CurveInsert(Mesh=first, Curve=later)  # noqa: F821
    second.Kind = "polyline"
    data = servermanager.Fetch(second, idx=0)
    report["second"] = _common.write_dataset(data, os.path.join(out_dir, "second"))
    across = PolyLineSource()
    across.Points = [0.55, 0.0, 0.0, 0.57, 1.0, 0.0]
    third = CurveInsert(Mesh=second, Curve=across)  # noqa: F821
    third.Kind = "spline"
    data = servermanager.Fetch(third, idx=0)
    report["third"] = _common.write_dataset(data, os.path.join(out_dir, "third"))
    Delete(third)
    Delete(second)
    Delete(first)

_common.write_json(os.path.join(out_dir, "report.json"), report)
