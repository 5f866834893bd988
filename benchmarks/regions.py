"""Region labelling benchmark: the whole-mesh union-find against the loop geometry.

On the 1 M-vertex Triangle mesh of the unit square of ``scaling.py`` it runs
``insert_curve`` end to end for the closed circle and the open cubic of
``scaling.py``, and for the circle on a mesh that carries an input ``Region``
(left half 0, right half 1), alternately with

* ``old``: the ``Region`` labelled by the whole-mesh union-find
  (``label_regions`` without ``connected=``, as before the loop path), and
* ``new``: the labelling as the engine does it now,

and reports the median time of the ``label_regions`` call (0 when the
band-sized shortcut decides) and of the whole call, and whether both give the
same ``Region`` (they must)::

    python benchmarks/regions.py              # 1 M vertices, 5 repetitions
    python benchmarks/regions.py --size 40000 --reps 3
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scaling  # noqa: E402  (the mesh builder and the curves)

from pvcurveinsert.core import assemble  # noqa: E402

_REAL = assemble.label_regions


def _timed(mode: str, spent: list):
    """A stand-in for ``assemble.label_regions`` that records its time; ``old``
    drops the hint that enables the loop path."""

    def label(*args, **kwargs):
        if mode == "old":
            kwargs["connected"] = False
        t = time.perf_counter()
        out = _REAL(*args, **kwargs)
        spent.append(time.perf_counter() - t)
        return out

    return label


def one(mesh, curve: np.ndarray, mode: str):
    """(label seconds, insert seconds, Region) of one run."""
    spent: list = []
    assemble.label_regions = _timed(mode, spent)
    try:
        out, _res, seconds = scaling.run_insert(mesh, curve)
    finally:
        assemble.label_regions = _REAL
    return sum(spent), seconds, np.asarray(out.cell_data["Region"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--reps", type=int, default=5)
    args = parser.parse_args()
    points, tris = scaling.square_mesh(args.size)
    plain = scaling.pyvista_mesh(points, tris)
    carrying = plain.copy()
    centre_x = points[tris, 0].mean(axis=1)
    carrying.cell_data["Region"] = (centre_x > 0.5).astype(np.int32)
    cases = [
        ("circle", plain, scaling.circle()),
        ("cubic", plain, scaling.cubic()),
        ("circle, input Region", carrying, scaling.circle()),
    ]
    print(f"{len(points)} vertices, {len(tris)} cells, median of {args.reps}\n")
    print("| case | label old (s) | label new (s) | insert_curve old (s) | new (s) | same |")
    print("|---|---:|---:|---:|---:|:---:|")
    for name, mesh, curve in cases:
        one(mesh, curve, "new")  # warm up
        times = {"old": ([], []), "new": ([], [])}
        regions = {}
        for _ in range(args.reps):
            for mode in ("old", "new"):  # alternately: drift hits both alike
                label, total, region = one(mesh, curve, mode)
                times[mode][0].append(label)
                times[mode][1].append(total)
                regions[mode] = region
        same = np.array_equal(regions["old"], regions["new"])
        med = {k: [statistics.median(v[0]), statistics.median(v[1])] for k, v in times.items()}
        print(
            f"| {name} | {med['old'][0]:.3f} | {med['new'][0]:.3f} "
            f"| {med['old'][1]:.3f} | {med['new'][1]:.3f} | {'yes' if same else 'NO'} |"
        )


if __name__ == "__main__":
    main()
