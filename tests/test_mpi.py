"""The curve insertion on a mesh split over MPI ranks.

Two kinds of tests:

* in-process: :func:`pvcurveinsert.parallel.insert_curve_mpi` on N threads that
  talk through :class:`ThreadComm` (the same calls as ParaView's MPI controller),
  compared with the serial engine on the pieces appended in rank order;
* real ParaView under OpenMPI: ``mpirun -np 2|3 pvbatch --mpi`` and
  ``mpirun -np 2 pvserver`` with a ``pvpython`` client, running
  ``tests/paraview_scripts/mpi_*.py`` (each under a timeout: a hang fails).
"""

from __future__ import annotations

import json
import os
import pickle
import queue
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from test_paraview import _tool as paraview_tool
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

from pvcurveinsert.core import errors, names
from pvcurveinsert.core.options import Options
from pvcurveinsert.parallel import insert_curve_mpi
from pvcurveinsert.vtkio import (
    arrays_to_polydata,
    arrays_to_unstructured_grid,
    insert_curve_vtk,
    mesh_to_arrays,
)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "paraview_scripts"))
import mpi_common  # noqa: E402  (the scripts' helpers: the same code on both sides)
from mpi_common import appended  # noqa: E402

DATA = ROOT / "pvcurveinsert" / "data"
SCRIPTS = ROOT / "tests" / "paraview_scripts"
PLUGIN = ROOT / "paraview_plugin" / "CurveInsertPlugin.py"
CURVE = np.array([[0.0, 0.5, 0.0], [0.3, 0.4, 0.0], [0.7, 0.6, 0.0], [1.0, 0.5, 0.0]])


# --------------------------------------------------------------------------- in-process ranks


class ThreadComm:
    """:class:`pvcurveinsert.parallel.Comm` for N threads of one process (tests only)."""

    def __init__(self, hub: dict, rank: int) -> None:
        self.hub, self.rank, self.size = hub, rank, hub["size"]

    def allgather(self, obj) -> list:
        hub = self.hub
        hub["slots"][self.rank] = pickle.dumps(obj)
        hub["barrier"].wait(timeout=20)
        out = [pickle.loads(b) for b in hub["slots"]]
        hub["barrier"].wait(timeout=20)
        return out

    def send(self, obj, dest: int) -> None:
        self.hub["queues"][(self.rank, dest)].put(pickle.dumps(obj))

    def recv(self, source: int):
        return pickle.loads(self.hub["queues"][(source, self.rank)].get(timeout=20))


def run_ranks(pieces, curves, options=None, constraints=None):
    """``insert_curve_mpi`` on one thread per piece; per rank (outputs, result) or the error."""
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
            kept = constraints[rank] if constraints is not None else None
            out[rank] = insert_curve_mpi(
                comm, pieces[rank], curves[rank], options or Options(), kept
            )
        except Exception as exc:  # noqa: BLE001 - returned for the test to look at
            out[rank] = exc

    threads = [threading.Thread(target=work, args=(r,)) for r in range(size)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a rank hangs"
    return out


def read_vtu(path):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def split(mesh, labels: np.ndarray, ghosts: int = 0):
    """The pieces of ``mesh`` for cell labels 0..k-1 (each a vtkUnstructuredGrid, points
    of no cell left out); ``ghosts`` adds that many rings of ghost cells around each."""
    pts, tris, pd, cd = mesh_to_arrays(mesh)
    out = []
    for r in range(int(labels.max()) + 1):
        own = labels == r
        cells = own.copy()
        for _ in range(ghosts):
            mark = np.zeros(len(pts), dtype=bool)
            mark[tris[cells].reshape(-1)] = True
            cells = mark[tris].any(axis=1)
        ids = np.flatnonzero(cells)
        used, inv = np.unique(tris[ids].reshape(-1), return_inverse=True)
        cdata = {k: np.asarray(v)[ids] for k, v in cd.items()}
        if ghosts:
            cdata["vtkGhostType"] = np.where(own[ids], 0, 1).astype(np.uint8)
        out.append(
            arrays_to_unstructured_grid(
                pts[used] if len(ids) else np.zeros((0, 3)),
                inv.reshape(-1, 3),
                {k: np.asarray(v)[used] for k, v in pd.items()},
                cdata,
            )
        )
    return out


def as_arrays(dataset):
    pts, tris, pd, cd = (
        mesh_to_arrays(dataset)
        if dataset.GetNumberOfCells()
        else (np.zeros((0, 3)), np.zeros((0, 3), int), {}, {})
    )
    return pts, tris, pd, cd


def triangles_by_coordinates(datasets):
    """{sorted corner coordinates: (point rows, cell row)} over the pieces; duplicates fail."""
    out = {}
    for rank, ds in enumerate(datasets):
        pts, tris, pd, cd = as_arrays(ds)
        for c, t in enumerate(tris.tolist()):
            corners = sorted(tuple(pts[i, :2].tolist()) for i in t)
            key = tuple(corners)
            assert key not in out, f"triangle {key} twice (rank {rank})"
            rows = {tuple(pts[i, :2].tolist()): (rank, i) for i in t}
            out[key] = (rows, (rank, c), pd, cd)
    return out


def compare_with_serial(outputs, serial, skip_ids=True, previous_max=None):
    """Same triangles (as coordinates), same arrays on them, conforming across the pieces.

    ``Region``: the same partition of the cells, ids mapped one to one; with an input
    ``Region`` (largest id ``previous_max``) the ids the rule keeps are the serial ones.
    """
    par = triangles_by_coordinates(outputs)
    ser = triangles_by_coordinates([serial])
    assert set(par) == set(ser)
    region_pairs = set()
    for key, (rows, (_, c), pd, cd) in par.items():
        srows, (_, sc), spd, scd = ser[key]
        for name in scd:
            if name in (names.ORIGINAL_CELL_ID,) and skip_ids:
                continue
            if name == names.REGION:
                assert np.asarray(cd[name]).dtype == np.int32
                region_pairs.add((int(cd[name][c]), int(scd[name][sc])))
                continue
            assert np.array_equal(np.asarray(cd[name])[c], np.asarray(scd[name])[sc]), name
        for xy, (_, i) in rows.items():
            si = srows[xy][1]
            for name in spd:
                if name == names.ORIGINAL_POINT_ID and skip_ids:
                    assert (pd[name][i] < 0) == (spd[name][si] < 0) or pd[name][i] < 0
                    continue
                a, b = np.asarray(pd[name])[i], np.asarray(spd[name])[si]
                assert np.array_equal(a, b, equal_nan=True), (name, xy, a, b)
    if par:  # Region: one to one; the ids the rule keeps are the serial ones
        assert len(region_pairs) == len({a for a, _ in region_pairs})
        assert len(region_pairs) == len({b for _, b in region_pairs})
        if previous_max is not None:  # new ids lie above the input's largest
            assert all(a == b for a, b in region_pairs if min(a, b) <= previous_max)
            assert all(a > previous_max for a, b in region_pairs if a != b)
    # Conforming across the cut: every interior edge has two cells, over all pieces.
    edges: dict = {}
    for key in par:
        for a, b in ((0, 1), (1, 2), (0, 2)):
            e = (key[a], key[b])
            edges[e] = edges.get(e, 0) + 1
    sedges: dict = {}
    for key in ser:
        for a, b in ((0, 1), (1, 2), (0, 2)):
            e = (key[a], key[b])
            sedges[e] = sedges.get(e, 0) + 1
    assert edges == sedges


def statistics(dataset) -> dict:
    fd = dataset.GetFieldData()
    out = {}
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetArray(i)
        if a is not None and a.GetNumberOfTuples() == 1:
            out[fd.GetArrayName(i)] = a.GetTuple1(0)
    return out


def curve_polydata(points):
    return arrays_to_polydata(np.asarray(points, dtype=float), lines=[np.arange(len(points))])


def area(datasets) -> float:
    total = 0.0
    for ds in datasets:
        pts, tris, _, _ = as_arrays(ds)
        if len(tris):
            p = pts[tris][:, :, :2]
            u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
            total += float(np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum() / 2)
    return total


def annotations(dataset):
    """Points, LengthScale and Removed of an annotated input (port 1)."""
    if dataset.GetNumberOfPoints() == 0:
        return np.zeros((0, 3)), np.zeros(0), np.zeros(0)
    pd = dataset.GetPointData()
    return (
        vtk_to_numpy(dataset.GetPoints().GetData()),
        vtk_to_numpy(pd.GetArray(names.LENGTH_SCALE)),
        vtk_to_numpy(pd.GetArray(names.REMOVED)),
    )


def serial_run(pieces, curve, options=None):
    mesh = appended(pieces)
    return mesh, insert_curve_vtk(mesh, curve, options or Options())


@pytest.fixture(scope="module")
def medium():
    return read_vtu(DATA / "example1-medium.vtu")


def labels_by_x(mesh, cuts):
    pts, tris, _, _ = mesh_to_arrays(mesh)
    cx = pts[tris][:, :, 0].mean(axis=1)
    return np.searchsorted(np.asarray(cuts), cx)


def check_case(pieces, curves_per_rank, curve_points, options=None, previous_max=None):
    outs = run_ranks(pieces, curves_per_rank, options)
    for o in outs:
        assert not isinstance(o, Exception), repr(o)
    serial_mesh, serial = serial_run(pieces, curve_points, options)
    same_as_serial([o[:3] for o in outs], serial_mesh, serial[:3], previous_max)
    for piece, o in zip(pieces, outs, strict=True):
        ids_point_into_the_own_piece(piece, o[0])
    return outs


def field_table(dataset, name):
    a = dataset.GetFieldData().GetArray(name)
    return None if a is None else vtk_to_numpy(a).reshape(-1, a.GetNumberOfComponents())


def curve_edges_of_the_pieces(outs, serial):
    """Each piece's CurveEdges: the serial run's curve edges that are edges of its cells,
    in its own point ids, in curve order; together (by coordinates) all of the serial ones."""
    spts = as_arrays(serial)[0]
    stable = field_table(serial, names.CURVE_EDGES)
    skeys = [(tuple(spts[a, :2]), tuple(spts[b, :2]), c) for a, b, c in stable.tolist()]
    found = set()
    for o in outs:
        pts, tris, _, _ = as_arrays(o)
        table = field_table(o, names.CURVE_EDGES)
        if o.GetNumberOfCells() == 0:
            assert table is None or len(table) == 0
            continue
        assert table.dtype == np.int64 and table.shape[1] == 3
        edges = {
            frozenset(e) for t in tris.tolist() for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))
        }
        assert all(frozenset((a, b)) in edges for a, b, _ in table.tolist())
        keys = [(tuple(pts[a, :2]), tuple(pts[b, :2]), c) for a, b, c in table.tolist()]
        assert keys == [k for k in skeys if k in set(keys)]  # the serial order
        found |= set(keys)
        mine = {frozenset((tuple(pts[a, :2]), tuple(pts[b, :2]))) for a, b in edges}
        assert {k for k in skeys if frozenset(k[:2]) in mine} == set(keys)
    assert found == set(skeys)


def ids_point_into_the_own_piece(piece, out):
    """Under MPI the Original*Id arrays are ids in the rank's own input piece."""
    if out.GetNumberOfCells() == 0:
        return
    pts, tris, _, _ = as_arrays(piece)
    opts, otris, _, _ = as_arrays(out)
    pd, cd = out.GetPointData(), out.GetCellData()
    opid = vtk_to_numpy(pd.GetArray(names.ORIGINAL_POINT_ID))
    status = vtk_to_numpy(pd.GetArray(names.POINT_STATUS))
    ocid = vtk_to_numpy(cd.GetArray(names.ORIGINAL_CELL_ID))
    cstat = vtk_to_numpy(cd.GetArray(names.CELL_STATUS))
    kept = (opid >= 0) & (status != names.MOVED)
    assert np.array_equal(opts[kept], pts[opid[kept]])
    same = (ocid >= 0) & (cstat == 0)
    assert np.array_equal(opts[otris[same]], pts[tris[ocid[same]]])


def same_as_serial(outs, serial_mesh, serial, previous_max=None):
    """Per rank (port0, port1, port2) against the serial run's three outputs."""
    s0, s1, s2 = serial
    compare_with_serial([o[0] for o in outs], s0, previous_max=previous_max)
    curve_edges_of_the_pieces([o[0] for o in outs], s0)
    assert area([o[0] for o in outs]) == pytest.approx(area([serial_mesh]), rel=1e-12)
    # Port 2: the curve once, on rank 0.
    assert outs[0][2].GetNumberOfPoints() == s2.GetNumberOfPoints()
    assert all(o[2].GetNumberOfPoints() == 0 for o in outs[1:])
    got = vtk_to_numpy(outs[0][2].GetPoints().GetData())
    assert np.array_equal(got, vtk_to_numpy(s2.GetPoints().GetData()))
    for data, ref in (
        (outs[0][2].GetPointData(), s2.GetPointData()),
        (outs[0][2].GetCellData(), s2.GetCellData()),
    ):
        assert data.GetNumberOfArrays() == ref.GetNumberOfArrays() > 0
        for i in range(ref.GetNumberOfArrays()):
            name = ref.GetArrayName(i)
            assert np.array_equal(vtk_to_numpy(data.GetArray(name)), vtk_to_numpy(ref.GetArray(i)))
    # Port 1: the pieces annotated as the serial input is.
    ls = {}
    for o in outs:
        for p, v, r in zip(*annotations(o[1]), strict=True):
            ls[tuple(p[:2])] = (v, r)
    for p, v, r in zip(*annotations(s1), strict=True):
        got = ls[tuple(p[:2])]
        assert (got[0] == v or (np.isnan(v) and np.isnan(got[0]))) and got[1] == r
    # Statistics: those of the serial run, on every rank.
    ref = {k: v for k, v in statistics(s0).items() if not k.startswith(("Time_", "Reused"))}
    for o in outs:
        if o[0].GetNumberOfCells() == 0 and o[0].GetFieldData().GetNumberOfArrays() == 0:
            continue  # an empty piece that ParaView's parallel writer left out
        st = statistics(o[0])
        assert {k: st.get(k) for k in ref} == ref


def test_two_pieces_spline_on_rank0_only_matches_serial(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    check_case(pieces, [curve_polydata(CURVE), None], CURVE)


def test_three_pieces_curve_on_every_rank_crossing_all(medium):
    pieces = split(medium, labels_by_x(medium, [0.35, 0.65]))
    c = curve_polydata(CURVE)
    check_case(pieces, [c, curve_polydata(CURVE), curve_polydata(CURVE)], CURVE)


def test_curve_inside_one_piece_and_an_empty_piece(medium):
    labels = labels_by_x(medium, [0.5])
    pieces = split(medium, labels) + [
        arrays_to_unstructured_grid(np.zeros((0, 3)), np.zeros((0, 3), int))
    ]
    inner = np.array([[0.6, 0.3, 0.0], [0.75, 0.5, 0.0], [0.9, 0.45, 0.0]])
    check_case(pieces, [None, None, curve_polydata(inner)], inner)


def test_ghost_cells_are_not_owned(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]), ghosts=1)
    outs = check_case(pieces, [curve_polydata(CURVE), None], CURVE)
    for o in outs:
        assert o[0].GetCellData().GetArray("vtkGhostType") is None


def test_bad_curve_is_an_error_on_every_rank(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    crossing = np.array([[0.1, 0.1, 0], [0.9, 0.9, 0], [0.9, 0.1, 0], [0.1, 0.9, 0]])
    outs = run_ranks(pieces, [curve_polydata(crossing), None])
    assert all(isinstance(o, errors.InvalidCurveError) for o in outs), outs
    assert len({str(o) for o in outs}) == 1 and "intersects itself" in str(outs[0])


def test_no_curve_anywhere_is_an_error_on_every_rank(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    outs = run_ranks(pieces, [None, None])
    assert all(isinstance(o, errors.InvalidCurveError) for o in outs), outs
    assert "no points on any MPI rank" in str(outs[0])


def test_a_bad_piece_is_an_error_on_every_rank(medium):
    from vtkmodules.vtkFiltersSources import vtkPlaneSource

    pieces = split(medium, labels_by_x(medium, [0.5]))
    plane = vtkPlaneSource()
    plane.Update()
    outs = run_ranks([pieces[0], plane.GetOutput()], [curve_polydata(CURVE), None])
    assert all(isinstance(o, errors.InvalidMeshError) for o in outs), outs
    assert "[MPI rank 1 of 2]" in str(outs[0])


def test_a_pvtu_read_on_one_process_is_refused_with_paraview_advice(tmp_path, medium):
    """Read serially, a .pvtu repeats the piece-interface points: the message names
    ParaView's Clean to Grid (and PyVista's clean())."""
    from vtkmodules.vtkIOXML import vtkXMLPUnstructuredGridReader

    mpi_common.write_pvtu(split(medium, labels_by_x(medium, [0.5])), tmp_path / "two.pvtu")
    reader = vtkXMLPUnstructuredGridReader()
    reader.SetFileName(str(tmp_path / "two.pvtu"))
    reader.Update()
    with pytest.raises(errors.InvalidMeshError, match="Clean to Grid") as info:
        insert_curve_vtk(reader.GetOutput(), CURVE)
    assert "clean()" in str(info.value)


# --------------------------------------------------------------------------- real ParaView + MPI

TIMEOUT = 150  # seconds for one mpirun: a hang fails the test instead of the suite


def _tool(name: str) -> str:
    return paraview_tool(name, "paraview python3-paraview openmpi-bin")


def mpirun(n: int) -> list[str]:
    cmd = [_tool("mpirun"), "-np", str(n), "--oversubscribe"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")  # OpenMPI refuses root without it
    return cmd


@pytest.fixture(scope="module")
def pv_env(tmp_path_factory):
    """HOME with the documented .pth (docs/paraview.md): every rank imports the package."""
    pvpython = _tool("pvpython")
    home = tmp_path_factory.mktemp("home")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env |= {"HOME": str(home), "OMPI_MCA_btl_vader_single_copy_mechanism": "none"}
    ask = [pvpython, "-c", "import site; print(site.getusersitepackages())"]
    where = subprocess.run(ask, env=env, capture_output=True, text=True, timeout=60)
    site = Path(where.stdout.strip().splitlines()[-1])
    site.mkdir(parents=True)
    package = tmp_path_factory.mktemp("pvpath")
    (package / "pvcurveinsert").symlink_to(ROOT / "pvcurveinsert", target_is_directory=True)
    (site / "pvcurveinsert-paraview.pth").write_text(
        f"{package}\n{SCRIPTS}\n"
        'import inspect; inspect.getargspec = getattr(inspect, "getargspec", '
        "inspect.getfullargspec)\n"
    )
    return env


def _case(name, mesh, file, curve, points):
    return {"name": name, "mesh": mesh, "file": str(file), "curve": curve, "points": points}


def run_cases(env, cmd_prefix, out, cases, extra=()):
    out.mkdir(parents=True, exist_ok=True)
    (out / "cases.json").write_text(json.dumps(cases))
    cmd = [
        *cmd_prefix,
        str(SCRIPTS / "mpi_cases.py"),
        str(PLUGIN),
        str(out),
        str(out / "cases.json"),
    ]
    done = subprocess.run(
        [*cmd, *extra], env=env, capture_output=True, text=True, timeout=TIMEOUT, check=False
    )
    serial = [c["name"] for c in cases if not c["name"].startswith("bad")]
    if serial:
        ref = [_tool("pvbatch"), str(SCRIPTS / "mpi_serial.py"), str(out), *serial]
        subprocess.run(ref, env=env, capture_output=True, text=True, timeout=TIMEOUT, check=True)
    return done


@pytest.fixture(scope="module")
def redistributed(pv_env, tmp_path_factory):
    """mpirun -np 2 pvbatch --mpi on example1-medium.vtu split by RedistributeDataSet."""
    out = tmp_path_factory.mktemp("mpi2")
    file = DATA / "example1-medium.vtu"
    cases = [
        _case("spline", "redistribute", file, "spline", mpi_common.CURVE),
        _case("every", "redistribute", file, "every", mpi_common.CURVE),
        _case("bad", "redistribute", file, "spline", mpi_common.CROSSING),
    ]
    done = run_cases(pv_env, [*mpirun(2), _tool("pvbatch"), "--mpi"], out, cases)
    return out, done


@pytest.fixture(scope="module")
def from_pvtu(pv_env, tmp_path_factory, medium):
    """mpirun -np 3 pvbatch --mpi on .pvtu files of 3 pieces (one of them empty)."""
    out = tmp_path_factory.mktemp("mpi3")
    mpi_common.write_pvtu(split(medium, labels_by_x(medium, [0.35, 0.65])), out / "three.pvtu")
    labels = labels_by_x(medium, [0.45])
    labels = np.where(labels == 1, 2, 0)  # piece 1 empty
    pieces = split(medium, labels)
    mpi_common.write_pvtu(pieces, out / "holed.pvtu")
    cases = [
        _case("cross", "pvtu", out / "three.pvtu", "spline", mpi_common.CURVE),
        _case("inner", "pvtu", out / "holed.pvtu", "every", mpi_common.INNER),
    ]
    done = run_cases(pv_env, [*mpirun(3), _tool("pvbatch"), "--mpi"], out, cases)
    return out, done


def load_case(folder: Path, ranks: int):
    """(per-rank ports, serial input, serial ports) as the scripts wrote them."""
    ext = {0: "pvtu", 1: "pvtu", 2: "pvtp"}
    ports = [mpi_common.pieces_of(folder / f"port{p}.{ext[p]}", ranks) for p in (0, 1, 2)]
    outs = [tuple(ports[p][r] for p in (0, 1, 2)) for r in range(ranks)]
    serial = [mpi_common.read(folder / f"serial_port{p}.{ext[p][1:]}") for p in (0, 1, 2)]
    return outs, mpi_common.read(folder / "serial_input.vtu"), serial


@pytest.mark.paraview
@pytest.mark.parametrize("name", ["spline", "every"])
def test_pvbatch_two_ranks_redistributed_matches_serial(redistributed, name):
    out, done = redistributed
    assert (out / "report.json").exists(), done.stderr[-3000:]
    outs, mesh, serial = load_case(out / name, 2)
    assert len(outs) == 2 and all(o[0].GetNumberOfCells() > 1000 for o in outs)
    same_as_serial(outs, mesh, serial)


@pytest.mark.paraview
def test_pvbatch_plain_vtk_filter_on_rank0_runs_serially(redistributed):
    """A CurveInsertFilter updated by the script itself (one piece) does not wait for the
    other ranks, which never execute it."""
    out, done = redistributed
    report = json.loads((out / "report.json").read_text())
    assert report["local"] > 288, done.stderr[-3000:]


@pytest.mark.paraview
def test_pvbatch_bad_curve_is_an_error_on_every_rank_without_a_hang(redistributed):
    out, done = redistributed
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stderr.count("ERROR: CurveInsert: curve 0 intersects itself") == 2
    assert "Traceback" not in done.stderr
    outs = [mpi_common.read(f) for f in sorted((out / "bad" / "port0").glob("*.vtu"))]
    assert sum(o.GetNumberOfCells() for o in outs) == 0  # no partial output


@pytest.mark.paraview
@pytest.mark.parametrize("name", ["cross", "inner"])
def test_pvbatch_three_ranks_from_pvtu_matches_serial(from_pvtu, name):
    out, done = from_pvtu
    assert (out / "report.json").exists(), done.stderr[-3000:]
    outs, mesh, serial = load_case(out / name, 3)
    same_as_serial(outs, mesh, serial)
    cells = [o[0].GetNumberOfCells() for o in outs]
    if name == "inner":  # piece 1 is empty, and the curve lies in piece 2 only
        assert cells[1] == 0 and cells[0] > 0 and cells[2] > 0
        status = vtk_to_numpy(outs[0][0].GetCellData().GetArray(names.CELL_STATUS))
        assert not status.any()  # rank 0's cells are not near the curve: untouched
    else:  # the curve crosses every piece: each has new cells
        for o in outs:
            assert vtk_to_numpy(o[0].GetCellData().GetArray(names.CELL_STATUS)).any()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.paraview
def test_pvserver_two_ranks_with_a_pvpython_client(pv_env, tmp_path):
    port = _free_port()
    # pvserver listens on every interface: only a client with this id may connect.
    connect_id = f"--connect-id={int.from_bytes(os.urandom(3), 'little') + 1}"
    server_cmd = [*mpirun(2), _tool("pvserver"), f"--server-port={port}", connect_id]
    server = subprocess.Popen(
        server_cmd, env=pv_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        deadline = time.monotonic() + 60
        for line in server.stdout:  # wait until it listens
            if "Accepting connection" in line or time.monotonic() > deadline:
                break
        file = DATA / "example1-medium.vtu"
        cases = [
            _case("spline", "redistribute", file, "spline", mpi_common.CURVE),
            _case("bad", "redistribute", file, "spline", mpi_common.CROSSING),
        ]
        client = run_cases(
            pv_env, [_tool("pvpython"), connect_id], tmp_path, cases, extra=[f"localhost:{port}"]
        )
        _, server_err = server.communicate(timeout=TIMEOUT)
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()
    assert (tmp_path / "report.json").exists(), client.stderr[-3000:]
    outs, mesh, serial = load_case(tmp_path / "spline", 2)
    same_as_serial(outs, mesh, serial)
    # The error reaches the client (ParaView's Output Messages) and every server rank.
    assert "ERROR: CurveInsert: curve 0 intersects itself" in client.stderr
    assert server_err.count("curve 0 intersects itself") == 2


def test_a_curve_leaving_the_mesh_is_clipped_as_in_serial(medium):
    """Clipping needs the whole mesh's boundary: the gathering rank gets it from all ranks."""
    pieces = split(medium, labels_by_x(medium, [0.4, 0.7]))
    long = np.array([[-0.2, 0.45, 0.0], [0.3, 0.4, 0.0], [0.7, 0.6, 0.0], [1.3, 0.5, 0.0]])
    with pytest.warns(errors.CurveClippedWarning, match="leaves the mesh"):
        check_case(pieces, [None, curve_polydata(long), None], long)


def test_polydata_pieces_stay_polydata(medium):
    pieces = []
    for p in split(medium, labels_by_x(medium, [0.5])):
        pts, tris, pd, cd = mesh_to_arrays(p)
        pieces.append(arrays_to_polydata(pts, tris, pd, cd))
    outs = check_case(pieces, [curve_polydata(CURVE), None], CURVE)
    assert all(o[0].IsA("vtkPolyData") and o[1].IsA("vtkPolyData") for o in outs)


def test_clockwise_cells_match_serial(medium):
    pts, tris, pd, cd = mesh_to_arrays(medium)
    cw = arrays_to_unstructured_grid(pts, tris[:, ::-1], pd, cd)
    pieces = split(cw, labels_by_x(cw, [0.5]))
    check_case(pieces, [curve_polydata(CURVE), None], CURVE)


def test_a_gathered_band_too_narrow_is_widened_until_it_matches_serial(medium, monkeypatch):
    """With a first radius of half an edge the band reaches cells that were not gathered:
    the run is redone wider (MPIAttempts > 1), never accepted as it was."""
    from pvcurveinsert.parallel import driver

    monkeypatch.setattr(driver, "_FIRST_RADIUS", 0.5)
    pieces = split(medium, labels_by_x(medium, [0.5]))
    outs = check_case(pieces, [curve_polydata(CURVE), None], CURVE)
    assert statistics(outs[0][0])["MPIAttempts"] > 1


RANDOM_CASES = [("example1-coarse", 1), ("example2-coarse", 2), ("example4-graded", 3)]


@pytest.mark.filterwarnings("ignore::pvcurveinsert.core.errors.QualityWarning")  # as serial
@pytest.mark.parametrize(("name", "seed"), [*RANDOM_CASES, ("example3-coarse", 4)])
def test_scattered_random_partitions_match_serial(name, seed):
    """Cells dealt to 2-4 ranks at random: pieces in many bits, touching at single
    points, interfaces everywhere (graded meshes too); the curve on one random rank."""
    mesh = read_vtu(DATA / f"{name}.vtu")
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 5))
    pieces = split(mesh, rng.integers(0, k, mesh.GetNumberOfCells()), ghosts=seed % 2)
    lo, hi = np.array(mesh.GetBounds()[0:4:2]), np.array(mesh.GetBounds()[1:4:2])
    points = CURVE.copy()
    points[:, :2] = lo + (0.1 + 0.8 * CURVE[:, :2]) * (hi - lo)
    curves = [None] * k
    curves[int(rng.integers(k))] = curve_polydata(points)
    check_case(pieces, curves, points)


@pytest.mark.parametrize("path", sorted((ROOT / "pvcurveinsert" / "parallel").glob("*.py")))
def test_the_parallel_layer_imports_only_vtkmodules(path):
    """It runs inside ParaView's Python on every rank: vtkmodules, numpy and the core."""
    from test_layers import STDLIB, imported_roots

    extra = imported_roots(path) - STDLIB - {"numpy", "vtkmodules", "__future__"}
    assert not extra, f"{path.name} imports {sorted(extra)}"


def test_a_curve_outside_the_mesh_is_an_error_on_every_rank(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    far = np.array([[5.0, 5.0, 0.0], [6.0, 5.5, 0.0]])
    outs = run_ranks(pieces, [None, curve_polydata(far)])
    assert all(isinstance(o, errors.InvalidCurveError) for o in outs), outs
    assert len({str(o) for o in outs}) == 1 and "outside the mesh" in str(outs[0])


def test_an_engine_failure_on_the_gathering_rank_is_an_internal_error_everywhere(
    medium, monkeypatch
):
    from pvcurveinsert.parallel import gather

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(gather, "run", broken)
    pieces = split(medium, labels_by_x(medium, [0.5]))
    outs = run_ranks(pieces, [curve_polydata(CURVE), None])
    assert all(isinstance(o, errors.InternalError) for o in outs), outs
    assert len({str(o) for o in outs}) == 1 and "a bug" in str(outs[0])


def test_a_crack_inside_a_piece_is_refused_on_every_rank(medium):
    """The whole mesh's boundary gets the serial checks on the gathering rank: here two
    points at one place (a crack) inside rank 0's piece."""
    pieces = split(medium, labels_by_x(medium, [0.5]))
    pts, tris, pd, cd = mesh_to_arrays(pieces[0])
    v = int(np.argmin(np.sum((pts[:, :2] - [0.25, 0.5]) ** 2, axis=1)))  # an inner point
    star = np.flatnonzero((tris == v).any(axis=1))
    east = star[pts[tris[star]][:, :, 0].mean(axis=1) > pts[v, 0]]
    tris = tris.copy()
    tris[east] = np.where(tris[east] == v, len(pts), tris[east])
    pts = np.vstack([pts, pts[v]])
    pd = {k: np.concatenate([np.asarray(a), np.asarray(a)[v : v + 1]]) for k, a in pd.items()}
    pieces[0] = arrays_to_unstructured_grid(pts, tris, pd, cd)
    outs = run_ranks(pieces, [curve_polydata(CURVE), None])
    assert all(isinstance(o, errors.InvalidMeshError) for o in outs), outs
    assert len({str(o) for o in outs}) == 1 and "Clean to Grid" in str(outs[0])


def test_cells_overlapping_in_a_piece_are_refused_on_every_rank(medium):
    pieces = split(medium, labels_by_x(medium, [0.5]))
    pts, tris, pd, cd = mesh_to_arrays(pieces[1])
    tris = np.vstack([tris, tris[:1]])  # one cell twice
    cd = {k: np.concatenate([np.asarray(a), np.asarray(a)[:1]]) for k, a in cd.items()}
    pieces[1] = arrays_to_unstructured_grid(pts, tris, pd, cd)
    outs = run_ranks(pieces, [curve_polydata(CURVE), None])
    assert all(isinstance(o, errors.InvalidMeshError) for o in outs), outs
    assert "used twice on the same side" in str(outs[0]) and "[MPI rank 1 of 2]" in str(outs[0])


# --------------------------------------------------------------------------- Region under MPI


def circle_points(center, radius, n=24):
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    pts = np.column_stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a), 0 * a])
    return np.vstack([pts, pts[:1]])


def regions_by_coordinates(datasets) -> dict:
    return {
        k: int(cd[names.REGION][c])
        for k, (_, (_, c), _, cd) in triangles_by_coordinates(datasets).items()
    }


def with_region(mesh, region):
    pts, tris, pd, cd = mesh_to_arrays(mesh)
    return arrays_to_unstructured_grid(pts, tris, pd, {**cd, names.REGION: region})


def centroid_x(mesh):
    pts, tris, _, _ = mesh_to_arrays(mesh)
    return pts[tris][:, :, 0].mean(axis=1)


@pytest.mark.parametrize("cuts", [[0.5], [0.35, 0.65]])
def test_a_closed_curve_makes_two_regions_across_pieces(medium, cuts):
    """A circle over the piece boundaries: the disc and the rest are one region each over
    all pieces (joined across the piece interfaces), numbered as the serial run does."""
    pieces = split(medium, labels_by_x(medium, cuts))
    ring = circle_points((0.5, 0.5), 0.3)
    curves = [None] * len(pieces)
    curves[-1] = curve_polydata(ring)
    outs = check_case(pieces, curves, ring)
    for o in outs:  # every piece holds part of the disc and part of the rest
        ids = vtk_to_numpy(o[0].GetCellData().GetArray(names.REGION))
        assert set(ids.tolist()) == {0, 1}
    _, serial = serial_run(pieces, ring)
    assert regions_by_coordinates([o[0] for o in outs]) == regions_by_coordinates([serial[0]])


def test_an_input_region_split_across_pieces_keeps_its_id(medium):
    """Input Region 3 (left) and 8 (right); a circle over both and over the piece
    boundaries cuts a lens out of each: the large parts keep 3 and 8, the lenses
    (one of them over two pieces) take 9 and 10, as in the serial run."""
    region = np.where(centroid_x(medium) < 0.5, 3, 8).astype(np.int32)
    mesh = with_region(medium, region)
    pieces = split(mesh, labels_by_x(mesh, [0.35, 0.65]))
    ring = circle_points((0.62, 0.5), 0.25)
    outs = check_case(pieces, [None, curve_polydata(ring), None], ring, previous_max=8)
    got = regions_by_coordinates([o[0] for o in outs])
    assert sorted(set(got.values())) == [3, 8, 9, 10]
    _, serial = serial_run(pieces, ring)
    assert got == regions_by_coordinates([serial[0]])


def test_an_input_region_on_scattered_pieces_matches_serial():
    """Pieces in many bits touching at single points: every region is joined across
    many piece interfaces; the kept ids are the serial ones."""
    mesh = read_vtu(DATA / "example2-coarse.vtu")
    lo, hi = np.array(mesh.GetBounds()[0:4:2]), np.array(mesh.GetBounds()[1:4:2])
    cx = centroid_x(mesh)
    mesh = with_region(mesh, np.where(cx < 0.5 * (lo[0] + hi[0]), 0, 1).astype(np.int64))
    rng = np.random.default_rng(7)
    pieces = split(mesh, rng.integers(0, 3, mesh.GetNumberOfCells()))
    ring = circle_points(0.5 * (lo + hi), 0.3 * float(np.min(hi - lo)))
    check_case(pieces, [curve_polydata(ring), None, None], ring, previous_max=1)


def test_a_region_array_without_ids_is_an_error_on_every_rank(medium):
    """The serial check of the input Region, on every rank's piece (not only the band)."""
    region = np.zeros(medium.GetNumberOfCells())
    region[np.argmin(centroid_x(medium))] = 0.5  # far from the curve, in rank 0's piece
    pieces = split(with_region(medium, region), labels_by_x(medium, [0.5]))
    outs = run_ranks(pieces, [None, curve_polydata(CURVE)])
    assert all(isinstance(o, errors.InvalidMeshError) for o in outs), outs
    assert "integer region ids" in str(outs[0]) and "[MPI rank 0 of 2]" in str(outs[0])


def test_one_piece_writes_as_gmsh_with_its_curve_edges(medium, tmp_path):
    """A piece alone is a valid input of pvcurveinsert.io.write: its CurveEdges are in
    its own point ids."""
    pv = pytest.importorskip("pyvista")
    meshio = pytest.importorskip("meshio")
    from pvcurveinsert import io

    pieces = split(medium, labels_by_x(medium, [0.5]))
    outs = run_ranks(pieces, [curve_polydata(CURVE), None])
    for rank, o in enumerate(outs):
        path = tmp_path / f"piece{rank}.msh"
        io.write(path, pv.wrap(o[0]))
        back = meshio.read(path)
        lines = back.cells_dict["line"]
        table = field_table(o[0], names.CURVE_EDGES)
        assert len(lines) == len(table) > 0
        assert {frozenset(e) for e in lines.tolist()} == {
            frozenset(e) for e in table[:, :2].tolist()
        }


@pytest.mark.parametrize("carried", [False, True])
def test_region_numbering_over_ranks_follows_rank_then_cell_order(carried):
    """Two unit squares on two ranks, each cut along a diagonal: the middle region
    (area 1) spans both ranks. Without an input Region: ids by (rank, cell) of each
    region's first cell; with one (all 5): the largest piece keeps 5, the others take
    6, 7 in (rank, cell) order."""
    from pvcurveinsert.parallel.regions import curve_edge_coordinates, global_ids, label_piece

    squares = []
    for x in (0.0, 1.0):
        pts = np.array([[x, 0, 0], [x + 1, 0, 0], [x + 1, 1, 0], [x, 1, 0]], dtype=float)
        squares.append((pts, np.array([[0, 1, 2], [0, 2, 3]])))
    cut_pts = np.array([[0, 0, 0], [1, 1, 0], [1, 0, 0], [2, 1, 0]], dtype=float)
    curve = curve_edge_coordinates(cut_pts, np.array([[0, 1, 0], [2, 3, 0]]))
    previous = np.full(2, 5, dtype=np.int64) if carried else None
    parts = [label_piece(p, t, previous, curve) for p, t in squares]
    ids = global_ids([q["share"] for q in parts], 5 if carried else None)
    cells = [ids[r][parts[r]["component"]].tolist() for r in range(2)]
    # rank 0: cell 0 lower right (joins rank 1's cell 1 across x = 1), cell 1 upper left
    assert cells == ([[5, 6], [7, 5]] if carried else [[0, 1], [2, 0]])
    assert [q["curve_edges"].tolist() for q in parts] == [[[0, 2, 0]], [[0, 2, 0]]]


def test_an_empty_piece_beside_pieces_with_cell_arrays(medium):
    """An empty piece has no arrays at all: it still outputs the common ones (empty),
    and takes part in the Region labelling."""
    region = np.where(centroid_x(medium) < 0.5, 3, 8).astype(np.int32)
    mesh = with_region(medium, region)
    empty = arrays_to_unstructured_grid(np.zeros((0, 3)), np.zeros((0, 3), int))
    pieces = [*split(mesh, labels_by_x(mesh, [0.5])), empty]
    ring = circle_points((0.62, 0.5), 0.25)
    outs = check_case(pieces, [None, curve_polydata(ring), None], ring, previous_max=8)
    assert outs[2][0].GetNumberOfCells() == 0
    assert vtk_to_numpy(outs[2][0].GetCellData().GetArray(names.REGION)).dtype == np.int32


@pytest.mark.parametrize("carried", [False, True])
def test_label_piece_with_its_boundary_points_is_the_full_sort_labelling(carried):
    """``label_piece`` told where the piece's boundary may be (plus points that are
    not on it) joins cells through their other corners: the same components, shares
    and curve edges as sorting every half-edge."""
    from shapes import grid

    from pvcurveinsert.parallel.regions import curve_edge_coordinates, label_piece

    pts, tris = grid(12)
    xy = pts[:, :2]
    # an L-shaped piece, cut by a staircase of grid edges (from boundary to
    # boundary) and, with carried, by a change of the carried id
    centre = xy[tris].mean(axis=1)
    tris = tris[(centre[:, 0] < 0.5) | (centre[:, 1] < 0.4)]
    steps = [(k, 3) for k in range(4)] + [(3, k) for k in range(4, 7)] + [(4, 6), (5, 6), (6, 6)]
    chain = [j * 13 + i for i, j in steps]  # vertex (i, j) of grid(12) has id 13 j + i
    table = np.column_stack([chain[:-1], chain[1:], np.zeros(len(chain) - 1, dtype=int)])
    curve = curve_edge_coordinates(pts, table)
    previous = np.where(xy[tris].mean(axis=1)[:, 1] < 0.7, 4, 9) if carried else None
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    boundary = np.unique(uniq[count == 1])
    extra = np.arange(0, len(xy), 7)  # points off the boundary do no harm
    full = label_piece(pts, tris, previous, curve)
    for given in (boundary, np.concatenate([boundary, extra])):
        fast = label_piece(pts, tris, previous, curve, given)
        assert fast["component"].tolist() == full["component"].tolist()
        assert fast["curve_edges"].tolist() == full["curve_edges"].tolist()
        for key, value in full["share"].items():
            got = fast["share"][key]
            assert np.array_equal(got, value) if value is not None else got is None, key
    # boundary to boundary: two pieces, the upper one cut again by the carried ids
    assert len(set(full["component"].tolist())) == (3 if carried else 2)


# --------------------------------------------------------------------------- kept interfaces


def with_record(pieces_out):
    """The appended outputs of an MPI run with the pieces' CurveEdges as one record of
    the appended mesh (matched by coordinates): the serial input a second run must match."""
    from vtkmodules.util.numpy_support import numpy_to_vtk

    mesh = appended(pieces_out)
    pts = as_arrays(mesh)[0]
    where = {tuple(p[:2].tolist()): i for i, p in enumerate(pts)}
    rows = []
    for o in pieces_out:
        table = field_table(o, names.CURVE_EDGES)
        if table is None or o.GetNumberOfCells() == 0:
            continue
        opts = as_arrays(o)[0]
        for a, b, c in table.tolist():
            rows.append((where[tuple(opts[a, :2].tolist())], where[tuple(opts[b, :2].tolist())], c))
    rows = sorted(set(rows), key=lambda r: (r[2], r[0], r[1]))
    arr = numpy_to_vtk(np.array(rows, dtype=np.int64), deep=True)
    arr.SetName(names.CURVE_EDGES)
    mesh.GetFieldData().AddArray(arr)
    return mesh


def edges_by_coordinates(datasets) -> dict:
    """{curve id: set of undirected edges as coordinate pairs} over the pieces' records."""
    out: dict = {}
    for ds in datasets:
        table = field_table(ds, names.CURVE_EDGES)
        if table is None or ds.GetNumberOfCells() == 0:
            continue
        pts = as_arrays(ds)[0]
        for a, b, c in table.tolist():
            e = frozenset((tuple(pts[a, :2].tolist()), tuple(pts[b, :2].tolist())))
            out.setdefault(c, set()).add(e)
    return out


def test_a_second_run_on_the_pieces_keeps_their_recorded_interfaces(medium):
    """Issue 13: each piece's CurveEdges (an earlier MPI run's) is kept under MPI as in
    serial: a line crossing the earlier circle splits it at one shared vertex per
    crossing, the circle's other edges stay, the line (inside the domain) is curve 1,
    and the regions (3) and the record are those of the serial run on the appended
    pieces."""
    pieces = split(medium, labels_by_x(medium, [0.35, 0.65]))
    ring = circle_points((0.5, 0.5), 0.3)
    first = run_ranks(pieces, [curve_polydata(ring), None, None])
    assert not any(isinstance(o, Exception) for o in first), first
    step1 = [o[0] for o in first]
    line = np.array([[0.1, 0.45, 0.0], [0.9, 0.52, 0.0]])
    second = run_ranks(step1, [None, curve_polydata(line), None])
    assert not any(isinstance(o, Exception) for o in second), second
    step2 = [o[0] for o in second]
    before, after = edges_by_coordinates(step1), edges_by_coordinates(step2)
    assert sorted(after) == [0, 1]
    lost = before[0] - after[0]
    assert len(lost) == 2, "each of the two crossings splits one circle edge"
    kept_points = {p for e in after[0] for p in e}
    assert {p for e in before[0] for p in e} <= kept_points
    assert len(kept_points & {p for e in after[1] for p in e}) == 2
    serial = insert_curve_vtk(with_record(step1), curve_polydata(line), Options())
    assert edges_by_coordinates([serial[0]]) == after
    assert regions_by_coordinates(step2) == regions_by_coordinates([serial[0]])
    assert len(set(regions_by_coordinates(step2).values())) == 3  # the disc cut in two


def test_constraints_under_mpi_are_kept_and_a_bad_one_is_an_error_everywhere(medium):
    """The Constraints input on one rank: its segments, edges of any piece, are kept
    (curve id 0, the new curve 1) as in serial; a segment that is an edge of no piece
    is the same clear error on every rank."""
    pieces = split(medium, labels_by_x(medium, [0.5]))
    mesh = appended(pieces)
    pts, tris, _, _ = mesh_to_arrays(mesh)
    # a chain of mesh edges across the piece boundary: the edges nearest y = 0.5
    row = _edge_path(pts, tris, 0.5)
    constraint = curve_polydata(row)
    line = np.array([[0.5, 0.2, 0.0], [0.52, 0.8, 0.0]])
    outs = run_ranks(pieces, [curve_polydata(line), None], constraints=[constraint, None])
    assert not any(isinstance(o, Exception) for o in outs), outs
    got = edges_by_coordinates([o[0] for o in outs])
    serial = insert_curve_vtk(mesh, curve_polydata(line), Options(), constraints=constraint)
    assert got == edges_by_coordinates([serial[0]])
    assert sorted(got) == [0, 1]
    assert regions_by_coordinates([o[0] for o in outs]) == regions_by_coordinates([serial[0]])
    bad = curve_polydata(np.array([pts[tris[0, 0]], pts[tris[-1, 0]]]))
    outs = run_ranks(pieces, [curve_polydata(line), None], constraints=[None, bad])
    assert all(isinstance(o, errors.InvalidCurveError) for o in outs), outs
    assert "constraint 0, segment 0" in str(outs[0]) and "any MPI rank" in str(outs[0])


def _edge_path(pts, tris, y):
    """Mesh points along a path of edges from the left side to the right near height y."""
    import heapq

    xy = pts[:, :2]
    adj: dict = {}
    for t in tris.tolist():
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            adj.setdefault(a, set()).add(b)
            adj.setdefault(b, set()).add(a)
    lo, hi = xy[:, 0].min(), xy[:, 0].max()
    start = int(np.argmin(np.abs(xy[:, 0] - lo) + np.abs(xy[:, 1] - y)))
    goal = int(np.argmin(np.abs(xy[:, 0] - hi) + np.abs(xy[:, 1] - y)))
    cost = {start: 0.0}
    prev = {}
    heap = [(0.0, start)]
    while heap:  # shortest path, each edge weighted by its length and its distance to y
        d, v = heapq.heappop(heap)
        if v == goal:
            break
        if d > cost[v]:
            continue
        for w in adj[v]:
            nd = d + float(np.hypot(*(xy[w] - xy[v]))) + 4.0 * abs(xy[w, 1] - y)
            if nd < cost.get(w, np.inf):
                cost[w], prev[w] = nd, v
                heapq.heappush(heap, (nd, w))
    path = [goal]
    while path[-1] != start:
        path.append(prev[path[-1]])
    return pts[path[::-1]]


@pytest.mark.paraview
def test_pvbatch_keeps_the_pieces_records_and_a_constraints_input(pv_env, tmp_path, medium):
    """Real ParaView under MPI: the pieces of an earlier MPI run (each with its own
    CurveEdges) read from a .pvtu, a line inserted with a Constraints input (a row of
    mesh edges): every interface is kept, as the in-process ranks keep it."""
    pieces = split(medium, labels_by_x(medium, [0.5]))
    ring = circle_points((0.5, 0.5), 0.3)
    first = run_ranks(pieces, [curve_polydata(ring), None])
    assert not any(isinstance(o, Exception) for o in first), first
    step1 = [o[0] for o in first]
    mpi_common.write_pvtu(step1, tmp_path / "step1.pvtu")
    pts, tris, _, _ = mesh_to_arrays(appended(step1))
    row = _edge_path(pts, tris, 0.3)
    line = np.array([[0.45, 0.1, 0.0], [0.6, 0.9, 0.0]])
    (tmp_path / "row.json").write_text(json.dumps(row.tolist()))
    (tmp_path / "line.json").write_text(json.dumps(line.tolist()))
    cmd = [*mpirun(2), _tool("pvbatch"), "--mpi", str(SCRIPTS / "mpi_kept.py"), str(PLUGIN)]
    cmd += [str(tmp_path), str(tmp_path / "step1.pvtu")]
    cmd += [str(tmp_path / "row.json"), str(tmp_path / "line.json")]
    done = subprocess.run(cmd, env=pv_env, capture_output=True, text=True, timeout=TIMEOUT)
    assert (tmp_path / "report.json").exists(), done.stderr[-3000:]
    assert "ERROR" not in done.stderr, done.stderr[-3000:]
    outs = mpi_common.pieces_of(tmp_path / "port0.pvtu", 2)
    got = edges_by_coordinates(outs)
    assert sorted(got) == [0, 1, 2]  # the circle, the constraint, the line
    before = edges_by_coordinates(step1)[0]
    assert {p for e in before for p in e} <= {p for e in got[0] for p in e}
    ref = run_ranks(
        step1,
        [curve_polydata(line), None],
        Options(kind="polyline"),
        constraints=[curve_polydata(row), None],
    )
    assert got == edges_by_coordinates([o[0] for o in ref])
    assert regions_by_coordinates(outs) == regions_by_coordinates([o[0] for o in ref])


def test_a_whole_mesh_record_on_the_pieces_is_a_clear_error_on_every_rank(medium):
    """A serial run's record (ids of the whole mesh) copied onto each piece cannot be
    matched to the pieces: a clear error saying so, never a silently lost interface."""
    from vtkmodules.util.numpy_support import numpy_to_vtk

    out = insert_curve_vtk(medium, curve_polydata(circle_points((0.5, 0.5), 0.3)), Options())[0]
    record = field_table(out, names.CURVE_EDGES)
    pieces = split(out, labels_by_x(out, [0.5]))
    for piece in pieces:
        arr = numpy_to_vtk(record.copy(), deep=True)
        arr.SetName(names.CURVE_EDGES)
        piece.GetFieldData().AddArray(arr)
    line = np.array([[0.1, 0.45, 0.0], [0.9, 0.52, 0.0]])
    outs = run_ranks(pieces, [curve_polydata(line), None])
    assert all(isinstance(o, errors.InvalidMeshError) for o in outs), outs
    assert all("a whole mesh's record does not survive" in str(o) for o in outs)
