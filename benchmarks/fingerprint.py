"""Bit-for-bit fingerprints of a fixed set of insertions, to prove a refactor changes no output.

    python benchmarks/fingerprint.py --write benchmarks/fingerprints.json   # record
    python benchmarks/fingerprint.py --check benchmarks/fingerprints.json   # compare

Each case runs ``insert_curve`` on a shipped mesh (the Table 1 meshes of Examples 1-4
in both length-scale factors, plus a few option variants) and hashes every output
array: points, cells, every point/cell/field array of the mesh and of the curve
output.  Timing statistics are left out.  ``--check`` prints the cases whose hash
changed, array by array, and exits 1 if any did.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from pvcurveinsert import CurveInsertError, datasets, insert_curve

FACTORS = (1.0, math.sqrt(math.pi / math.sqrt(3.0)))
SHIPPED = (
    "example1-coarse",
    "example1-medium",
    "example2-coarse",
    "example2-medium",
    "example3-coarse",
    "example3-medium",
    "example4-uniform",
    "example4-graded",
)
VARIANTS = (
    ("example1-medium", {"equidistribution": "exact"}),
    ("example1-medium", {"smooth": False, "refine": False}),
    ("example2-coarse", {"min_angle": 30.0}),
    ("example3-coarse", {"removal_factor": 0.3}),
)
# Field-data entries that are timings or depend on the machine, not on the result.
VOLATILE = ("Time", "Seconds", "ReusedMeshChecks")


def digest(array) -> str:
    a = np.ascontiguousarray(np.asarray(array))
    h = hashlib.sha256(str((a.dtype.str, a.shape)).encode())
    if a.dtype.kind in "OUS":
        h.update(repr(a.tolist()).encode())
    else:
        h.update(a.tobytes())
    return h.hexdigest()[:16]


def fingerprint(mesh, curve, kind: str, options: dict) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out, res = insert_curve(mesh, curve, kind=kind, return_result=True, **options)
        except CurveInsertError as exc:
            return {"error": f"{type(exc).__name__}: {exc}"}
    prints = {"points": digest(res.points), "triangles": digest(res.triangles)}
    for group in (
        "point_data",
        "cell_data",
        "input_point_data",
        "input_cell_data",
        "curve_point_data",
        "curve_cell_data",
    ):
        for name, values in sorted(getattr(res, group).items()):
            prints[f"{group}/{name}"] = digest(values)
    for name, values in sorted(res.field_data.items()):
        if not any(word in name for word in VOLATILE):
            prints[f"field_data/{name}"] = digest(values)
    prints["curve_points"] = digest(res.curve_points)
    prints["curve_edges"] = digest(res.curve_edges)
    prints["vtk_output"] = digest(np.asarray(out.points)) + digest(np.asarray(out.cells))
    return prints


def cases():
    for name in SHIPPED:
        mesh, (curve, kind) = datasets.example_inputs(name)
        for factor in FACTORS:
            yield f"{name} LS x {factor:.4f}", mesh, curve, kind, {"length_scale_factor": factor}
    for name, options in VARIANTS:
        mesh, (curve, kind) = datasets.example_inputs(name)
        yield f"{name} {options}", mesh, curve, kind, options


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", type=Path, help="record the fingerprints to this JSON file")
    group.add_argument("--check", type=Path, help="compare against this JSON file")
    args = parser.parse_args(argv)
    now = {label: fingerprint(m, c, kind, opts) for label, m, c, kind, opts in cases()}
    if args.write:
        args.write.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        print(f"{len(now)} cases written to {args.write}")
        return 0
    before = json.loads(args.check.read_text())
    changed = 0
    for label in sorted(set(before) | set(now)):
        old, new = before.get(label, {}), now.get(label, {})
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        if diff:
            changed += 1
            print(f"CHANGED {label}: {', '.join(diff)}")
    print(f"{len(now)} cases, {changed} changed")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
