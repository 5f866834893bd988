"""Python objects between MPI ranks over ParaView's ``vtkMultiProcessController``,
and the rule that keeps the ranks in step: every phase of the parallel run ends
with an exchange of every rank's error (:func:`agree`), so all ranks raise the
same error or none does, and no rank waits in a collective call another skipped.
"""

from __future__ import annotations

import pickle
import time

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdTypeArray, vtkUnsignedCharArray

from ..core import errors

_TAG = 8117  # message tag of the point-to-point sends


def global_controller():
    """ParaView's MPI controller when more than one process runs, else None.

    Examples
    --------
    >>> global_controller() is None  # a plain Python process
    True
    """
    try:
        from vtkmodules.vtkParallelCore import vtkMultiProcessController
    except ImportError:  # pragma: no cover - every VTK build has it
        return None
    controller = vtkMultiProcessController.GetGlobalController()
    if controller is None or controller.GetNumberOfProcesses() < 2:
        return None
    return controller


def _to_vtk_bytes(obj) -> vtkUnsignedCharArray:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    out = vtkUnsignedCharArray()
    out.SetNumberOfTuples(len(data))
    vtk_to_numpy(out)[:] = np.frombuffer(data, dtype=np.uint8)
    return out


def _from_bytes(buffer: np.ndarray):
    return pickle.loads(buffer.tobytes())  # noqa: S301 - our own ranks' messages


class Comm:
    """Python objects over a ``vtkMultiProcessController`` (pickled into byte arrays).

    Every rank must make the same collective calls in the same order.

    Examples
    --------
    >>> from vtkmodules.vtkParallelCore import vtkDummyController  # one process
    >>> comm = Comm(vtkDummyController())
    >>> comm.rank, comm.size, comm.allgather({"a": 1})
    (0, 1, [{'a': 1}])
    """

    def __init__(self, controller) -> None:
        self.controller = controller
        self.rank = controller.GetLocalProcessId()
        self.size = controller.GetNumberOfProcesses()

    def allgather(self, obj) -> list:
        """``obj`` of every rank, in rank order, on every rank."""
        send = _to_vtk_bytes(obj)
        count = vtkIdTypeArray()
        count.InsertNextValue(send.GetNumberOfTuples())
        counts = vtkIdTypeArray()
        self.controller.AllGather(count, counts)
        recv = vtkUnsignedCharArray()
        self.controller.AllGatherV(send, recv)
        sizes = vtk_to_numpy(counts).astype(np.int64)
        raw = vtk_to_numpy(recv)
        ends = np.cumsum(sizes)
        return [_from_bytes(raw[e - s : e]) for s, e in zip(sizes, ends, strict=True)]

    def send(self, obj, dest: int) -> None:
        self.controller.Send(_to_vtk_bytes(obj), dest, _TAG)

    def recv(self, source: int):
        buffer = vtkUnsignedCharArray()
        self.controller.Receive(buffer, source, _TAG)
        return _from_bytes(vtk_to_numpy(buffer))


def _error_class(name: str):
    cls = getattr(errors, name, None)
    if isinstance(cls, type) and issubclass(cls, Exception):
        return cls
    return errors.InternalError


def agree(comm: Comm, exc: BaseException | None) -> None:
    """Raise the first rank's error on every rank (a collective call: all ranks make it).

    The exception keeps its class (one of :mod:`pvcurveinsert.core.errors`; anything
    else becomes an ``InternalError``) and its message names the rank it came from.

    Examples
    --------
    >>> from vtkmodules.vtkParallelCore import vtkDummyController
    >>> agree(Comm(vtkDummyController()), errors.InvalidCurveError("no curve"))
    Traceback (most recent call last):
    ...
    pvcurveinsert.core.errors.InvalidCurveError: no curve [MPI rank 0 of 1]
    """
    every = comm.allgather(None if exc is None else (type(exc).__name__, str(exc)))
    for rank, item in enumerate(every):
        if item is None:
            continue
        name, text = item
        if "[MPI rank " not in text:
            text = f"{text} [MPI rank {rank} of {comm.size}]"
        raise _error_class(name)(text)


def _phase(comm: Comm, fn, *args):
    """Run ``fn`` on this rank; then every rank learns whether any rank failed."""
    try:
        out = fn(*args)
    except Exception as exc:  # noqa: BLE001 - every error must reach every rank
        agree(comm, exc)
        raise  # pragma: no cover - agree raised
    agree(comm, None)
    return out


class _Phases:
    """``phase(fn, *args)``: :func:`_phase` on ``comm``, timed per function (this rank's
    seconds, including the wait for the slowest rank at the end)."""

    def __init__(self, comm: Comm) -> None:
        self.comm, self.times = comm, {}

    def __call__(self, fn, *args):
        t = time.perf_counter()
        try:
            return _phase(self.comm, fn, *args)
        finally:
            self.add(fn.__name__.strip("_"), time.perf_counter() - t)

    def add(self, name: str, seconds: float) -> None:
        self.times[name] = self.times.get(name, 0.0) + seconds
