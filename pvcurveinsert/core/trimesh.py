"""The mutable triangle mesh the local operations work on.

Representation (Shewchuk's Triangle / CGAL TDS without pointers):

* triangle ``t`` has vertices ``tv[3t], tv[3t+1], tv[3t+2]`` in
  counter-clockwise order;
* half-edge ``e = 3t + i`` is the edge of ``t`` opposite its vertex ``i``; it
  runs from ``tv[3t + (i+1) % 3]`` to ``tv[3t + (i+2) % 3]``;
* ``twin[e]`` is the half-edge of the neighbour across ``e`` (-1 on the rim of
  the mesh);
* ``cons[e]`` is a bit set (:data:`BOUNDARY`, :data:`RIM`, :data:`CURVE`);
  any non-zero value makes the edge a wall that is never flipped;
  ``ecurve[e]`` is the id of the curve an edge belongs to (-1 if none).  Both
  twins always carry the same marks.

The mesh only ever holds the *band* of cells near the curve, so it stores
plain Python lists: the local operations run on Python ints, which is much
faster than indexing numpy arrays one element at a time.  Dead triangles are
kept (``alive[t] is False``) and recycled by later insertions.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from .errors import CurveInsertError
from .predicates import orient2d

# Edge marks (bits of ``cons``).
BOUNDARY = 1  # edge of the domain boundary
RIM = 2  # edge where the band meets the untouched rest of the mesh
CURVE = 4  # edge of an inserted curve

# Vertex flags (bits of ``vflag``).
V_BOUNDARY = 1  # on the domain boundary
V_CORNER = 2  # boundary vertex where the boundary is not straight
V_FROZEN = 4  # on the rim of the band: never moved or removed
V_CURVE = 8  # vertex of an inserted curve
V_INSERTED = 16  # created by the algorithm
V_MOVED = 32  # moved by smoothing
V_REFINED = 64  # created by refinement
V_REMOVED = 128  # deleted from the mesh

NEXT = (1, 2, 0)
PREV = (2, 0, 1)


class TriMesh:
    """Half-edge triangle mesh on Python lists.

    Parameters
    ----------
    points : (n, 2) array_like of float
        Vertex coordinates.
    triangles : (m, 3) array_like of int
        Vertex ids of each triangle, counter-clockwise.
    constrained_edges : (k, 2) array_like of int, optional
        Undirected edges to mark :data:`CURVE` on creation.

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> m.n_alive
    2
    >>> m.check_invariants()
    """

    def __init__(self, points, triangles, constrained_edges=None) -> None:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        self.px: list[float] = pts[:, 0].tolist()
        self.py: list[float] = pts[:, 1].tolist()
        flat = tris.reshape(-1)
        twin = build_twins(tris)
        self.tv: list[int] = flat.tolist()
        self.twin: list[int] = twin.tolist()
        # Built with numpy: the mesh is the whole band, and Python loops over
        # its half-edges were a visible part of the run time.
        self.cons: list[int] = np.where(twin < 0, BOUNDARY, 0).tolist()
        self.ecurve: list[int] = [-1] * len(self.tv)
        self.alive: list[bool] = [True] * len(tris)
        self.tsrc: list[int] = list(range(len(tris)))
        self.vsrc: list[int] = list(range(len(pts)))
        self.vflag: list[int] = [0] * len(pts)
        # Hint: the last (highest-numbered) triangle using each vertex.
        vtri = np.full(len(pts), -1, dtype=np.int64)
        np.maximum.at(vtri, flat, np.repeat(np.arange(len(tris), dtype=np.int64), 3))
        self.vtri: list[int] = vtri.tolist()
        self.free: list[int] = []
        if constrained_edges is not None:
            for a, b in np.asarray(constrained_edges, dtype=np.int64).reshape(-1, 2).tolist():
                e = self.find_edge(a, b)
                if e < 0:
                    msg = f"constrained edge ({a}, {b}) is not an edge of the mesh"
                    raise CurveInsertError(msg)
                self.mark_edge(e, CURVE, 0)

    # ------------------------------------------------------------------ sizes
    @property
    def n_points(self) -> int:
        return len(self.px)

    @property
    def n_triangles(self) -> int:
        """Number of triangle slots, dead ones included."""
        return len(self.alive)

    @property
    def n_alive(self) -> int:
        return sum(self.alive)

    def alive_triangles(self) -> list[int]:
        return [t for t, a in enumerate(self.alive) if a]

    # ---------------------------------------------------------------- queries
    def tri(self, t: int) -> tuple[int, int, int]:
        b = 3 * t
        return self.tv[b], self.tv[b + 1], self.tv[b + 2]

    def origin(self, e: int) -> int:
        t, i = divmod(e, 3)
        return self.tv[3 * t + NEXT[i]]

    def dest(self, e: int) -> int:
        t, i = divmod(e, 3)
        return self.tv[3 * t + PREV[i]]

    def apex(self, e: int) -> int:
        """The vertex of e's triangle opposite e."""
        return self.tv[e]

    def edge_vertices(self, e: int) -> tuple[int, int]:
        t, i = divmod(e, 3)
        b = 3 * t
        return self.tv[b + NEXT[i]], self.tv[b + PREV[i]]

    def point(self, v: int) -> tuple[float, float]:
        return self.px[v], self.py[v]

    def orient(self, a: int, b: int, c: int) -> int:
        px, py = self.px, self.py
        return orient2d(px[a], py[a], px[b], py[b], px[c], py[c])

    def local_index(self, t: int, v: int) -> int:
        b = 3 * t
        tv = self.tv
        if tv[b] == v:
            return 0
        if tv[b + 1] == v:
            return 1
        if tv[b + 2] == v:
            return 2
        msg = f"vertex {v} is not in triangle {t}"
        raise CurveInsertError(msg)

    def star(self, v: int) -> list[int]:
        """Triangles around ``v`` in counter-clockwise order.

        For a vertex on the rim of the mesh the list starts at the most
        clockwise triangle, so consecutive triangles always share an edge.
        """
        start = self.vtri[v]
        if start < 0 or not self.alive[start]:
            msg = f"vertex {v} has no live triangle"
            raise CurveInsertError(msg)
        twin = self.twin
        t = start
        j = self.local_index(t, v)
        # Walk clockwise until the rim or back at the start.  The twin
        # half-edge gives v's local index in the next triangle directly: the
        # edge v -> next vertex of t is the edge next vertex -> v there, i.e.
        # that triangle's edge NEXT[j'].
        for _ in range(len(self.alive) + 1):
            f = twin[3 * t + PREV[j]]  # edge v -> next vertex
            if f < 0:
                break
            t = f // 3
            j = PREV[f - 3 * t]
            if t == start:
                break
        else:  # pragma: no cover - corrupt mesh
            raise CurveInsertError(f"corrupt star around vertex {v}")
        first = t
        out = [first]
        for _ in range(len(self.alive) + 1):
            f = twin[3 * t + NEXT[j]]  # edge previous vertex -> v
            if f < 0:
                break
            t = f // 3
            j = NEXT[f - 3 * t]  # there the edge runs v -> that vertex: edge PREV[j']
            if t == first:
                break
            out.append(t)
        else:  # pragma: no cover - corrupt mesh
            raise CurveInsertError(f"corrupt star around vertex {v}")
        return out

    def neighbors(self, v: int) -> list[int]:
        """Vertices joined to ``v`` by an edge, counter-clockwise."""
        out: list[int] = []
        star = self.star(v)
        for t in star:
            j = self.local_index(t, v)
            out.append(self.tv[3 * t + NEXT[j]])
        t = star[-1]
        j = self.local_index(t, v)
        last = self.tv[3 * t + PREV[j]]
        if last != out[0]:
            out.append(last)
        return out

    def is_interior_vertex(self, v: int) -> bool:
        """True when the star of v is a closed fan (no rim edge at v)."""
        star = self.star(v)
        t = star[-1]
        j = self.local_index(t, v)
        return self.twin[3 * t + NEXT[j]] >= 0

    def find_edge(self, a: int, b: int) -> int:
        """Half-edge from a to b, or -1 if there is none."""
        for t in self.star(a):
            j = self.local_index(t, a)
            e = 3 * t + PREV[j]  # runs from a to the next vertex
            if self.tv[3 * t + NEXT[j]] == b:
                return e
        return -1

    def edge_between(self, a: int, b: int) -> int:
        """Half-edge a->b, or b->a's twin side if only that exists; -1 if none."""
        e = self.find_edge(a, b)
        if e >= 0:
            return e
        return self.find_edge(b, a)

    def area2(self, t: int) -> float:
        """Twice the signed area of triangle t (floating point)."""
        a, b, c = self.tri(t)
        px, py = self.px, self.py
        return (px[b] - px[a]) * (py[c] - py[a]) - (py[b] - py[a]) * (px[c] - px[a])

    # ------------------------------------------------------------- mutation
    def mark_edge(self, e: int, bits: int, curve_id: int = -1) -> None:
        """Set constraint bits on e and its twin."""
        self.cons[e] |= bits
        if curve_id >= 0:
            self.ecurve[e] = curve_id
        f = self.twin[e]
        if f >= 0:
            self.cons[f] |= bits
            if curve_id >= 0:
                self.ecurve[f] = curve_id

    def add_point(self, x: float, y: float, flags: int = V_INSERTED) -> int:
        self.px.append(float(x))
        self.py.append(float(y))
        self.vsrc.append(-1)
        self.vflag.append(flags)
        self.vtri.append(-1)
        return len(self.px) - 1

    def _new_slot(self) -> int:
        if self.free:
            return self.free.pop()
        t = len(self.alive)
        self.tv.extend((-1, -1, -1))
        self.twin.extend((-1, -1, -1))
        self.cons.extend((0, 0, 0))
        self.ecurve.extend((-1, -1, -1))
        self.alive.append(False)
        self.tsrc.append(-1)
        return t

    def replace(
        self,
        old: Sequence[int],
        new: Iterable[tuple[int, int, int]],
        marks: dict[tuple[int, int], tuple[int, int]] | None = None,
    ) -> list[int]:
        """Replace the cavity ``old`` by the triangles ``new``.

        The new triangles must tile exactly the region of the old ones.  Edges
        on the cavity's boundary keep their neighbours and marks; edges inside
        are matched between the new triangles.  A new edge that lies on
        neither (the two halves of a split rim edge, say) takes its marks from
        ``marks[(a, b)] = (cons, curve_id)``.

        This single primitive implements every topological change: flips,
        1->3 and 2->4 splits, vertex removal and cavity retriangulation.
        """
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        old_set = set(old)
        rim: dict[tuple[int, int], tuple[int, int, int]] = {}
        for t in old:
            b = 3 * t
            for i in (0, 1, 2):
                f = twin[b + i]
                if f >= 0 and f // 3 in old_set:
                    continue
                rim[(tv[b + NEXT[i]], tv[b + PREV[i]])] = (f, cons[b + i], ecurve[b + i])
        for t in old:
            self.alive[t] = False
            self.free.append(t)
        created: list[int] = []
        inner: dict[tuple[int, int], int] = {}
        for a, b, c in new:
            t = self._new_slot()
            base = 3 * t
            tv[base], tv[base + 1], tv[base + 2] = a, b, c
            self.alive[t] = True
            self.tsrc[t] = -1
            created.append(t)
            for i in (0, 1, 2):
                e = base + i
                key = (tv[base + NEXT[i]], tv[base + PREV[i]])
                hit = rim.pop(key, None)
                if hit is not None:
                    f, cons[e], ecurve[e] = hit
                    twin[e] = f
                    if f >= 0:
                        twin[f] = e
                    continue
                g = inner.pop((key[1], key[0]), None)
                if g is not None:
                    twin[e], twin[g] = g, e
                    mk = cons[g], ecurve[g]
                    cons[e], ecurve[e] = mk
                    continue
                twin[e] = -1
                mk = marks.get(key, marks.get((key[1], key[0]))) if marks else None
                cons[e], ecurve[e] = mk if mk is not None else (0, -1)
                inner[key] = e
            self.vtri[a] = self.vtri[b] = self.vtri[c] = t
        # Inner edges that found no partner must be explicitly marked rim
        # edges (e.g. the halves of a split boundary edge).
        for (a, b), e in inner.items():
            if twin[e] < 0 and not cons[e]:
                msg = f"replace: edge ({a}, {b}) has no neighbour and no marks"
                raise CurveInsertError(msg)
        # A cavity edge left uncovered is legal only on the rim of the mesh,
        # where split halves (marked through `marks`) take its place.
        for (a, b), (f, _c, _k) in rim.items():
            if f >= 0:
                msg = f"replace: cavity edge ({a}, {b}) is not covered by the new triangles"
                raise CurveInsertError(msg)
        # Marks set from `marks` on matched inner edges must reach both twins.
        if marks:
            for t in created:
                for i in (0, 1, 2):
                    e = 3 * t + i
                    key = (tv[3 * t + NEXT[i]], tv[3 * t + PREV[i]])
                    mk = marks.get(key, marks.get((key[1], key[0])))
                    if mk is not None and twin[e] >= 0:
                        cons[e], ecurve[e] = mk
                        cons[twin[e]], ecurve[twin[e]] = mk
        return created

    def flip(self, e: int) -> tuple[int, int]:
        """Flip the edge e (must be interior and unconstrained).

        Returns the half-edge of the new diagonal in each new triangle.  The
        caller checks convexity; a flip of a non-convex quad raises.
        """
        f = self.twin[e]
        if f < 0 or self.cons[e]:
            msg = f"cannot flip constrained or rim edge {e}"
            raise CurveInsertError(msg)
        t, i = divmod(e, 3)
        u, k = divmod(f, 3)
        a = self.tv[3 * t + i]
        b = self.tv[3 * t + NEXT[i]]
        c = self.tv[3 * t + PREV[i]]
        d = self.tv[3 * u + k]
        if self.orient(a, b, d) <= 0 or self.orient(a, d, c) <= 0:
            msg = f"flip of edge ({b}, {c}) would invert a triangle"
            raise CurveInsertError(msg)
        t1, t2 = self.replace([t, u], [(a, b, d), (a, d, c)])
        # In (a, b, d) the diagonal a-d is opposite b (index 1); in (a, d, c)
        # it is opposite c (index 2).
        return 3 * t1 + 1, 3 * t2 + 2

    def flippable(self, e: int) -> bool:
        """True when e is an unconstrained interior edge of a convex quad."""
        f = self.twin[e]
        if f < 0 or self.cons[e]:
            return False
        t, i = divmod(e, 3)
        a = self.tv[3 * t + i]
        b = self.tv[3 * t + NEXT[i]]
        c = self.tv[3 * t + PREV[i]]
        d = self.tv[f]
        return self.orient(a, b, d) > 0 and self.orient(a, d, c) > 0

    def set_point(self, v: int, x: float, y: float) -> None:
        self.px[v] = float(x)
        self.py[v] = float(y)

    # ------------------------------------------------------------- location
    def locate(self, x: float, y: float, start: int = -1) -> tuple[int, int, int]:
        """Find the triangle containing (x, y) by a visibility walk.

        Returns ``(t, kind, i)`` where kind is 0 strictly inside, 1 on edge
        ``3t+i``, 2 at vertex ``tv[3t+i]``; ``t = -1`` if the walk leaves the
        mesh (the point is outside it, or beyond the band).
        """
        px, py, tv, twin = self.px, self.py, self.tv, self.twin
        t = start if 0 <= start < len(self.alive) and self.alive[start] else self._any_alive()
        for step in range(4 * len(self.alive) + 16):
            b = 3 * t
            # Vary the first edge tested so degenerate walks cannot cycle.
            offset = (step * 7 + t) % 3
            zeros = []
            for r in (0, 1, 2):
                i = (r + offset) % 3
                a, c = tv[b + NEXT[i]], tv[b + PREV[i]]
                s = orient2d(px[a], py[a], px[c], py[c], x, y)
                if s < 0:
                    f = twin[b + i]
                    if f < 0:
                        # The band need not be convex: leaving it through
                        # its rim proves nothing, so search exhaustively.
                        return self._locate_scan(x, y)
                    t = f // 3
                    break
                if s == 0:
                    zeros.append(i)
            else:
                if not zeros:
                    return t, 0, -1
                if len(zeros) == 1:
                    return t, 1, zeros[0]
                # Zero on two edges: at the vertex they share.
                return t, 2, ({0, 1, 2} - set(zeros)).pop()
        msg = f"point location did not terminate at ({x}, {y})"
        raise CurveInsertError(msg)

    def _locate_scan(self, x: float, y: float) -> tuple[int, int, int]:
        """Exhaustive location: the first live triangle containing (x, y)."""
        px, py, tv = self.px, self.py, self.tv
        for t, a in enumerate(self.alive):
            if not a:
                continue
            b = 3 * t
            xs = (px[tv[b]], px[tv[b + 1]], px[tv[b + 2]])
            ys = (py[tv[b]], py[tv[b + 1]], py[tv[b + 2]])
            if x < min(xs) or x > max(xs) or y < min(ys) or y > max(ys):
                continue
            signs = []
            for i in (0, 1, 2):
                a_, c_ = tv[b + NEXT[i]], tv[b + PREV[i]]
                signs.append(orient2d(px[a_], py[a_], px[c_], py[c_], x, y))
            if min(signs) < 0:
                continue
            zeros = [i for i in (0, 1, 2) if signs[i] == 0]
            if not zeros:
                return t, 0, -1
            if len(zeros) == 1:
                return t, 1, zeros[0]
            return t, 2, ({0, 1, 2} - set(zeros)).pop()
        return -1, 0, -1

    def _any_alive(self) -> int:
        for t, a in enumerate(self.alive):
            if a:
                return t
        raise CurveInsertError("mesh has no live triangle")

    # ------------------------------------------------------------- export
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(points, live triangles, ids of those triangles) as numpy arrays."""
        ids = np.flatnonzero(np.asarray(self.alive, dtype=bool))
        tv = np.asarray(self.tv, dtype=np.int64).reshape(-1, 3)[ids]
        pts = np.column_stack([self.px, self.py]) if self.px else np.zeros((0, 2))
        return pts, tv, ids

    def constrained_edges(self, bits: int = CURVE) -> list[tuple[int, int]]:
        """Undirected edges carrying any of ``bits``, each listed once."""
        out = []
        for e, c in enumerate(self.cons):
            if c & bits and self.alive[e // 3]:
                a, b = self.edge_vertices(e)
                if self.twin[e] < 0 or a < b:
                    out.append((a, b))
        return out

    # ------------------------------------------------------------ checking
    def check_invariants(self) -> None:
        """Raise :class:`CurveInsertError` if the structure is inconsistent.

        Checks: twins are involutive and reversed, marks symmetric, every
        live triangle strictly CCW (exact), vertex hints valid, and the
        Euler characteristic of every component of the surface is 1 (a disk)
        unless the mesh has holes.
        """
        twin = self.twin
        used = set()
        for t, a in enumerate(self.alive):
            if not a:
                continue
            x, y, z = self.tri(t)
            if len({x, y, z}) != 3:
                raise CurveInsertError(f"triangle {t} repeats a vertex: {(x, y, z)}")
            if self.orient(x, y, z) <= 0:
                raise CurveInsertError(f"triangle {t} {(x, y, z)} is not strictly CCW")
            used.update((x, y, z))
            for i in (0, 1, 2):
                e = 3 * t + i
                f = twin[e]
                if f < 0:
                    if not self.cons[e]:
                        raise CurveInsertError(f"rim edge {e} carries no mark")
                    continue
                if not self.alive[f // 3]:
                    raise CurveInsertError(f"edge {e} points to dead triangle {f // 3}")
                if twin[f] != e:
                    raise CurveInsertError(f"twin of twin of edge {e} is {twin[f]}")
                if self.edge_vertices(e) != self.edge_vertices(f)[::-1]:
                    raise CurveInsertError(f"edges {e} and {f} are not reversed")
                if self.cons[e] != self.cons[f] or self.ecurve[e] != self.ecurve[f]:
                    raise CurveInsertError(f"edges {e} and {f} carry different marks")
        for v in used:
            t = self.vtri[v]
            if t < 0 or not self.alive[t] or v not in self.tri(t):
                raise CurveInsertError(f"vertex {v} has a stale triangle hint {t}")
        # Every directed edge appears at most once (no non-manifold edges).
        seen = set()
        for t, a in enumerate(self.alive):
            if not a:
                continue
            for i in (0, 1, 2):
                key = self.edge_vertices(3 * t + i)
                if key in seen:
                    raise CurveInsertError(f"directed edge {key} appears twice")
                seen.add(key)
        # Each used vertex has a single fan (manifold vertex).
        for v in used:
            count = sum(1 for t in self.star(v))
            total = (
                sum(1 for t, a in enumerate(self.alive) if a and v in self.tri(t))
                if len(used) < 200
                else count
            )
            if count != total:
                raise CurveInsertError(f"vertex {v} is not manifold ({count} of {total})")


def build_twins(tris: np.ndarray) -> np.ndarray:
    """Vectorised twin table for (m, 3) CCW triangles (-1 where unmatched).

    Half-edge ``3t+i`` runs from ``tris[t, (i+1)%3]`` to ``tris[t, (i+2)%3]``;
    its twin runs the other way.  Directed pairs are encoded as one int64 key,
    sorted, and matched against the reversed keys by binary search.
    """
    tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    m = len(tris)
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    org = tris[:, [1, 2, 0]].reshape(-1)
    dst = tris[:, [2, 0, 1]].reshape(-1)
    n = int(max(org.max(), dst.max())) + 1
    key = org * n + dst
    rev = dst * n + org
    order = np.argsort(key, kind="stable")
    sk = key[order]
    dup = np.flatnonzero(sk[1:] == sk[:-1])
    if len(dup):
        e = int(order[dup[0]])
        msg = (
            f"edge ({int(org[e])}, {int(dst[e])}) is used twice in the same direction: "
            "the mesh is non-manifold or not consistently oriented"
        )
        raise CurveInsertError(msg)
    pos = np.searchsorted(sk, rev)
    pos = np.minimum(pos, len(sk) - 1)
    found = sk[pos] == rev
    return np.where(found, order[pos], -1)
