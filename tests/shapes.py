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
