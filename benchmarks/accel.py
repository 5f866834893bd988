"""The optional compiled kernels (numba) against the numpy path: first call and warm runs.

For each size and curve, one fresh interpreter per path (``PVCURVEINSERT_ACCEL=0``
and ``=1``) loads the cached mesh and times the first call of the engine's
``pipeline.run`` (with numba, that includes importing numba and loading or
compiling the kernels).  Then each interpreter alternates between the two
paths (the switch is read on every call): warm calls, and re-executions with
the curve moved and the mesh's checks reused (as the VTK filter re-executes
in ParaView); the table gives the medians, averaged over both interpreters.
Every run's output is hashed: the two paths must agree bit for bit.
``--cold`` gives numba an empty cache directory, so its first call compiles
the kernels (a first run after installing, or after the kernels changed)::

    python benchmarks/accel.py                          # 40 k, 250 k and 1 M vertices
    python benchmarks/accel.py --sizes 40000 --cold     # the compile, once
    python benchmarks/accel.py --passes                 # CPU time of each compiled pass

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
    """Run in the fresh interpreter: the first call on the path ``PVCURVEINSERT_ACCEL``
    names, then warm calls and re-executions alternating between both paths, so that
    both see the same load of a shared machine; a hash of each path's outputs."""
    from pvcurveinsert.core import _accel, pipeline
    from pvcurveinsert.core.pages import batch_process

    points, tris = square_mesh(n)
    control = CURVES[curve]()
    moved = control + np.array([0.0, 0.003])  # the curve dragged a little
    mine = os.environ.get(_accel.ENV, "0")
    warm = {m: [] for m in MODES}
    again = {m: [] for m in MODES}
    hashes = {m: hashlib.sha256() for m in MODES}
    with warnings.catch_warnings(), batch_process():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        pipeline.run(points, tris, [control])
        t_first = time.perf_counter() - t0
        compiled = _accel.kernels() is not None
        for _ in range(reps):
            for m in MODES:
                os.environ[_accel.ENV] = m
                t0 = time.perf_counter()
                res = pipeline.run(points, tris, [control])
                warm[m].append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                re = pipeline.run(points, tris, [moved], checked=res.checked_mesh)
                again[m].append(time.perf_counter() - t0)
                for r in (res, re):
                    for a in (r.points, r.triangles, r.curve_points, r.curve_edges):
                        hashes[m].update(np.ascontiguousarray(a).tobytes())
    out = {"mode": mine, "compiled": compiled, "first": t_first}
    for m in MODES:
        out[f"warm{m}"] = float(np.median(warm[m]))
        out[f"reexecute{m}"] = float(np.median(again[m]))
        out[f"hash{m}"] = hashes[m].hexdigest()[:16]
    return out


def passes(n: int, reps: int = 9) -> None:
    """Print the CPU time of each pass that has a kernel, numpy against numba.

    One thread's CPU time (``time.thread_time``), best of ``reps``, the two
    paths alternating: the least sensitive measure on a shared machine.
    """
    from pvcurveinsert.core import _accel, band, measure
    from pvcurveinsert.core.curve import Curve

    points, tris = square_mesh(n)
    xy = points[:, :2]  # a strided view, as prepare_run hands it over
    centres = Curve(CURVES["circle"]()).polyline(0.001)[1]
    radius = 15.0 * band._typical_edge(xy, len(tris))  # prepare_run's 1.5 * 2 (rings + 2)
    near = band.points_near(xy, centres, radius)
    fns = {
        "measuring pass": lambda: measure.measure_mesh(
            xy, tris, length_scale=False, area_sums=True
        ),
        "tube: points": lambda: band.points_near(xy, centres, radius),
        "tube: cells": lambda: band._cells_touching(tris, near),
    }
    for name, fn in fns.items():
        best = dict.fromkeys(MODES, np.inf)
        for _ in range(reps):
            for m in MODES:
                os.environ[_accel.ENV] = m
                t0 = time.thread_time()
                fn()
                best[m] = min(best[m], time.thread_time() - t0)
        a, b = 1e3 * best["0"], 1e3 * best["1"]
        print(f"| {len(xy):,} | {name} | {a:.1f} | {b:.1f} | {a / b:.1f}x |", flush=True)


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
    parser.add_argument("--passes", action="store_true", help="CPU time of each pass")
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        n, curve, reps = args.child
        print(json.dumps(child(int(n), curve, int(reps))))
        return
    if args.passes:
        print("| vertices | pass | numpy (ms) | numba (ms) | speed-up |")
        print("|---|---|---:|---:|---:|")
        for n in sorted(args.sizes, reverse=True):
            passes(n)
        return
    for n in args.sizes:
        square_mesh(n)  # made and cached here, not in a timed child
    print(
        "| vertices | curve | first call numpy | first call numba | warm numpy | warm numba "
        "| re-execution numpy | re-execution numba | gain warm | same output |"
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
            same = a["hash0"] == a["hash1"] == b["hash0"] == b["hash1"]
            failed |= not same
            warm = [np.mean([r[f"warm{m}"] for r in (a, b)]) for m in MODES]
            again = [np.mean([r[f"reexecute{m}"] for r in (a, b)]) for m in MODES]
            gain = 100.0 * (1.0 - warm[1] / warm[0])
            cells = [a["first"], b["first"], *warm, *again]
            vertices = len(square_mesh(n)[0])
            row = f"| {vertices:,} | {curve} | " + " | ".join(f"{1e3 * c:.0f}" for c in cells)
            print(row + f" | {gain:.0f} % | {'yes' if same else 'NO'} |", flush=True)
    if failed:
        sys.exit("the two paths disagree")


if __name__ == "__main__":
    main()
