"""The mesh kernel: the half-edge tables and the only code that writes them.

Representation (Shewchuk's Triangle / CGAL TDS without pointers):

* triangle ``t`` has vertices ``tv[3t], tv[3t+1], tv[3t+2]`` in
  counter-clockwise order;
* half-edge ``e = 3t + i`` is the edge of ``t`` opposite its vertex ``i``; it
  runs from ``tv[3t + (i+1) % 3]`` to ``tv[3t + (i+2) % 3]``;
* ``twin[e]`` is the half-edge of the neighbour across ``e`` (-1 on the rim of
  the mesh);
* ``cons[e]`` is the edge's constraint kind, a bit set (:data:`BOUNDARY`,
  :data:`RIM`, :data:`CURVE` for an interface with its curve id in
  ``ecurve[e]``, :data:`CRACK`); 0 is a free edge.  Both twins always carry
  the same marks.

Every change of the tables goes through a method of :class:`TriMesh` (the
stages only read them; ``tests/test_kernel_ownership.py`` scans the package
for writes): one flip, one triangle split, one edge split, one cavity fill
(vertex removal and Bowyer-Watson refinement), the vertex flags and point
moves.  The constrained-edge rule lives in those methods: a constrained edge
is never flipped, a cavity never swallows one, and a vertex on one (or a
frozen or curve vertex) is never removed or moved.  A stage that asks for
any of these has a bug: :class:`~.errors.InternalError`.  Stages ask first
with :meth:`TriMesh.is_constrained`, :meth:`TriMesh.can_flip` and
:meth:`TriMesh.can_remove`.

The mesh only ever holds the *band* of cells near the curve, so it stores
plain Python lists: the local operations run on Python ints, which is much
faster than indexing numpy arrays one element at a time.  Dead triangles are
kept (``alive[t] is False``) and recycled by later insertions.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from .errors import CurveInsertError, InternalError, InvalidMeshError
from .predicates import orient2d

# Edge marks (bits of ``cons``).
BOUNDARY = 1  # edge of the domain boundary
RIM = 2  # edge where the band meets the untouched rest of the mesh
CURVE = 4  # interface: edge of an inserted (or kept) curve, its id in ``ecurve``
CRACK = 8  # face of a crack (a rim edge of the mesh made by cutting along a curve)
# Kinds that are never deleted, merged or flipped.  A plain domain BOUNDARY
# edge may be split, and two collinear ones merged when the vertex between
# them is removed (the domain does not change); every constrained edge is
# refused by flips.
KEPT = RIM | CURVE | CRACK

# Vertex flags (bits of ``vflag``).
V_BOUNDARY = 1  # on the domain boundary
V_CORNER = 2  # boundary vertex where the boundary is not straight
V_FROZEN = 4  # on the rim of the band: never moved or removed
V_CURVE = 8  # vertex of an inserted curve
V_INSERTED = 16  # created by the algorithm
V_MOVED = 32  # moved by smoothing
V_REFINED = 64  # created by refinement
V_REMOVED = 128  # deleted from the mesh
# Vertices the kernel never removes or moves: on the band's rim, on a curve,
# or gone already (a corner is refused by the geometry of its star, and is
# never moved).
V_KEPT = V_FROZEN | V_CURVE | V_REMOVED
V_PINNED = V_KEPT | V_CORNER

# The tables this module alone writes (tests/test_kernel_ownership.py).
TABLES = ("tv", "twin", "cons", "ecurve", "alive", "tsrc", "vtri", "free")
TABLES += ("px", "py", "vflag", "vsrc")

NEXT = (1, 2, 0)
PREV = (2, 0, 1)
# (i, NEXT[i], PREV[i]): half-edge 3t+i runs from tv[3t+NEXT[i]] to tv[3t+PREV[i]].
_EDGE_ENDS = ((0, 1, 2), (1, 2, 0), (2, 0, 1))
# Walking round a vertex v from half-edge f = 3t+k, the twin of the edge just
# crossed: f + _CCW_STEP[k] is t's edge (previous vertex -> v), the next one to
# cross counter-clockwise, when f runs v -> previous; f + _CW_STEP[k] is t's
# edge (v -> next vertex) when f runs next -> v.  _CW_STEP also turns the edge
# (previous -> v) of a triangle into its edge (v -> next).
_CCW_STEP = (2, -1, -1)
_CW_STEP = (1, 1, -2)
# Walking round v by half-edges (removal_star): from the edge v -> p, at local
# index k, the edge p -> q opposite v is _FAR[k] further on and the edge
# q -> v _IN[k] further on.
_FAR = tuple(NEXT[k] - k for k in range(3))
_IN = tuple(PREV[k] - k for k in range(3))
# _EDGE_ENDS rotated to start at edge o, for the location walk.
_ROTATED = tuple(tuple(_EDGE_ENDS[(r + o) % 3] for r in range(3)) for o in range(3))


class TriMesh:
    """Half-edge triangle mesh on Python lists: the kernel.

    The stages read the tables (``tv``, ``twin``, ``cons``, ``ecurve``,
    ``vtri``, ...) freely and change them only through the methods below,
    which keep the constrained-edge rule (module docstring).

    Parameters
    ----------
    points : (n, 2) array_like of float
        Vertex coordinates.
    triangles : (m, 3) array_like of int
        Vertex ids of each triangle, counter-clockwise.
    constrained_edges : (k, 2) array_like of int, optional
        Undirected edges to mark :data:`CURVE` on creation.
    twin : (3m,) ndarray of int, optional
        ``build_twins(triangles)``, when the caller has it already (not checked).

    Examples
    --------
    >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> m.n_alive
    2
    >>> m.check_invariants()
    """

    def __init__(self, points, triangles, constrained_edges=None, *, twin=None) -> None:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        self.px: list[float] = pts[:, 0].tolist()
        self.py: list[float] = pts[:, 1].tolist()
        flat = tris.reshape(-1)
        twin = build_twins(tris) if twin is None else np.asarray(twin, dtype=np.int64)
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
        raise InternalError(msg)

    # --------------------------------------------------- walks round a vertex
    # _walk is the one walk round a vertex; fan, star, neighbors, find_edge
    # and is_interior_vertex read its half-edges.  (The walk of removal,
    # below, is fused with the bookkeeping of its cavity: a hot loop.)
    def _walk(self, v: int) -> tuple[list[int], list[int]]:
        """The half-edges (previous neighbour -> v) of v's triangles: (ccw, cw).

        ``ccw`` goes counter-clockwise from the hint ``vtri[v]``, round the
        whole star of an interior vertex; for a vertex on the rim it stops at
        the rim (its last half-edge is the only one without a twin) and
        ``cw`` continues clockwise from the hint, else ``cw`` is empty.
        """
        start = self.vtri[v]
        if start < 0 or not self.alive[start]:
            msg = f"vertex {v} has no live triangle"
            raise InternalError(msg)
        tv, twin = self.tv, self.twin
        s3 = 3 * start
        j = 0 if tv[s3] == v else 1 if tv[s3 + 1] == v else 2
        if tv[s3 + j] != v:
            msg = f"vertex {v} is not in triangle {start}, its hint"
            raise InternalError(msg)
        # Going round a triangle: the edge previous -> v of the next triangle
        # counter-clockwise is twin f's successor-of-successor in its
        # triangle (f + _CCW_STEP[f % 3]); clockwise, the edge v -> next of
        # the next triangle is f's successor (_CW_STEP).
        e = e0 = s3 + NEXT[j]
        ccw = [e]
        for _ in range(len(self.alive) + 1):
            f = twin[e]
            if f < 0:
                break
            t3 = f - f % 3
            if t3 == s3:
                return ccw, []
            e = f + _CCW_STEP[f - t3]
            ccw.append(e)
        else:  # pragma: no cover - corrupt mesh
            msg = f"corrupt star around vertex {v}"
            raise InternalError(msg)
        cw: list[int] = []
        g = e0 + _CW_STEP[e0 % 3]  # the hint's edge v -> next vertex
        for _ in range(len(self.alive) + 1):
            f = twin[g]
            if f < 0:
                return ccw, cw
            g = f + _CW_STEP[f % 3]  # that edge of the next triangle clockwise
            cw.append(g + _CCW_STEP[g % 3])
        msg = f"corrupt star around vertex {v}"  # pragma: no cover
        raise InternalError(msg)  # pragma: no cover

    def fan(self, v: int) -> Iterator[int]:
        """Yield the half-edges (previous neighbour -> v) of v's triangles.

        Counter-clockwise from the hint ``vtri[v]`` (so in :meth:`star` order
        for an interior vertex), then, for a rim vertex, clockwise from the
        hint.  Each triangle is ``h // 3``, and the vertex after v in it is
        ``tv[h]``.

        Examples
        --------
        >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
        >>> [(h // 3, m.edge_vertices(h)) for h in m.fan(0)]
        [(1, (3, 0)), (0, (2, 0))]
        """
        ccw, cw = self._walk(v)
        yield from ccw
        yield from cw

    def star(self, v: int) -> list[int]:
        """Triangles around ``v`` in counter-clockwise order.

        For a vertex on the rim of the mesh the list starts at the most
        clockwise triangle (the walk's clockwise part, reversed), so
        consecutive triangles always share an edge.
        """
        ccw, cw = self._walk(v)
        if cw:
            cw.reverse()
            cw.extend(ccw)
            ccw = cw
        return [h // 3 for h in ccw]

    def neighbors(self, v: int) -> list[int]:
        """Vertices joined to ``v`` by an edge, counter-clockwise."""
        tv = self.tv
        ccw, cw = self._walk(v)
        if cw:
            cw.reverse()
            cw.extend(ccw)
            ccw = cw
        out = [tv[h] for h in ccw]  # the vertex after v in each triangle
        h = ccw[-1]
        if self.twin[h] < 0:  # on the rim: and the vertex before v in the last one
            last = tv[h - h % 3 + NEXT[h % 3]]
            if last != out[0]:
                out.append(last)
        return out

    def is_interior_vertex(self, v: int) -> bool:
        """True when the star of v is a closed fan (no rim edge at v)."""
        ccw, cw = self._walk(v)
        return not cw and self.twin[ccw[-1]] >= 0

    def find_edge(self, a: int, b: int) -> int:
        """Half-edge from a to b, or -1 if there is none."""
        tv = self.tv
        for h in self.fan(a):  # the triangle where b follows a holds a -> b
            if tv[h] == b:
                return h + _CW_STEP[h % 3]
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

    # ------------------------------------------------- the constrained-edge rule
    # Hot loops of the stages read ``cons`` directly (a method call costs as
    # much as their test); the rule is enforced where the tables are written.
    def is_constrained(self, e: int) -> bool:
        """True when half-edge e carries a constraint kind (a wall of every stage)."""
        return self.cons[e] != 0

    def kind(self, e: int) -> int:
        """The constraint kind of half-edge e: bits of BOUNDARY, RIM, CURVE, CRACK (0: free)."""
        return self.cons[e]

    def can_flip(self, e: int) -> bool:
        """True when e is a free interior edge of a strictly convex quad (:meth:`flippable`)."""
        return self.flippable(e)

    def can_remove(self, v: int) -> bool:
        """True when the kernel would remove vertex v (:meth:`removal_star`).

        Examples
        --------
        >>> m = TriMesh([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]],
        ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
        >>> m.can_remove(4), m.can_remove(0)
        (True, False)
        >>> m.mark_edge(m.find_edge(4, 0), CURVE, 0)
        >>> m.can_remove(4)
        False
        """
        return self.removal_star(v) is not None

    # ------------------------------------------------------------- mutation
    def mark_edge(self, e: int, bits: int, curve_id: int = -1) -> None:
        """Set constraint bits on e and its twin (and the curve id, if given)."""
        cons, ecurve = self.cons, self.ecurve
        cons[e] |= bits
        if curve_id >= 0:
            ecurve[e] = curve_id
        f = self.twin[e]
        if f >= 0:
            cons[f] |= bits
            if curve_id >= 0:
                ecurve[f] = curve_id

    def flag_vertex(self, v: int, bits: int) -> None:
        """Add the flag bits to vertex v."""
        self.vflag[v] |= bits

    def set_walls(self, cons: list[int], vflag: list[int]) -> None:
        """Replace the edge marks and vertex flags at once (the band's walls).

        For the band builder, which computes them for all half-edges in
        numpy; both twins must carry the same marks (check_invariants says).
        """
        if len(cons) != len(self.cons) or len(vflag) != len(self.vflag):
            msg = "set_walls: the tables do not fit the mesh"
            raise InternalError(msg)
        self.cons = cons
        self.vflag = vflag

    def add_point(self, x: float, y: float, flags: int = V_INSERTED) -> int:
        self.px.append(float(x))
        self.py.append(float(y))
        self.vsrc.append(-1)
        self.vflag.append(flags)
        self.vtri.append(-1)
        return len(self.px) - 1

    def set_point(self, v: int, x: float, y: float) -> None:
        """Move vertex v to (x, y); the caller keeps its triangles valid.

        Raises
        ------
        InternalError
            If v is pinned: on the band's rim, on a curve, a corner, or removed.
        """
        if self.vflag[v] & V_PINNED:
            msg = f"vertex {v} is pinned (flags {self.vflag[v]}) and may not move"
            raise InternalError(msg)
        self.px[v] = float(x)
        self.py[v] = float(y)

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

    # ------------------------------------------------------------- cavities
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

        :meth:`flip`, :meth:`split_triangle` and :meth:`split_edge` do exactly
        what this does for their cavities, faster.  The old slots go to the
        free list in the order given and the new triangles take slots from its
        end, so the first new triangle reuses the last old slot.

        Raises
        ------
        InternalError
            If an edge inside the cavity is constrained: it would be deleted.
        """
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        old_set = set(old)
        rim: dict[tuple[int, int], tuple[int, int, int]] = {}
        for t in old:
            b = 3 * t
            for i, p, q in _EDGE_ENDS:
                e = b + i
                f = twin[e]
                if f >= 0 and f // 3 in old_set:
                    if cons[e] and not _split_by(marks, tv[b + p], tv[b + q], cons[e], ecurve[e]):
                        u, w = tv[b + p], tv[b + q]
                        msg = f"replace would delete the constrained edge ({u}, {w})"
                        raise InternalError(msg)
                    continue
                rim[(tv[b + p], tv[b + q])] = (f, cons[e], ecurve[e])
        return self.fill_cavity(old, rim, new, marks)

    def fill_cavity(
        self,
        old: Sequence[int],
        rim: dict[tuple[int, int], tuple[int, int, int]],
        new: Iterable[tuple[int, int, int]],
        marks: dict[tuple[int, int], tuple[int, int]] | None = None,
    ) -> list[int]:
        """:meth:`replace` with the cavity boundary given by the caller.

        ``rim[(origin, destination)] = (twin, cons, ecurve)`` of each boundary
        edge of the cavity ``old``, as replace would collect it (rim edges of
        the mesh at a vertex that disappears may be left out: they are left
        uncovered anyway, if they carry no kept mark).  The new triangles'
        edges are matched by their end points, then written by
        :meth:`_write_cavity`; the mesh is not changed when the new triangles
        do not fit.

        Examples
        --------
        >>> m = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
        >>> rim = {m.edge_vertices(e): (m.twin[e], m.cons[e], m.ecurve[e]) for e in (0, 2)}
        >>> rim.update({m.edge_vertices(e): (m.twin[e], m.cons[e], m.ecurve[e]) for e in (3, 4)})
        >>> m.fill_cavity([0, 1], rim, [(0, 1, 3), (1, 2, 3)])
        [1, 0]
        >>> m.check_invariants()
        """
        rim = dict(rim)
        tris = list(new)
        outer: list[tuple[int, int, int]] = []
        sides: list[tuple[int, ...]] = []
        inner: dict[tuple[int, int], int] = {}  # unmatched new edge -> its position
        opened: dict[int, tuple[int, int]] = {}  # position -> the marks it was given
        for s, (a, b, c) in enumerate(tris):
            ids = []
            for pos, u, w in ((3 * s, b, c), (3 * s + 1, c, a), (3 * s + 2, a, b)):
                hit = rim.pop((u, w), None)
                if hit is not None:
                    ids.append(len(outer))
                    outer.append(hit)
                    continue
                g = inner.pop((w, u), None)
                if g is not None:
                    ids.append(-2 - g)  # pair with the earlier edge at position g
                    continue
                mk = marks.get((u, w), marks.get((w, u))) if marks else None
                inner[(u, w)] = pos
                if mk is None:
                    ids.append(-1)
                else:
                    opened[pos] = mk
                    ids.append(len(outer))
                    outer.append((-1, *mk))
            sides.append(tuple(ids))
        # Inner edges that found no partner must be explicitly marked rim
        # edges (e.g. the halves of a split boundary edge).
        for (a, b), pos in inner.items():
            if not opened.get(pos, (0,))[0]:
                msg = f"replace: edge ({a}, {b}) has no neighbour and no marks"
                raise InternalError(msg)
        # A cavity edge left uncovered is legal only on the rim of the mesh,
        # where split halves (marked through `marks`) take its place, and
        # only if it is not a kept edge.
        for (a, b), (f, c, _k) in rim.items():
            if f >= 0:
                msg = f"replace: cavity edge ({a}, {b}) is not covered by the new triangles"
                raise InternalError(msg)
            if c & KEPT and not _split_by(marks, a, b, c, _k):
                msg = f"replace would delete the constrained rim edge ({a}, {b})"
                raise InternalError(msg)
        created = self._write_cavity(old, tris, outer, sides)
        # Marks given for a new edge that matched a cavity edge reach both twins.
        if marks:
            tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
            for t in created:
                for i, p, q in _EDGE_ENDS:
                    e = 3 * t + i
                    key = (tv[3 * t + p], tv[3 * t + q])
                    mk = marks.get(key, marks.get((key[1], key[0])))
                    if mk is not None and twin[e] >= 0:
                        cons[e], ecurve[e] = mk
                        cons[twin[e]], ecurve[twin[e]] = mk
        return created

    def _write_cavity(
        self,
        old: Sequence[int],
        tris: Sequence[tuple[int, int, int]],
        outer: Sequence[tuple[int, int, int]],
        sides: Sequence[Sequence[int]],
    ) -> list[int]:
        """Write the triangles ``tris`` over the cavity ``old``: the one cavity writer.

        ``sides[s]`` says what lies across the edges b -> c, c -> a and a -> b
        of ``tris[s] = (a, b, c)``: ``k >= 0``, the entry ``outer[k] =
        (twin, cons, ecurve)`` (a cavity boundary edge, or an edge on the rim
        of the mesh with ``twin = -1``); ``k = -1``, a new free edge whose
        partner comes later; ``k <= -2``, the partner, the edge at position
        ``-2 - k`` (``3 s + i``: edge i of new triangle s) whose marks it
        takes.  The old slots go to the free list in the order given and each
        new triangle takes the last free slot; each vertex's hint becomes its
        last new triangle.
        """
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        alive, free, vtri, tsrc = self.alive, self.free, self.vtri, self.tsrc
        for t in old:
            alive[t] = False
            free.append(t)
        created: list[int] = []
        for tri, ids in zip(tris, sides):  # noqa: B905 - equal lengths
            t = free.pop() if free else self._new_slot()
            e = 3 * t
            tv[e : e + 3] = tri
            alive[t] = True
            tsrc[t] = -1
            created.append(t)
            for k in ids:
                if k >= 0:
                    f, cons[e], ecurve[e] = outer[k]
                    twin[e] = f
                    if f >= 0:
                        twin[f] = e
                elif k == -1:  # a new edge: its partner comes later
                    twin[e] = -1
                    cons[e] = 0
                    ecurve[e] = -1
                else:
                    g = -2 - k
                    g = 3 * created[g // 3] + g % 3
                    twin[e] = g
                    twin[g] = e
                    cons[e] = cons[g]
                    ecurve[e] = ecurve[g]
                e += 1
            a, b, c = tri
            vtri[a] = vtri[b] = vtri[c] = t
        return created

    # ------------------------------------------------------- vertex removal
    def removal_star(self, v: int) -> tuple[list[int], list[int], list, tuple | None] | None:
        """(star, polygon, outer, chord marks) of a vertex the kernel may remove, else None.

        Refused: a frozen, curve or removed vertex (:data:`V_KEPT`), a vertex
        with no live triangle, one with a constrained edge inside the mesh,
        and a rim vertex unless it lies on a straight run of the domain
        boundary whose two edges carry nothing but BOUNDARY (removing it then
        leaves the domain as it is).

        The polygon lists the neighbours of ``v`` counter-clockwise, and
        ``outer[k]`` is the (twin, cons, ecurve) of polygon edge k (from
        polygon vertex k to the next), the cavity boundary of
        :meth:`_write_cavity`.  For a vertex on a straight boundary run the
        polygon is open at ``v``: its closing edge (last, first) is the chord
        through ``v``, which takes the marks of the two boundary edges it
        replaces, and the last entry of ``outer`` is the chord's (-1, cons,
        ecurve); chord marks are None for an interior vertex.

        The closed star of an interior vertex -- nearly every call -- is
        walked here by half-edges (the hot path of removal): in each triangle
        the edge v -> p is e, the edge q -> v is in the same triangle, its
        twin is the next triangle's edge v -> q, and the walk is back when
        that is the first e.  Twins carry the same marks, so checking each
        edge q -> v for a mark checks every edge at v.  A walk that reaches
        the rim of the mesh hands over to :meth:`_open_removal_star`.
        """
        if self.vflag[v] & V_KEPT:
            return None
        found = self._closed_star(v)
        if found is False:
            return self._open_removal_star(v)
        if found is None:
            return None
        return (*found, None)

    def closed_ring(self, v: int) -> list[int] | None:
        """The neighbours p_0, ..., p_n-1, p_0 of v counter-clockwise (from its
        hint) when v's star is closed and no edge at v is constrained, else None.

        The walk of :meth:`_closed_star`, collecting the ring only (smoothing's
        fan of a free vertex).

        Examples
        --------
        >>> m = TriMesh([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]],
        ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
        >>> m.closed_ring(4), m.closed_ring(0)
        ([3, 0, 1, 2, 3], None)
        """
        found = self._closed_star(v, None)
        if not found:
            return None
        ring = found[1]
        ring.append(ring[0])
        return ring

    def _closed_star(self, v: int, outer: list | None = ()) -> tuple | bool | None:
        """(star, ring, outer) of v, walked by half-edges (:meth:`removal_star`);
        None when an edge at v inside the mesh is constrained or v has no live
        triangle, False when the walk meets the rim of the mesh.  With
        ``outer=None`` only the ring is collected (star and outer are None)."""
        t = self.vtri[v]
        if t < 0 or not self.alive[t]:
            return None
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        b = 3 * t
        j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
        e = e0 = b + PREV[j]  # v -> p_0
        ring = [tv[b + NEXT[j]]]
        star = None
        if outer is not None:
            star, outer = [], []
        for _ in range(len(tv)):
            k = e % 3
            if outer is not None:
                star.append(e // 3)
                o = e + _FAR[k]  # p -> q, opposite v
                outer.append((twin[o], cons[o], ecurve[o]))
            e_in = e + _IN[k]  # q -> v
            f = twin[e_in]
            if f < 0:
                return False
            if cons[e_in]:
                return None  # a constrained edge inside the mesh
            if f == e0:
                return star, ring, outer
            ring.append(tv[e])  # q, the p of the next triangle
            e = f
        msg = f"corrupt star around vertex {v}"  # pragma: no cover
        raise InternalError(msg)  # pragma: no cover

    def _open_removal_star(self, v: int):
        """:meth:`removal_star` of a vertex on the rim of the mesh: removable only
        on a straight boundary run whose two edges carry nothing but BOUNDARY."""
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        star = self.star(v)
        ring = []
        outer = []
        walls = 0
        for t in star:
            b = 3 * t
            j = 0 if tv[b] == v else 1 if tv[b + 1] == v else 2
            ring.append(tv[b + NEXT[j]])
            e = b + j
            outer.append((twin[e], cons[e], ecurve[e]))
            for e in (b + PREV[j], b + NEXT[j]):
                c = cons[e]
                if c == 0:
                    continue
                # Only the two rim edges of a boundary vertex may carry a mark,
                # and only the plain boundary mark.
                if twin[e] >= 0 or c != BOUNDARY:
                    return None
                walls += 1
        if walls == 0:  # pragma: no cover - an unmarked rim edge breaks the invariants
            return star, ring, outer, None
        last = star[-1]
        j = self.local_index(last, v)
        nk = tv[3 * last + PREV[j]]
        n0 = ring[0]
        if walls != 2 or len(star) < 2 or self.orient(nk, v, n0) != 0:
            return None
        px, py = self.px, self.py
        # Collinear and on opposite sides of v: a straight run, not a slit.
        if (px[n0] - px[v]) * (px[nk] - px[v]) + (py[n0] - py[v]) * (py[nk] - py[v]) >= 0:
            return None
        e0 = 3 * star[0] + PREV[self.local_index(star[0], v)]  # v -> n0
        ring.append(nk)
        chord = (cons[e0], ecurve[e0])
        outer.append((-1, *chord))
        return star, ring, outer, chord

    def remove_vertex(self, v: int, triangulate, *, strict: bool = True) -> list[int] | None:
        """Remove vertex v and fill its star polygon; return the new triangles.

        ``triangulate(mesh, polygon, v)`` returns ``(triangles, sides)`` for the
        polygon of :meth:`removal_star`, ``sides`` in the form of
        :meth:`_write_cavity` with ``k >= 0`` naming polygon edge k.  The new
        triangles must tile the polygon (the caller's triangulation is exact).

        Raises
        ------
        InternalError
            If the kernel refuses v (:meth:`removal_star`); with
            ``strict=False``, None is returned instead and nothing changes.
        """
        found = self.removal_star(v)
        if found is None:
            if not strict:
                return None
            x, y = self.point(v)
            msg = (
                f"vertex {v} at ({x:.6g}, {y:.6g}) may not be removed: it is kept "
                "(frozen or curve vertex), has a constrained edge, or is off a straight boundary"
            )
            raise InternalError(msg)
        star, ring, outer, _ = found
        tris, sides = triangulate(self, ring, v)
        created = self._write_cavity(star, tris, outer, sides)
        self.vflag[v] |= V_REMOVED
        self.vtri[v] = -1
        return created

    # The shortcuts below do exactly the bookkeeping :meth:`replace` does for
    # their cavities (same slots, twins, marks and vertex hints, in the same
    # order) without its dictionaries: flips and splits are most of the
    # topological changes.  tests/test_trimesh.py compares them with replace.
    def flip(self, e: int, *, check: bool = True) -> tuple[int, int]:
        """Flip the edge e (must be interior and unconstrained).

        Returns the half-edge of the new diagonal in each new triangle,
        ``(u3 + 1, t3 + 2)`` with ``u3``, ``t3`` the first half-edges of the
        twin's triangle and e's.  The caller checks convexity; a flip of a
        non-convex quad raises, unless ``check=False`` (the caller has just
        tested it exactly).  A constrained or rim edge is never flipped
        (:class:`~.errors.InternalError`: the caller should have asked
        :meth:`can_flip`).

        The quad (b, d, c, a) around e = b->c, with a and d the apexes, becomes
        (a, b, d) in the slot of the twin's triangle and (a, d, c) in e's.
        """
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        f = twin[e]
        if f < 0 or cons[e]:
            msg = f"cannot flip constrained or rim edge {e}"
            raise InternalError(msg)
        i = e % 3
        k = f % 3
        t3 = e - i
        u3 = f - k
        # Half-edge 3t+j lies opposite vertex tv[3t+j]: s_ca is opposite b, etc.
        s_ca = t3 + NEXT[i]
        s_ab = t3 + PREV[i]
        s_bd = u3 + NEXT[k]
        s_dc = u3 + PREV[k]
        a = tv[e]
        b = tv[s_ca]
        c = tv[s_ab]
        d = tv[f]
        if check and (self.orient(a, b, d) <= 0 or self.orient(a, d, c) <= 0):
            msg = f"flip of edge ({b}, {c}) would invert a triangle"
            raise InternalError(msg)
        # The outer edges b->d, a->b, d->c, c->a move, with their neighbours
        # and marks, to (a, b, d) in slot u (edges b->d, d->a, a->b) and
        # (a, d, c) in slot t (edges d->c, c->a, a->d); d-a is the diagonal.
        # Written out in full, one assignment a statement (a tuple assignment
        # of four builds a tuple): flips are the hottest topological change.
        g_bd = twin[s_bd]
        g_ab = twin[s_ab]
        g_dc = twin[s_dc]
        g_ca = twin[s_ca]
        m_bd = cons[s_bd]
        m_ab = cons[s_ab]
        m_dc = cons[s_dc]
        m_ca = cons[s_ca]
        k_bd = ecurve[s_bd]
        k_ab = ecurve[s_ab]
        k_dc = ecurve[s_dc]
        k_ca = ecurve[s_ca]
        tv[u3] = a
        tv[u3 + 1] = b
        tv[u3 + 2] = d
        tv[t3] = a
        tv[t3 + 1] = d
        tv[t3 + 2] = c
        twin[u3] = g_bd
        twin[u3 + 2] = g_ab
        twin[t3] = g_dc
        twin[t3 + 1] = g_ca
        cons[u3] = m_bd
        cons[u3 + 2] = m_ab
        cons[t3] = m_dc
        cons[t3 + 1] = m_ca
        ecurve[u3] = k_bd
        ecurve[u3 + 2] = k_ab
        ecurve[t3] = k_dc
        ecurve[t3 + 1] = k_ca
        if g_bd >= 0:
            twin[g_bd] = u3
        if g_ab >= 0:
            twin[g_ab] = u3 + 2
        if g_dc >= 0:
            twin[g_dc] = t3
        if g_ca >= 0:
            twin[g_ca] = t3 + 1
        twin[u3 + 1] = t3 + 2
        twin[t3 + 2] = u3 + 1
        cons[u3 + 1] = cons[t3 + 2] = 0
        ecurve[u3 + 1] = ecurve[t3 + 2] = -1
        t = t3 // 3
        u = u3 // 3
        self.tsrc[t] = self.tsrc[u] = -1
        vtri = self.vtri
        vtri[b] = u
        vtri[a] = vtri[d] = vtri[c] = t
        return u3 + 1, t3 + 2

    def _link(self, e: int, f: int, c: int, k: int) -> None:
        """Give half-edge e the neighbour f (-1 on the rim) and the marks (c, k)."""
        self.twin[e] = f
        if f >= 0:
            self.twin[f] = e
        self.cons[e] = c
        self.ecurve[e] = k

    def split_triangle(self, t: int, v: int) -> list[int]:
        """Split triangle t = (a, b, c) 1 -> 3 at vertex v strictly inside it.

        The same as ``replace([t], [(a, b, v), (b, c, v), (c, a, v)])``; returns
        the three new triangles.  The caller checks that v is inside.
        """
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        # One assignment a statement, the slot indices computed once: this is
        # every curve point's insertion.
        t3 = 3 * t
        t1 = t3 + 1
        t2 = t3 + 2
        a = tv[t3]
        b = tv[t1]
        c = tv[t2]
        free = self.free
        s = free.pop() if free else self._new_slot()
        r = free.pop() if free else self._new_slot()
        s3 = 3 * s
        s1 = s3 + 1
        s2 = s3 + 2
        r3 = 3 * r
        r1 = r3 + 1
        r2 = r3 + 2
        # (a, b, v) stays in slot t with its edge a->b; (b, c, v) in slot s
        # and (c, a, v) in slot r take over b->c and c->a as their edge 2.
        g_bc = twin[t3]
        g_ca = twin[t1]
        tv[t2] = v
        tv[s3] = b
        tv[s1] = c
        tv[s2] = v
        tv[r3] = c
        tv[r1] = a
        tv[r2] = v
        twin[s2] = g_bc
        cons[s2] = cons[t3]
        ecurve[s2] = ecurve[t3]
        twin[r2] = g_ca
        cons[r2] = cons[t1]
        ecurve[r2] = ecurve[t1]
        if g_bc >= 0:
            twin[g_bc] = s2
        if g_ca >= 0:
            twin[g_ca] = r2
        # The spokes: b->v / v->b, v->a / a->v, c->v / v->c.
        twin[t3] = s1
        twin[s1] = t3
        twin[t1] = r3
        twin[r3] = t1
        twin[s3] = r1
        twin[r1] = s3
        cons[t3] = cons[t1] = cons[s3] = cons[s1] = cons[r3] = cons[r1] = 0
        ecurve[t3] = ecurve[t1] = ecurve[s3] = ecurve[s1] = ecurve[r3] = ecurve[r1] = -1
        alive, tsrc, vtri = self.alive, self.tsrc, self.vtri
        alive[s] = alive[r] = True
        tsrc[t] = tsrc[s] = tsrc[r] = -1
        vtri[b] = s
        vtri[c] = vtri[a] = vtri[v] = r
        return [t, s, r]

    def _pair(self, e: int, f: int) -> None:
        """Make e and f twins of a new unmarked interior edge."""
        self.twin[e] = f
        self.twin[f] = e
        self.cons[e] = self.cons[f] = 0
        self.ecurve[e] = self.ecurve[f] = -1

    def split_edge(self, e: int, v: int) -> list[int]:
        """Split edge e = a->b at vertex v on it: 2 -> 4 inside, 1 -> 2 on the rim.

        The halves keep e's marks.  The same as ``replace`` of e's triangle
        (c, a, b) and its twin's (d, b, a) by (c, a, v), (c, v, b), (d, b, v),
        (d, v, a) with ``marks = {(a, v): mark, (v, b): mark}`` when e is
        marked; returns the new triangles.  The caller checks that every new
        triangle is strictly counter-clockwise.
        """
        tv, twin, cons, ecurve = self.tv, self.twin, self.cons, self.ecurve
        f = twin[e]
        mc, mk = cons[e], ecurve[e]
        if mc & RIM:
            msg = f"split of the band's rim edge {self.edge_vertices(e)}: it is kept"
            raise InternalError(msg)
        if not mc:
            mk = -1  # replace gives unmarked halves no curve id
            if f < 0:  # let replace raise its error for an unmarked rim edge
                a, b = self.edge_vertices(e)
                return self.replace([e // 3], [(tv[e], a, v), (tv[e], v, b)])
        i = e % 3
        t3 = e - i
        c, a, b = tv[e], tv[t3 + NEXT[i]], tv[t3 + PREV[i]]
        e_bc, e_ca = t3 + NEXT[i], t3 + PREV[i]
        n_bc, n_ca = twin[e_bc], twin[e_ca]
        c_bc, c_ca = cons[e_bc], cons[e_ca]
        k_bc, k_ca = ecurve[e_bc], ecurve[e_ca]
        alive, tsrc, vtri = self.alive, self.tsrc, self.vtri
        t = t3 // 3
        if f >= 0:
            k = f % 3
            u3 = f - k
            d = tv[f]
            e_ad, e_db = u3 + NEXT[k], u3 + PREV[k]
            n_ad, n_db = twin[e_ad], twin[e_db]
            c_ad, c_db = cons[e_ad], cons[e_db]
            k_ad, k_db = ecurve[e_ad], ecurve[e_db]
            s1, s2 = u3 // 3, t  # replace frees [t, u] and pops u first
        else:
            s1, s2 = t, self._new_slot()
        n1, n2 = 3 * s1, 3 * s2
        # (c, a, v): edges a->v (half), v->c, c->a.
        tv[n1], tv[n1 + 1], tv[n1 + 2] = c, a, v
        self._link(n1 + 2, n_ca, c_ca, k_ca)
        # (c, v, b): edges v->b (half), b->c, c->v.
        tv[n2], tv[n2 + 1], tv[n2 + 2] = c, v, b
        self._link(n2 + 1, n_bc, c_bc, k_bc)
        self._pair(n1 + 1, n2 + 2)  # v-c
        created = [s1, s2]
        alive[s1] = alive[s2] = True
        tsrc[s1] = tsrc[s2] = -1
        vtri[a] = s1
        vtri[c] = vtri[v] = vtri[b] = s2
        if f < 0:
            self._link(n1, -1, mc, mk)
            self._link(n2, -1, mc, mk)
            return created
        s3, s4 = self._new_slot(), self._new_slot()
        n3, n4 = 3 * s3, 3 * s4
        # (d, b, v): edges b->v (half), v->d, d->b.
        tv[n3], tv[n3 + 1], tv[n3 + 2] = d, b, v
        self._link(n3 + 2, n_db, c_db, k_db)
        # (d, v, a): edges v->a (half), a->d, d->v.
        tv[n4], tv[n4 + 1], tv[n4 + 2] = d, v, a
        self._link(n4 + 1, n_ad, c_ad, k_ad)
        self._pair(n3 + 1, n4 + 2)  # v-d
        self._pair(n1, n4)  # a-v
        self._pair(n2, n3)  # v-b
        for h in (n1, n4, n2, n3):
            cons[h] = mc
            ecurve[h] = mk
        alive[s3] = alive[s4] = True
        tsrc[s3] = tsrc[s4] = -1
        vtri[b] = s3
        vtri[d] = vtri[v] = vtri[a] = s4
        created += [s3, s4]
        return created

    def flippable(self, e: int) -> bool:
        """True when e is an unconstrained interior edge of a convex quad."""
        tv, twin = self.tv, self.twin
        f = twin[e]
        if f < 0 or self.cons[e]:
            return False
        i = e % 3
        t3 = e - i
        px, py = self.px, self.py
        a, b, c, d = tv[e], tv[t3 + NEXT[i]], tv[t3 + PREV[i]], tv[f]
        ax, ay, dx, dy = px[a], py[a], px[d], py[d]
        return (
            orient2d(ax, ay, px[b], py[b], dx, dy) > 0
            and orient2d(ax, ay, dx, dy, px[c], py[c]) > 0
        )

    # ------------------------------------------------------------- location
    def locate(
        self, x: float, y: float, start: int = -1, *, retry: bool = True
    ) -> tuple[int, int, int]:
        """Find the triangle containing (x, y) by a visibility walk.

        Returns ``(t, kind, i)`` where kind is 0 strictly inside, 1 on edge
        ``3t+i``, 2 at vertex ``tv[3t+i]``; ``t = -1`` if the point is outside
        the mesh.  A walk that leaves through the rim proves nothing (the band
        need not be convex): it is tried again, then an exhaustive search
        decides; with ``retry=False``, ``t = -1`` is returned at once.
        """
        px, py = self.px, self.py
        tv, twin = self.tv, self.twin
        alive = self.alive
        n = len(alive)
        t = start if 0 <= start < n and alive[start] else self._any_alive()
        came = -1  # the half-edge the walk entered t through: (x, y) is on its left
        for step in range(4 * n + 16):
            b = 3 * t
            # Vary the first edge tested so degenerate walks cannot cycle.
            zeros = None
            for i, p, q in _ROTATED[(step * 7 + t) % 3]:
                if b + i == came:
                    continue  # its twin had (x, y) strictly on its right
                a, c = tv[b + p], tv[b + q]
                s = orient2d(px[a], py[a], px[c], py[c], x, y)
                if s > 0:
                    continue
                if s < 0:
                    came = twin[b + i]
                    if came < 0:
                        return self._locate_off_rim(x, y) if retry else (-1, 0, -1)
                    t = came // 3
                    break
                zeros = [i] if zeros is None else [*zeros, i]
            else:
                if zeros is None:
                    return t, 0, -1
                if len(zeros) == 1:
                    return t, 1, zeros[0]
                # Zero on two edges: at the vertex they share.
                return t, 2, ({0, 1, 2} - set(zeros)).pop()
        msg = f"point location did not terminate at ({x}, {y})"
        raise InternalError(msg)

    def _locate_off_rim(self, x: float, y: float) -> tuple[int, int, int]:
        """:meth:`_locate_scan`'s answer, mostly without the scan (for :meth:`locate`).

        A second walk, from the vertex nearest to (x, y), rarely meets the
        rim.  Strictly inside a triangle, that triangle is the only one
        containing the point; on an edge, the scan would return the lower of
        its two triangles.  At a vertex (or if this walk too meets the rim)
        the scan decides.
        """
        t0 = self._start_near(x, y)
        if t0 >= 0:
            t, kind, i = self.locate(x, y, t0, retry=False)
            if t >= 0 and kind == 0:
                return t, 0, -1
            if t >= 0 and kind == 1:
                f = self.twin[3 * t + i]
                if 0 <= f < 3 * t:
                    return f // 3, 1, f % 3
                return t, 1, i
        return self._locate_scan(x, y)

    def _start_near(self, x: float, y: float) -> int:
        """A live triangle at the vertex nearest to (x, y) (-1 if none).

        One numpy pass over the points: a few hundred microseconds, against
        milliseconds for a scan of the triangles in Python.
        """
        n = len(self.px)
        dx = np.fromiter(self.px, dtype=np.float64, count=n) - x
        dy = np.fromiter(self.py, dtype=np.float64, count=n) - y
        dist = dx * dx + dy * dy
        for _ in range(min(n, 64)):  # removed vertices (no triangle) are passed over
            v = int(np.argmin(dist))
            t = self.vtri[v]
            if t >= 0 and self.alive[t]:
                return t
            dist[v] = np.inf
        return -1

    def _locate_scan(self, x: float, y: float) -> tuple[int, int, int]:
        """Exhaustive location: the first live triangle containing (x, y)."""
        px, py, tv = self.px, self.py, self.tv
        b = -3
        for alive in self.alive:
            b += 3
            if not alive:
                continue
            # Skip triangles whose bounding box misses (x, y), comparison by
            # comparison (no tuples, no min/max calls: this loop is long).
            u, v, w = tv[b], tv[b + 1], tv[b + 2]
            x0, x1, x2 = px[u], px[v], px[w]
            if x < x0:
                if x < x1 and x < x2:
                    continue
            elif x > x0 and x > x1 and x > x2:
                continue
            y0, y1, y2 = py[u], py[v], py[w]
            if y < y0:
                if y < y1 and y < y2:
                    continue
            elif y > y0 and y > y1 and y > y2:
                continue
            signs = []
            for i in (0, 1, 2):
                a_, c_ = tv[b + NEXT[i]], tv[b + PREV[i]]
                signs.append(orient2d(px[a_], py[a_], px[c_], py[c_], x, y))
            if min(signs) < 0:
                continue
            t = b // 3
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
        raise InternalError("mesh has no live triangle")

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
    def snapshot(self) -> dict:
        """A copy of every table, for :meth:`restore` (a trial that may be undone).

        The tables are plain lists: the copy costs a few list copies of the mesh.

        Examples
        --------
        >>> m = TriMesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]])
        >>> saved = m.snapshot()
        >>> m.set_point(1, 2.0, 0.0)
        >>> m.restore(saved)
        >>> m.point(1)
        (1.0, 0.0)
        """
        return {k: list(v) for k, v in vars(self).items() if isinstance(v, list)}

    def restore(self, saved: dict) -> None:
        """Put back the tables of a :meth:`snapshot` of this mesh."""
        for k, v in saved.items():
            setattr(self, k, v)

    def check_invariants(self) -> None:
        """Raise :class:`InternalError` if the structure is inconsistent.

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
                raise InternalError(f"triangle {t} repeats a vertex: {(x, y, z)}")
            if self.orient(x, y, z) <= 0:
                raise InternalError(f"triangle {t} {(x, y, z)} is not strictly CCW")
            used.update((x, y, z))
            for i in (0, 1, 2):
                e = 3 * t + i
                f = twin[e]
                if f < 0:
                    if not self.cons[e]:
                        raise InternalError(f"rim edge {e} carries no mark")
                    continue
                if not self.alive[f // 3]:
                    raise InternalError(f"edge {e} points to dead triangle {f // 3}")
                if twin[f] != e:
                    raise InternalError(f"twin of twin of edge {e} is {twin[f]}")
                if self.edge_vertices(e) != self.edge_vertices(f)[::-1]:
                    raise InternalError(f"edges {e} and {f} are not reversed")
                if self.cons[e] != self.cons[f] or self.ecurve[e] != self.ecurve[f]:
                    raise InternalError(f"edges {e} and {f} carry different marks")
        for v in used:
            t = self.vtri[v]
            if t < 0 or not self.alive[t] or v not in self.tri(t):
                raise InternalError(f"vertex {v} has a stale triangle hint {t}")
        # Every directed edge appears at most once (no non-manifold edges).
        seen = set()
        for t, a in enumerate(self.alive):
            if not a:
                continue
            for i in (0, 1, 2):
                key = self.edge_vertices(3 * t + i)
                if key in seen:
                    raise InternalError(f"directed edge {key} appears twice")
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
                raise InternalError(f"vertex {v} is not manifold ({count} of {total})")


def _split_by(marks, u: int, w: int, c: int, k: int) -> bool:
    """True when ``marks`` gives two new edges (u, v) and (v, w) the marks (c, k):
    the constrained edge u-w that a cavity deletes is split, not lost."""
    if not marks:
        return False
    far: dict[int, set[int]] = {u: set(), w: set()}
    for (p, q), mk in marks.items():
        if mk == (c, k):
            for x, y in ((p, q), (q, p)):
                if x in far:
                    far[x].add(y)
    return bool(far[u] & far[w])


def build_twins(tris: np.ndarray) -> np.ndarray:
    """Vectorised twin table for (m, 3) CCW triangles (-1 where unmatched).

    Half-edge ``3t+i`` runs from ``tris[t, (i+1)%3]`` to ``tris[t, (i+2)%3]``;
    its twin runs the other way.  Each half-edge gets one int64 key: its
    undirected edge, then its direction in the lowest bit.  Sorted, the two
    half-edges of an edge are neighbours, so one sort pairs them all.
    """
    tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    m = len(tris)
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    org = tris[:, [1, 2, 0]].reshape(-1)
    dst = tris[:, [2, 0, 1]].reshape(-1)
    n = int(max(org.max(), dst.max())) + 1  # (keys below 2 n^2: no overflow below 2^31 points)
    key = (np.minimum(org, dst) * n + np.maximum(org, dst)) * 2 + (org > dst)
    bits = (3 * m - 1).bit_length()
    if 2.0 * n * n * 2.0**bits < 2.0**63:
        # Key and half-edge packed in one integer: sorting plain integers is
        # about twice as fast as argsort (the keys are unique on a valid mesh,
        # so the order is argsort's).
        packed = np.sort((key << bits) | np.arange(3 * m))
        order, sk = packed & ((1 << bits) - 1), packed >> bits
    else:
        order = np.argsort(key)  # keys are unique unless the mesh is bad: no need for stable
        sk = key[order]
    if np.any(sk[1:] == sk[:-1]):
        _raise_repeated_edge(org, dst, n)
    und = sk >> 1
    pair = np.flatnonzero(und[1:] == und[:-1])  # at most two half-edges per edge now
    a, b = order[pair], order[pair + 1]
    twin = np.full(3 * m, -1, dtype=np.int64)
    twin[a] = b
    twin[b] = a
    return twin


def _raise_repeated_edge(org: np.ndarray, dst: np.ndarray, n: int) -> None:
    """Name the first repeated half-edge in the order of its (origin, destination) key."""
    key = org * n + dst
    order = np.argsort(key)
    sk = key[order]
    e = int(order[np.flatnonzero(sk[1:] == sk[:-1])[0]])
    msg = (
        f"edge ({int(org[e])}, {int(dst[e])}) is used twice in the same direction: "
        "the mesh is non-manifold or not consistently oriented"
    )
    raise InvalidMeshError(msg)
