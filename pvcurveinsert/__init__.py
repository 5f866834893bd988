"""pvcurveinsert: insert a curve as an internal boundary into an existing 2D triangle mesh.

The method is Zaide & Ollivier-Gooch, "Inserting a curve into an existing two
dimensional unstructured mesh".  Three front doors share one engine
(:mod:`pvcurveinsert.core`, numpy only):

* :func:`insert_curve` — PyVista in, PyVista out;
* :class:`CurveInsertFilter` — a VTK algorithm with three output ports
  (also the base of the ParaView plugin);
* the ``pvcurveinsert`` command line.

Nothing heavy is imported until it is used, so the package imports inside
ParaView's own Python, which has VTK but no PyVista.
"""

from __future__ import annotations

from .core.errors import (
    CurveClippedWarning,
    CurveInsertError,
    CurveOffPlaneWarning,
    DataWarning,
    InternalError,
    InvalidCurveError,
    InvalidMeshError,
    InvalidOptionError,
    QualityWarning,
)
from .core.options import Options

__version__ = "0.1.0"

__all__ = [
    "CurveClippedWarning",
    "CurveInsertError",
    "CurveInsertFilter",
    "CurveOffPlaneWarning",
    "DataWarning",
    "InternalError",
    "InvalidCurveError",
    "InvalidMeshError",
    "InvalidOptionError",
    "Options",
    "QualityWarning",
    "insert_curve",
    "interactive",
]

_LAZY = {
    "insert_curve": ("pvcurveinsert.api", "insert_curve"),
    "CurveInsertFilter": ("pvcurveinsert.algorithm", "CurveInsertFilter"),
    "interactive": ("pvcurveinsert.live", "interactive"),
}


# mesh.curveinsert: an installed package declares it as a "pyvista.accessors" entry point,
# which PyVista resolves on first use whatever the import order; without the package's
# metadata (a checkout on sys.path) or with an older PyVista, this registers it when
# PyVista is already loaded, and importing pvcurveinsert.api always does.
if "pyvista" in __import__("sys").modules:
    from . import api as _api  # noqa: F401

_SUBMODULES = ("datasets", "plotting", "cli", "api", "algorithm", "vtkio", "live", "io")


def __getattr__(name: str):
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f"pvcurveinsert.{name}")
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    msg = f"module 'pvcurveinsert' has no attribute {name!r}"
    raise AttributeError(msg)
