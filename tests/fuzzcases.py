"""Random meshes and curves for the robustness fuzzing, and the verdict on one case.

Shared by ``tests/test_fuzz.py`` (hypothesis draws the parameters, so failures
shrink) and ``benchmarks/fuzz.py`` (a seeded numpy generator draws them, so
thousands of cases run within a time budget).  Every builder is a plain
function of explicit numbers: a case is reproduced from its parameters alone.

A case is built in unit coordinates (the domains live in [0, 1]^2) and then
moved by a *transform* -- far from the origin or shrunk to 1e-6 -- together
with its curve.  :func:`run_case` runs the engine and classifies the outcome:

``valid``      the result passes :func:`~pvcurveinsert.core.validate.check_result`
               and the input arrays are unchanged;
``error``      a :class:`CurveInsertError` (not an engine bug) with a message;
``invalid``    an :class:`InvalidResultError`, a modified input, or an
               unexpected warning (e.g. numpy's invalid-value warning);
``crash``      any other exception.
"""

from __future__ import annotations

import math
import time
import traceback
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np
import triangle

from pvcurveinsert.core import names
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
from pvcurveinsert.core.validate import InvalidResultError, check_result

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
)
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


def make_mesh(kind: str, h: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 2), triangles (m, 3)) of a mesh of kind ``kind`` with edges about ``h``."""
    rng = np.random.default_rng(seed)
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
    if kind == "tiny":
        c = 0.2 + 0.6 * u[:2]
        ang = 2 * np.pi * u[2]
        length = h * (0.05 + 0.5 * u[3])
        d = 0.5 * length * np.array([np.cos(ang), np.sin(ang)])
        return np.array([c - d, c + d]), "spline", None
    raise ValueError(f"unknown curve kind {kind!r}")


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

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class Outcome:
    verdict: str  # valid, error, invalid, crash
    message: str = ""
    error_type: str = ""
    seconds: float = 0.0
    warnings: list = field(default_factory=list)


def build(case: Case):
    """(points (n, 3), triangles, control points, Options) of ``case``."""
    xy, tris = make_mesh(case.mesh, case.h, case.mesh_seed)
    ctrl, kind, closed = make_curve(case.curve, case.u, xy, tris, case.h)
    if case.u[23] < 0.15:
        ctrl = with_duplicates(ctrl, case.u)
    points = transform(xy, case.transform)
    control = transform(ctrl, case.transform)[:, :2]
    if case.reverse:
        tris = tris[:, ::-1].copy()
    opts = Options(kind=kind, closed=closed, **case.options)
    return points, np.ascontiguousarray(tris, dtype=np.int64), control, opts


_ALLOWED_WARNINGS = (QualityWarning, CurveClippedWarning)


def run_case(case: Case) -> Outcome:
    """Run one case and classify it (see the module docstring)."""
    t0 = time.perf_counter()
    try:
        points, tris, control, opts = build(case)
    except Exception as exc:  # a case the generators cannot build is not an engine failure
        return Outcome("error", f"case not built: {exc!r}", "BuildError")
    pd, cd = data_arrays(points, len(tris), case.mesh_seed)
    before = (points.copy(), tris.copy(), {k: v.copy() for k, v in {**pd}.items()})
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = run(points, tris, [control], opts, point_data=pd, cell_data=cd)
            _check(points, tris, control, opts, res, pd, cd)
    except InvalidResultError as exc:
        return Outcome("invalid", str(exc), type(exc).__name__, time.perf_counter() - t0)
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
    return Outcome("valid", "", "", seconds, kinds)


def _check(points, tris, control, opts, res, pd, cd) -> None:
    curve = Curve(control, kind=opts.kind, closed=opts.closed)
    check_result(points, tris, res, in_point_data=pd, in_cell_data=cd)
    _check_near_curve(res, curve)
    st = res.statistics
    if st["FinalVertices"] != len(res.points):
        raise InvalidResultError("FinalVertices differs from the number of output points")
    status = res.point_data[names.POINT_STATUS]
    if (status[res.curve_point_ids] != names.ON_CURVE).any():
        raise InvalidResultError("a curve vertex does not have PointStatus 2")


def _check_near_curve(res, curve) -> None:
    """Curve vertices lie on the curve, up to the insertion's snapping (0.05 LS).

    The one exception is an existing vertex lying exactly on the segment
    between two curve points (the recovery splits the segment there): it is
    as far from the curve as that chord is, and is checked to be on it.
    """
    ls = res.curve_point_data[names.LENGTH_SCALE]
    tol = 0.06 * float(ls.max())
    xy = res.points[:, :2]
    for line in res.curve_lines:
        ids = res.curve_point_ids[line]
        _, d = curve.closest(xy[ids])
        for k in np.flatnonzero(d > tol).tolist():
            inner = 0 < k < len(ids) - 1
            if not inner or orient2d_array(xy[ids[[k - 1]]], xy[ids[[k]]], xy[ids[[k + 1]]])[0]:
                msg = f"a curve vertex is {d[k]:.3g} from the curve (limit {tol:.3g})"
                raise InvalidResultError(msg)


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
    )
