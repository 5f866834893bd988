"""The half-edge structure: construction, queries, replace and flip."""

import copy
import random

import numpy as np
import pytest
import triangle
from kernel_reference import plain_twins as _plain_twins
from kernel_reference import reference_locate as _reference_locate
from kernel_reference import reference_scan as _reference_scan
from kernel_reference import reference_star as _reference_star

from pvcurveinsert.core.errors import CurveInsertError, InternalError
from pvcurveinsert.core.remove import _star_polygon, ear_clip
from pvcurveinsert.core.trimesh import BOUNDARY, CURVE, NEXT, PREV, TriMesh, build_twins

#  3 ----- 2
#  | \  1  |
#  |  \    |
#  | 0  \  |
#  0 ----- 1      two triangles sharing the diagonal 0-2
SQUARE = ([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])

# A 3 x 3 grid of points (0..8), each square cut by its rising diagonal.
#  6 - 7 - 8
#  | / | / |
#  3 - 4 - 5
#  | / | / |
#  0 - 1 - 2
GRID_PTS = [[x, y] for y in range(3) for x in range(3)]
GRID_TRIS = [
    [0, 1, 4],
    [0, 4, 3],
    [1, 2, 5],
    [1, 5, 4],
    [3, 4, 7],
    [3, 7, 6],
    [4, 5, 8],
    [4, 8, 7],
]


def test_build_twins_matches_shared_edges():
    twin = build_twins(np.array(SQUARE[1]))
    # Edge 0 of triangle 0 is 1->2 (boundary); edge 1 of triangle 0 is 2->0,
    # edge 2 of triangle 1 is 0->2.
    assert twin[1] == 5 and twin[5] == 1
    assert (twin[[0, 2, 3, 4]] == -1).all()


def test_build_twins_refuses_duplicated_directed_edge():
    with pytest.raises(CurveInsertError, match="used twice"):
        build_twins(np.array([[0, 1, 2], [0, 1, 3]]))
    # Of several, the first in (origin, destination) order is named.
    with pytest.raises(CurveInsertError, match=r"edge \(0, 1\) is used twice"):
        build_twins(np.array([[5, 6, 7], [5, 6, 8], [0, 1, 2], [0, 1, 3]]))


@pytest.mark.parametrize("spread", [1, 300_001])  # packed keys / keys too large to pack
def test_build_twins_is_the_plain_table(spread):
    rng = np.random.default_rng(11)
    t = triangle.triangulate({"vertices": rng.uniform(size=(300, 2))}, "")["triangles"]
    ids = rng.permutation(t.max() + 1) * spread  # scattered vertex ids
    tris = ids[t]
    assert build_twins(tris).tolist() == _plain_twins(tris)
    assert build_twins(tris[:1]).tolist() == [-1, -1, -1]


def test_given_twin_table_builds_the_same_mesh():
    rng = np.random.default_rng(12)
    tri = triangle.triangulate({"vertices": rng.uniform(size=(200, 2))}, "")
    pts, tris = tri["vertices"], tri["triangles"]
    plain = TriMesh(pts, tris)
    given = TriMesh(pts, tris, twin=build_twins(tris))
    assert vars(given) == vars(plain)


def test_boundary_marks_and_invariants():
    m = TriMesh(*GRID_PTS and (GRID_PTS, GRID_TRIS))
    m.check_invariants()
    n_boundary = sum(1 for c in m.cons if c & BOUNDARY)
    assert n_boundary == 8


def test_star_of_interior_and_corner_vertex():
    m = TriMesh(GRID_PTS, GRID_TRIS)
    assert sorted(m.star(4)) == [0, 1, 3, 4, 6, 7]
    assert m.neighbors(4) == [1, 5, 8, 7, 3, 0] or sorted(m.neighbors(4)) == [0, 1, 3, 5, 7, 8]
    nb = m.neighbors(4)
    # counter-clockwise: angles increase
    ang = np.unwrap([np.arctan2(GRID_PTS[v][1] - 1, GRID_PTS[v][0] - 1) for v in nb])
    assert np.all(np.diff(ang) > 0)
    assert m.is_interior_vertex(4) and not m.is_interior_vertex(0)
    assert m.neighbors(0) == [1, 4, 3]


def test_find_edge_and_locate():
    m = TriMesh(GRID_PTS, GRID_TRIS)
    e = m.find_edge(0, 4)
    assert m.edge_vertices(e) == (0, 4)
    assert m.find_edge(0, 8) == -1
    t, kind, i = m.locate(1.7, 0.2)
    assert kind == 0 and m.tri(t) == (1, 2, 5)
    t, kind, i = m.locate(0.5, 0.5)  # on the diagonal 0-4
    assert kind == 1 and set(m.edge_vertices(3 * t + i)) == {0, 4}
    t, kind, i = m.locate(1.0, 1.0)
    assert kind == 2 and m.tv[3 * t + i] == 4
    assert m.locate(3.0, 0.5)[0] == -1


def test_flip_and_replace_keep_invariants_and_marks():
    m = TriMesh(GRID_PTS, GRID_TRIS)
    e = m.find_edge(4, 8)
    m.mark_edge(m.find_edge(4, 5), CURVE, 3)
    d1, d2 = m.flip(e)
    m.check_invariants()
    assert {m.edge_vertices(d1), m.edge_vertices(d2)} == {(5, 7), (7, 5)}
    e45 = m.find_edge(4, 5)
    assert m.cons[e45] & CURVE and m.ecurve[e45] == 3
    with pytest.raises(InternalError):
        m.flip(e45)  # constrained


def test_flip_refuses_non_convex_quad():
    pts = [[0, 0], [2, 0], [1, 0.2], [1, 3]]
    #   the quad 0-1-3 / 0-2-1 ... reflex at 2
    m = TriMesh(pts, [[0, 2, 3], [2, 1, 3], [0, 1, 2]])
    m.check_invariants()
    e = m.find_edge(2, 3)
    assert not m.flippable(e)
    with pytest.raises(InternalError, match="invert"):
        m.flip(e)


def test_replace_split_triangle_in_three():
    m = TriMesh(*SQUARE)
    p = m.add_point(0.7, 0.2)
    a, b, c = m.tri(0)
    new = m.replace([0], [(a, b, p), (b, c, p), (c, a, p)])
    m.check_invariants()
    assert len(new) == 3 and m.n_alive == 4
    assert sorted(m.neighbors(p)) == [0, 1, 2]


def test_replace_split_boundary_edge_needs_marks():
    m = TriMesh(*SQUARE)
    p = m.add_point(0.5, 0.0)
    with pytest.raises(InternalError, match="no neighbour and no marks"):
        m.replace([0], [(0, p, 2), (p, 1, 2)])


def test_replace_split_boundary_edge_with_marks():
    m = TriMesh(*SQUARE)
    p = m.add_point(0.5, 0.0)
    marks = {(0, p): (BOUNDARY, -1), (p, 1): (BOUNDARY, -1)}
    m.replace([0], [(0, p, 2), (p, 1, 2)], marks)
    m.check_invariants()
    assert m.n_alive == 3


def test_check_invariants_detects_corruption():
    m = TriMesh(*SQUARE)
    m.twin[1] = 4
    with pytest.raises(InternalError):
        m.check_invariants()
    m = TriMesh(*SQUARE)
    m.px[1], m.px[3] = m.px[3], m.px[1]
    m.py[1], m.py[3] = m.py[3], m.py[1]
    with pytest.raises(InternalError, match="CCW"):
        m.check_invariants()


# ---------------------------------------------------------------- fast paths
# flip, split_triangle, split_edge and fill_cavity promise exactly the
# bookkeeping of the general replace (slots, twins, marks, hints, free list);
# the queries star, find_edge, neighbors and locate promise the answers of the
# plain walks.  Each test compares both on random meshes, some with exactly
# cocircular and collinear points (a snapped grid), some with free slots.


def _random_mesh(seed: int, snapped: bool = False, notch: bool = False, marked: int = 6) -> TriMesh:
    rng = np.random.default_rng(seed)
    pts = rng.random((40, 2))
    if snapped:  # many collinear and cocircular points: exact predicates matter
        pts = np.unique(np.round(pts * 6) / 6, axis=0)
    if notch:  # a non-convex outline: walks may leave the mesh
        outline = [[0, 0], [1, 0], [1, 1], [0.7, 1], [0.5, 0.4], [0.3, 1], [0, 1]]
        pts = pts[(np.abs(pts[:, 0] - 0.5) > 0.3) | (pts[:, 1] < 0.3)]
    else:
        outline = [[0, 0], [1, 0], [1, 1], [0, 1]]
    # No repeated vertices (Triangle crashes on them in PSLG mode).
    taken = {tuple(p) for p in outline}
    pts = np.array(outline + [p for p in pts.tolist() if tuple(p) not in taken], dtype=float)
    ring = [[k, (k + 1) % len(outline)] for k in range(len(outline))]
    out = triangle.triangulate({"vertices": pts, "segments": ring}, "p")
    tris = out["triangles"]
    m = TriMesh(out["vertices"], tris)
    r = random.Random(seed)
    # Marks on some edges (both twins), so moving marks is checked too.
    for e in r.sample(range(len(m.tv)), len(m.tv) // marked):
        m.mark_edge(e, CURVE, r.randrange(3))
    # Free slots, so the slot order of new triangles is checked too.
    for _ in range(3):
        m.free.append(m.n_triangles)
        m.tv.extend((-1, -1, -1))
        m.twin.extend((-1, -1, -1))
        m.cons.extend((0, 0, 0))
        m.ecurve.extend((-1, -1, -1))
        m.alive.append(False)
        m.tsrc.append(-1)
    m.check_invariants()
    return m


def _state(m: TriMesh):
    return (m.tv, m.twin, m.cons, m.ecurve, m.alive, m.tsrc, m.vtri, m.free, m.px, m.py)


def _copy(m: TriMesh) -> TriMesh:
    return copy.deepcopy(m)


@pytest.mark.parametrize("seed", range(12))
def test_flip_does_what_replace_does(seed):
    m = _random_mesh(seed, snapped=seed % 2 == 1)
    rng = np.random.default_rng(seed)
    done = 0
    for e in rng.permutation(len(m.tv)).tolist():
        if not m.alive[e // 3] or not m.flippable(e):
            continue
        ref = _copy(m)
        f = ref.twin[e]
        a, (b, c), d = ref.tv[e], ref.edge_vertices(e), ref.tv[f]
        t1, t2 = ref.replace([e // 3, f // 3], [(a, b, d), (a, d, c)])
        got = m.flip(e, check=done % 2 == 0)
        assert got == (3 * t1 + 1, 3 * t2 + 2)
        assert _state(m) == _state(ref)
        done += 1
        if done == 15:
            break
    assert done == 15
    m.check_invariants()


@pytest.mark.parametrize("seed", range(12))
def test_split_triangle_does_what_replace_does(seed):
    m = _random_mesh(seed, snapped=seed % 2 == 1)
    rng = np.random.default_rng(seed)
    for _ in range(10):
        t = int(rng.choice(m.alive_triangles()))
        a, b, c = m.tri(t)
        w = rng.dirichlet([1, 1, 1])  # a point inside t
        x = w[0] * m.px[a] + w[1] * m.px[b] + w[2] * m.px[c]
        y = w[0] * m.py[a] + w[1] * m.py[b] + w[2] * m.py[c]
        if min(w) < 0.05:
            continue
        ref = _copy(m)
        v = m.add_point(x, y)
        assert ref.add_point(x, y) == v
        want = ref.replace([t], [(a, b, v), (b, c, v), (c, a, v)])
        assert m.split_triangle(t, v) == want
        assert _state(m) == _state(ref)
    m.check_invariants()


@pytest.mark.parametrize("seed", range(12))
def test_split_edge_does_what_replace_does(seed):
    m = _random_mesh(seed, snapped=seed % 2 == 1)
    rng = np.random.default_rng(seed)
    kinds = set()
    order = rng.permutation(len(m.tv)).tolist()
    rims = [e for e in order if m.alive[e // 3] and m.twin[e] < 0][:6]
    for e in rims + order[:40]:
        if not m.alive[e // 3]:
            continue
        a, b = m.edge_vertices(e)
        s = 0.5 if seed % 2 else float(rng.uniform(0.2, 0.8))
        x = m.px[a] + s * (m.px[b] - m.px[a])
        y = m.py[a] + s * (m.py[b] - m.py[a])
        c, f = m.tv[e], m.twin[e]
        apexes = [(c, a, b)] + ([(m.tv[f], b, a)] if f >= 0 else [])
        ref = _copy(m)
        v = m.add_point(x, y)
        ref.add_point(x, y)
        # Only splits that keep every triangle strictly CCW are legal.
        if any(ref.orient(p, u, v) <= 0 or ref.orient(p, v, w) <= 0 for p, u, w in apexes):
            continue
        mark = (ref.cons[e], ref.ecurve[e])
        old, new = [e // 3], [(c, a, v), (c, v, b)]
        if f >= 0:
            old.append(f // 3)
            new += [(ref.tv[f], b, v), (ref.tv[f], v, a)]
        want = ref.replace(old, new, {(a, v): mark, (v, b): mark} if mark[0] else None)
        assert m.split_edge(e, v) == want
        assert _state(m) == _state(ref)
        kinds.add((f >= 0, mark[0] != 0))
    assert kinds == {(True, True), (True, False), (False, True)}  # every case was tried
    m.check_invariants()


def test_split_edge_refuses_unmarked_rim_edge_like_replace():
    m = TriMesh(*SQUARE)
    e = 0  # 1 -> 2, on the rim
    m.cons[e] = 0
    v = m.add_point(1.0, 0.5)
    with pytest.raises(InternalError, match="no neighbour and no marks"):
        m.split_edge(e, v)


@pytest.mark.parametrize("seed", range(8))
def test_fill_cavity_of_a_star_does_what_replace_does(seed):
    m = _random_mesh(seed, snapped=seed % 2 == 1, marked=40)
    rng = np.random.default_rng(seed)
    done = 0
    chords = 0
    for v in rng.permutation(m.n_points).tolist():
        if m.vtri[v] < 0:
            continue
        found = _star_polygon(m, v)
        if found is None:
            continue
        star, ring, chord, link = found
        tris = ear_clip(m, ring, v)
        marks = {(ring[-1], ring[0]): chord} if chord is not None else None
        ref = _copy(m)
        want = ref.replace(star, tris, marks)
        assert m.fill_cavity(star, link, tris, marks) == want  # the rim removal collects
        assert _state(m) == _state(ref)
        m.vtri[v] = ref.vtri[v] = -1
        done += 1
        chords += chord is not None
    assert done >= 10
    assert chords or seed % 2 == 0  # boundary vertices on straight runs: snapped meshes
    m.check_invariants()


@pytest.mark.parametrize("seed", range(6))
def test_star_neighbors_find_edge_match_plain_walks(seed):
    m = _random_mesh(seed, snapped=seed % 2 == 1)
    rng = np.random.default_rng(seed)
    edges = {m.edge_vertices(3 * t + i): 3 * t + i for t in m.alive_triangles() for i in range(3)}
    for v in range(m.n_points):
        if m.vtri[v] < 0:
            continue
        for _ in range(3):  # from different hints: the walk starts there
            star = m.star(v)
            assert star == _reference_star(m, v)
            fan = list(m.fan(v))
            assert all(m.edge_vertices(h)[1] == v for h in fan)  # previous -> v
            if m.is_interior_vertex(v):
                assert [h // 3 for h in fan] == star
            else:  # counter-clockwise from the hint, then clockwise from it
                k = star.index(m.vtri[v])
                assert [h // 3 for h in fan] == star[k:] + star[:k][::-1]
            nb = [m.tv[3 * t + NEXT[m.local_index(t, v)]] for t in star]
            last = m.tv[3 * star[-1] + PREV[m.local_index(star[-1], v)]]
            assert m.neighbors(v) == nb + ([last] if last != nb[0] else [])
            for w in range(m.n_points):
                assert m.find_edge(v, w) == edges.get((v, w), -1)
            m.vtri[v] = int(rng.choice(star))


@pytest.mark.parametrize("seed", range(6))
def test_locate_matches_plain_walk(seed):
    # A non-convex mesh (a notch cut out), so walks also leave it and scan.
    m = _random_mesh(seed, snapped=seed % 2 == 1, notch=True)
    rng = np.random.default_rng(seed)
    queries = [tuple(p) for p in rng.random((60, 2))]
    queries += [(m.px[v], m.py[v]) for v in range(0, m.n_points, 3)]  # at vertices
    for t in m.alive_triangles()[::4]:  # on edges (exact for axis-parallel ones)
        a, b = m.edge_vertices(3 * t)
        queries.append(((m.px[a] + m.px[b]) / 2, (m.py[a] + m.py[b]) / 2))
    kinds = set()
    live = m.alive_triangles()
    for k, (x, y) in enumerate(queries):
        start = live[k % len(live)]
        got = m.locate(x, y, start)
        assert got == _reference_locate(m, x, y, start)
        assert m._locate_scan(x, y) == _reference_scan(m, x, y)
        kinds.add(got[1] if got[0] >= 0 else -1)
    assert {0, 1, 2} <= kinds
