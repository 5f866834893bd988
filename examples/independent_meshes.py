"""Quality on meshes nobody tuned for: Examples 1-3 on independently made meshes.

    python examples/independent_meshes.py                 # every row (needs triangle)
    python examples/independent_meshes.py --sizes coarse,medium
    python examples/independent_meshes.py --only shallow  # the boundary-crossing set only

``examples/table1.py`` runs the project's own meshes (``pvcurveinsert/datasets.py``).
This script makes other ones with Triangle, with switches and size fields of its
own, so that nothing in the engine can have been tuned to them:

* **uniform**: ``pq30a<A>`` with A = √3/4 h², h from ``UNIFORM_H`` (vertex
  counts near the paper's for each example and size);
* **graded**: ``pq30`` re-run with a per-triangle area bound until every cell
  meets h(x, y) = h_min (1 + 3 d), d = y (Example 1), 1 - x (Example 2, like the
  paper's, but another law) or the distance from the square's centre (Example 3);
  h_min from ``GRADED_HMIN``.

Examples 1 and 2 insert the cubic of the paper; Example 3 the paper's maple
leaf (``datasets.maple_leaf``) and ``another leaf``, a 33-segment maple leaf
drawn independently (:func:`another_leaf`, sharpest corner 38.3°).  Each row
prints the input's minimum angle, the paper's final one for that example and
size, the target min(input, paper), ours, and any ``QualityWarning``.

The shallow set inserts straight lines that enter the unit square through its
bottom edge at 2°, 5°, 10° and 20° (on the medium uniform mesh) and a line
whose end lies 5.7 % of the length scale above a boundary vertex.  The
crossing's own angle forces a cell that small there, so a row passes when its
minimum angle reaches min(target, forced angle) - or when every cell below
``min_angle`` is explained by a warning that names the crossing, its place and
its angle.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from pvcurveinsert import datasets
from pvcurveinsert.core.errors import CurveInsertError, QualityWarning
from pvcurveinsert.core.measure import eq1_length_scale
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run

SIZES = ("coarse", "medium", "fine")
# Cell sizes (coarse, medium, fine) per example: vertex counts near the paper's.
UNIFORM_H = {1: (0.14, 0.0155, 0.0072), 2: (0.15, 0.0166, 0.0077), 3: (0.059, 0.0113, 0.0057)}
GRADED_HMIN = {1: (0.06, 0.0065, 0.003), 2: (0.064, 0.007, 0.0032), 3: (0.032, 0.0059, 0.003)}
GRADING = 3.0
MIN_ANGLE = 25.65  # the engine's default target
SHALLOW_ANGLES = (2.0, 5.0, 10.0, 20.0)
NEAR_VERTEX = 0.057  # the curve's end above a boundary vertex, in length scales
SQUARE = {
    "vertices": np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
    "segments": np.array([[0, 1], [1, 2], [2, 3], [3, 0]]),
}

# The right half of another maple leaf, from the top lobe down to the stem,
# as (polar angle in degrees, radius) about its centre (0.5, 0.52); the tip
# (0.5, 0.9), the stem's two right corners and the mirror image complete it.
_RIGHT_HALF = (
    (72, 0.235),
    (60, 0.31),
    (50, 0.17),
    (38, 0.28),
    (28, 0.24),
    (18, 0.36),
    (8, 0.245),
    (-2, 0.30),
    (-14, 0.15),
    (-24, 0.26),
    (-32, 0.22),
    (-42, 0.30),
    (-55, 0.18),
    (-70, 0.12),
)


def another_leaf() -> np.ndarray:
    """A 33-corner maple leaf, counter-clockwise, symmetric about x = 0.5.

    Examples
    --------
    >>> leaf = another_leaf()
    >>> leaf.shape, round(float(corner_angles(leaf).min()), 1)
    ((33, 2), 38.3)
    """
    cx, cy = 0.5, 0.52
    right = [
        (cx + r * math.cos(math.radians(a)), cy + r * math.sin(math.radians(a)))
        for a, r in _RIGHT_HALF
    ]
    right += [(0.515, 0.40), (0.515, 0.22)]
    left = [(1.0 - x, y) for x, y in reversed(right)]
    clockwise = np.array([(0.5, 0.9), *right, *left])
    ccw = clockwise[::-1]
    return np.roll(ccw, 1, axis=0)  # start at the tip


def corner_angles(polygon: np.ndarray) -> np.ndarray:
    """Interior corner angles (degrees, unsigned) of a closed polygon."""
    a, b, c = np.roll(polygon, 1, axis=0), polygon, np.roll(polygon, -1, axis=0)
    u, w = a - b, c - b
    cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    return np.degrees(np.arctan2(cross, (u * w).sum(axis=1)))


# ---------------------------------------------------------------------------
# Meshes


def _triangle():
    try:
        import triangle
    except ImportError as exc:
        raise SystemExit(
            f"this script makes its meshes with Triangle; {datasets.TRIANGLE_HINT}"
        ) from exc
    return triangle


def _area(h: float) -> float:
    return math.sqrt(3.0) / 4.0 * h * h


def uniform_mesh(h: float) -> tuple[np.ndarray, np.ndarray]:
    """A quality (30°) Triangle mesh of the unit square, cells of edge about h."""
    out = _triangle().triangulate(SQUARE, f"pq30a{_area(h):.12f}")
    return out["vertices"].astype(np.float64), out["triangles"].astype(np.int64)


def graded_mesh(h_min: float, law: str) -> tuple[np.ndarray, np.ndarray]:
    """A 30° Triangle mesh graded as h_min (1 + 3 d(x, y)); d given by ``law``."""
    tr = _triangle()

    def size(c: np.ndarray) -> np.ndarray:
        x, y = c[:, 0], c[:, 1]
        d = {"y": y, "1-x": 1.0 - x, "centre": np.hypot(x - 0.5, y - 0.5)}[law]
        return h_min * (1.0 + GRADING * d)

    out = tr.triangulate(SQUARE, f"pq30a{_area(h_min * (1 + GRADING * 1.5)):.12f}")
    for _ in range(60):
        v, t = out["vertices"], out["triangles"]
        p = v[t]
        u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
        bound = _area(1.0) * size(p.mean(axis=1)) ** 2
        if (area <= bound).all():
            break
        mesh = {
            "vertices": v,
            "triangles": t,
            "segments": out["segments"],
            "triangle_max_area": bound,
        }
        out = tr.triangulate(mesh, "rpq30a")
    return out["vertices"].astype(np.float64), out["triangles"].astype(np.int64)


def mesh_for(example: int, size: str, grading: str):
    k = SIZES.index(size)
    if grading == "uniform":
        return uniform_mesh(UNIFORM_H[example][k])
    law = {1: "y", 2: "1-x", 3: "centre"}[example]
    return graded_mesh(GRADED_HMIN[example][k], law)


# ---------------------------------------------------------------------------
# Runs


def insert(points, triangles, curve, kind: str, **options) -> dict:
    """One insertion: statistics, the warning texts and the seconds (or the error)."""
    opts = Options(kind=kind, **options)
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            res = run(points, triangles, [curve], opts)
        except CurveInsertError as exc:
            return {"error": f"{type(exc).__name__}: {exc}"}
    stats = res.statistics
    texts = [str(w.message) for w in caught if issubclass(w.category, QualityWarning)]
    return {
        "input": stats["InitialMinAngle"],
        "final": stats["FinalMinAngle"],
        "refined": stats.get("RefinementPoints", 0),
        "vertices": stats["InitialVertices"],
        "warning": " | ".join(texts),
        "seconds": time.perf_counter() - start,
    }


def example_rows(sizes) -> list[dict]:
    rows = []
    spline = datasets.example_curve("example1").points
    leaves = {
        "paper's leaf": np.vstack([datasets.maple_leaf(), datasets.maple_leaf()[:1]]),
        "another leaf": np.vstack([another_leaf(), another_leaf()[:1]]),
    }
    for example in (1, 2, 3):
        for size in sizes:
            paper = datasets.PAPER_TABLE1[f"example{example}-{size}"]["FinalMinAngle"]
            for grading in ("uniform", "graded"):
                points, triangles = mesh_for(example, size, grading)
                curves = (
                    {"cubic": (spline, "spline")}
                    if example < 3
                    else {k: (c, "polyline") for k, c in leaves.items()}
                )
                for cname, (curve, kind) in curves.items():
                    r = insert(points, triangles, curve, kind)
                    r["mesh"] = f"example{example} {size} {grading}, {cname}"
                    r["paper"] = paper
                    if "error" not in r:
                        r["target"] = min(r["input"], paper)
                        r["pass"] = r["final"] >= r["target"] - 1e-9
                    rows.append(r)
                    print(_line(r), file=sys.stderr, flush=True)
    return rows


def shallow_rows() -> list[dict]:
    """Lines entering the square through y = 0 at shallow angles, and a point near a vertex."""
    points, triangles = uniform_mesh(UNIFORM_H[1][1])
    rows = []
    for angle in SHALLOW_ANGLES:
        a = math.radians(angle)
        d = np.array([math.cos(a), math.sin(a)])
        cross = np.array([0.3, 0.0])
        curve = np.array([cross - 0.05 * d, cross + 0.6 * d])
        rows.append(_shallow(points, triangles, curve, f"line crossing y = 0 at {angle:g}°", angle))
    # A curve ending 5.7 % of the length scale above a boundary vertex of y = 0.
    ls = eq1_length_scale(points, triangles)
    bottom = np.flatnonzero((points[:, 1] == 0.0) & (points[:, 0] > 0.3) & (points[:, 0] < 0.7))
    v = int(bottom[np.argmin(np.abs(points[bottom, 0] - 0.5))])
    end = points[v] + [0.0, NEAR_VERTEX * ls[v]]
    curve = np.array([end, end + [0.05, 0.4]])
    rows.append(
        _shallow(points, triangles, curve, "line ending 5.7 % LS above a boundary vertex", None)
    )
    return rows


def _shallow(points, triangles, curve, name: str, forced: float | None) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the clipped-curve notice: expected here
        r = insert(points, triangles, curve, "polyline")
    r["mesh"] = name
    r["paper"] = None
    if "error" not in r:
        r["target"] = (
            min(r["input"], MIN_ANGLE) if forced is None else min(r["input"], MIN_ANGLE, forced)
        )
        named = forced is not None and _names_crossing(r["warning"], forced)
        # A crossing forces cells of its own angle: reaching 99 % of it, with the
        # warning naming it, is the target (as tests/test_quality_independent.py).
        r["pass"] = r["final"] >= r["target"] - 1e-9 or (named and r["final"] >= 0.99 * forced)
    print(_line(r), file=sys.stderr, flush=True)
    return r


def _names_crossing(text: str, angle: float) -> bool:
    """True when the warning names a boundary crossing of about ``angle`` degrees."""
    for found in re.findall(r"boundary crossing at ([0-9.]+)°", text):
        if abs(float(found) - angle) < 0.5:
            return True
    return False


# ---------------------------------------------------------------------------
# Output


def _line(r: dict) -> str:
    if "error" in r:
        return f"{r['mesh']}: {r['error']}"
    verdict = "ok" if r["pass"] else "FAIL"
    return f"{r['mesh']}: {r['final']:.2f}° (target {r['target']:.2f}°) {verdict}"


def markdown(rows: list[dict]) -> str:
    head = "| Mesh | Verts | Input min ∠ | Paper | Target | Ours | Refine | Pass | QualityWarning |"
    lines = [head, "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['mesh']} | | | | | error | | FAIL | {r['error']} |")
            continue
        paper = "–" if r["paper"] is None else f"{r['paper']:.2f}°"
        lines.append(
            f"| {r['mesh']} | {r['vertices']} | {r['input']:.2f}° | {paper} | {r['target']:.2f}° "
            f"| {r['final']:.2f}° | {r['refined']} | {'ok' if r['pass'] else 'FAIL'} "
            f"| {r['warning'] or '–'} |"
        )
    passed = sum(1 for r in rows if r.get("pass"))
    lines += ["", f"{passed} of {len(rows)} rows pass."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default=",".join(SIZES), help="comma-separated mesh sizes")
    parser.add_argument("--only", choices=("examples", "shallow"), help="run one set only")
    parser.add_argument("--output", help="also write the table to this markdown file")
    args = parser.parse_args(argv)
    sizes = [s for s in args.sizes.split(",") if s]
    unknown = set(sizes) - set(SIZES)
    if unknown:
        parser.error(f"unknown sizes {sorted(unknown)}; choose from {', '.join(SIZES)}")
    rows = []
    if args.only != "shallow":
        rows += example_rows(sizes)
    if args.only != "examples":
        rows += shallow_rows()
    text = markdown(rows)
    print(text)
    if args.output:
        head = "# Independently made meshes\n\nMade by `python examples/independent_meshes.py"
        head += " --output docs/independent_meshes.md`.\n\n"
        Path(args.output).write_text(head + text + "\n", encoding="utf-8")
    return 0 if all(r.get("pass") for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
