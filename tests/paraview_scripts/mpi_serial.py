"""pvbatch mpi_serial.py OUTDIR NAME...

The serial reference of each parallel case that mpi_cases.py wrote: the pieces of
OUTDIR/NAME/input.pvtu appended in rank order (points merged by exact coordinates)
and the curve rank 0 had, through CurveInsertFilter in one process (the same numpy
and VTK as the parallel run, so the results may be compared bit for bit).
Writes OUTDIR/NAME/serial_port{0,1,2}.vt[up].
"""

import os
import sys

import mpi_common

from pvcurveinsert.algorithm import CurveInsertFilter

out_dir, *names = sys.argv[1:]
for name in names:
    folder = os.path.join(out_dir, name)
    mesh = mpi_common.appended(mpi_common.pieces_of(os.path.join(folder, "input.pvtu")))
    curve = next(
        c for c in mpi_common.pieces_of(os.path.join(folder, "curve.pvtp")) if c.GetNumberOfPoints()
    )
    f = CurveInsertFilter()
    f.SetInputDataObject(0, mesh)
    f.SetInputDataObject(1, curve)
    f.Update()
    mpi_common.write(mesh, os.path.join(folder, "serial_input.vtu"))
    for port, ext in ((0, "vtu"), (1, "vtu"), (2, "vtp")):
        out = f.GetOutputDataObject(port)
        mpi_common.write(out, os.path.join(folder, f"serial_port{port}.{ext}"))
