"""Curve insertion under MPI: time and peak memory per rank against one process.

    python benchmarks/parallel.py                  # 4 M vertices, 2 ranks, 2 rounds (~5-8 min)
    python benchmarks/parallel.py --n 1200 --rounds 1

runs, in Debian's ParaView 5.11 and OpenMPI, the same pipeline alternately
``pvbatch`` alone (serial) and ``mpirun -np RANKS pvbatch --mpi``, ``--rounds``
times each.  The mesh is a square of ``n x n`` squares, each cut into two
triangles (``(n + 1)^2`` vertices, ``2 n^2`` cells: 4.0 M vertices and 8 M cells
for the default ``n = 2000``), made by a Programmable Source on every rank
(rank k makes the k-th vertical strip, so no rank ever holds the whole mesh);
the curve is example 1's spline, scaled to the square, from a Spline Source
(rank 0 only).  Each rank prints its peak resident memory (``ru_maxrss``)
after making its piece and after the insertion, and the time of the
insertion; the table gives them per rank, the summary the medians over the
rounds and issue 15's targets: the insertion on RANKS ranks no slower than
serial (the slowest rank's ``Time_mpi_total`` against ``Time_total``), and the
gathering rank's peak memory below the serial process's.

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

import numpy as np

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


_LINE = re.compile(r"RANK (\d+) (piece|done) cells (\d+) rss (\d+) MB(.*)")
_DONE = re.compile(r"time (-?[\d.]+) s gathered (-?\d+) on rank (-?\d+)")


def parse(lines: list[str]) -> dict[int, dict]:
    """Per rank: cells made, peak RSS (MB) after the piece and after the insertion,
    the insertion's time (s), the gathered cells and the gathering rank."""
    rows: dict[int, dict] = {}
    for ln in lines:
        m = _LINE.match(ln)
        if not m:
            continue
        row = rows.setdefault(int(m[1]), {})
        if m[2] == "piece":
            row |= {"cells": int(m[3]), "rss_piece": int(m[4])}
        else:
            row |= {"rss_done": int(m[4]), "extra": m[5].strip()}
            d = _DONE.search(m[5])
            if d:
                row |= {"time": float(d[1]), "gathered": int(d[2]), "gather_rank": int(d[3])}
    return rows


def table(label: str, rows: dict[int, dict]) -> list[str]:
    return [
        f"| {label} | {rank} | {r.get('cells', 0):,} | {r.get('rss_piece', '?')} MB "
        f"| {r.get('rss_done', '?')} MB | {r.get('extra', '')} |"
        for rank, r in sorted(rows.items())
    ]


def summary(serial: list[dict], mpi: list[dict], ranks: int) -> list[str]:
    """Medians over the rounds and the two targets, PASS/FAIL."""
    t_serial = float(np.median([r[0]["time"] for r in serial]))
    t_mpi = float(np.median([max(x["time"] for x in r.values()) for r in mpi]))
    rss_serial = float(np.median([r[0]["rss_done"] for r in serial]))
    gatherer = [r[next(iter(r.values()))["gather_rank"]] for r in mpi]
    rss_gather = float(np.median([g["rss_done"] for g in gatherer]))
    ok_t, ok_m = t_mpi <= t_serial, rss_gather < rss_serial
    return [
        f"Summary (issue 15 targets; medians of {len(serial)} round(s)):",
        f"  {'PASS' if ok_t else 'FAIL'}  insertion on {ranks} ranks no slower than serial: "
        f"{t_mpi:.2f} s vs {t_serial:.2f} s ({t_mpi / t_serial:.2f}x)",
        f"  {'PASS' if ok_m else 'FAIL'}  gathering rank's peak RSS below the serial run's: "
        f"{rss_gather:.0f} MB vs {rss_serial:.0f} MB ({rss_gather / rss_serial:.2f}x)",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000, help="squares per side (2 n^2 cells)")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=2, help="serial and MPI runs, alternating")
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
    load0 = os.getloadavg()[0]
    print(
        f"mesh: {(args.n + 1) ** 2:,} vertices, {2 * args.n * args.n:,} cells "
        f"({args.n} x {args.n} squares), example 1's curve"
    )
    print(
        "| run | rank | cells made | peak RSS after the piece | after the insertion | insertion |"
    )
    print("|---|---|---|---|---|---|")
    serial, mpi = [], []
    for k in range(args.rounds):
        rows = parse(run([pvbatch, *me], env))
        serial.append(rows)
        for line in table(f"serial, round {k + 1}", rows):
            print(line, flush=True)
        rows = parse(run([*mpirun, pvbatch, "--mpi", *me], env))
        mpi.append(rows)
        for line in table(f"mpirun -np {args.ranks}, round {k + 1}", rows):
            print(line, flush=True)
    shutil.rmtree(home, ignore_errors=True)
    print()
    try:
        for line in summary(serial, mpi, args.ranks):
            print(line)
    except (KeyError, StopIteration, ValueError):
        print("Summary: a run failed (see its output above); no verdict")
    print(f"  load average before / after: {load0:.1f} / {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
