"""Imports point down only: core is numpy + stdlib, the VTK layer adds vtkmodules only.

This is what lets the engine and the filter run inside ParaView's own Python
(VTK 9.2, numpy 1.24, no PyVista, maybe no SciPy).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "pvcurveinsert"
STDLIB = set(sys.stdlib_module_names)


def imported_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text())):
        roots |= imported_roots_of(node)
    return roots


# The optional compiled kernels (see core/_accel.py): numba, imported inside a try.
OPTIONAL = {"_accel_numba.py": {"numba"}}


@pytest.mark.parametrize("path", sorted((PKG / "core").glob("*.py")), ids=lambda p: p.name)
def test_core_imports_only_numpy_and_stdlib(path):
    extra = imported_roots(path) - STDLIB - {"numpy", "__future__"} - OPTIONAL.get(path.name, set())
    assert not extra, f"{path.name} imports {sorted(extra)}"


@pytest.mark.parametrize("name", sorted(OPTIONAL))
def test_optional_imports_are_guarded(name):
    """Each optional import sits in a ``try`` whose handler catches ImportError."""
    tree = ast.parse((PKG / "core" / name).read_text())
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Try) and any(
            isinstance(h.type, ast.Name) and h.type.id == "ImportError" for h in node.handlers
        ):
            for inner in node.body:
                guarded |= imported_roots_of(inner)
    for node in ast.walk(tree):
        roots = imported_roots_of(node)
        if roots & OPTIONAL[name]:
            assert roots <= guarded, f"{name}: an unguarded import of {sorted(roots)}"


def imported_roots_of(node: ast.AST) -> set[str]:
    if isinstance(node, ast.Import):
        return {a.name.split(".")[0] for a in node.names}
    if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
        return {node.module.split(".")[0]}
    return set()


@pytest.mark.parametrize("name", ["vtkio.py", "algorithm.py", "progress.py"])
def test_vtk_layer_imports_only_vtkmodules(name):
    extra = imported_roots(PKG / name) - STDLIB - {"numpy", "vtkmodules", "__future__", "tqdm"}
    assert not extra, f"{name} imports {sorted(extra)}"


def test_plugin_file_needs_no_pyvista():
    plugin = PKG.parent / "paraview_plugin" / "CurveInsertPlugin.py"
    assert "pyvista" not in imported_roots(plugin)
    assert plugin.stem != "pvcurveinsert"  # would shadow the package in ParaView


def test_filter_import_pulls_in_no_pyvista_or_scipy():
    code = (
        "import sys, pvcurveinsert, pvcurveinsert.algorithm, pvcurveinsert.core.pipeline\n"
        "bad = sorted(m for m in ('pyvista', 'scipy', 'vtk', 'matplotlib', 'numba')"
        " if m in sys.modules)\n"
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
