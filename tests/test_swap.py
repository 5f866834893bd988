"""Seeded Lawson flipping: fixes what it is given, respects walls, stays local."""

import copy
import random
from fractions import Fraction

import numpy as np
import triangle
from hypothesis import given, settings
from hypothesis import strategies as st

from pvcurveinsert.core.predicates import incircle, orient2d
from pvcurveinsert.core.swap import (
    SwapResult,
    _seed_stack,
    _should_flip,
    delaunay_swap,
    is_locally_delaunay,
    modified_triangles,
)
from pvcurveinsert.core.trimesh import CURVE, NEXT, PREV, TriMesh


def delaunay_mesh(n, seed, curve_edges=0):
    """Delaunay mesh of n random points in the unit square (+ its corners)."""
    rng = np.random.default_rng(seed)
    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], rng.random((n, 2))])
    out = triangle.triangulate({"vertices": pts}, "")
    m = TriMesh(out["vertices"], out["triangles"])
    # Mark a random walk along interior edges as a curve.
    r = random.Random(seed)
    v = r.choice(range(4, len(out["vertices"])))
    for _ in range(curve_edges):
        w = r.choice(m.neighbors(v))
        e = m.edge_between(v, w)
        if m.twin[e] >= 0:
            m.mark_edge(e, CURVE, 0)
        v = w
    return m


def scramble(mesh, flips, seed, region=None):
    """Flip random flippable edges (optionally only inside a box) to break Delaunay."""
    r = random.Random(seed)
    done = 0
    for _ in range(50 * flips):
        if done == flips:
            break
        t = r.choice(mesh.alive_triangles())
        if region is not None:
            x = sum(mesh.px[v] for v in mesh.tri(t)) / 3
            y = sum(mesh.py[v] for v in mesh.tri(t)) / 3
            if not (region[0] <= x <= region[1] and region[2] <= y <= region[3]):
                continue
        e = 3 * t + r.randrange(3)
        if mesh.flippable(e):
            mesh.flip(e)
            done += 1
    return done


def test_flat_quad_is_flipped_and_result_is_reported():
    m = TriMesh([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], [[0, 1, 2], [0, 2, 3]])
    r = delaunay_swap(m, [0])
    assert isinstance(r, SwapResult)
    assert r.flips == 1 and not r.capped
    assert all(m.alive[t] for t in r.triangles) and len(r.triangles) == 2
    assert m.find_edge(1, 3) >= 0 or m.find_edge(3, 1) >= 0
    m.check_invariants()


def test_constrained_or_cocircular_edges_are_not_flipped():
    m = TriMesh([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], [[0, 1, 2], [0, 2, 3]], [[0, 2]])
    assert delaunay_swap(m, [0, 1]).flips == 0
    square = TriMesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    assert delaunay_swap(square, [0, 1]).flips == 0  # strict incircle: no flip
    square.check_invariants()


def test_dead_and_out_of_range_seeds_are_ignored():
    m = TriMesh([[0, 0], [2, -0.2], [4, 0], [2, 0.2]], [[0, 1, 2], [0, 2, 3]])
    m.alive[1] = False  # pretend slot 1 is dead: its edge is then never seeded
    assert delaunay_swap(m, [1, 7, -3]).flips == 0


def test_scrambled_mesh_becomes_locally_delaunay():
    m = delaunay_mesh(120, seed=1)
    assert scramble(m, 60, seed=2) == 60
    assert not is_locally_delaunay(m)
    r = delaunay_swap(m, m.alive_triangles())
    assert r.flips > 0 and not r.capped
    assert is_locally_delaunay(m)
    assert r.triangles == {t for t in r.triangles if m.alive[t]}
    m.check_invariants()


def test_only_the_seeded_region_changes():
    m = delaunay_mesh(200, seed=3)
    scramble(m, 5, seed=4, region=(0.05, 0.3, 0.05, 0.3))
    scramble(m, 5, seed=5, region=(0.7, 0.95, 0.7, 0.95))
    far = [t for t in m.alive_triangles() if min(m.px[v] for v in m.tri(t)) > 0.6]
    far_before = sorted(m.tri(t) for t in far)
    assert not is_locally_delaunay(m, far)
    near = [t for t in m.alive_triangles() if max(m.px[v] for v in m.tri(t)) < 0.4]
    r = delaunay_swap(m, near)
    assert r.flips > 0
    near_after = [t for t in m.alive_triangles() if max(m.px[v] for v in m.tri(t)) < 0.4]
    assert is_locally_delaunay(m, near_after)
    # The far defects were neither seeded nor reached.
    assert sorted(m.tri(t) for t in far if m.alive[t]) == far_before
    assert not is_locally_delaunay(m, far)
    m.check_invariants()


def test_flip_budget_is_respected():
    m = delaunay_mesh(80, seed=6)
    scramble(m, 40, seed=7)
    r = delaunay_swap(m, m.alive_triangles(), max_flips=3)
    assert r.flips == 3 and r.capped
    m.check_invariants()


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 30), st.integers(1, 40))
def test_curve_edges_survive_and_mesh_stays_valid(seed, n_curve, n_scramble):
    m = delaunay_mesh(40, seed, curve_edges=n_curve)
    curve = sorted(m.constrained_edges(CURVE))
    scramble(m, n_scramble, seed + 1)
    delaunay_swap(m, m.alive_triangles())
    m.check_invariants()
    assert sorted(m.constrained_edges(CURVE)) == curve
    assert is_locally_delaunay(m)


def _plain_swap(mesh, triangles):
    """Lawson's loop stated plainly (predicates called, flips checked): the
    reference the inlined loop of delaunay_swap must match flip for flip."""
    px, py, tv = mesh.px, mesh.py, mesh.tv
    seeds = [t for t in dict.fromkeys(triangles) if 0 <= t < mesh.n_triangles and mesh.alive[t]]
    stack = [
        (3 * t + i, tv[3 * t + NEXT[i]], tv[3 * t + PREV[i]])
        for t in reversed(seeds)
        for i in (2, 1, 0)
    ]
    flips, made = 0, set()
    while stack:
        e, a, b = stack.pop()
        if not mesh.alive[e // 3] or mesh.edge_vertices(e) != (a, b):
            continue
        f = mesh.twin[e]
        if mesh.cons[e] or f < 0:
            continue
        c, d = tv[e], tv[f]
        xy = [(px[v], py[v]) for v in (c, a, b, d)]
        if incircle(*xy[0], *xy[1], *xy[2], *xy[3]) <= 0:
            continue
        if orient2d(*xy[0], *xy[1], *xy[3]) <= 0 or orient2d(*xy[0], *xy[3], *xy[2]) <= 0:
            continue
        t, u = e // 3, f // 3
        d1, d2 = mesh.flip(e)
        flips += 1
        made -= {t, u}
        for h in (d1, d2):
            s = h // 3
            made.add(s)
            for i in (0, 1, 2):
                if 3 * s + i != h:
                    stack.append((3 * s + i, *mesh.edge_vertices(3 * s + i)))
    return flips, made


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.booleans(), st.integers(5, 60))
def test_inlined_loop_matches_plain_lawson(seed, snapped, n_scramble):
    """Same flips, same slots, same marks: also on snapped points, where many
    quads are exactly cocircular and the exact incircle decides."""
    rng = np.random.default_rng(seed)
    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], rng.random((60, 2))])
    if snapped:
        pts = np.unique(np.round(pts * 7) / 7, axis=0)
    out = triangle.triangulate({"vertices": pts}, "")
    m = TriMesh(out["vertices"], out["triangles"])
    scramble(m, n_scramble, seed)
    seeds = random.Random(seed).sample(m.alive_triangles(), len(m.alive_triangles()) // 2)
    ref = copy.deepcopy(m)
    want = _plain_swap(ref, seeds)
    r = delaunay_swap(m, seeds)
    assert (r.flips, r.triangles) == want
    for name in ("tv", "twin", "cons", "ecurve", "alive", "tsrc", "vtri", "free"):
        assert getattr(m, name) == getattr(ref, name), name


def _walled_mesh(seed, snapped, n_curve, n_scramble):
    """A scrambled Delaunay mesh with a random walk of interior edges marked
    as a curve; on snapped points many quads are exactly cocircular."""
    rng = np.random.default_rng(seed)
    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], rng.random((70, 2))])
    if snapped:
        pts = np.unique(np.round(pts * 7) / 7, axis=0)
    out = triangle.triangulate({"vertices": pts}, "")
    m = TriMesh(out["vertices"], out["triangles"])
    r = random.Random(seed)
    v = r.randrange(m.n_points)
    for _ in range(n_curve):
        w = r.choice(m.neighbors(v))
        e = m.edge_between(v, w)
        if m.twin[e] >= 0:
            m.mark_edge(e, CURVE, 3)
        v = w
    scramble(m, n_scramble, seed)
    return m


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.booleans(), st.integers(0, 25), st.integers(5, 60))
def test_swap_matches_plain_lawson_with_walls_and_array_seeds(seed, snapped, n_curve, n_scramble):
    """The seed edges dropped before the loop (first test says no), the acute
    shortcut and the written-out flip change nothing: same flips, same slots,
    same marks, also with curve edges and with seeds given as a numpy array
    (repeated, unsorted, dead and out-of-range ids ignored)."""
    m = _walled_mesh(seed, snapped, n_curve, n_scramble)
    r = random.Random(seed)
    live = m.alive_triangles()
    seeds = r.sample(live, len(live) // 2)
    seeds += r.sample(seeds, len(seeds) // 4) + [-1, m.n_triangles + 5]
    ref = copy.deepcopy(m)
    want = _plain_swap(ref, seeds)
    got = delaunay_swap(m, np.array(seeds))
    assert (got.flips, got.triangles) == want
    for name in ("tv", "twin", "cons", "ecurve", "alive", "tsrc", "vtri", "free"):
        assert getattr(m, name) == getattr(ref, name), name


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.booleans(), st.integers(0, 25), st.integers(0, 60))
def test_seed_stack_is_the_plain_seed_entries_that_would_flip(seed, snapped, n_curve, n_scramble):
    """_seed_stack's numpy pass: exactly the entries the plain loop pushes for
    the seeds (no walls, an edge between two seeds once, from the earlier
    one), in its order, that the loop's first test would flip."""
    m = _walled_mesh(seed, snapped, n_curve, n_scramble)
    seeds = random.Random(seed).sample(m.alive_triangles(), m.n_alive * 2 // 3)
    rank = {t: k for k, t in enumerate(seeds)}
    want = []
    for k in range(len(seeds) - 1, -1, -1):
        for e in (3 * seeds[k] + 2, 3 * seeds[k] + 1, 3 * seeds[k]):
            f = m.twin[e]
            if f < 0 or m.cons[e] or rank.get(f // 3, len(seeds)) <= k:
                continue
            p, q = m.edge_vertices(e)
            if _should_flip(m, m.tv[e], p, q, m.tv[f]):
                want.append((e, p, q))
    assert _seed_stack(m, np.array(seeds, dtype=np.int64)) == want


def test_modified_triangles_matches_the_plain_scan():
    assert modified_triangles(delaunay_mesh(20, seed=1)).tolist() == []
    m = _walled_mesh(5, False, 10, 40)  # the scrambling flips made triangles
    m.alive[m.tsrc.index(-1)] = False  # a dead slot is left out
    want = [t for t, a in enumerate(m.alive) if a and m.tsrc[t] < 0]
    assert modified_triangles(m).tolist() == want and 10 < len(want) < m.n_alive


def test_acute_apexes_put_the_far_vertex_outside():
    """The geometry behind swap's quick "no": when the angles at both apexes
    of an edge are acute (exact dot products), the far vertex is strictly
    outside the circle; on nearly cocircular quads with p-q nearly a
    diameter (both angles nearly right), at any scale."""
    rng = np.random.default_rng(17)
    acute = inside = 0
    for _ in range(3000):
        centre = rng.uniform(-1e3, 1e3, 2) * rng.choice([1e-3, 1.0, 1e3])
        t = rng.uniform(0, 2 * np.pi)
        ang = [t + np.pi + rng.uniform(0.1, 3.0), t, t + rng.uniform(0.1, 3.0), t + np.pi]
        ang[3] += rng.normal(0, 1e-9)
        rad = rng.uniform(0.1, 10.0) * (1 + rng.normal(0, 1e-9, 4))
        a, p, d, q = [
            tuple(centre + r * np.array([np.cos(u), np.sin(u)]))
            for r, u in zip(rad, ang, strict=True)
        ]
        # Triangles (a, p, q) and (d, q, p), both counter-clockwise.
        if orient2d(*a, *p, *q) <= 0 or orient2d(*d, *q, *p) <= 0:
            continue
        dots = [
            (Fraction(u[0]) - Fraction(o[0])) * (Fraction(w[0]) - Fraction(o[0]))
            + (Fraction(u[1]) - Fraction(o[1])) * (Fraction(w[1]) - Fraction(o[1]))
            for o, u, w in ((a, p, q), (d, p, q))
        ]
        if min(dots) > 0:
            acute += 1
            assert incircle(*a, *p, *q, *d) < 0
        inside += incircle(*a, *p, *q, *d) > 0
    assert acute > 300 and inside > 300


def test_inlined_test_decides_as_should_flip_on_nearly_right_angles():
    """Two triangles whose apex angles are both nearly right (the acute
    shortcut's edge, and nearly cocircular): delaunay_swap flips exactly
    when the plain _should_flip says so.  Thales circles on Pythagorean
    points make the angles exactly right; one-ulp nudges then decide."""
    rng = np.random.default_rng(23)
    quads = []
    for _ in range(1500):  # nearly right angles from rounding
        centre = rng.uniform(-1e3, 1e3, 2) * rng.choice([1e-3, 1.0, 1e3])
        t = rng.uniform(0, 2 * np.pi)
        ang = [t + np.pi + rng.uniform(0.1, 3.0), t, t + rng.uniform(0.1, 3.0), t + np.pi]
        ang[3] += rng.normal(0, 1e-9)
        rad = rng.uniform(0.1, 10.0) * (1 + rng.normal(0, 1e-9, 4))
        quads.append(
            [centre + r * np.array([np.cos(u), np.sin(u)]) for r, u in zip(rad, ang, strict=True)]
        )
    for _ in range(3000):  # exactly right angles, nudged by ulps (rounding decides)
        k = 2.0 ** int(rng.integers(-20, 20))
        off = rng.integers(-1000, 1000, 2) * k * (rng.random() < 0.3)
        a, p, d, q = (np.array(v) * k + off for v in ([3, 4], [-5, 0], [-4, -3], [5, 0]))
        for v in (a, d):
            for j in (0, 1):
                for _ in range(int(rng.integers(3))):
                    v[j] = np.nextafter(v[j], rng.choice([-np.inf, np.inf]))
        quads.append([a, p, d, q])
    flips = 0
    for pts in quads:
        m = TriMesh(pts, [[0, 1, 3], [2, 3, 1]])  # (a, p, q) and (d, q, p)
        if m.orient(0, 1, 3) <= 0 or m.orient(2, 3, 1) <= 0:
            continue
        want = _should_flip(m, 0, 1, 3, 2)
        assert delaunay_swap(m, [0, 1]).flips == want
        flips += want
    assert 500 < flips < 3500
