"""Meshes made from scratch with the curve as a constraint, by Shewchuk's Triangle (Fig. 7).

The paper compares its inserted meshes with meshes generated from the geometry
with the curve as an internal boundary.  Here the geometry is the unit square
and the curve is discretised by *our* inserted curve vertices, given to
Triangle as segments (Triangle may still split them).  Triangle's switches are
``pq30a<area>``: quality 30°, and an area bound chosen so that the vertex count
comes out as close as possible to ours (a bisection on the bound, starting
from the input mesh's mean cell area).  For a graded input mesh (Example 2) a
single bound cannot reproduce the grading, so the bound is made local: a new
triangle may be at most ``c`` times the area of the input cell under its
centroid, Triangle's refinement (``rpq30a``) is repeated until every triangle
meets its bound, and ``c`` is bisected to match the vertex count.

Needs the optional ``triangle`` package (``pip install triangle``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pyvista as pv
import triangle

MIN_ANGLE = 30.0
BISECTIONS = 24
REFINEMENT_ROUNDS = 40
_ON_BOUNDARY = 1e-12


@dataclass
class FromScratch:
    """A mesh made by Triangle, and how it was made."""

    points: np.ndarray  # (n, 2)
    triangles: np.ndarray  # (m, 3)
    switches: str
    curve_segments: np.ndarray  # (s, 2) point ids of the curve's edges in this mesh

    @property
    def n_points(self) -> int:
        return len(self.points)


def curve_pslg(lines: list[np.ndarray]) -> dict:
    """Unit square plus the curve polylines as one planar straight-line graph.

    A curve point on the square's boundary (the ends of the cubic) splits the
    boundary segment it lies on, so that Triangle sees a valid PSLG.
    """
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    vertices = [corners]
    curve_segments = []
    offset = 4
    for line in lines:
        pts = np.asarray(line, dtype=np.float64)[:, :2]
        closed = len(pts) > 2 and np.array_equal(pts[0], pts[-1])
        if closed:
            pts = pts[:-1]
        ids = np.arange(offset, offset + len(pts))
        pairs = np.column_stack([ids[:-1], ids[1:]])
        if closed:
            pairs = np.vstack([pairs, [ids[-1], ids[0]]])
        vertices.append(pts)
        curve_segments.append(pairs)
        offset += len(pts)
    xy = np.vstack(vertices)
    return {
        "vertices": xy,
        "segments": np.vstack([_boundary_segments(xy), *curve_segments]).astype(np.int32),
        "curve_segments": np.vstack(curve_segments),
    }


def _boundary_segments(xy: np.ndarray) -> np.ndarray:
    """The square's four sides, each split at the PSLG vertices lying on it."""
    sides = (  # (corner a, corner b, coordinate, value, coordinate along the side)
        (0, 1, 1, 0.0, 0),
        (1, 2, 0, 1.0, 1),
        (2, 3, 1, 1.0, 0),
        (3, 0, 0, 0.0, 1),
    )
    segments = []
    for a, b, axis, value, along in sides:
        on = np.flatnonzero(np.abs(xy[:, axis] - value) <= _ON_BOUNDARY)
        lo, hi = sorted((xy[a, along], xy[b, along]))
        on = on[(xy[on, along] >= lo) & (xy[on, along] <= hi)]
        order = on[np.argsort(xy[on, along] * (1 if xy[b, along] > xy[a, along] else -1))]
        segments.extend(zip(order[:-1], order[1:], strict=True))
    return np.array(segments, dtype=np.int64)


def _finish(out: dict, switches: str) -> FromScratch:
    points = np.asarray(out["vertices"], dtype=np.float64)
    tris = np.asarray(out["triangles"], dtype=np.int64)
    # Curve segments in the output: Triangle marks input segments; the square's
    # sides lie on x or y = 0 or 1, every other marked segment is the curve's.
    seg = np.asarray(out["segments"], dtype=np.int64)
    p, q = points[seg[:, 0]], points[seg[:, 1]]
    side = np.zeros(len(seg), dtype=bool)
    for axis in (0, 1):
        for value in (0.0, 1.0):
            side |= (np.abs(p[:, axis] - value) <= _ON_BOUNDARY) & (
                np.abs(q[:, axis] - value) <= _ON_BOUNDARY
            )
    return FromScratch(points, tris, switches, seg[~side])


def uniform(lines: list[np.ndarray], area: float) -> FromScratch:
    """Triangle's quality mesh of the square with the curve, under one area bound."""
    pslg = curve_pslg(lines)
    switches = f"pq{MIN_ANGLE:g}a{area:.8g}"
    out = triangle.triangulate({k: pslg[k] for k in ("vertices", "segments")}, switches)
    return _finish(out, switches)


def graded(lines: list[np.ndarray], reference: pv.DataSet, factor: float) -> FromScratch:
    """Triangle's quality mesh whose cells are at most ``factor`` times the reference's.

    The bound of a triangle is ``factor`` times the area of the reference
    cell that contains its centroid: the reference mesh's grading, transferred.
    """
    pslg = curve_pslg(lines)
    cell_area = np.asarray(reference.compute_cell_sizes(length=False, volume=False)["Area"])
    out = triangle.triangulate(
        {k: pslg[k] for k in ("vertices", "segments")},
        f"pq{MIN_ANGLE:g}a{factor * cell_area.max():.8g}",
    )
    for _ in range(REFINEMENT_ROUNDS):
        v, t = out["vertices"], out["triangles"]
        centroids = np.column_stack([v[t].mean(axis=1), np.zeros(len(t))])
        under = np.asarray(reference.find_containing_cell(centroids))
        bound = factor * cell_area[np.where(under >= 0, under, 0)]
        if (_areas(v, t) <= bound * (1.0 + 1e-9)).all():
            break
        mesh = {"vertices": v, "triangles": t, "segments": out["segments"]}
        mesh["triangle_max_area"] = bound
        out = triangle.triangulate(mesh, f"rpq{MIN_ANGLE:g}a")
    return _finish(
        out, f"pq{MIN_ANGLE:g} + rpq{MIN_ANGLE:g}a (local bound {factor:.3g} x input cell area)"
    )


def _areas(v: np.ndarray, t: np.ndarray) -> np.ndarray:
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return 0.5 * np.abs(
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def matched(
    lines: list[np.ndarray], reference: pv.DataSet, target: int, *, grade: bool
) -> FromScratch:
    """The Triangle mesh (uniform or graded) whose vertex count is closest to ``target``.

    Bisection on the logarithm of the area bound (or the local factor): the
    vertex count falls as the bound grows, though not strictly, so the closest
    mesh seen is kept.  Deterministic.
    """
    sizes = reference.compute_cell_sizes(length=False, volume=False)
    # Start from the input's mean cell area (uniform) or from its own cells (graded).
    start = 1.0 if grade else float(np.mean(sizes["Area"]))

    def make(x: float) -> FromScratch:
        return graded(lines, reference, x) if grade else uniform(lines, x)

    lo, hi = math.log(0.05 * start), math.log(20.0 * start)
    best = make(start)
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        mesh = make(math.exp(mid))
        if abs(mesh.n_points - target) < abs(best.n_points - target):
            best = mesh
        if mesh.n_points == target:
            break
        if mesh.n_points > target:
            lo = mid
        else:
            hi = mid
    return best
