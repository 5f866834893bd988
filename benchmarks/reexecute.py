"""Re-executing the VTK filter after the curve moved: with and without reusing the mesh checks.

In ParaView the filter re-executes whenever the curve or an option changes,
on the same input mesh.  ``CurveInsertFilter`` then reuses the whole-mesh
checks and measures of its last run (while the mesh's modification times
stay the same).  This script moves the curve a little before every update of
one filter, alternating between leaving the mesh alone (the checks are
reused) and calling ``Modified()`` on its points (everything is checked
again), and prints the median update times side by side::

    python benchmarks/reexecute.py                  # 1 M vertices, the cubic, 5 updates each
    python benchmarks/reexecute.py --size 250000 --reps 9

The meshes come from ``scaling.py``'s cache.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from scaling import CURVES, square_mesh
from vtkmodules.vtkFiltersSources import vtkPolyLineSource

from pvcurveinsert.algorithm import CurveInsertFilter
from pvcurveinsert.vtkio import arrays_to_unstructured_grid


def curve_source(points: np.ndarray) -> vtkPolyLineSource:
    source = vtkPolyLineSource()
    source.SetNumberOfPoints(len(points))
    move(source, points, 0.0)
    return source


def move(source: vtkPolyLineSource, points: np.ndarray, dy: float) -> None:
    for i, (x, y) in enumerate(points):
        source.SetPoint(i, x, y + dy, 0.0)


def measure(n: int, curve: str, reps: int) -> dict:
    """Median seconds of an update with the checks reused and with the mesh modified."""
    grid = arrays_to_unstructured_grid(*square_mesh(n))
    control = CURVES[curve]()
    source = curve_source(control)
    f = CurveInsertFilter()
    f.SetInputDataObject(0, grid)
    f.SetInputConnection(1, source.GetOutputPort())
    f.Update()  # the first run checks the mesh
    times: dict[str, list[float]] = {"reused": [], "checked": []}
    flags: dict[str, list[int]] = {"reused": [], "checked": []}
    for k in range(2 * reps):
        mode = ("reused", "checked")[k % 2]
        move(source, control, 0.002 * (k + 1))
        if mode == "checked":
            grid.GetPoints().Modified()
        t = time.perf_counter()
        f.Update()
        times[mode].append(time.perf_counter() - t)
        flags[mode].append(int(f.LastResult.statistics["ReusedMeshChecks"]))
    return {m: float(np.median(v)) for m, v in times.items()} | {"flags": flags}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--curve", choices=sorted(CURVES), default="cubic")
    parser.add_argument("--reps", type=int, default=5)
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = measure(args.size, args.curve, args.reps)
    vertices = len(square_mesh(args.size)[0])
    print(f"{vertices:,} vertices, {args.curve}, medians of {args.reps} updates each\n")
    print("| mesh between updates | update after moving the curve |")
    print("|---|---|")
    print(f"| unchanged (checks reused) | {1e3 * res['reused']:.0f} ms |")
    print(f"| points Modified() (checked again) | {1e3 * res['checked']:.0f} ms |")
    return res


if __name__ == "__main__":
    main()
