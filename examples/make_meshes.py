"""Generate the paper's input meshes with Shewchuk's Triangle and write them as VTU.

    python examples/make_meshes.py                # rewrite pvcurveinsert/data/*.vtu
    python examples/make_meshes.py --fine -o DIR  # also the fine meshes, into DIR

The recipes (Triangle switches, size field, perturbation seeds) live in
:mod:`pvcurveinsert.datasets`, so that the library can make the fine meshes on
demand and the tests can check the shipped files against a fresh generation:

=================  ==============================================
example1-coarse    ``pq34a0.01``
example1-medium    ``pq30.25a0.0000973``
example1-fine      ``pq30.25a0.00002``
example2-*         ``pq30a<A(h(0))>`` then ``rpq30a`` with a per-triangle area
                   bound √3/4 h(x_c)², h(x) = h_right (1 + 8 (1 - x)),
                   h_right = 0.098 / 0.0052 / 0.0025 (coarse / medium / fine)
example3-coarse    ``pq30a0.00136``
example3-medium    ``pq30a0.0000552``
example3-fine      ``pq30a0.000014``
example4-uniform   example1-coarse, interior vertices perturbed (seed 4)
example4-graded    example2-coarse, interior vertices perturbed (seed 4)
=================  ==============================================

Triangle is deterministic, so running this script again rewrites identical
arrays.  Needs the ``triangle`` package (``pip install triangle``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pvcurveinsert import datasets

DATA_DIR = Path(datasets.__file__).parent / "data"


def min_angle(points: np.ndarray, triangles: np.ndarray) -> float:
    """Smallest angle of the mesh, in degrees."""
    p = points[triangles]
    angles = []
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        w = p[:, (i + 2) % 3] - p[:, i]
        cos = (u * w).sum(axis=1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        angles.append(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
    return float(np.min(angles))


def write(name: str, directory: Path) -> None:
    points, triangles = datasets.generate_mesh(name)
    grid = datasets.triangle_grid(points, triangles)
    path = directory / f"{name}.vtu"
    # LZMA keeps the shipped package data small; VTU float64 round-trips exactly.
    grid.save(path, binary=True, compression="lzma")
    size_kb = path.stat().st_size / 1024
    print(
        f"{name:17s} {len(points):7d} vertices {len(triangles):7d} triangles "
        f"min angle {min_angle(points, triangles):6.2f}°  {size_kb:7.1f} kB  {path}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--outdir", type=Path, default=DATA_DIR, help="output directory")
    parser.add_argument("--fine", action="store_true", help="also write the fine meshes")
    args = parser.parse_args(argv)
    args.outdir.mkdir(parents=True, exist_ok=True)
    for name in datasets.mesh_names():
        if datasets.is_shipped(name) or args.fine:
            write(name, args.outdir)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
