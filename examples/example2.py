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

from pvcurveinsert.cli import example_main, run_example

SIZES = ("coarse", "medium", "fine")


def run(size: str = "coarse", **options):
    """Insert the cubic into the Example 2 mesh of ``size``.

    Returns the result mesh (statistics in its field data) and the inserted
    curve as a polyline.
    """
    return run_example(f"example2-{size}", **options)


def main(argv: list[str] | None = None) -> int:
    return example_main("example2", argv, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
