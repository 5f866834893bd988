"""paraview --script=gui_session.py: the GUI state of docs/images/paraview_gui.png.

Not run by the tests (it needs the GUI, a display and a window grab: apt-get
install x11-apps imagemagick). With the install of docs/paraview.md in place (the
.pth file and PV_PLUGIN_PATH) and the welcome dialog off (ParaView5.11.0.ini,
[General] GeneralSettings.ShowWelcomeDialog=0), from the repository root:

    xvfb-run -a -s "-screen 0 1600x1000x24" bash -c '
        paraview -geometry 1600x1000+0+0 --script=tests/paraview_scripts/gui_session.py &
        sleep 25; xwd -root -silent | convert xwd:- docs/images/paraview_gui.png; kill %1'
"""

import os

from paraview.simple import (
    ColorBy,
    CurveInsert,
    GetActiveViewOrCreate,
    OutputPort,
    Render,
    ResetCamera,
    SetActiveSource,
    Show,
    SplineSource,
    XMLUnstructuredGridReader,
)

ROOT = os.getcwd()  # the GUI runs --script without __file__: start it in the repository root
mesh = XMLUnstructuredGridReader(
    registrationName="example1-coarse.vtu",
    FileName=[os.path.join(ROOT, "pvcurveinsert", "data", "example1-coarse.vtu")],
)
spline = SplineSource(registrationName="SplineSource1")
spline.ParametricFunction = "Spline"
spline.ParametricFunction.Points = [0, 0.5, 0, 0.3, 0.4, 0, 0.7, 0.6, 0, 1, 0.5, 0]
insert = CurveInsert(registrationName="CurveInsert1", Mesh=mesh, Curve=spline)
view = GetActiveViewOrCreate("RenderView")
mesh_display = Show(OutputPort(insert, 0), view)
mesh_display.SetRepresentationType("Surface With Edges")
ColorBy(mesh_display, ("CELLS", "MinAngle"))
mesh_display.SetScalarBarVisibility(view, True)
curve_display = Show(OutputPort(insert, 2), view)
curve_display.AmbientColor = curve_display.DiffuseColor = [0.85, 0.05, 0.05]
curve_display.LineWidth = 4
view.InteractionMode = "2D"
ResetCamera(view)
SetActiveSource(insert)
Render(view)
