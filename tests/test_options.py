"""The option schema, and every front checked against it: names, defaults, ranges, choices.

Each ``*_drift`` function compares one front with a schema and lists what
differs; the fronts are made from :data:`OPTIONS` when the package is imported,
so the tests that feed them a changed schema (a default, a range, a choice, a
new option) show that each check fails when a front drifts.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import inspect
import io
import json
import re
import subprocess
import sys
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from test_paraview import PLUGIN, package_path, paraview_env, pvpython  # noqa: F401 (fixtures)

from pvcurveinsert import cli
from pvcurveinsert.algorithm import CurveInsertFilter
from pvcurveinsert.api import insert_curve
from pvcurveinsert.core.errors import InvalidOptionError
from pvcurveinsert.core.options import (
    OPTIONS,
    Options,
    OptionSpec,
    markdown_table,
    numpydoc_parameters,
)

ROOT = Path(__file__).resolve().parents[1]
# insert_curve's keywords that are not options of the engine.
NOT_OPTIONS = ("mesh", "curve", "constraints", "progress_bar", "return_result")
# The filter's Set/Get methods that are not one option's.
FILTER_METHODS = {"SetOptions", "GetOptions", "GetOutput"}


# ----------------------------------------------------------------------------- probes


def probes(spec: OptionSpec) -> tuple[list, list]:
    """Values the schema accepts (its bounds, its default) and values just outside it."""
    if spec.choices:
        return list(spec.choices), ["not-a-choice"]
    if spec.type is bool:
        good = [True, False, None] if spec.optional else [True, False]
        return good, ["yes"]
    step = 1 if spec.type is int else 1e-3
    good = [spec.default, spec.type(spec.low)]
    bad = [spec.type(spec.low) - step * max(abs(spec.low), 1)]
    if spec.high is not None:
        good.append(spec.type(spec.high))
        bad.append(spec.type(spec.high) + step * max(abs(spec.high), 1))
    return good, bad


def accepted(make, value) -> bool:
    try:
        make(value)
    except InvalidOptionError:
        return False
    return True


def acceptance_drift(front: str, spec: OptionSpec, make) -> list[str]:
    """Where ``make(value)`` (raising InvalidOptionError to refuse) disagrees with the schema."""
    good, bad = probes(spec)
    drift = [f"{front}: {spec.name}={v!r} refused" for v in good if not accepted(make, v)]
    return drift + [f"{front}: {spec.name}={v!r} accepted" for v in bad if accepted(make, v)]


# ----------------------------------------------------------------------------- the fronts


def options_drift(schema) -> list[str]:
    """The dataclass: its fields, defaults and validation."""
    names = [f.name for f in dataclasses.fields(Options)]
    drift = [] if names == [s.name for s in schema] else [f"Options fields {names}"]
    defaults = Options()
    for spec in schema:
        if spec.name not in names:
            continue
        if getattr(defaults, spec.name) != spec.default:
            drift.append(f"Options: {spec.name} defaults to {getattr(defaults, spec.name)!r}")
        drift += acceptance_drift("Options", spec, lambda v, n=spec.name: Options(**{n: v}))
    return drift


def _annotation(spec: OptionSpec) -> str:
    one = spec.type.__name__ + (" | None" if spec.optional else "")
    return f"{one} | Sequence[{one}]" if spec.per_curve else one


def signature_drift(schema, func=insert_curve) -> list[str]:
    """``insert_curve``: one keyword-only parameter per option, in order, typed, documented."""
    params = inspect.signature(func).parameters
    options = [p for name, p in params.items() if name not in NOT_OPTIONS]
    drift = []
    if [p.name for p in options] != [s.name for s in schema]:
        drift.append(f"insert_curve keywords {[p.name for p in options]}")
    for spec in schema:
        p = params.get(spec.name)
        if p is None:
            continue
        if p.kind is not inspect.Parameter.KEYWORD_ONLY:
            drift.append(f"insert_curve: {spec.name} is not keyword-only")
        if p.default != spec.default or type(p.default) is not type(spec.default):
            drift.append(f"insert_curve: {spec.name} defaults to {p.default!r}")
        if p.annotation != _annotation(spec):
            drift.append(f"insert_curve: {spec.name} is annotated {p.annotation!r}")
    if numpydoc_parameters(specs=tuple(schema)) not in (func.__doc__ or ""):
        drift.append("insert_curve's docstring does not list the schema's options")
    return drift


def _insert_parser() -> argparse.ArgumentParser:
    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices["insert"]


def _cli_options(args: list[str]) -> Options:
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            parsed = _insert_parser().parse_args(["m.vtu", "c.csv", "-o", "o.vtu", *args])
    except SystemExit as exc:  # argparse refused it (a choice, a type)
        raise InvalidOptionError(f"argparse refused {args}") from exc
    return Options(**cli.option_values(parsed))


def _flags_for(spec: OptionSpec, value) -> list[str]:
    """The command line that asks for ``value`` (None: no flag; a bool: the flag or none)."""
    if spec.type is bool:
        if value is not None and not isinstance(value, bool):
            raise InvalidOptionError("a flag takes no value")  # cannot be asked for
        if spec.optional:
            return [] if value is None else [spec.cli[0] if value else spec.cli[1]]
        return [] if value == spec.default else list(spec.cli)
    return [spec.cli[0], str(value)]


def cli_drift(schema) -> list[str]:
    """The command line: a flag per option, its default, its accepted values."""
    parser = _insert_parser()
    group = next(g for g in parser._action_groups if g.title.startswith("insertion options"))
    dests = {a.dest for a in group._group_actions}
    drift = [f"cli: flag for {d} not in the schema" for d in dests - {s.name for s in schema}]
    defaults = vars(parser.parse_args(["m.vtu", "c.csv", "-o", "o.vtu"]))
    for spec in schema:
        flags = [f for a in group._group_actions if a.dest == spec.name for f in a.option_strings]
        if flags != list(spec.cli):
            drift.append(f"cli: {spec.name} has flags {flags}")
            continue
        if defaults.get(spec.name) != spec.default:
            drift.append(f"cli: {spec.name} defaults to {defaults.get(spec.name)!r}")
        if spec.type is bool and not spec.optional:
            continue  # an on/off switch: its one value besides the default is checked above
        drift += acceptance_drift("cli", spec, lambda v, s=spec: _cli_options(_flags_for(s, v)))
    return drift


def _vtk_value(spec: OptionSpec, value):
    """What VTK and ParaView pass: ints for flags, -1 for None."""
    if spec.type is bool and isinstance(value, bool):
        return int(value)
    if spec.optional and value is None:
        return -1
    return value


def _filter_options(spec: OptionSpec, value) -> Options:
    f = CurveInsertFilter()
    getattr(f, f"Set{spec.vtk}")(_vtk_value(spec, value))
    return f.GetOptions()


def filter_drift(schema, cls=CurveInsertFilter) -> list[str]:
    """The VTK filter: a Set/Get pair per option, its default, its accepted values."""
    ours = {n for n in vars(cls) if n.startswith(("Set", "Get")) and n not in FILTER_METHODS}
    wanted = {f"{p}{s.vtk}" for s in schema for p in ("Set", "Get")}
    drift = [f"filter: {n} not in the schema" for n in sorted(ours - wanted)]
    drift += [f"filter: no {n}" for n in sorted(wanted - ours)]
    f = cls()
    for spec in schema:
        if f"Get{spec.vtk}" not in ours:
            continue
        if getattr(f, f"Get{spec.vtk}")() != spec.default:
            drift.append(f"filter: {spec.name} defaults to {getattr(f, f'Get{spec.vtk}')()!r}")
        drift += acceptance_drift("filter", spec, lambda v, s=spec: _filter_options(s, v))
    return drift


# The file that declares the properties; the top-level PLUGIN only re-exports its class.
PACKAGED_PLUGIN = PLUGIN.parents[1] / "pvcurveinsert" / "paraview_plugin" / "CurveInsertPlugin.py"


def plugin_xml() -> str:
    """The XML the plugin hands ParaView, caught by stand-ins for ParaView's decorators."""
    caught: list[str] = []

    def decorator(*args, **kwargs):
        caught.extend(a for a in args if isinstance(a, str))
        return lambda cls: cls

    helpers = types.SimpleNamespace(xml=decorator, filter=decorator, input=decorator)
    helpers.datatype = decorator
    stand_in = types.ModuleType("paraview.util.vtkAlgorithm")
    stand_in.smproxy = stand_in.smproperty = stand_in.smdomain = stand_in.smhint = helpers
    names = ("paraview", "paraview.util", "paraview.util.vtkAlgorithm")
    saved = {n: sys.modules.get(n) for n in names}
    sys.modules.update({n: stand_in for n in names})
    try:
        source = PACKAGED_PLUGIN.read_text(encoding="utf-8")
        exec(compile(source, str(PACKAGED_PLUGIN), "exec"), {"__name__": "curve_insert_plugin"})
    finally:
        for n, module in saved.items():
            if module is None:
                sys.modules.pop(n, None)
            else:
                sys.modules[n] = module
    return "".join(caught)


def _encoded_default(spec: OptionSpec) -> str:
    if spec.type is bool:
        return "-1" if spec.default is None else str(int(spec.default))
    return str(spec.default)


def _domain_drift(spec: OptionSpec, prop: ET.Element) -> list[str]:
    where = f"plugin: {spec.vtk}"
    if spec.choices:
        strings = [e.get("value") for e in prop.iter("String")]
        return [] if strings == list(spec.choices) else [f"{where} offers {strings}"]
    if spec.type is bool:
        tag = "EnumerationDomain" if spec.optional else "BooleanDomain"
        found = prop.find(tag)
        if found is None:
            return [f"{where} has no {tag}"]
        values = [int(e.get("value")) for e in found.iter("Entry")]
        return [] if not spec.optional or values == [-1, 0, 1] else [f"{where} offers {values}"]
    tag = ("Double" if spec.type is float else "Int") + "RangeDomain"
    domain = prop.find(tag)
    if domain is None:
        return [f"{where} has no {tag}"]
    low, high = domain.get("min"), domain.get("max")
    drift = [] if low is not None and float(low) == spec.low else [f"{where} min {low}"]
    if (high is None) != (spec.high is None) or (high is not None and float(high) != spec.high):
        drift.append(f"{where} max {high}, the schema's {spec.high}")
    return drift


def plugin_drift(schema, xml: str) -> list[str]:
    """The ParaView plugin's properties: names, commands, labels, defaults, domains, docs."""
    root = ET.fromstring(f"<Properties>{xml}</Properties>")
    props = {e.get("name"): e for e in root if e.get("command")}
    drift = [f"plugin: {n} not in the schema" for n in props if n not in {s.vtk for s in schema}]
    for spec in schema:
        prop = props.get(spec.vtk)
        if prop is None:
            drift.append(f"plugin: no property {spec.vtk}")
            continue
        wanted = {
            "command": f"Set{spec.vtk}",
            "label": spec.label,
            "default_values": _encoded_default(spec),
            "panel_visibility": "advanced" if spec.advanced else None,
        }
        for key, value in wanted.items():
            if prop.get(key) != value and not (key == "default_values" and _same(prop, spec)):
                drift.append(f"plugin: {spec.vtk} {key}={prop.get(key)!r}, not {value!r}")
        if prop.findtext("Documentation") != spec.doc:
            drift.append(f"plugin: {spec.vtk} documentation differs")
        drift += _domain_drift(spec, prop)
    return drift


def _same(prop: ET.Element, spec: OptionSpec) -> bool:
    """A numeric default written another way (10000 and 10000.0 are the same to ParaView)."""
    if spec.type not in (int, float):
        return False
    try:
        return float(prop.get("default_values")) == spec.default
    except (TypeError, ValueError):
        return False


def readme_section() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("## Python (PyVista)")
    return text[start : text.index("\n## ", start + 1)]


def readme_drift(schema) -> list[str]:
    """The README's options table is the schema's, as ``python -m ...options`` prints it."""
    table = markdown_table(tuple(schema))
    return [] if table in readme_section() else ["README: the options table differs"]


FRONTS = {
    "Options": options_drift,
    "insert_curve": signature_drift,
    "cli": cli_drift,
    "filter": filter_drift,
    "plugin": lambda schema: plugin_drift(schema, plugin_xml()),
    "README": readme_drift,
}


# ----------------------------------------------------------------------------- tests


@pytest.mark.parametrize("front", FRONTS)
def test_the_options_of_every_front_match_the_schema(front):
    assert FRONTS[front](OPTIONS) == []


def _changed(name: str, **changes) -> tuple[OptionSpec, ...]:
    return tuple(dataclasses.replace(s, **changes) if s.name == name else s for s in OPTIONS)


NEW_OPTION = OptionSpec(
    "max_normal_error",
    float,
    0.0,
    "A new option nobody added to the fronts.",
    cli=("--max-normal-error",),
    vtk="MaxNormalError",
    label="Max Normal Error",
    low=0.0,
    high=1.0,
)

# Schemas that differ from the fronts made from OPTIONS in one way each; every front must notice.
DRIFTS = {
    "default": _changed("min_angle", default=20.0),
    "upper bound": _changed("length_scale_factor", high=4.0),
    "lower bound": _changed("length_scale_factor", low=0.25),
    "int bound": _changed("max_refinement_points", high=1_000_000),
    "choices": _changed("kind", choices=("spline", "polyline", "bezier")),
    "new option": (*OPTIONS, NEW_OPTION),
}


@pytest.mark.parametrize("drift", DRIFTS)
@pytest.mark.parametrize("front", FRONTS)
def test_the_check_fails_when_a_front_drifts_from_the_schema(front, drift):
    assert FRONTS[front](DRIFTS[drift]), f"{front} did not notice a changed {drift}"


def test_the_check_fails_on_the_old_plugin_ranges():
    """The drift the issue found: the plugin's LengthScaleFactor range was 0.25-4."""
    xml = plugin_xml()
    old = re.sub(
        r'(name="LengthScaleFactor".*?<DoubleRangeDomain name="range") min="[^"]*" max="[^"]*"',
        r'\1 min="0.25" max="4.0"',
        xml,
    )
    assert old != xml
    drift = plugin_drift(OPTIONS, old)
    assert drift == [
        "plugin: LengthScaleFactor min 0.25",
        ("plugin: LengthScaleFactor max 4.0, the schema's 1000.0"),
    ]


def test_a_missing_keyword_and_a_wrong_default_of_insert_curve_are_found():
    def old_insert_curve(mesh, curve, *, kind: str = "spline", min_angle: float = 20.0):
        """No option docs."""

    drift = signature_drift(OPTIONS, old_insert_curve)
    assert any("keywords" in d for d in drift)
    assert "insert_curve: min_angle defaults to 20.0" in drift
    assert any("docstring" in d for d in drift)


def test_every_option_is_validated_with_a_message_naming_it():
    for spec in OPTIONS:
        for value in probes(spec)[1]:
            with pytest.raises(InvalidOptionError, match=rf"^{spec.name} must be"):
                Options(**{spec.name: value})


def test_python_m_prints_the_readme_table():
    done = subprocess.run(
        [sys.executable, "-m", "pvcurveinsert.core.options"],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    assert done.stdout.strip() == markdown_table()
    assert done.stdout.strip() in readme_section()


def test_the_schema_itself_is_consistent():
    names = [s.name for s in OPTIONS]
    assert len(set(names)) == len(names)
    assert len({s.vtk for s in OPTIONS}) == len(names)
    assert len({f for s in OPTIONS for f in s.cli}) == sum(len(s.cli) for s in OPTIONS)
    for spec in OPTIONS:
        spec.check(spec.default)  # every default is valid
        assert spec.doc.endswith(".") and "\n" not in spec.doc
        assert spec.choices or spec.type is bool or spec.low is not None, spec.name
        assert not spec.optional or spec.type is bool, spec.name
        assert len(spec.cli) == (2 if spec.optional else 1), spec.name


# ----------------------------------------------------------------------------- real ParaView

# Loads the plugin, reads back every property of the proxy (default, domain, label), sets each
# to the values given and reads them from the filter itself through its Get methods.
_PARAVIEW_SCRIPT = """
import inspect, json, sys
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec
from paraview.simple import LoadPlugin, Plane, PolyLineSource, Triangulate

plugin, probe_file, out = sys.argv[1:4]
LoadPlugin(plugin, remote=False, ns=globals())
proxy = globals()["CurveInsert"](Mesh=Triangulate(Input=Plane()), Curve=PolyLineSource())
sm = proxy.SMProxy
report = {}
it = sm.NewPropertyIterator()
it.Begin()
while not it.IsAtEnd():
    prop = it.GetProperty()
    if not prop.IsA("vtkSMInputProperty") and prop.GetCommand():
        info = {"label": prop.GetXMLLabel(), "command": prop.GetCommand(),
                "default": prop.GetElement(0),  # a new proxy: its default
                "visibility": prop.GetPanelVisibility()}
        domains = prop.NewDomainIterator()
        domains.Begin()
        while not domains.IsAtEnd():
            d = domains.GetDomain()
            if d.IsA("vtkSMDoubleRangeDomain") or d.IsA("vtkSMIntRangeDomain"):
                info["min"] = d.GetMinimum(0) if d.GetMinimumExists(0) else None
                info["max"] = d.GetMaximum(0) if d.GetMaximumExists(0) else None
            elif d.IsA("vtkSMStringListDomain"):
                info["strings"] = [d.GetString(i) for i in range(d.GetNumberOfStrings())]
            elif d.IsA("vtkSMEnumerationDomain"):
                info["entries"] = [d.GetEntryValue(i) for i in range(d.GetNumberOfEntries())]
            domains.Next()
        report[it.GetKey()] = info
    it.Next()
algorithm = proxy.GetClientSideObject()
read_back = {}
for name, value in json.load(open(probe_file)).items():
    proxy.GetProperty(name).SetData(value)
    proxy.UpdateVTKObjects()
    read_back[name] = getattr(algorithm, "Get" + name)()
json.dump({"properties": report, "read_back": read_back}, open(out, "w"))
"""


def _paraview_probe(spec: OptionSpec):
    """A value other than the default that ParaView's panel can set (its top or an alternative)."""
    if spec.choices:
        return spec.choices[-1]
    if spec.type is bool:
        return 1 if spec.optional else int(not spec.default)
    return spec.type(spec.high) if spec.high is not None else spec.type(spec.low)


@pytest.mark.paraview
def test_paraview_loads_the_plugin_with_the_schemas_properties(pvpython, package_path, tmp_path):  # noqa: F811
    probe = {spec.vtk: _paraview_probe(spec) for spec in OPTIONS}
    (tmp_path / "probe.json").write_text(json.dumps(probe))
    (tmp_path / "script.py").write_text(_PARAVIEW_SCRIPT)
    out = tmp_path / "report.json"
    done = subprocess.run(
        [pvpython, tmp_path / "script.py", PLUGIN, tmp_path / "probe.json", out],
        env=paraview_env(package_path),
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert out.exists(), done.stderr
    report = json.loads(out.read_text())
    props = report["properties"]
    assert sorted(props) == sorted(s.vtk for s in OPTIONS)
    for spec in OPTIONS:
        info = props[spec.vtk]
        assert info["label"] == spec.label
        assert info["command"] == f"Set{spec.vtk}"
        assert info["visibility"] == ("advanced" if spec.advanced else "default")
        assert info["default"] == _vtk_value(spec, spec.default), spec.name
        if spec.choices:
            assert info["strings"] == list(spec.choices)
        elif spec.optional:
            assert info["entries"] == [-1, 0, 1]
        elif spec.type in (int, float):
            assert (info["min"], info["max"]) == (spec.low, spec.high), spec.name
    wanted = {k: v for k, v in probe.items()}
    wanted["Closed"] = True  # the filter's Get returns the option's value
    for spec in OPTIONS:
        if spec.type is bool and not spec.optional:
            wanted[spec.vtk] = bool(probe[spec.vtk])
    assert report["read_back"] == wanted


def test_per_curve_options_take_a_sequence_kept_as_a_tuple():
    import numpy as np

    from pvcurveinsert.core.options import SPECS, per_curve_value

    opt = Options(kind=["spline", "polyline"], closed=np.array([True, False]))
    assert opt.kind == ("spline", "polyline") and opt.closed == (True, False)
    assert hash(opt) == hash(Options(kind=("spline", "polyline"), closed=(True, False)))
    assert [per_curve_value(opt, "kind", k, 2) for k in (0, 1)] == ["spline", "polyline"]
    assert per_curve_value(Options(kind="polyline"), "kind", 5, 9) == "polyline"
    with pytest.raises(InvalidOptionError, match="kind has 2 values"):
        per_curve_value(opt, "kind", 0, 3)
    assert [s.name for s in OPTIONS if s.per_curve] == ["kind", "closed"]
    for name in ("min_angle", "smooth"):  # no other option takes a sequence
        assert not SPECS[name].per_curve
        with pytest.raises(InvalidOptionError, match=f"^{name} must be"):
            Options(**{name: [SPECS[name].default]})
    with pytest.raises(InvalidOptionError, match=r"^kind\[0\] \(curve 0\)"):
        Options(kind=["Spline"])
    assert Options(kind="spline").kind == "spline"  # a string is one value, not letters
