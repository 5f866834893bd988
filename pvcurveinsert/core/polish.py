"""Keep the input's quality near the curve: raise the worst new cells by trials.

The refinement's target ``min_angle`` (25.65° by default) is a floor, not the
input's quality: on a 30° Triangle mesh a cell of 28.7° next to the curve is
"good" for it, yet the result is then worse than the input, and worse than
the paper's (which keeps about 30°).  :func:`raise_minimum` works on the cells
the insertion made or whose vertices smoothing moved, worst first, towards a
higher target (the band's input minimum angle): for the worst cell it tries

0. smoothing its vertices the run changed (moved or inserted), then
1. a local refinement (:func:`.refine.refine` with ``never_worsen``) seeded
   with that cell, and
2. the removal of each free vertex of the cell (an interior vertex that is
   not on the curve, the boundary or the rim), the hole filled as the removal
   stage does, the new cells then refined to ``floor``.

A trial is kept only when the worst cell is gone and every cell the trial
made is better than it -- the multiset of bad angles improves, so the loop
ends; otherwise the mesh is restored exactly (a :class:`TriMesh` is plain
Python lists: a snapshot is a few list copies of the band).  A cell no trial
improves is left alone and the next worst is tried.  Only a bounded number of
trials and points is spent, so results with good quality already are not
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
    remove_input: bool = True,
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
    remove_input : bool, default: True
        Whether moved input vertices may be removed (else only inserted ones).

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
    changed = V_INSERTED | (V_MOVED if remove_input else 0)
    heap = [(a, t, mesh.tri(t)) for t, a in _region(mesh, target)]
    heapq.heapify(heap)
    while heap and out.trials < max_trials and len(out.new_vertices) < max_points:
        worst, t, key = heapq.heappop(heap)
        if not mesh.alive[t] or mesh.tri(t) != key:
            continue  # replaced by an earlier trial
        for attempt in _attempts(mesh, t, changed):
            out.trials += 1
            saved = _snapshot(mesh)
            budget = max_points - len(out.new_vertices)
            made = attempt(mesh, t, target, floor, budget)
            if made is not None and _better(mesh, t, key, worst, made):
                out.new_vertices += made.added
                out.removed += made.removed
                for s in made.cells:  # still bad ones are tried again, in turn
                    if mesh.alive[s] and (a := tri_min_angle(mesh, s)) < target:
                        heapq.heappush(heap, (a, s, mesh.tri(s)))
                break
            _restore(mesh, saved)
            if out.trials >= max_trials:
                break
    return out


@dataclass
class _Trial:
    added: list[int]
    removed: list[int]
    cells: list[int]  # live cells the trial made


def _region(mesh: TriMesh, target: float) -> list[tuple[int, float]]:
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


def _attempts(mesh: TriMesh, t: int, changed: int):
    """The trials for cell t: remove each of its free vertices, then refine it.

    Removals first: they add no point.  Only vertices the run changed are
    removed (inserted ones, and moved input vertices when ``changed`` has
    ``V_MOVED``: an unchanged input vertex always stays).
    """
    movable = [v for v in mesh.tri(t) if mesh.vflag[v] & changed and not mesh.vflag[v] & _NOT_FREE]
    if movable:
        yield lambda m, t_, target, floor, budget: _smooth_trial(m, movable, target)
    for v in mesh.tri(t):
        flags = mesh.vflag[v]
        if flags & changed and not flags & _NOT_FREE and mesh.can_remove(v):
            yield lambda m, t_, target, floor, budget, v=v: _removal_trial(m, v, floor, budget)
    yield _refine_trial


def _smooth_trial(mesh: TriMesh, vertices: list[int], target: float):
    """Smooth the cell's changed free vertices towards ``target`` (no point added)."""
    moved = smooth_vertices(mesh, vertices, threshold=target)
    if not moved:
        return None
    return _Trial([], [], sorted({s for v in moved for s in mesh.star(v)}))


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
    mesh.vflag[v] &= ~V_MOVED  # removed, not moved: the stitching must not place it
    res = refine(mesh, made, min_angle=floor, max_points=min(POINTS_PER_TRIAL, budget))
    cells = sorted({s for s in made if mesh.alive[s]} | set(res.created_triangles))
    return _Trial(res.new_vertices, [v], cells)


def _better(mesh: TriMesh, t: int, key, worst: float, made: _Trial) -> bool:
    """True when the trial removed the worst cell and made only cells better than it."""
    if mesh.alive[t] and mesh.tri(t) == key and tri_min_angle(mesh, t) <= worst + _GAIN:
        return False
    return all(tri_min_angle(mesh, s) > worst + _GAIN for s in made.cells if mesh.alive[s])


def _snapshot(mesh: TriMesh) -> dict:
    return {k: list(v) for k, v in vars(mesh).items() if isinstance(v, list)}


def _restore(mesh: TriMesh, saved: dict) -> None:
    for k, v in saved.items():
        setattr(mesh, k, v)
