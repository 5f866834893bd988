"""The band: its cells, its TriMesh and the marks on its walls, against plain computations."""

from __future__ import annotations

import numpy as np
import pytest
from shapes import EXAMPLE1_CUBIC, circle, square_mesh

from pvcurveinsert.core import band
from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.lengthscale import TriangleLocator
from pvcurveinsert.core.trimesh import (
    BOUNDARY,
    RIM,
    V_BOUNDARY,
    V_CORNER,
    V_FROZEN,
    TriMesh,
)

# A curve from near the left side to near the bottom: its band runs into the
# domain's boundary (boundary edges, corners where the boundary meets the rim).
NEAR_CORNER = np.array([[0.03, 0.45], [0.2, 0.15], [0.45, 0.03]])


@pytest.fixture(scope="module")
def square():
    points, tris = square_mesh("pq30a0.002")
    return points[:, :2], tris  # (a strided view, as the pipeline's points are)


def plain_band(xy, tris, crossed, rings):
    """The band and its marks as the definitions say, one cell or edge at a time."""
    cells = set(crossed.tolist())
    for _ in range(rings):  # the cells sharing a vertex with the band so far
        verts = {v for t in cells for v in tris[t].tolist()}
        cells = {t for t in range(len(tris)) if verts & set(tris[t].tolist())}
    cells = np.array(sorted(cells))
    verts = np.unique(tris[cells])
    local = np.searchsorted(verts, tris[cells])
    mesh = TriMesh(xy[verts], local)
    everywhere = {(a, b) for t in tris.tolist() for a, b in zip(t, t[1:] + t[:1], strict=True)}
    for e, tw in enumerate(mesh.twin):
        if tw < 0:  # on the band's edge: the rest of the mesh across it, or nothing
            a, b = mesh.edge_vertices(e)
            mesh.cons[e] = RIM if (verts[b], verts[a]) in everywhere else BOUNDARY
    rest = set(np.delete(tris, cells, axis=0).ravel().tolist())
    ends: dict[int, list] = {}
    for e, c in enumerate(mesh.cons):
        if c == BOUNDARY:
            a, b = mesh.edge_vertices(e)
            ends.setdefault(a, [None, None])[1] = b
            ends.setdefault(b, [None, None])[0] = a
    for v in range(len(verts)):
        if int(verts[v]) in rest:
            mesh.vflag[v] |= V_FROZEN
        if v in ends:
            mesh.vflag[v] |= V_BOUNDARY
            p, q = ends[v]
            if p is None or q is None or mesh.orient(p, v, q) != 0:
                mesh.vflag[v] |= V_CORNER
    return cells, verts, local, mesh


def assert_same_band(b, ref):
    cells, verts, local, mesh = ref
    assert np.array_equal(b.cells, cells) and np.array_equal(b.vertices, verts)
    assert np.array_equal(b.local, local) and b.local.dtype == np.int64
    assert vars(b.mesh).keys() == vars(mesh).keys()
    for name, value in vars(mesh).items():
        assert getattr(b.mesh, name) == value, name


@pytest.mark.parametrize(
    "control", [EXAMPLE1_CUBIC, circle(), NEAR_CORNER], ids=["cubic", "circle", "corner"]
)
@pytest.mark.parametrize("rings", [0, 1, 3])
def test_band_is_the_plain_band_in_the_tube_and_in_the_whole_mesh(square, control, rings):
    xy, tris = square
    curve = Curve(control)
    crossed = band.curve_cells(xy, tris, curve)
    ref = plain_band(xy, tris, crossed, rings)
    tube = band.curve_tube(xy, tris, [curve], rings)
    assert band._grown_in_tube(tube, crossed, rings) is not None  # the tube path is taken
    assert_same_band(band.build_band(xy, tris, crossed, rings, tube), ref)
    assert_same_band(band.build_band(xy, tris, crossed, rings), ref)
    if rings:  # (the crossed cells alone may meet at a vertex only)
        ref[3].check_invariants()
    if control is NEAR_CORNER:
        flags = np.array(ref[3].vflag)
        assert np.any(flags & V_CORNER) and np.any(np.array(ref[3].cons) == BOUNDARY)


def test_tube_too_narrow_falls_back_to_the_same_band(square, monkeypatch):
    xy, tris = square
    curve = Curve(EXAMPLE1_CUBIC)
    crossed = band.curve_cells(xy, tris, curve)
    ref = plain_band(xy, tris, crossed, 3)
    # The band's vertices reach beyond the tube's points.
    thin = band.curve_tube(xy, tris, [curve], 3)
    monkeypatch.setattr(thin, "near", thin.near & False)
    assert band._grown_in_tube(thin, crossed, 3) is None
    assert_same_band(band.build_band(xy, tris, crossed, 3, thin), ref)
    # The tube misses a crossed cell.
    tube = band.curve_tube(xy, tris, [curve], 3)
    keep = tube.cells != crossed[len(crossed) // 2]
    short = band.Tube(tube.near, tube.cells[keep], tube.verts, tube.local[keep], tube.edge)
    assert band._grown_in_tube(short, crossed, 3) is None
    assert_same_band(band.build_band(xy, tris, crossed, 3, short), ref)


def test_rows_gathers_points_like_fancy_indexing():
    p = np.random.default_rng(1).uniform(size=(20, 3))
    ids = np.array([[3, 1, 4], [1, 5, 9]])
    for xy in (p[:, :2], p[:, 1:], p[::2, :2], np.ascontiguousarray(p[:, :2])):
        for i in (ids, ids.T, ids[0], ids[:0]):
            got = band._rows(xy, i)
            assert got.shape == xy[i].shape and np.array_equal(got, xy[i])
    f = np.asfortranarray(p[:, :2])  # (coordinates not adjacent: plain gather)
    assert np.array_equal(band._rows(f, ids), f[ids])


@pytest.mark.parametrize("control", [EXAMPLE1_CUBIC, circle()], ids=["cubic", "circle"])
def test_midpoints_located_by_guess_as_by_the_grid(square, monkeypatch, control):
    xy, tris = square
    curve = Curve(control)
    everywhere = np.arange(len(tris))
    guessed = band._locate_crossed(xy, tris, everywhere, curve, raise_outside=True)
    hits = []

    def grid_only(self, qx, qy, first, second):
        cell = self.find(qx, qy)
        hits.append(np.mean(cell[0] == first))
        return cell

    monkeypatch.setattr(TriangleLocator, "find_guessed", grid_only)
    plain = band._locate_crossed(xy, tris, everywhere, curve, raise_outside=True)
    assert np.array_equal(guessed, plain) and len(plain) > 10
    assert max(hits) > 0.5  # the guesses were mostly right: the shortcut was taken


@pytest.mark.parametrize("radius", [0.05, 1e-6], ids=["squares-of-radius", "capped-grid"])
def test_points_near_marks_the_points_in_squares_next_to_a_centre(radius):
    rng = np.random.default_rng(2)
    centres = rng.uniform(0.2, 0.8, (40, 2))
    pts = np.vstack([rng.uniform(-0.2, 1.2, (4000, 2)), centres + 1e-7])
    got = band.points_near(pts, centres, radius)
    lo, hi = centres.min(axis=0) - 2 * radius, centres.max(axis=0) + 2 * radius
    side = max(radius, float(np.max(hi - lo)) / 2048.0)
    top = np.floor((hi - lo) / side).astype(int)
    squares = {tuple(q) for q in np.floor((centres - lo) / side).astype(int).tolist()}
    want = []
    for p in pts.tolist():
        ok = all(lo[k] <= p[k] <= hi[k] for k in range(2))
        i, j = (min(int((p[k] - lo[k]) / side), top[k]) for k in range(2))
        want.append(ok and any((i + a, j + b) in squares for a in (-1, 0, 1) for b in (-1, 0, 1)))
    assert got.tolist() == want and 40 <= sum(want) < len(pts)
