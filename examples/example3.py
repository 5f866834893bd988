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

from pvcurveinsert.cli import example_main, run_example

SIZES = ("coarse", "medium", "fine")


def run(size: str = "coarse", **options):
    """Insert the maple leaf into the Example 3 mesh of ``size``.

    Returns the result mesh (statistics in its field data) and the inserted
    curve as a polyline.
    """
    return run_example(f"example3-{size}", **options)


def main(argv: list[str] | None = None) -> int:
    return example_main("example3", argv, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
