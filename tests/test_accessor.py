"""``mesh.curveinsert``: registered whatever the import order, documented like insert_curve."""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest

import pvcurveinsert.api
from pvcurveinsert.api import CurveInsertAccessor, insert_curve

USE = """
import inspect
m = pv.Plane(i_resolution=6, j_resolution=6).triangulate()
out = m.curveinsert.insert([[-0.3, 0.1], [0.3, -0.1]])
params = inspect.signature(m.curveinsert.insert).parameters
print(out.n_cells > m.n_cells, "length_scale_factor" in params)
"""


@pytest.mark.parametrize(
    "imports",
    [
        "import pvcurveinsert\nimport pyvista as pv",
        "import pyvista as pv\nimport pvcurveinsert",
        "import pyvista as pv",  # never imported: PyVista finds it through the entry point
    ],
)
def test_accessor_whatever_the_import_order(imports):
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", imports + USE],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, (
        f"{done.stderr}\n(the 'pyvista.accessors' entry point needs the package installed: "
        "pip install -e .)"
    )
    assert done.stdout.split() == ["True", "True"]


def test_accessor_method_carries_insert_curves_signature_and_doc():
    method = CurveInsertAccessor.insert
    ours = list(inspect.signature(method).parameters)
    theirs = list(inspect.signature(insert_curve).parameters)
    assert ours == ["self", *theirs[1:]]
    assert "insert_curve(mesh, curve, **options)" in method.__doc__
    for text in ("length_scale_factor : float", "Returns", "Raises"):
        assert text in method.__doc__
    assert pvcurveinsert.api.__name__ == "pvcurveinsert.api"
