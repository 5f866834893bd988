"""Local Delaunay refinement that never splits a constrained edge.

Bad triangles (smallest angle below the target, or optionally too large) get
a new vertex at their circumcentre, inserted by Bowyer-Watson, as in Ruppert's
and Shewchuk's refinement.  Three things differ from the textbook algorithm,
all because the paper keeps the length-scale spacing of the curve and the
untouched mesh around the band:

* Only the seed triangles and the triangles refinement itself creates are
  ever examined -- the queue is local.
* Constrained edges (curve, domain boundary, band rim) are never split
  (except, with ``split_slivers``, a boundary edge under a near-degenerate
  cell nothing else can fix).  A
  candidate point that lies beyond a wall as seen from its triangle, or that
  encroaches upon a wall (lies in the closed diametral circle of a
  constrained edge on or next to its cavity), is rejected.  The triangle then
  tries off-centres on the bisector of its shortest edge: Üngör's off-centre,
  whose triangle on that edge just meets the angle target, then the point
  making that triangle equilateral.  If all are rejected the triangle is
  reported as unresolved.
* A triangle whose smallest angle lies between two constrained edges (a
  polyline corner) cannot be improved by any interior point; it is reported
  as unresolved at once instead of being refined forever.

Every loop is bounded and ``max_points`` caps the insertions.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from .diagnose import forcing_place
from .predicates import incircle, orient2d
from .quality import corner_min_angle, min_angles, smallest_angle_index, tri_min_angle
from .trimesh import BOUNDARY, NEXT, PREV, V_BOUNDARY, V_INSERTED, V_REFINED, TriMesh

SizeFunction = Callable[[tuple[float, float]], float]


@dataclass
class RefineResult:
    """Outcome of :func:`refine`.

    Attributes
    ----------
    new_vertices : list of int
        Vertices inserted (flagged ``V_INSERTED | V_REFINED``), in order.
    unresolved_triangles : list of int
        Live triangles that are still bad and could not be refined: protected
        input angles, rejected candidates, or left over when the cap was hit.
    created_triangles : list of int
        Live triangles created by the insertions (the modified region).
    rejected : int
        Number of candidate points rejected (encroaching, beyond a wall,
        outside the mesh or giving an invalid cavity).
    capped : bool
        True when ``max_points`` stopped the refinement.
    """

    new_vertices: list[int] = field(default_factory=list)
    unresolved_triangles: list[int] = field(default_factory=list)
    created_triangles: list[int] = field(default_factory=list)
    rejected: int = 0
    capped: bool = False


def refine(
    mesh: TriMesh,
    seeds: Iterable[int],
    *,
    min_angle: float = 25.65,
    size: SizeFunction | None = None,
    max_points: int = 100_000,
    protect_input_angles: bool = True,
    never_worsen: bool = False,
    split_slivers: bool = False,
) -> RefineResult:
    """Insert circumcentres (or off-centres) into the bad triangles near ``seeds``.

    Parameters
    ----------
    mesh : TriMesh
        Modified in place.
    seeds : iterable of int
        Triangle ids that may be refined; the triangles created by refinement
        join them.  Dead ids are ignored.
    min_angle : float, default: 25.65
        A triangle whose smallest angle (degrees) is below this is bad.
    size : callable, optional
        ``size((x, y)) -> float``, a target length scale.  When given, a
        triangle whose circumradius exceeds ``2 * size(centroid)`` is bad too.
    max_points : int, default: 100000
        Maximum number of vertices to insert.
    protect_input_angles : bool, default: True
        Report, instead of refining, a triangle whose smallest angle lies
        between two constrained edges -- curve, boundary or rim (unless it is
        bad by size).
    never_worsen : bool, default: False
        Reject a point whose new triangles include one with a smaller angle
        than both the target and the worst triangle it replaces, so the
        region's minimum angle never drops.  Classic refinement passes
        through such states and usually repairs them, so this inserts fewer
        points but leaves more cells unresolved next to walls.
    split_slivers : bool, default: False
        A cell below 1 degree that no candidate point improves gets the
        domain-boundary edges its candidates (or its apex) encroach upon split
        at their midpoints, as in Ruppert's algorithm (curve and rim edges
        stay whole): the boundary is graded down to a curve point kept a hair
        from it, instead of leaving a near-degenerate cell.

    Returns
    -------
    RefineResult

    Examples
    --------
    A grid of right triangles with one vertex pushed close to a neighbour:

    >>> from pvcurveinsert.core.quality import mesh_min_angle
    >>> from pvcurveinsert.core.trimesh import TriMesh
    >>> n = 8
    >>> pts = [[i, j] for j in range(n) for i in range(n)]
    >>> cells = [k for k in range(n * n - n) if k % n < n - 1]
    >>> tris = [[k, k + 1, k + n + 1] for k in cells] + [[k, k + n + 1, k + n] for k in cells]
    >>> m = TriMesh(pts, tris)
    >>> m.set_point(27, 3.8, 3.05)
    >>> round(mesh_min_angle(m), 1)
    7.7
    >>> r = refine(m, m.star(27))
    >>> r.unresolved_triangles, mesh_min_angle(m) >= 25.65
    ([], True)
    >>> m.check_invariants()
    """
    state = _Refiner(mesh, min_angle, size, never_worsen, split_slivers)
    for t in _maybe_bad(mesh, seeds, state.min_angle, size):
        state.push(t)
    result = RefineResult()
    # Each pop either discards an entry or ends in an insertion (which pushes
    # at most the size of its fan); this cap is only a safety net.
    max_points = max(int(max_points), 0)
    budget = 4 * len(state.heap) + 64 * max_points + 1000
    while state.heap and budget > 0:
        budget -= 1
        _, _, t, verts, by_size = heapq.heappop(state.heap)
        if not mesh.alive[t] or mesh.tri(t) != verts:
            continue  # replaced since it was queued
        if len(result.new_vertices) >= max_points:
            result.capped = True
            state.unresolved[t] = verts
            continue
        if not by_size and protect_input_angles and _input_angle(mesh, t):
            state.unresolved[t] = verts
            continue
        v = state.split(t)
        if v < 0:
            state.unresolved[t] = verts
        else:
            result.new_vertices.append(v)
    if state.heap:  # the safety net fired: report what is left
        result.capped = True
        for _, _, t, verts, _ in state.heap:
            state.unresolved[t] = verts
    result.rejected = state.rejected
    result.unresolved_triangles = sorted(
        t for t, verts in state.unresolved.items() if mesh.alive[t] and mesh.tri(t) == verts
    )
    result.created_triangles = sorted(t for t in state.created if mesh.alive[t])
    return result


# Seeds whose smallest angle the vectorised pass puts this far (degrees) above
# the target are good whichever way the angle is rounded: the two formulas
# differ by a few ulps, some 1e-14 degrees.
_GOOD_MARGIN = 1e-6
_VECTOR_FROM = 64  # seeds: below this, the plain loop is as fast
# A point whose fan has a triangle below this angle (degrees, and worse than
# the cavity's worst) is refused: a circumcentre within rounding of a vertex
# or an edge would make a cell of area ~1e-20 (issue 17), never repaired.
_FAN_FLOOR = 1e-3
# A cell below this angle (degrees) that no point can improve gets its
# encroached boundary edges split (:meth:`_Refiner.split_boundary`).
_SLIVER = 1.0
# ... and so does one below this angle that no wedge of the curve and the
# boundary forces (:func:`.diagnose.forcing_place`).
_UNFORCED = 5.0
# Bounds on the boundary splits: per cell that survives them (halving from
# a 1e-9 gap up to the spacing takes about 30), and per refine call.
_WALL_TRIES = 64
_MAX_WALL_SPLITS = 200


def _maybe_bad(mesh: TriMesh, seeds: Iterable[int], min_angle: float, size) -> list[int]:
    """The live seeds, in their order, less those certainly not bad.

    Nearly all seeds are good (the triangles swapping and smoothing left),
    and testing each in Python costs a microsecond; one numpy pass over
    their corners (:func:`~.quality.min_angles`) sets aside those clearly
    above the target, and only the rest get the exact test of ``push``.
    A size function needs the per-triangle test: then nothing is set aside.
    """
    live = [t for t in dict.fromkeys(seeds) if 0 <= t < mesh.n_triangles and mesh.alive[t]]
    if size is not None or len(live) < _VECTOR_FROM:
        return live
    tv, px, py = mesh.tv, mesh.px, mesh.py
    corners = [tv[b + k] for b in (3 * t for t in live) for k in (0, 1, 2)]
    pts = np.column_stack([[px[v] for v in corners], [py[v] for v in corners]])
    angle = min_angles(pts, np.arange(len(corners)).reshape(-1, 3))
    good = angle > min_angle + _GOOD_MARGIN
    return [t for t, g in zip(live, good.tolist(), strict=True) if not g]


class _Refiner:
    """The queue and the bookkeeping of one :func:`refine` call."""

    def __init__(self, mesh, min_angle, size, never_worsen, split_slivers=False) -> None:
        self.mesh = mesh
        self.split_slivers = split_slivers
        self.wall_splits = 0  # boundary edges split (bounded: _MAX_WALL_SPLITS)
        self.wall_tries: dict[tuple[int, int, int], int] = {}  # per surviving cell
        self.min_angle = float(min_angle)
        self.size = size
        self.never_worsen = never_worsen
        self.heap: list = []
        self.count = 0  # tie-breaker: FIFO among equal angles
        self.unresolved: dict[int, tuple[int, int, int]] = {}
        self.created: set[int] = set()
        self.rejected = 0

    def push(self, t: int) -> None:
        """Queue t, worst first, if it is bad."""
        angle = tri_min_angle(self.mesh, t)
        by_size = self.size is not None and _too_big(self.mesh, t, self.size)
        if angle < self.min_angle or by_size:
            self.count += 1
            heapq.heappush(self.heap, (angle, self.count, t, self.mesh.tri(t), by_size))

    def split(self, t: int) -> int:
        """Insert the first acceptable candidate point of t; its id or -1."""
        mesh = self.mesh
        for x, y in _candidates(mesh, t, self.min_angle):
            plan = _plan(mesh, t, x, y)
            if plan is None:
                self.rejected += 1
                continue
            cavity, rim = plan
            if _worsens(mesh, cavity, rim, x, y, _FAN_FLOOR) or (
                self.never_worsen and _worsens(mesh, cavity, rim, x, y, self.min_angle)
            ):
                self.rejected += 1
                continue
            v = mesh.add_point(x, y, V_INSERTED | V_REFINED)
            new = mesh.replace(cavity, [(*mesh.edge_vertices(e), v) for e in rim])
            self.created.difference_update(cavity)
            self.created.update(new)
            for s in new:
                self.push(s)
            return v
        return self.split_boundary(t) if self.split_slivers else -1

    def split_boundary(self, t: int) -> int:
        """Split at its midpoint a boundary edge t's circumcentre encroaches upon; id or -1.

        The last resort for a cell no candidate point could improve, as in
        Ruppert's algorithm but for domain edges only (curve and rim edges stay
        whole): a curve point kept (not moved) a hair from the boundary makes
        slivers on the boundary edges there, and halving them grades the
        boundary down to the short distance.  The midpoint of a sloped edge
        is on it to rounding.  t, if it survives, is queued again.
        """
        mesh = self.mesh
        if self.wall_splits >= _MAX_WALL_SPLITS or not self._splittable(t):
            return -1  # an ordinary bad cell (or enough tries): reported, the boundary kept
        key = mesh.tri(t)
        tries = self.wall_tries.get(key, 0)
        if tries >= _WALL_TRIES:
            return -1  # splits far from t did not free it: give up on t
        self.wall_tries[key] = tries + 1
        px, py = mesh.px, mesh.py
        walls: list[int] = []
        for x, y in _candidates(mesh, t, self.min_angle):  # the walls they were refused for
            walls += [e for e in _encroached_walls(mesh, t, x, y) if e not in walls]
        for e in (3 * t, 3 * t + 1, 3 * t + 2):  # t's own walls its apex encroaches upon
            if e not in walls and _encroached_by(mesh, e, px[mesh.tv[e]], py[mesh.tv[e]]):
                walls.append(e)
        for e in sorted(walls, key=lambda f: -_length2(mesh, f)):
            v = self._split_wall(e)
            if v >= 0:
                self.wall_splits += 1
                if mesh.alive[t]:
                    self.push(t)
                return v
        return -1

    def _splittable(self, t: int) -> bool:
        """A sliver, or a poor cell no wedge forces (a curve point near the boundary).

        Splitting the boundary next to a shallow crossing only puts more
        points into the wedge, whose angle forces its cells anyway.
        """
        angle = tri_min_angle(self.mesh, t)
        if angle < _SLIVER:
            return True
        return angle < _UNFORCED and forcing_place(self.mesh, t, self.min_angle) is None

    def _split_wall(self, e: int) -> int:
        mesh = self.mesh
        a, b = mesh.edge_vertices(e)
        c = mesh.tv[e]
        px, py = mesh.px, mesh.py
        mx, my = 0.5 * (px[a] + px[b]), 0.5 * (py[a] + py[b])
        if (mx, my) in ((px[a], py[a]), (px[b], py[b])):
            return -1
        if orient2d(px[c], py[c], px[a], py[a], mx, my) <= 0:
            return -1
        if orient2d(px[c], py[c], mx, my, px[b], py[b]) <= 0:
            return -1
        # Halving under an apex beyond the edge's end (nearly in line with it)
        # only makes thinner cells, down to no area (issue 17): refused there
        # when the new cells fall below the fan floor and below the cell split.
        # (Under an apex over the edge, halving grades the edge down to it.)
        ex, ey = px[b] - px[a], py[b] - py[a]
        foot = ((px[c] - px[a]) * ex + (py[c] - py[a]) * ey) / (ex * ex + ey * ey)
        if not 0.0 <= foot <= 1.0:
            worst = min(
                corner_min_angle(px[c], py[c], px[a], py[a], mx, my),
                corner_min_angle(px[c], py[c], mx, my, px[b], py[b]),
            )
            if worst < _FAN_FLOOR and worst < tri_min_angle(mesh, e // 3):
                return -1
        v = mesh.add_point(mx, my, V_INSERTED | V_REFINED | V_BOUNDARY)
        dead = e // 3
        new = mesh.split_edge(e, v)
        self.created.discard(dead)
        self.created.update(new)
        for s in new:
            self.push(s)
        return v


def _encroached_walls(mesh: TriMesh, t: int, x: float, y: float) -> list[int]:
    """Boundary edges (not curve, not rim) near t whose closed diametral circle holds (x, y).

    Looked at: the edges of t and of the triangles sharing an edge or a
    vertex's fan with it (two rings), which is where a circumcentre refused
    for encroachment finds its wall.
    """
    ring = {t}
    for _ in range(2):
        ring |= {u for s in list(ring) for v in mesh.tri(s) for u in mesh.star(v)}
    return [e for s in ring for e in (3 * s, 3 * s + 1, 3 * s + 2) if _encroached_by(mesh, e, x, y)]


def _encroached_by(mesh: TriMesh, e: int, x: float, y: float) -> bool:
    """True when e is a boundary edge (not curve or rim) whose diametral circle holds (x, y)."""
    if mesh.cons[e] != BOUNDARY or mesh.twin[e] >= 0:
        return False
    a, b = mesh.edge_vertices(e)
    px, py = mesh.px, mesh.py
    return (px[a] - x) * (px[b] - x) + (py[a] - y) * (py[b] - y) <= 0.0


def _length2(mesh: TriMesh, e: int) -> float:
    a, b = mesh.edge_vertices(e)
    return (mesh.px[a] - mesh.px[b]) ** 2 + (mesh.py[a] - mesh.py[b]) ** 2


def _worsens(mesh: TriMesh, cavity, rim, x: float, y: float, target: float) -> bool:
    """True when a fan triangle would be worse than the cavity (and than the target)."""
    floor = min(target, min(tri_min_angle(mesh, t) for t in cavity))
    px, py = mesh.px, mesh.py
    for e in rim:
        a, b = mesh.edge_vertices(e)
        if corner_min_angle(px[a], py[a], px[b], py[b], x, y) < floor:
            return True
    return False


def _too_big(mesh: TriMesh, t: int, size: SizeFunction) -> bool:
    a, b, c = mesh.tri(t)
    px, py = mesh.px, mesh.py
    cc = _circumcentre(px[a], py[a], px[b], py[b], px[c], py[c])
    if cc is None:
        return False
    radius = math.hypot(cc[0] - px[a], cc[1] - py[a])
    centroid = ((px[a] + px[b] + px[c]) / 3.0, (py[a] + py[b] + py[c]) / 3.0)
    return radius > 2.0 * float(size(centroid))


def _input_angle(mesh: TriMesh, t: int) -> bool:
    """True when t's smallest angle lies between two constrained edges."""
    i = smallest_angle_index(mesh, t)
    return mesh.is_constrained(3 * t + NEXT[i]) and mesh.is_constrained(3 * t + PREV[i])


def _circumcentre(ax, ay, bx, by, cx, cy) -> tuple[float, float] | None:
    """Circumcentre of (a, b, c), computed relative to a; None if degenerate."""
    bx, by, cx, cy = bx - ax, by - ay, cx - ax, cy - ay
    d = 2.0 * (bx * cy - by * cx)
    if d == 0.0:
        return None
    bb, cc = bx * bx + by * by, cx * cx + cy * cy
    ux, uy = (cy * bb - by * cc) / d, (bx * cc - cx * bb) / d
    if not (math.isfinite(ux) and math.isfinite(uy)):
        return None
    return ax + ux, ay + uy


def _candidates(mesh: TriMesh, t: int, min_angle: float) -> list[tuple[float, float]]:
    """Circumcentre, then off-centres on the bisector of the shortest edge.

    The apex on that bisector at distance ``h = (l/2) / tan(phi/2)`` from the
    edge's midpoint makes an isosceles triangle with apex angle ``phi`` on the
    edge of length ``l``.  ``phi = min_angle`` is Üngör's off-centre (only
    nearer than the circumcentre for very thin triangles), ``phi = 60`` the
    equilateral point.
    """
    a, b, c = mesh.tri(t)
    px, py = mesh.px, mesh.py
    cc = _circumcentre(px[a], py[a], px[b], py[b], px[c], py[c])
    if cc is None:
        return []
    out = [cc]
    i = smallest_angle_index(mesh, t)
    p, q = mesh.tv[3 * t + NEXT[i]], mesh.tv[3 * t + PREV[i]]
    mx, my = 0.5 * (px[p] + px[q]), 0.5 * (py[p] + py[q])
    half = 0.5 * math.hypot(px[q] - px[p], py[q] - py[p])
    dist = math.hypot(cc[0] - mx, cc[1] - my)
    if dist <= 0.0:
        return out
    ux, uy = (cc[0] - mx) / dist, (cc[1] - my) / dist
    nearest = dist
    for phi in (min_angle, 60.0):
        if not 0.0 < phi < 180.0:
            continue
        h = half / math.tan(math.radians(phi) / 2.0)
        if h < nearest * (1.0 - 1e-9):
            out.append((mx + h * ux, my + h * uy))
            nearest = h
    return out


def _plan(mesh: TriMesh, t: int, x: float, y: float):
    """Cavity and its boundary edges for inserting (x, y) for t, or None.

    None when the point is outside the mesh, behind a wall as seen from t,
    on an existing vertex, encroaches upon a constrained edge, or when the
    Bowyer-Watson cavity does not contain t or is not a disk that is
    star-shaped from the point.
    """
    start = _walk(mesh, t, x, y)
    if start < 0:
        return None
    cavity = _cavity(mesh, start, x, y)
    if cavity is None or t not in cavity:
        return None
    rim = _cavity_rim(mesh, cavity)
    if _encroaches(mesh, rim, cavity, x, y) or not _is_star_disk(mesh, cavity, rim, x, y):
        return None
    return list(cavity), rim


def _walk(mesh: TriMesh, t: int, x: float, y: float) -> int:
    """Triangle containing (x, y), walking straight from t's centroid; -1 if blocked.

    The walk crosses edges along the segment from the centroid to the point;
    crossing a constrained or rim edge means the point is not visible from t
    and it is rejected.  A vertex exactly on the line counts as lying on its
    left (a consistent symbolic perturbation), so the walk always has exactly
    one exit edge.  A point exactly at a vertex returns -1.
    """
    px, py, tv, twin = mesh.px, mesh.py, mesh.tv, mesh.twin
    a, b, c = mesh.tri(t)
    sx = (px[a] + px[b] + px[c]) / 3.0
    sy = (py[a] + py[b] + py[c]) / 3.0
    if min(_edge_signs(mesh, t, sx, sy)) <= 0:
        return -1  # centroid not strictly inside (a nearly degenerate triangle)
    if sx == x and sy == y:
        return t
    for _ in range(4 * mesh.n_triangles + 16):
        signs = _edge_signs(mesh, t, x, y)
        if min(signs) >= 0:
            return t if signs.count(0) < 2 else -1
        base = 3 * t
        left = [orient2d(sx, sy, x, y, px[v], py[v]) >= 0 for v in tv[base : base + 3]]
        exit_edge = -1
        for i in (0, 1, 2):
            if not left[NEXT[i]] and left[PREV[i]]:
                exit_edge = base + i
                break
        if exit_edge < 0 or mesh.is_constrained(exit_edge) or twin[exit_edge] < 0:
            return -1
        t = twin[exit_edge] // 3
    return -1


def _edge_signs(mesh: TriMesh, t: int, x: float, y: float) -> list[int]:
    """Orientation of (x, y) against each edge of t (edge i opposite vertex i)."""
    px, py, tv = mesh.px, mesh.py, mesh.tv
    base = 3 * t
    out = []
    for i in (0, 1, 2):
        a, b = tv[base + NEXT[i]], tv[base + PREV[i]]
        out.append(orient2d(px[a], py[a], px[b], py[b], x, y))
    return out


def _in_circumcircle(mesh: TriMesh, t: int, x: float, y: float) -> bool:
    a, b, c = mesh.tri(t)
    px, py = mesh.px, mesh.py
    return incircle(px[a], py[a], px[b], py[b], px[c], py[c], x, y) > 0


def _cavity(mesh: TriMesh, start: int, x: float, y: float) -> set[int] | None:
    """Triangles whose circumcircle strictly contains (x, y), connected to start.

    The growth never crosses a constrained or rim edge.
    """
    if not _in_circumcircle(mesh, start, x, y):
        return None
    twin, walled = mesh.twin, mesh.is_constrained
    cavity = {start}
    stack = [start]
    while stack:
        u = stack.pop()
        for e in (3 * u, 3 * u + 1, 3 * u + 2):
            f = twin[e]
            if f < 0 or walled(e):
                continue
            w = f // 3
            if w not in cavity and _in_circumcircle(mesh, w, x, y):
                cavity.add(w)
                stack.append(w)
    return cavity


def _cavity_rim(mesh: TriMesh, cavity: set[int]) -> list[int]:
    """Half-edges of the cavity's triangles that bound the cavity."""
    twin = mesh.twin
    return [
        e
        for u in cavity
        for e in (3 * u, 3 * u + 1, 3 * u + 2)
        if twin[e] < 0 or twin[e] // 3 not in cavity
    ]


def _encroaches(mesh: TriMesh, rim: list[int], cavity: set[int], x: float, y: float) -> bool:
    """True when (x, y) is in the closed diametral circle of a nearby wall.

    Checked: the constrained edges on the cavity boundary (they would become
    edges of the point's triangles) and those of the triangles just outside
    it.
    """
    twin, walled = mesh.twin, mesh.is_constrained
    edges = set()
    for e in rim:
        if walled(e):
            edges.add(e)
        elif twin[e] >= 0:
            u = twin[e] // 3
            edges.update(f for f in (3 * u, 3 * u + 1, 3 * u + 2) if walled(f))
    px, py = mesh.px, mesh.py
    for e in edges:
        a, b = mesh.edge_vertices(e)
        if (px[a] - x) * (px[b] - x) + (py[a] - y) * (py[b] - y) <= 0.0:
            return True
    return False


def _is_star_disk(mesh: TriMesh, cavity: set[int], rim: list[int], x: float, y: float) -> bool:
    """True when the rim is one simple loop around every cavity vertex, seen CCW from (x, y).

    A simple closed polygon whose every edge turns counter-clockwise around
    the point contains it in its kernel, so the fan from the point tiles the
    cavity exactly with strictly positive triangles.
    """
    nxt: dict[int, int] = {}
    px, py = mesh.px, mesh.py
    for e in rim:
        a, b = mesh.edge_vertices(e)
        if a in nxt or orient2d(px[a], py[a], px[b], py[b], x, y) <= 0:
            return False
        nxt[a] = b
    inner = {v for u in cavity for v in mesh.tri(u)}
    if not inner <= nxt.keys():
        return False  # a vertex strictly inside the cavity would be lost
    start = next(iter(nxt))
    v = start
    for steps in range(1, len(nxt) + 1):
        v = nxt.get(v, -1)
        if v < 0:
            return False
        if v == start:
            return steps == len(nxt)
    return False
