"""Re-executing the filter after the curve moved, in VTK and in ParaView (pvbatch).

In ParaView the filter re-executes whenever the curve or an option changes,
on the same input mesh.  ``CurveInsertFilter`` then reuses the whole-mesh
checks and measures of its last run (while the mesh's modification times
stay the same).  This script moves the curve a little before every update and
measures, side by side in one run:

* the VTK filter, alternating between leaving the mesh alone (the checks are
  reused: the interactive case) and calling ``Modified()`` on its points
  (everything is checked again), with a deep copy of the input grid
  (``vtkUnstructuredGrid.DeepCopy``) between updates as the floor of any
  whole-mesh work;
* the same in ParaView: ``pvbatch`` with the plugin loaded, the mesh from a
  Programmable Source, the curve from a Poly Line Source whose points move
  (skipped with ``--no-paraview`` or without ``pvbatch``).

The *whole-mesh share* of an update is its time minus the band work (the
``band`` stage and the stages inside it, from the filter's own timings): the
mesh-sized passes (the tube around the curve, stitching, the conversion to
and from VTK) plus the pipeline's overhead.  Targets (issue 15): an update
with the checks reused at most 200 ms at 1 M vertices, in VTK and in
ParaView, and its whole-mesh share at most 5x the deep copy::

    python benchmarks/reexecute.py                  # 1 M vertices, the cubic (~2-3 minutes)
    python benchmarks/reexecute.py --size 250000 --reps 9

The meshes come from ``scaling.py``'s cache.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scaling import BAND_STAGES, CACHE, CURVES, square_mesh
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid
from vtkmodules.vtkFiltersSources import vtkPolyLineSource

from pvcurveinsert.algorithm import CurveInsertFilter
from pvcurveinsert.vtkio import arrays_to_unstructured_grid

HERE = Path(__file__).resolve().parent
PLUGIN = HERE.parent / "paraview_plugin" / "CurveInsertPlugin.py"
LIMIT_S = 0.200  # an interactive update at 1 M vertices
COPY_FACTOR = 5.0  # the whole-mesh share against a deep copy
BAND_PART = ("band", *BAND_STAGES)  # what is band work in the filter's timings
STEP = 0.002  # the curve moves up by this much before each update


def curve_source(points: np.ndarray) -> vtkPolyLineSource:
    source = vtkPolyLineSource()
    source.SetNumberOfPoints(len(points))
    move(source, points, 0.0)
    return source


def move(source: vtkPolyLineSource, points: np.ndarray, dy: float) -> None:
    for i, (x, y) in enumerate(points):
        source.SetPoint(i, x, y + dy, 0.0)


def band_seconds(timings: dict) -> float:
    """The band work of one run (its ``band`` stage and the stages inside the band)."""
    return float(sum(timings.get(s, 0.0) for s in BAND_PART))


def deep_copy_seconds(grid) -> float:
    t = time.perf_counter()
    copy = vtkUnstructuredGrid()
    copy.DeepCopy(grid)
    seconds = time.perf_counter() - t
    del copy
    return seconds


def measure(n: int, curve: str, reps: int) -> dict:
    """Medians (seconds) of updates with the checks reused and with the mesh
    modified, of their whole-mesh shares, and of a deep copy of the input."""
    grid = arrays_to_unstructured_grid(*square_mesh(n))
    control = CURVES[curve]()
    source = curve_source(control)
    f = CurveInsertFilter()
    f.SetInputDataObject(0, grid)
    f.SetInputConnection(1, source.GetOutputPort())
    f.Update()  # the first run checks the mesh
    runs: dict[str, list] = {"reused": [], "checked": [], "copy": []}
    for k in range(2 * reps):
        mode = ("reused", "checked")[k % 2]
        move(source, control, STEP * (k + 1))
        if mode == "checked":
            grid.GetPoints().Modified()
        t = time.perf_counter()
        f.Update()
        seconds = time.perf_counter() - t
        stats = f.LastResult.statistics
        if int(stats["ReusedMeshChecks"]) != (mode == "reused"):
            raise RuntimeError(f"the {mode} update did not reuse the checks as expected")
        band = band_seconds(f.LastResult.timings)
        runs[mode].append((seconds, seconds - band, band))
        runs["copy"].append(deep_copy_seconds(grid))
    out = {"copy": float(np.median(runs["copy"]))}
    for mode in ("reused", "checked"):
        total, whole, band = (float(np.median(col)) for col in zip(*runs[mode], strict=True))
        out[mode] = {"update": total, "whole_mesh": whole, "band": band}
    return out


# --------------------------------------------------------------------------- ParaView

WORKER = r"""
import builtins, json, sys, time
import numpy as np
import paraview.simple as pvs
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

plugin, npz, control = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
reps, step = int(sys.argv[4]), float(sys.argv[5])
pvs.LoadPlugin(plugin, remote=False, ns=globals())  # (it shadows sum: builtins.sum below)
SCRIPT = '''
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, VTK_TRIANGLE
data = np.load(%r)
pts, tris = data["points"], data["triangles"].astype(np.int64)
out = self.GetUnstructuredGridOutput()
p = vtkPoints(); p.SetData(numpy_to_vtk(np.ascontiguousarray(pts), deep=1)); out.SetPoints(p)
cells = vtkCellArray()
cells.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(tris) + 1, 3), deep=1),
              numpy_to_vtkIdTypeArray(tris.ravel(), deep=1))
out.SetCells(VTK_TRIANGLE, cells)
''' % npz
mesh = pvs.ProgrammableSource(OutputDataSetType="vtkUnstructuredGrid", Script=SCRIPT)
mesh.UpdatePipeline()
line = pvs.PolyLineSource()
def place(dy):
    line.Points = [v for x, y in control for v in (x, y + dy, 0.0)]
place(0.0)
insert = CurveInsert(Mesh=mesh, Curve=line)
t = time.perf_counter(); insert.UpdatePipeline(); first = time.perf_counter() - t
algorithm = insert.GetClientSideObject()  # the builtin session: the filter itself
grid = mesh.GetClientSideObject().GetOutputDataObject(0)
band = ("band", *json.loads(sys.argv[6]))
updates, copies = [], []
for k in range(reps):
    place(step * (k + 1))
    t = time.perf_counter(); insert.UpdatePipeline(); seconds = time.perf_counter() - t
    res = algorithm.LastResult
    assert int(res.statistics["ReusedMeshChecks"]) == 1, "the checks were not reused"
    updates.append((seconds, seconds - builtins.sum(res.timings.get(s, 0.0) for s in band)))
    t = time.perf_counter()
    c = vtkUnstructuredGrid()
    c.DeepCopy(grid)
    copies.append(time.perf_counter() - t)
    del c
print("RESULT " + json.dumps({"first": first, "updates": updates, "copies": copies}), flush=True)
"""


def paraview_env(root: Path) -> tuple[dict, Path]:
    """An environment in which ParaView's Python imports this checkout's package
    (and survives ParaView 5.11's use of ``inspect.getargspec``); and its folder."""
    home = Path(tempfile_dir())
    pkg = home / "pkg"
    pkg.mkdir()
    (pkg / "pvcurveinsert").symlink_to(root / "pvcurveinsert")
    shim = home / "shim"
    shim.mkdir()
    (shim / "sitecustomize.py").write_text(
        'import inspect\ninspect.getargspec = getattr(inspect, "getargspec", '
        "inspect.getfullargspec)\n"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env |= {"PYTHONPATH": f"{pkg}:{shim}", "HOME": str(home)}
    return env, home


def tempfile_dir() -> str:
    import tempfile

    return tempfile.mkdtemp(prefix="pvci-bench-")


def measure_paraview(n: int, curve: str, reps: int) -> dict | None:
    """The same in pvbatch; None without pvbatch."""
    pvbatch = shutil.which("pvbatch")
    if pvbatch is None:
        return None
    square_mesh(n)  # makes the cache file the worker reads
    env, home = paraview_env(HERE.parent)
    script = home / "worker.py"
    script.write_text(WORKER)
    control = json.dumps(CURVES[curve]().tolist())
    cmd = [pvbatch, str(script), str(PLUGIN), str(CACHE / f"square-{n}.npz"), control]
    cmd += [str(reps), str(STEP), json.dumps(list(BAND_STAGES))]
    try:
        done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1800)
    finally:
        shutil.rmtree(home, ignore_errors=True)
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("RESULT ")]
    if done.returncode or not lines:
        sys.stderr.write(done.stdout[-2000:] + done.stderr[-4000:])
        raise RuntimeError("the pvbatch run failed")
    raw = json.loads(lines[-1][len("RESULT ") :])
    update, whole = (float(np.median(col)) for col in zip(*raw["updates"], strict=True))
    return {
        "first": raw["first"],
        "reused": {"update": update, "whole_mesh": whole, "band": update - whole},
        "copy": float(np.median(raw["copies"])),
    }


# --------------------------------------------------------------------------- report


def targets(res: dict) -> list[tuple[str, float, str, bool]]:
    """(target, measured, limit, met) for the VTK filter and ParaView."""
    out = []
    for where in ("vtk", "paraview"):
        r = res.get(where)
        if r is None:
            continue
        label = "VTK filter" if where == "vtk" else "ParaView (pvbatch)"
        up = r["reused"]["update"]
        out.append(
            (f"{label}: update after moving the curve, ms", 1e3 * up, "<= 200", up <= LIMIT_S)
        )
        ratio = r["reused"]["whole_mesh"] / r["copy"]
        out.append((f"{label}: whole-mesh share / deep copy", ratio, "<= 5", ratio <= COPY_FACTOR))
    return out


def report_markdown(res: dict, vertices: int, curve: str, reps: int) -> str:
    lines = [
        f"{vertices:,} vertices, {curve}, medians of {reps} updates each; load average "
        f"{res['load'][0]:.1f} before, {res['load'][1]:.1f} after",
        "",
        "| where | mesh between updates | update after moving the curve | band work "
        "| whole-mesh share | deep copy of the input | whole-mesh share / copy |",
        "|---|---|---|---|---|---|---|",
    ]
    rows = [("VTK filter", "vtk", "reused", "unchanged (checks reused)")]
    rows.append(("VTK filter", "vtk", "checked", "points Modified() (checked again)"))
    rows.append(("ParaView (pvbatch)", "paraview", "reused", "unchanged (checks reused)"))
    for label, where, mode, between in rows:
        r = res.get(where)
        if r is None:
            continue
        m = r[mode]
        lines.append(
            f"| {label} | {between} | {1e3 * m['update']:.0f} ms | {1e3 * m['band']:.0f} ms "
            f"| {1e3 * m['whole_mesh']:.0f} ms | {1e3 * r['copy']:.1f} ms "
            f"| {m['whole_mesh'] / r['copy']:.1f}x |"
        )
    if res.get("paraview"):
        lines += ["", f"ParaView's first run (checks the mesh): {res['paraview']['first']:.2f} s"]
    lines += ["", "Summary (issue 15 targets):"]
    for name, value, limit, met in targets(res):
        lines.append(f"  {'PASS' if met else 'FAIL'}  {name}: {value:.2f} (limit {limit})")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--curve", choices=sorted(CURVES), default="cubic")
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--no-paraview", action="store_true", help="the VTK filter only")
    args = parser.parse_args(argv)
    load0 = os.getloadavg()[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res: dict = {"vtk": measure(args.size, args.curve, args.reps)}
    if not args.no_paraview:
        res["paraview"] = measure_paraview(args.size, args.curve, args.reps)
    res["load"] = [load0, os.getloadavg()[0]]
    vertices = len(square_mesh(args.size)[0])
    print(report_markdown(res, vertices, args.curve, args.reps))
    return res


if __name__ == "__main__":
    main()
