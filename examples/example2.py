"""Example 2 of the paper (section 4.2, Fig. 4): the cubic spline in a graded mesh.

    python examples/example2.py [--size coarse|medium|fine] [-o OUT] [--screenshot PNG]

The mesh is a graded quality mesh of the unit square made with Triangle, its
size growing linearly from the right edge, h(x) = h_right (1 + 8 (1 - x)), so
most vertices cluster at x = 1 (coarse: 49 vertices; medium: 8 228; fine:
34 172, the fine one needs ``pip install triangle``).  The curve is the cubic of
Example 1; its spacing follows the grading.  Prints our Table 1 row beside the
paper's.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pvcurveinsert import datasets, insert_curve
from pvcurveinsert.api import curve_polydata
from pvcurveinsert.cli import format_table, save_mesh, screenshot, statistics

SIZES = ("coarse", "medium", "fine")


def run(size: str = "coarse", **options):
    """Insert the cubic into the Example 2 mesh of ``size``.

    Returns the result mesh (statistics in its field data) and the inserted
    curve as a polyline.
    """
    mesh, (points, kind) = datasets.example_inputs(f"example2-{size}")
    out, result = insert_curve(mesh, points, kind=kind, return_result=True, **options)
    return out, curve_polydata(result)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", choices=SIZES, default="coarse")
    parser.add_argument("--length-scale-factor", type=float, default=1.0)
    parser.add_argument("-o", "--output", type=Path, help="write the result mesh here")
    parser.add_argument("--screenshot", type=Path, help="render the result to this PNG")
    args = parser.parse_args(argv)

    name = f"example2-{args.size}"
    out, curve = run(args.size, length_scale_factor=args.length_scale_factor)
    rows = [(f"ours ({name})", statistics(out)), ("paper", datasets.PAPER_TABLE1[name])]
    print(format_table(rows))
    if args.output:
        save_mesh(out, args.output)
    if args.screenshot:
        screenshot(out, curve, args.screenshot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
