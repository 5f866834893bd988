"""Keep the input's quality near the curve: raise the worst new cells by trials.

The refinement's target ``min_angle`` (25.65° by default) is a floor, not the
input's quality: on a 30° Triangle mesh a cell of 28.7° next to the curve is
"good" for it, yet the result is then worse than the input, and worse than
the paper's (which keeps about 30°).  :func:`raise_minimum` works on the cells
the insertion made or whose vertices smoothing moved, worst first, towards a
higher target (the band's input minimum angle): for the worst cell it tries

1. smoothing its vertices the run changed (moved or inserted),
2. flipping one of its edges, then smoothing the quad's changed vertices,
3. the removal of each free vertex of the cell the run inserted (not on the
   curve, the boundary or the rim), the hole filled as the removal stage
   does, the new cells then refined to ``floor``, and
4. a local refinement (:func:`.refine.refine` with ``never_worsen``) seeded
   with that cell.

A trial is kept only when the worst cell is gone or better, and every cell
the trial made is better than it -- the multiset of bad angles improves, so
the loop ends; otherwise the mesh is restored exactly
(:meth:`.TriMesh.snapshot`).  A cell no trial improves is left alone and
the next worst is tried.  Only a bounded number of trials and points is
spent, so results with good quality already are not
changed at all (the trials start only below the target).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np

from .errors import CurveInsertError
from .quality import min_angles, tri_min_angle
from .refine import refine
from .remove import remove_vertex
from .smooth import smooth_vertices
from .trimesh import (
    CURVE,
    V_BOUNDARY,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    V_INSERTED,
    V_MOVED,
    V_REMOVED,
    TriMesh,
)

# Trials per call (each is a refinement of one cell or a vertex removal) and
# points one refinement trial may insert.
MAX_TRIALS = 24
POINTS_PER_TRIAL = 3
# A trial must lift the worst angle by this much (degrees) to be kept.
_GAIN = 1e-9
_NOT_FREE = V_BOUNDARY | V_CORNER | V_CURVE | V_FROZEN | V_REMOVED


@dataclass
class PolishResult:
    """Outcome of :func:`raise_minimum`: the vertices added and removed, trials made."""

    new_vertices: list[int] = field(default_factory=list)
    removed: list[int] = field(default_factory=list)
    trials: int = 0


def raise_minimum(
    mesh: TriMesh,
    target: float,
    *,
    floor: float,
    max_points: int,
    max_trials: int = MAX_TRIALS,
) -> PolishResult:
    """Lift the worst new cells of ``mesh`` towards ``target`` degrees, by kept trials.

    Parameters
    ----------
    mesh : TriMesh
        The band after refinement; modified in place.
    target : float
        Cells (new, or with a moved vertex) below this are tried, worst first.
    floor : float
        The refinement target for the cells a vertex removal makes.
    max_points : int
        Most vertices to add in all.
    max_trials : int, default: MAX_TRIALS

    Returns
    -------
    PolishResult

    Examples
    --------
    A cell of 28° on a mesh of better cells, raised to 30°:

    >>> from pvcurveinsert.core.quality import mesh_min_angle
    >>> n = 6
    >>> pts = [[i, j] for j in range(n) for i in range(n)]
    >>> cells = [k for k in range(n * n - n) if k % n < n - 1]
    >>> tris = [[k, k + 1, k + n + 1] for k in cells] + [[k, k + n + 1, k + n] for k in cells]
    >>> m = TriMesh(pts, tris)
    >>> m.set_point(14, 2.25, 2.1)
    >>> m.tsrc = [-1] * len(m.tsrc)  # all cells count as new
    >>> before = mesh_min_angle(m)
    >>> r = raise_minimum(m, 40.0, floor=25.65, max_points=10)
    >>> mesh_min_angle(m) > before
    True
    """
    out = PolishResult()
    heap = [(a, t, mesh.tri(t)) for t, a in poor_cells(mesh, target)]
    heapq.heapify(heap)
    while heap and out.trials < max_trials and len(out.new_vertices) < max_points:
        worst, t, key = heapq.heappop(heap)
        if not mesh.alive[t] or mesh.tri(t) != key:
            continue  # replaced by an earlier trial
        for attempt in _attempts(mesh, t):
            out.trials += 1
            saved = mesh.snapshot()
            budget = max_points - len(out.new_vertices)
            made = attempt(mesh, t, target, floor, budget)
            if made is not None and _better(mesh, t, key, worst, made):
                out.new_vertices += made.added
                out.removed += made.removed
                for s in made.cells:  # still bad ones are tried again, in turn
                    if mesh.alive[s] and (a := tri_min_angle(mesh, s)) < target:
                        heapq.heappush(heap, (a, s, mesh.tri(s)))
                break
            mesh.restore(saved)
            if out.trials >= max_trials:
                break
    return out


@dataclass
class _Trial:
    added: list[int]
    removed: list[int]
    cells: list[int]  # live cells the trial made


def poor_cells(mesh: TriMesh, target: float) -> list[tuple[int, float]]:
    """(cell, angle) of the cells below target that are new or have a moved vertex.

    Numpy passes over the band's tables, no Python loop over its cells.
    """
    n = len(mesh.alive)
    if n == 0:
        return []
    alive = np.frombuffer(bytes(mesh.alive), dtype=np.bool_)
    tv = np.asarray(mesh.tv, dtype=np.int64).reshape(-1, 3)
    moved = (np.asarray(mesh.vflag, dtype=np.int64) & V_MOVED) != 0
    new = np.asarray(mesh.tsrc, dtype=np.int64) < 0
    ids = np.flatnonzero(alive & (new | moved[tv].any(axis=1)))
    if len(ids) == 0:
        return []
    xy = np.column_stack([mesh.px, mesh.py])
    angle = min_angles(xy, tv[ids])
    low = angle < target
    return list(zip(ids[low].tolist(), angle[low].tolist(), strict=True))


def _attempts(mesh: TriMesh, t: int):
    """The trials for cell t: smooth it, remove each of its free vertices, refine it.

    Only what the run changed is touched: smoothing moves vertices already
    moved or inserted, and removal takes vertices the run inserted (the
    input's vertices are the removal stage's, by ``removal_factor`` alone).
    Removals come before refinement: they add no point.
    """
    changed = V_INSERTED | V_MOVED
    movable = [v for v in mesh.tri(t) if mesh.vflag[v] & changed and not mesh.vflag[v] & _NOT_FREE]
    if movable:
        yield lambda m, t_, target, floor, budget: _smooth_trial(m, movable, target)
    for e in (3 * t, 3 * t + 1, 3 * t + 2):
        if _splits_a_corner(mesh, e) and mesh.flippable(e):
            yield lambda m, t_, target, floor, budget, e=e: _flip_trial(m, e, target)
    for v in mesh.tri(t):
        flags = mesh.vflag[v]
        if flags & V_INSERTED and not flags & _NOT_FREE and mesh.can_remove(v):
            yield lambda m, t_, target, floor, budget, v=v: _removal_trial(m, v, floor, budget)
    yield _refine_trial


def _smooth_trial(mesh: TriMesh, vertices: list[int], target: float):
    """Smooth the cell's changed free vertices towards ``target`` (no point added)."""
    moved = smooth_vertices(mesh, vertices, threshold=target)
    if not moved:
        return None
    return _Trial([], [], sorted({s for v in moved for s in mesh.star(v)}))


def _splits_a_corner(mesh: TriMesh, e: int) -> bool:
    """True when e runs from a curve vertex between its two curve edges (one per side)."""
    f = mesh.twin[e]
    if f < 0:
        return False
    for p in mesh.edge_vertices(e):
        if not mesh.vflag[p] & V_CURVE:
            continue
        sides = 0
        for h in (e, f):
            s = h // 3
            for g in (3 * s, 3 * s + 1, 3 * s + 2):
                if g != h and mesh.cons[g] & CURVE and p in mesh.edge_vertices(g):
                    sides += 1
                    break
        if sides == 2:
            return True
    return False


def _flip_trial(mesh: TriMesh, e: int, target: float):
    """Flip e (against the Delaunay choice), then smooth the changed vertices of the quad.

    A corner of the curve split by an edge to a free vertex near the chord
    of its two curve neighbours is one cell once that edge is flipped; the
    vertex, moved off the chord, then mends the cell it left behind.
    """
    f = mesh.twin[e]
    quad = {mesh.tv[e], mesh.tv[f], *mesh.edge_vertices(e)}
    mesh.flip(e, check=False)
    changed = V_INSERTED | V_MOVED
    movable = [v for v in quad if mesh.vflag[v] & changed and not mesh.vflag[v] & _NOT_FREE]
    moved = smooth_vertices(mesh, movable, threshold=target) if movable else []
    cells = {e // 3, f // 3} | {s for v in moved for s in mesh.star(v)}
    return _Trial([], [], sorted(cells))


def _refine_trial(mesh: TriMesh, t: int, target: float, _floor: float, budget: int):
    cap = min(POINTS_PER_TRIAL, budget)
    res = refine(mesh, [t], min_angle=target, never_worsen=True, max_points=cap)
    if not res.new_vertices:
        return None
    return _Trial(res.new_vertices, [], res.created_triangles)


def _removal_trial(mesh: TriMesh, v: int, floor: float, budget: int):
    try:
        made = remove_vertex(mesh, v)
    except CurveInsertError:  # the kernel refused: this trial is void
        return None
    res = refine(mesh, made, min_angle=floor, max_points=min(POINTS_PER_TRIAL, budget))
    cells = sorted({s for s in made if mesh.alive[s]} | set(res.created_triangles))
    return _Trial(res.new_vertices, [v], cells)


def _better(mesh: TriMesh, t: int, key, worst: float, made: _Trial) -> bool:
    """True when the trial removed the worst cell and made only cells better than it."""
    if mesh.alive[t] and mesh.tri(t) == key and tri_min_angle(mesh, t) <= worst + _GAIN:
        return False
    return all(tri_min_angle(mesh, s) > worst + _GAIN for s in made.cells if mesh.alive[s])
