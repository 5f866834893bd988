"""The stages of the paper in order, on the band of cells near the curve."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .options import Options
from .result import InsertionResult

Progress = Callable[[float, str], None]


def run(
    points: np.ndarray,
    triangles: np.ndarray,
    curves: Sequence[np.ndarray],
    options: Options | None = None,
    *,
    point_data: dict | None = None,
    cell_data: dict | None = None,
    progress: Progress | None = None,
    keep_stages: bool = False,
) -> InsertionResult:
    """Insert ``curves`` into the triangle mesh; see :class:`InsertionResult`.

    ``progress(fraction, stage_name)`` is called between stages; it may raise
    to abort.  Raises :class:`~pvcurveinsert.core.errors.CurveInsertError`
    (or a subclass) with a message naming the problem.
    """
    raise NotImplementedError("pipeline under construction")
