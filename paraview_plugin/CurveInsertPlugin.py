"""ParaView plugin: the "Curve Insert" filter (Filters > pvcurveinsert > Curve Insert).

Load it with Tools > Manage Plugins > Load New..., or put this folder on
``PV_PLUGIN_PATH``. ParaView's own Python must be able to import the
``pvcurveinsert`` package: put the folder that contains the package on
``PYTHONPATH`` (never a virtualenv's site-packages: its VTK would shadow
ParaView's). The filter itself is :class:`pvcurveinsert.algorithm.CurveInsertFilter`;
this file only describes its properties to ParaView.
"""

import importlib.util
import inspect
import sys

# ParaView 5.11's plugin helpers call inspect.getargspec, removed in Python 3.11.
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec

if importlib.util.find_spec("pvcurveinsert") is None:
    _msg = (
        "Curve Insert plugin: the Python package 'pvcurveinsert' is not importable from "
        f"ParaView's Python ({sys.version.split()[0]}); start ParaView with the folder that "
        "contains the pvcurveinsert package on PYTHONPATH (for example "
        "PYTHONPATH=/path/to/pvcurveinsert-checkout paraview), not a virtualenv's site-packages."
    )
    raise RuntimeError(_msg)

from paraview.util.vtkAlgorithm import smdomain, smhint, smproperty, smproxy  # noqa: E402

from pvcurveinsert.algorithm import CurveInsertFilter  # noqa: E402
from pvcurveinsert.core.options import Options  # noqa: E402

paraview_plugin_name = "CurveInsert"
paraview_plugin_version = "0.1.0"

_D = Options()


def _doc(text):
    return f"<Documentation>{text}</Documentation>"


def _advanced(advanced):
    return ' panel_visibility="advanced"' if advanced else ""


def _string_list(name, default, values, doc, advanced=False):
    strings = "".join(f'<String value="{v}"/>' for v in values)
    return (
        f'<StringVectorProperty name="{name}" command="Set{name}" number_of_elements="1" '
        f'default_values="{default}"{_advanced(advanced)}>'
        f'<StringListDomain name="list">{strings}</StringListDomain>{_doc(doc)}'
        "</StringVectorProperty>"
    )


def _double(name, default, low, high, doc, advanced=False):
    return (
        f'<DoubleVectorProperty name="{name}" command="Set{name}" number_of_elements="1" '
        f'default_values="{default!r}"{_advanced(advanced)}>'
        f'<DoubleRangeDomain name="range" min="{low!r}" max="{high!r}"/>{_doc(doc)}'
        "</DoubleVectorProperty>"
    )


def _int(name, default, low, high, doc, advanced=False):
    return (
        f'<IntVectorProperty name="{name}" command="Set{name}" number_of_elements="1" '
        f'default_values="{default}"{_advanced(advanced)}>'
        f'<IntRangeDomain name="range" min="{low}" max="{high}"/>{_doc(doc)}'
        "</IntVectorProperty>"
    )


def _checkbox(name, default, doc, advanced=False):
    return (
        f'<IntVectorProperty name="{name}" command="Set{name}" number_of_elements="1" '
        f'default_values="{int(default)}"{_advanced(advanced)}>'
        f'<BooleanDomain name="bool"/>{_doc(doc)}</IntVectorProperty>'
    )


_CLOSED = (
    '<IntVectorProperty name="Closed" command="SetClosed" number_of_elements="1" '
    'default_values="-1"><EnumerationDomain name="enum">'
    '<Entry value="-1" text="Auto"/><Entry value="0" text="Open"/>'
    '<Entry value="1" text="Closed"/></EnumerationDomain>'
    + _doc(
        "Auto: a curve whose first and last points coincide is closed (periodic); "
        "Open or Closed force it."
    )
    + "</IntVectorProperty>"
)

# Panel order is the order of this list; advanced ones show behind the gear button.
_PROPERTIES = "".join(
    [
        _string_list(
            "Kind",
            _D.kind,
            ("spline", "polyline"),
            "spline: a smooth cubic spline through the curve's points. polyline: straight "
            "pieces, every input point kept as a corner vertex.",
        ),
        _CLOSED,
        _double(
            "LengthScaleFactor",
            _D.length_scale_factor,
            0.25,
            4.0,
            "Spacing of the new curve vertices, as a multiple of the mesh length scale "
            "(eq. 1 of Zaide and Ollivier-Gooch).",
        ),
        _double(
            "RemovalFactor",
            _D.removal_factor,
            0.0,
            2.0,
            "Mesh vertices closer to the curve than this many length scales are removed "
            "before the curve points are inserted (the paper uses 0.5).",
        ),
        _checkbox("Smooth", _D.smooth, "Smooth the vertices next to the curve."),
        _checkbox("Refine", _D.refine, "Refine cells below Min Angle near the curve."),
        _double(
            "MinAngle",
            _D.min_angle,
            0.0,
            33.0,
            "Refinement target: smallest angle, degrees (25.65 is the guaranteed bound).",
        ),
        _string_list(
            "Equidistribution",
            _D.equidistribution,
            ("gauss-seidel", "exact"),
            "How the curve vertices are equidistributed: the paper's Gauss-Seidel "
            "iteration or an exact solve.",
            advanced=True,
        ),
        _double(
            "EquidistributionTolerance",
            _D.equidistribution_tolerance,
            1e-6,
            0.1,
            "Gauss-Seidel stops when the total relative movement is below this.",
            advanced=True,
        ),
        _int(
            "MaxSweeps",
            _D.max_sweeps,
            0,
            100000,
            "Maximum Gauss-Seidel sweeps.",
            advanced=True,
        ),
        _int(
            "MaxRefinementPoints",
            _D.max_refinement_points,
            0,
            1000000,
            "Maximum number of points refinement may add.",
            advanced=True,
        ),
        _string_list(
            "CellDataTransfer",
            _D.cell_data_transfer,
            ("conservative", "parent"),
            "Cell data of the new cells: conservative (exact overlaps: area-weighted means "
            "for floats, the largest overlap for ids) or parent (the cell under the centroid).",
            advanced=True,
        ),
    ]
)

_OUTPUT_PORTS = (
    '<OutputPort name="Mesh" index="0"/>'
    '<OutputPort name="Annotated Input" index="1"/>'
    '<OutputPort name="Curve" index="2"/>'
)


@smproxy.filter(name="CurveInsert", label="Curve Insert")
@smhint.xml('<ShowInMenu category="pvcurveinsert"/>')
@smproperty.xml(_OUTPUT_PORTS + _PROPERTIES)
@smproperty.input(name="Curve", port_index=1)
@smdomain.datatype(dataTypes=["vtkPolyData"], composite_data_supported=False)
@smdomain.xml(
    _doc("The curve: polylines (Spline Source, Poly Line Source, Line Source) or points.")
)
@smproperty.input(name="Mesh", port_index=0)
@smdomain.datatype(dataTypes=["vtkUnstructuredGrid", "vtkPolyData"], composite_data_supported=False)
@smdomain.xml(_doc("The 2D triangle mesh (apply Triangulate first to other cells)."))
class CurveInsert(CurveInsertFilter):
    """Insert a curve (Spline Source, Poly Line Source, Line Source, any polylines) into a
    2D triangle mesh as a chain of edges, changing only the cells near it."""
