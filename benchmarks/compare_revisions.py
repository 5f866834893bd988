"""Two revisions side by side: the scaling benchmark's insertion, old and new alternately.

Each revision is checked out in a temporary ``git worktree`` (the working
tree itself, uncommitted changes included, stands for ``WORKTREE``).  For
every size and curve, fresh processes time ``insert_curve`` with the
revision's own ``benchmarks/scaling.py`` (its ``square_mesh``,
``pyvista_mesh``, ``CURVES`` and ``run_insert``; ``PYTHONPATH`` set to that
tree), old and new alternately and in a swapped order every other round, so
that both see the same machine noise.  It prints a markdown table of the
medians -- the wall time of ``insert_curve``, the engine's own total
(``timings["total"]``) and the CPU time of the call (both cores' threads
summed: on a machine shared with other jobs the wall time waits for the
cores, the CPU time does not) -- and the new/old ratio per size, flagging
any ratio above 1.05::

    python benchmarks/compare_revisions.py                      # e6bd9ff against the working tree
    python benchmarks/compare_revisions.py --old HEAD~3 --new HEAD --sizes 10000 40000
    python benchmarks/compare_revisions.py --rounds 7 --reps 3 --sizes 1000000
    python benchmarks/compare_revisions.py --no-opt-in   # a library call, as in ParaView

A revision whose ``run_insert`` opts in to ``pvcurveinsert.core.pages.batch_process``
(the process tuning the command line uses) is timed with it; ``--no-opt-in``
times it without, as a library call in someone else's process runs.

The meshes come from this tree's cache (``benchmarks/.cache``), made on first
use, and are shared by both revisions.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from contextlib import ExitStack
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CACHE = HERE / ".cache"
BASE = "e6bd9ff"  # the merge base of the architecture round (issue 12)
WORKTREE = "WORKTREE"
SIZES = (10_000, 40_000, 250_000, 1_000_000)
CURVES = ("cubic", "circle")
FLAG = 1.05
KINDS = ("wall", "engine", "cpu")  # insert_curve's wall time, the engine's total, CPU time

# What a child process runs, in the tree on its PYTHONPATH: the tree's own
# scaling.py, with the mesh cache pointed at the shared one.
_CHILD = """
import contextlib, json, sys, time, warnings
from pathlib import Path
tree, cache, n, curve, reps, opt_in = sys.argv[1:7]
n, reps = int(n), int(reps)
sys.path.insert(0, str(Path(tree) / "benchmarks"))
import pvcurveinsert
import scaling
here = Path(pvcurveinsert.__file__).resolve()
if Path(tree).resolve() not in here.parents:
    raise SystemExit(f"pvcurveinsert came from {here}, not from {tree}")
scaling.CACHE = Path(cache)
if opt_in == "no" and hasattr(scaling, "batch_process"):
    scaling.batch_process = contextlib.nullcontext
warnings.simplefilter("ignore")
mesh = scaling.pyvista_mesh(*scaling.square_mesh(n))
control = scaling.CURVES[curve]()
scaling.run_insert(mesh, control)  # warm-up: lazy imports, allocator
wall, engine, cpu = [], [], []
for _ in range(reps):
    c0 = time.process_time()
    _, res, t = scaling.run_insert(mesh, control)
    cpu.append(time.process_time() - c0)
    wall.append(t)
    engine.append(res.timings["total"])
print(json.dumps({"wall": wall, "engine": engine, "cpu": cpu}))
"""


def run_child(tree: Path, n: int, curve: str, reps: int, opt_in: bool = True) -> dict:
    """Time ``reps`` insertions (after a warm-up) in a fresh process on ``tree``'s code."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    cmd = [sys.executable, "-c", _CHILD, str(tree), str(CACHE), str(n), curve, str(reps)]
    cmd.append("yes" if opt_in else "no")
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tree)
    if done.returncode != 0:
        raise RuntimeError(f"the child on {tree} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def checkout(stack: ExitStack, rev: str, parent: Path) -> Path:
    """A tree holding ``rev``: the working tree itself, or a temporary git worktree."""
    if rev == WORKTREE:
        return ROOT
    path = parent / rev.replace("/", "_").replace("~", "-").replace("^", "-")
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), rev],
        check=True,
        capture_output=True,
    )
    stack.callback(
        subprocess.run,
        ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)],
        check=False,
        capture_output=True,
    )
    return path


def ensure_meshes(sizes) -> None:
    """Make the cached meshes once, with this tree's scaling.py, before any timing."""
    sys.path.insert(0, str(HERE))
    import scaling

    for n in sizes:
        scaling.square_mesh(n)


def compare(trees: dict[str, Path], sizes, curves, rounds, reps, opt_in=True) -> list[dict]:
    """Rows of medians: old and new alternately, the order swapped every other round."""
    rows = []
    for n in sizes:
        for curve in curves:
            runs = {k: {"wall": [], "engine": [], "cpu": []} for k in trees}
            for r in range(rounds):
                order = ("old", "new") if r % 2 == 0 else ("new", "old")
                for key in order:
                    got = run_child(trees[key], n, curve, reps, opt_in)
                    for kind in KINDS:
                        runs[key][kind] += got[kind]
            row = {"size": n, "curve": curve, "runs": runs}
            for kind in KINDS:
                for key in trees:
                    row[f"{key}_{kind}"] = float(np.median(runs[key][kind]))
                row[f"ratio_{kind}"] = row[f"new_{kind}"] / row[f"old_{kind}"]
            rows.append(row)
            done = f"done: {n} {curve}: new/old {row['ratio_wall']:.3f}"
            print(done, file=sys.stderr, flush=True)
    return rows


def table(rows: list[dict], old: str, new: str) -> str:
    """The markdown table: medians in ms, new/old per row, ratios above FLAG marked.

    Examples
    --------
    >>> row = {"size": 10, "curve": "cubic", "runs": {"old": {"wall": [1, 2]}},
    ...        "old_wall": 0.1, "new_wall": 0.12, "old_engine": 0.05, "new_engine": 0.05,
    ...        "old_cpu": 0.1, "new_cpu": 0.1, "ratio_wall": 1.2, "ratio_engine": 1.0,
    ...        "ratio_cpu": 1.0}
    >>> table([row], "a", "b").splitlines()[-1].split(" | ")[2:5]
    ['100.0', '120.0', '**1.200** (> 1.05)']
    """
    head = (
        f"| size | curve | `insert_curve` {old} (ms) | `insert_curve` {new} (ms) | new/old "
        f"| engine {old} (ms) | engine {new} (ms) | new/old "
        f"| CPU {old} (ms) | CPU {new} (ms) | new/old | runs each |"
    )
    lines = [head, "|---:|---|" + "---:|" * 10]
    for r in rows:
        cells = []
        for kind in KINDS:
            ratio = r[f"ratio_{kind}"]
            mark = f"**{ratio:.3f}** (> {FLAG:g})" if ratio > FLAG else f"{ratio:.3f}"
            cells += [f"{1e3 * r[f'old_{kind}']:.1f}", f"{1e3 * r[f'new_{kind}']:.1f}", mark]
        count = len(r["runs"]["old"]["wall"])
        lines.append(f"| {r['size']} | {r['curve']} | " + " | ".join(cells) + f" | {count} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--old", default=BASE, help=f"git revision (default: {BASE})")
    p.add_argument("--new", default=WORKTREE, help="git revision (default: the working tree)")
    p.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    p.add_argument("--curves", nargs="+", default=list(CURVES), choices=list(CURVES))
    p.add_argument("--rounds", type=int, default=5, help="processes per revision, alternating")
    p.add_argument("--reps", type=int, default=3, help="timed insertions per process")
    p.add_argument("--json", type=Path, default=None, help="also write the raw runs here")
    p.add_argument(
        "--no-opt-in", action="store_true", help="time without batch_process (a library call)"
    )
    args = p.parse_args(argv)
    ensure_meshes(args.sizes)
    with ExitStack() as stack:
        parent = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="pvci-revs-")))
        trees = {"old": checkout(stack, args.old, parent), "new": checkout(stack, args.new, parent)}
        rows = compare(trees, args.sizes, args.curves, args.rounds, args.reps, not args.no_opt_in)
    print(table(rows, args.old, args.new))
    if args.json:
        args.json.write_text(json.dumps({"old": args.old, "new": args.new, "rows": rows}, indent=1))
    return rows


if __name__ == "__main__":
    main()
