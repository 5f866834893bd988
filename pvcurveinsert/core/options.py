"""The options of the insertion: declared once in :data:`OPTIONS`, validated by :class:`Options`.

Every front reads this one table: the frozen dataclass :class:`Options` (its
fields, defaults and validation are made from it), the keywords of
:func:`pvcurveinsert.insert_curve` (its docstring's option entries are made
from it; a test checks its signature), the command line's flags
(:mod:`pvcurveinsert.cli` builds them from it), the ``SetXxx``/``GetXxx``
methods of :class:`pvcurveinsert.algorithm.CurveInsertFilter` (made from it),
the ParaView plugin's properties (its XML is made from it) and the options
table of the README (``python -m pvcurveinsert.core.options`` prints it).
``tests/test_options.py`` checks every front against the table: names,
defaults, ranges, choices.

Adding an option
----------------
1. Append an :class:`OptionSpec` to :data:`OPTIONS` (name, type, default,
   range or choices, one doc sentence, CLI flag, VTK/ParaView name and panel
   label; ``advanced=True`` hides it behind ParaView's gear button).  Its
   default must leave the results unchanged (``python
   benchmarks/fingerprint.py --check benchmarks/fingerprints.json``).
2. Add the keyword to :func:`pvcurveinsert.insert_curve`'s signature, with
   its type hint and the schema's default (``tests/test_options.py`` says
   exactly what it wants if you forget).  Its docstring, the CLI flag, the
   filter's Set/Get pair and the ParaView property follow by themselves.
3. Paste the new output of ``python -m pvcurveinsert.core.options`` into the
   README's "Python (PyVista)" table (the test compares them).
4. Use ``options.<name>`` in the engine.

Types: ``str`` options need ``choices``; ``float`` and ``int`` options take
an inclusive ``[low, high]`` (``high=None``: no upper bound); ``bool``
options are on/off flags; ``optional=True`` (only for ``bool``) adds ``None``
for "decide from the input" (``closed``).  ``per_curve=True`` (``kind``,
``closed``) also accepts a sequence with one value per curve: ``Options``
keeps it as a tuple and :func:`per_curve_value` gives curve ``k``'s value.
"""

from __future__ import annotations

import math
import sys
import textwrap
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields, make_dataclass

from .errors import InvalidOptionError

KINDS = ("spline", "polyline")
METHODS = ("gauss-seidel", "exact")
TRANSFERS = ("conservative", "parent")


@dataclass(frozen=True)
class OptionSpec:
    """One option, declared once for every front (see the module docstring).

    Examples
    --------
    >>> spec = OptionSpec("min_angle", float, 25.65, "Quality target, degrees.",
    ...                   cli=("--min-angle",), vtk="MinAngle", label="Min Angle",
    ...                   low=0.0, high=33.0)
    >>> spec.check(40.0)
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidOptionError: min_angle must be in [0, 33], got 40.0
    """

    name: str  # the Python keyword and Options field
    type: type  # str, bool, int or float
    default: object
    doc: str  # one or two sentences, shown by every front
    cli: tuple[str, ...]  # the flag; a bool: the flag that flips the default; optional: (on, off)
    vtk: str  # SetXxx/GetXxx of the VTK filter and the ParaView property name
    label: str  # the ParaView panel label
    low: float | None = None
    high: float | None = None  # None: no upper bound
    choices: tuple[str, ...] = ()
    optional: bool = False  # None is a value too ("decide from the input")
    advanced: bool = False  # ParaView: behind the gear button
    metavar: str | None = None  # the CLI's name for the value
    per_curve: bool = False  # a sequence gives one value per curve (kind, closed)

    def check(self, value) -> None:
        """Raise :class:`InvalidOptionError` unless ``value`` is valid for this option.

        A ``per_curve`` option also takes a non-empty sequence of valid values
        (one per curve; how many curves there are is checked later, by
        :func:`per_curve_value`).
        """
        if self.per_curve and _is_sequence(value):
            if not len(value):
                _fail(f"{self.name} is an empty sequence; give one value, or one per curve")
            for k, item in enumerate(value):
                try:
                    self._check_one(item)
                except InvalidOptionError as exc:
                    _fail(f"{self.name}[{k}] (curve {k}): {exc}")
            return
        self._check_one(value)

    def _check_one(self, value) -> None:
        if self.choices:
            if value not in self.choices:
                _fail(f"{self.name} must be one of {_listing(self.choices)}, got {value!r}")
        elif self.type is bool:
            if self.optional and value is None:
                return
            if not isinstance(value, bool):
                allowed = "None, True or False" if self.optional else "True or False"
                _fail(f"{self.name} must be {allowed}, got {value!r}")
        elif self.type is int:
            if isinstance(value, bool) or not isinstance(value, int) or not self._inside(value):
                _fail(f"{self.name} must be an integer {self.range_text()}, got {value!r}")
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                _fail(f"{self.name} must be a number, got {value!r}")
            if not math.isfinite(value) or not self._inside(value):
                _fail(f"{self.name} must be in {self.range_text()}, got {value!r}")

    def _inside(self, value) -> bool:
        return (self.low is None or value >= self.low) and (self.high is None or value <= self.high)

    def range_text(self) -> str:
        """``[low, high]`` or ``>= low``; the choices of a ``str`` option; ``""`` for a bool."""
        if self.choices:
            return _listing(self.choices)
        if self.low is None:
            return ""
        if self.high is None:
            return f">= {self.low:g}"
        return f"[{self.low:g}, {self.high:g}]"

    def type_text(self) -> str:
        """The numpydoc type: ``{"a", "b"}``, ``float``, ``bool, optional`` ..."""
        if self.choices:
            text = "{" + ", ".join(f'"{c}"' for c in self.choices) + "}"
        else:
            text = self.type.__name__
        if self.per_curve:
            text += " or sequence of them"
        return text + (", optional" if self.optional else "")

    def default_text(self) -> str:
        """The default as Python source (``"spline"``, ``None``, ``10000``)."""
        return f'"{self.default}"' if isinstance(self.default, str) else repr(self.default)


def _fail(msg: str) -> None:
    raise InvalidOptionError(msg)


def _is_sequence(value) -> bool:
    """A list, tuple or array of values (a string is one value, not a sequence of letters)."""
    if isinstance(value, (str, bytes)):
        return False
    return isinstance(value, Sequence) or type(value).__name__ == "ndarray"  # no numpy import


def _normalised(value):
    """A per-curve sequence as a tuple of plain values (hashable, like the frozen Options)."""
    if type(value).__name__ == "ndarray":
        return tuple(value.tolist())
    return tuple(value)


def per_curve_value(options, name: str, k: int, n: int):
    """Option ``name`` for curve ``k`` of ``n``: the one value, or the sequence's ``k``-th.

    Raises
    ------
    InvalidOptionError
        If a per-curve sequence is not ``n`` long.

    Examples
    --------
    >>> opt = Options(kind=["spline", "polyline"])
    >>> per_curve_value(opt, "kind", 1, 2), per_curve_value(Options(), "kind", 1, 2)
    ('polyline', 'spline')
    >>> per_curve_value(opt, "kind", 0, 3)
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidOptionError: kind has 2 values (one per curve) but 3 \
curves were given; give one value for all, or exactly one per curve
    """
    value = getattr(options, name)
    if not isinstance(value, tuple):
        return value
    if len(value) != n:
        _fail(
            f"{name} has {len(value)} value{'' if len(value) == 1 else 's'} (one per curve) "
            f"but {n} curve"
            f"{'' if n == 1 else 's'} {'was' if n == 1 else 'were'} given; give one value for "
            "all, or exactly one per curve"
        )
    return value[k]


def _listing(values) -> str:
    return ", ".join(map(repr, values))


OPTIONS: tuple[OptionSpec, ...] = (
    OptionSpec(
        "kind",
        str,
        "spline",
        "spline: a parametric cubic spline through the control points; polyline: straight "
        "pieces, every control point a corner vertex.",
        cli=("--kind",),
        vtk="Kind",
        label="Kind",
        choices=KINDS,
        per_curve=True,
    ),
    OptionSpec(
        "closed",
        bool,
        None,
        "Whether the curve is closed (periodic); None: closed exactly when its first and last "
        "points coincide.",
        cli=("--closed", "--open"),
        vtk="Closed",
        label="Closed",
        optional=True,
        per_curve=True,
    ),
    OptionSpec(
        "length_scale_factor",
        float,
        1.0,
        "Multiplies the length scale of eq. (1), the target spacing of the curve vertices.",
        cli=("--length-scale-factor",),
        vtk="LengthScaleFactor",
        label="Length Scale Factor",
        low=1e-3,
        high=1e3,
        metavar="F",
    ),
    OptionSpec(
        "max_chord_error",
        float,
        0.0,
        "Largest deviation of a chord between consecutive curve vertices from the curve, in "
        "local length scales: where the curve bends tighter, the spacing shrinks (graded back "
        "to the length scale); 0: the paper's spacing from the mesh alone.",
        cli=("--max-chord-error",),
        vtk="MaxChordError",
        label="Max Chord Error",
        low=0.0,
        high=1.0,
        metavar="E",
    ),
    OptionSpec(
        "removal_factor",
        float,
        0.5,
        "Mesh vertices closer to the curve than this many length scales are removed before "
        "the curve vertices go in (the paper's 0.5).",
        cli=("--removal-factor",),
        vtk="RemovalFactor",
        label="Removal Factor",
        low=0.0,
        high=2.0,
        metavar="F",
    ),
    OptionSpec(
        "equidistribution",
        str,
        "gauss-seidel",
        "How the curve vertices are equidistributed: the paper's Gauss-Seidel iteration of "
        "eq. (4), or an exact solve.",
        cli=("--equidistribution",),
        vtk="Equidistribution",
        label="Equidistribution",
        choices=METHODS,
        advanced=True,
    ),
    OptionSpec(
        "equidistribution_tolerance",
        float,
        0.01,
        "Gauss-Seidel stops when the total relative movement of the curve vertices is below this.",
        cli=("--tolerance",),
        vtk="EquidistributionTolerance",
        label="Equidistribution Tolerance",
        low=1e-12,
        high=1.0,
        advanced=True,
        metavar="T",
    ),
    OptionSpec(
        "max_sweeps",
        int,
        10_000,
        "Cap on the Gauss-Seidel sweeps.",
        cli=("--max-sweeps",),
        vtk="MaxSweeps",
        label="Max Sweeps",
        low=0,
        advanced=True,
        metavar="N",
    ),
    OptionSpec(
        "smooth",
        bool,
        True,
        "Optimisation-based smoothing of the vertices next to the curve.",
        cli=("--no-smooth",),
        vtk="Smooth",
        label="Smooth",
    ),
    OptionSpec(
        "refine",
        bool,
        True,
        "Local circumcentre refinement of the cells near the curve below min_angle.",
        cli=("--no-refine",),
        vtk="Refine",
        label="Refine",
    ),
    OptionSpec(
        "min_angle",
        float,
        25.65,
        "Quality target of the refinement: the smallest angle, degrees (25.65 is the "
        "guaranteed bound).",
        cli=("--min-angle",),
        vtk="MinAngle",
        label="Min Angle",
        low=0.0,
        high=33.0,
        metavar="DEG",
    ),
    OptionSpec(
        "max_refinement_points",
        int,
        100_000,
        "Cap on the points the refinement may add.",
        cli=("--max-refinement-points",),
        vtk="MaxRefinementPoints",
        label="Max Refinement Points",
        low=0,
        advanced=True,
        metavar="N",
    ),
    OptionSpec(
        "cell_data_transfer",
        str,
        "conservative",
        "Cell data of new cells: conservative intersects them exactly with the input cells "
        "(float arrays get the area-weighted mean, so the sum of value times area is kept; "
        "other arrays the value of the largest overlap, on the cell's own side of the "
        "curve); parent copies the input cell under the centroid.",
        cli=("--cell-data-transfer",),
        vtk="CellDataTransfer",
        label="Cell Data Transfer",
        choices=TRANSFERS,
        advanced=True,
    ),
    OptionSpec(
        "crack",
        bool,
        False,
        "Open the curves as cracks: their vertices are duplicated (except at tips inside the "
        "domain) so that the cells on the two sides share no edge; both faces become boundary.",
        cli=("--crack",),
        vtk="Crack",
        label="Crack",
    ),
)

SPECS: dict[str, OptionSpec] = {spec.name: spec for spec in OPTIONS}


def _validate(self) -> None:
    for spec in OPTIONS:
        value = getattr(self, spec.name)
        if spec.per_curve and _is_sequence(value):  # a tuple of plain values; frozen: via object
            value = _normalised(value)
            object.__setattr__(self, spec.name, value)
        spec.check(value)


def _as_dict(self) -> dict:
    return asdict(self)


def _names(cls) -> tuple[str, ...]:
    return tuple(f.name for f in fields(cls))


_OPTIONS_DOC = """The options of :func:`pvcurveinsert.insert_curve`, one per :data:`OPTIONS` entry.

    Frozen and validated on construction (:class:`InvalidOptionError` names the
    option, its range and the value).

    Examples
    --------
    >>> Options(min_angle=20.0).min_angle
    20.0
    >>> Options(removal_factor=-1)
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidOptionError: removal_factor must be in [0, 2], got -1
    >>> Options.names()[:3]
    ('kind', 'closed', 'length_scale_factor')
    """


def _annotation(spec: OptionSpec):
    one = spec.type | None if spec.optional else spec.type
    return one | Sequence[one] if spec.per_curve else one


Options = make_dataclass(
    "Options",
    [(spec.name, _annotation(spec), field(default=spec.default)) for spec in OPTIONS],
    frozen=True,
    namespace={
        "__doc__": _OPTIONS_DOC,
        "__post_init__": _validate,
        "as_dict": _as_dict,
        "names": classmethod(_names),
    },
)
Options.__module__ = __name__  # pickling, doctest and repr look for it here


def numpydoc_parameters(indent: str = "    ", specs: tuple[OptionSpec, ...] = OPTIONS) -> str:
    """The numpydoc ``Parameters`` entries of every option (for ``insert_curve``'s docstring).

    Examples
    --------
    >>> print(numpydoc_parameters("").splitlines()[0])
    kind : {"spline", "polyline"} or sequence of them, default: "spline"
    """
    lines = []
    for spec in specs:
        default = "" if spec.optional else f", default: {spec.default_text()}"
        lines.append(f"{indent}{spec.name} : {spec.type_text()}{default}")
        extra = f" Range {spec.range_text()}." if spec.type in (int, float) else ""
        if spec.per_curve:
            extra += (
                " One value for every curve, or a sequence with one value per curve (as long "
                "as the curve list)."
            )
        lines += textwrap.wrap(
            spec.doc + extra, 88, initial_indent=indent + "    ", subsequent_indent=indent + "    "
        )
    return "\n".join(lines)


def markdown_table(specs: tuple[OptionSpec, ...] = OPTIONS) -> str:
    """The README's options table (``python -m pvcurveinsert.core.options`` prints it).

    Examples
    --------
    >>> markdown_table().splitlines()[0]
    '| Option | Default | Range | CLI | VTK / ParaView | Meaning |'
    """
    rows = [
        "| Option | Default | Range | CLI | VTK / ParaView | Meaning |",
        "|---|---|---|---|---|---|",
    ]
    for spec in specs:
        cli = " / ".join(f"`{flag}`" for flag in spec.cli)
        rows.append(
            f"| `{spec.name}` | `{spec.default_text()}` | {spec.range_text() or '-'} | {cli} "
            f"| `Set{spec.vtk}` | {spec.doc} |"
        )
    return "\n".join(rows)


if __name__ == "__main__":
    sys.stdout.write(markdown_table() + "\n")
