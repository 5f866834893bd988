"""pvpython insert_and_fetch.py PLUGIN MESH.vtu OUTDIR

Builds two pipelines in ParaView and writes every output port of "Curve Insert"
to OUTDIR, plus OUTDIR/report.json with what ParaView says about the filter:
1. "spline": the .vtu read by ParaView's reader, a Spline Source curve, defaults;
   then "moved": the same filter after the spline's points moved, and
   "moved_fresh": a new filter on the moved curve;
2. "polyline": Plane + Triangulate (polydata), a Poly Line Source, Kind=polyline.
"""

import os
import sys

import _common
from paraview import servermanager
from paraview.simple import (
    Delete,
    Plane,
    PolyLineSource,
    SplineSource,
    Triangulate,
    XMLUnstructuredGridReader,
)

plugin, mesh_file, out_dir = sys.argv[1:4]
report = {"loaded": _common.load_plugin(plugin, globals())}


def fetch_ports(name, proxy):
    """Fetch all three ports through the server manager and write them."""
    ports = []
    for port in range(3):
        data = servermanager.Fetch(proxy, idx=port)
        stem = os.path.join(out_dir, f"{name}_port{port}")
        ports.append({"class": data.GetClassName(), "file": _common.write_dataset(data, stem)})
    algorithm = proxy.GetClientSideObject()  # builtin session: the filter itself
    return {
        "ports": ports,
        "statistics": _common.field_data(algorithm.GetOutputDataObject(0)),
        "fetched_statistics": _common.field_data(servermanager.Fetch(proxy, idx=0)),
    }


def describe(proxy):
    """The filter as ParaView's GUI would show it."""
    sm = proxy.SMProxy
    hints = sm.GetHints()
    menu = hints.FindNestedElementByName("ShowInMenu") if hints is not None else None
    props = ["Kind", "Closed", "MinAngle", "MaxSweeps", "Equidistribution"]
    return {
        "label": sm.GetXMLLabel(),
        "menu": menu.GetAttribute("category") if menu is not None else None,
        "output_ports": [sm.GetOutputPortName(i) for i in range(sm.GetNumberOfOutputPorts())],
        "kind_values": list(proxy.GetProperty("Kind").Available),
        "defaults": {p: sm.GetProperty(p).GetElement(0) for p in props},
        "visibility": {p: proxy.GetProperty(p).SMProperty.GetPanelVisibility() for p in props},
        "has_docs": proxy.GetProperty("MinAngle").SMProperty.GetDocumentation() is not None,
    }


if report["loaded"]:
    reader = XMLUnstructuredGridReader(FileName=[mesh_file])
    spline = SplineSource()
    spline.ParametricFunction = "Spline"
    spline.ParametricFunction.Points = _common.EXAMPLE1_CURVE
    spline.Resolution = 40
    spline_insert = CurveInsert(Mesh=reader, Curve=spline)  # noqa: F821 (made by LoadPlugin)
    report["proxy"] = describe(spline_insert)
    report["spline"] = fetch_ports("spline", spline_insert)
    # Move the curve: the filter re-executes on the unchanged mesh, reusing its checks;
    # a fresh filter on the moved curve is the reference.
    spline.ParametricFunction.Points = _common.MOVED_CURVE
    report["moved"] = fetch_ports("moved", spline_insert)
    fresh = CurveInsert(Mesh=reader, Curve=spline)  # noqa: F821
    report["moved_fresh"] = fetch_ports("moved_fresh", fresh)
    Delete(fresh)
    Delete(spline_insert)

    plane = Plane(Origin=[0, 0, 0], Point1=[1, 0, 0], Point2=[0, 1, 0])
    plane.XResolution = plane.YResolution = 10
    polyline = PolyLineSource(Points=[0.05, 0.3, 0, 0.5, 0.62, 0, 0.95, 0.35, 0])
    polyline_insert = CurveInsert(Mesh=Triangulate(Input=plane), Curve=polyline)  # noqa: F821
    polyline_insert.Kind = "polyline"
    polyline_insert.MinAngle = 20.0
    report["polyline"] = fetch_ports("polyline", polyline_insert)

_common.write_json(os.path.join(out_dir, "report.json"), report)
