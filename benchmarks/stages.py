"""Time per stage of the engine alone, on the scaling benchmark's meshes.

``scaling.py`` times ``insert_curve`` end to end among other methods, with
Triangle runs and deep copies in between; this script repeats only the
engine's ``pipeline.run`` on numpy arrays and prints the median time of each
stage, which shows what a stage costs without the rest of the benchmark
around it, then each stage's share of the engine's time (in percent) and the
mean share over the rows: the progress weights of ``pipeline.STAGES`` come
from that last line::

    python benchmarks/stages.py                       # 40 k and 1 M vertices, both curves
    python benchmarks/stages.py --sizes 250000 --reps 9

The meshes come from ``scaling.py``'s cache (made on first use).
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from scaling import BAND_STAGES, CURVES, STAGES, square_mesh

from pvcurveinsert.core import pipeline
from pvcurveinsert.core.pages import batch_process


def stage_medians(n: int, curve: str, reps: int) -> dict[str, float]:
    """Median seconds of each stage (and ``total``) over ``reps`` runs after a warm-up."""
    points, tris = square_mesh(n)
    control = CURVES[curve]()
    with warnings.catch_warnings(), batch_process():  # as the command line runs
        warnings.simplefilter("ignore")
        pipeline.run(points, tris, [control])  # warm-up
        runs = [pipeline.run(points, tris, [control]).timings for _ in range(reps)]
    keys = [*STAGES, "total"]
    return {k: float(np.median([r.get(k, 0.0) for r in runs])) for k in keys}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[40_000, 1_000_000])
    parser.add_argument("--curves", nargs="+", choices=sorted(CURVES), default=["cubic", "circle"])
    parser.add_argument("--reps", type=int, default=7)
    args = parser.parse_args()
    print("| vertices | curve | " + " | ".join(STAGES) + " | band work | total |")
    print("|---" * (len(STAGES) + 4) + "|")
    shares = []
    for n in args.sizes:
        for curve in args.curves:
            med = stage_medians(n, curve, args.reps)
            band_work = sum(med[s] for s in BAND_STAGES)
            cells = [f"{1e3 * med[s]:.1f}" for s in STAGES]
            total = f"{1e3 * band_work:.1f} | {1e3 * med['total']:.1f}"
            vertices = len(square_mesh(n)[0])
            print(f"| {vertices:,} | {curve} | " + " | ".join(cells) + f" | {total} |", flush=True)
            shares.append(stage_shares(med))
    print()
    print("| stage | " + " | ".join(f"share {k + 1} (%)" for k in range(len(shares))) + " | mean |")
    print("|---" * (len(shares) + 2) + "|")
    for s in STAGES:
        row = [f"{100.0 * sh[s]:.1f}" for sh in shares]
        mean = 100.0 * float(np.mean([sh[s] for sh in shares]))
        print(f"| {s} | " + " | ".join(row) + f" | {mean:.1f} |")


def stage_shares(med: dict[str, float]) -> dict[str, float]:
    """Each stage's share of the sum of the stages (which is about the total).

    Examples
    --------
    >>> stage_shares({**{s: 0.0 for s in STAGES}, "band": 1.0, "stitching": 3.0})["band"]
    0.25
    """
    total = sum(med[s] for s in STAGES)
    return {s: med[s] / total for s in STAGES}


if __name__ == "__main__":
    main()
