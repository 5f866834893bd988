"""Robustness fuzzer: thousands of random meshes x random curves, within a time budget.

Each case is a mesh of one of fifteen kinds -- nine of the project's own
(uniform, graded, anisotropic, perturbed, non-Delaunay, with holes, L-shaped,
an annulus, two islands) and six from other generators (scipy's Delaunay of
random points, PyVista planes and discs with float32 points and texture
coordinates, gmsh with a random algorithm and hole, Triangle with other
switches, a rotated square) -- in unit coordinates, 1e6 from the origin or
shrunk to 1e-6, sometimes handed over clockwise, with data arrays of every
common type; and a curve of one of thirteen kinds (open, closed, boundary to
boundary, partly or wholly outside, a polyline with corners down to 3 degrees,
wiggles smaller than the cells, along mesh edges, through mesh vertices,
shorter than a cell, a circle tangent to the boundary or a hole, a stretch of
the boundary moved inwards by 0 to 0.3 h, corners of 1 to 10 degrees, a
straight line sampled in float32), sometimes with a doubled control point,
sometimes with non-default options, and one case in five followed by a second
curve close to or across the first, inserted into the result.  The cases and
their verdicts are those of ``tests/fuzzcases.py``:

* valid: the independent contract check passes (every curve vertex on the
  curve to rounding) and the input is untouched;
* clear error: a ``CurveInsertError`` with a message;
* invalid: a broken contract, a modified input, an earlier curve lost by the
  second insertion, or a stray numpy warning; counted by the known bug it
  shows (``fuzzcases.KNOWN_BUGS``) or as new;
* crash: any other exception, or a case running past ``--case-timeout``.

Case ``i`` of seed ``S`` is drawn from ``numpy.random.default_rng([S, i])``,
so any case is reproduced from (S, i) alone; every invalid or crashing case
is also written as JSON to ``--failures`` for replay::

    python benchmarks/fuzz.py --budget 600                 # as many as fit in 10 minutes
    python benchmarks/fuzz.py --cases 10000 --seed 1       # a fixed set
    python benchmarks/fuzz.py --replay fuzz-failures/*.json

The last line printed is the tally:
``N cases, N valid, N clear errors, N invalid (N of them known bugs), N crashes``;
the exit status is 1 when a case is invalid in a new way or crashes.
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import signal
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from fuzzcases import Case, Outcome, random_case, run_case  # noqa: E402


class _Timeout(Exception):
    pass


def _alarm(_signum, _frame):
    raise _Timeout


def run_one(case: Case, timeout: float) -> Outcome:
    """``run_case`` with a wall-clock limit (SIGALRM): a hang is a crash."""
    if timeout <= 0:
        return run_case(case)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        return run_case(case)
    except _Timeout:
        return Outcome("crash", f"no result after {timeout:g} s (a hang)", "Timeout", timeout)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _category(outcome: Outcome) -> str:
    """The message without its numbers: one line per kind of error."""
    text = outcome.message.splitlines()[-1] if outcome.verdict == "crash" else outcome.message
    text = re.sub(r"\(?-?\d[\d.e+-]*(, -?\d[\d.e+-]*)*\)?", "#", text)
    text = re.sub(r"\[[^\]]*\]", "[#]", text)
    return f"{outcome.error_type}: {text[:110]}"


def _write_failure(folder: Path, seed, index, case: Case, outcome: Outcome) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"case-{seed}-{index}.json"
    record = {
        "seed": seed,
        "index": index,
        "case": case.as_dict(),
        "verdict": outcome.verdict,
        "known": outcome.known,
        "error_type": outcome.error_type,
        "message": outcome.message,
    }
    path.write_text(json.dumps(record, indent=1))
    return path


def fuzz(seed, cases, budget, timeout, failures: Path, quiet: bool, keep: str | None = None):
    tally = collections.Counter()
    errors = collections.Counter()
    known = collections.Counter()
    by_kind = collections.defaultdict(collections.Counter)
    slowest = (0.0, None)
    start = time.perf_counter()
    i = 0
    while i < cases and time.perf_counter() - start < budget:
        case = random_case(np.random.default_rng([seed, i]))
        outcome = run_one(case, timeout)
        tally[outcome.verdict] += 1
        if outcome.verdict == "invalid":
            known[outcome.known or "NEW: " + _category(outcome)] += 1
            tally["known"] += bool(outcome.known)
        by_kind[f"{case.mesh} x {case.curve}"][outcome.verdict] += 1
        if outcome.verdict == "error":
            errors[_category(outcome)] += 1
            if keep is not None and re.search(keep, outcome.message):
                _write_failure(failures, seed, i, case, outcome)
        elif outcome.verdict in ("invalid", "crash"):
            path = _write_failure(failures, seed, i, case, outcome)
            if not quiet or not outcome.known:
                what = f"known bug: {outcome.known}" if outcome.known else outcome.error_type
                print(f"case {i}: {outcome.verdict} ({what}) -> {path}", flush=True)
        if outcome.seconds > slowest[0]:
            slowest = (outcome.seconds, i)
        i += 1
        if not quiet and i % 500 == 0:
            rate = i / (time.perf_counter() - start)
            print(f"... {i} cases, {dict(tally)}, {rate:.1f} cases/s", flush=True)
    elapsed = time.perf_counter() - start
    print(f"\nseed {seed}: {i} cases in {elapsed:.0f} s ({i / max(elapsed, 1e-9):.1f} cases/s)")
    print(f"slowest case: index {slowest[1]}, {slowest[0]:.2f} s")
    print("\ninvalid results by known bug (or NEW):")
    for text, n in known.most_common():
        print(f"  {n:6d}  {text}")
    print("\nclear errors by kind:")
    for text, n in errors.most_common():
        print(f"  {n:6d}  {text}")
    print("\nvalid / all, by mesh x curve kind (the weakest ten):")
    share = sorted(by_kind.items(), key=lambda kv: kv[1]["valid"] / sum(kv[1].values()))
    for name, c in share[:10]:
        print(f"  {c['valid']:5d} / {sum(c.values()):5d}  {name}")
    print("\nvalid / all, by mesh kind:")
    for mesh in sorted({k.split(" x ")[0] for k in by_kind}):
        rows = [c for k, c in by_kind.items() if k.split(" x ")[0] == mesh]
        v, n = sum(c["valid"] for c in rows), sum(sum(c.values()) for c in rows)
        print(f"  {v:5d} / {n:5d}  {mesh}")
    return i, tally


def replay(paths: list[str], timeout: float) -> collections.Counter:
    tally = collections.Counter()
    for p in paths:
        record = json.loads(Path(p).read_text())
        case = Case(**record["case"])
        outcome = run_one(case, timeout)
        tally[outcome.verdict] += 1
        tally["known"] += bool(outcome.verdict == "invalid" and outcome.known)
        print(f"{p}: was {record['verdict']}, now {outcome.verdict} {outcome.error_type}")
        if outcome.message:
            print("   ", outcome.message.strip().splitlines()[-1][:300])
    return tally


def tally_line(n: int, tally: collections.Counter) -> str:
    return (
        f"{n} cases, {tally['valid']} valid, {tally['error']} clear errors, "
        f"{tally['invalid']} invalid ({tally['known']} of them known bugs), "
        f"{tally['crash']} crashes"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0, help="seed of the case generator")
    parser.add_argument("--cases", type=int, default=10**9, help="stop after this many cases")
    parser.add_argument("--budget", type=float, default=600.0, help="stop after this many s")
    parser.add_argument("--case-timeout", type=float, default=60.0, help="a hang after this")
    parser.add_argument("--failures", type=Path, default=Path("fuzz-failures"))
    parser.add_argument("--replay", nargs="+", help="re-run failure files instead")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument(
        "--keep-errors", metavar="REGEX", help="also write clear errors whose message matches"
    )
    parser.add_argument("--case", type=int, help="run only case CASE of --seed (and print it)")
    args = parser.parse_args(argv)
    if args.case is not None:
        case = random_case(np.random.default_rng([args.seed, args.case]))
        print(repr(case))
        outcome = run_one(case, args.case_timeout)
        print(f"{outcome.verdict} {outcome.error_type} {outcome.seconds:.2f} s {outcome.message}")
        n, tally = 1, collections.Counter([outcome.verdict])
        tally["known"] += bool(outcome.verdict == "invalid" and outcome.known)
    elif args.replay:
        tally = replay(args.replay, args.case_timeout)
        n = sum(tally.values())
    else:
        n, tally = fuzz(
            args.seed,
            args.cases,
            args.budget,
            args.case_timeout,
            args.failures,
            args.quiet,
            args.keep_errors,
        )
    print(tally_line(n, tally))
    return 0 if tally["invalid"] - tally["known"] == tally["crash"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
