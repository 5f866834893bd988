"""The README's picture of kept interfaces: python examples/interfaces_figure.py [--out DIR].

An inclusion (a circle) and a layer (two roughly parallel curves across the
circle and the whole domain) in Example 1's medium mesh, inserted one after
another: each insertion keeps the interfaces of the ones before (the record
``CurveEdges`` of its input), and splits a kept interface only where it
crosses it.  The result is coloured by ``Region``, with every interface drawn
on top (``interfaces_region.png``).  Printed: the number of regions after each
step, and that every earlier interface vertex is still one, unmoved.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np
import pyvista as pv

import pvcurveinsert
from pvcurveinsert import plotting

INCLUSION = np.column_stack(
    [
        0.5 + 0.22 * np.cos(np.linspace(0, 2 * np.pi, 25)),
        0.5 + 0.22 * np.sin(np.linspace(0, 2 * np.pi, 25)),
    ]
)
LOWER = np.array([[0.0, 0.40], [0.35, 0.44], [0.7, 0.39], [1.0, 0.43]])
UPPER = LOWER + [0.0, 0.12]
STEPS = (("inclusion", INCLUSION), ("layer, lower side", LOWER), ("layer, upper side", UPPER))


def interface_lines(mesh) -> pv.PolyData:
    """Every recorded interface edge of ``mesh`` as one line set (for drawing)."""
    ce = np.asarray(mesh.field_data["CurveEdges"]).reshape(-1, 3)
    cells = np.column_stack([np.full(len(ce), 2), ce[:, :2]]).reshape(-1)
    return pv.PolyData(np.asarray(mesh.points), lines=cells)


def vertices_by_curve(mesh) -> dict[int, set]:
    ce = np.asarray(mesh.field_data["CurveEdges"]).reshape(-1, 3)
    pts = np.asarray(mesh.points)[:, :2]
    out: dict[int, set] = {}
    for a, b, c in ce.tolist():
        out.setdefault(c, set()).update({tuple(pts[a].tolist()), tuple(pts[b].tolist())})
    return out


def run(mesh_name: str = "example1-medium"):
    """The three insertions in turn: the final mesh and the region count per step."""
    mesh = pvcurveinsert.datasets.example_mesh(mesh_name)
    counts = []
    for _, curve in STEPS:
        before = vertices_by_curve(mesh) if "CurveEdges" in mesh.field_data else {}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pvcurveinsert.QualityWarning)
            mesh = pvcurveinsert.insert_curve(mesh, curve)
        after = vertices_by_curve(mesh)
        for cid, pts in before.items():
            if not pts <= after[cid]:
                raise AssertionError(f"interface {cid} lost or moved a vertex")
        counts.append(len(np.unique(mesh.cell_data["Region"])))
    return mesh, counts


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/images"))
    parser.add_argument("--mesh", default="example1-medium")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    pv.OFF_SCREEN = True
    mesh, counts = run(args.mesh)
    for (what, _), n in zip(STEPS, counts, strict=True):
        print(f"after the {what}: {n} regions, every earlier interface vertex kept")
    path = args.out / "interfaces_region.png"
    plotting.plot_mesh(
        mesh,
        "Region",
        curve=interface_lines(mesh),
        title="An inclusion, then a layer across it: Region",
        filename=path,
    )
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
