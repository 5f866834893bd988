"""Example 4 of the paper (section 4.4, Fig. 6): the cubic spline in poor meshes.

    python examples/example4.py [--mesh uniform|graded] [-o OUT] [--screenshot PNG]

The meshes are the coarse meshes of Examples 1 and 2 with every interior vertex
moved at random (seeded; up to 0.8 of its shortest edge, never below a 2° angle,
so every triangle stays counter-clockwise): minimum angles of 3.10° and 2.74°.
The cubic of Example 1 is inserted; the cells near the curve come out of good
quality, the rest of the mesh stays exactly as it was, poor cells included.
Prints the Table 1 row and the minimum angle of the replaced input cells beside
that of the cells that replaced them.
"""

from __future__ import annotations

import numpy as np

from pvcurveinsert import datasets, insert_curve
from pvcurveinsert.api import annotated_input, curve_polydata
from pvcurveinsert.cli import example_parser, format_table, statistics, write_outputs

MESHES = ("uniform", "graded")


def run(mesh_name: str = "uniform", **options):
    """Insert the cubic into the perturbed mesh; return the result, the curve, the input.

    The input comes back annotated with ``MinAngle`` on its cells.
    """
    mesh, (points, kind) = datasets.example_inputs(f"example4-{mesh_name}")
    out, result = insert_curve(mesh, points, kind=kind, return_result=True, **options)
    return out, curve_polydata(result), annotated_input(mesh, result)


def near_curve_quality(out, annotated) -> tuple[float, float]:
    """Smallest angle of the input cells that were replaced, and of their replacements."""
    status = np.asarray(out.cell_data["CellStatus"])
    kept = np.asarray(out.cell_data["OriginalCellId"])[status == 0]
    replaced = np.setdiff1d(np.arange(annotated.n_cells), kept)
    before = float(np.min(annotated.cell_data["MinAngle"][replaced]))
    after = float(np.min(out.cell_data["MinAngle"][status != 0]))
    return before, after


def main(argv: list[str] | None = None) -> int:
    args = example_parser(__doc__.splitlines()[0], "mesh", MESHES).parse_args(argv)
    out, curve, annotated = run(args.mesh, length_scale_factor=args.length_scale_factor)
    print(format_table([(f"ours (example4-{args.mesh})", statistics(out))]))
    before, after = near_curve_quality(out, annotated)
    print(f"min angle near the curve: {before:.2f}° in the replaced cells, {after:.2f}° after")
    unchanged = int(np.count_nonzero(out.cell_data["CellStatus"] == 0))
    print(f"{unchanged} of {annotated.n_cells} input cells unchanged")
    write_outputs(out, curve, args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
