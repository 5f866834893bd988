"""The chord-error bound on Example 2's coarse mesh: the curve's shape resolved.

    python examples/chord_error.py [--bound B] [--screenshot PNG]

On the coarse graded mesh (49 vertices) the paper's spacing, taken from the
mesh alone, puts 8 vertices on the cubic, and the chords between them cut its
bends (the paper's Fig. 4f).  ``max_chord_error=B`` caps the spacing where a
chord would leave the curve by more than B local length scales, graded back
to the length scale.  Prints the largest chord deviation (the distance of the
curve from its chord, sampled densely) with and without the bound, and draws
both meshes side by side, the true curve thick on top
(docs/images/chord_error_example2.png).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

import pvcurveinsert as pci
from pvcurveinsert import datasets
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.lengthscale import LengthScaleField

IMAGE = Path(__file__).resolve().parents[1] / "docs" / "images" / "chord_error_example2.png"
BOUND = 0.01


def chord_deviations(curve: Curve, s: np.ndarray, n: int = 400) -> np.ndarray:
    """The largest distance of the curve from each chord between consecutive arc lengths ``s``."""
    out = np.empty(len(s) - 1)
    for k, (a, b) in enumerate(zip(s[:-1], s[1:], strict=True)):
        x = curve.xy(np.linspace(a, b, n))
        d = x[-1] - x[0]
        cross = d[0] * (x[:, 1] - x[0, 1]) - d[1] * (x[:, 0] - x[0, 0])
        out[k] = np.max(np.abs(cross)) / np.hypot(d[0], d[1])
    return out


def run(bound: float = BOUND) -> dict:
    """Insert Example 2's cubic into the coarse mesh without and with ``max_chord_error``.

    Returns, per setting (0 and ``bound``), the output mesh, the curve vertices'
    arc lengths, the chord deviations and the bound at each chord (``bound``
    times the input length scale at its middle).
    """
    mesh, ec = datasets.example_inputs("example2-coarse")
    curve = Curve(ec.points, kind=ec.kind)
    runs = {}
    for b in (0.0, bound):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pci.QualityWarning)
            out, res = pci.insert_curve(
                mesh, ec.points, kind=ec.kind, max_chord_error=b, return_result=True
            )
        cm = res.checked_mesh
        field = LengthScaleField(cm.xy, cm.tris, cm.measures.length_scale)
        s = np.sort(curve.closest(res.curve_points[:, :2])[0])
        mid = curve.xy(0.5 * (s[1:] + s[:-1]))
        runs[b] = {
            "mesh": out,
            "s": s,
            "deviation": chord_deviations(curve, s),
            "allowed": bound * field(mid),
        }
    runs["curve"] = curve
    return runs


def draw(runs: dict, bound: float, filename: Path) -> None:
    """Both meshes side by side on one MinAngle colour bar, the true curve on top."""
    from pvcurveinsert.plotting import compare

    curve = runs["curve"]
    dense = curve.xy(np.linspace(0.0, curve.length, 800))
    off, on = runs[0.0], runs[bound]
    titles = tuple(
        f"{label}: {len(r['s'])} vertices, error {r['deviation'].max():.2g}"
        for label, r in (("off", off), (f"max_chord_error {bound:g}", on))
    )
    compare(
        off["mesh"],
        on["mesh"],
        titles=titles,
        curves=(dense, dense),
        filename=filename,
        off_screen=True,
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bound", type=float, default=BOUND, help="max_chord_error (in LS)")
    parser.add_argument("--screenshot", type=Path, default=None, help=f"PNG (default {IMAGE})")
    args = parser.parse_args(argv)
    runs = run(args.bound)
    for b in (0.0, args.bound):
        r = runs[b]
        over = int(np.sum(r["deviation"] > r["allowed"]))
        stats = r["mesh"].field_data
        print(
            f"max_chord_error={b:g}: {len(r['s'])} curve vertices, max chord deviation "
            f"{r['deviation'].max():.3g} (bound {args.bound:g} LS = {r['allowed'].min():.3g} to "
            f"{r['allowed'].max():.3g}; chords over it: {over}), "
            f"final min angle {float(stats['FinalMinAngle'][0]):.2f} deg, "
            f"refinement points {int(stats['RefinementPoints'][0])}"
        )
    draw(runs, args.bound, args.screenshot or IMAGE)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
