"""Close approaches: the smallest angle and the curve vertices, case by case.

Each case is a curve (or two) that comes closer than the length scale to
something -- itself, another curve, the boundary, a kept interface -- on the
16 x 16 grid of the tests (LS = 0.7425 / 16); every result is checked with
``check_result``.  Run it on two revisions to compare::

    python benchmarks/close_approaches.py
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from shapes import grid, holed_grid  # noqa: E402

from pvcurveinsert.core.curve import Curve  # noqa: E402
from pvcurveinsert.core.errors import CurveInsertError  # noqa: E402
from pvcurveinsert.core.options import Options  # noqa: E402
from pvcurveinsert.core.pipeline import run  # noqa: E402
from pvcurveinsert.core.validate import check_result, smallest_angles  # noqa: E402

LS = 0.7425 / 16
LS_HOLED = 0.7425 / 20
SPLINE = np.array([[0.1, 0.3], [0.5, 0.6], [0.9, 0.4]])


def corner(degrees: float) -> np.ndarray:
    t = math.radians(degrees)
    return np.array([[0.8, 0.5], [0.2, 0.5], [0.8, 0.5 + 0.6 * math.tan(t)]])


def u_bend(gap: float) -> np.ndarray:
    return np.array([[0.8, 0.5], [0.2, 0.5], [0.2, 0.5 + gap], [0.8, 0.5 + gap]])


def circle(cx, cy, r, n=12) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def cases():
    g, h = grid(16), holed_grid()
    for d in (1, 2, 5, 20):
        yield f"polyline corner of {d} degrees", g, [corner(d)], "polyline", None
    yield "U-bend, legs 0.3 LS apart", g, [u_bend(0.3 * LS)], "polyline", None
    line = np.array([[0.1, 0.43], [0.9, 0.47]])
    yield "two lines 0.25 LS apart (one call)", g, [line, line + [0, 0.25 * LS]], "polyline", None
    yield (
        "two splines 0.25 LS apart (one call)",
        g,
        [SPLINE, SPLINE + [0, 0.25 * LS]],
        "spline",
        None,
    )
    yield (
        "line 0.3 LS from the wall",
        g,
        [np.array([[0.1, 0.3 * LS], [0.9, 0.3 * LS]])],
        "polyline",
        None,
    )
    hug = np.array(
        [[0.2, 0.4 - 0.4 * LS_HOLED], [0.5, 0.4 - 0.4 * LS_HOLED], [0.8, 0.4 - 0.4 * LS_HOLED]]
    )
    yield "line 0.4 LS from a hole", h, [hug], "polyline", None
    yield (
        "line 0.027 LS from a hole",
        h,
        [np.array([[0.2, 0.399], [0.5, 0.399], [0.8, 0.399]])],
        "polyline",
        None,
    )
    yield "circle tangent to the wall", g, [circle(0.3, 0.5, 0.3)], "spline", True


def kept_case(gap: float):
    pts, tris = grid(16)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        first = run(pts, tris, [SPLINE], Options())
    return first.points, first.triangles, first.field_data["CurveEdges"]


def measure(points, tris, controls, kind, closed, interfaces=None) -> str:
    opts = Options(kind=kind, closed=closed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            res = run(points, tris, controls, opts, interfaces=interfaces)
        except CurveInsertError as exc:
            return f"error: {str(exc)[:60]}"
    curves = [Curve(c, kind=kind, closed=opts.closed) for c in controls]
    check_result(points, tris, res, curve=curves, in_interfaces=interfaces)
    angle = float(smallest_angles(res.points[:, :2], res.triangles).min())
    return f"{angle:.2f} | {len(res.curve_points)}"


def main() -> None:
    print("| case | smallest angle (deg) | curve vertices |")
    print("|---|---|---|")
    for name, (pts, tris), controls, kind, closed in cases():
        print(f"| {name} | {measure(pts, tris, controls, kind, closed)} |")
    for gap in (0.1, 0.25, 0.5):
        pts, tris, record = kept_case(gap)
        row = measure(pts, tris, [SPLINE + [0, gap * LS]], "spline", None, record)
        print(f"| spline {gap} LS beside a kept one | {row} |")


if __name__ == "__main__":
    main()
