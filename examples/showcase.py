"""The README's pictures of what an insertion did: python examples/showcase.py [--out docs/images].

Example 1's cubic in the medium mesh (8 314 vertices):

* ``readme_example1.png`` -- ``plot_mesh(out, curve=result)``: MinAngle, the curve in red
  (the README's first example draws exactly this);
* ``point_status.png`` -- ``plot_mesh(out, "PointStatus", ...)``, zoomed: the categories
  unchanged / moved / on curve / refinement as dots;
* ``cell_status.png`` -- ``plot_mesh(out, "CellStatus", ...)``: unchanged against new or
  modified cells;
* ``quality_report.png`` -- ``quality_report(mesh, out)``: the band's minimum angles before
  and after;
* ``live_editor.png`` -- a frame of ``pvcurveinsert.interactive(mesh, curve)`` after one
  handle was dragged (driven off-screen, as tests/test_interactive.py does).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pyvista as pv

import pvcurveinsert
from pvcurveinsert import plotting

CUBIC = [[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]]
ZOOM = (0.22, 0.52, 0.3, 0.6)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/images"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    pv.OFF_SCREEN = True

    mesh = pvcurveinsert.datasets.example_mesh("example1-medium")
    out, result = pvcurveinsert.insert_curve(mesh, CUBIC, return_result=True)
    written = []

    def save(name):
        written.append(args.out / name)
        return args.out / name

    plotting.plot_mesh(
        out, curve=result, title="Example 1, medium mesh", filename=save("readme_example1.png")
    )
    plotting.plot_mesh(
        out,
        "PointStatus",
        curve=result,
        bounds=ZOOM,
        title="PointStatus (zoom)",
        filename=save("point_status.png"),
    )
    plotting.plot_mesh(
        out, "CellStatus", curve=result, title="CellStatus", filename=save("cell_status.png")
    )
    plotting.quality_report(mesh, out, filename=save("quality_report.png"))

    live = pvcurveinsert.interactive(mesh, CUBIC, show=False, off_screen=True)
    live.widget.SetHandlePosition(1, 0.3, 0.25, 0.0)  # drag the second handle down
    live.widget.InvokeEvent("EndInteractionEvent")
    live.screenshot(save("live_editor.png"))
    print("live editor:", live.status().splitlines()[0])
    live.close()
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
