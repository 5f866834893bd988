"""xvfb-run -a pvpython help_and_colours.py PLUGIN MESH.vtu REPORT.json [IMAGE.png]

What ParaView shows of the filter beyond its properties: the documentation
(short help, long help, description, the hint that puts it in the Properties
panel) and the colour maps the Mesh output's arrays get by default -- colouring
as the GUI does (no forced rescale), categorical arrays with their labels and
MinAngle on its fixed range. With IMAGE, renders the result coloured by
CellStatus with ParaView's categorical legend.
"""

import sys

import _common
from paraview import servermanager
from paraview.simple import (
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    GetScalarBar,
    OutputPort,
    Render,
    SaveScreenshot,
    Show,
    SplineSource,
    XMLUnstructuredGridReader,
)

plugin, mesh_file, report_file = sys.argv[1:4]
image = sys.argv[4] if len(sys.argv) > 4 else None
report = {"loaded": _common.load_plugin(plugin, globals())}
if report["loaded"]:
    proto = servermanager.ProxyManager().GetPrototypeProxy("filters", "CurveInsert")
    doc = proto.GetDocumentation()
    hints = proto.GetHints()
    report["short_help"] = doc.GetShortHelp()
    report["long_help"] = doc.GetLongHelp()
    report["description"] = doc.GetDescription()
    report["panel_hint"] = bool(
        hints is not None and hints.FindNestedElementByName("ShowProxyDocumentationInPanel")
    )
    report["help_text"] = CurveInsert.__doc__  # noqa: F821 (made by LoadPlugin)

    reader = XMLUnstructuredGridReader(FileName=[mesh_file])
    spline = SplineSource()
    spline.ParametricFunction = "Spline"
    spline.ParametricFunction.Points = _common.EXAMPLE1_CURVE
    insert = CurveInsert(Mesh=reader, Curve=spline)  # noqa: F821
    view = GetActiveViewOrCreate("RenderView")
    display = Show(OutputPort(insert, 0), view)
    luts = {}
    for association, name in (
        ("CELLS", "MinAngle"),
        ("CELLS", "CellStatus"),
        ("POINTS", "PointStatus"),
    ):
        # What the GUI's colour toolbar does: colour, then rescale only if the LUT allows it.
        display.SetScalarColoring(name, servermanager.GetAssociationFromString(association))
        display.RescaleTransferFunctionToDataRange(False, False)
        lut = GetColorTransferFunction(name)
        points = list(lut.RGBPoints)
        luts[name] = {
            "categorical": int(lut.InterpretValuesAsCategories),
            "annotations": list(lut.Annotations),
            "indexed_colors": list(lut.IndexedColors),
            "range": [points[0], points[-4]] if points else [],
            "rescale": str(lut.AutomaticRescaleRangeMode),
        }
    report["luts"] = luts
    if image:
        view.ViewSize = [1200, 1000]
        view.OrientationAxesVisibility = 0
        view.Background = [1.0, 1.0, 1.0]
        if hasattr(view, "UseColorPaletteForBackground"):
            view.UseColorPaletteForBackground = 0
        display.SetRepresentationType("Surface With Edges")
        display.EdgeColor = [0.35, 0.35, 0.35]
        display.SetScalarColoring("CellStatus", servermanager.GetAssociationFromString("CELLS"))
        display.SetScalarBarVisibility(view, True)
        curve = Show(OutputPort(insert, 2), view)
        curve.AmbientColor = curve.DiffuseColor = [0.89, 0.1, 0.11]
        curve.LineWidth = 4.0
        bar = GetScalarBar(GetColorTransferFunction("CellStatus"), view)
        bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
        bar.TitleFontSize = bar.LabelFontSize = 20
        view.InteractionMode = "2D"
        view.ResetCamera()
        Render(view)
        SaveScreenshot(image, view, ImageResolution=[1200, 1000])
_common.write_json(report_file, report)
