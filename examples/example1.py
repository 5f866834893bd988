"""Example 1 of the paper (section 4.1, Fig. 3): the cubic spline in a uniform mesh.

    python examples/example1.py [--size coarse|medium|fine] [-o OUT] [--screenshot PNG]

The mesh is a uniform quality mesh of the unit square made with Triangle
(coarse: 104 vertices, min angle 34.14°; medium: 8 314; fine: 40 009, the fine
one needs ``pip install triangle``).  The curve is the parametric cubic spline
through (0, 0.5), (0.3, 0.4), (0.7, 0.6), (1, 0.5); it runs from the left edge
to the right edge and passes exactly through the mesh vertices Triangle puts at
(0, 0.5), (0.5, 0.5) and (1, 0.5).  Prints our Table 1 row beside the paper's.
"""

from __future__ import annotations

from pvcurveinsert.cli import example_main, run_example

SIZES = ("coarse", "medium", "fine")


def run(size: str = "coarse", **options):
    """Insert the cubic into the Example 1 mesh of ``size``.

    Returns the result mesh (statistics in its field data) and the inserted
    curve as a polyline.
    """
    return run_example(f"example1-{size}", **options)


def main(argv: list[str] | None = None) -> int:
    return example_main("example1", argv, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
