"""ParaView plugin entry: the "Curve Insert" filter (Filters > pvcurveinsert > Curve Insert).

The plugin itself ships inside the package, as
``pvcurveinsert/paraview_plugin/CurveInsertPlugin.py``, so that a wheel install
has it too; ``pvcurveinsert paraview-setup`` prints where it is. This file is
the entry a checkout offers (Tools > Manage Plugins > Load New..., or this
folder on ``PV_PLUGIN_PATH``): ParaView collects every decorated filter class
in a plugin module's namespace, so importing the class here is enough. Load
one of the two files, not both (they define the same filter).

ParaView's own Python must be able to import ``pvcurveinsert``, and on Debian
12 (ParaView 5.11, Python 3.11) ``inspect.getargspec`` must be restored before
ParaView's plugin loader runs: ``pvcurveinsert paraview-setup`` writes the
``.pth`` file that does both (docs/paraview.md).
"""

import importlib.util
import sys

if importlib.util.find_spec("pvcurveinsert") is None:
    _msg = (
        "Curve Insert plugin: the Python package 'pvcurveinsert' is not importable from "
        f"ParaView's Python ({sys.version.split()[0]}); run 'pvcurveinsert paraview-setup', or "
        "start ParaView with the folder that contains the pvcurveinsert package on PYTHONPATH "
        "(for example PYTHONPATH=/path/to/pvcurveinsert-checkout paraview), not a virtualenv's "
        "site-packages."
    )
    raise RuntimeError(_msg)

from pvcurveinsert.paraview_plugin.CurveInsertPlugin import (  # noqa: E402, F401
    CurveInsert,
    paraview_plugin_name,
    paraview_plugin_version,
)
