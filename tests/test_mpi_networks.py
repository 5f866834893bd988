"""Curve networks (several curves in one call, per-curve kinds) on a mesh split over MPI ranks.

Each case must give what the serial run on the appended pieces gives (cells,
arrays, the Region partition) or the same clear error on every rank: in-process
ranks (:func:`test_mpi.run_ranks`) and real ParaView (``mpirun -np 2 pvbatch --mpi``
with ``tests/paraview_scripts/mpi_networks.py``).
"""

from __future__ import annotations

import json
import queue
import subprocess
import threading

import numpy as np
import pytest
from test_mpi import (
    DATA,
    SCRIPTS,
    TIMEOUT,
    ThreadComm,
    _tool,
    as_arrays,
    centroid_x,
    check_case,
    circle_points,
    field_table,
    labels_by_x,
    load_case,
    mpirun,
    pv_env,  # noqa: F401 (the fixture)
    read_vtu,
    run_ranks,
    same_as_serial,
    serial_run,
    split,
    with_region,
)
from vtkmodules.util.numpy_support import vtk_to_numpy

from pvcurveinsert.core import errors, names
from pvcurveinsert.core.options import Options
from pvcurveinsert.parallel import insert_curve_mpi
from pvcurveinsert.parallel.curves import local_share, merged_curves
from pvcurveinsert.vtkio import arrays_to_polydata, with_curve_kinds


def line(a, b):
    return np.array([[a[0], a[1], 0.0], [b[0], b[1], 0.0]])


PLUS = [line((0.0, 0.5), (1.0, 0.5)), line((0.5, 0.0), (0.5, 1.0))]
HASH = [
    line((0.0, 0.35), (1.0, 0.35)),
    line((0.0, 0.65), (1.0, 0.65)),
    line((0.35, 0.0), (0.35, 1.0)),
    line((0.65, 0.0), (0.65, 1.0)),
]
SPLINE = np.array([[0.0, 0.3, 0], [0.3, 0.2, 0], [0.7, 0.4, 0], [1.0, 0.3, 0]])
POLYLINE = np.array([[0.2, 0.0, 0], [0.4, 0.6, 0], [0.6, 0.5, 0], [0.8, 1.0, 0]])
# A spline from the bottom ending on the interior of a spline across the square.
TEE = [
    np.array([[0.0, 0.5, 0], [0.3, 0.45, 0], [0.7, 0.55, 0], [1.0, 0.5, 0]]),
    np.array([[0.5, 0.0, 0], [0.45, 0.25, 0], [0.5, 0.5, 0]]),
]
# (curves, regions, pairs of curves that meet: each pair once per shared vertex)
NETWORKS = {
    "plus": (PLUS, 4, [(0, 1)]),
    "hash": (HASH, 9, [(0, 2), (0, 3), (1, 2), (1, 3)]),
    "tee": (TEE, 3, [(0, 1)]),
}
CUTS = [[0.5], [0.42]]  # a cut through the junction of the '+', and one beside it


@pytest.fixture(scope="module")
def medium():
    return read_vtu(DATA / "example1-medium.vtu")


def lines_polydata(curves, kinds=None):
    """The curves as one polydata, a line cell each; ``kinds`` the CurveKind cell array."""
    points = np.concatenate(curves)
    ends = np.cumsum([0] + [len(c) for c in curves])
    cell_data = None if kinds is None else {"CurveKind": np.asarray(kinds, dtype=np.int32)}
    cells = [np.arange(ends[i], ends[i + 1]) for i in range(len(curves))]
    return arrays_to_polydata(points, lines=cells, cell_data=cell_data)


def regions(outs) -> set:
    return set().union(*(vtk_to_numpy(o.GetCellData().GetArray(names.REGION)) for o in outs))


def chain_vertices(outs) -> dict:
    """Per curve id, the coordinates of its chain's vertices over all pieces (CurveEdges)."""
    out: dict = {}
    for o in outs:
        table = field_table(o, names.CURVE_EDGES)
        if o.GetNumberOfCells() == 0 or table is None:
            continue
        pts = as_arrays(o)[0]
        for a, b, c in table.tolist():
            out.setdefault(c, set()).update({tuple(pts[a, :2]), tuple(pts[b, :2])})
    return out


def check_network(outs, n_regions, meeting, n_curves):
    meshes = [o[0] for o in outs]
    assert len(regions(meshes)) == n_regions
    chains = chain_vertices(meshes)
    assert sorted(chains) == list(range(n_curves))
    for i in range(n_curves):
        for j in range(i + 1, n_curves):
            shared = chains[i] & chains[j]
            assert len(shared) == meeting.count((i, j)), (i, j, shared)


@pytest.mark.parametrize("cut", CUTS)
@pytest.mark.parametrize("where", ["rank0", "every"])
@pytest.mark.parametrize("name", sorted(NETWORKS))
def test_a_network_in_one_call_matches_serial(medium, name, where, cut):
    """'+', '#' and a T-junction, as vtkPolyData on rank 0 or on both ranks."""
    curves, n_regions, meeting = NETWORKS[name]
    pieces = split(medium, labels_by_x(medium, cut))
    poly = lines_polydata(curves)
    per_rank = [poly, None] if where == "rank0" else [poly, lines_polydata(curves)]
    outs = check_case(pieces, per_rank, curves)
    check_network(outs, n_regions, meeting, len(curves))


def test_a_network_as_arrays_split_over_the_ranks_matches_serial(medium):
    """Arrays as insert_curve takes them; rank 1 holds the second line: the curves are
    numbered in rank order, as in the serial run on the list rank 0's then rank 1's."""
    pieces = split(medium, labels_by_x(medium, [0.5]))
    outs = check_case(pieces, [PLUS[:1], PLUS[1:]], PLUS)
    check_network(outs, 4, [(0, 1)], 2)


def test_per_curve_kind_from_python_matches_serial(medium):
    pieces = split(medium, labels_by_x(medium, [0.42]))
    options = Options(kind=("spline", "polyline"))
    outs = check_case(pieces, [[SPLINE, POLYLINE], None], [SPLINE, POLYLINE], options)
    check_network(outs, 4, [(0, 1)], 2)


def test_a_circle_crossed_by_a_line_on_scattered_pieces_matches_serial(medium):
    """Cells dealt to 2 ranks at random (pieces in many bits); an input Region; the
    circle (closed by the per-curve ``closed``, its first point not repeated) on rank 0,
    the line on rank 1: the per-curve values, the same on both ranks, count the curves
    in rank order.  The disc and the rest are cut in two by the line, and the input
    regions (left and right half, ids 0 and 1) split again by them."""
    mesh = with_region(medium, np.where(centroid_x(medium) < 0.5, 0, 1).astype(np.int32))
    pieces = split(mesh, np.random.default_rng(11).integers(0, 2, mesh.GetNumberOfCells()))
    ring = circle_points((0.45, 0.5), 0.3)[:-1]
    cross = line((0.0, 0.52), (1.0, 0.47))
    options = Options(closed=(True, False), kind=("spline", "polyline"))
    outs = check_case(pieces, [[ring], [cross]], [ring, cross], options, previous_max=1)
    check_network(outs, 8, [(0, 1), (0, 1)], 2)  # two crossings


def run_ranks_each(pieces, curves, options):
    """:func:`test_mpi.run_ranks` with each rank's own options (as the filter makes them)."""
    size = len(pieces)
    hub = {
        "size": size,
        "slots": [None] * size,
        "barrier": threading.Barrier(size),
        "queues": {(a, b): queue.Queue() for a in range(size) for b in range(size)},
    }
    out = [None] * size

    def work(rank):
        try:
            comm = ThreadComm(hub, rank)
            out[rank] = insert_curve_mpi(comm, pieces[rank], curves[rank], options[rank])
        except Exception as exc:  # noqa: BLE001 - returned for the test to look at
            out[rank] = exc

    threads = [threading.Thread(target=work, args=(r,)) for r in range(size)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a rank hangs"
    return out


@pytest.mark.parametrize("cut", [[0.3], [0.5], [0.7]])
@pytest.mark.parametrize("where", ["rank0", "rank1", "every"])
def test_curve_kind_array_on_some_ranks_matches_serial(medium, cut, where):
    """The filter's options: CurveKind makes a per-curve kind only on the ranks holding
    the curve.  Whichever rank gathers (cuts 0.3, 0.5: rank 1; 0.7: rank 0), the kinds
    go with the curves (before, a gathering rank without the array used its own kind)."""
    pieces = split(medium, labels_by_x(medium, cut))
    curve = lines_polydata([SPLINE, POLYLINE], kinds=[0, 1])
    empty = arrays_to_polydata(np.zeros((0, 3)), lines=[])
    per_rank = {"rank0": [curve, empty], "rank1": [empty, curve], "every": [curve, curve]}[where]
    outs = run_ranks_each(pieces, per_rank, [with_curve_kinds(Options(), c) for c in per_rank])
    assert not any(isinstance(o, Exception) for o in outs), outs
    serial_mesh, serial = serial_run(pieces, curve)
    same_as_serial([o[:3] for o in outs], serial_mesh, serial[:3])


def test_overlapping_curves_are_an_error_on_every_rank(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    overlap = [line((0.0, 0.5), (1.0, 0.5)), line((0.2, 0.5), (0.8, 0.5))]
    outs = run_ranks(pieces, [lines_polydata(overlap), None])
    assert all(isinstance(o, errors.InvalidCurveError) for o in outs), outs
    assert isinstance(outs[0], ValueError)
    assert len({str(o) for o in outs}) == 1 and "curve 0 and curve 1 overlap" in str(outs[0])


def test_a_curve_twice_on_one_rank_is_two_curves_as_serially(medium):
    """Only copies on different ranks are merged: twice on one rank overlaps itself."""
    pieces = split(medium, labels_by_x(medium, [0.5]))
    outs = run_ranks(pieces, [[PLUS[0], PLUS[0]], [PLUS[0]]])
    assert all(isinstance(o, errors.InvalidCurveError) for o in outs), outs
    assert "curve 0 and curve 1 overlap" in str(outs[0])


def test_per_curve_kinds_that_neither_fit_nor_agree_are_an_error_on_every_rank(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    options = [Options(kind=("spline", "polyline")), Options(kind="polyline")]
    outs = run_ranks_each(pieces, [[SPLINE], None], options)
    assert all(isinstance(o, errors.InvalidOptionError) for o in outs), outs
    assert len({str(o) for o in outs}) == 1 and "kind differs between the MPI ranks" in str(outs[0])


def test_merged_curves_pairs_values_with_their_curves():
    a, b = SPLINE[:, :2], POLYLINE[:, :2]
    shares = [
        local_share([a], Options(kind=("polyline",), closed=False)),
        local_share([a, b], Options(kind=("polyline", "spline"), closed=False)),
    ]
    curves, opt = merged_curves(shares, Options())
    assert [c.tobytes() for c in curves] == [a.tobytes(), b.tobytes()]
    assert opt.kind == ("polyline", "spline") and opt.closed is False
    # The same curve with another kind is another curve (then an overlap, as serially).
    shares[0] = local_share([a], Options(kind=("spline",), closed=False))
    curves, opt = merged_curves(shares, Options())
    assert len(curves) == 3 and opt.kind == ("spline", "polyline", "spline")
    with pytest.raises(errors.InvalidCurveError, match="no points on any MPI rank"):
        merged_curves([local_share([], Options())] * 2, Options())


# --------------------------------------------------------------------------- real ParaView + MPI


def _flat(curves):
    return [c.reshape(-1).tolist() for c in curves]


def _case(name, curves, kinds=None, where="rank0"):
    file = str(DATA / "example1-medium.vtu")
    return {"name": name, "file": file, "curves": _flat(curves), "kinds": kinds, "where": where}


CASES = [
    _case("plus", PLUS),
    _case("hash", HASH, where="every"),
    _case("kinds", [SPLINE, POLYLINE], kinds=[0, 1]),
    _case("tee", TEE),
    _case("bad", [line((0.0, 0.5), (1.0, 0.5)), line((0.2, 0.5), (0.8, 0.5))]),
]


@pytest.fixture(scope="module")
def networks_run(pv_env, tmp_path_factory):  # noqa: F811 (the imported fixture)
    """mpirun -np 2 pvbatch --mpi mpi_networks.py, then mpi_serial.py for the references."""
    out = tmp_path_factory.mktemp("mpinet")
    (out / "cases.json").write_text(json.dumps(CASES))
    plugin = SCRIPTS.parent.parent / "paraview_plugin" / "CurveInsertPlugin.py"
    cmd = [*mpirun(2), _tool("pvbatch"), "--mpi", str(SCRIPTS / "mpi_networks.py")]
    cmd += [str(plugin), str(out), str(out / "cases.json")]
    done = subprocess.run(cmd, env=pv_env, capture_output=True, text=True, timeout=TIMEOUT)
    good = [c["name"] for c in CASES if c["name"] != "bad"]
    ref = [_tool("pvbatch"), str(SCRIPTS / "mpi_serial.py"), str(out), *good]
    subprocess.run(ref, env=pv_env, capture_output=True, text=True, timeout=TIMEOUT, check=True)
    return out, done


@pytest.mark.paraview
@pytest.mark.parametrize("name", ["plus", "hash", "kinds", "tee"])
def test_pvbatch_two_ranks_network_matches_serial(networks_run, name):
    out, done = networks_run
    assert (out / "report.json").exists(), done.stderr[-3000:]
    outs, mesh, serial = load_case(out / name, 2)
    assert all(o[0].GetNumberOfCells() > 1000 for o in outs)
    same_as_serial(outs, mesh, serial)
    if name in NETWORKS:
        curves, n_regions, meeting = NETWORKS[name]
        check_network(outs, n_regions, meeting, len(curves))
    else:  # the spline and the polyline of CurveKind cross once
        check_network(outs, 4, [(0, 1)], 2)


@pytest.mark.paraview
def test_pvbatch_overlapping_curves_are_an_error_on_every_rank(networks_run):
    out, done = networks_run
    assert done.stderr.count("ERROR: CurveInsert: curve 0 and curve 1 overlap") == 2
    assert "Traceback" not in done.stderr
    outs = [read_vtu(f) for f in sorted((out / "bad" / "port0").glob("*.vtu"))]
    assert sum(o.GetNumberOfCells() for o in outs) == 0  # no partial output
