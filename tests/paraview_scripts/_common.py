"""Shared by the scripts pvpython runs for tests/test_paraview.py (ParaView 5.11's Python).

The scripts are run as ``pvpython SCRIPT ARGS...``; pvpython puts the script's
folder on ``sys.path``, so they import this module by name.
"""

import inspect
import json
import sys

# ParaView 5.11's plugin loader calls inspect.getargspec, which Python 3.11 removed.
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec

EXAMPLE1_CURVE = [0.0, 0.5, 0.0, 0.3, 0.4, 0.0, 0.7, 0.6, 0.0, 1.0, 0.5, 0.0]
MOVED_CURVE = [0.0, 0.45, 0.0, 0.3, 0.35, 0.0, 0.7, 0.62, 0.0, 1.0, 0.55, 0.0]


def load_plugin(path, namespace):
    """Load the plugin into ``namespace``; True on success (LoadPlugin raises on failure)."""
    from paraview.simple import LoadPlugin

    try:
        LoadPlugin(path, remote=False, ns=namespace)
    except RuntimeError as exc:
        print(f"LoadPlugin failed: {exc}", file=sys.stderr)
        return False
    return "CurveInsert" in namespace


def write_json(path, data):
    with open(path, "w") as stream:
        json.dump(data, stream, indent=1)


def write_dataset(dataset, stem):
    """Write a fetched dataset with the XML writer of its type; returns the file name."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter, vtkXMLUnstructuredGridWriter

    if dataset.IsA("vtkPolyData"):
        writer, name = vtkXMLPolyDataWriter(), stem + ".vtp"
    else:
        writer, name = vtkXMLUnstructuredGridWriter(), stem + ".vtu"
    writer.SetFileName(name)
    writer.SetInputData(dataset)
    writer.Write()
    return name


def field_data(dataset):
    """Numeric field arrays of ``dataset`` as {name: first value}."""
    out = {}
    fd = dataset.GetFieldData()
    for i in range(fd.GetNumberOfArrays()):
        array = fd.GetArray(i)
        if array is not None and array.GetNumberOfTuples() == 1:
            out[array.GetName()] = array.GetTuple1(0)
    return out
