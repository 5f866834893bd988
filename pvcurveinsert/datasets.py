"""The paper's example meshes and curves (Zaide & Ollivier-Gooch, Examples 1-4).

Every mesh is a triangulation of the unit square [0, 1]² made with Shewchuk's
Triangle (the ``triangle`` package), whose quality Delaunay refinement is the
algorithm behind the paper's GRUMMP meshes too.  Triangle is deterministic: the
same switches give the same mesh, bit for bit.  All the unit-square meshes have
vertices at exactly (0, 0.5), (0.5, 0.5) and (1, 0.5), which the cubic of
Example 1 passes through: a degenerate case the engine must (and does) handle.
The switches of every mesh:

=================  ==============================================  ========  =========
name               Triangle switches                               vertices  min angle
=================  ==============================================  ========  =========
example1-coarse    ``pq34a0.01``                                   104       34.14°
example1-medium    ``pq30.25a0.0000973``                           8 314     30.25°
example1-fine      ``pq30.25a0.00002``                             40 009    30.25°
example2-coarse    graded, h_right = 0.098  (see below)            49        30.50°
example2-medium    graded, h_right = 0.0052                        8 228     30.01°
example2-fine      graded, h_right = 0.0025                        34 172    30.00°
example3-coarse    ``pq30a0.00136``                                616       30.51°
example3-medium    ``pq30a0.0000552``                              14 586    30.01°
example3-fine      ``pq30a0.000014``                               56 960    30.01°
example4-uniform   example1-coarse, interior vertices perturbed    104       3.10°
example4-graded    example2-coarse, interior vertices perturbed    49        2.74°
=================  ==============================================  ========  =========

Graded meshes (Example 2) follow the size field h(x) = h_right (1 + 8 (1 - x)),
smallest at the right edge x = 1 and nine times larger at x = 0: Triangle first
runs with ``pq30a<A(h(0))>``, then is re-run with ``rpq30a`` and a per-triangle
area bound A(h(centroid)) until every triangle meets its bound, where
A(h) = √3/4 h² is the area of the equilateral triangle of edge h.

The maple leaf of Example 3 lies inside the unit square with a margin of at
least 0.11 (x in [0.128, 0.872], y in [0.11, 0.89]), so its meshes are uniform
meshes of the unit square too.  Example 4 moves each interior vertex of the
coarse Example 1 and 2 meshes, in a seeded random order, by a random offset of
up to 0.8 times its shortest edge, rejecting any move that would leave a
triangle of its star with an angle below 2° (so every triangle stays CCW).

The coarse and medium meshes ship with the package (``pvcurveinsert/data``);
the fine ones are generated on demand, which needs the optional ``triangle``
package (``pip install triangle``; its licence is not free, so pvcurveinsert
does not depend on it).  ``examples/make_meshes.py`` regenerates the shipped
files.

Examples
--------
>>> from pvcurveinsert.datasets import example_curve, example_mesh
>>> mesh = example_mesh("example1-coarse")
>>> mesh.n_points
104
>>> points, kind = example_curve("example1")
>>> kind
'spline'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pyvista as pv

TRIANGLE_HINT = "install the 'examples' extra: pip install triangle"

# Example 2: h(x) = h_right * (1 + GRADING * (1 - x)).
GRADING = 8.0
GRADED_MIN_ANGLE = "30"
MAX_REFINEMENT_ROUNDS = 50

# Example 4: move interior vertices by up to this fraction of their shortest edge ...
PERTURB_AMPLITUDE = 0.8
# ... but never below this angle, so every triangle stays safely counter-clockwise.
PERTURB_FLOOR_DEGREES = 2.0


@dataclass(frozen=True)
class _Recipe:
    """How one example mesh is made."""

    how: str  # "uniform" | "graded" | "perturbed"
    switches: str = ""  # Triangle switches (uniform)
    h_right: float = 0.0  # smallest size (graded)
    base: str = ""  # mesh to perturb (perturbed)
    seed: int = 0  # random seed (perturbed)
    shipped: bool = True


_MESHES: dict[str, _Recipe] = {
    "example1-coarse": _Recipe("uniform", switches="pq34a0.01"),
    "example1-medium": _Recipe("uniform", switches="pq30.25a0.0000973"),
    "example1-fine": _Recipe("uniform", switches="pq30.25a0.00002", shipped=False),
    "example2-coarse": _Recipe("graded", h_right=0.098),
    "example2-medium": _Recipe("graded", h_right=0.0052),
    "example2-fine": _Recipe("graded", h_right=0.0025, shipped=False),
    "example3-coarse": _Recipe("uniform", switches="pq30a0.00136"),
    "example3-medium": _Recipe("uniform", switches="pq30a0.0000552"),
    "example3-fine": _Recipe("uniform", switches="pq30a0.000014", shipped=False),
    "example4-uniform": _Recipe("perturbed", base="example1-coarse", seed=4),
    "example4-graded": _Recipe("perturbed", base="example2-coarse", seed=4),
}

_CURVES = {"example1": "spline", "maple-leaf": "polyline"}

# The cubic of Examples 1, 2 and 4.
EXAMPLE1_CONTROL_POINTS = ((0.0, 0.5), (0.3, 0.4), (0.7, 0.6), (1.0, 0.5))

# Table 1 of the paper, keyed like the statistics in the result's field data.
# ``None`` where the published table has no (legible) value.  Refinement counts
# come from the text (none in Examples 1 and 2; 11, 7, 3 in Example 3).  Row
# "2 - Coarse" prints 35 under Final Verts, but 49 - 7 + 8 = 50 and 35 is its
# unchanged count shifted one column, so Final Verts is left out.  Example 1
# coarse has 104 vertices by the text of section 4.1.
_TABLE1_KEYS = (
    "InitialVertices",
    "InitialMinAngle",
    "Removed",
    "Inserted",
    "Smoothed",
    "RefinementPoints",
    "FinalVertices",
    "FinalMinAngle",
    "UnchangedVertices",
)
_TABLE1_ROWS = {
    "example1-coarse": (104, 34.02, 7, 11, 2, 0, None, 33.31, None),
    "example1-medium": (8315, 30.24, 71, 112, 42, 0, 8356, 30.01, 8202),
    "example1-fine": (None, 30.24, None, 253, 110, 0, 40411, 30.04, 40048),
    "example2-coarse": (49, 30.40, 7, 8, 7, 0, None, 30.18, 35),
    "example2-medium": (None, None, None, 107, 51, 0, 8287, 29.04, 8129),
    "example2-fine": (33952, 30.06, 214, 316, 117, 0, 34054, 30.06, 33621),
    "example3-coarse": (614, 30.01, 66, 125, 80, 11, 697, 25.84, 468),
    "example3-medium": (14601, 30.07, 356, 560, 296, 7, 14843, 26.63, 13949),
    "example3-fine": (57077, 30.30, 719, 1105, 640, 3, 57499, 26.78, 55770),
}
PAPER_TABLE1: dict[str, dict[str, float | int]] = {
    name: {key: value for key, value in zip(_TABLE1_KEYS, row, strict=True) if value is not None}
    for name, row in _TABLE1_ROWS.items()
}
"""The paper's Table 1 by mesh name: statistic name -> published value."""

_UNIT_SQUARE = {
    "vertices": np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
    "segments": np.array([[0, 1], [1, 2], [2, 3], [3, 0]]),
}


class ExampleCurve(NamedTuple):
    """Control points of an example curve and how to interpret them."""

    points: np.ndarray
    kind: str


def mesh_names() -> tuple[str, ...]:
    """Names accepted by :func:`example_mesh`.

    Examples
    --------
    >>> "example3-coarse" in mesh_names()
    True
    """
    return tuple(_MESHES)


def curve_names() -> tuple[str, ...]:
    """Names accepted by :func:`example_curve`.

    Examples
    --------
    >>> curve_names()
    ('example1', 'maple-leaf')
    """
    return tuple(_CURVES)


def is_shipped(name: str) -> bool:
    """Whether mesh ``name`` ships with the package (else it needs ``triangle``).

    Examples
    --------
    >>> is_shipped("example1-coarse"), is_shipped("example1-fine")
    (True, False)
    """
    return _recipe(name).shipped


def example_mesh(name: str) -> pv.UnstructuredGrid:
    """One of the paper's input meshes, as a triangle grid in the plane z = 0.

    Parameters
    ----------
    name : str
        One of :func:`mesh_names`: ``"example1-coarse"``, ``"example1-medium"``,
        ``"example1-fine"``, the same for ``example2`` and ``example3``, and
        ``"example4-uniform"``, ``"example4-graded"``.  See the module
        docstring for the Triangle switches behind each.

    Returns
    -------
    pyvista.UnstructuredGrid
        A fresh grid of ``VTK_TRIANGLE`` cells, all counter-clockwise.

    Raises
    ------
    ValueError
        For an unknown name.
    ImportError
        For a fine mesh when the optional ``triangle`` package is missing.

    Examples
    --------
    >>> example_mesh("example2-coarse").n_points
    49
    """
    recipe = _recipe(name)
    if recipe.shipped:
        return pv.read(_data_file(f"{name}.vtu"))
    points, triangles = _generated(name)
    return triangle_grid(points, triangles)


def example_curve(name: str) -> ExampleCurve:
    """Control points of one of the paper's curves and their ``kind``.

    Parameters
    ----------
    name : str
        ``"example1"``: the cubic spline through (0, 0.5), (0.3, 0.4),
        (0.7, 0.6), (1, 0.5) of Examples 1, 2 and 4 (kind ``"spline"``, open).
        ``"maple-leaf"``: the closed polyline of 33 straight lines of Example 3
        (kind ``"polyline"``); its first point is repeated at the end, so
        ``insert_curve(..., closed=None)`` treats it as closed.

    Returns
    -------
    ExampleCurve
        ``(points, kind)`` with ``points`` an ``(n, 2)`` float64 array.

    Examples
    --------
    >>> points, kind = example_curve("maple-leaf")
    >>> points.shape, kind
    ((34, 2), 'polyline')
    """
    if name not in _CURVES:
        msg = f"unknown example curve {name!r}; choose from {', '.join(_CURVES)}"
        raise ValueError(msg)
    if name == "example1":
        points = np.array(EXAMPLE1_CONTROL_POINTS, dtype=np.float64)
    else:
        points = maple_leaf()
        points = np.vstack([points, points[:1]])
    return ExampleCurve(points, _CURVES[name])


def example_inputs(name: str) -> tuple[pv.UnstructuredGrid, ExampleCurve]:
    """The mesh and the curve of one run of the paper, by mesh name.

    Example 3 meshes get the maple leaf, all others the cubic of Example 1.

    Examples
    --------
    >>> mesh, (points, kind) = example_inputs("example3-coarse")
    >>> mesh.n_points, kind
    (616, 'polyline')
    """
    curve = "maple-leaf" if name.startswith("example3") else "example1"
    return example_mesh(name), example_curve(curve)


def maple_leaf() -> np.ndarray:
    """The 33 corners of the maple leaf (``data/maple_leaf.csv``), counter-clockwise.

    The leaf is symmetric about x = 0.5: a pointed top lobe, two side lobes and
    two lower lobes with teeth, and a stem 0.03 wide and 0.18 long.

    Examples
    --------
    >>> maple_leaf().shape
    (33, 2)
    """
    with _data_file("maple_leaf.csv").open("r", encoding="utf-8") as f:
        return np.loadtxt(f, delimiter=",", skiprows=1, dtype=np.float64)


def generate_mesh(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Make mesh ``name`` from scratch with Triangle (needs the ``triangle`` package).

    Returns
    -------
    points : (n, 2) float64
    triangles : (m, 3) int64, counter-clockwise

    Examples
    --------
    >>> points, triangles = generate_mesh("example1-coarse")
    >>> len(points), len(triangles)
    (104, 174)
    """
    points, triangles = _generated(name)
    return points.copy(), triangles.copy()


def triangle_grid(points: np.ndarray, triangles: np.ndarray) -> pv.UnstructuredGrid:
    """A PyVista grid of ``triangles`` on 2D ``points`` lifted to z = 0.

    Examples
    --------
    >>> triangle_grid(np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0, 1, 2]])).n_cells
    1
    """
    xyz = np.zeros((len(points), 3))
    xyz[:, :2] = points
    cells = np.asarray(triangles, dtype=np.int64)
    return pv.UnstructuredGrid({pv.CellType.TRIANGLE: cells}, xyz)


def perturb_interior(
    points: np.ndarray, triangles: np.ndarray, *, seed: int, amplitude: float = PERTURB_AMPLITUDE
) -> np.ndarray:
    """Randomly move the interior vertices of a triangulation, keeping it valid.

    Vertices are visited in a seeded random order; each moves by a random offset
    (uniform in a disc of radius ``amplitude`` × its shortest edge) unless that
    would give a triangle of its star an angle below 2°.  Boundary vertices stay.

    Examples
    --------
    >>> points, triangles = generate_mesh("example1-coarse")
    >>> moved = perturb_interior(points, triangles, seed=1)
    >>> bool((moved != points).any())
    True
    """
    rng = np.random.default_rng(seed)
    n = len(points)
    # Only Generator.random is used: its stream is the most stable across numpy versions.
    order = np.argsort(rng.random(n), kind="stable")
    draws = rng.random((n, 2))
    moved = np.array(points, dtype=np.float64, copy=True)
    tris = np.asarray(triangles, dtype=np.int64)
    stars = _stars(tris, n)
    shortest = _shortest_edges(moved, tris)
    interior = ~_boundary_vertices(tris, n)
    for v in order.tolist():
        if not interior[v]:
            continue
        radius = amplitude * shortest[v] * math.sqrt(draws[v, 0])
        phi = 2.0 * math.pi * draws[v, 1]
        old = moved[v].copy()
        moved[v] = old + radius * np.array([math.cos(phi), math.sin(phi)])
        if _min_angle(moved, tris[stars[v]]) < PERTURB_FLOOR_DEGREES:
            moved[v] = old
    return moved


# ---------------------------------------------------------------------------
# Generation with Triangle


@lru_cache(maxsize=4)
def _generated(name: str) -> tuple[np.ndarray, np.ndarray]:
    # Cached: the fine meshes take a moment; callers get copies or fresh grids.
    recipe = _recipe(name)
    if recipe.how == "perturbed":
        points, triangles = _generated(recipe.base)
        return perturb_interior(points, triangles, seed=recipe.seed), triangles
    tr = _import_triangle(name)
    if recipe.how == "uniform":
        out = tr.triangulate(_UNIT_SQUARE, recipe.switches)
    else:
        out = _graded(tr, recipe.h_right)
    return out["vertices"].astype(np.float64), out["triangles"].astype(np.int64)


def _graded(tr, h_right: float) -> dict:
    """Refine with Triangle until every triangle meets the graded area bound."""

    def max_area(x):
        h = h_right * (1.0 + GRADING * (1.0 - x))
        return math.sqrt(3.0) / 4.0 * h * h

    out = tr.triangulate(_UNIT_SQUARE, f"pq{GRADED_MIN_ANGLE}a{max_area(0.0):.12f}")
    for _ in range(MAX_REFINEMENT_ROUNDS):
        v, t = out["vertices"], out["triangles"]
        bound = max_area(v[t].mean(axis=1)[:, 0])
        if (_areas(v, t) <= bound).all():
            return out
        mesh = {"vertices": v, "triangles": t, "segments": out["segments"]}
        mesh["triangle_max_area"] = bound
        out = tr.triangulate(mesh, f"rpq{GRADED_MIN_ANGLE}a")
    msg = f"graded mesh with h_right={h_right} did not converge in {MAX_REFINEMENT_ROUNDS} rounds"
    raise RuntimeError(msg)


def _import_triangle(name: str):
    try:
        import triangle
    except ImportError as exc:
        msg = f"example mesh {name!r} is generated with Triangle, not installed; {TRIANGLE_HINT}"
        raise ImportError(msg) from exc
    return triangle


# ---------------------------------------------------------------------------
# Small geometric helpers


def _recipe(name: str) -> _Recipe:
    if name not in _MESHES:
        msg = f"unknown example mesh {name!r}; choose from {', '.join(_MESHES)}"
        raise ValueError(msg)
    return _MESHES[name]


def _data_file(filename: str) -> Path:
    # A plain path: the package is always installed as files (editable or wheel).
    return Path(__file__).with_name("data") / filename


def _areas(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    p = points[triangles]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def _min_angle(points: np.ndarray, triangles: np.ndarray) -> float:
    """Smallest angle (degrees) of the triangles; 0 for an inverted one."""
    if (_areas(points, triangles) <= 0.0).any():
        return 0.0
    p = points[triangles]
    best = 180.0
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        w = p[:, (i + 2) % 3] - p[:, i]
        cos = (u * w).sum(axis=1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        best = min(best, float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).min()))
    return best


def _stars(triangles: np.ndarray, n: int) -> list[np.ndarray]:
    """For each vertex, the ids of the triangles around it."""
    flat = triangles.reshape(-1)
    order = np.argsort(flat, kind="stable")
    bounds = np.searchsorted(flat[order], np.arange(n + 1))
    return [order[bounds[v] : bounds[v + 1]] // 3 for v in range(n)]


def _shortest_edges(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    length = np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)
    shortest = np.full(len(points), np.inf)
    np.minimum.at(shortest, edges[:, 0], length)
    np.minimum.at(shortest, edges[:, 1], length)
    return shortest


def _boundary_vertices(triangles: np.ndarray, n: int) -> np.ndarray:
    """Vertices on an edge that only one triangle has."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = np.sort(edges, axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    on_boundary = np.zeros(n, dtype=bool)
    on_boundary[unique[counts == 1].reshape(-1)] = True
    return on_boundary
