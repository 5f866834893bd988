"""Input meshes and curves shared by the whole-insertion tests."""

from __future__ import annotations

import numpy as np
import triangle

EXAMPLE1_CUBIC = np.array([[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]])


def square_mesh(switches: str, points=None):
    """Points (n, 3) and triangles of a Triangle mesh of the unit square."""
    box = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    geo = {"vertices": box, "segments": seg}
    if points is not None:
        geo["vertices"] = np.vstack([box, points])
    t = triangle.triangulate(geo, switches)
    xy = t["vertices"]
    return np.column_stack([xy, np.zeros(len(xy))]), t["triangles"].astype(np.int64)


def circle(center=(0.5, 0.5), radius=0.3, n=16):
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    pts = np.column_stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)])
    return np.vstack([pts, pts[:1]])


def grid(n: int, size: float = 1.0):
    """A structured n x n square mesh of [0, size]^2, each square cut by its rising
    diagonal (points (k, 3), triangles): vertex (i, j) has id j (n + 1) + i."""
    g = np.linspace(0.0, size, n + 1)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    v = (j * (n + 1) + i).ravel()
    tris = np.concatenate(
        [np.column_stack([v, v + 1, v + n + 2]), np.column_stack([v, v + n + 2, v + n + 1])]
    )
    return pts, tris.astype(np.int64)


def holed_grid(n: int = 20):
    """The grid with the square (0.4, 0.6)^2 cut out: a hole with axis-parallel sides."""
    pts, tris = grid(n)
    c = pts[tris, :2].mean(axis=1)
    keep = ~((np.abs(c[:, 0] - 0.5) < 0.1) & (np.abs(c[:, 1] - 0.5) < 0.1))
    return pts, tris[keep]
