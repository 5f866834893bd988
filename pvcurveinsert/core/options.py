"""All options of the insertion, in one validated frozen dataclass."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from .errors import InvalidOptionError

KINDS = ("spline", "polyline")
METHODS = ("gauss-seidel", "exact")
TRANSFERS = ("conservative", "parent")


@dataclass(frozen=True)
class Options:
    """Options of :func:`pvcurveinsert.insert_curve` (see its docstring).

    Examples
    --------
    >>> Options(min_angle=20.0).min_angle
    20.0
    >>> Options(removal_factor=-1)
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidOptionError: removal_factor must be in [0, 2], got -1
    """

    kind: str = "spline"
    closed: bool | None = None
    length_scale_factor: float = 1.0
    removal_factor: float = 0.5
    equidistribution: str = "gauss-seidel"
    equidistribution_tolerance: float = 0.01
    max_sweeps: int = 10_000
    smooth: bool = True
    refine: bool = True
    min_angle: float = 25.65
    max_refinement_points: int = 100_000
    cell_data_transfer: str = "conservative"

    def __post_init__(self) -> None:
        _choice("kind", self.kind, KINDS)
        _choice("equidistribution", self.equidistribution, METHODS)
        _choice("cell_data_transfer", self.cell_data_transfer, TRANSFERS)
        if self.closed is not None and not isinstance(self.closed, bool):
            _fail(f"closed must be None, True or False, got {self.closed!r}")
        for name in ("smooth", "refine"):
            if not isinstance(getattr(self, name), bool):
                _fail(f"{name} must be True or False, got {getattr(self, name)!r}")
        _range("length_scale_factor", self.length_scale_factor, 1e-3, 1e3, low_open=False)
        _range("removal_factor", self.removal_factor, 0.0, 2.0)
        _range("equidistribution_tolerance", self.equidistribution_tolerance, 1e-12, 1.0)
        _range("min_angle", self.min_angle, 0.0, 33.0)
        _integer("max_sweeps", self.max_sweeps, 0)
        _integer("max_refinement_points", self.max_refinement_points, 0)

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


def _fail(msg: str) -> None:
    raise InvalidOptionError(msg)


def _choice(name: str, value, allowed) -> None:
    if value not in allowed:
        _fail(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")


def _range(name, value, low, high, low_open=False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value) or value < low or value > high or (low_open and value == low):
        _fail(f"{name} must be in [{low:g}, {high:g}], got {value!r}")


def _integer(name, value, low) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        _fail(f"{name} must be an integer >= {low}, got {value!r}")
