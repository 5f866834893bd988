"""Random meshes and curves for the robustness fuzzing, and the verdict on one case.

Shared by ``tests/test_fuzz.py`` (hypothesis draws the parameters, so failures
shrink) and ``benchmarks/fuzz.py`` (a seeded numpy generator draws them, so
thousands of cases run within a time budget).  Every builder is a plain
function of explicit numbers: a case is reproduced from its parameters alone.

A case is built in unit coordinates (the domains live in [0, 1]^2) and then
moved by a *transform* -- far from the origin or shrunk to 1e-6 -- together
with its curve.  :func:`run_case` runs the engine and classifies the outcome:

``valid``      the result passes :func:`~pvcurveinsert.core.validate.check_result`
               (with the curve: every vertex on it to rounding) and the input
               arrays are unchanged;
``error``      a :class:`CurveInsertError` (not an engine bug) with a message;
``invalid``    an :class:`InvalidResultError`, a modified input, an earlier
               curve lost by a second insertion, or an unexpected warning
               (e.g. numpy's invalid-value warning);
``crash``      any other exception.

An invalid outcome whose message matches one of :data:`KNOWN_BUGS` (open
engine bugs of issues 13 and 17, each with a strict xfail reproducer in
``tests/test_known_bugs.py``) gets that bug's name in ``Outcome.known``: the
hypothesis tests let those through and fail on every other invalid result,
and ``benchmarks/fuzz.py`` counts them apart.

The meshes come from several generators, as a user's would: Triangle with
the project's and other switches, structured grids, scipy's Delaunay of random
points, PyVista planes and discs (float32 points, 2-component texture
coordinates), gmsh; the curves include curves tangent to or hugging the
boundary and holes (down to lying on it), polyline corners down to 1 degree,
straight lines sampled in float32 (as VTK's line source makes them) and, with
``Case.then``, a second curve inserted close to or across the first one.
"""

from __future__ import annotations

import math
import re
import time
import traceback
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np
import triangle

from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.errors import (
    CurveClippedWarning,
    CurveInsertError,
    QualityWarning,
)
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.predicates import orient2d_array
from pvcurveinsert.core.quality import tri_min_angle
from pvcurveinsert.core.trimesh import TriMesh
from pvcurveinsert.core.validate import (
    ON_BOUNDARY_ULPS,
    InvalidResultError,
    check_result,
    within,
)

MESH_KINDS = (
    "uniform",
    "graded",
    "anisotropic",
    "perturbed",
    "non_delaunay",
    "holes",
    "l_shape",
    "annulus",
    "islands",
    "delaunay",
    "pv_plane",
    "pv_disc",
    "gmsh",
    "triangle_other",
    "rotated",
)
CURVE_KINDS = (
    "open",
    "closed",
    "boundary",
    "outside",
    "sharp",
    "wiggly",
    "vertices",
    "through_vertices",
    "tiny",
    "tangent",
    "hug",
    "corner",
    "float32_line",
)
THEN = ("", "near", "cross")  # a second insertion after the first
TRANSFORMS = ("unit", "far", "tiny")
_SCALE = {"unit": (1.0, 0.0), "far": (1.0, 1.0e6), "tiny": (1.0e-6, 0.0)}


# ----------------------------------------------------------------------------- meshes
def _triangulate(vertices, segments, switches: str, holes=None):
    geo = {"vertices": np.asarray(vertices, float), "segments": np.asarray(segments)}
    if holes is not None:
        geo["holes"] = np.asarray(holes, float)
    t = triangle.triangulate(geo, switches)
    return t["vertices"], t["triangles"].astype(np.int64)


def _loop(points) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, float)
    n = len(pts)
    return pts, np.column_stack([np.arange(n), (np.arange(n) + 1) % n])


def _circle(cx, cy, r, n):
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def _area(h: float) -> float:
    return h * h * math.sqrt(3.0) / 4.0


def _square(h):
    v, s = _loop([[0, 0], [1, 0], [1, 1], [0, 1]])
    return _triangulate(v, s, f"pq30a{_area(h):.8f}")


def _graded(h, rng):
    v, s = _loop([[0, 0], [1, 0], [1, 1], [0, 1]])
    t = triangle.triangulate({"vertices": v, "segments": s}, f"pq30a{_area(2 * h):.8f}")
    c = t["vertices"][t["triangles"]].mean(axis=1)
    # Fine near a random corner, ten times coarser far from it.
    corner = rng.integers(0, 2, size=2).astype(float)
    d = np.sqrt(np.sum((c - corner) ** 2, axis=1)) / math.sqrt(2.0)
    t["triangle_max_area"] = _area(h) * (0.15 + 6.0 * d**2)
    t2 = triangle.triangulate(t, "rpq30a")
    return t2["vertices"], t2["triangles"].astype(np.int64)


def _anisotropic(h, rng):
    aspect = float(rng.uniform(3.0, 12.0))
    nx = max(2, round(1.0 / h))
    ny = max(2, round(nx * aspect))
    if rng.random() < 0.5:
        nx, ny = ny, nx
    x, y = np.meshgrid(np.linspace(0, 1, nx + 1), np.linspace(0, 1, ny + 1))
    pts = np.column_stack([x.ravel(), y.ravel()])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    v = (j * (nx + 1) + i).ravel()
    diag = rng.random(len(v)) < 0.5
    a = np.column_stack([v, v + 1, v + nx + 2])
    b = np.column_stack([v, v + nx + 2, v + nx + 1])
    c = np.column_stack([v, v + 1, v + nx + 1])
    d = np.column_stack([v + 1, v + nx + 2, v + nx + 1])
    tris = np.concatenate([np.where(diag[:, None], a, c), np.where(diag[:, None], b, d)])
    return pts, tris


def _interior_vertices(pts, tris):
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    on_boundary = np.zeros(len(pts), dtype=bool)
    on_boundary[u[cnt == 1].ravel()] = True
    return np.flatnonzero(~on_boundary)


def _signed(pts, tris):
    a, b, c = pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _perturbed(h, rng):
    """Interior vertices moved randomly up to 0.45 h: poor but valid cells."""
    pts, tris = _square(h)
    inner = _interior_vertices(pts, tris)
    moved = pts.copy()
    moved[inner] += rng.uniform(-0.45 * h, 0.45 * h, size=(len(inner), 2))
    for _ in range(20):  # undo the moves that invert a cell
        bad = _signed(moved, tris) <= 0.0
        if not bad.any():
            break
        back = np.unique(tris[bad].ravel())
        moved[back] = pts[back] + 0.5 * (moved[back] - pts[back])
    if (_signed(moved, tris) <= 0.0).any():
        moved = pts
    return moved, tris


def _non_delaunay(h, rng):
    """A quality mesh with a random third of its convex quads flipped.

    Flips that would leave a cell with an angle below 10 degrees are skipped:
    a near-flat cell may invert when the mesh is moved far from the origin
    (rounding), which would make the case an invalid input.
    """
    pts, tris = _square(h)
    m = TriMesh(pts, tris)
    for e in rng.permutation(3 * len(tris)).tolist():
        if m.alive[e // 3] and rng.random() < 0.33 and m.flippable(e):
            t, u = m.flip(e)
            if min(tri_min_angle(m, t // 3), tri_min_angle(m, u // 3)) < 10.0:
                m.flip(t)  # undo
    p, t, _ = m.arrays()
    return p, t


def _holes(h, rng):
    v = [[0, 0], [1, 0], [1, 1], [0, 1]]
    segs = [[0, 1], [1, 2], [2, 3], [3, 0]]
    holes = []
    k = int(rng.integers(1, 4))
    centres = [(0.3, 0.3), (0.7, 0.7), (0.7, 0.3)][:k]
    for cx, cy in centres:
        r = float(rng.uniform(0.06, 0.14))
        if rng.random() < 0.5:
            ring = [[cx - r, cy - r], [cx + r, cy - r], [cx + r, cy + r], [cx - r, cy + r]]
        else:
            ring = _circle(cx, cy, r, 12).tolist()
        base = len(v)
        v += ring
        segs += [[base + i, base + (i + 1) % len(ring)] for i in range(len(ring))]
        holes.append([cx, cy])
    return _triangulate(v, segs, f"pq30a{_area(h):.8f}", holes)


def _l_shape(h):
    v, s = _loop([[0, 0], [1, 0], [1, 0.5], [0.5, 0.5], [0.5, 1], [0, 1]])
    return _triangulate(v, s, f"pq30a{_area(h):.8f}")


def _annulus(h):
    n_out = max(12, int(2 * np.pi * 0.5 / h))
    n_in = max(8, int(2 * np.pi * 0.2 / h))
    outer, inner = _circle(0.5, 0.5, 0.5, n_out), _circle(0.5, 0.5, 0.2, n_in)
    v = np.vstack([outer, inner])
    s = np.vstack([_loop(outer)[1], _loop(inner)[1] + n_out])
    return _triangulate(v, s, f"pq30a{_area(h):.8f}", [[0.5, 0.5]])


def _islands(h):
    a, sa = _loop([[0, 0], [0.45, 0], [0.45, 1], [0, 1]])
    b, sb = _loop([[0.55, 0], [1, 0], [1, 1], [0.55, 1]])
    return _triangulate(np.vstack([a, b]), np.vstack([sa, sb + 4]), f"pq30a{_area(h):.8f}")


def _delaunay(h, rng):
    """scipy's Delaunay triangulation of random points (the corners and a few on the sides)."""
    from scipy.spatial import Delaunay

    n = max(8, int(1.2 / (h * h)))
    inner = rng.uniform(0.01, 0.99, size=(n, 2))
    k = max(2, int(1.0 / h))
    side = np.sort(rng.uniform(0.05, 0.95, size=(4, k)), axis=1)
    edge = np.concatenate(
        [
            np.column_stack([side[0], np.zeros(k)]),
            np.column_stack([np.ones(k), side[1]]),
            np.column_stack([side[2], np.ones(k)]),
            np.column_stack([np.zeros(k), side[3]]),
        ]
    )
    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], edge, inner])
    tris = Delaunay(pts).simplices.astype(np.int64)
    # Qhull leaves flat cells along collinear hull points: drop them (the
    # side points then sit on a hull edge: keep only cells of positive area).
    area = _signed(pts, tris)
    tris = np.where((area < 0)[:, None], tris[:, ::-1], tris)
    tris = tris[np.abs(area) > 1e-12]
    used = np.unique(tris)
    if len(used) < len(pts) or _has_hanging_points(pts, tris):
        return _delaunay_interior_only(pts[4 + len(edge) :], rng)
    return pts, tris


def _has_hanging_points(pts, tris) -> bool:
    """A point on a boundary edge without being its end (Qhull's flat cells dropped)."""
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    b = u[cnt == 1]
    bv = np.unique(b)
    a, c = pts[b[:, 0]], pts[b[:, 1]]
    for v in bv:
        p = pts[v]
        cross = (c[:, 0] - a[:, 0]) * (p[1] - a[:, 1]) - (c[:, 1] - a[:, 1]) * (p[0] - a[:, 0])
        t = np.sum((p - a) * (c - a), axis=1) / np.sum((c - a) ** 2, axis=1)
        if np.any((np.abs(cross) < 1e-14) & (t > 1e-9) & (t < 1 - 1e-9)):
            return True
    return False


def _delaunay_interior_only(inner, rng):
    from scipy.spatial import Delaunay

    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], inner])
    tris = Delaunay(pts).simplices.astype(np.int64)
    area = _signed(pts, tris)
    return pts, np.where((area < 0)[:, None], tris[:, ::-1], tris)


def _pyvista_mesh(mesh) -> tuple[np.ndarray, np.ndarray, dict]:
    """Points, triangles and point arrays of a triangulated PyVista surface in z = 0."""
    tri = mesh.triangulate()
    faces = np.asarray(tri.faces).reshape(-1, 4)[:, 1:].astype(np.int64)
    pts = np.asarray(tri.points)[:, :2]
    area = _signed(pts.astype(np.float64), faces)
    faces = np.where((area < 0)[:, None], faces[:, ::-1], faces)
    data = {k: np.asarray(tri.point_data[k]).copy() for k in tri.point_data.keys()}
    return pts, faces, data


def _pv_plane(h, rng):
    """pv.Plane(...).triangulate(): float32 points, 2-component TextureCoordinates."""
    import pyvista as pv

    ni = max(2, round(float(rng.uniform(0.7, 1.4)) / h))
    nj = max(2, round(float(rng.uniform(0.7, 1.4)) / h))
    plane = pv.Plane(
        center=(0.5, 0.5, 0.0), direction=(0, 0, 1), i_size=1, j_size=1,
        i_resolution=ni, j_resolution=nj,
    )  # fmt: skip
    return _pyvista_mesh(plane)


def _pv_disc(h, rng):
    """pv.Disc(...).triangulate(): an annulus of quads cut in two, float32 points."""
    import pyvista as pv

    inner = float(rng.uniform(0.08, 0.3))
    r_res = max(1, round((0.5 - inner) / h))
    c_res = max(8, round(2 * np.pi * 0.5 / h))
    disc = pv.Disc(
        center=(0.5, 0.5, 0.0), inner=inner, outer=0.5, normal=(0, 0, 1), r_res=r_res, c_res=c_res
    )
    return _pyvista_mesh(disc)


def _gmsh(h, rng):
    """A gmsh mesh of the unit square, sometimes with a round hole, by a random algorithm."""
    import gmsh

    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("Mesh.RandomSeed", float(rng.random()))
        gmsh.option.setNumber("Mesh.Algorithm", float(rng.choice([1, 5, 6])))
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", h * float(rng.uniform(0.3, 1.0)))
        gmsh.model.add("fuzz")
        box = gmsh.model.occ.addRectangle(0, 0, 0, 1, 1)
        if rng.random() < 0.5:
            r = float(rng.uniform(0.08, 0.2))
            cx, cy = rng.uniform(0.3, 0.7, size=2)
            hole = gmsh.model.occ.addDisk(float(cx), float(cy), 0, r, r)
            gmsh.model.occ.cut([(2, box)], [(2, hole)])
        gmsh.model.occ.synchronize()
        gmsh.model.mesh.generate(2)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        _, _, nodes = gmsh.model.mesh.getElements(2)
    finally:
        gmsh.finalize()
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    pts = coords.reshape(-1, 3)[:, :2]
    tris = index[np.asarray(nodes[0], dtype=np.int64).reshape(-1, 3)]
    used = np.unique(tris)  # gmsh also lists the geometry's own points
    renum = np.full(len(pts), -1, dtype=np.int64)
    renum[used] = np.arange(len(used))
    pts, tris = pts[used], renum[tris]
    area = _signed(pts, tris)
    return pts, np.where((area < 0)[:, None], tris[:, ::-1], tris)


_OTHER_SWITCHES = ("pq20a{a}", "pq34a{a}", "pa{a}", "pYq28a{a}", "pDq30a{a}", "pq10a{a}")


def _triangle_other(h, rng):
    """Triangle with other switches than the project's pq30: poorer, finer, boundary kept."""
    sw = str(rng.choice(_OTHER_SWITCHES)).format(a=f"{_area(h):.8f}")
    if rng.random() < 0.5:
        v, s = _loop([[0, 0], [1, 0], [1, 1], [0, 1]])
        return _triangulate(v, s, sw)
    ring = _circle(0.5, 0.5, 0.15, 10)
    v = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], ring])
    s = np.vstack([_loop(v[:4])[1], _loop(ring)[1] + 4])
    return _triangulate(v, s, sw, [[0.5, 0.5]])


def _rotated(h, rng):
    """A square turned by a random angle (issue 17: a polyline along its side failed)."""
    ang = float(rng.uniform(5.0, 85.0)) * np.pi / 180.0
    c, s_ = np.cos(ang), np.sin(ang)
    box = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]) * 0.7
    v, s = _loop(box @ np.array([[c, s_], [-s_, c]]) + 0.5)
    return _triangulate(v, s, f"pq30a{_area(h):.8f}")


def make_mesh(kind: str, h: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 2), triangles (m, 3)) of a mesh of kind ``kind`` with edges about ``h``."""
    return make_mesh_data(kind, h, seed)[:2]


def make_mesh_data(kind: str, h: float, seed: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """As :func:`make_mesh`, with the point arrays the generator itself makes (PyVista's)."""
    rng = np.random.default_rng(seed)
    other = {
        "delaunay": _delaunay,
        "gmsh": _gmsh,
        "triangle_other": _triangle_other,
        "rotated": _rotated,
    }
    if kind in ("pv_plane", "pv_disc"):
        return (_pv_plane if kind == "pv_plane" else _pv_disc)(h, rng)
    if kind in other:
        return (*other[kind](h, rng), {})
    return (*_classic_mesh(kind, h, rng), {})


def _classic_mesh(kind: str, h: float, rng) -> tuple[np.ndarray, np.ndarray]:
    if kind == "uniform":
        return _square(h)
    if kind == "graded":
        return _graded(h, rng)
    if kind == "anisotropic":
        return _anisotropic(h, rng)
    if kind == "perturbed":
        return _perturbed(h, rng)
    if kind == "non_delaunay":
        return _non_delaunay(h, rng)
    if kind == "holes":
        return _holes(h, rng)
    if kind == "l_shape":
        return _l_shape(h)
    if kind == "annulus":
        return _annulus(h)
    if kind == "islands":
        return _islands(h)
    raise ValueError(f"unknown mesh kind {kind!r}")


def transform(xy: np.ndarray, name: str) -> np.ndarray:
    """Unit coordinates to the coordinates of transform ``name`` (3 columns, z = 0)."""
    scale, offset = _SCALE[name]
    out = np.zeros((len(xy), 3))
    out[:, :2] = np.asarray(xy, float) * scale + offset
    return out


# ----------------------------------------------------------------------------- curves
def make_curve(kind: str, u, mesh_xy=None, mesh_tris=None, h: float = 0.1):
    """(control points (k, 2) in unit coordinates, curve kind, closed) from numbers in [0, 1].

    ``u`` is a sequence of at least 24 numbers in [0, 1]; each kind reads the
    ones it needs, so a shrinking fuzzer moves the curve continuously.
    """
    u = np.asarray(u, dtype=np.float64)
    if kind == "open":
        n = 2 + int(u[0] * 3.999)
        return 0.1 + 0.8 * u[1 : 1 + 2 * n].reshape(n, 2), "spline", None
    if kind == "closed":
        cx, cy = 0.3 + 0.4 * u[0], 0.3 + 0.4 * u[1]
        rx, ry = 0.06 + 0.22 * u[2], 0.06 + 0.22 * u[3]
        k = 4 + int(u[4] * 9.999)
        a = 2 * np.pi * u[5] + np.linspace(0, 2 * np.pi, k, endpoint=False)
        wob = 1.0 + 0.3 * (u[6 : 6 + k] - 0.5)
        pts = np.column_stack([cx + rx * wob * np.cos(a), cy + ry * wob * np.sin(a)])
        return np.vstack([pts, pts[:1]]), "spline" if u[17] < 0.7 else "polyline", True
    if kind == "boundary":
        y0, y1, ym, xm = u[0], u[1], 0.2 + 0.6 * u[2], 0.3 + 0.4 * u[3]
        # Ends exactly on the square's sides, sometimes exactly at a corner.
        if u[4] < 0.15:
            y0 = 0.0 if u[5] < 0.5 else 1.0
        pts = np.array([[0.0, y0], [xm, ym], [1.0, y1]])
        if u[6] < 0.3:  # vertical instead
            pts = pts[:, ::-1].copy()
        return pts, "spline" if u[7] < 0.7 else "polyline", None
    if kind == "outside":
        n = 2 + int(u[0] * 3.999)
        return (
            -0.4 + 1.8 * u[1 : 1 + 2 * n].reshape(n, 2),
            "spline" if u[12] < 0.6 else "polyline",
            None,
        )
    if kind == "sharp":
        return _zigzag(u), "polyline", None
    if kind == "wiggly":
        n = 8 + int(u[0] * 24)
        x = np.linspace(0.1 + 0.2 * u[1], 0.9 - 0.2 * u[2], n)
        amp = h * (0.2 + 1.8 * u[3])
        wave = 0.5 + 0.3 * (u[4] - 0.5) + amp * np.sin(np.linspace(0, np.pi * n * (0.3 + u[5]), n))
        pts = np.column_stack([x, wave])
        if u[6] < 0.5:
            pts = pts[:, ::-1].copy()
        return pts, "spline", None
    if kind == "vertices":
        return _edge_walk(u, mesh_xy, mesh_tris), "polyline", None
    if kind == "through_vertices":  # a spline through mesh vertices near a line
        p0, p1 = 0.1 + 0.8 * u[:2], 0.1 + 0.8 * u[2:4]
        n = 2 + int(u[4] * 2.999)
        want = p0 + np.linspace(0, 1, n)[:, None] * (p1 - p0)
        d = np.sum((mesh_xy[None, :, :] - want[:, None, :]) ** 2, axis=2)
        pts = mesh_xy[np.argmin(d, axis=1)]
        return pts, "spline" if u[5] < 0.7 else "polyline", None
    if kind == "tangent":
        return _tangent_circle(u, mesh_xy, mesh_tris, h), "spline", True
    if kind == "hug":
        return _hugging(u, mesh_xy, mesh_tris, h)
    if kind == "corner":
        return _sharp_corner(u), "polyline", None
    if kind == "float32_line":
        return _float32_line(u, mesh_xy), "polyline", None
    if kind == "tiny":
        c = 0.2 + 0.6 * u[:2]
        ang = 2 * np.pi * u[2]
        length = h * (0.05 + 0.5 * u[3])
        d = 0.5 * length * np.array([np.cos(ang), np.sin(ang)])
        return np.array([c - d, c + d]), "spline", None
    raise ValueError(f"unknown curve kind {kind!r}")


def boundary_loops(xy, tris) -> list[np.ndarray]:
    """The boundary loops of a mesh as vertex ids, each with the domain on its left."""
    tris = np.asarray(tris, dtype=np.int64)
    if _signed(np.asarray(xy, float), tris).sum() < 0:
        tris = tris[:, ::-1]
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    b = e[cnt[inv.reshape(-1)] == 1]
    nxt = dict(zip(b[:, 0].tolist(), b[:, 1].tolist(), strict=True))
    loops, seen = [], set()
    for start in b[:, 0].tolist():
        if start in seen:
            continue
        loop, v = [], start
        while v not in seen:
            seen.add(v)
            loop.append(v)
            v = nxt[v]
        loops.append(np.array(loop))
    return loops


def _inward(xy, loop) -> np.ndarray:
    """Unit normals at the loop's vertices pointing into the domain (left of the loop)."""
    p = xy[loop]
    d = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    n = np.column_stack([-d[:, 1], d[:, 0]])
    return n / np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]


def _pick_loop(u, xy, tris) -> np.ndarray:
    loops = boundary_loops(xy, tris)
    return loops[int(u[0] * len(loops) * 0.999)]


def _tangent_circle(u, xy, tris, h) -> np.ndarray:
    """A circle touching the boundary (or a hole) at a boundary edge's midpoint, from inside.

    The gap is 0, 1e-3 h or 1e-2 h, or the circle pokes out by 1e-3 h.
    """
    loop = _pick_loop(u, xy, tris)
    k = int(u[1] * len(loop) * 0.999)
    a, b = xy[loop[k]], xy[loop[(k + 1) % len(loop)]]
    m = 0.5 * (a + b)
    t = (b - a) / np.linalg.norm(b - a)
    n = np.array([-t[1], t[0]])
    r = h * (1.0 + 3.0 * u[2])
    gap = h * (0.0, 1e-3, 1e-2, -1e-3)[int(u[3] * 3.999)]
    c = m + (r + gap) * n
    ang = 2 * np.pi * u[4] + np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
    pts = c + r * np.column_stack([np.cos(ang), np.sin(ang)])
    return np.vstack([pts, pts[:1]])


def _hugging(u, xy, tris, h):
    """A stretch of a boundary loop (outer or a hole's) moved into the domain by 0 to 0.3 h.

    At 0 it lies on the boundary (a closed one equal to a hole's boundary is
    the case of issue 17's zero-area cell).
    """
    loop = _pick_loop(u, xy, tris)
    gap = h * (0.0, 1e-3, 0.05, 0.3)[int(u[1] * 3.999)]
    p = xy[loop] + gap * _inward(xy, loop)
    closed = u[2] < 0.25 and len(loop) >= 3
    kind = "polyline" if u[3] < 0.6 else "spline"
    if closed:
        return np.vstack([p, p[:1]]), kind, True
    n = len(loop)
    start = int(u[4] * n * 0.999)
    count = max(2, min(n - 1, 2 + int(u[5] * n)))
    idx = (start + np.arange(count)) % n
    return p[idx], kind, None


def _sharp_corner(u) -> np.ndarray:
    """A polyline with one or two corners of 1 to 10 degrees (legs closer than the spacing)."""
    apex = 0.3 + 0.4 * u[:2]
    ang = 2 * np.pi * u[2]
    sharp = np.radians(1.0 + 9.0 * u[3])
    l1, l2 = 0.15 + 0.25 * u[4], 0.15 + 0.25 * u[5]
    a = apex + l1 * np.array([np.cos(ang), np.sin(ang)])
    b = apex + l2 * np.array([np.cos(ang + sharp), np.sin(ang + sharp)])
    pts = [a, apex, b]
    if u[6] < 0.4:  # a second corner, as sharp, at the far end
        back = ang + sharp + np.pi - np.radians(1.0 + 9.0 * u[7])
        pts.append(b + 0.8 * l1 * np.array([np.cos(back), np.sin(back)]))
    return np.array(pts)


def _float32_line(u, xy) -> np.ndarray:
    """A straight line sampled as VTK's line source does: k + 1 points, stored in float32.

    Sometimes along a side of the domain's box (then exactly on the boundary of
    an axis-parallel domain).
    """
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    if u[0] < 0.25:
        y = lo[1] if u[1] < 0.5 else hi[1]
        a, b = np.array([lo[0], y]), np.array([hi[0], y])
    else:
        a, b = lo + (hi - lo) * (0.05 + 0.9 * u[1:3]), lo + (hi - lo) * (0.05 + 0.9 * u[3:5])
    k = 1 + int(u[5] * 60)
    w = np.arange(k + 1)[:, None] / k
    return ((1.0 - w) * a + w * b).astype(np.float32).astype(np.float64)


def second_curve(kind: str, first: np.ndarray, u, h: float) -> np.ndarray:
    """A curve close to (``near``: the first moved sideways by 0.25 to 3 h) or across the first."""
    first = np.asarray(first, dtype=np.float64)
    if kind == "near":
        d = np.gradient(first, axis=0)
        n = np.column_stack([-d[:, 1], d[:, 0]])
        n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
        return first + h * (0.25 + 2.75 * u[8]) * (1 if u[9] < 0.5 else -1) * n
    mid = first[len(first) // 2]
    ang = np.pi * u[8]
    half = 0.3 * np.array([np.cos(ang), np.sin(ang)])
    return np.array([mid - half, mid + half])


def with_duplicates(pts: np.ndarray, u) -> np.ndarray:
    """Repeat a control point (a hand-drawn curve often has doubled clicks)."""
    k = int(u[22] * (len(pts) - 1e-9))
    return np.insert(pts, k, pts[k], axis=0)


def _zigzag(u) -> np.ndarray:
    """A polyline whose corners turn back by up to 177 degrees (angles down to 3)."""
    n = 3 + int(u[0] * 4.999)
    p = np.array([0.25 + 0.5 * u[1], 0.25 + 0.5 * u[2]])
    ang = 2 * np.pi * u[3]
    out = [p]
    for k in range(n - 1):
        length = 0.08 + 0.25 * u[4 + k]
        p = p + length * np.array([np.cos(ang), np.sin(ang)])
        out.append(p)
        sharp = np.radians(3.0 + 60.0 * u[12 + k])  # the angle between the pieces
        ang += (np.pi - sharp) * (1 if (k + int(u[20] * 2)) % 2 else -1)
    return np.clip(np.array(out), 0.02, 0.98)


def _edge_walk(u, xy, tris) -> np.ndarray:
    """A polyline along mesh edges through mesh vertices (never revisiting one)."""
    m = TriMesh(xy, tris)
    n_steps = 2 + int(u[0] * 7.999)
    v = int(u[1] * (len(xy) - 1))
    path = [v]
    heading = 2 * np.pi * u[2]
    for k in range(n_steps):
        nb = [w for w in m.neighbors(v) if w not in path]
        if not nb:
            break
        d = xy[nb] - xy[v]
        want = np.array([np.cos(heading), np.sin(heading)])
        v = nb[int(np.argmax(d @ want / np.linalg.norm(d, axis=1)))]
        path.append(v)
        heading += (u[3 + k] - 0.5) * 1.2
    if len(path) < 2:
        path.append(m.neighbors(path[0])[0])
    return xy[path].copy()


# ----------------------------------------------------------------------------- data
def data_arrays(points: np.ndarray, n_cells: int, seed: int) -> tuple[dict, dict]:
    """Point and cell arrays of every common type."""
    rng = np.random.default_rng(seed)
    n = len(points)
    x = points[:, 0] - points[:, 0].min()
    pd = {
        "f64": rng.standard_normal(n),
        "f32": rng.standard_normal(n).astype(np.float32),
        "i8": rng.integers(-100, 100, n).astype(np.int8),
        "i16": rng.integers(-1000, 1000, n).astype(np.int16),
        "i32": rng.integers(-(10**6), 10**6, n).astype(np.int32),
        "i64": np.arange(n, dtype=np.int64) * 3,
        "u8": rng.integers(0, 255, n).astype(np.uint8),
        "u16": rng.integers(0, 60000, n).astype(np.uint16),
        "u32": rng.integers(0, 2**31, n).astype(np.uint32),
        "u64": rng.integers(0, 2**40, n).astype(np.uint64),
        "vec3": rng.standard_normal((n, 3)),
        "tensor9": rng.standard_normal((n, 9)),
        "flag": rng.random(n) < 0.5,
        "linear": 2.0 * x,
    }
    cd = {
        "f64": rng.standard_normal(n_cells),
        "i32": np.arange(n_cells, dtype=np.int32),
        "u8": rng.integers(0, 255, n_cells).astype(np.uint8),
        "vec3": rng.standard_normal((n_cells, 3)).astype(np.float32),
        "tensor9": rng.standard_normal((n_cells, 9)),
        "flag": rng.random(n_cells) < 0.5,
    }
    return pd, cd


# ----------------------------------------------------------------------------- one case
@dataclass
class Case:
    """Everything that defines one fuzz case (reproducible from these fields alone)."""

    mesh: str
    h: float
    mesh_seed: int
    transform: str
    curve: str
    u: list
    options: dict = field(default_factory=dict)
    reverse: bool = False  # hand the mesh over clockwise
    then: str = ""  # a second insertion into the result: "near" or "cross" the first curve

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class Outcome:
    verdict: str  # valid, error, invalid, crash
    message: str = ""
    error_type: str = ""
    seconds: float = 0.0
    warnings: list = field(default_factory=list)
    known: str = ""  # the name of the known bug (KNOWN_BUGS) an invalid outcome matches
    result: object = field(default=None, repr=False)  # the InsertionResult of a valid run


#: Open engine bugs the checker exposes: (name, pattern of the checker's
#: message).  Each has a strict xfail reproducer in tests/test_known_bugs.py and
#: an entry under "Known failures (open)" in docs/robustness.md.
KNOWN_BUGS = (
    ("curve vertex off the curve", r"new point\) is \S+ from the curve"),
    ("curve end missing", r"neither an end of the curve nor on the domain boundary"),
    ("degenerate cell", r"is degenerate: smallest angle"),
    ("chain out of order", r"its chain does not follow the curve in order"),
)


def known_bug(message: str) -> str:
    """The name of the known bug an invalid result's message shows, or ``""``."""
    for name, pattern in KNOWN_BUGS:
        if re.search(pattern, message) is not None:
            return name
    return ""


def build(case: Case):
    """(points (n, 3), triangles, control points, Options) of ``case``."""
    points, tris, control, opts, _ = build_with_data(case)
    return points, tris, control, opts


def build_with_data(case: Case):
    """As :func:`build`, with the point arrays the mesh generator made."""
    xy, tris, extra = make_mesh_data(case.mesh, case.h, case.mesh_seed)
    ctrl, kind, closed = make_curve(case.curve, case.u, xy, tris, case.h)
    if case.u[23] < 0.15:
        ctrl = with_duplicates(ctrl, case.u)
    points = transform(xy, case.transform)
    control = transform(ctrl, case.transform)[:, :2]
    if case.reverse:
        tris = tris[:, ::-1].copy()
    opts = Options(kind=kind, closed=closed, **case.options)
    return points, np.ascontiguousarray(tris, dtype=np.int64), control, opts, extra


_ALLOWED_WARNINGS = (QualityWarning, CurveClippedWarning)


def run_case(case: Case) -> Outcome:
    """Run one case and classify it (see the module docstring)."""
    t0 = time.perf_counter()
    try:
        points, tris, control, opts, extra = build_with_data(case)
    except Exception as exc:  # a case the generators cannot build is not an engine failure
        return Outcome("error", f"case not built: {exc!r}", "BuildError")
    pd, cd = data_arrays(points, len(tris), case.mesh_seed)
    pd.update(extra)
    outcome = _insert_and_check(points, tris, control, opts, pd, cd, t0)
    if outcome.verdict != "valid" or not case.then:
        return outcome
    first, res = outcome.result, outcome.result
    second = second_curve(
        case.then, _curve_points(first), case.u, case.h * _SCALE[case.transform][0]
    )
    pts2, tris2 = res.points, res.triangles
    pd2 = {k: res.point_data[k] for k in pd}
    cd2 = {k: res.cell_data[k] for k in cd}
    opts2 = Options(kind="spline", **case.options)
    record = res.field_data["CurveEdges"]  # what insert_curve reads from the mesh
    outcome = _insert_and_check(pts2, tris2, second, opts2, pd2, cd2, t0, interfaces=record)
    if outcome.verdict == "valid":
        lost = lost_edges(first, outcome.result)
        if lost:
            msg = f"the second insertion lost {lost} of {len(first.curve_edges)} edges of the first"
            outcome = Outcome("invalid", msg, "LostInterface", outcome.seconds, outcome.warnings)
            outcome.known = known_bug(msg)
    return outcome


def _curve_points(res) -> np.ndarray:
    """The first chain of a result, as points (for the second curve's shape)."""
    return res.points[res.curve_point_ids[res.curve_lines[0]], :2]


def lost_edges(first, second) -> int:
    """Edges of the first result's curve no longer edges (by their end points' coordinates,
    or split at points on them) of the second result's mesh."""
    where = {tuple(p): i for i, p in enumerate(second.points[:, :2].tolist())}
    t = second.triangles
    edges = {
        tuple(sorted(e))
        for e in np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]).tolist()
    }
    constrained = {tuple(sorted(e)) for e in np.asarray(second.curve_edges).tolist()}
    lost = 0
    for a, b in np.asarray(first.curve_edges).tolist():
        ia = where.get(tuple(first.points[a, :2].tolist()))
        ib = where.get(tuple(first.points[b, :2].tolist()))
        if ia is None or ib is None:
            lost += 1
        elif tuple(sorted((ia, ib))) not in edges and not _split_on_curve(
            ia, ib, second, constrained
        ):
            lost += 1
    return lost


def _split_on_curve(ia, ib, res, constrained) -> bool:
    """Whether the segment ia-ib is split by a new curve vertex lying on it (a crossing:
    the exact crossing point rounded once, so on the segment to the checker's rounding)."""
    xy = res.points[:, :2]
    tol = ON_BOUNDARY_ULPS * 2.0**-52 * float(np.abs(xy).max())
    for c in res.curve_point_ids.tolist():
        if (min(ia, c), max(ia, c)) in constrained or c in (ia, ib):
            continue
        if (
            orient2d_array(xy[[ia]], xy[[ib]], xy[[c]])[0] == 0
            or within(xy[[c]], xy[[ia]], xy[[ib]], tol)[0]
        ):
            return True
    return False


def _insert_and_check(points, tris, control, opts, pd, cd, t0, interfaces=None) -> Outcome:
    before = (points.copy(), tris.copy(), {k: v.copy() for k, v in pd.items()})
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = run(
                points, tris, [control], opts, point_data=pd, cell_data=cd, interfaces=interfaces
            )
            _check(points, tris, control, opts, res, pd, cd, interfaces)
    except InvalidResultError as exc:
        out = Outcome("invalid", str(exc), type(exc).__name__, time.perf_counter() - t0)
        out.known = known_bug(str(exc))
        return out
    except CurveInsertError as exc:
        verdict = "error" if str(exc) else "invalid"
        return Outcome(verdict, str(exc), type(exc).__name__, time.perf_counter() - t0)
    except Exception as exc:
        detail = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        return Outcome("crash", detail, type(exc).__name__, time.perf_counter() - t0)
    finally:
        seconds = time.perf_counter() - t0
    if not (
        np.array_equal(points, before[0])
        and np.array_equal(tris, before[1])
        and all(np.array_equal(pd[k], v) for k, v in before[2].items())
    ):
        return Outcome("invalid", "the input was modified", "ModifiedInput", seconds)
    unexpected = [w for w in caught if not issubclass(w.category, _ALLOWED_WARNINGS)]
    kinds = sorted({w.category.__name__ for w in caught})
    if unexpected:
        w = unexpected[0]
        return Outcome("invalid", f"{w.category.__name__}: {w.message}", "Warning", seconds, kinds)
    return Outcome("valid", "", "", seconds, kinds, result=res)


def _check(points, tris, control, opts, res, pd, cd, interfaces=None) -> None:
    """The whole contract (every curve vertex on the curve to rounding, every kept
    interface intact), and the statistics."""
    curve = Curve(control, kind=opts.kind, closed=opts.closed)
    check_result(
        points,
        tris,
        res,
        in_point_data=pd,
        in_cell_data=cd,
        curve=curve,
        in_interfaces=interfaces,
    )
    if res.statistics["FinalVertices"] != len(res.points):
        raise InvalidResultError("FinalVertices differs from the number of output points")


def random_case(rng: np.random.Generator) -> Case:
    """A case drawn from ``rng`` (the benchmark's generator)."""
    mesh = str(rng.choice(MESH_KINDS))
    curve = str(rng.choice(CURVE_KINDS))
    h = float(rng.choice([0.05, 0.07, 0.1, 0.14]))
    opts: dict = {}
    r = rng.random()
    if r < 0.1:
        opts["length_scale_factor"] = float(rng.choice([0.5, 2.0]))
    elif r < 0.15:
        opts["min_angle"] = float(rng.choice([15.0, 30.0, 33.0]))
    elif r < 0.2:
        opts["equidistribution"] = "exact"
    elif r < 0.25:
        opts["smooth"] = False
    elif r < 0.28:
        opts["removal_factor"] = float(rng.choice([0.0, 1.0, 2.0]))
    return Case(
        mesh=mesh,
        h=h,
        mesh_seed=int(rng.integers(0, 2**31)),
        transform=str(rng.choice(TRANSFORMS, p=[0.6, 0.2, 0.2])),
        curve=curve,
        u=rng.random(24).round(6).tolist(),
        options=opts,
        reverse=bool(rng.random() < 0.1),
        then=str(rng.choice(THEN, p=[0.8, 0.1, 0.1])),
    )
