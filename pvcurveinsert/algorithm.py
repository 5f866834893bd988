"""``CurveInsertFilter``: the curve insertion as a VTK algorithm with three inputs, three outputs.

Input port 0 is the triangle mesh (vtkUnstructuredGrid or vtkPolyData), input
port 1 the curve (vtkPolyData lines, or just points), optional input port 2
the "Constraints": polylines along mesh edges to keep (port 2 of an earlier
run, or edges from another mesher; matched by exact coordinates). Output port 0 is the new
mesh, port 1 the input mesh annotated with ``LengthScale``, ``Removed`` and
``MinAngle``, port 2 the inserted curve as polylines. Ports 0 and 1 have the
type of the input mesh (a vtkPolyData stays a vtkPolyData).

VTK swallows exceptions raised in ``RequestData``; this filter catches them
itself, reports the message through VTK's error channel (an ``ErrorEvent`` on the
filter if someone observes it, else vtkOutputWindow - ParaView's Output
Messages) and fails the update with empty outputs, never partial ones.
"""

from __future__ import annotations

import traceback
import warnings

from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkCommand, vtkObject, vtkOutputWindow
from vtkmodules.vtkCommonDataModel import (
    vtkDataObject,
    vtkDataSet,
    vtkPolyData,
    vtkUnstructuredGrid,
)
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm, vtkStreamingDemandDrivenPipeline

from .core.errors import CurveInsertError, InternalError, InvalidOptionError
from .core.options import OPTIONS, Options, OptionSpec
from .parallel import Comm, global_controller, insert_curve_mpi
from .vtkio import insert_curve_vtk, mesh_state, with_curve_kinds

_DEFAULTS = Options()


class _Aborted(Exception):
    """Raised from the progress callback when VTK asks the filter to abort."""


CONSTRAINTS_PORT = 2  # the optional input of polylines to keep


def _optional_input(port_info):
    """The vtkPolyData on an optional input port, or None when nothing is connected."""
    if port_info is None or port_info.GetNumberOfInformationObjects() == 0:
        return None
    return vtkPolyData.GetData(port_info)


def _distributed(info):
    """The MPI controller when this update is one piece of a mesh split over its ranks.

    ParaView under MPI asks each of its N ranks for piece k of N; a plain
    ``Update()`` (one piece), even inside an MPI pvbatch, runs serially on the
    process that asked -- the other ranks are not there to talk to.
    """
    key = vtkStreamingDemandDrivenPipeline.UPDATE_NUMBER_OF_PIECES()
    pieces = info.Get(key) if info is not None and info.Has(key) else 1
    controller = global_controller() if pieces > 1 else None
    if controller is None or controller.GetNumberOfProcesses() != pieces:
        return None
    return controller


def _closed_value(value):
    # VTK and ParaView speak integers: -1 is "auto" (None), 0 open, 1 closed.
    if value is None or (isinstance(value, int) and not isinstance(value, bool) and value == -1):
        return None
    if value in (0, 1):
        return bool(value)
    return value  # left for Options to reject with its message


def _bool_value(value):
    return bool(value) if value in (0, 1) else value


def _int_value(value):
    return int(value) if isinstance(value, float) and value.is_integer() else value


def _float_value(value):
    return float(value) if isinstance(value, int) and not isinstance(value, bool) else value


def _converter(spec: OptionSpec):
    """How a value from VTK or ParaView (ints for flags, -1 for "auto") becomes the option's."""
    if spec.type is bool:
        return _closed_value if spec.optional else _bool_value
    return {int: _int_value, float: _float_value}.get(spec.type, str)


def _accessors(spec: OptionSpec):
    """A VTK-style Set/Get pair for one option of the schema."""
    field, convert = spec.name, _converter(spec)

    def setter(self, value) -> None:
        self._set_option(field, convert(value))

    def getter(self):
        return self._options[field]

    extra = " None or -1: auto; 0: False; 1: True." if spec.optional else ""
    setter.__name__, getter.__name__ = f"Set{spec.vtk}", f"Get{spec.vtk}"
    setter.__doc__ = f"Set ``{field}`` (default {spec.default!r}). {spec.doc}{extra}"
    getter.__doc__ = f"Return ``{field}``."
    return setter, getter


def _with_option_accessors(cls):
    """Give ``cls`` a ``Set<vtk>``/``Get<vtk>`` pair per entry of the schema."""
    for spec in OPTIONS:
        setter, getter = _accessors(spec)
        setter.__qualname__ = f"{cls.__qualname__}.{setter.__name__}"
        getter.__qualname__ = f"{cls.__qualname__}.{getter.__name__}"
        setattr(cls, setter.__name__, setter)
        setattr(cls, getter.__name__, getter)
    return cls


@_with_option_accessors
class CurveInsertFilter(VTKPythonAlgorithmBase):
    """Insert the curve of input port 1 into the triangle mesh of input port 0.

    One ``SetXxx``/``GetXxx`` pair per option of the schema
    :data:`~pvcurveinsert.core.options.OPTIONS` (``Xxx`` its ``vtk`` name);
    setters call ``Modified()`` only when the value changes. Values are
    validated when the filter runs (a bad value makes the update fail with the
    message of :class:`~pvcurveinsert.core.errors.InvalidOptionError`).

    Examples
    --------
    >>> f = CurveInsertFilter()
    >>> f.SetMinAngle(20.0); f.GetMinAngle()
    20.0
    >>> f.GetOptions().min_angle
    20.0
    >>> f.GetNumberOfInputPorts(), f.GetNumberOfOutputPorts()
    (3, 3)
    """

    def __init__(self) -> None:
        VTKPythonAlgorithmBase.__init__(
            self, nInputPorts=3, inputType="vtkDataSet", nOutputPorts=3, outputType="vtkDataSet"
        )
        self._options = _DEFAULTS.as_dict()
        self._progress_floor = 0.0
        self.LastResult = None  # the InsertionResult of the last successful run
        # (mesh_state of the input, its CheckedMesh) from the last successful run:
        # re-executing on an unmodified mesh (a new curve, other options) skips the
        # whole-mesh checks.  It holds the input's measures: about 25 MB at 1 M points (70 MB
        # when the cells turn clockwise: the engine's counter-clockwise copy of them too).
        self._checked: tuple | None = None

    # ---------------------------------------------------------------- options

    def _set_option(self, field: str, value) -> None:
        old = self._options[field]
        if old != value or type(old) is not type(value):
            self._options[field] = value
            self.Modified()

    def SetOptions(self, options: Options) -> None:
        """Set every option from an :class:`Options` (``Modified()`` if any changed)."""
        for field, value in options.as_dict().items():
            self._set_option(field, value)

    def GetOptions(self) -> Options:
        """The current options, validated (raises ``InvalidOptionError``)."""
        return Options(**self._options)

    # ---------------------------------------------------------------- pipeline

    def FillInputPortInformation(self, port: int, info) -> int:
        kind = "vtkDataSet" if port == 0 else "vtkPolyData"
        info.Set(vtkAlgorithm.INPUT_REQUIRED_DATA_TYPE(), kind)
        if port == CONSTRAINTS_PORT:
            info.Set(vtkAlgorithm.INPUT_IS_OPTIONAL(), 1)
        return 1

    def FillOutputPortInformation(self, port: int, info) -> int:
        info.Set(vtkDataObject.DATA_TYPE_NAME(), "vtkPolyData" if port == 2 else "vtkDataSet")
        return 1

    def RequestDataObject(self, request, inInfo, outInfo) -> int:
        mesh = inInfo[0].GetInformationObject(0).Get(vtkDataObject.DATA_OBJECT())
        if mesh is None:
            return 0
        result_class = vtkPolyData if mesh.IsA("vtkPolyData") else vtkUnstructuredGrid
        wanted = (result_class(), mesh.NewInstance(), vtkPolyData())
        for port, prototype in enumerate(wanted):
            info = outInfo.GetInformationObject(port)
            current = info.Get(vtkDataObject.DATA_OBJECT())
            if current is None or current.GetClassName() != prototype.GetClassName():
                info.Set(vtkDataObject.DATA_OBJECT(), prototype)
        return 1

    def RequestData(self, request, inInfo, outInfo) -> int:
        mesh = vtkDataSet.GetData(inInfo[0])
        curve = vtkPolyData.GetData(inInfo[1])
        constraints = _optional_input(inInfo[CONSTRAINTS_PORT])
        outputs = [vtkDataSet.GetData(outInfo, port) for port in range(3)]
        for output in outputs:
            output.Initialize()
        self.LastResult = None
        self._progress_floor = 0.0
        controller = _distributed(outInfo.GetInformationObject(0))
        if controller is not None:  # pvbatch/pvserver under MPI: every rank is here
            if self.GetCrack():
                msg = (
                    "Crack is not supported under MPI yet: run the filter on one process "
                    "(or insert without Crack)"
                )
                return self._fail(InvalidOptionError(msg))
            return self._request_data_mpi(Comm(controller), mesh, curve, outputs, constraints)
        state = mesh_state(mesh)
        if self._checked is not None and self._checked[0] != state:
            self._checked = None  # another or a modified mesh: let the old checks go
        checked = self._checked[1] if self._checked is not None else None
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                *produced, result = insert_curve_vtk(
                    mesh,
                    curve,
                    self.GetOptions(),
                    progress=self._progress,
                    checked=checked,
                    constraints=constraints,
                    # The result's arrays are fresh and the filter's alone (and
                    # LastResult's): shared, not copied, into the output.
                    deep=False,
                )
        except _Aborted:
            self._report(vtkCommand.WarningEvent, "aborted; the outputs are empty")
            return 0
        except Exception as exc:  # VTK would swallow it: report it ourselves
            return self._fail(exc)
        self._forward(caught)
        for output, data in zip(outputs, produced, strict=True):
            output.ShallowCopy(data)
        self.LastResult = result
        self._checked = (state, result.checked_mesh)
        return 1

    def _fail(self, exc: Exception) -> int:
        """Report a failed run on VTK's error output (ParaView's Output Messages); 0."""
        if isinstance(exc, (CurveInsertError, ValueError)):  # the caller's to fix: says how
            self._report(vtkCommand.ErrorEvent, str(exc))
            return 0
        detail = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        if isinstance(exc, InternalError):  # an engine invariant failed: a bug of ours
            self._report(vtkCommand.ErrorEvent, f"internal error {exc!r}; please report:\n{detail}")
        else:
            self._report(vtkCommand.ErrorEvent, f"{type(exc).__name__}: {exc}\n{detail}")
        return 0

    def _request_data_mpi(self, comm: Comm, mesh, curve, outputs, constraints=None) -> int:
        """RequestData on one MPI rank (see :mod:`pvcurveinsert.parallel`).

        Every rank gets the same outcome: its share of the outputs, or the same
        error message on each rank's error output and empty outputs everywhere.
        """
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                *produced, result = insert_curve_mpi(
                    comm, mesh, curve, with_curve_kinds(self.GetOptions(), curve), constraints
                )
        except Exception as exc:  # the same class and message on every rank
            return self._fail(exc)
        self._forward(caught)
        for output, data in zip(outputs, produced, strict=True):
            output.ShallowCopy(data)
        self.LastResult = result
        return 1

    def GetOutput(self, port: int = 0):
        """The output data object of ``port`` (0 mesh, 1 annotated input, 2 curve)."""
        return self.GetOutputDataObject(port)

    # ---------------------------------------------------------------- helpers

    def _progress(self, fraction: float, stage: str) -> None:
        """The engine's progress callback: forwards to VTK, raises when aborted."""
        # A progress bar must not run backwards (the engine may retry with a wider band).
        self._progress_floor = min(max(float(fraction), self._progress_floor), 1.0)
        self.SetProgressText(stage)
        self.UpdateProgress(self._progress_floor)
        if self.GetAbortExecute():
            raise _Aborted

    def _forward(self, caught) -> None:
        """Engine warnings (QualityWarning, ...) to VTK's warning output; others to Python's."""
        for w in caught:
            if issubclass(w.category, UserWarning):
                self._report(vtkCommand.WarningEvent, f"{w.category.__name__}: {w.message}")
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)

    def _report(self, event: int, text: str) -> None:
        """What vtkErrorMacro / vtkWarningMacro do, for a Python algorithm."""
        message = f"{type(self).__name__}: {text}"
        if self.HasObserver(event):
            self.InvokeEvent(event, message)
        elif vtkObject.GetGlobalWarningDisplay():
            window = vtkOutputWindow.GetInstance()
            if event == vtkCommand.ErrorEvent:
                window.DisplayErrorText(f"ERROR: {message}\n")
            else:
                window.DisplayWarningText(f"Warning: {message}\n")
