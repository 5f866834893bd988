"""Example 3 of the paper (section 4.3, Fig. 5): a maple leaf in a uniform mesh.

    python examples/example3.py [--size coarse|medium|fine] [-o OUT] [--screenshot PNG]

The curve is a closed polyline of 33 straight lines with sharp corners and a
stem (``pvcurveinsert/data/maple_leaf.csv``), inserted in polyline mode: every
corner becomes a mesh vertex and each straight piece is spaced on its own.  The
mesh is a uniform quality mesh of the unit square made with Triangle (coarse:
616 vertices; medium: 14 586; fine: 56 960, the fine one needs
``pip install triangle``).  Cells at the leaf's sharp corners keep the corner's
angle, so the final minimum angle is below the input's.  Prints our Table 1
row beside the paper's.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pvcurveinsert import datasets, insert_curve
from pvcurveinsert.api import curve_polydata
from pvcurveinsert.cli import format_table, save_mesh, screenshot, statistics

SIZES = ("coarse", "medium", "fine")


def run(size: str = "coarse", **options):
    """Insert the maple leaf into the Example 3 mesh of ``size``.

    Returns the result mesh (statistics in its field data) and the inserted
    curve as a polyline.
    """
    mesh, (points, kind) = datasets.example_inputs(f"example3-{size}")
    out, result = insert_curve(mesh, points, kind=kind, return_result=True, **options)
    return out, curve_polydata(result)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", choices=SIZES, default="coarse")
    parser.add_argument("--length-scale-factor", type=float, default=1.0)
    parser.add_argument("-o", "--output", type=Path, help="write the result mesh here")
    parser.add_argument("--screenshot", type=Path, help="render the result to this PNG")
    args = parser.parse_args(argv)

    name = f"example3-{args.size}"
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
