"""Table 1 of the paper, rerun: our numbers beside the paper's, for every row.

    python examples/table1.py                       # all sizes, writes docs/table1.md
    python examples/table1.py --sizes coarse,medium --output -   # stdout only

Each mesh of Examples 1-3 (and the two poor meshes of Example 4, which have no
row in the paper) is run twice: with the length scale of eq. (1) as it stands
(``length_scale_factor=1``) and scaled by sqrt(pi / sqrt(3)) = 1.3468, which
turns eq. (1)'s 0.7425 h on an equilateral mesh of edge h back into h, the
spacing the paper's point counts suggest.  Below the table, the targets of the
reproduction are checked row by row: final minimum angle at least the paper's,
unchanged fraction at least the paper's, refinement points of the maple leaf no
more than the paper's, inserted points within 20 % of the paper's.  The fine
meshes need ``pip install triangle``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

from pvcurveinsert import CurveInsertError, datasets, insert_curve
from pvcurveinsert.cli import statistics

ROOT = Path(__file__).resolve().parents[1]
FACTORS = (1.0, math.sqrt(math.pi / math.sqrt(3.0)))
EXAMPLES = ("example1", "example2", "example3")
SIZES = ("coarse", "medium", "fine")
# (header, statistic, format) of the markdown table.
COLUMNS = (
    ("Initial Verts", "InitialVertices", "d"),
    ("Min ∠", "InitialMinAngle", ".2f"),
    ("Remove", "Removed", "d"),
    ("Insert", "Inserted", "d"),
    ("Smooth", "Smoothed", "d"),
    ("Refine", "RefinementPoints", "d"),
    ("Final Verts", "FinalVertices", "d"),
    ("Min ∠", "FinalMinAngle", ".2f"),
    ("Unch. Verts", "UnchangedVertices", "d"),
    ("Sweeps", "EquidistributionSweeps", "d"),
)


def run_row(name: str, factor: float) -> dict:
    """Our statistics for mesh ``name`` (plus ``Seconds``), or ``{"Error": message}``."""
    try:
        mesh, (points, kind) = datasets.example_inputs(name)
    except ImportError as exc:
        return {"Error": str(exc)}
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # quality warnings show in the numbers
            out = insert_curve(mesh, points, kind=kind, length_scale_factor=factor)
    except CurveInsertError as exc:
        return {"Error": str(exc)}
    stats = statistics(out)
    stats["Seconds"] = time.perf_counter() - start
    return stats


def checks(name: str, ours: dict) -> list[str]:
    """The reproduction targets for one row, as 'ok'/'MISS' strings."""
    paper = datasets.PAPER_TABLE1.get(name)
    if paper is None or "Error" in ours:
        return []
    out = []
    if "FinalMinAngle" in paper:
        ok = ours["FinalMinAngle"] >= paper["FinalMinAngle"]
        out.append(_verdict(ok, f"min ∠ {ours['FinalMinAngle']:.2f}° ≥ {paper['FinalMinAngle']}°"))
    if "UnchangedVertices" in paper and "InitialVertices" in paper:
        theirs = paper["UnchangedVertices"] / paper["InitialVertices"]
        mine = ours["UnchangedVertices"] / ours["InitialVertices"]
        out.append(_verdict(mine >= theirs, f"unchanged {mine:.1%} ≥ {theirs:.1%}"))
    if name.startswith("example3"):
        ok = ours["RefinementPoints"] <= paper["RefinementPoints"]
        out.append(_verdict(ok, f"refine {ours['RefinementPoints']} ≤ {paper['RefinementPoints']}"))
    if "Inserted" in paper:
        ratio = ours["Inserted"] / paper["Inserted"]
        out.append(_verdict(abs(ratio - 1.0) <= 0.2, f"insert {ratio:.2f}× the paper's"))
    return out


def _verdict(ok: bool, text: str) -> str:
    return f"{'ok' if ok else 'MISS'}: {text}"


def mesh_names(sizes: list[str]) -> list[str]:
    names = [f"{example}-{size}" for example in EXAMPLES for size in sizes]
    return names + ["example4-uniform", "example4-graded"]


def markdown(results: dict[str, dict[float, dict]]) -> str:
    """The table and the checks, as markdown."""
    header = ["Mesh", "Source", *(h for h, _, _ in COLUMNS), "Time"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, by_factor in results.items():
        paper = datasets.PAPER_TABLE1.get(name)
        if paper is not None:
            lines.append(_row(name, "paper", paper))
        for factor, stats in by_factor.items():
            lines.append(_row(name, f"ours, LS × {factor:.4g}", stats))
    lines += ["", "Targets (per row and length-scale factor):", ""]
    for name, by_factor in results.items():
        for factor, stats in by_factor.items():
            verdicts = checks(name, stats)
            if verdicts:
                lines.append(f"- {name}, LS × {factor:.4g}: " + "; ".join(verdicts))
    lines += ["", *near_curve_lines(), "", WHY_MISSES, "", INDEPENDENT]
    return "\n".join(lines) + "\n"


def near_curve_lines() -> list[str]:
    """Example 4: the quality of the cells the insertion replaced, before and after.

    The mesh-wide minimum angle of Example 4 is that of the untouched poor cells, so
    the table cannot show the improvement near the curve; this does.
    """
    example4 = _sibling("example4")
    out = ["Example 4, near the curve (the rest of the mesh is untouched):", ""]
    for which in ("uniform", "graded"):
        mesh, _curve, annotated = example4.run(which)
        before, after = example4.near_curve_quality(mesh, annotated)
        out.append(
            f"- example4-{which}: smallest angle of the replaced input cells {before:.2f}°, "
            f"of the new cells {after:.2f}°"
        )
    return out


def _sibling(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


WHY_MISSES = """Why some targets are missed (details in [algorithm.md](algorithm.md)):

- **Inserted points.** Eq. (1) taken literally gives 0.7425 h on an equilateral mesh of edge h;
  the paper's counts sit between our LS × 1 and LS × 1/0.7425 rows, closer to the latter on
  Example 1 coarse (11 points exactly) and to the former on the finer meshes. Neither constant
  matches every row, which suggests the authors' meshes or length scale differed in details the
  paper does not give.
- **Example 2 fine.** The paper inserts 316 points into its graded 33 952-vertex mesh, more
  than the 253 it inserts into the uniform 40 411-vertex mesh of Example 1 with the same curve;
  no mesh graded towards the right edge gives that, so our graded meshes (size growing from
  the right edge, see `pvcurveinsert/datasets.py`) get fewer. Its input mesh's own minimum
  angle (30.00°) is below the paper's final 30.06°, so that target cannot be met either.
- **Unchanged vertices on Example 1 medium** (98.3 % against 98.6 %): with our denser spacing
  the ½ LS removal rule takes a few more vertices, and smoothing moves a few more.
- **Refinement points on Example 3 fine** (LS × 1: 4 against the paper's 3): the polishing
  after refinement spends them to keep the input's minimum angle, 30.01° (28.66° and no
  refinement point without it; the paper ends at 26.78°). Each point is kept only because it
  lifts the worst cell; Example 3 coarse and medium stay within the paper's counts."""


INDEPENDENT = """On meshes made independently of these (other Triangle switches, graded by
other laws, another 33-segment maple leaf) and on shallow boundary crossings:
[independent_meshes.md](independent_meshes.md), made by `python examples/independent_meshes.py`.
The final minimum angle there reaches min(input's, paper's) on every row of Examples 1-3: after
refinement, the cells below the band's input minimum angle are polished (smoothing, a flip at a
curve corner, removal of a vertex the run added, or a refinement that lowers nothing), each trial
kept only if it
lifts the worst cell (`pvcurveinsert/core/polish.py`)."""


def _row(name: str, source: str, stats: dict) -> str:
    if "Error" in stats:
        cells = [f"error: {stats['Error']}"] + [""] * len(COLUMNS)
    else:
        cells = [_cell(stats.get(key), fmt) for _, key, fmt in COLUMNS]
        cells.append(f"{stats['Seconds']:.1f} s" if "Seconds" in stats else "")
    return "| " + " | ".join([name, source, *cells]) + " |"


def _cell(value, fmt: str) -> str:
    if value is None:
        return "–"
    return format(int(value) if fmt == "d" else float(value), fmt) + ("°" if fmt != "d" else "")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default=",".join(SIZES), help="comma-separated mesh sizes")
    parser.add_argument(
        "--factors",
        default=",".join(f"{f:.6g}" for f in FACTORS),
        help="comma-separated length_scale_factor values (default: 1 and 1.34677)",
    )
    parser.add_argument(
        "--output", default=str(ROOT / "docs" / "table1.md"), help="markdown file, or - for none"
    )
    args = parser.parse_args(argv)
    sizes = [s for s in args.sizes.split(",") if s]
    factors = [float(f) for f in args.factors.split(",") if f]
    unknown = set(sizes) - set(SIZES)
    if unknown:
        parser.error(f"unknown sizes {sorted(unknown)}; choose from {', '.join(SIZES)}")

    results: dict[str, dict[float, dict]] = {}
    for name in mesh_names(sizes):
        results[name] = {}
        for factor in factors:
            print(f"{name}, LS × {factor:.4g} ...", file=sys.stderr, flush=True)
            results[name][factor] = run_row(name, factor)
    text = "# Table 1, rerun\n\nMade by `python examples/table1.py`.\n\n" + markdown(results)
    print(text)
    if args.output != "-":
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
