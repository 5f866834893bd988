"""The Region cell array: connected components across interfaces, ids kept across runs."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from shapes import EXAMPLE1_CUBIC, circle, square_mesh

from pvcurveinsert.core import pipeline
from pvcurveinsert.core.errors import InvalidMeshError
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.regions import (
    closes_no_loop,
    components,
    label_regions,
    mesh_components,
    previous_regions,
    scatter_min,
)


def reference_regions(tris, n_points, cut, previous=None):
    """Components of the cells across edges that are not cut (scipy), numbered by
    their smallest cell -- an independent computation of what Region means."""
    a = tris.reshape(-1)
    b = tris[:, [1, 2, 0]].reshape(-1)
    key = np.minimum(a, b) * n_points + np.maximum(a, b)
    cell = np.repeat(np.arange(len(tris)), 3)
    order = np.argsort(key, kind="stable")
    key, cell = key[order], cell[order]
    twin = np.flatnonzero(key[1:] == key[:-1])
    c1, c2, k = cell[twin], cell[twin + 1], key[twin]
    cut = np.asarray(cut).reshape(-1, 2)
    cut_keys = np.minimum(cut[:, 0], cut[:, 1]) * n_points + np.maximum(cut[:, 0], cut[:, 1])
    keep = ~np.isin(k, cut_keys)
    if previous is not None:
        keep &= previous[c1] == previous[c2]
    m = len(tris)
    graph = coo_matrix((np.ones(keep.sum()), (c1[keep], c2[keep])), shape=(m, m))
    _, label = connected_components(graph, directed=False)
    first = np.full(label.max() + 1, m)
    np.minimum.at(first, label, np.arange(m))
    rank = np.argsort(np.argsort(first))
    return rank[label]


def edges_of(tris):
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)


# ------------------------------------------------------------------ units


def test_scatter_min_takes_the_smallest_of_repeated_writes():
    t = np.full(4, 100)
    idx = np.array([1, 1, 1, 3, 3, 0])
    scatter_min(t, idx, np.array([7, 2, 9, 5, 4, 200]))
    assert t.tolist() == [100, 2, 100, 4]


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 60), st.lists(st.tuples(st.integers(0, 59), st.integers(0, 59))))
def test_components_match_scipy(n, pairs):
    pairs = [(a % n, b % n) for a, b in pairs]
    a = np.array([p[0] for p in pairs], dtype=np.int64)
    b = np.array([p[1] for p in pairs], dtype=np.int64)
    root = components(n, a, b)
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    # the same partition, and every root the smallest node of its component
    assert (label[root] == label).all()
    for c in np.unique(label):
        assert (root[label == c] == np.flatnonzero(label == c).min()).all()


def test_a_path_numbered_against_its_order_settles():
    # The worst case for plain hooking: a long path whose ids alternate ends.
    n = 20_001
    order = np.r_[np.arange(0, n, 2), np.arange(1, n, 2)[::-1]]
    root = components(n, order[:-1], order[1:])
    assert (root == 0).all()


def test_two_triangles_cut_and_uncut():
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    assert label_regions(tris, 4, np.array([[2, 0]])).tolist() == [0, 1]
    assert label_regions(tris, 4, np.zeros((0, 2), dtype=int)).tolist() == [0, 0]
    # a cut that is a boundary edge separates nothing
    assert label_regions(tris, 4, np.array([[0, 1]])).tolist() == [0, 0]


def test_cells_whose_corners_are_all_on_interfaces():
    # a fan around vertex 0, every edge through 0 cut except one: only that pair joins
    pts = 7
    tris = np.array([[0, k, k + 1] for k in range(1, pts - 1)] + [[0, pts - 1, 1]])
    cut = np.array([[0, k] for k in range(1, pts) if k != 3])
    got = label_regions(tris, pts, cut)
    want = reference_regions(tris, pts, cut)
    assert got.tolist() == want.tolist()
    assert len(np.unique(got)) == len(tris) - 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10_000), st.floats(0.0, 0.6), st.booleans())
def test_regions_match_an_independent_flood_fill(seed, fraction, with_previous):
    rng = np.random.default_rng(seed)
    pts, tris = square_mesh(f"qa{rng.uniform(0.003, 0.03):.4f}")
    edges = edges_of(tris)
    cut = edges[rng.random(len(edges)) < fraction]
    previous = rng.integers(0, 3, len(tris)) if with_previous else None
    got = label_regions(tris, len(pts), cut, previous=previous, xy=pts[:, :2])
    want = reference_regions(tris, len(pts), cut, previous)
    if previous is None:
        assert got.tolist() == want.tolist()
    else:  # the same partition (the numbering follows the previous ids)
        pairs = set(zip(got.tolist(), want.tolist(), strict=True))
        assert len(pairs) == len(np.unique(got)) == len(np.unique(want))
        for r in np.unique(got):  # each piece carries one previous id
            assert len(np.unique(previous[got == r])) == 1


def test_previous_ids_kept_and_the_largest_piece_keeps_a_split_id():
    pts, tris = square_mesh("qa0.005")
    xy = pts[:, :2]
    cent = xy[tris].mean(axis=1)
    previous = np.where(cent[:, 0] < 0.5, 7, 2)  # two ids, not numbered from 0
    # cut the region 7 (x < 0.5) along the cell borders at y = 0.8: a small top piece
    top = cent[:, 1] > 0.8
    # the edges between a top and a bottom cell of region 7
    a = tris.reshape(-1)
    b = tris[:, [1, 2, 0]].reshape(-1)
    key = np.minimum(a, b) * len(pts) + np.maximum(a, b)
    cell = np.repeat(np.arange(len(tris)), 3)
    o = np.argsort(key, kind="stable")
    key, cell = key[o], cell[o]
    tw = np.flatnonzero(key[1:] == key[:-1])
    c1, c2 = cell[tw], cell[tw + 1]
    sel = (top[c1] != top[c2]) & (previous[c1] == 7) & (previous[c2] == 7)
    k = key[tw[sel]]
    cut = np.column_stack([k // len(pts), k % len(pts)])
    got = label_regions(tris, len(pts), cut, previous=previous, xy=xy)
    assert (got[previous == 2] == 2).all()  # not split: keeps its id
    assert (got[(previous == 7) & ~top] == 7).all()  # the larger piece keeps 7
    assert (got[(previous == 7) & top] == 8).all()  # the smaller: max + 1
    # a given earlier maximum: new ids start above it
    got = label_regions(tris, len(pts), cut, previous=previous, xy=xy, previous_max=40)
    assert (got[(previous == 7) & top] == 41).all()


def test_previous_regions_validation():
    assert previous_regions(np.array([1, 2], dtype=np.uint8)).dtype == np.int64
    assert previous_regions(np.array([3.0, -1.0])).tolist() == [3, -1]
    with pytest.raises(InvalidMeshError, match="integer region ids.*such as 0.5"):
        previous_regions(np.array([1.0, 0.5]))
    with pytest.raises(InvalidMeshError, match="such as nan"):
        previous_regions(np.array([np.nan]))
    with pytest.raises(InvalidMeshError, match="shape \\(2, 2\\)"):
        previous_regions(np.zeros((2, 2), dtype=int))
    with pytest.raises(InvalidMeshError, match="<U1"):
        previous_regions(np.array(["a"]))


# ------------------------------------------------------------------ whole insertions


def _run(pts, tris, curves, previous=None, **options):
    cell_data = {} if previous is None else {"Region": previous}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pipeline.run(pts, tris, curves, Options(**options), cell_data=cell_data)


def _check_region_definition(res):
    """Region is the flood fill across the curve edges; CurveEdges lists them."""
    region = res.cell_data["Region"]
    assert region.dtype == np.int32 and len(region) == len(res.triangles)
    want = reference_regions(res.triangles, len(res.points), res.curve_edges, None)
    assert region.tolist() == want.tolist()
    table = res.field_data["CurveEdges"]
    assert table.shape[1] == 3
    got = {tuple(sorted(e)) for e in table[:, :2].tolist()}
    assert got == {tuple(sorted(e)) for e in res.curve_edges.tolist()}


def test_closed_circle_gives_two_regions(coarse_square):
    pts, tris = coarse_square
    res = _run(pts, tris, [circle(radius=0.25, n=24)])
    _check_region_definition(res)
    region = res.cell_data["Region"]
    assert sorted(np.unique(region).tolist()) == [0, 1]
    assert region[0] == 0  # numbered by the smallest cell of each region
    cent = res.points[res.triangles, :2].mean(axis=1)
    inside = np.hypot(cent[:, 0] - 0.5, cent[:, 1] - 0.5) < 0.25
    assert len(np.unique(region[inside])) == 1 and len(np.unique(region[~inside])) == 1
    assert region[inside][0] != region[~inside][0]


def test_boundary_to_boundary_line_gives_two_and_an_open_curve_one(coarse_square):
    pts, tris = coarse_square
    res = _run(pts, tris, [np.array([[0.0, 0.3], [1.0, 0.6]])], kind="polyline")
    _check_region_definition(res)
    assert len(np.unique(res.cell_data["Region"])) == 2
    res = _run(pts, tris, [EXAMPLE1_CUBIC * [0.5, 1] + [0.25, 0]])  # ends inside
    assert np.unique(res.cell_data["Region"]).tolist() == [0]


def test_sequential_lines_keep_ids_and_make_new_ones(coarse_square):
    pts, tris = coarse_square
    first = _run(pts, tris, [np.array([[0.0, 0.3], [1.0, 0.6]])], kind="polyline")
    r1 = first.cell_data["Region"]
    assert np.unique(r1).tolist() == [0, 1]
    line2 = np.array([[0.35, 0.0], [0.65, 1.0]])
    second = _run(first.points, first.triangles, [line2], previous=r1, kind="polyline")
    r2 = second.cell_data["Region"]
    assert set(np.unique(r2).tolist()) >= {0, 1}
    assert len(np.unique(r2)) in (3, 4)  # 4 unless the second erased part of the first
    assert set(np.unique(r2).tolist()) - {0, 1} <= {2, 3}
    # cells that stayed keep their id ...
    ocid = second.cell_data["OriginalCellId"]
    kept = ocid >= 0
    same = r2[kept] == r1[ocid[kept]]
    # ... except in the pieces cut off (new ids), never swapped to the other old id
    assert np.all(same | (r2[kept] >= 2))
    # the larger piece of each split region keeps the id
    area = _areas(second.points, second.triangles)
    for old in (0, 1):
        pieces = np.unique(r2[kept][r1[ocid[kept]] == old])
        sizes = {int(p): area[r2 == p].sum() for p in pieces}
        assert max(sizes, key=sizes.get) == old


def test_a_region_the_insertion_does_not_split_keeps_its_cells_and_id(coarse_square):
    pts, tris = coarse_square
    first = _run(pts, tris, [circle((0.3, 0.3), 0.15, 20)])
    r1 = first.cell_data["Region"]
    inside = r1[np.argmax(np.hypot(*(first.points[first.triangles, :2].mean(1) - 0.3).T) < 0.1)]
    second = _run(first.points, first.triangles, [circle((0.72, 0.72), 0.15, 20)], previous=r1)
    r2 = second.cell_data["Region"]
    ocid = second.cell_data["OriginalCellId"]
    was_inside = np.flatnonzero(r1 == inside)
    # every cell of the first circle is unchanged by the second: same id
    pos = np.flatnonzero(np.isin(ocid, was_inside))
    assert len(pos) == len(was_inside) and (r2[pos] == inside).all()
    assert len(np.unique(r2)) == 3 and r2.max() == 2


def test_a_float_region_array_of_integers_is_read_and_a_fractional_one_refused(coarse_square):
    pts, tris = coarse_square
    ok = _run(pts, tris, [circle(radius=0.2)], previous=np.full(len(tris), 5.0))
    assert np.unique(ok.cell_data["Region"]).tolist() == [5, 6]
    with pytest.raises(InvalidMeshError, match="'Region' must hold integer region ids"):
        _run(pts, tris, [circle(radius=0.2)], previous=np.full(len(tris), 0.5))


def test_region_carried_through_the_vtk_layer():
    import pyvista as pv

    import pvcurveinsert

    mesh = pv.Plane(i_resolution=12, j_resolution=12).triangulate()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = pvcurveinsert.insert_curve(mesh, circle((0.0, 0.0), 0.25, 24))
        assert np.unique(out.cell_data["Region"]).tolist() == [0, 1]
        again = pvcurveinsert.insert_curve(out, np.array([[-0.6, 0.05], [0.6, -0.05]]))
    assert np.unique(again.cell_data["Region"]).tolist() == [0, 1, 2, 3]


def _areas(points, tris):
    p = points[tris, :2]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


# ------------------------------------------------------------------ the band-sized shortcut


def test_mesh_components_by_euler():
    import triangle

    # a square with a square hole: one component
    box = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    hole = 0.4 + 0.2 * box
    geo = {
        "vertices": np.vstack([box, hole]),
        "segments": np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]]),
        "holes": np.array([[0.5, 0.5]]),
    }
    t = triangle.triangulate(geo, "pqa0.01")
    tris = t["triangles"]
    nb = len(set(map(tuple, np.sort(edges_with_one_cell(tris), axis=1).tolist())))
    assert mesh_components(len(t["vertices"]), len(tris), 2, nb) == 1
    # two copies side by side, apart: two components
    two = np.vstack([tris, tris + len(t["vertices"])])
    assert mesh_components(2 * len(t["vertices"]), len(two), 4, 2 * nb) == 2
    assert mesh_components(4, 2, 1, 3) is None  # inconsistent counts


def edges_with_one_cell(tris):
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    return uniq[count == 1]


def test_closes_no_loop():
    on = np.zeros(10, dtype=bool)
    on[[0, 9]] = True
    assert closes_no_loop(np.array([[1, 2], [2, 3]]), on)
    assert not closes_no_loop(np.array([[1, 2], [2, 3], [3, 1]]), on)  # closed
    assert not closes_no_loop(np.array([[0, 1], [1, 9]]), on)  # boundary to boundary
    assert not closes_no_loop(np.array([[0, 9]]), on)  # one edge across a corner
    assert closes_no_loop(np.array([[0, 1], [1, 2]]), on)  # from the boundary inwards
    assert closes_no_loop(np.zeros((0, 2), dtype=int), on)


def test_the_shortcut_is_taken_only_when_nothing_can_be_split(coarse_square, monkeypatch):
    from pvcurveinsert.core import assemble

    pts, tris = coarse_square
    calls = []
    real = assemble.label_regions
    monkeypatch.setattr(assemble, "label_regions", lambda *a, **k: calls.append(1) or real(*a, **k))
    res = _run(pts, tris, [EXAMPLE1_CUBIC * [0.5, 1] + [0.25, 0]])  # inside, open
    assert calls == [] and np.unique(res.cell_data["Region"]).tolist() == [0]
    _check_region_definition(res)
    res = _run(pts, tris, [np.array([[0.0, 0.5], [0.5, 0.55]])], kind="polyline")  # from the edge
    assert calls == [] and np.unique(res.cell_data["Region"]).tolist() == [0]
    res = _run(pts, tris, [circle(radius=0.2)])
    assert calls == [1] and len(np.unique(res.cell_data["Region"])) == 2
    # a mesh of two apart squares: never one region, whatever the curve
    two_pts = np.vstack([pts, pts + [2.0, 0.0, 0.0]])
    two_tris = np.vstack([tris, tris + len(pts)])
    res = _run(two_pts, two_tris, [EXAMPLE1_CUBIC * [0.5, 1] + [0.25, 0]])
    assert calls == [1, 1]
    region = res.cell_data["Region"]
    assert np.unique(region).tolist() == [0, 1]
    cent = res.points[res.triangles, 0].mean(axis=1)
    assert (region[cent < 1.5] == 0).all() and (region[cent > 1.5] == 1).all()


# ------------------------------------------------------------------ the loops by geometry
#
# label_by_loops (closed curves and boundary-to-boundary chords of a connected
# mesh, by point-in-polygon) must give exactly what the whole-mesh union-find
# gives; label_regions without ``connected`` is that reference.


def _pslg_mesh(curves, holes=(), switches="pqa0.002"):
    """A Triangle mesh of the unit square (less square ``holes``: (x, y, side)) in
    which each polyline of ``curves`` is a chain of edges; returns points (n, 2),
    CCW triangles and the curve edges.  Curve ends on the square's or a hole's
    sides become vertices of those sides (Triangle wants no vertex on a segment)."""
    import triangle

    index: dict = {}

    def vid(p):
        return index.setdefault((round(float(p[0]), 12), round(float(p[1]), 12)), len(index))

    ends = [np.asarray(c, dtype=float)[[0, -1]] for c in curves]
    ends = np.vstack(ends) if ends else np.zeros((0, 2))
    squares = [(0.0, 0.0, 1.0)] + list(holes)
    segs, marks = [], []
    for x, y, s in squares:
        corners = np.array([[x, y], [x + s, y], [x + s, y + s], [x, y + s], [x, y]])
        for p, q in zip(corners[:-1], corners[1:], strict=True):
            d = q - p
            t = (ends - p) @ d / (d @ d)
            off = np.abs((ends[:, 0] - p[0]) * d[1] - (ends[:, 1] - p[1]) * d[0])
            on = (t > 0) & (t < 1) & (off < 1e-12)
            chain = [p] + [p + tt * d for tt in np.sort(t[on])] + [q]
            for u, w in zip(chain[:-1], chain[1:], strict=True):
                segs.append([vid(u), vid(w)])
                marks.append(1)
    for k, c in enumerate(curves):
        c = np.asarray(c, dtype=float)
        ids = [vid(p) for p in c]
        for u, w in zip(ids[:-1], ids[1:], strict=True):
            segs.append([u, w])
            marks.append(2 + k)
    verts = np.array(list(index.keys()))
    geo = {
        "vertices": verts,
        "segments": np.array(segs),
        "segment_markers": np.array(marks, dtype=np.int32),
    }
    if holes:
        geo["holes"] = np.array([[x + s / 2, y + s / 2] for x, y, s in holes])
    t = triangle.triangulate(geo, switches)
    xy, tris = t["vertices"], t["triangles"].astype(np.int64)
    p = xy[tris]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    cw = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] < 0
    tris[cw] = tris[cw][:, ::-1]
    cut = t["segments"][t["segment_markers"].reshape(-1) >= 2]
    return xy, tris, cut


def _directed_boundary(tris):
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    key = {tuple(x) for x in e.tolist()}
    return np.array([x for x in e.tolist() if (x[1], x[0]) not in key], dtype=np.int64)


def _by_geometry(xy, tris, cut):
    from pvcurveinsert.core.loopfaces import label_by_loops

    bnd = _directed_boundary(tris)
    return label_by_loops(tris, xy, cut, np.unique(bnd), (xy, bnd))


def _agree(xy, tris, cut, taken=True):
    fast = _by_geometry(xy, tris, cut)
    plain = label_regions(tris, len(xy), cut)
    assert plain.tolist() == reference_regions(tris, len(xy), cut).tolist()
    if taken:
        assert fast is not None and fast.dtype == np.int32
        assert fast.tolist() == plain.tolist()
    else:
        assert fast is None
    return plain


def test_loops_and_chords_by_geometry_match_the_union_find():
    c1, c2 = circle((0.3, 0.3), 0.15, 12), circle((0.3, 0.3), 0.07, 9)  # nested
    c3 = circle((0.72, 0.7), 0.12, 10)
    chord_low = [[0.0, 0.05], [0.5, 0.1], [1.0, 0.06]]  # under the circles
    chord_high = [[0.0, 0.9], [0.5, 0.93], [1.0, 0.95]]
    corner = [[0.92, 0.0], [0.96, 0.02], [1.0, 0.035]]  # under chord_low
    for curves, count in [
        ([c1], 2),
        ([c1, c2], 3),
        ([c1, c2, c3], 4),
        ([chord_low], 2),
        ([chord_low, chord_high], 3),  # their closures along the boundary overlap
        ([chord_low, chord_high, c1, c2, c3, corner], 7),
    ]:
        xy, tris, cut = _pslg_mesh(curves)
        assert len(np.unique(_agree(xy, tris, cut))) == count


def test_an_open_curve_inside_adds_no_region_and_no_loop_means_region_0():
    xy, tris, cut = _pslg_mesh([circle((0.5, 0.5), 0.2, 12), [[0.1, 0.1], [0.2, 0.15]]])
    assert np.unique(_agree(xy, tris, cut)).tolist() == [0, 1]
    xy, tris, cut = _pslg_mesh([[[0.1, 0.1], [0.2, 0.15]], [[0.0, 0.5], [0.3, 0.5]]])
    assert np.unique(_agree(xy, tris, cut)).tolist() == [0]


def test_loops_and_chords_in_a_mesh_with_holes():
    holes = [(0.4, 0.4, 0.2), (0.1, 0.7, 0.1)]
    around = circle((0.5, 0.5), 0.25, 16)  # around a hole: still two regions
    chord = [[0.0, 0.15], [0.5, 0.18], [1.0, 0.15]]
    to_hole = [[0.5, 0.4], [0.55, 0.2], [0.5, 0.0]]  # ends on a hole and the outside
    on_hole = [[0.4, 0.45], [0.3, 0.5], [0.4, 0.55]]  # both ends on one hole
    xy, tris, cut = _pslg_mesh([around, chord], holes)
    assert len(np.unique(_agree(xy, tris, cut))) == 3
    xy, tris, cut = _pslg_mesh([on_hole], holes)
    assert len(np.unique(_agree(xy, tris, cut))) == 2
    xy, tris, cut = _pslg_mesh([to_hole], holes)  # splits nothing, but the shortcut can't tell
    assert len(np.unique(_agree(xy, tris, cut, taken=False))) == 1


def test_interfaces_that_are_not_loops_or_chords_go_to_the_union_find():
    # a chord of one edge (across a corner), two curves through one point, a T
    xy, tris, cut = _pslg_mesh([[[0.9, 0.0], [1.0, 0.1]]], switches="pq")
    _agree(xy, tris, cut, taken=False)
    xy, tris, cut = _pslg_mesh([[[0.0, 0.5], [0.5, 0.5], [1.0, 0.5]], [[0.5, 0.5], [0.5, 1.0]]])
    assert len(np.unique(_agree(xy, tris, cut, taken=False))) == 3


def test_the_loop_path_is_taken_in_whole_insertions_and_agrees(coarse_square, monkeypatch):
    from pvcurveinsert.core import loopfaces

    pts, tris = coarse_square
    got = []
    real = loopfaces.label_by_loops
    monkeypatch.setattr(loopfaces, "label_by_loops", lambda *a: got.append(real(*a)) or got[-1])
    for curves, kind in [
        ([circle(radius=0.25, n=24)], "spline"),
        ([np.array([[0.0, 0.3], [1.0, 0.6]])], "polyline"),
        ([EXAMPLE1_CUBIC], "spline"),
        ([circle((0.3, 0.3), 0.12, 16), circle((0.7, 0.7), 0.12, 16)], "spline"),
    ]:
        got.clear()
        res = _run(pts, tris, curves, kind=kind)
        assert got and got[-1] is not None  # by geometry
        _check_region_definition(res)


def test_two_components_or_an_input_region_take_the_union_find(coarse_square, monkeypatch):
    from pvcurveinsert.core import loopfaces

    pts, tris = coarse_square
    calls = []
    monkeypatch.setattr(loopfaces, "label_by_loops", lambda *a: calls.append(1))
    two_pts = np.vstack([pts, pts + [2.0, 0.0, 0.0]])
    two_tris = np.vstack([tris, tris + len(pts)])
    res = _run(two_pts, two_tris, [circle(radius=0.2)])
    _check_region_definition(res)
    assert calls == [] and len(np.unique(res.cell_data["Region"])) == 3
    # an input Region whose id 4 the circle splits: the larger piece keeps 4
    prev = np.where(pts[tris, 0].mean(axis=1) < 0.5, 4, 2)
    res = _run(pts, tris, [circle((0.3, 0.5), 0.12, 16)], previous=prev)
    assert calls == [] and np.unique(res.cell_data["Region"]).tolist() == [2, 4, 5]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    n_loops=st.integers(0, 3),
    n_chords=st.integers(0, 3),
    with_hole=st.booleans(),
)
def test_random_loops_and_chords_match_the_union_find(seed, n_loops, n_chords, with_hole):
    rng = np.random.default_rng(seed)
    holes = [(0.45, 0.45, 0.1)] if with_hole else []
    curves, boxes = [], [(0.4, 0.4, 0.6, 0.6)] if with_hole else []
    for _ in range(n_loops):  # disjoint circles (by their boxes), off the hole
        r = rng.uniform(0.04, 0.15)
        c = rng.uniform(r + 0.02, 1 - r - 0.02, size=2)
        box = (c[0] - r, c[1] - r, c[0] + r, c[1] + r)
        if all(box[2] < b[0] or box[0] > b[2] or box[3] < b[1] or box[1] > b[3] for b in boxes):
            boxes.append(box)
            curves.append(circle(tuple(c), r, int(rng.integers(6, 14))))
    ys = np.sort(rng.uniform(0.05, 0.95, size=n_chords))
    for y in ys:  # left to right, wavy, apart from each other
        x = np.linspace(0, 1, 5)
        wave = y + 0.01 * rng.uniform(-1, 1, 5)
        line = np.column_stack([x, wave])
        if all(abs(y - o) > 0.06 for o in ys if o != y) and not any(
            b[1] - 0.03 < v < b[3] + 0.03 for b in boxes for v in wave
        ):
            curves.append(line)
    xy, tris, cut = _pslg_mesh(curves, holes, switches="pqa0.004")
    _agree(xy, tris, cut)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    cx=st.floats(0.3, 0.7),
    cy=st.floats(0.3, 0.7),
    r=st.floats(0.05, 0.2),
    y0=st.floats(0.05, 0.95),
    y1=st.floats(0.05, 0.95),
)
def test_random_whole_insertions_by_geometry_match_the_definition(coarse_square, cx, cy, r, y0, y1):
    pts, tris = coarse_square
    _check_region_definition(_run(pts, tris, [circle((cx, cy), r, 16)]))
    line = np.array([[0.0, y0], [1.0, y1]])
    _check_region_definition(_run(pts, tris, [line], kind="polyline"))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000))
def test_loops_by_geometry_on_non_delaunay_meshes(seed):
    """Interior points jittered (the cells stay valid, the mesh is far from Delaunay)."""
    rng = np.random.default_rng(seed)
    curves = [circle((0.3, 0.6), 0.2, 11), [[0.0, 0.2], [0.4, 0.3], [1.0, 0.1]]]
    xy, tris, cut = _pslg_mesh(curves, [(0.65, 0.55, 0.2)], switches="pqa0.003")
    fixed = np.zeros(len(xy), dtype=bool)
    fixed[cut.reshape(-1)] = True
    fixed[_directed_boundary(tris).reshape(-1)] = True
    moved = xy.copy()
    moved[~fixed] += rng.uniform(-0.02, 0.02, size=(int((~fixed).sum()), 2))
    p = moved[tris]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    if (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] > 0).all():
        xy = moved
    assert len(np.unique(_agree(xy, tris, cut))) == 3
