"""Scaling benchmark: ``insert_curve`` against remeshing from scratch and a deep copy.

For uniform Triangle meshes of the unit square (about 40 k, 250 k and 1 M
vertices by default; 10 k with ``--sizes``) and two curves -- the paper's
Example 1 cubic and a closed spline circle of radius 0.3 -- it measures,
side by side in one run (median of several repetitions):

* ``pvcurveinsert.insert_curve`` end to end, PyVista mesh in -> PyVista mesh
  out with all arrays attached, and its time per stage;
* Shewchuk's Triangle remeshing the square from scratch with the curve as
  segments, at the input's size (``triangle.triangulate`` with ``p``, ``q30``
  and the area constraint the input was made with) -- the alternative of the
  paper's Fig. 7;
* ``mesh.copy(deep=True)``, the floor for anything that touches every cell;
* the growth of peak resident memory of each, in a separate process, and
  the time of that one call there (a first call on a freshly loaded mesh),
  reported beside the warm medians;
* if the optional ``cgal`` package is installed (``pip install cgal``; never
  needed by the tests), CGAL's bare constraint insertion of the same curve
  vertices, one ``insert_constraint`` per curve edge, into its constrained
  Delaunay triangulation of the same points: time per curve vertex, beside
  our band work per curve vertex;
* the unchanged-vertex fraction and the final minimum angle of each result.

It prints markdown tables and a summary of the targets of issue 15 (PASS or
FAIL each), and writes a JSON file and a log-log plot::

    python benchmarks/scaling.py                      # 40 k, 250 k, 1 M (~5-8 minutes)
    python benchmarks/scaling.py --sizes 10000 40000  # a quick look

Generated meshes are cached in ``benchmarks/.cache/``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyvista as pv
import triangle
import vtk

import pvcurveinsert
from pvcurveinsert.core import names, pipeline
from pvcurveinsert.core.pages import batch_process
from pvcurveinsert.core.quality import min_angles

HERE = Path(__file__).resolve().parent
CACHE = HERE / ".cache"
SIZES = (40_000, 250_000, 1_000_000)
REPS = {10_000: 7, 40_000: 7, 250_000: 5, 1_000_000: 5}
# The engine's stages (their names are the keys of ``InsertionResult.timings``).
BAND_STAGES = tuple(s.name for s in pipeline.STAGES if s.run is not None)
STAGES = tuple(s.name for s in pipeline.STAGES)
METHODS = ("insert", "triangle", "copy")


# --------------------------------------------------------------------------- inputs


def cubic() -> np.ndarray:
    """The paper's Example 1 cubic (it passes exactly through (0.5, 0.5))."""
    return np.array([[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]])


def circle() -> np.ndarray:
    """Closed spline through 16 points of the circle of radius 0.3 about (0.5, 0.5)."""
    a = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
    pts = np.column_stack([0.5 + 0.3 * np.cos(a), 0.5 + 0.3 * np.sin(a)])
    return np.vstack([pts, pts[:1]])


CURVES = {"cubic": cubic, "circle": circle}


def area_constraint(n: int) -> float:
    """Triangle's ``a`` for about ``n`` vertices (a q30 mesh of the unit square
    has about 0.8 / a of them)."""
    return 0.8 / n


def switches(n: int) -> str:
    return f"pq30a{area_constraint(n):.12f}"


def _square() -> tuple[np.ndarray, np.ndarray]:
    box = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    return box, np.array([[0, 1], [1, 2], [2, 3], [3, 0]])


def square_mesh(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Points (k, 3) and triangles of Triangle's mesh of the unit square, cached."""
    path = CACHE / f"square-{n}.npz"
    if path.exists():
        data = np.load(path)
        return data["points"], data["triangles"]
    box, seg = _square()
    out = triangle.triangulate({"vertices": box, "segments": seg}, switches(n))
    xy = out["vertices"]
    points = np.column_stack([xy, np.zeros(len(xy))])
    tris = out["triangles"].astype(np.int64)
    CACHE.mkdir(exist_ok=True)
    np.savez(path, points=points, triangles=tris)
    return points, tris


def square_mesh_small() -> tuple[np.ndarray, np.ndarray]:
    """A few hundred vertices (not cached): for warming up."""
    box, seg = _square()
    out = triangle.triangulate({"vertices": box, "segments": seg}, "pq30a0.004")
    return np.column_stack([out["vertices"], np.zeros(len(out["vertices"]))]), out["triangles"]


def pyvista_mesh(points: np.ndarray, tris: np.ndarray) -> pv.UnstructuredGrid:
    """The input as a simulation would hand it over: a point and a cell array."""
    mesh = pv.UnstructuredGrid({pv.CellType.TRIANGLE: tris}, points)
    mesh.point_data["pressure"] = np.sin(3.0 * points[:, 0]) * np.cos(2.0 * points[:, 1])
    mesh.cell_data["material"] = np.ones(len(tris), dtype=np.int32)
    return mesh


def input_nbytes(mesh: pv.UnstructuredGrid) -> int:
    """Bytes of the input's arrays: points, cells (connectivity, offsets, types), data."""
    total = mesh.points.nbytes + mesh.cell_connectivity.nbytes + mesh.cell_offsets.nbytes
    total += mesh.celltypes.nbytes
    total += sum(mesh.point_data[k].nbytes for k in mesh.point_data.keys())
    total += sum(mesh.cell_data[k].nbytes for k in mesh.cell_data.keys())
    return int(total)


# --------------------------------------------------------------------------- methods


def run_insert(mesh: pv.UnstructuredGrid, control: np.ndarray):
    """``insert_curve`` end to end; (output, result, seconds).

    Inside :func:`~pvcurveinsert.core.pages.batch_process`, as the command
    line runs it (a script owns its process; the library alone changes none).
    """
    with batch_process():
        t = time.perf_counter()
        out, result = pvcurveinsert.insert_curve(mesh, control, return_result=True)
        return out, result, time.perf_counter() - t


def triangle_input(curve_xy: np.ndarray, closed: bool) -> dict:
    """The unit square with the curve's vertices and edges as segments.

    Curve vertices on the square's sides split those sides, so the boundary
    stays a chain of segments through them.
    """
    box, _ = _square()
    on_side = _on_boundary(curve_xy)
    boundary = np.vstack([box, curve_xy[on_side]])
    order = np.argsort(_perimeter_parameter(boundary), kind="stable")
    ring = order.tolist()
    vertices = np.vstack([boundary, curve_xy[~on_side]])
    ids = np.empty(len(curve_xy), dtype=np.int64)
    ids[np.flatnonzero(on_side)] = 4 + np.arange(int(on_side.sum()))
    ids[np.flatnonzero(~on_side)] = len(boundary) + np.arange(int((~on_side).sum()))
    segs = [[ring[i], ring[(i + 1) % len(ring)]] for i in range(len(ring))]
    chain = np.append(ids, ids[0]) if closed else ids
    segs += np.column_stack([chain[:-1], chain[1:]]).tolist()
    return {"vertices": vertices, "segments": np.asarray(segs, dtype=np.int32)}


def _on_boundary(xy: np.ndarray) -> np.ndarray:
    return (xy[:, 0] == 0.0) | (xy[:, 0] == 1.0) | (xy[:, 1] == 0.0) | (xy[:, 1] == 1.0)


def _perimeter_parameter(xy: np.ndarray) -> np.ndarray:
    """Position along the square's boundary, counter-clockwise from (0, 0)."""
    x, y = xy[:, 0], xy[:, 1]
    return np.select(
        [(y == 0.0) & (x < 1.0), (x == 1.0) & (y < 1.0), (y == 1.0) & (x > 0.0)],
        [x, 1.0 + y, 3.0 - x],
        default=4.0 - y,
    )


def run_triangle(geometry: dict, n: int):
    """Triangle's remesh from scratch; (output dict, seconds)."""
    t = time.perf_counter()
    out = triangle.triangulate(geometry, switches(n))
    return out, time.perf_counter() - t


def run_copy(mesh: pv.UnstructuredGrid):
    t = time.perf_counter()
    out = mesh.copy(deep=True)
    return out, time.perf_counter() - t


def cgal_triangulation(points: np.ndarray):
    """CGAL's constrained Delaunay triangulation of ``points`` (None without ``cgal``)."""
    try:
        from CGAL.CGAL_Kernel import Point_2
        from CGAL.CGAL_Triangulation_2 import Constrained_Delaunay_triangulation_2
    except ImportError:
        return None
    cdt = Constrained_Delaunay_triangulation_2()
    cdt.insert([Point_2(float(x), float(y)) for x, y in points[:, :2]])
    return cdt


def run_cgal(cdt, curve_xy: np.ndarray, closed: bool) -> float:
    """Seconds to insert the curve's vertices and edges as constraints into ``cdt``
    (modified): each vertex located from a face of the previous one (as our
    placement walks from the previous sample's cell), then the edge between the two
    vertex handles constrained; the points are made before the clock starts."""
    from CGAL.CGAL_Kernel import Point_2

    pts = [Point_2(float(x), float(y)) for x, y in curve_xy[:, :2]]
    t = time.perf_counter()
    first = prev = cdt.insert(pts[0])
    for p in pts[1:]:
        v = cdt.insert(p, cdt.incident_faces(prev).next())
        cdt.insert_constraint(prev, v)
        prev = v
    if closed:
        cdt.insert_constraint(prev, first)
    return time.perf_counter() - t


def unchanged_fraction(in_xy: np.ndarray, out_xy: np.ndarray) -> float:
    """Fraction of the input vertices found, bit for bit, among the output's."""
    a = np.ascontiguousarray(in_xy[:, :2]).view(np.complex128).ravel()
    b = np.ascontiguousarray(out_xy[:, :2]).view(np.complex128).ravel()
    return float(np.isin(a, b).mean())


# --------------------------------------------------------------------------- memory


def _status_kib(key: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    raise KeyError(key)


def child(method: str, n: int, curve: str) -> dict:
    """Peak RSS growth (bytes) of one method in this process: the peak is reset
    (``/proc/self/clear_refs``) after imports and loading the input.  The call's
    time is that of a first call on the mesh, as a script or ParaView makes it."""
    points, tris = square_mesh(n)
    mesh = pyvista_mesh(points, tris)
    geometry = None
    tiny = pyvista_mesh(*square_mesh_small())
    pvcurveinsert.insert_curve(tiny, CURVES[curve]())  # lazy imports happen before the reset
    if method == "triangle":
        _, res, _ = run_insert(mesh, CURVES[curve]())  # only for the curve's vertices
        geometry = triangle_input(res.curve_points[:, :2], curve == "circle")
        del res
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # reset VmHWM to the current RSS
    base = _status_kib("VmRSS")
    t = time.perf_counter()
    if method == "insert":
        with batch_process():
            out = pvcurveinsert.insert_curve(mesh, CURVES[curve]())
    elif method == "triangle":
        out = run_triangle(geometry, n)[0]
    else:
        out = run_copy(mesh)[0]
    seconds = time.perf_counter() - t
    peak = _status_kib("VmHWM")
    del out
    return {
        "rss_growth": 1024 * (peak - base),
        "input_bytes": input_nbytes(mesh),
        "first_s": seconds,
    }


def measure_rss(method: str, n: int, curve: str) -> dict:
    """Run :func:`child` in a fresh interpreter."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", method, str(n), curve]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- one size


def bench(n: int, curve: str, reps: int, memory: bool = True, cgal: bool = True) -> dict:
    """All measurements for one mesh size and one curve; a row of the table.

    Each repetition runs the methods one after the other (insert, Triangle,
    copy): the medians compare minutes of the same load."""
    points, tris = square_mesh(n)
    mesh = pyvista_mesh(points, tris)
    control = CURVES[curve]()
    run_insert(mesh, control)  # warm-up: lazy imports, allocator
    t_ins, t_tri, t_copy, t_eng, stage = [], [], [], [], {s: [] for s in STAGES}
    geometry = None
    for _ in range(reps):
        out, res, t = run_insert(mesh, control)
        t_ins.append(t)
        t_eng.append(res.timings["total"])
        for s in STAGES:
            stage[s].append(res.timings.get(s, 0.0))
        if geometry is None:
            geometry = triangle_input(res.curve_points[:, :2], curve == "circle")
            run_triangle(geometry, n)  # warm-up
        tri, t = run_triangle(geometry, n)
        t_tri.append(t)
        _, t = run_copy(mesh)
        t_copy.append(t)
    st = res.statistics
    med = {s: float(np.median(v)) for s, v in stage.items()}
    band_work = sum(med[s] for s in BAND_STAGES)
    row = {
        "size": n,
        "curve": curve,
        "vertices": len(points),
        "cells": len(tris),
        "reps": reps,
        "insert_s": float(np.median(t_ins)),
        "triangle_s": float(np.median(t_tri)),
        "copy_s": float(np.median(t_copy)),
        "engine_s": float(np.median(t_eng)),
        "stages_s": med,
        "runs_s": {"insert": t_ins, "triangle": t_tri, "copy": t_copy},
        "inserted": int(st["Inserted"]),
        "band_cells": int(st["BandCells"]),
        "band_work_s": band_work,
        "ms_per_curve_vertex": 1e3 * band_work / max(int(st["Inserted"]), 1),
        "input_min_angle": float(st["InitialMinAngle"]),
        "insert_min_angle": float(st["FinalMinAngle"]),
        "triangle_min_angle": float(min_angles(tri["vertices"], tri["triangles"]).min()),
        "insert_unchanged": st["UnchangedVertices"] / st["InitialVertices"],
        "triangle_unchanged": unchanged_fraction(points, tri["vertices"]),
        "output_vertices": int(out.n_points),
        "triangle_vertices": len(tri["vertices"]),
        "input_bytes": input_nbytes(mesh),
    }
    if memory:
        for method in METHODS:
            fresh = measure_rss(method, n, curve)
            row[f"{method}_rss"] = fresh["rss_growth"]
            row[f"{method}_first_s"] = fresh["first_s"]
    cdt = cgal_triangulation(points) if cgal else None
    if cdt is not None:
        run_cgal(cgal_triangulation(square_mesh_small()[0]), CURVES[curve]()[:-1], False)
        # the curve vertices of our result (the same points the band work placed)
        curve_xy = res.curve_points[:, :2]
        row["cgal_s"] = run_cgal(cdt, curve_xy, curve == "circle")
        row["cgal_ms_per_curve_vertex"] = 1e3 * row["cgal_s"] / len(curve_xy)
        del cdt
    _check(points, tris, out, res)
    return row


def _check(points, tris, out, res) -> None:
    """The benchmark measures correct results only."""
    from pvcurveinsert.core.validate import check_result

    check_result(points, tris, res)
    status = np.asarray(out.cell_data[names.CELL_STATUS])
    assert out.n_cells == len(res.triangles) and len(status) == out.n_cells


# --------------------------------------------------------------------------- report


def machine() -> dict:
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if "model name" in line)
    except (OSError, StopIteration):
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "vtk": vtk.vtkVersion.GetVTKVersion(),
        "pyvista": pv.__version__,
        "triangle": _version("triangle"),
        "cgal": _version("cgal"),
        "platform": platform.platform(),
    }


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "not installed"


def table(rows: list[dict]) -> str:
    """The main markdown table (times in ms, memory in MB)."""
    head = (
        "| vertices | curve | insert_curve | Triangle remesh | deep copy | Triangle / insert "
        "| first call insert / Triangle (ratio) | band work per curve vertex "
        "| CGAL constraints per curve vertex | peak RSS growth insert / Triangle / copy "
        "(input arrays) | unchanged vertices insert / Triangle | min angle input / insert / "
        "Triangle |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for r in rows:
        mem = first = "–"
        if "insert_rss" in r:
            mem = (
                f"{_mb(r['insert_rss'])} / {_mb(r['triangle_rss'])} / {_mb(r['copy_rss'])} "
                f"({_mb(r['input_bytes'])})"
            )
        if "insert_first_s" in r:
            ins, tri = r["insert_first_s"], r["triangle_first_s"]
            first = f"{1e3 * ins:.0f} / {1e3 * tri:.0f} ms ({tri / ins:.1f}x)"
        cgal = f"{r['cgal_ms_per_curve_vertex']:.3f} ms" if "cgal_s" in r else "–"
        lines.append(
            f"| {r['vertices']:,} | {r['curve']} | {1e3 * r['insert_s']:.1f} ms "
            f"| {1e3 * r['triangle_s']:.1f} ms | {1e3 * r['copy_s']:.1f} ms "
            f"| {r['triangle_s'] / r['insert_s']:.1f}x | {first} "
            f"| {r['ms_per_curve_vertex']:.3f} ms ({r['inserted']}) | {cgal} | {mem} "
            f"| {100 * r['insert_unchanged']:.2f}% / {100 * r['triangle_unchanged']:.2f}% "
            f"| {r['input_min_angle']:.2f} / {r['insert_min_angle']:.2f} / "
            f"{r['triangle_min_angle']:.2f} |"
        )
    return "\n".join(lines)


def stage_table(rows: list[dict]) -> str:
    """Time per stage of ``insert_curve`` (ms, medians): the engine's stages, then
    "conversion" (PyVista/VTK in and out: end to end minus the engine's total)."""
    cols = [*STAGES, "conversion"]
    lines = [
        "| vertices | curve | " + " | ".join(cols) + " |",
        "|---|---|" + "---|" * len(cols),
    ]
    for r in rows:
        st = r["stages_s"]
        vals = [st[s] for s in STAGES] + [r["insert_s"] - r["engine_s"]]
        lines.append(
            f"| {r['vertices']:,} | {r['curve']} | "
            + " | ".join(f"{1e3 * v:.1f}" for v in vals)
            + " |"
        )
    return "\n".join(lines)


def first_call_table(rows: list[dict]) -> str:
    """Each method's one call in a fresh process (the memory runs), ms."""
    lines = [
        "| vertices | curve | insert_curve | Triangle remesh | deep copy | Triangle / insert |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "insert_first_s" not in r:
            continue
        ins, tri, cp = (1e3 * r[f"{m}_first_s"] for m in METHODS)
        lines.append(
            f"| {r['vertices']:,} | {r['curve']} | {ins:.1f} ms | {tri:.1f} ms | {cp:.1f} ms "
            f"| {tri / ins:.1f}x |"
        )
    return "\n".join(lines)


def _mb(nbytes: float) -> str:
    return f"{nbytes / 2**20:.0f} MB"


def targets(rows: list[dict]) -> list[dict]:
    """The targets of issue 15, per curve: at the largest size >= 5x Triangle (warm
    medians; the first call in a fresh process beside it), at 40 k at least as
    fast as Triangle; peak memory and band work as issue 5 set them."""
    out = []
    for curve in CURVES:
        rs = sorted((r for r in rows if r["curve"] == curve), key=lambda r: r["size"])
        if not rs:
            continue
        big = rs[-1]
        at = f"{big['vertices']:,} vertices, {curve}"
        out.append(
            _target(
                f"insert >= 5x faster than Triangle, warm medians ({at})",
                big["triangle_s"] / big["insert_s"],
                ">=",
                5.0,
            )
        )
        if "insert_first_s" in big:
            out.append(
                _target(
                    f"insert >= 5x faster than Triangle, first call in a fresh process ({at})",
                    big["triangle_first_s"] / big["insert_first_s"],
                    ">=",
                    5.0,
                )
            )
        for r in rs:
            if r["size"] == 40_000:
                out.append(
                    _target(
                        f"insert at least as fast as Triangle ({r['vertices']:,} vertices, "
                        f"{curve})",
                        r["triangle_s"] / r["insert_s"],
                        ">=",
                        1.0,
                    )
                )
        if "insert_rss" in big:
            out.append(
                _target(
                    f"peak RSS growth / input arrays ({at})",
                    big["insert_rss"] / big["input_bytes"],
                    "<=",
                    3.0,
                )
            )
        worst = max(r["ms_per_curve_vertex"] for r in rs)
        out.append(
            _target(f"band work per curve vertex, worst size ({curve}), ms", worst, "<=", 0.5)
        )
    return out


def cgal_lines(rows: list[dict]) -> list[str]:
    """Band work per curve vertex against CGAL's bare constraint insertion (a
    comparison, not a target: CGAL makes no quality step)."""
    return [
        f"band work / CGAL constraint insertion per curve vertex ({r['vertices']:,} vertices, "
        f"{r['curve']}): {r['ms_per_curve_vertex']:.3f} / {r['cgal_ms_per_curve_vertex']:.3f} "
        f"ms = {r['ms_per_curve_vertex'] / r['cgal_ms_per_curve_vertex']:.1f}x"
        for r in rows
        if "cgal_s" in r
    ]


def summary(report: dict) -> str:
    """One line per target (PASS/FAIL), the CGAL comparison, and the machine's load."""
    lines = ["Summary (issue 15 targets):"]
    for t in report["targets"]:
        verdict = "PASS" if t["met"] else "FAIL"
        lines.append(f"  {verdict}  {t['target']}: {t['value']:.2f} (limit {t['limit']})")
    lines += ["  info  " + line for line in cgal_lines(report["rows"])]
    load = report.get("load")
    if load:
        lines.append(f"  load average before / after the run: {load[0]:.1f} / {load[1]:.1f}")
    return "\n".join(lines)


def results_markdown(report: dict) -> str:
    """Machine, command, the four tables."""
    m = report["machine"]
    load = report.get("load")
    busy = f" Load average {load[0]:.1f} before the run, {load[1]:.1f} after." if load else ""
    return "\n\n".join(
        [
            f"Machine: {m['cpu']}, {m['cores']} cores ({m['platform']}); Python {m['python']}, "
            f"numpy {m['numpy']}, VTK {m['vtk']}, PyVista {m['pyvista']}, "
            f"triangle {m['triangle']}, cgal {m['cgal']}.{busy}",
            f"Command: `{report['command'].strip()}`",
            table(report["rows"]),
            "Time per stage of `insert_curve`, ms (medians):",
            stage_table(report["rows"]),
            "First call in a fresh process (one run each, in the memory measurement's "
            "processes; the input loaded and a small insertion made first):",
            first_call_table(report["rows"]),
            "Targets:",
            target_table(report["targets"]),
            *(
                ["Band work against CGAL's bare constraint insertion, per curve vertex:"]
                + ["\n".join("- " + line for line in cgal_lines(report["rows"]))]
                if cgal_lines(report["rows"])
                else []
            ),
        ]
    )


BEGIN, END = "<!-- scaling results: begin -->", "<!-- scaling results: end -->"


def write_between_markers(path: Path, text: str) -> None:
    """Replace what lies between the results markers of ``path`` (or append them)."""
    old = path.read_text() if path.exists() else ""
    block = f"{BEGIN}\n{text}\n{END}"
    if BEGIN in old and END in old:
        head, rest = old.split(BEGIN, 1)
        new = head + block + rest.split(END, 1)[1]
    else:
        new = old + ("\n" if old else "") + block + "\n"
    path.write_text(new)


def _target(name: str, value: float, op: str, limit: float) -> dict:
    met = value >= limit if op == ">=" else value <= limit
    return {"target": name, "value": value, "limit": f"{op} {limit:g}", "met": bool(met)}


def target_table(ts: list[dict]) -> str:
    lines = ["| target | measured | limit | met |", "|---|---|---|---|"]
    for t in ts:
        lines.append(
            f"| {t['target']} | {t['value']:.2f} | {t['limit']} | {'yes' if t['met'] else 'no'} |"
        )
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    """Log-log plot of time against mesh size."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 5), dpi=120)
    style = {"cubic": "-", "circle": "--"}
    for curve in CURVES:
        rs = sorted((r for r in rows if r["curve"] == curve), key=lambda r: r["size"])
        if not rs:
            continue
        v = [r["vertices"] for r in rs]
        ls = style[curve]
        ax.plot(
            v, [r["insert_s"] for r in rs], "o" + ls, color="C0", label=f"insert_curve ({curve})"
        )
        ax.plot(
            v,
            [r["triangle_s"] for r in rs],
            "s" + ls,
            color="C3",
            label=f"Triangle remesh from scratch ({curve})",
        )
        ax.plot(
            v,
            [r["band_work_s"] for r in rs],
            "^" + ls,
            color="C2",
            label=f"insert_curve: band stages only ({curve})",
        )
        first = [r for r in rs if "insert_first_s" in r]
        if first:
            ax.plot(
                [r["vertices"] for r in first],
                [r["insert_first_s"] for r in first],
                "x" + ls,
                color="C1",
                label=f"insert_curve, first call in a fresh process ({curve})",
            )
        cgal = [r for r in rs if "cgal_s" in r]
        if cgal:
            ax.plot(
                [r["vertices"] for r in cgal],
                [r["cgal_s"] for r in cgal],
                "v" + ls,
                color="C4",
                label=f"CGAL: the curve's edges as constraints only ({curve})",
            )
        if curve == "cubic":
            ax.plot(v, [r["copy_s"] for r in rs], "d:", color="0.4", label="mesh.copy(deep=True)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("mesh vertices")
    ax.set_ylabel("wall time [s] (median)")
    ax.set_title("Inserting a curve vs. remeshing from scratch")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))  # beside the axes
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    p.add_argument("--curves", nargs="+", default=list(CURVES), choices=list(CURVES))
    p.add_argument("--reps", type=int, default=None, help="repetitions (default: per size)")
    p.add_argument("--no-memory", action="store_true", help="skip the RSS subprocesses")
    p.add_argument("--no-cgal", action="store_true", help="skip CGAL even if it is installed")
    p.add_argument("--json", type=Path, default=HERE / "scaling.json")
    p.add_argument("--plot", type=Path, default=HERE.parent / "docs" / "images" / "scaling.png")
    p.add_argument(
        "--markdown",
        type=Path,
        default=None,
        help="also write the results into this page, between its results markers",
    )
    p.add_argument("--child", nargs=3, metavar=("METHOD", "SIZE", "CURVE"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        method, n, curve = args.child
        print(json.dumps(child(method, int(n), curve)))
        return {}
    rows = []
    load0 = os.getloadavg()[0]
    for n in args.sizes:
        for curve in args.curves:
            reps = args.reps or REPS.get(n, 3)
            rows.append(bench(n, curve, reps, memory=not args.no_memory, cgal=not args.no_cgal))
            print(f"done: {n} vertices, {curve}", file=sys.stderr, flush=True)
    report = {
        "machine": machine(),
        "command": "python benchmarks/scaling.py " + " ".join(argv or sys.argv[1:]),
        "load": [load0, os.getloadavg()[0]],
        "rows": rows,
        "targets": targets(rows),
    }
    text = results_markdown(report)
    print(text)
    print()
    print(summary(report))
    if args.markdown:
        write_between_markers(args.markdown, text)
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    if args.plot:
        plot(rows, args.plot)
    return report


if __name__ == "__main__":
    main()
