"""Stitching (core/assemble.py): each shortcut against the plain computation it replaces."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import EXAMPLE1_CUBIC, circle

from pvcurveinsert.core import assemble, pipeline
from pvcurveinsert.core.lengthscale import LengthScaleField
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.trimesh import CURVE, TriMesh


def _bits(a) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def _finished_runs(points, tris, curves, options, **data):
    """Run the pipeline and keep the context and keyword arguments of its stitching."""
    seen = []
    real = pipeline.assemble

    def grab(ctx, **kw):
        seen.append((ctx, kw))
        return real(ctx, **kw)

    pipeline.assemble = grab
    try:
        result = pipeline.run(points, tris, curves, options, **data)
    finally:
        pipeline.assemble = real
    return result, seen[-1]


@pytest.fixture(scope="module")
def jittered():
    """A triangulated 12 x 12 grid, interior points jittered, and random vertex values."""
    rng = np.random.default_rng(5)
    g = np.linspace(0.0, 1.0, 13)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel()])
    inner = (pts > 0).all(axis=1) & (pts < 1).all(axis=1)
    pts[inner] += rng.uniform(-0.02, 0.02, (int(inner.sum()), 2))
    i, j = np.meshgrid(np.arange(12), np.arange(12))
    v = (j * 13 + i).ravel()
    tris = np.concatenate(
        [np.column_stack([v, v + 1, v + 14]), np.column_stack([v, v + 14, v + 13])]
    )
    return pts, tris, rng.uniform(0.01, 0.1, len(pts))


# --------------------------------------------------------------------- field values


@pytest.mark.parametrize("factor", [1.0, 1.7])
def test_field_at_gives_the_fields_own_values_bit_for_bit(jittered, factor):
    pts, tris, ls = jittered
    field = LengthScaleField(pts, tris, ls, factor=factor)
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 1.0, 400)
    along = np.column_stack([0.05 + 0.9 * t, 0.3 + 0.2 * np.sin(5 * t)])  # a sequence
    mids = (pts[tris[:, 0]] + pts[tris[:, 1]]) / 2  # on edges
    outside = np.array([[-0.1, 0.5], [1.2, 1.3], [0.5, -0.05]])
    scattered = rng.random((300, 2))
    q = np.concatenate([along, scattered, pts, mids, outside])
    cell, bary = field.locate(q)
    assert (cell < 0).any() and (cell >= 0).any()
    got = assemble._field_at(field, cell, bary, q)
    assert _bits(got) == _bits(field(q))
    # each part alone, as the old code asked for them (the answer per point is the same)
    parts = np.split(np.arange(len(q)), [400, 700, 700 + len(pts)])
    assert all(_bits(got[p]) == _bits(field(q[p])) for p in parts)
    order = rng.permutation(len(q))
    cell2, bary2 = field.locate(q[order])
    assert _bits(assemble._field_at(field, cell2, bary2, q[order])) == _bits(got[order])


# --------------------------------------------------------------------- cell data of new cells


def test_band_constant_only_when_every_cell_has_the_same_bytes():
    cells = np.array([1, 3, 4, 8])
    m = 10
    nan = np.frombuffer(np.array([0x7FF8000000000123], dtype=np.uint64).tobytes(), np.float64)
    cases = {
        "int": (np.full(m, 7, dtype=np.int32), True),
        "vector": (np.tile([1.5, -2.0], (m, 1)), True),
        "bool": (np.ones(m, dtype=bool), True),
        "nan payload": (np.full(m, nan[0]), True),
        "minus zero": (np.full(m, -0.0), True),
        "both zeros": (np.where(np.arange(m) == 4, -0.0, 0.0), False),
        "one differs": (np.where(np.arange(m) == 8, 2, 1).astype(np.int64), False),
        "differs outside only": (np.where(np.arange(m) == 0, 5, 1).astype(np.uint8), True),
        "complex": (np.full(m, 1 + 2j), True),
    }
    for name, (values, constant) in cases.items():
        got = assemble._band_constant(values, cells)
        assert (got is not None) == constant, name
        if got is not None:  # what the plain gather would write for any of the cells
            for sub in (cells, cells[::-1], cells[[2, 2, 0]]):
                out = np.zeros_like(values[sub])
                out[...] = got
                assert _bits(out) == _bits(values[sub]), name
    assert assemble._band_constant(np.ones(m), np.zeros(0, dtype=np.int64)) is None
    assert assemble._band_constant(np.array(["a"] * m, dtype=object), cells) is None
    assert assemble._band_constant(np.zeros((m, 0)), cells).shape == (1, 0)


# --------------------------------------------------------------------- minima


@pytest.mark.parametrize("extra", [0, 3, 40])
def test_take_with_min_is_take_and_min(monkeypatch, extra):
    monkeypatch.setattr(assemble, "_CHUNK", 7)  # many chunks, a short last one
    rng = np.random.default_rng(extra)
    n = 100
    drop = np.array([2, 5, 50, 97, 98])
    slots = assemble.Slots(n, drop, extra)
    for values in (
        rng.random(n),
        np.where(np.arange(n) == 98, -1.0, rng.random(n)),  # the minimum in a dropped tail row
        np.where(np.arange(n) % 9 == 0, -0.0, 0.5),  # a zero: the plain minimum decides
        np.where(np.arange(n) == 60, np.nan, 1.0),
        *(rng.choice([0.0, -0.0, 1.0], n) for _ in range(20)),  # which zero a minimum gives
        rng.random((n, 2)),
    ):
        out, low = assemble._take_with_min(slots, values)
        ids = slots.original_ids()
        assert _bits(out[ids >= 0]) == _bits(slots.take(values)[ids >= 0])
        assert _bits(np.float64(low)) == _bits(values.min())


def test_final_min_angle_is_the_minimum_of_the_output():
    rng = np.random.default_rng(2)
    trials = 0
    for _ in range(300):
        m = 30
        input_min = rng.choice([10.0, 20.0, 30.0, 40.0, 0.0], m, p=[0.05, 0.3, 0.3, 0.3, 0.05])
        if rng.random() < 0.5:
            input_min = rng.uniform(5, 60, m)
        gone = np.sort(rng.choice(m, rng.integers(0, 6), replace=False))
        rest = np.setdiff1d(np.arange(m), gone)
        touched = np.sort(rng.choice(rest, rng.integers(0, 4), replace=False))
        new_min = rng.uniform(5, 60, rng.integers(0, len(gone) + 3))
        touched_min = rng.uniform(5, 60, len(touched))
        slots = assemble.Slots(m, gone, len(new_min))
        min_ang = slots.take(input_min)
        min_ang[slots.new] = new_min
        min_ang[slots.position(touched)] = touched_min
        changed = np.concatenate([gone, touched])
        got = assemble._final_min_angle(
            min_ang, input_min, float(input_min.min()), changed, new_min, touched_min
        )
        assert _bits(np.float64(got)) == _bits(min_ang.min())
        trials += 1
    assert trials == 300


# --------------------------------------------------------------------- band arrays


def test_band_arrays_and_curve_edges_match_the_mesh(coarse_square):
    pts, tris = coarse_square
    _, (ctx, _) = _finished_runs(pts, tris, [EXAMPLE1_CUBIC], Options())
    mesh = ctx.mesh
    bm = assemble._BandArrays(mesh)
    lpts, ltri, lids = mesh.arrays()
    assert _bits(bm.points) == _bits(lpts) and bm.points.flags.c_contiguous
    assert np.array_equal(bm.tris, ltri)
    assert np.array_equal(bm.tsrc, np.asarray(mesh.tsrc)[lids])
    assert bm.flags.tolist() == mesh.vflag and bm.cons.tolist() == mesh.cons
    assert bm.alive.tolist() == [bool(a) for a in mesh.alive]
    assert assemble._curve_edges(bm).tolist() == [list(e) for e in mesh.constrained_edges(CURVE)]
    assert assemble._byte_array([0, 3, 300]).tolist() == [0, 3, 300]  # past a byte: int64


def test_curve_edges_with_dead_slots_and_edges_on_the_boundary(jittered):
    pts, tris, _ = jittered
    # curve edges on the domain boundary (no twin; a < b and a > b) and inside
    curve = [(0, 1), (13, 0), (157, 156), (1, 2), (14, 13), (28, 14), (15, 14), (40, 27)]
    mesh = TriMesh(pts, tris, constrained_edges=curve)
    v = 16  # an interior vertex: its star of six replaced by four triangles (two dead slots)
    link = mesh.neighbors(v)
    mesh.replace(mesh.star(v), [(link[0], link[k], link[k + 1]) for k in range(1, len(link) - 1)])
    bm = assemble._BandArrays(mesh)
    assert not bm.alive.all()
    got = assemble._curve_edges(bm).tolist()
    assert got == [list(e) for e in mesh.constrained_edges(CURVE)]
    assert sorted(tuple(sorted(e)) for e in got) == sorted(tuple(sorted(e)) for e in curve)


# --------------------------------------------------------------------- whole stitching


def _plain(monkeypatch):
    """Every shortcut of assemble replaced by the computation it stands for."""
    monkeypatch.setattr(assemble, "_band_constant", lambda values, cells: None)
    monkeypatch.setattr(assemble, "_field_at", lambda field, cell, bary, xy: field(xy))
    monkeypatch.setattr(
        assemble, "_take_with_min", lambda slots, v: (slots.take(v), float(np.min(v)))
    )
    monkeypatch.setattr(assemble, "_final_min_angle", lambda min_ang, *rest: float(min_ang.min()))


def _same(a, b, where=""):
    if isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            _same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for x, y in zip(a, b, strict=True):
            _same(x, y, where)
    else:
        a, b = np.asarray(a), np.asarray(b)
        assert a.dtype == b.dtype and a.shape == b.shape, where
        assert a.tolist() == b.tolist() if a.dtype.kind in "USO" else _bits(a) == _bits(b), where


@pytest.mark.parametrize(
    ("curve", "factor", "orientation"),
    [
        ("cubic", 1.0, 1),
        ("cubic", 1.3468, -1),
        ("circle", 1.0, -1),
        ("circle", 2.5, 1),
        ("two", 1.0, 1),
        ("cubic", 3.0, 1),  # fewer new rows than removed ones: the last rows move
        ("diagonal", 1.0, -1),  # corner to corner: input vertices reused on the curve
    ],
)
def test_stitching_matches_the_plain_computation(
    monkeypatch, coarse_square, curve, factor, orientation
):
    pts, tris = coarse_square
    if orientation < 0:
        tris = np.ascontiguousarray(tris[:, ::-1])
    rng = np.random.default_rng(4)
    n, m = len(pts), len(tris)
    point_data = {"p": rng.random(n), "id": np.arange(n, dtype=np.int32), "v": rng.random((n, 2))}
    cell_data = {
        "material": np.full(m, 3, dtype=np.int32),  # constant: no search for the new cells
        "w": np.tile([0.5, -0.0], (m, 1)),
        "cid": np.arange(m),  # varies: the new cells' sources are searched
    }
    curves = {
        "cubic": [EXAMPLE1_CUBIC],
        "circle": [circle(radius=0.25, n=24)],
        "two": [np.array([[0.1, 0.1], [0.3, 0.25], [0.45, 0.1]]), circle((0.65, 0.65), 0.2, 20)],
        "diagonal": [np.array([[0.0, 0.0], [1.0, 1.0]])],
    }[curve]
    kind = "polyline" if curve == "diagonal" else "spline"
    # (the parent rule, which _check_against_the_definitions checks; the
    # conservative one is tested in test_transfer.py)
    options = Options(kind=kind, length_scale_factor=factor, cell_data_transfer="parent")
    _, (ctx, kw) = _finished_runs(
        pts, tris, curves, options, point_data=point_data, cell_data=cell_data
    )
    fast = assemble.assemble(ctx, **kw)
    with monkeypatch.context() as mp:
        _plain(mp)
        plain = assemble.assemble(ctx, **kw)
    for name in (
        "points",
        "triangles",
        "point_data",
        "cell_data",
        "field_data",
        "input_point_data",
        "input_cell_data",
        "curve_points",
        "curve_lines",
        "curve_point_data",
        "curve_cell_data",
        "curve_edges",
        "curve_point_ids",
    ):
        _same(getattr(fast, name), getattr(plain, name), name)
    _check_against_the_definitions(fast, ctx, pts, tris, factor)
    st = fast.statistics
    opid, ocid = fast.point_data["OriginalPointId"], fast.cell_data["OriginalCellId"]
    movers = np.count_nonzero((opid >= 0) & (opid != np.arange(len(opid))))
    movers += np.count_nonzero((ocid >= 0) & (ocid != np.arange(len(ocid))))
    assert movers > 0 or factor != 3.0  # the cases meant to cover these do
    assert st["ReusedVertices"] > 0 or curve != "diagonal"


def _check_against_the_definitions(res, ctx, pts, tris, factor):
    """The result checked against what its arrays mean (not against another run)."""
    ls_out, opid = res.point_data["LengthScale"], res.point_data["OriginalPointId"]
    moved = res.point_data["PointStatus"] == 1
    moved |= (opid >= 0) & (res.points[:, :2] != pts[opid, :2]).any(axis=1)
    assert moved.sum() == res.statistics["Smoothed"]
    changed = (opid < 0) | moved
    # new and moved points: the frozen field at their place; the others keep eq. (1)
    assert _bits(ls_out[changed]) == _bits(ctx.field(res.points[changed, :2]))
    kept = np.flatnonzero(~changed)
    assert _bits(ls_out[kept]) == _bits(ctx.ls[opid[kept]] * factor)
    # kept points and cells are the input's, wherever they went (the movers renumbered)
    same_place = np.flatnonzero((opid >= 0) & ~moved)
    assert _bits(res.points[same_place]) == _bits(pts[opid[same_place]])
    ocid = res.cell_data["OriginalCellId"]
    kept_cells = np.flatnonzero(ocid >= 0)
    assert (opid[res.triangles[kept_cells]] == tris[ocid[kept_cells]]).all()
    # curve vertices (several curves one after the other): the field too
    assert _bits(res.curve_point_data["LengthScale"]) == _bits(ctx.field(res.curve_points[:, :2]))
    # a new cell takes the data of the input cell holding its centroid
    new = np.flatnonzero(res.cell_data["OriginalCellId"] < 0)
    assert len(new) and (res.cell_data["material"][new] == 3).all()
    assert _bits(res.cell_data["w"][new]) == _bits(np.tile([0.5, -0.0], (len(new), 1)))
    src = res.cell_data["cid"][new]
    c = res.points[res.triangles[new], :2].mean(axis=1)
    a, b, d = (pts[tris[src, k], :2] for k in range(3))
    det = (b - a)[:, 0] * (d - a)[:, 1] - (b - a)[:, 1] * (d - a)[:, 0]
    l1 = ((c - a)[:, 0] * (d - a)[:, 1] - (c - a)[:, 1] * (d - a)[:, 0]) / det
    l2 = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) / det
    assert (np.minimum(np.minimum(l1, l2), 1 - l1 - l2) > -1e-9).all()


def test_no_cell_data_means_no_search_for_source_cells(monkeypatch, coarse_square):
    pts, tris = coarse_square
    calls = []
    real = assemble._source_cells
    monkeypatch.setattr(assemble, "_source_cells", lambda *a: calls.append(1) or real(*a))
    parent = Options(cell_data_transfer="parent")
    pipeline.run(pts, tris, [EXAMPLE1_CUBIC], parent, cell_data={"m": np.ones(len(tris))})
    pipeline.run(pts, tris, [EXAMPLE1_CUBIC], parent)
    assert calls == []
    pipeline.run(pts, tris, [EXAMPLE1_CUBIC], parent, cell_data={"m": np.arange(len(tris))})
    assert calls == [1]


def test_no_cell_data_means_no_overlaps(monkeypatch, coarse_square):
    pts, tris = coarse_square
    calls = []
    real = assemble._ChangedCells.overlaps
    monkeypatch.setattr(assemble._ChangedCells, "overlaps", lambda s: calls.append(1) or real(s))
    pipeline.run(pts, tris, [EXAMPLE1_CUBIC])
    assert calls == []
    pipeline.run(pts, tris, [EXAMPLE1_CUBIC], cell_data={"m": np.ones(len(tris))})
    assert calls == []  # one value over the changed cells: nothing to intersect
    varying = {"m": np.ones(len(tris)), "rho": np.arange(len(tris), dtype=np.float64)}
    pipeline.run(pts, tris, [EXAMPLE1_CUBIC], cell_data=varying)
    assert calls == [1]  # once, for every array together


def test_an_array_constant_over_the_changed_cells_keeps_its_value_exactly(coarse_square):
    pts, tris = coarse_square
    data = {"rho": np.full(len(tris), 0.1), "id": np.full(len(tris), 7, dtype=np.int32)}
    res = pipeline.run(pts, tris, [EXAMPLE1_CUBIC], cell_data=data)
    assert np.all(res.cell_data["rho"] == 0.1) and res.cell_data["rho"].dtype == np.float64
    assert np.all(res.cell_data["id"] == 7) and res.cell_data["id"].dtype == np.int32
