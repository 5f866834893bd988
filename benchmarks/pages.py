"""Huge pages or ordinary pages: what numpy's huge-page advice costs an insertion.

numpy asks the kernel for 2 MiB transparent huge pages for large arrays; the
command line and the benchmarks switch that advice off while they run (the
opt-in ``pvcurveinsert.core.pages.batch_process``; the library alone leaves it).
This script shows why, on the scaling benchmark's mesh and curve.  Each mode
runs in fresh processes (alternating, so that both see the same machine):

* ``ordinary``: as the command line runs it (4 KiB pages during the call);
* ``huge``: numpy's advice kept, by setting ``NUMPY_MADVISE_HUGEPAGE=1``,
  which the library respects as the user's explicit choice.

Each process loads the mesh, warms up on a small mesh, then times its first
``insert_curve`` on the big one (wall and system time: page faults and
compaction show up as system time) and then a loop like the scaling
benchmark's, with Triangle's remesh and a deep copy between the insertions::

    python benchmarks/pages.py                    # 1 M vertices, cubic, 3 processes per mode
    python benchmarks/pages.py --size 250000 --curve circle --procs 5

The kernel's settings are printed with the table: with THP ``defrag`` set to
``never`` or ``defer`` the two modes should come out close.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
from scaling import (
    CURVES,
    pyvista_mesh,
    run_copy,
    run_insert,
    run_triangle,
    square_mesh,
    square_mesh_small,
    triangle_input,
)

from pvcurveinsert.core import pages

MODES = ("ordinary", "huge")


def child(n: int, curve: str, reps: int) -> dict:
    """First-call and loop timings in this process (seconds)."""
    warnings.simplefilter("ignore")
    mesh = pyvista_mesh(*square_mesh(n))
    control = CURVES[curve]()
    run_insert(pyvista_mesh(*square_mesh_small()), control)  # lazy imports
    before = resource.getrusage(resource.RUSAGE_SELF)
    out, res, first = run_insert(mesh, control)
    after = resource.getrusage(resource.RUSAGE_SELF)
    geometry = triangle_input(res.curve_points[:, :2], curve == "circle")
    loop = []
    for _ in range(reps):
        run_triangle(geometry, n)
        run_copy(mesh)
        out, res, t = run_insert(mesh, control)
        loop.append(t)
    with pages.ordinary_pages():  # what the opted-in calls see in this process
        advice = pages.huge_page_advice()
    return {
        "advice_in_call": advice,
        "first_s": first,
        "first_sys_s": after.ru_stime - before.ru_stime,
        "first_faults": after.ru_minflt - before.ru_minflt,
        "loop_s": float(np.median(loop)),
    }


def run_child(mode: str, n: int, curve: str, reps: int) -> dict:
    env = dict(os.environ)
    env.pop("NUMPY_MADVISE_HUGEPAGE", None)
    if mode == "huge":
        env["NUMPY_MADVISE_HUGEPAGE"] = "1"
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", str(n), curve, str(reps)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
    return json.loads(done.stdout.strip().splitlines()[-1])


def kernel_setting(name: str) -> str:
    try:
        return Path(f"/sys/kernel/mm/transparent_hugepage/{name}").read_text().strip()
    except OSError:
        return "unknown"


def compare(n: int, curve: str, procs: int, reps: int) -> dict:
    """Medians over ``procs`` fresh processes per mode."""
    runs: dict[str, list[dict]] = {m: [] for m in MODES}
    for k in range(procs):
        for mode in MODES if k % 2 == 0 else MODES[::-1]:
            runs[mode].append(run_child(mode, n, curve, reps))
    keys = ("first_s", "first_sys_s", "first_faults", "loop_s")
    out = {m: {k: float(np.median([r[k] for r in rs])) for k in keys} for m, rs in runs.items()}
    for m, rs in runs.items():
        out[m]["advice_in_call"] = [r["advice_in_call"] for r in rs]
    return out


def table(medians: dict) -> str:
    lines = [
        "| pages | first call | its system time | its page faults | later calls (median) |",
        "|---|---|---|---|---|",
    ]
    for mode, r in medians.items():
        lines.append(
            f"| {mode} | {1e3 * r['first_s']:.0f} ms | {1e3 * r['first_sys_s']:.0f} ms | "
            f"{r['first_faults']:.0f} | {1e3 * r['loop_s']:.0f} ms |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--curve", choices=sorted(CURVES), default="cubic")
    parser.add_argument("--procs", type=int, default=3, help="fresh processes per mode")
    parser.add_argument("--reps", type=int, default=3, help="insertions in each loop")
    args = parser.parse_args(argv)
    medians = compare(args.size, args.curve, args.procs, args.reps)
    vertices = len(square_mesh(args.size)[0])
    print(f"{vertices:,} vertices, {args.curve}, medians of {args.procs} processes per mode")
    print(f"THP enabled: {kernel_setting('enabled')}; defrag: {kernel_setting('defrag')}\n")
    print(table(medians))
    return medians


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        print(json.dumps(child(int(sys.argv[2]), sys.argv[3], int(sys.argv[4]))))
    else:
        main()
