"""Every output array: its name, association, dtype and meaning, in one table."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class ArraySpec(NamedTuple):
    name: str
    on: str  # "points" | "cells" | "field"
    dtype: type
    meaning: str


LENGTH_SCALE = "LengthScale"
POINT_STATUS = "PointStatus"
ORIGINAL_POINT_ID = "OriginalPointId"
MIN_ANGLE = "MinAngle"
CELL_STATUS = "CellStatus"
ORIGINAL_CELL_ID = "OriginalCellId"
REMOVED = "Removed"
ARC_LENGTH = "ArcLength"
INITIAL_ARC_LENGTH = "InitialArcLength"
CURVE_ID = "CurveId"
REGION = "Region"
CURVE_EDGES = "CurveEdges"
CRACK_IDS = "CrackIds"

# PointStatus values
UNCHANGED = 0
MOVED = 1
ON_CURVE = 2
REFINED = 3

# CellStatus values
CELL_UNCHANGED = 0
CELL_MODIFIED = 1

RESULT_ARRAYS = (
    ArraySpec(LENGTH_SCALE, "points", np.float64, "frozen length scale, eq. (1)/(2)"),
    ArraySpec(POINT_STATUS, "points", np.uint8, "0 unchanged, 1 moved, 2 on curve, 3 refinement"),
    ArraySpec(ORIGINAL_POINT_ID, "points", np.int64, "id in the input, -1 for new points"),
    ArraySpec(MIN_ANGLE, "cells", np.float64, "smallest angle of the cell, degrees"),
    ArraySpec(CELL_STATUS, "cells", np.uint8, "0 unchanged input cell, 1 new or modified"),
    ArraySpec(ORIGINAL_CELL_ID, "cells", np.int64, "input cell id, -1 for new cells"),
    ArraySpec(REGION, "cells", np.int32, "cells connected without crossing an interface"),
    ArraySpec(CURVE_EDGES, "field", np.int64, "(point, point, curve id) of every curve edge"),
    ArraySpec(CRACK_IDS, "field", np.int64, "curve ids of CurveEdges that are crack faces"),
)

# Output arrays an input may carry from an earlier run that the engine reads
# (rather than replaces): the earlier regions keep their ids.
CARRIED_INPUT_ARRAYS = (REGION,)

ANNOTATED_INPUT_ARRAYS = (
    ArraySpec(LENGTH_SCALE, "points", np.float64, "vertex length scale, eq. (1)"),
    ArraySpec(REMOVED, "points", np.uint8, "1 where the vertex was removed"),
    ArraySpec(MIN_ANGLE, "cells", np.float64, "smallest angle of the cell, degrees"),
)

CURVE_ARRAYS = (
    ArraySpec(LENGTH_SCALE, "points", np.float64, "length scale at the curve vertex"),
    ArraySpec(ARC_LENGTH, "points", np.float64, "final arc-length position"),
    ArraySpec(INITIAL_ARC_LENGTH, "points", np.float64, "arc length before equidistribution"),
    ArraySpec(CURVE_ID, "cells", np.int32, "which curve the segment belongs to"),
)

# Statistics (field data), Table 1 of the paper and more.
STATISTICS = (
    "InitialVertices",
    "InitialMinAngle",
    "Removed",
    "Inserted",
    "ReusedVertices",
    "Smoothed",
    "RefinementPoints",
    "FinalVertices",
    "FinalMinAngle",
    "UnchangedVertices",
    "EquidistributionSweeps",
    "BandCells",
    "ReusedMeshChecks",
)
