"""The exception and warning types of pvcurveinsert.

Every failure the engine can diagnose is a :class:`CurveInsertError`; the two
kinds that blame the caller's input also subclass :class:`ValueError` so that
generic ``except ValueError`` handlers keep working.
"""

from __future__ import annotations


class CurveInsertError(RuntimeError):
    """The curve could not be inserted; the message says why."""


class InvalidMeshError(CurveInsertError, ValueError):
    """The input mesh is not a valid planar triangle mesh."""


class InvalidCurveError(CurveInsertError, ValueError):
    """The curve cannot be inserted into this mesh as given."""


class InvalidOptionError(CurveInsertError, ValueError):
    """An option is out of range or of the wrong type."""


class InternalError(RuntimeError):
    """An engine invariant failed: a bug in pvcurveinsert, never the caller's input.

    Deliberately outside the :class:`CurveInsertError` hierarchy, so that code
    catching the caller's errors (``except ValueError``, ``except
    CurveInsertError``) never hides an engine bug.  Please report it with the
    mesh and curve that raised it.
    """


class QualityWarning(UserWarning):
    """The result is valid but misses a quality target."""


class DataWarning(UserWarning):
    """An input array could not be carried to the output as it was (the message names it)."""


class CurveClippedWarning(UserWarning):
    """Part of the curve lay outside the domain and was dropped."""


class CurveOffPlaneWarning(UserWarning):
    """A planar curve lay off the mesh's plane; it was inserted projected onto it."""


class BandTooSmallError(CurveInsertError):
    """A stage needed cells beyond the band; the pipeline retries with a wider one."""
