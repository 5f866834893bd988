"""The switch for the optional compiled kernels: numba if installed, numpy otherwise.

Some whole-mesh passes have a compiled twin in :mod:`._accel_numba`, used
when the environment variable ``PVCURVEINSERT_ACCEL`` is ``1`` and numba is
importable (``pip install pvcurveinsert[fast]``).  It is opt-in because
importing numba and loading its kernels costs a fresh process about 1.5 s
(more on the very first run, which compiles them), more than the kernels
save on any one insertion (docs/benchmarks.md, "Optional compiled kernel");
a long-lived process inserting into large meshes can choose to pay it once.
The numpy code stays
the default and the reference: a kernel does the same floating-point
operations in the same order (no ``fastmath``, no parallel sums), and leaves
the transcendental functions (``atan2``) to the same numpy calls as the numpy
path, so that the results are bit for bit the same with and without it
(``tests/test_accel.py``).  Debian's ParaView has no numba and never needs it.

numba is imported on the first call that wants a kernel, not with the
package, so that switching it on costs nothing until a kernel runs.
"""

from __future__ import annotations

import os
import warnings
from types import ModuleType

ENV = "PVCURVEINSERT_ACCEL"  # "1" turns the compiled kernels on
_loaded: list[ModuleType | None] = []  # the kernels module (or None), once tried


def kernels() -> ModuleType | None:
    """The compiled kernels module, or None (not switched on, or numba missing).

    The environment variable is read on every call, so a test or a user can
    switch between the two paths within one process.

    Examples
    --------
    >>> k = kernels()  # None unless PVCURVEINSERT_ACCEL=1 and numba is installed
    >>> k is None or callable(k.measure_chunk)
    True
    """
    if os.environ.get(ENV, "").strip() != "1":
        return None
    if not _loaded:
        _loaded.append(_import())
    return _loaded[0]


def available() -> bool:
    """Whether the compiled kernels load (whatever the switch says).

    Examples
    --------
    >>> isinstance(available(), bool)
    True
    """
    if not _loaded:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the question is asked, not the kernels
            _loaded.append(_import())
    return _loaded[0] is not None


def _import() -> ModuleType | None:
    """The kernels, or None with a warning: switched on, they should run."""
    try:
        from . import _accel_numba
    except Exception as exc:  # e.g. numba finds no writable cache directory
        why = f"the compiled kernels failed to load ({type(exc).__name__}: {exc})"
    else:
        if _accel_numba.njit is not None:
            return _accel_numba
        why = "numba is not installed (pip install pvcurveinsert[fast])"
    warnings.warn(f"{ENV}=1 but {why}: the numpy path runs", RuntimeWarning, stacklevel=3)
    return None
