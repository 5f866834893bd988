"""The result object the engine returns: plain arrays, no VTK."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class InsertionResult:
    """Everything :func:`pvcurveinsert.core.pipeline.run` produces.

    Attributes
    ----------
    points : (n, 3) float64
        Output points.  Every kept input point keeps its index (bit-identical
        unless smoothed); new points take the removed points' indices, then
        the ones past the end.  With fewer new points than removed ones the
        last kept points move down into the free indices (see
        ``OriginalPointId``).
    triangles : (m, 3) int64
        Output triangles, in the input's orientation; kept cells keep their
        index in the same way (see ``OriginalCellId``).
    point_data, cell_data : dict of str to ndarray
        The result arrays of DESIGN.md §7 plus every input array carried over.
    field_data : dict of str to ndarray
        Statistics (see :data:`pvcurveinsert.core.names.STATISTICS`) and options.
    input_point_data, input_cell_data : dict of str to ndarray
        Annotations of the *input* mesh: ``LengthScale`` and ``Removed`` on its
        points, ``MinAngle`` on its cells (output port 1).
    curve_points : (k, 3) float64
        Vertices of the inserted curves, in curve order.
    curve_lines : list of (j,) int64
        One index array into ``curve_points`` per curve (a closed curve repeats
        its first index at the end).
    curve_point_data, curve_cell_data : dict of str to ndarray
        ``LengthScale``, ``ArcLength``, ``InitialArcLength`` on the curve points;
        ``CurveId`` per curve (one cell per curve).
    curve_edges : (c, 2) int64
        Output point ids of every curve edge.
    curve_point_ids : (k,) int64
        Output point id of each curve point.
    stage_snapshots : dict
        Optional intermediate meshes (only with ``keep_stages=True``).
    band_vertices : (b,) int64 or None
        Input ids of the points of the band the stages ran on (the parallel
        run checks that each has its whole star on the gathering rank).
    checked_mesh : CheckedMesh or None
        The input's checks and whole-mesh measures, for a later run on the
        same, unchanged input (``pipeline.run(..., checked=)``).
    """

    points: np.ndarray
    triangles: np.ndarray
    point_data: dict = field(default_factory=dict)
    cell_data: dict = field(default_factory=dict)
    field_data: dict = field(default_factory=dict)
    input_point_data: dict = field(default_factory=dict)
    input_cell_data: dict = field(default_factory=dict)
    curve_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    curve_lines: list = field(default_factory=list)
    curve_point_data: dict = field(default_factory=dict)
    curve_cell_data: dict = field(default_factory=dict)
    curve_edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    curve_point_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    timings: dict = field(default_factory=dict)
    stage_snapshots: dict = field(default_factory=dict)
    band_vertices: np.ndarray | None = field(default=None, repr=False)
    checked_mesh: object = field(default=None, repr=False)

    @property
    def statistics(self) -> dict:
        """The statistics as plain Python numbers."""
        out = {}
        for k, v in self.field_data.items():
            a = np.asarray(v)
            if a.size == 1 and a.dtype.kind in "iuf":
                out[k] = a.reshape(-1)[0].item()
        return out
