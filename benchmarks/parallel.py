"""Curve insertion under MPI: time and peak memory per rank against one process.

    python benchmarks/parallel.py [--n 1200] [--ranks 2]

runs, in Debian's ParaView 5.11 and OpenMPI, the same pipeline twice:
``pvbatch`` alone (serial) and ``mpirun -np RANKS pvbatch --mpi``.  The mesh is a
square of ``n x n`` squares, each cut into two triangles (``2 n^2`` cells: 2.9 M for
the default), made by a Programmable Source on every rank (rank k makes the k-th
vertical strip, so no rank ever holds the whole mesh); the curve is example 1's
spline, scaled to the square, from a Spline Source (rank 0 only).  Each rank prints
its peak resident memory (``ru_maxrss``) after making its piece and after the
insertion, and the time of the insertion; the table gives them per rank.

The package must be importable by ParaView's Python on every rank (docs/paraview.md:
the ``.pth`` file); this driver passes ``PYTHONPATH`` itself.  A benchmark, not a
test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "paraview_plugin" / "CurveInsertPlugin.py"

# --------------------------------------------------------------------------- the worker (pvbatch)

PIECE = r"""
import resource, sys
import numpy as np
from vtkmodules.vtkParallelCore import vtkMultiProcessController
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, VTK_TRIANGLE
c = vtkMultiProcessController.GetGlobalController()
rank, size = (c.GetLocalProcessId(), c.GetNumberOfProcesses()) if c else (0, 1)
n = %(n)d
lo, hi = rank * n // size, (rank + 1) * n // size  # columns of squares of this rank
i, j = np.meshgrid(np.arange(lo, hi + 1), np.arange(n + 1), indexing="ij")
xy = np.column_stack([i.ravel() / n, j.ravel() / n, np.zeros(i.size)])
w = n + 1
a = ((np.arange(lo, hi)[:, None] - lo) * w + np.arange(n)[None, :]).ravel()
lower = np.column_stack([a, a + w, a + w + 1])
tris = np.concatenate([lower, np.column_stack([a, a + w + 1, a + 1])])
out = self.GetUnstructuredGridOutput()
pts = vtkPoints(); pts.SetData(numpy_to_vtk(xy, deep=1)); out.SetPoints(pts)
cells = vtkCellArray()
cells.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(tris) + 1, 3), deep=1),
              numpy_to_vtkIdTypeArray(tris.ravel().astype(np.int64), deep=1))
out.SetCells(VTK_TRIANGLE, cells)
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"RANK {rank} piece cells {len(tris)} rss {rss:.0f} MB", file=sys.stderr, flush=True)
"""

REPORT = r"""
import resource, sys
from vtkmodules.vtkParallelCore import vtkMultiProcessController
c = vtkMultiProcessController.GetGlobalController()
rank = c.GetLocalProcessId() if c else 0
inp = self.GetInputDataObject(0, 0)
fd = inp.GetFieldData()
t = fd.GetArray("Time_mpi_total") or fd.GetArray("Time_total")
g = fd.GetArray("MPIGatheredCells")
who = fd.GetArray("MPIGatherRank")
for k in range(fd.GetNumberOfArrays()):
    name = fd.GetArrayName(k)
    if name.startswith("Time_mpi_") and rank == 0:
        print(f"PHASE {name[9:]} {fd.GetArray(k).GetTuple1(0):.3f} s", file=sys.stderr, flush=True)
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"RANK {rank} done cells {inp.GetNumberOfCells()} rss {rss:.0f} MB"
      f" time {t.GetTuple1(0) if t else -1:.2f} s gathered {g.GetTuple1(0) if g else -1:.0f}"
      f" on rank {who.GetTuple1(0) if who else -1:.0f}",
      file=sys.stderr, flush=True)
self.GetOutputDataObject(0).ShallowCopy(inp)
"""


def worker(n: int) -> None:
    """The pipeline, in pvbatch (rank 0 runs this; the filters run on every rank)."""
    import paraview.simple as pvs

    pvs.LoadPlugin(str(PLUGIN), remote=True, ns=globals())
    mesh = pvs.ProgrammableSource(OutputDataSetType="vtkUnstructuredGrid", Script=PIECE % {"n": n})
    curve = pvs.SplineSource()
    curve.ParametricFunction.Points = [0.0, 0.5, 0.0, 0.3, 0.4, 0.0, 0.7, 0.6, 0.0, 1.0, 0.5, 0.0]
    insert = globals()["CurveInsert"](Mesh=mesh, Curve=curve)
    report = pvs.ProgrammableFilter(Input=insert, Script=REPORT)
    report.UpdatePipeline()


# --------------------------------------------------------------------------- the driver


def run(cmd: list[str], env: dict) -> list[str]:
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=3600, check=False)
    lines = [ln for ln in done.stderr.splitlines() if ln.startswith("RANK ")]
    phases = [ln for ln in done.stderr.splitlines() if ln.startswith("PHASE ")]
    if phases:
        print("rank 0's phases: " + ", ".join(p[6:] for p in phases))
    if done.returncode or not lines:
        sys.stderr.write(done.stderr[-4000:])
    return lines


def table(label: str, lines: list[str]) -> list[str]:
    rows = {}
    for ln in lines:
        m = re.match(r"RANK (\d+) (piece|done) cells (\d+) rss (\d+) MB(.*)", ln)
        if m:
            rows.setdefault(int(m[1]), {})[m[2]] = (int(m[3]), int(m[4]), m[5])
    out = []
    for rank in sorted(rows):
        piece, done = rows[rank].get("piece"), rows[rank].get("done")
        extra = done[2].strip() if done else ""
        out.append(
            f"| {label} | {rank} | {piece[0]:,} | {piece[1]} MB | {done[1] if done else '?'} MB "
            f"| {extra} |"
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1200, help="squares per side (2 n^2 cells)")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.n)
        return
    home = Path(tempfile.mkdtemp())
    pkg = home / "pkg"
    pkg.mkdir()
    (pkg / "pvcurveinsert").symlink_to(ROOT / "pvcurveinsert")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    shim = home / "shim"
    shim.mkdir()
    (shim / "sitecustomize.py").write_text(
        'import inspect\ninspect.getargspec = getattr(inspect, "getargspec", '
        "inspect.getfullargspec)\n"
    )
    env |= {"PYTHONPATH": f"{pkg}:{shim}", "HOME": str(home)}
    me = [str(Path(__file__).resolve()), "--worker", "--n", str(args.n)]
    pvbatch = shutil.which("pvbatch")
    mpirun = [shutil.which("mpirun"), "-np", str(args.ranks), "--oversubscribe"]
    if os.geteuid() == 0:
        mpirun.append("--allow-run-as-root")
    print(f"mesh: {2 * args.n * args.n:,} cells ({args.n} x {args.n} squares), example 1's curve")
    print(
        "| run | rank | cells made | peak RSS after the piece | after the insertion | insertion |"
    )
    print("|---|---|---|---|---|---|")
    for line in table("serial", run([pvbatch, *me], env)):
        print(line, flush=True)
    mpi = run([*mpirun, pvbatch, "--mpi", *me], env)
    for line in table(f"mpirun -np {args.ranks}", mpi):
        print(line, flush=True)
    shutil.rmtree(home, ignore_errors=True)


if __name__ == "__main__":
    main()
