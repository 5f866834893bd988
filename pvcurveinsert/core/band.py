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

from dataclasses import dataclass, field

import numpy as np

from . import _accel
from .curve import Curve
from .errors import InvalidCurveError
from .lengthscale import TriangleLocator
from .predicates import orient2d
from .trimesh import (
    BOUNDARY,
    CURVE,
    RIM,
    V_BOUNDARY,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    TriMesh,
    build_twins,
)

DEFAULT_RINGS = 3
CHUNK = 1 << 16  # cells per chunk of the whole-mesh pass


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
    # (len(cells), 3): the cells in local vertex ids, tris[cells] == vertices[local]
    local: np.ndarray
    # band-local vertices of the kept interfaces (see :func:`mark_kept`)
    kept_vertices: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # which rows of the kept table are band edges (marked in the band's mesh)
    kept_rows: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))


@dataclass
class Tube:
    """The points near the curves and the cells touching them, found once.

    One pass over the points and one over the cells of the whole mesh; the
    searches of :func:`curve_cells` and :func:`build_band` then run inside
    the tube's cells.  Each search still verifies its answer (and falls back
    to a whole-mesh search that widens), so a tube too narrow for a graded
    mesh costs time, never a wrong band.
    """

    near: np.ndarray  # (n,) bool: the points in the tube
    cells: np.ndarray  # sorted ids of the cells with a vertex in the tube
    verts: np.ndarray  # sorted ids of the vertices of those cells
    local: np.ndarray  # (k, 3) those cells in positions of ``verts``

    edge: float  # typical edge length of the mesh

    def touching(self, xy: np.ndarray, centres: np.ndarray, radius: float):
        """``(inner, cells, local)`` as the whole-mesh search would find them
        (for a radius that keeps inside the tube): the mask over ``verts`` of
        the tube points within ``radius`` of a centre (and a few more), the
        cells touching them, and those cells in positions of ``verts``."""
        inner = points_near(_rows(xy, self.verts), centres, radius) & self.near[self.verts]
        g = np.take(inner, self.local)
        rows = np.flatnonzero(g[:, 0] | g[:, 1] | g[:, 2])
        return inner, self.cells[rows], np.take(self.local, rows, axis=0)


def _subset(
    tris: np.ndarray, ids: np.ndarray, n: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The cells ``ids`` as (sorted vertex ids, (k, 3) positions in them).

    With ``n`` (the number of points) and many cells, a mark per point and
    its running count replace the sort of ``np.unique``.
    """
    sub = tris[ids]
    if n is None or 32 * len(sub) < n:  # few cells: sorting them beats a pass over n
        verts, inv = np.unique(sub.reshape(-1), return_inverse=True)
        return verts, inv.reshape(-1, 3)
    mark = np.zeros(n, dtype=bool)
    mark[sub.reshape(-1)] = True
    pos = np.cumsum(mark)
    pos -= 1
    return np.flatnonzero(mark), pos[sub]


def curve_tube(xy: np.ndarray, tris: np.ndarray, curves: list, rings: int) -> Tube:
    """The tube around all curves wide enough, on a uniform mesh, for the band of ``rings``.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> tris = np.array([[0, 1, 2], [0, 2, 3]])
    >>> tube = curve_tube(xy, tris, [Curve([[0.2, 0.5], [0.8, 0.5]])], 3)
    >>> tube.cells.tolist()
    [0, 1]
    """
    edge = _typical_edge(xy, len(tris))
    radius = 2.0 * (rings + 2) * edge
    samples = [c.polyline(max(radius, c.length / 8192.0))[1] for c in curves]
    near = points_near(xy, np.concatenate(samples), 1.5 * radius)
    cells = _cells_touching(tris, near)
    return Tube(near, cells, *_subset(tris, cells, len(xy)), edge)


def curve_cells(
    xy: np.ndarray, tris: np.ndarray, curve: Curve, tube: Tube | None = None
) -> np.ndarray:
    """Global ids of every cell the curve passes through (sorted, unique).

    The curve is sampled adaptively until consecutive samples are closer than
    a third of the size of the cells containing them, so no crossed cell is
    skipped.  Raises :class:`InvalidCurveError` if a sample lies outside.

    Only the cells near the curve are searched: those with a vertex in a
    tube around it (one vectorised pass over the points and one over the
    cells, or a search inside ``tube`` when given).  The tube is wide enough
    when every cell found has all three vertices inside it -- then every
    cell that could also contain a sample (it shares a vertex with the one
    found) was searched too, and the answer is the one a search of the whole
    mesh would give; otherwise it widens.
    """
    lo, hi = curve.bbox
    radius = 1.5 * (tube.edge if tube is not None else _typical_edge(xy, len(tris)))
    while True:
        spacing = max(0.5 * radius, curve.length / 8192.0)  # every curve point is this
        samples = curve.polyline(spacing)[1]  # close to a sample, to within half of it
        if tube is not None:
            inner, cand, local = tube.touching(xy, samples, radius + 0.5 * spacing)
            sub = (tube.verts, local)
        else:
            near = points_near(xy, samples, radius + 0.5 * spacing)
            cand = _cells_touching(tris, near)
            sub = None
        whole = len(cand) == len(tris)
        if len(cand) == 0 and not _overlaps(xy, lo, hi):
            msg = "the curve lies entirely outside the mesh (no cell overlaps its bounding box)"
            raise InvalidCurveError(msg)
        found = _locate_crossed(xy, tris, cand, curve, raise_outside=whole, sub=sub)
        if found is not None:
            if tube is not None:  # (found is among cand: rows of local)
                inside = inner[local[np.searchsorted(cand, found)]]
            else:
                inside = near[tris[found]]
            if whole or inside.all():
                return found
        if tube is not None:
            tube = None  # the curve's cells reach beyond the tube: search the whole mesh
            continue
        radius *= 2.0  # a cell reached beyond the tube: widen it


def _rows(xy: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """``xy[ids]`` for (n, 2) float64 points: as one gather of complex numbers
    ``x + iy`` when each point's two coordinates are adjacent in memory
    (several times faster than numpy's gather of rows)."""
    if xy.dtype == np.float64 and xy.ndim == 2 and xy.shape[1] == 2 and xy.strides[1] == 8:
        z = np.ascontiguousarray(xy.view(np.complex128)[:, 0][ids])  # (ids may be transposed)
        return z.view(np.float64).reshape(*z.shape, 2)
    return xy[ids]


def _bbox(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # Per column: numpy reduces a strided 1-d column ~20x faster than axis=0.
    lo = np.array([xy[:, 0].min(), xy[:, 1].min()])
    return lo, np.array([xy[:, 0].max(), xy[:, 1].max()])


def _typical_edge(xy: np.ndarray, m: int) -> float:
    """Edge length of m equal cells filling the points' bounding box."""
    lo, hi = _bbox(xy)
    ext = hi - lo
    area = float(ext[0] * ext[1]) or float(np.max(ext)) ** 2 or 1.0
    return float(np.sqrt(2.0 * area / max(m, 1)))


def _overlaps(xy: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    pad = 1e-9 * max(float(np.max(hi - lo)), 1e-300)
    plo, phi = _bbox(xy)
    return bool(((phi >= lo - pad) & (plo <= hi + pad)).all())


def _locate_crossed(xy, tris, cand, curve: Curve, *, raise_outside: bool, sub=None):
    """Crossed cells among ``cand`` by adaptive sampling; None if a sample
    falls outside them (unless ``raise_outside``: then it is outside the mesh).
    ``sub`` is ``cand`` as ``(verts, local)`` when known (see :func:`_subset`)."""
    if len(cand) == 0:
        return None
    ids = tris[cand].T if sub is None else sub[0][sub[1].T]  # (3, k): corner rows
    corners = _rows(xy, ids)
    locator = TriangleLocator(corners[..., 0], corners[..., 1])
    size = np.sqrt(np.abs(locator.det))
    s = np.union1d(np.linspace(0.0, curve.length, 65), np.asarray(curve.corner_s, dtype=float))
    cell = _cells_at(locator, curve.xy(s))
    for _ in range(60):
        outside = np.flatnonzero(cell < 0)
        if len(outside):
            if not raise_outside:
                return None
            p = curve.xy(s[outside[:1]])[0]
            msg = (
                f"the curve leaves the mesh: the point ({p[0]:.6g}, {p[1]:.6g}) at arc length "
                f"{s[outside[0]]:.6g} of {curve.length:.6g} is outside every cell"
            )
            raise InvalidCurveError(msg)
        h = size[cell]
        need = np.flatnonzero(np.diff(s) > 0.3 * np.minimum(h[:-1], h[1:]))
        if not len(need):
            break
        # Only the new midpoints are evaluated and located; they slot in
        # between their neighbours, so ``s`` stays sorted.
        mids = 0.5 * (s[need] + s[need + 1])
        s = np.insert(s, need + 1, mids)
        # Each midpoint is most likely in the cell of one of its two neighbours.
        p = curve.xy(mids)
        px, py = np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1])
        found = locator.find_guessed(px, py, cell[need], cell[need + 1])[0]
        cell = np.insert(cell, need + 1, found)
    return np.unique(cand[cell])


def _cells_at(locator: TriangleLocator, p: np.ndarray) -> np.ndarray:
    return locator.find(np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]))[0]


def points_near(xy: np.ndarray, centres: np.ndarray, radius: float) -> np.ndarray:
    """Mask of the points within ``radius`` of some centre (and a few more).

    A grid of squares of side ``radius`` over the centres: the squares
    holding a centre and their eight neighbours contain every point within
    ``radius`` of it.  One pass over the points, none over the cells.

    Examples
    --------
    >>> xy = np.array([[0.0, 0.0], [0.1, 0.0], [5.0, 5.0]])
    >>> points_near(xy, np.array([[0.0, 0.05]]), 0.2).tolist()
    [True, True, False]
    """
    lo = centres.min(axis=0) - 2.0 * radius
    hi = centres.max(axis=0) + 2.0 * radius
    side = max(radius, float(np.max(hi - lo)) / 2048.0, 1e-300)  # at most ~2048^2 squares
    shape = np.floor((hi - lo) / side).astype(np.int64) + 1
    grid = np.zeros((shape[1] + 2, shape[0] + 2), dtype=bool)  # a spare ring for the dilation
    ij = np.floor((centres - lo) / side).astype(np.int64) + 1
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            grid[ij[:, 1] + dj, ij[:, 0] + di] = True
    flat, width = grid.reshape(-1), shape[0] + 2
    kernels = _accel.kernels()
    if kernels is not None and xy.dtype == np.float64 and xy.ndim == 2 and len(xy):
        box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]), float(side))
        ok, near = kernels.points_near(xy, flat, int(width), *box, *(shape - 1.0))
        if ok:
            return near
    near = np.empty(len(xy), dtype=bool)
    for start in range(0, len(xy), CHUNK):  # chunks: the temporaries stay in cache
        x, y = xy[start : start + CHUNK, 0], xy[start : start + CHUNK, 1]
        inside = (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1])
        # Every point gets a square (clipped into the grid: no gathers of the
        # inside ones first); the mask drops the outside ones.
        pi = np.clip((x - lo[0]) / side, -1.0, shape[0] - 1).astype(np.int64) + 1
        pj = np.clip((y - lo[1]) / side, -1.0, shape[1] - 1).astype(np.int64) + 1
        np.logical_and(inside, flat[pj * width + pi], out=near[start : start + CHUNK])
    return near


def _cells_touching(tris: np.ndarray, mark: np.ndarray) -> np.ndarray:
    """Ids of the cells with at least one marked vertex (chunked: the byte
    gather of each chunk stays in cache)."""
    kernels = _accel.kernels()
    if kernels is not None and tris.dtype == np.int64 and mark.dtype == bool and tris.ndim == 2:
        ok, hit = kernels.cells_touching(tris, mark)
        if ok:
            return hit
    out = []
    for lo in range(0, len(tris), CHUNK):
        g = np.take(mark, tris[lo : lo + CHUNK])
        hit = np.flatnonzero(g[:, 0] | g[:, 1] | g[:, 2])
        if len(hit):
            out.append(hit + lo)
    return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)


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
        hit = vmark[tris]
        mask = hit[:, 0] | hit[:, 1] | hit[:, 2]  # (much faster than .any(axis=1))
    return mask


def build_band(
    xy: np.ndarray,
    tris: np.ndarray,
    crossed: np.ndarray,
    rings: int = DEFAULT_RINGS,
    tube: Tube | None = None,
    kept: np.ndarray | None = None,
) -> Band:
    """Band = crossed cells grown by ``rings`` vertex rings, as a TriMesh.

    The rings grow inside the cells of ``tube``, or else inside the cells near
    the crossed ones (found by one pass over the points and one over the
    cells).  Growth inside a set of cells is exact as long as every vertex of
    the band is one whose cells are all in the set; otherwise the search
    widens (to the whole mesh in the end).  ``kept`` (rows of global point,
    point, curve id) are the kept interfaces: see :func:`mark_kept`.
    """
    crossed = np.asarray(crossed, dtype=np.int64)
    grown = _grown_in_tube(tube, crossed, rings) if tube is not None else None
    if grown is None:
        grown = _grown_in_mesh(xy, tris, crossed, rings)
    ids, verts, local, band_mask, outer_mask, used = grown
    rows = np.flatnonzero(band_mask)
    pos = np.cumsum(used) - 1  # candidate-local vertex -> band-local vertex
    # (np.take and np.compress gather rows about twice as fast as indexing)
    band_tris = np.take(local, rows, axis=0)
    band_local = pos[band_tris]
    twin = build_twins(band_local)
    mesh = TriMesh(_rows(xy, verts[used]), band_local, twin=twin)
    _mark_walls(mesh, twin, band_tris, np.compress(outer_mask, local, axis=0), used, pos)
    band = Band(cells=ids[rows], vertices=verts[used], mesh=mesh, crossed=crossed, local=band_local)
    if kept is not None and len(kept):
        band.kept_vertices = mark_kept(band, kept)
    return band


def mark_kept(band: Band, kept: np.ndarray) -> np.ndarray:
    """Mark the kept interface edges inside the band as curve edges (with their
    curve ids) and their vertices as curve vertices, through the kernel.

    The kernel then never flips, removes or moves them: the stages work around
    them.  A kept edge with an end outside the band is not a band edge (its
    other end is on the rim, frozen anyway).  Returns the band-local ids of the
    marked vertices.

    Examples
    --------
    >>> xy = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> b = build_band(xy, np.array([[0, 1, 2], [0, 2, 3]]), np.array([0]), 1)
    >>> mark_kept(b, np.array([[0, 2, 7]])).tolist()
    [0, 2]
    >>> b.mesh.ecurve[b.mesh.find_edge(0, 2)]
    7
    """
    verts = band.vertices
    n = len(verts)
    a = np.minimum(np.searchsorted(verts, kept[:, 0]), n - 1)
    b = np.minimum(np.searchsorted(verts, kept[:, 1]), n - 1)
    inside = (verts[a] == kept[:, 0]) & (verts[b] == kept[:, 1])
    mesh = band.mesh
    marked: set[int] = set()
    band.kept_rows = np.zeros(len(kept), dtype=bool)
    rows = np.flatnonzero(inside).tolist()
    ends = zip(rows, a[inside].tolist(), b[inside].tolist(), kept[inside, 2].tolist(), strict=True)
    for row, la, lb, cid in ends:
        e = mesh.find_edge(la, lb)
        if e < 0:
            e = mesh.find_edge(lb, la)
        if e < 0:
            continue  # both ends on the rim, the edge's cells outside the band
        band.kept_rows[row] = True
        mesh.mark_edge(e, CURVE, cid)
        for v in (la, lb):
            if v not in marked:
                marked.add(v)
                mesh.flag_vertex(v, V_CURVE)
    return np.array(sorted(marked), dtype=np.int64)


def _grown_in_tube(tube: Tube, crossed: np.ndarray, rings: int):
    """The band grown inside all of the tube's cells (see :func:`_grown_inside`),
    or None if the tube misses a crossed cell or a cell around the band.

    The tube holds every cell around each of its ``near`` points, so growth
    in it is exact when all the band's vertices are ``near``.  (A pass over
    the tube's cells per ring costs less than narrowing the tube first.)
    """
    rows = np.minimum(np.searchsorted(tube.cells, crossed), max(len(tube.cells) - 1, 0))
    if len(tube.cells) == 0 or not np.array_equal(tube.cells[rows], crossed):
        return None
    local = tube.local
    band_mask = np.zeros(len(local), dtype=bool)
    band_mask[rows] = True
    vmark = np.zeros(len(tube.verts), dtype=bool)
    new = rows
    for _ in range(rings):
        vmark[np.take(local, new, axis=0)] = True  # (marks only grow: the new cells add any)
        g = np.take(vmark, local)
        grown = g[:, 0] | g[:, 1] | g[:, 2]
        new = np.flatnonzero(grown & ~band_mask)
        band_mask = grown
    vmark[np.take(local, new, axis=0)] = True  # now the band's vertices
    if not tube.near[tube.verts[vmark]].all():
        return None
    g = np.take(vmark, local)
    outer_mask = (g[:, 0] | g[:, 1] | g[:, 2]) & ~band_mask
    return tube.cells, tube.verts, local, band_mask, outer_mask, vmark


def _grown_in_mesh(xy: np.ndarray, tris: np.ndarray, crossed: np.ndarray, rings: int):
    """The band grown inside the cells near the crossed ones, widening the
    search until it is exact (see :func:`_grown_inside`)."""
    seeds = np.unique(tris[crossed].reshape(-1))
    radius = 1.5 * (rings + 1) * _longest_edge(xy, tris[crossed])
    while True:
        near = points_near(xy, xy[seeds], radius)
        sub_ids = _cells_touching(tris, near)
        sub = _subset(tris, sub_ids, len(xy))
        grown = _grown_inside(sub, sub_ids, crossed, rings, near, len(sub_ids) < len(tris))
        if grown is not None:
            return (sub_ids, *grown)
        radius *= 2.0  # the band reached beyond the searched cells: widen them


def _longest_edge(xy: np.ndarray, t: np.ndarray) -> float:
    p = xy[t]
    d = p - np.roll(p, 1, axis=1)
    return float(np.sqrt(np.max(np.sum(d * d, axis=2))))


def _grown_inside(sub, sub_ids, crossed, rings, near, check: bool):
    """Grow the band inside the candidate cells ``sub_ids`` (sorted global ids),
    given as ``sub = (verts, local)`` (see :func:`_subset`).

    Returns the candidates' sorted global vertex ids, their triangles in those
    (candidate-local) ids, the masks of the band and of its halo (the cells
    outside it that share a vertex with it), and the mask of the band's
    vertices -- or None if ``check`` and the band has a vertex outside ``near``
    (cells around it may be missing).
    """
    verts, local = sub
    seed = np.zeros(len(sub_ids), dtype=bool)
    seed[np.searchsorted(sub_ids, crossed)] = True
    band_mask = grow_rings(local, seed, len(verts), rings)
    used = np.zeros(len(verts), dtype=bool)
    used[local[band_mask]] = True
    if check and not near[verts[used]].all():
        return None
    halo_mask = grow_rings(local, band_mask, len(verts), 1)
    return verts, local, band_mask, halo_mask & ~band_mask, used


def _mark_walls(mesh: TriMesh, twin, band_tris, outer_tris, in_band, band_id) -> None:
    """Mark the rim (see :func:`_rim_edges`) and the boundary of the band's mesh:
    the edges' ``cons`` and the vertices' ``vflag``, written once as whole lists."""
    rim = _rim_edges(twin, band_tris, outer_tris, len(in_band))
    marks = np.where(twin < 0, BOUNDARY, 0)
    marks[rim] = RIM  # (and not BOUNDARY: a wall of the band, not of the domain)
    in_outer = np.zeros(len(in_band), dtype=bool)
    in_outer[outer_tris.reshape(-1)] = True
    flags = np.zeros(mesh.n_points, dtype=np.int64)
    flags[band_id[in_outer & in_band]] = V_FROZEN
    mesh.set_walls(marks.tolist(), flags.tolist())
    _mark_vertices(mesh, np.flatnonzero(marks & BOUNDARY).tolist())


def _rim_edges(twin, band_tris, outer_tris, n: int) -> np.ndarray:
    """The band's half-edges shared with a halo cell: the RIM walls.

    ``band_tris`` and ``outer_tris`` are in candidate-local vertex ids (below
    ``n``).  A band half-edge without a twin in the band is a rim edge when a
    halo cell has the reversed half-edge (else it is the domain's boundary).
    """
    e = np.flatnonzero(twin < 0)
    t, i = e // 3, e % 3
    org = band_tris[t, np.take([1, 2, 0], i)]
    dst = band_tris[t, np.take([2, 0, 1], i)]
    halo = np.sort(outer_tris[:, [1, 2, 0]].reshape(-1) * n + outer_tris[:, [2, 0, 1]].reshape(-1))
    if len(halo) == 0:
        return e[:0]
    want = dst * n + org
    at = np.minimum(np.searchsorted(halo, want), len(halo) - 1)
    return e[halo[at] == want]


def _mark_vertices(mesh: TriMesh, boundary_edges: list[int]) -> None:
    """Flag boundary vertices, and corners where the boundary is not straight."""
    nxt: dict[int, int] = {}
    prv: dict[int, int] = {}
    flag = mesh.flag_vertex
    for e in boundary_edges:  # only the few boundary half-edges
        a, b = mesh.edge_vertices(e)
        nxt[a] = b
        prv[b] = a
        flag(a, V_BOUNDARY)
        flag(b, V_BOUNDARY)
    for v in set(nxt) | set(prv):
        if v not in nxt or v not in prv:
            flag(v, V_CORNER)  # the boundary runs into the rim here
            continue
        p, q = prv[v], nxt[v]
        if orient2d(mesh.px[p], mesh.py[p], mesh.px[v], mesh.py[v], mesh.px[q], mesh.py[q]):
            flag(v, V_CORNER)
