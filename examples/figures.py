"""Regenerate the pictures of the paper's Fig. 3-7 (and a locality picture) off-screen.

    python examples/figures.py [--images docs/images] [--doc docs/figures.md]

Writes the PNGs into ``docs/images/`` and the page that shows them, with
captions and the numbers of this run, into ``docs/figures.md``.  Deterministic:
the meshes, the insertion and Triangle are, and VTK renders off-screen the
same way every time (EGL or OSMesa; no display needed).

* Fig. 3 / Fig. 4: the six stages a-f of Example 1 / Example 2 coarse, one PNG
  per panel and one 2x3 picture.
* Fig. 5: Example 3 coarse (maple leaf), before and after, and its stem.
* Fig. 6: Example 4, the two perturbed meshes before and after; a white line
  separates the cells that changed from those that did not.
* Fig. 7: ours beside a mesh made from scratch by Triangle with the curve as
  a constraint, Examples 1, 2 and 3 (``from_scratch.py``; needs ``triangle``).
* Locality: Example 1 medium coloured by ``CellStatus``, whole and zoomed.

Every PNG is reduced to one fixed 256-colour palette (the pictures are flat
colours), which keeps the whole set near 2.5 MB.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import matplotlib
import numpy as np
from PIL import Image

from pvcurveinsert import QualityWarning, datasets, plotting
from pvcurveinsert.core import names
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.quality import min_angles
from pvcurveinsert.panels import (
    CURVE_COLOR,
    DEFAULT_CMAP,
    EDGE_COLOR,
    LIGHT_EDGE_COLOR,
    MARKER_COLORS,
    STATUS_COLORS,
)

HERE = Path(__file__).resolve().parent
IMAGES = HERE.parent / "docs" / "images"
DOC = HERE.parent / "docs" / "figures.md"
DENSE_SPACING = 0.002  # sampling of the exact curve, for drawing it
PAIR_PANEL = 700  # pixels per panel of the two-column pictures
FIG7_PANEL = 600  # pixels per panel of the 3x2 comparison
LEAF_ZOOM = (0.36, 0.64, 0.06, 0.34)  # around the maple leaf's stem
STEM = (0.485, 0.515, 0.11, 0.29)  # the stem's inside (data/maple_leaf.csv)
LOCALITY_ZOOM = (0.30, 0.62, 0.34, 0.66)  # a stretch of the cubic in Example 1 medium


@dataclass
class Run:
    """One insertion of the paper's examples, with its stages."""

    name: str
    mesh: object  # the input, a pyvista grid
    control_points: np.ndarray
    kind: str
    result: object  # InsertionResult

    @property
    def stats(self) -> dict:
        return self.result.statistics

    @property
    def exact_curve(self) -> np.ndarray:
        """The curve itself, densely sampled (the inserted one is a chain of edges)."""
        _, xy = Curve(self.control_points, kind=self.kind).polyline(DENSE_SPACING)
        return xy

    @property
    def curve_edges(self) -> list[np.ndarray]:
        return plotting.edge_lines(self.result.points, self.result.curve_edges)


@dataclass
class Section:
    """One figure of the page: a heading, a paragraph, pictures and single panels."""

    title: str
    text: str
    pictures: list = field(default_factory=list)  # (file, caption): shown
    panels: list = field(default_factory=list)  # (file, caption): listed with links


def insert(name: str) -> Run:
    """Run the engine on example mesh ``name`` with the default options, keeping stages."""
    mesh, (points, kind) = datasets.example_inputs(name)
    tris = mesh.cells_dict[int(plotting.pv.CellType.TRIANGLE)]
    with warnings.catch_warnings():
        # The maple leaf's sharp corners leave a cell below the target; the caption says so.
        warnings.simplefilter("ignore", QualityWarning)
        result = run(mesh.points, tris, [points], Options(kind=kind), keep_stages=True)
    return Run(name, mesh, points, kind, result)


def save(draw: Callable[[Path], object], path: Path) -> str:
    """Render with ``draw(path)``, then rewrite the PNG as a palette image."""
    draw(path)
    image = Image.open(path).convert("RGB")
    image.quantize(palette=_palette(), dither=Image.Dither.NONE).save(path, optimize=True)
    return path.name


def save_panels(panels, stem: str, suffixes, captions, images: Path) -> list[tuple[str, str]]:
    """One PNG per panel, ``{stem}_{suffix}.png``; returns (file, caption) pairs."""
    out = []
    for panel, suffix, caption in zip(panels, suffixes, captions, strict=True):
        file = save(
            lambda p, pn=panel: plotting.render([pn], filename=p), images / f"{stem}_{suffix}.png"
        )
        out.append((file, caption))
    return out


@lru_cache(maxsize=1)
def _palette() -> Image.Image:
    """A fixed 256-colour palette: the colour map, greys and every drawing colour.

    Fixed rather than adaptive, so that rare colours (a few markers) survive
    and the colour bar shows no banding; every picture uses the same one.
    """
    cmap = matplotlib.colormaps[DEFAULT_CMAP](np.linspace(0.0, 1.0, 200))[:, :3]
    greys = np.repeat(np.linspace(0.0, 1.0, 40)[:, None], 3, axis=1)
    named = [CURVE_COLOR, EDGE_COLOR, LIGHT_EDGE_COLOR, *STATUS_COLORS, *MARKER_COLORS]
    fixed = np.array([[int(c[i : i + 2], 16) / 255.0 for i in (1, 3, 5)] for c in named])
    colors = np.round(255.0 * np.vstack([cmap, greys, fixed])).astype(int)
    flat = colors.ravel().tolist()
    image = Image.new("P", (1, 1))
    image.putpalette(flat + [0] * (768 - len(flat)))
    return image


def deg(x: float) -> str:
    return f"{x:.2f}°"


def plural(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def snapshot_min_angle(r: Run, stage: str) -> float:
    snap = r.result.stage_snapshots[stage]
    return float(min_angles(snap["points"], snap["triangles"]).min())


# ---------------------------------------------------------------------------
# Fig. 3 and Fig. 4: the stages


def stage_figure(number: int, r: Run, images: Path) -> Section:
    s = r.stats
    panels = plotting.stage_panels(r.result, r.exact_curve)
    section = Section(
        f"Fig. {number}: {r.name}, the six stages",
        (
            f"`{r.name}`: {s['InitialVertices']} vertices, min angle "
            f"{deg(s['InitialMinAngle'])}. The cubic through (0, 0.5), (0.3, 0.4), (0.7, 0.6), "
            f"(1, 0.5) gets {s['Inserted']} points ({s['EquidistributionSweeps']} Gauss-Seidel "
            f"sweeps of eq. 4); {s['Removed']} vertices are removed, {s['Smoothed']} smoothed and "
            f"{s['RefinementPoints']} added by refinement. Final mesh: {s['FinalVertices']} "
            f"vertices, min angle {deg(s['FinalMinAngle'])}, {s['UnchangedVertices']} of the "
            f"{s['InitialVertices']} input vertices unchanged."
        ),
    )
    file = save(
        lambda p: plotting.render(panels, shape=(2, 3), filename=p),
        images / f"fig{number}_{r.name.split('-')[0]}_stages.png",
    )
    section.pictures.append(
        (file, "The six stages a-f; the curve is red, thin where it is not yet mesh edges.")
    )
    captions = stage_captions(r)
    suffixes = [f"{letter}_{stage}" for stage, letter, _ in plotting.STAGES]
    section.panels = save_panels(panels, f"fig{number}", suffixes, captions, images)
    return section


def stage_captions(r: Run) -> list[str]:
    s = r.stats
    snaps = r.result.stage_snapshots
    n_initial = sum(len(p) for p in snaps["placement"]["initial_points"])
    smoothed = plural(s["Smoothed"], "vertex", "vertices")
    refined = plural(s["RefinementPoints"], "point", "points")
    return [
        f"(a) The input mesh and the curve; min angle {deg(s['InitialMinAngle'])}.",
        (
            f"(b) The {n_initial} points of the initial placement (white; marching from the "
            "left end by the length scale) and their equidistributed positions (black)."
        ),
        (
            f"(c) The {s['Removed']} vertices closer to the curve than half the length scale "
            f"(magenta) are removed; min angle now {deg(snapshot_min_angle(r, 'removal'))}."
        ),
        (
            f"(d) The {s['Inserted']} curve points inserted as vertices (black); "
            f"min angle {deg(snapshot_min_angle(r, 'insertion'))}."
        ),
        (
            f"(e) Edge recovery by flips: the {len(snaps['recovery']['curve_edges'])} curve "
            f"edges (red) are mesh edges; min angle {deg(snapshot_min_angle(r, 'recovery'))}."
        ),
        (
            f"(f) After local Delaunay swaps, smoothing ({smoothed}) and refinement "
            f"({refined}): {s['FinalVertices']} vertices, min angle {deg(s['FinalMinAngle'])}."
        ),
    ]


# ---------------------------------------------------------------------------
# Fig. 5: the maple leaf


def leaf_figure(r: Run, images: Path) -> Section:
    s = r.stats
    after = plotting.to_grid(r.result)
    box = [plotting.rectangle(LEAF_ZOOM)]
    panels = [
        plotting.Panel(
            plotting.to_grid(r.mesh), "(a) initial mesh and curve", curves=[r.exact_curve]
        ),
        plotting.Panel(
            after, "(b) final mesh", curves=r.curve_edges, outlines=box, outline_color="black"
        ),
        plotting.Panel(
            after, "(c) final mesh, the stem (box in b)", curves=r.curve_edges, bounds=LEAF_ZOOM
        ),
    ]
    unchanged = s["UnchangedVertices"] / s["InitialVertices"]
    target = float(r.result.field_data["Option_min_angle"][0])
    if s["FinalMinAngle"] < target:
        quality = f"a cell at one of the leaf's sharp corners stays below the {target:g}° target"
    else:
        quality = f"above the {target:g}° target despite the leaf's sharp corners"
    x0, x1, y0, y1 = STEM
    xy = np.asarray(r.result.points)[:, :2]
    inside = (xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1)
    if inside.any():
        stem = f"{int(inside.sum())} of the mesh vertices lie inside the stem (0.03 wide)"
    else:
        stem = "no vertex lies inside the stem (0.03 wide): one layer of cells spans it"
    section = Section(
        "Fig. 5: Example 3 coarse, the maple leaf",
        (
            f"`{r.name}` with the closed polyline of 33 lines (polyline mode: every corner "
            f"becomes a vertex): {s['InitialVertices']} vertices, min angle "
            f"{deg(s['InitialMinAngle'])}; {s['Inserted']} points inserted, {s['Removed']} "
            f"removed, {s['Smoothed']} smoothed, {s['RefinementPoints']} refinement points "
            f"(paper: 11). Final mesh: {s['FinalVertices']} vertices, min angle "
            f"{deg(s['FinalMinAngle'])} (paper: 25.84°; {quality}). {s['UnchangedVertices']} "
            f"vertices ({unchanged:.0%}) are unchanged (paper: 78 %); {stem}."
        ),
    )
    file = save(lambda p: plotting.render(panels, filename=p), images / "fig5_leaf.png")
    section.pictures.append((file, "Before (a), after (b) and the stem (c)."))
    suffixes = ("a_before", "b_after", "c_stem")
    section.panels = save_panels(panels, "fig5", suffixes, [p.title + "." for p in panels], images)
    return section


# ---------------------------------------------------------------------------
# Fig. 6: poor meshes


def near_curve_angles(r: Run) -> tuple[float, float, float]:
    """Min angle of the replaced input cells, of the cells replacing them, of the rest."""
    status = np.asarray(r.result.cell_data[names.CELL_STATUS])
    kept = np.asarray(r.result.cell_data[names.ORIGINAL_CELL_ID])[status == names.CELL_UNCHANGED]
    before = np.asarray(r.result.input_cell_data[names.MIN_ANGLE])
    replaced = np.setdiff1d(np.arange(len(before)), kept)
    new = np.asarray(r.result.cell_data[names.MIN_ANGLE])[status != names.CELL_UNCHANGED]
    return float(before[replaced].min()), float(new.min()), float(before[kept].min())


def perturbed_figure(runs: list[Run], images: Path) -> Section:
    panels, texts = [], []
    for r, (la, lb) in zip(runs, ("ab", "cd"), strict=True):
        outline = plotting.changed_region_outline(r.result)
        before, after, rest = near_curve_angles(r)
        label = r.name.split("-")[1]
        panels += [
            plotting.Panel(
                plotting.to_grid(r.mesh),
                f"({la}) perturbed {label}: replaced cells {before:.1f}°",
                curves=[r.exact_curve],
                outlines=outline,
            ),
            plotting.Panel(
                plotting.to_grid(r.result),
                f"({lb}) after: new cells {after:.1f}°",
                curves=r.curve_edges,
                outlines=outline,
            ),
        ]
        s = r.stats
        texts.append(
            f"`{r.name}` ({s['InitialVertices']} vertices, min angle "
            f"{deg(s['InitialMinAngle'])}): the input cells that the insertion replaced (on "
            f"the curve's side of the white line) had a smallest angle of {deg(before)}; the "
            f"cells that replaced them have {deg(after)} ({s['Removed']} removed, "
            f"{s['Inserted']} inserted, {s['Smoothed']} smoothed, {s['RefinementPoints']} "
            "refinement points). Beyond the line the mesh is the input, bit for bit, poor cells "
            f"included (min angle there {deg(rest)}); {s['UnchangedVertices']} of "
            f"{s['InitialVertices']} vertices unchanged."
        )
    section = Section(
        "Fig. 6: Example 4, poor meshes",
        " ".join(texts) + " Cells below 20° all get the darkest colour.",
    )
    file = save(
        lambda p: plotting.render(panels, shape=(2, 2), panel_size=(PAIR_PANEL,) * 2, filename=p),
        images / "fig6_perturbed.png",
    )
    section.pictures.append(
        (file, "Left: the perturbed meshes of Examples 1 and 2 with the cubic; right: after.")
    )
    section.panels = save_panels(panels, "fig6", "abcd", [p.title + "." for p in panels], images)
    return section


# ---------------------------------------------------------------------------
# Fig. 7: from scratch with Triangle


def _from_scratch():
    """``examples/from_scratch.py``, whether this file runs as a script or is imported."""
    spec = importlib.util.spec_from_file_location("from_scratch", HERE / "from_scratch.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("from_scratch", module)  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def comparison_figure(runs: list[Run], images: Path) -> Section:
    from_scratch = _from_scratch()
    panels, pictures, versus = [], [], []
    for r in runs:
        s = r.stats
        example = r.name.split("-")[0]
        theirs = from_scratch.matched(
            plotting.curve_lines(r.result),
            r.mesh,
            s["FinalVertices"],
            grade=example == "example2",
        )
        angle = float(min_angles(theirs.points, theirs.triangles).min())
        versus.append(
            f"{example.replace('example', 'Example ')} {deg(s['FinalMinAngle'])} against "
            f"{deg(angle)} ({s['FinalVertices']} and {theirs.n_points} vertices)"
        )
        pair = [
            plotting.Panel(
                plotting.to_grid(r.result),
                f"{example.replace('example', 'Example ')}, ours: {s['FinalVertices']} vertices, "
                f"{s['FinalMinAngle']:.1f}°",
                curves=r.curve_edges,
            ),
            plotting.Panel(
                plotting.to_grid({"points": theirs.points, "triangles": theirs.triangles}),
                f"Triangle: {theirs.n_points} vertices, {angle:.1f}°",
                curves=plotting.edge_lines(theirs.points, theirs.curve_segments),
            ),
        ]
        panels += pair
        file = save(
            lambda p, pr=pair: plotting.render(pr, panel_size=(PAIR_PANEL,) * 2, filename=p),
            images / f"fig7_{example}.png",
        )
        pictures.append(
            (
                file,
                f"`{r.name}`: ours (left) {s['FinalVertices']} vertices, min angle "
                f"{deg(s['FinalMinAngle'])}, {len(r.result.curve_edges)} curve edges; Triangle "
                f"(right, `{theirs.switches}`) {theirs.n_points} vertices, min angle "
                f"{deg(angle)}, {len(theirs.curve_segments)} curve edges.",
            )
        )
    section = Section(
        "Fig. 7: insertion versus generation from scratch",
        (
            "Left: our result (the curve inserted into the existing mesh); right: a mesh of "
            "the unit square generated from scratch by Shewchuk's Triangle with the curve as "
            "internal segments, discretised by our own inserted curve vertices. Triangle runs "
            "with quality 30° (`q30`) and an area bound bisected to bring its vertex count as "
            "close to ours as it goes. For the graded mesh of Example 2 the bound is local: at "
            "most c times the area of the input cell under the new triangle's centroid "
            "(Triangle's `r` refinement with per-triangle bounds), c bisected. Minimum angles, "
            f"ours against Triangle's: {'; '.join(versus)}. Ours keeps most of the input mesh, "
            "and its data, untouched; Triangle's is new everywhere."
        ),
    )
    file = save(
        lambda p: plotting.render(panels, shape=(3, 2), panel_size=(FIG7_PANEL,) * 2, filename=p),
        images / "fig7_comparison.png",
    )
    section.pictures.append(
        (file, "Examples 1 (top), 2 (middle) and 3 (bottom): ours left, Triangle right.")
    )
    section.pictures += pictures
    return section


# ---------------------------------------------------------------------------
# Locality


def locality_figure(r: Run, images: Path) -> Section:
    s = r.stats
    status = np.asarray(r.result.cell_data[names.CELL_STATUS])
    n_input = len(r.result.input_cell_data[names.MIN_ANGLE])
    kept = int(np.count_nonzero(status == names.CELL_UNCHANGED))
    grid = plotting.to_grid(r.result)
    common = {"scalars": names.CELL_STATUS, "curves": r.curve_edges}
    panels = [
        plotting.Panel(
            grid,
            f"{kept} of {n_input} cells unchanged",
            outlines=[plotting.rectangle(LOCALITY_ZOOM)],
            outline_color="black",
            curve_width=2.0,
            **common,
        ),
        plotting.Panel(grid, "zoom on the black box", bounds=LOCALITY_ZOOM, **common),
    ]
    file = save(
        lambda p: plotting.render(panels, panel_size=(PAIR_PANEL,) * 2, filename=p),
        images / "locality_example1_medium.png",
    )
    x0, x1, y0, y1 = LOCALITY_ZOOM
    reach, edge = changed_reach(r)
    return Section(
        "Locality: what the insertion changes",
        (
            f"`{r.name}` ({s['InitialVertices']} vertices, {n_input} cells) coloured by "
            f"`CellStatus`: {kept} input cells ({kept / n_input:.1%}) are carried over "
            f"unchanged (grey) and {len(status) - kept} cells are new or modified (orange). "
            f"Every changed cell has its centroid within {reach:.4f} of the curve, "
            f"{reach / edge:.1f} times the input's mean edge length. {s['UnchangedVertices']} "
            f"of {s['InitialVertices']} vertices "
            f"({s['UnchangedVertices'] / s['InitialVertices']:.1%}) are unchanged (paper: 8202 "
            f"of 8315). Right: the box x in [{x0}, {x1}], y in [{y0}, {y1}]."
        ),
        [(file, "Whole mesh (left) and zoom (right).")],
    )


def changed_reach(r: Run) -> tuple[float, float]:
    """Farthest distance of a changed cell's centroid from the curve; mean input edge length."""
    res = r.result
    changed = np.asarray(res.cell_data[names.CELL_STATUS]) != names.CELL_UNCHANGED
    centroids = np.asarray(res.points)[np.asarray(res.triangles)[changed]][:, :, :2].mean(axis=1)
    _, distance = Curve(r.control_points, kind=r.kind).closest(centroids)
    edges = r.mesh.extract_all_edges().compute_cell_sizes(area=False, volume=False)
    return float(distance.max()), float(np.mean(edges.cell_data["Length"]))


# ---------------------------------------------------------------------------
# The page


def write_page(sections: list[Section], path: Path, images: Path) -> None:
    rel = Path(os.path.relpath(images, path.parent)).as_posix()
    out = [
        "# Figures",
        "",
        "The paper's Fig. 3-7, rerun with pvcurveinsert's default options "
        "(`length_scale_factor=1`, `removal_factor=0.5`, Gauss-Seidel equidistribution, "
        "`min_angle=25.65`), and a picture of how little of the mesh changes. "
        "`python examples/figures.py` regenerates the pictures and this page, numbers "
        "included. Cells are coloured by their smallest angle on one fixed scale, 20° to 60° "
        "(viridis: dark is poor, yellow is near-equilateral); the curve is red. "
        "The pictures are drawn by `pvcurveinsert.plotting` (`plot_mesh`, `plot_stages`, "
        "`compare`).",
        "",
    ]
    for sec in sections:
        out += [f"## {sec.title}", "", sec.text, ""]
        for file, caption in sec.pictures:
            out += [f"![{sec.title}]({rel}/{file})", "", caption, ""]
        if sec.panels:
            out += ["Single panels:", ""]
            out += [f"- [{caption}]({rel}/{file})" for file, caption in sec.panels]
            out += [""]
    path.write_text("\n".join(out), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", type=Path, default=IMAGES, help="directory for the PNGs")
    parser.add_argument("--doc", type=Path, default=DOC, help="markdown page to write")
    args = parser.parse_args(argv)
    images = args.images.resolve()
    images.mkdir(parents=True, exist_ok=True)

    runs = [insert(f"example{k}-coarse") for k in (1, 2, 3)]
    sections = [
        stage_figure(3, runs[0], images),
        stage_figure(4, runs[1], images),
        leaf_figure(runs[2], images),
        perturbed_figure([insert("example4-uniform"), insert("example4-graded")], images),
        comparison_figure(runs, images),
        locality_figure(insert("example1-medium"), images),
    ]
    doc = args.doc.resolve()
    doc.parent.mkdir(parents=True, exist_ok=True)
    write_page(sections, doc, images)
    files = [images / f for sec in sections for f, _ in sec.pictures + sec.panels]
    size = sum(f.stat().st_size for f in files) / 1e6
    print(f"wrote {len(files)} PNGs ({size:.2f} MB) to {images} and the page {doc}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
