"""xvfb-run -a pvpython screenshot.py PLUGIN MESH.vtu IMAGE.png

Renders Example 1 after "Curve Insert": the new mesh coloured by MinAngle with
its edges, the inserted curve on top in red, saved by ParaView itself.
"""

import sys

import _common
from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    GetScalarBar,
    OutputPort,
    Render,
    SaveScreenshot,
    Show,
    SplineSource,
    Text,
    XMLUnstructuredGridReader,
)

plugin, mesh_file, image = sys.argv[1:4]
if not _common.load_plugin(plugin, globals()):
    sys.exit("plugin did not load")
reader = XMLUnstructuredGridReader(FileName=[mesh_file])
spline = SplineSource()
spline.ParametricFunction = "Spline"
spline.ParametricFunction.Points = _common.EXAMPLE1_CURVE
insert = CurveInsert(Mesh=reader, Curve=spline)  # noqa: F821 (made by LoadPlugin)

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1200, 1000]
view.OrientationAxesVisibility = 0
view.Background = [1.0, 1.0, 1.0]
if hasattr(view, "UseColorPaletteForBackground"):
    view.UseColorPaletteForBackground = 0

mesh_display = Show(OutputPort(insert, 0), view)
mesh_display.SetRepresentationType("Surface With Edges")
mesh_display.EdgeColor = [0.15, 0.15, 0.15]
ColorBy(mesh_display, ("CELLS", "MinAngle"))
lut = GetColorTransferFunction("MinAngle")
lut.ApplyPreset("Viridis (matplotlib)", True)
lut.RescaleTransferFunction(20.0, 60.0)
mesh_display.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title = "MinAngle (degrees)"
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
bar.WindowLocation = "Any Location"
bar.Position = [0.86, 0.25]
bar.ScalarBarLength = 0.5
bar.RangeLabelFormat = "%.0f"

curve_display = Show(OutputPort(insert, 2), view)
curve_display.ColorArrayName = ["POINTS", ""]
curve_display.AmbientColor = curve_display.DiffuseColor = [0.85, 0.05, 0.05]
curve_display.LineWidth = 5.0
curve_display.RenderLinesAsTubes = 1
curve_display.SetRepresentationType("Wireframe")

title = Text(Text="Curve Insert (ParaView 5.11): Example 1, cells coloured by MinAngle")
title_display = Show(title, view)
title_display.Color = [0.0, 0.0, 0.0]
title_display.FontSize = 14
title_display.WindowLocation = "Upper Center"

view.InteractionMode = "2D"
view.CameraViewUp = [0.0, 1.0, 0.0]
Render(view)  # the first Render resets the camera: frame the unit square after it
view.CameraPosition = [0.62, 0.5, 3.0]  # the square left of centre, the colour bar right
view.CameraFocalPoint = [0.62, 0.5, 0.0]
view.CameraParallelScale = 0.58
Render(view)
SaveScreenshot(image, view, ImageResolution=[1200, 1000])
