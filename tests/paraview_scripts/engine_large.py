"""pvpython engine_large.py REPORT: the engine itself in ParaView's Python (numpy 1.24 on
Debian 12) on a mesh large enough for the two-core checks, both orientations, contract checked."""

import sys
import traceback

import numpy as np
from _common import write_json

report = {"numpy": np.__version__, "runs": []}
try:
    from pvcurveinsert.core import background, pipeline
    from pvcurveinsert.core.validate import check_result

    k = 160  # 2 * 160**2 = 51200 cells: past background.INLINE_BELOW, so a thread runs
    g = np.linspace(0.0, 1.0, k + 1)
    x, y = np.meshgrid(g, g)
    points = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i, j = np.meshgrid(np.arange(k), np.arange(k))
    v = (j * (k + 1) + i).ravel()
    lower = np.column_stack([v, v + 1, v + k + 2])
    upper = np.column_stack([v, v + k + 2, v + k + 1])
    tris = np.concatenate([lower, upper])
    report["cells"] = len(tris)
    report["threaded"] = len(tris) >= background.INLINE_BELOW
    cubic = np.array([[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]])
    pd = {"f": points[:, 0] * 2.0 - points[:, 1]}
    for name, t in (("ccw", tris), ("cw", tris[:, ::-1].copy())):
        res = pipeline.run(points, t, [cubic], point_data=pd)
        check_result(points, t, res, in_point_data=pd)
        report["runs"].append({"orientation": name, **res.statistics})
except Exception:
    report["error"] = traceback.format_exc()
write_json(sys.argv[1], report)
