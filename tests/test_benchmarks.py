"""The scaling benchmark runs end to end at its smallest size (correctness, not speed)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import triangle

ROOT = Path(__file__).resolve().parents[1]


def load_script(name: str):
    """A script of benchmarks/ as a module (its own imports of ``scaling`` need the
    folder on ``sys.path``: the caller puts it there)."""
    path = ROOT / "benchmarks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def scaling():
    return load_script("scaling")


@pytest.fixture(scope="module")
def report(scaling, tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    argv = ["--sizes", "10000", "--reps", "1", "--json", str(out / "s.json")]
    argv += ["--plot", str(out / "s.png")]
    return scaling.main(argv), out


def test_smallest_size_measures_every_method(report, scaling):
    rep, out = report
    rows = rep["rows"]
    assert [r["curve"] for r in rows] == ["cubic", "circle"]
    for r in rows:
        assert 9_000 < r["vertices"] < 11_000
        for key in ("insert_s", "triangle_s", "copy_s", "band_work_s"):
            assert r[key] > 0.0
        assert set(r["stages_s"]) == set(scaling.STAGES)
        # our result keeps almost every vertex, a remesh from scratch almost none
        assert r["insert_unchanged"] > 0.95 and r["triangle_unchanged"] < 0.2
        assert r["insert_min_angle"] >= min(r["input_min_angle"], 25.65) - 1e-9
        assert r["triangle_min_angle"] >= 30.0 - 1e-9  # q30
        assert r["inserted"] > 50 and r["ms_per_curve_vertex"] > 0.0
        # the memory of each method was measured in its own process
        assert r["input_bytes"] > 10_000 * 24
        assert r["insert_rss"] > 0
        # a 10 k copy or remesh (~1 MB) may fit in memory the allocator already holds
        assert r["copy_rss"] >= 0 and r["triangle_rss"] >= 0
        assert min(r["insert_first_s"], r["triangle_first_s"], r["copy_first_s"]) > 0.0
    saved = json.loads((out / "s.json").read_text())
    assert saved["machine"]["numpy"] == np.__version__ and len(saved["rows"]) == 2
    assert {t["met"] for t in saved["targets"]} <= {True, False}
    assert (out / "s.png").stat().st_size > 10_000


def test_tables_have_a_row_per_size_and_curve(report, scaling):
    rows = report[0]["rows"]
    assert scaling.table(rows).count("\n| 10,067 |") == 2
    assert scaling.stage_table(rows).count("\n| 10,067 |") == 2
    assert scaling.first_call_table(rows).count("\n| 10,067 |") == 2
    assert "| target | measured | limit | met |" in scaling.target_table(scaling.targets(rows))


def test_meshes_are_cached_and_deterministic(scaling):
    points, tris = scaling.square_mesh(10_000)
    assert (scaling.CACHE / "square-10000.npz").exists()
    box, seg = scaling._square()
    again = triangle.triangulate({"vertices": box, "segments": seg}, scaling.switches(10_000))
    assert np.array_equal(points[:, :2], again["vertices"])
    assert np.array_equal(tris, again["triangles"])


@pytest.mark.parametrize("closed", [False, True])
def test_triangle_gets_the_curve_as_segments(scaling, closed):
    xy = np.array([[0.0, 0.5], [0.4, 0.45], [0.6, 0.55], [1.0, 0.5]])
    if closed:
        xy = np.array([[0.3, 0.3], [0.7, 0.3], [0.7, 0.7], [0.3, 0.7]])
    geo = scaling.triangle_input(xy, closed)
    out = triangle.triangulate(geo, "p")
    edges = {
        tuple(sorted(e))
        for t in out["triangles"]
        for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))
    }
    ids = [int(np.flatnonzero((out["vertices"] == p).all(axis=1))[0]) for p in xy]
    chain = ids + ids[:1] if closed else ids
    assert all(tuple(sorted(e)) in edges for e in zip(chain[:-1], chain[1:], strict=True))
    # the square's sides are split where the open curve ends on them
    assert len(geo["segments"]) == (4 + 4 if closed else 6 + 3)


def test_stage_script_prints_a_row_per_size_and_curve():
    import subprocess
    import sys

    script = ROOT / "benchmarks" / "stages.py"
    cmd = [sys.executable, str(script), "--sizes", "10000", "--reps", "1"]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=300)
    rows = [line for line in done.stdout.splitlines() if line.startswith("| 10,")]
    assert [r.split("|")[2].strip() for r in rows] == ["cubic", "circle"]
    for r in rows:
        total = float(r.rstrip(" |").split("|")[-1])
        assert total > 0.0


def test_pages_script_compares_both_modes(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    module = load_script("pages")
    medians = module.compare(10_000, "cubic", procs=1, reps=1)
    # the library switched the advice off, except where the variable asked for it
    assert medians["ordinary"]["advice_in_call"] == [False]
    assert medians["huge"]["advice_in_call"] == [True]
    for r in medians.values():
        assert r["first_s"] > 0.0 and r["loop_s"] > 0.0 and r["first_faults"] > 0
    assert module.table(medians).count("\n| ") == 2  # a row per mode


def test_reexecute_script_reuses_the_checks_only_while_the_mesh_is_unchanged(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    module = load_script("reexecute")
    res = module.measure(10_000, "cubic", reps=2)  # raises if a flag is not as expected
    for mode in ("reused", "checked"):
        r = res[mode]
        assert 0.0 < r["band"] < r["update"] and r["whole_mesh"] == pytest.approx(
            r["update"] - r["band"]
        )
    assert res["copy"] > 0.0
    res = {"vtk": res, "load": [1.0, 1.0], "paraview": None}
    text = module.report_markdown(res, 10_067, "cubic", 2)
    assert (
        text.count("| VTK filter |") == 2 and text.count("  PASS  ") + text.count("  FAIL  ") == 2
    )
    assert [t[0] for t in module.targets(res)] == [
        "VTK filter: update after moving the curve, ms",
        "VTK filter: whole-mesh share / deep copy",
    ]


def test_revisions_are_timed_alternately_in_their_own_trees(monkeypatch):
    import subprocess

    module = load_script("compare_revisions")
    calls = []

    def fake_child(tree, n, curve, reps, opt_in=True):
        calls.append((tree, n, curve))
        assert (Path(tree) / "pvcurveinsert" / "core" / "pipeline.py").exists()
        wall = [2.0 if tree == module.ROOT else 1.0] * reps
        return {"wall": wall, "engine": [1.0] * reps, "cpu": [1.0] * reps}

    monkeypatch.setattr(module, "run_child", fake_child)
    monkeypatch.setattr(module, "ensure_meshes", lambda sizes: None)
    rows = module.main(["--old", "HEAD", "--sizes", "10", "--curves", "cubic", "--rounds", "3"])
    old_tree = calls[0][0]
    assert old_tree != module.ROOT
    assert [c[0] for c in calls] == [old_tree, module.ROOT, module.ROOT, old_tree] + [
        old_tree,
        module.ROOT,
    ]
    assert rows[0]["ratio_wall"] == 2.0 and rows[0]["ratio_engine"] == 1.0
    assert "**2.000** (> 1.05)" in module.table(rows, "HEAD", "WORKTREE")
    listed = subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "list"], capture_output=True, text=True, check=True
    ).stdout
    assert str(old_tree) not in listed  # the temporary worktree is gone


def test_revision_children_use_the_code_of_their_tree():
    module = load_script("compare_revisions")
    got = module.run_child(module.ROOT, 10_000, "cubic", 1)
    assert len(got["wall"]) == 1 and got["wall"][0] > 0.0 and got["engine"][0] > 0.0


def test_parallel_summary_compares_the_slowest_rank_and_the_gathering_rank():
    module = load_script("parallel")
    serial = module.parse(
        [
            "RANK 0 piece cells 800 rss 500 MB",
            "RANK 0 done cells 900 rss 900 MB time 2.00 s gathered -1 on rank -1",
        ]
    )
    mpi = module.parse(
        [
            "RANK 0 piece cells 400 rss 300 MB",
            "RANK 1 piece cells 400 rss 310 MB",
            "RANK 0 done cells 450 rss 600 MB time 1.50 s gathered 40 on rank 1",
            "RANK 1 done cells 450 rss 950 MB time 1.60 s gathered 40 on rank 1",
        ]
    )
    assert mpi[1] == {
        "cells": 400,
        "rss_piece": 310,
        "rss_done": 950,
        "extra": "time 1.60 s gathered 40 on rank 1",
        "time": 1.6,
        "gathered": 40,
        "gather_rank": 1,
    }
    lines = module.summary([serial], [mpi], 2)
    assert lines[1].startswith("  PASS") and "1.60 s vs 2.00 s" in lines[1]
    # rank 1 gathered: its 950 MB, not rank 0's 600 MB, is compared with serial's 900 MB
    assert lines[2].startswith("  FAIL") and "950 MB vs 900 MB" in lines[2]
    assert len(module.table("serial", serial)) == 1


def test_scaling_summary_gives_a_verdict_per_target_and_the_cgal_comparison(report, scaling):
    rep = report[0]
    text = scaling.summary(rep)
    assert text.count("  PASS  ") + text.count("  FAIL  ") == len(rep["targets"])
    with_cgal = [dict(r, cgal_s=0.01, cgal_ms_per_curve_vertex=0.02) for r in rep["rows"]]
    assert (
        len(scaling.cgal_lines(with_cgal)) == 2
        and scaling.cgal_lines(
            [{k: v for k, v in r.items() if not k.startswith("cgal")} for r in rep["rows"]]
        )
        == []
    )
    assert "first call insert / Triangle" in scaling.table(rep["rows"])
