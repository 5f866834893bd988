"""The curve insertion on a mesh split over MPI ranks (ParaView's ``pvbatch``/``pvserver``).

ParaView runs a filter's ``RequestData`` on every rank, each with its piece of
the mesh; :func:`insert_curve_mpi` is what :class:`~pvcurveinsert.algorithm.CurveInsertFilter`
runs then.  The design (DESIGN.md §11):

1. **Curve.** Every rank's curve input is gathered; identical copies (a source
   that runs on every rank) count once; all ranks then hold the same curves.
   (ParaView's Spline Source makes its points on rank 0 only.)
2. **Exact eq. (1) on every rank.** Piece-interface points are matched by
   their exact coordinates.  Each rank receives the cells of the other ranks
   around its interface points, so every point it owns sees its whole star;
   the sums of eq. (1) run over the cells in *serial order* (rank by rank, each
   piece in its own order), so the values are those of a serial run on the
   pieces appended in rank order, to the bit.
3. **The gathered band.** Each rank sends the cells with a vertex within a
   radius of the curve, with their data, to one rank (the one holding most of
   them).  Points are numbered there in serial order, the exact length scale
   and the whole mesh's boundary come along, and the serial engine runs on
   this sub-mesh with its checks taken as done.  The run is accepted only if
   every vertex of the band it used has its whole star in the sub-mesh: then
   the band, its frozen rim and every value the stages read are those of the
   serial run, and so is the result inside the band.  Otherwise the radius
   doubles and the run is repeated.
4. **Back to the owners.** Unchanged cells never leave their rank; the
   changed and new cells go to the rank that owned the input cell under their
   centroid (or the cell they modify).  Points shared by two ranks are copies
   of one computed point, so the pieces fit together bit for bit.
5. **Regions.** Each rank labels its own cells; the edges of the pieces'
   boundaries, with their labels, go to every rank, which joins the labels
   across matched non-interface edges and numbers the regions
   (:mod:`.regions`); each piece's ``CurveEdges`` are its own curve edges.
6. **Kept interfaces** (:mod:`.kept`).  Each piece's own interface record
   (``CurveEdges``, as an earlier MPI run writes it) and the Constraints input
   go to every rank as end coordinates; the gathering rank keeps those that are
   edges of its band, and the rest cut the regions and stay in each piece's
   ``CurveEdges``.  New curves are numbered after every kept id.
7. **Errors.** Each phase ends with an exchange of every rank's error (all
   ranks take part in every collective call, failed or not); the first error
   is raised on every rank, with the rank it came from.

Ghost cells (``vtkGhostType`` with the duplicate-cell bit) are not owned: they
are dropped on entry, and the outputs carry no ghost arrays.  The ``Original*Id``
arrays are ids in the rank's own input piece (-1 for entities that came from
another rank or are new).
"""

from .comm import Comm, agree, global_controller
from .driver import insert_curve_mpi

__all__ = ["Comm", "agree", "global_controller", "insert_curve_mpi"]
