"""The optional compiled kernels (numba) against the numpy path: first call and warm runs.

For each size and curve, one fresh interpreter per path (``PVCURVEINSERT_ACCEL=0``
and ``=1``) loads the cached mesh, then times the engine's ``pipeline.run``:
its first call (with numba, that includes importing numba and loading or
compiling the kernels) and the median of the calls after it; and the same
for a re-execution with the curve moved and the mesh's checks reused (as the
VTK filter re-executes in ParaView).  Every run's output is hashed: the two
paths must agree bit for bit.  ``--cold`` gives numba an empty cache
directory, so its first call compiles the kernels (a first run after
installing, or after the kernels changed)::

    python benchmarks/accel.py                          # 40 k, 250 k and 1 M vertices
    python benchmarks/accel.py --sizes 40000 --cold     # the compile, once

The meshes come from ``scaling.py``'s cache (made on first use).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from scaling import CURVES, square_mesh

HERE = Path(__file__).resolve().parent
MODES = ("0", "1")  # PVCURVEINSERT_ACCEL: numpy, numba


def child(n: int, curve: str, reps: int) -> dict:
    """Run in the fresh interpreter: the timings of one path, and a hash of its outputs."""
    from pvcurveinsert.core import _accel, pipeline
    from pvcurveinsert.core.pages import batch_process

    points, tris = square_mesh(n)
    control = CURVES[curve]()
    moved = control + np.array([0.0, 0.003])  # the curve dragged a little
    with warnings.catch_warnings(), batch_process():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        first = pipeline.run(points, tris, [control])
        t_first = time.perf_counter() - t0
        warm = []
        for _ in range(reps):
            t0 = time.perf_counter()
            res = pipeline.run(points, tris, [control])
            warm.append(time.perf_counter() - t0)
        again = []
        for _ in range(reps):
            t0 = time.perf_counter()
            moved_res = pipeline.run(points, tris, [moved], checked=res.checked_mesh)
            again.append(time.perf_counter() - t0)
    h = hashlib.sha256()
    for r in (first, res, moved_res):
        for a in (r.points, r.triangles, r.curve_points, r.curve_edges):
            h.update(np.ascontiguousarray(a).tobytes())
    return {
        "compiled": _accel.kernels() is not None,
        "first": t_first,
        "warm": float(np.median(warm)),
        "reexecute": float(np.median(again)),
        "hash": h.hexdigest()[:16],
    }


def measure(n: int, curve: str, mode: str, reps: int, cache_dir: str | None) -> dict:
    """:func:`child` in a fresh interpreter with ``PVCURVEINSERT_ACCEL=mode``."""
    env = dict(os.environ, PVCURVEINSERT_ACCEL=mode)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    cmd = [sys.executable, str(Path(__file__)), "--child", str(n), curve, str(reps)]
    out = subprocess.run(cmd, env=env, cwd=HERE, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[40_000, 250_000, 1_000_000])
    parser.add_argument("--curves", nargs="+", choices=sorted(CURVES), default=["cubic", "circle"])
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--cold", action="store_true", help="numba compiles (empty cache)")
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        n, curve, reps = args.child
        print(json.dumps(child(int(n), curve, int(reps))))
        return
    for n in args.sizes:
        square_mesh(n)  # made and cached here, not in a timed child
    print(
        "| vertices | curve | first call numpy | first call numba | warm numpy | warm numba "
        "| gain warm | re-execution numpy | re-execution numba | same output |"
    )
    print("|---" * 10 + "|")
    failed = False
    for n in args.sizes:
        for curve in args.curves:
            with tempfile.TemporaryDirectory() as tmp:
                cache = tmp if args.cold else None
                runs = {m: measure(n, curve, m, args.reps, cache) for m in MODES}
            a, b = runs["0"], runs["1"]
            if not b["compiled"]:
                sys.exit("numba is not installed: pip install -e '.[fast]'")
            same = a["hash"] == b["hash"]
            failed |= not same
            gain = 100.0 * (1.0 - b["warm"] / a["warm"])
            cells = [f"{1e3 * r[k]:.0f}" for k in ("first", "warm") for r in (a, b)]
            re = f"{1e3 * a['reexecute']:.0f} | {1e3 * b['reexecute']:.0f}"
            vertices = len(square_mesh(n)[0])
            row = f"| {vertices:,} | {curve} | " + " | ".join(cells)
            print(row + f" | {gain:.0f} % | {re} | {'yes' if same else 'NO'} |", flush=True)
    if failed:
        sys.exit("the two paths disagree")


if __name__ == "__main__":
    main()
