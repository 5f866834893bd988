"""ParaView plugin: the "Curve Insert" filter (Filters > pvcurveinsert > Curve Insert).

Load it with Tools > Manage Plugins > Load New..., or put this folder on
``PV_PLUGIN_PATH``. ParaView's own Python must be able to import the
``pvcurveinsert`` package: put the folder that contains the package on
``PYTHONPATH`` (never a virtualenv's site-packages: its VTK would shadow
ParaView's). The filter itself is :class:`pvcurveinsert.algorithm.CurveInsertFilter`;
this file only describes its properties to ParaView, one per entry of the option schema
:data:`pvcurveinsert.core.options.OPTIONS` (name, label, default, range or choices, doc).
"""

import importlib.util
import inspect
import sys
from xml.sax.saxutils import escape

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
from pvcurveinsert.core.options import OPTIONS  # noqa: E402

paraview_plugin_name = "CurveInsert"
paraview_plugin_version = "0.1.0"


# The panel's words for False and True of an on/off/auto option.
_ENUMERATION_TEXT = {"closed": ("Open", "Closed")}


def _doc(text):
    return f"<Documentation>{escape(text)}</Documentation>"


def _attributes(spec, default):
    """The attributes every property of an option has (name, command, default, label)."""
    advanced = ' panel_visibility="advanced"' if spec.advanced else ""
    return (
        f'name="{spec.vtk}" label="{escape(spec.label)}" command="Set{spec.vtk}" '
        f'number_of_elements="1" default_values="{default}"{advanced}'
    )


def _property(spec):
    """The XML of one option of the schema; its domain is the schema's range or choices."""
    if spec.choices:
        strings = "".join(f'<String value="{escape(v)}"/>' for v in spec.choices)
        return (
            f"<StringVectorProperty {_attributes(spec, escape(spec.default))}>"
            f'<StringListDomain name="list">{strings}</StringListDomain>{_doc(spec.doc)}'
            "</StringVectorProperty>"
        )
    if spec.type is bool and spec.optional:  # -1 is None: decided from the input
        no, yes = _ENUMERATION_TEXT.get(spec.name, ("False", "True"))
        entries = f'<Entry value="-1" text="Auto"/><Entry value="0" text="{no}"/>'
        entries += f'<Entry value="1" text="{yes}"/>'
        default = -1 if spec.default is None else int(spec.default)
        return (
            f"<IntVectorProperty {_attributes(spec, default)}>"
            f'<EnumerationDomain name="enum">{entries}</EnumerationDomain>{_doc(spec.doc)}'
            "</IntVectorProperty>"
        )
    if spec.type is bool:
        return (
            f"<IntVectorProperty {_attributes(spec, int(spec.default))}>"
            f'<BooleanDomain name="bool"/>{_doc(spec.doc)}</IntVectorProperty>'
        )
    kind = "Double" if spec.type is float else "Int"
    bounds = f'min="{spec.low!r}"' + ("" if spec.high is None else f' max="{spec.high!r}"')
    return (
        f"<{kind}VectorProperty {_attributes(spec, repr(spec.default))}>"
        f'<{kind}RangeDomain name="range" {bounds}/>{_doc(spec.doc)}'
        f"</{kind}VectorProperty>"
    )


# Every option of the schema, the panel's order: the default ones, then the advanced
# ones (behind the gear button), each group in the schema's order.
_PROPERTIES = "".join(_property(spec) for spec in sorted(OPTIONS, key=lambda spec: spec.advanced))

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
