"""ParaView plugin: the "Curve Insert" filter (Filters > pvcurveinsert > Curve Insert).

It ships inside the package, so that a wheel install has it too; this folder
must hold no other ``.py`` file (ParaView loads every one on
``PV_PLUGIN_PATH``). ``pvcurveinsert paraview-setup`` makes ParaView's own
Python import the package and prints this file's path; then load it with
Tools > Manage Plugins > Load New..., or put this folder on ``PV_PLUGIN_PATH``.
The filter itself is :class:`pvcurveinsert.algorithm.CurveInsertFilter`; this
file describes its properties (one per entry of the option schema
:data:`pvcurveinsert.core.options.OPTIONS`) and documentation to ParaView, and gives the
output arrays default colour maps (:func:`_colour_defaults`).
"""

import importlib.util
import inspect
import json
import sys
from xml.sax.saxutils import escape, quoteattr

# ParaView 5.11's plugin helpers call inspect.getargspec, removed in Python 3.11.
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec

if importlib.util.find_spec("pvcurveinsert") is None:
    _msg = (
        "Curve Insert plugin: the Python package 'pvcurveinsert' is not importable from "
        f"ParaView's Python ({sys.version.split()[0]}); run 'pvcurveinsert paraview-setup', or "
        "start ParaView with the folder that contains the pvcurveinsert package on PYTHONPATH "
        "(for example PYTHONPATH=/path/to/pvcurveinsert-checkout paraview), not a virtualenv's "
        "site-packages."
    )
    raise RuntimeError(_msg)

from paraview.util.vtkAlgorithm import smdomain, smhint, smproperty, smproxy  # noqa: E402

from pvcurveinsert.algorithm import CurveInsertFilter  # noqa: E402
from pvcurveinsert.categories import CATEGORIES, REGION, hex_rgb, region_categories  # noqa: E402
from pvcurveinsert.core import names  # noqa: E402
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

# The filter's help: its first line is ParaView's short help (status bar, menus), its
# first paragraph the long help (tooltips), the whole the description shown at the top of
# the Properties panel and by pvpython's help(CurveInsert).
_HELP = """Insert a curve into a 2D triangle mesh as a chain of mesh edges.

Inserts the curve of the Curve input (a Spline Source, Poly Line Source, Line or any
polylines) into the triangle mesh of the Mesh input, changing only the cells near the curve:
everywhere else the output is the input, bit for bit (Zaide and Ollivier-Gooch's method).

Outputs: Mesh, the new mesh (PointStatus: unchanged, moved, on curve, refinement; CellStatus:
unchanged or new/modified; MinAngle in degrees; the input's own arrays carried over;
statistics as field data); Annotated Input, the input with LengthScale and the Removed
vertices; Curve, the inserted curve as a polyline. Colour the Mesh by MinAngle to check
quality: its colour map starts at 20 degrees, so poor cells stand out. Errors (a quad cell,
a curve outside the mesh) appear in Output Messages and leave all outputs empty."""


def _documentation(text):
    """A proxy's Documentation element: short help, long help and description from ``text``."""
    short = text.split("\n", 1)[0].strip()
    paragraphs = [" ".join(p.split()) for p in text.split("\n\n")]
    long_help = paragraphs[1] if len(paragraphs) > 1 else short
    body = "\n\n".join(paragraphs)
    return (
        f"<Documentation short_help={quoteattr(short)} long_help={quoteattr(long_help)}>"
        f"{escape(body)}</Documentation>"
    )


_OUTPUT_PORTS = (
    '<OutputPort name="Mesh" index="0"/>'
    '<OutputPort name="Annotated Input" index="1"/>'
    '<OutputPort name="Curve" index="2"/>'
)


@smproxy.filter(name="CurveInsert", label="Curve Insert")
@smhint.xml('<ShowInMenu category="pvcurveinsert"/>')
@smhint.xml("<ShowProxyDocumentationInPanel/>")
@smproperty.xml(_documentation(_HELP))
@smproperty.xml(_OUTPUT_PORTS + _PROPERTIES)
@smproperty.input(name="Constraints", port_index=2)
@smdomain.datatype(dataTypes=["vtkPolyData"], composite_data_supported=False)
@smhint.xml("<Optional/>")
@smdomain.xml(
    _doc(
        "Optional: interfaces to keep, polylines along mesh edges matched by exact coordinates "
        "(the Curve output of an earlier Curve Insert, or edges from another mesher). The "
        "interfaces recorded in the mesh by earlier runs are kept without it."
    )
)
@smproperty.input(name="Curve", port_index=1)
@smdomain.datatype(dataTypes=["vtkPolyData"], composite_data_supported=False)
@smdomain.xml(
    _doc(
        "The curve: polylines (Spline Source, Poly Line Source, Line Source) or points. Each "
        "line cell is one curve; several (Append Geometry) are inserted together as a network. "
        "An optional cell array CurveKind (0 or spline, 1 or polyline) gives each line's kind "
        "in place of Kind."
    )
)
@smproperty.input(name="Mesh", port_index=0)
@smdomain.datatype(dataTypes=["vtkUnstructuredGrid", "vtkPolyData"], composite_data_supported=False)
@smdomain.xml(_doc("The 2D triangle mesh (apply Triangulate first to other cells)."))
class CurveInsert(CurveInsertFilter):
    __doc__ = _HELP


# ---------------------------------------------------------------------------------- colours

_MIN_ANGLE_RANGE = (20.0, 60.0)  # degrees: the quality-check range of pvcurveinsert.plotting
_VIRIDIS = (  # a few stops of matplotlib's viridis, as RGB in 0..1
    (0.267, 0.005, 0.329),
    (0.229, 0.322, 0.546),
    (0.128, 0.567, 0.551),
    (0.369, 0.789, 0.383),
    (0.993, 0.906, 0.144),
)
_REGION_IDS = 10  # Region ids annotated in advance (ParaView colours only annotated values)


def _categorical(entries):
    """A categorical lookup table: values with labels and colours."""
    return {
        "IndexedLookup": 1,  # the Color Map Editor's "Interpret Values As Categories"
        "Annotations": [x for value, label, _ in entries for x in (str(value), label)],
        "IndexedColors": [c for _, _, color in entries for c in hex_rgb(color)],
    }


def _colour_defaults():
    """ParaView settings: default colour maps for the arrays of the Mesh output, by name.

    ``CellStatus``, ``PointStatus`` and ``Region`` become categorical with
    their labels and the colours of :mod:`pvcurveinsert.categories` (the same
    as the PyVista pictures'); ``MinAngle`` gets viridis on a fixed 20-60
    degree range that is never rescaled automatically, so that poor cells
    stand out instead of the whole mesh's spread.  They go in as the
    lowest-priority settings: a user's own saved defaults for these names win.
    """
    tables = {name: {"PVLookupTable": _categorical(cats)} for name, cats in CATEGORIES.items()}
    regions = region_categories(range(_REGION_IDS))
    tables[REGION] = {"PVLookupTable": _categorical(regions)}
    low, high = _MIN_ANGLE_RANGE
    stops = [low + (high - low) * k / (len(_VIRIDIS) - 1) for k in range(len(_VIRIDIS))]
    tables[names.MIN_ANGLE] = {
        "Title": "MinAngle (degrees)",
        "PVLookupTable": {
            "RGBPoints": [x for t, rgb in zip(stops, _VIRIDIS, strict=True) for x in (t, *rgb)],
            "AutomaticRescaleRangeMode": -1,  # "Never"
        },
    }
    return {"array_lookup_tables": tables}


def _install_colour_defaults():
    # Cosmetic only: a ParaView without these settings still runs the filter.
    try:
        from paraview.modules.vtkRemotingServerManager import vtkSMSettings
    except ImportError:
        return False
    return bool(
        vtkSMSettings.GetInstance().AddCollectionFromString(json.dumps(_colour_defaults()), 0.0)
    )


_install_colour_defaults()
