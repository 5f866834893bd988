"""Cut out the band of cells near the curve, and build its :class:`TriMesh`.

Only the band is ever held in the Python-level mesh structure.  Its outer
rim edges are marked :data:`~.trimesh.RIM` (walls: never flipped, never
split) and the vertices on them :data:`~.trimesh.V_FROZEN` (never moved or
removed), so everything outside the band is unchanged by construction.

Finding the band is a handful of vectorised passes: locate a dense sampling
of the curve in the mesh (adaptive, so that every crossed cell is hit), then
grow the crossed cells by a few vertex rings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .curve import Curve
from .errors import InvalidCurveError
from .lengthscale import LengthScaleField
from .predicates import orient2d
from .trimesh import (
    BOUNDARY,
    RIM,
    V_BOUNDARY,
    V_CORNER,
    V_FROZEN,
    TriMesh,
    build_twins,
)

DEFAULT_RINGS = 3


@dataclass
class Band:
    """The band of the input mesh near the curves.

    ``cells`` and ``vertices`` are sorted global ids; local vertex ``i`` of
    ``mesh`` is global vertex ``vertices[i]`` and local triangle ``t`` (while
    ``mesh.tsrc[t] == t``) is global cell ``cells[t]``.
    """

    cells: np.ndarray
    vertices: np.ndarray
    mesh: TriMesh
    crossed: np.ndarray  # global ids of the cells the curves pass through


def curve_cells(xy: np.ndarray, tris: np.ndarray, curve: Curve) -> np.ndarray:
    """Global ids of every cell the curve passes through (sorted, unique).

    The curve is sampled adaptively until consecutive samples are closer than
    a third of the size of the cells containing them, so no crossed cell is
    skipped.  Raises :class:`InvalidCurveError` if a sample lies outside.
    """
    lo, hi = curve.bbox
    pad = 1e-9 * max(float(np.max(hi - lo)), 1e-300)
    cmin = xy[tris].min(axis=1)
    cmax = xy[tris].max(axis=1)
    cand = np.flatnonzero(((cmax >= lo - pad) & (cmin <= hi + pad)).all(axis=1))
    if len(cand) == 0:
        msg = "the curve lies entirely outside the mesh (no cell overlaps its bounding box)"
        raise InvalidCurveError(msg)
    sub = tris[cand]
    locator = LengthScaleField(xy, sub, np.zeros(len(xy)))
    a, b, c = xy[sub[:, 0]], xy[sub[:, 1]], xy[sub[:, 2]]
    area2 = np.abs(
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )
    size = np.sqrt(area2)
    s = np.union1d(np.linspace(0.0, curve.length, 65), np.asarray(curve.corner_s, dtype=float))
    for _ in range(60):
        cell, _bary = locator.locate(curve.xy(s))
        outside = np.flatnonzero(cell < 0)
        if len(outside):
            p = curve.xy(s[outside[:1]])[0]
            msg = (
                f"the curve leaves the mesh: the point ({p[0]:.6g}, {p[1]:.6g}) at arc length "
                f"{s[outside[0]]:.6g} of {curve.length:.6g} is outside every cell"
            )
            raise InvalidCurveError(msg)
        h = size[cell]
        need = np.diff(s) > 0.3 * np.minimum(h[:-1], h[1:])
        if not need.any():
            return np.unique(cand[cell])
        mids = 0.5 * (s[:-1][need] + s[1:][need])
        s = np.union1d(s, mids)
    return np.unique(cand[cell])


def grow_rings(tris: np.ndarray, cell_mask: np.ndarray, n_points: int, rings: int) -> np.ndarray:
    """Add ``rings`` layers of cells sharing a vertex with the marked cells.

    Examples
    --------
    >>> tris = np.array([[0, 1, 2], [1, 3, 2], [3, 4, 2]])
    >>> grow_rings(tris, np.array([True, False, False]), 5, 1).tolist()
    [True, True, True]
    """
    mask = cell_mask.copy()
    for _ in range(rings):
        vmark = np.zeros(n_points, dtype=bool)
        vmark[tris[mask].reshape(-1)] = True
        mask = vmark[tris].any(axis=1)
    return mask


def build_band(
    xy: np.ndarray, tris: np.ndarray, crossed: np.ndarray, rings: int = DEFAULT_RINGS
) -> Band:
    """Band = crossed cells grown by ``rings`` vertex rings, as a TriMesh."""
    n = len(xy)
    seed = np.zeros(len(tris), dtype=bool)
    seed[crossed] = True
    band_mask = grow_rings(tris, seed, n, rings)
    halo_mask = grow_rings(tris, band_mask, n, 1)
    cells = np.flatnonzero(band_mask)
    outer = np.flatnonzero(halo_mask & ~band_mask)
    vertices = np.unique(tris[cells].reshape(-1))
    local = np.searchsorted(vertices, tris[cells])
    mesh = TriMesh(xy[vertices], local)
    _mark_rim(mesh, tris, cells, outer)
    _mark_vertices(mesh)
    return Band(cells=cells, vertices=vertices, mesh=mesh, crossed=np.asarray(crossed))


def _mark_rim(mesh: TriMesh, tris: np.ndarray, cells: np.ndarray, outer: np.ndarray) -> None:
    """Unmatched band edges shared with a cell outside the band are RIM walls."""
    both = np.concatenate([tris[cells], tris[outer]])
    verts, inv = np.unique(both.reshape(-1), return_inverse=True)
    twin = build_twins(inv.reshape(-1, 3))
    nb = 3 * len(cells)
    is_rim = twin[:nb] >= nb
    frozen_global = np.unique(tris[outer].reshape(-1))
    for e in np.flatnonzero(is_rim).tolist():
        mesh.cons[e] = RIM
    band_vertices = np.unique(tris[cells].reshape(-1))
    frozen_local = np.searchsorted(band_vertices, np.intersect1d(frozen_global, band_vertices))
    for v in frozen_local.tolist():
        mesh.vflag[v] |= V_FROZEN


def _mark_vertices(mesh: TriMesh) -> None:
    """Flag boundary vertices, and corners where the boundary is not straight."""
    nxt: dict[int, int] = {}
    prv: dict[int, int] = {}
    for e, c in enumerate(mesh.cons):
        if c & BOUNDARY:
            a, b = mesh.edge_vertices(e)
            nxt[a] = b
            prv[b] = a
            mesh.vflag[a] |= V_BOUNDARY
            mesh.vflag[b] |= V_BOUNDARY
    for v in set(nxt) | set(prv):
        if v not in nxt or v not in prv:
            mesh.vflag[v] |= V_CORNER  # the boundary runs into the rim here
            continue
        p, q = prv[v], nxt[v]
        if orient2d(mesh.px[p], mesh.py[p], mesh.px[v], mesh.py[v], mesh.px[q], mesh.py[q]):
            mesh.vflag[v] |= V_CORNER
