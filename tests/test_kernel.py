"""The constrained-edge rule of the mesh kernel (TriMesh), and kernel operations
checked by check_invariants after every single one.

A constrained edge (boundary, band rim, curve/interface with its curve id,
crack face) is never flipped, never deleted by a cavity, and never loses its
marks; a vertex on one, or a frozen or curve vertex, is never removed or
moved.  A stage that asks for any of these has a bug: InternalError.
"""

from __future__ import annotations

import copy
from collections import Counter

import meshes_small as ms
import numpy as np
import pytest

from pvcurveinsert.core.errors import InternalError
from pvcurveinsert.core.predicates import orient2d
from pvcurveinsert.core.recover import recover_chain
from pvcurveinsert.core.refine import refine
from pvcurveinsert.core.remove import _triangulate, remove_near_curve
from pvcurveinsert.core.smooth import smooth_vertices
from pvcurveinsert.core.swap import delaunay_swap
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    CRACK,
    CURVE,
    KEPT,
    RIM,
    V_CORNER,
    V_CURVE,
    V_FROZEN,
    V_REMOVED,
    TriMesh,
)

_OPS = ("flip", "split_triangle", "split_edge", "replace", "fill_cavity", "remove_vertex")
_OPS += ("set_point", "mark_edge", "set_walls")


class InvariantMesh(TriMesh):
    """A TriMesh that runs check_invariants after every kernel operation."""

    checks = 0
    ops: Counter = Counter()

    @classmethod
    def of(cls, mesh: TriMesh) -> InvariantMesh:
        out = copy.deepcopy(mesh)
        out.__class__ = cls
        return out


def _checked(name):
    def op(self, *args, **kwargs):
        result = getattr(TriMesh, name)(self, *args, **kwargs)
        self.check_invariants()
        InvariantMesh.checks += 1
        InvariantMesh.ops[name] += 1
        return result

    op.__name__ = name
    return op


for _name in _OPS:
    setattr(InvariantMesh, _name, _checked(_name))


# ------------------------------------------------------------------ queries
def test_constraint_kinds_are_distinct_bits():
    kinds = [BOUNDARY, RIM, CURVE, CRACK]
    assert len(set(kinds)) == 4 and all(k & (k - 1) == 0 for k in kinds)
    assert KEPT == RIM | CURVE | CRACK and not KEPT & BOUNDARY


def test_queries_say_what_the_operations_will_do():
    m = ms.grid(3)
    e = m.find_edge(5, 10)  # the diagonal of an interior square
    assert not m.is_constrained(e) and m.can_flip(e) and m.can_remove(5)
    m.mark_edge(e, CURVE, 7)
    assert m.is_constrained(e) and m.is_constrained(m.twin[e])
    assert not m.can_flip(e) and not m.can_flip(m.twin[e])
    assert not m.can_remove(5) and not m.can_remove(10)
    assert m.ecurve[e] == m.ecurve[m.twin[e]] == 7
    assert m.can_remove(6)
    rim = m.find_edge(0, 1)
    assert m.is_constrained(rim) and not m.can_flip(rim)  # the domain boundary


@pytest.mark.parametrize("flag", [V_FROZEN, V_CURVE, V_REMOVED])
def test_kept_vertices_are_not_removable(flag):
    m = ms.grid(3)
    assert m.can_remove(5)
    m.flag_vertex(5, flag)
    assert not m.can_remove(5)
    with pytest.raises(InternalError):
        m.remove_vertex(5, _triangulate)


# ------------------------------------------------------------------ refusals
@pytest.mark.parametrize("kind", [CURVE, RIM, CRACK, CURVE | BOUNDARY])
def test_flip_refuses_a_constrained_edge(kind):
    m = ms.grid(3)
    e = m.find_edge(5, 10)
    m.mark_edge(e, kind, 2)
    before = copy.deepcopy(m)
    for h in (e, m.twin[e]):
        with pytest.raises(InternalError, match="constrained"):
            m.flip(h)
        with pytest.raises(InternalError):
            m.flip(h, check=False)
    assert m.tv == before.tv and m.twin == before.twin and m.cons == before.cons
    m.check_invariants()


def test_flip_refuses_a_rim_edge():
    m = ms.grid(3)
    with pytest.raises(InternalError):
        m.flip(m.find_edge(0, 1))


@pytest.mark.parametrize("kind", [CURVE, RIM, CRACK])
def test_removal_refuses_a_vertex_on_a_constrained_edge(kind):
    m = ms.grid(3)
    m.mark_edge(m.find_edge(5, 6), kind, 1)
    state = copy.deepcopy(m)
    for v in (5, 6):
        assert not m.can_remove(v)
        with pytest.raises(InternalError, match="may not be removed"):
            m.remove_vertex(v, _triangulate)
        assert m.remove_vertex(v, _triangulate, strict=False) is None
    assert m.tv == state.tv and m.vflag == state.vflag
    # The stage asks first, and leaves them.
    assert remove_near_curve(m, [5, 6, 9], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]) == [9]
    m.check_invariants()
    assert m.cons[m.find_edge(5, 6)] & kind


def test_removal_refuses_a_boundary_vertex_next_to_a_kept_boundary_edge():
    m = ms.grid(3)
    assert m.can_remove(1)  # on the straight bottom run
    m.mark_edge(m.find_edge(0, 1), CURVE, 0)  # an interface along the boundary
    assert not m.can_remove(1)
    with pytest.raises(InternalError):
        m.remove_vertex(1, _triangulate)


@pytest.mark.parametrize("kind", [CURVE, RIM, CRACK, BOUNDARY])
def test_cavity_fill_refuses_to_delete_a_constrained_edge(kind):
    m = ms.grid(3)
    e = m.find_edge(5, 10)
    m.mark_edge(e, kind, 0)
    # The square 5-6-10-9 re-cut along its other diagonal deletes 5-10.
    old = [e // 3, m.twin[e] // 3]
    state = copy.deepcopy(m)
    with pytest.raises(InternalError, match="delete the constrained edge"):
        m.replace(old, [(5, 6, 9), (6, 10, 9)])
    assert m.tv == state.tv and m.twin == state.twin and m.cons == state.cons
    # Without the mark the same fill is fine.
    m.cons[e] = m.cons[m.twin[e]] = 0
    m.ecurve[e] = m.ecurve[m.twin[e]] = -1
    m.replace(old, [(5, 6, 9), (6, 10, 9)])
    m.check_invariants()


def test_cavity_fill_refuses_to_drop_a_kept_rim_edge():
    # Vertex 1 sits on the straight bottom run 0-1-2; its star refilled with
    # the chord 0-2 merges the two boundary edges -- unless one is kept.
    tris, chord = [(0, 2, 6), (0, 6, 5)], {(0, 2): (BOUNDARY, -1)}
    m = ms.grid(3)
    m.replace(m.star(1), tris, chord)
    m.check_invariants()
    m = ms.grid(3)
    m.mark_edge(m.find_edge(0, 1), CRACK, 0)  # a crack face on the rim of the mesh
    state = copy.deepcopy(m)
    with pytest.raises(InternalError, match="constrained rim edge"):
        m.replace(m.star(1), tris, chord)
    assert m.tv == state.tv and m.alive == state.alive


def test_a_split_keeps_the_marks_and_curve_id_of_a_constrained_edge():
    m = ms.grid(3)
    e = m.find_edge(5, 10)
    m.mark_edge(e, CURVE, 4)
    v = m.add_point(1.5, 1.5)
    m.split_edge(e, v)
    m.check_invariants()
    for a, b in ((5, v), (v, 10)):
        h = m.find_edge(a, b)
        assert m.cons[h] == m.cons[m.twin[h]] == CURVE
        assert m.ecurve[h] == m.ecurve[m.twin[h]] == 4


def test_a_rim_edge_of_the_band_is_never_split():
    m = ms.grid(3)
    e = m.find_edge(1, 2)
    m.mark_edge(e, RIM)
    v = m.add_point(1.5, 0.0)
    with pytest.raises(InternalError, match="rim"):
        m.split_edge(e, v)


@pytest.mark.parametrize("flag", [V_FROZEN, V_CURVE, V_REMOVED, V_CORNER])
def test_pinned_vertices_are_never_moved(flag):
    m = ms.grid(3)
    m.set_point(5, 1.1, 1.05)
    m.flag_vertex(5, flag)
    with pytest.raises(InternalError, match="pinned"):
        m.set_point(5, 1.0, 1.0)
    assert m.point(5) == (1.1, 1.05)


def test_set_walls_must_fit_the_mesh():
    m = ms.grid(3)
    with pytest.raises(InternalError):
        m.set_walls(m.cons[:-1], list(m.vflag))
    m.set_walls(list(m.cons), list(m.vflag))
    m.check_invariants()


# --------------------------------------------- every kernel op, then checked
def _random_ops(m: InvariantMesh, rng, steps: int) -> set[str]:
    """Random flips, splits and removals through the kernel; their kinds."""
    done = set()
    for _ in range(steps):
        live = m.alive_triangles()
        t = int(rng.choice(live))
        kind = int(rng.integers(4))
        if kind == 0:
            e = 3 * t + int(rng.integers(3))
            if m.can_flip(e):
                m.flip(e)
                done.add("flip")
        elif kind == 1:
            a, b, c = m.tri(t)
            w = rng.dirichlet([1, 1, 1])
            x = w[0] * m.px[a] + w[1] * m.px[b] + w[2] * m.px[c]
            y = w[0] * m.py[a] + w[1] * m.py[b] + w[2] * m.py[c]
            if min(_signs(m, t, x, y)) > 0:  # strictly inside
                m.split_triangle(t, m.add_point(x, y))
                done.add("split_triangle")
        elif kind == 2:
            e = 3 * t + int(rng.integers(3))
            if m.cons[e] & RIM:
                continue
            a, b = m.edge_vertices(e)
            x, y = (m.px[a] + m.px[b]) / 2, (m.py[a] + m.py[b]) / 2
            v = m.add_point(x, y)
            if _split_ok(m, e, v):
                m.split_edge(e, v)
                done.add("split_edge")
        else:
            v = int(m.tv[3 * t + int(rng.integers(3))])
            if m.remove_vertex(v, _triangulate, strict=False) is not None:
                done.add("remove_vertex")
    return done


def _signs(m, t, x, y):
    a, b, c = m.tri(t)
    return [orient2d(m.px[u], m.py[u], m.px[w], m.py[w], x, y) for u, w in ((a, b), (b, c), (c, a))]


def _split_ok(m, e, v) -> bool:
    a, b = m.edge_vertices(e)
    apexes = [(m.tv[e], a, b)] + ([(m.tv[m.twin[e]], b, a)] if m.twin[e] >= 0 else [])
    return all(m.orient(p, u, v) > 0 and m.orient(p, v, w) > 0 for p, u, w in apexes)


@pytest.mark.parametrize("seed", range(6))
def test_random_kernel_operations_keep_the_invariants_and_the_walls(seed):
    rng = np.random.default_rng(seed)
    pts = np.vstack([rng.random((40, 2)), [[0, 0], [1, 0], [1, 1], [0, 1]]])
    m = InvariantMesh.of(ms.delaunay(pts))
    walls = {}
    for e in rng.choice(len(m.tv), 12, replace=False).tolist():
        kind = [CURVE, CRACK, RIM][e % 3] if m.twin[e] >= 0 else CURVE
        m.mark_edge(e, kind, int(rng.integers(5)))
    for e in range(len(m.tv)):
        if m.cons[e] & KEPT:
            walls[m.edge_vertices(e)] = (m.cons[e], m.ecurve[e])
    start, n_old = InvariantMesh.checks, m.n_points
    done = _random_ops(m, rng, 150)
    assert InvariantMesh.checks - start >= len(done) > 0
    assert {"flip", "split_triangle", "remove_vertex"} <= done
    # Every kept edge is still there, or split into a chain with its marks.
    for (a, b), mark in walls.items():
        _assert_chain(m, a, b, mark, n_old)


def _assert_chain(m: TriMesh, a: int, b: int, mark, n_old: int) -> None:
    """a-b is an edge carrying ``mark``, or a path of such edges through new
    vertices only (it was split)."""
    seen, todo = {a}, [a]
    while todo:
        cur = todo.pop()
        for w in m.neighbors(cur):
            h = m.edge_between(cur, w)
            if (m.cons[h], m.ecurve[h]) != mark or w in seen:
                continue
            if w == b:
                return
            if w >= n_old:
                seen.add(w)
                todo.append(w)
    raise AssertionError(f"kept edge ({a}, {b}) is lost")


def test_the_stages_on_a_checked_mesh():
    """Insertion-like splits, recovery, swapping, smoothing, removal and
    refinement, each kernel call followed by check_invariants."""
    m = InvariantMesh.of(ms.grid(6))
    ms.shake_interior(m, 3, 0.08)
    start = InvariantMesh.checks
    removed = remove_near_curve(m, range(m.n_points), [0.0] * m.n_points, [0.0] * m.n_points)
    assert removed == []
    chain = [m.add_point(0.55, 3.1), m.add_point(5.4, 2.7)]
    for v in chain:
        t, kind, _ = m.locate(*m.point(v))
        assert kind == 0
        m.split_triangle(t, v)
    full = recover_chain(m, chain, curve_id=3)
    assert all(m.ecurve[m.edge_between(u, w)] == 3 for u, w in zip(full, full[1:], strict=False))
    delaunay_swap(m, m.alive_triangles())
    smooth_vertices(m, range(m.n_points))
    refine(m, m.alive_triangles(), min_angle=20.0)
    near = [v for v in range(m.n_points) if not m.vflag[v] & V_REMOVED]
    remove_near_curve(m, near, [abs(m.py[v] - 1.0) for v in near], [0.3] * len(near))
    assert InvariantMesh.checks - start > 10
    for u, w in zip(full, full[1:], strict=False):  # the curve survived everything
        h = m.edge_between(u, w)
        assert h >= 0 and m.cons[h] & CURVE and m.ecurve[h] == 3


def test_a_kernel_misuse_is_an_internal_error_not_a_caller_error():
    m = ms.grid(3)
    p = m.add_point(0.5, 0.0)
    with pytest.raises(InternalError, match="no neighbour and no marks"):
        m.replace([m.find_edge(0, 1) // 3], [(5, 0, p), (5, p, 1)])


@pytest.mark.parametrize("curve", ["cubic", "circle"])
def test_whole_insertions_check_the_invariants_after_every_kernel_call(monkeypatch, curve):
    """pipeline.run with the band held in an InvariantMesh: every flip, split,
    cavity fill, removal, move and mark of a real insertion is checked."""
    from shapes import EXAMPLE1_CUBIC, circle, square_mesh

    from pvcurveinsert.core import band, pipeline

    monkeypatch.setattr(band, "TriMesh", InvariantMesh)
    points, tris = square_mesh("qa0.004")
    control = EXAMPLE1_CUBIC if curve == "cubic" else circle(radius=0.25, n=12)
    InvariantMesh.ops.clear()
    pipeline.run(points, tris, [control])
    assert {"split_triangle", "flip", "mark_edge", "remove_vertex"} <= set(InvariantMesh.ops)
    assert sum(InvariantMesh.ops.values()) > 50
