"""The ``pvcurveinsert`` command line.

    pvcurveinsert demo [--size coarse|medium|fine] [-o OUT] [--screenshot PNG] [--report PNG]
    pvcurveinsert insert MESH CURVE [CURVE ...] -o OUT [options] [--screenshot PNG] [--report PNG]
    pvcurveinsert paraview-setup [--pvpython PATH] [--uninstall]

``demo`` runs Example 1 of the paper (the cubic through (0, 0.5), (0.3, 0.4),
(0.7, 0.6), (1, 0.5) in a uniform unit-square mesh) without any input file and
prints our Table 1 row beside the paper's.  ``insert`` reads any mesh PyVista
or meshio reads and a curve given as a text/CSV file of control points (2 or 3
columns, optional header line, comma or whitespace separated, ``#`` comments)
or as a VTK polyline file (``.vtp``, ``.vtk``), and writes the result in the
format of OUT's extension.  Several CURVE files, several blocks of a text file
(separated by blank lines) and several lines of a VTK file are a curve network
inserted in one call (see :func:`read_curves`); ``--kind`` is given once for
every curve or once per curve, in that order.  ``paraview-setup`` makes ParaView's own Python
import this package and load the plugin (:mod:`pvcurveinsert.paraview_setup`).
Errors are one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import logging
import re
import sys
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from . import __version__
from .core.errors import CurveInsertError
from .core.options import OPTIONS, OptionSpec
from .core.pages import batch_process
from .paraview_setup import ParaViewSetupError

PROG = "pvcurveinsert"
EXIT_ERROR = 2
# Show a progress bar by default only on a terminal and for meshes this large.
PROGRESS_MIN_CELLS = 20_000
# Curve files with these extensions are read by PyVista; anything else is text.
VTK_CURVE_SUFFIXES = {".vtp", ".vtk", ".vtu"}
_SEPARATOR = re.compile(r"[,;\s]+")

# Table 1 columns: (header, field-data name, format).
COLUMNS = (
    ("Initial Verts", "InitialVertices", "d"),
    ("Min angle", "InitialMinAngle", ".2f"),
    ("Remove", "Removed", "d"),
    ("Insert", "Inserted", "d"),
    ("Smooth", "Smoothed", "d"),
    ("Refine", "RefinementPoints", "d"),
    ("Final Verts", "FinalVertices", "d"),
    ("Min angle", "FinalMinAngle", ".2f"),
    ("Unchanged Verts", "UnchangedVertices", "d"),
    ("Sweeps", "EquidistributionSweeps", "d"),
)


class CommandLineError(Exception):
    """A problem with the user's files or arguments: one line, exit code 2."""


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code.

    Examples
    --------
    >>> main(["insert", "no-such-mesh.vtu", "curve.csv", "-o", "out.vtu"])
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with batch_process():  # a command owns its process: see core.pages
            return args.run(args)
    except (CommandLineError, CurveInsertError, ParaViewSetupError) as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


# ---------------------------------------------------------------------------
# Arguments


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``pvcurveinsert`` (subcommands ``demo`` and ``insert``)."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Insert a curve as an internal boundary into an existing 2D triangle mesh "
        "(Zaide & Ollivier-Gooch), changing only the cells near the curve.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    commands = parser.add_subparsers(title="commands", metavar="COMMAND", required=True)

    demo = commands.add_parser(
        "demo",
        help="run Example 1 of the paper on a built-in mesh (no input files)",
        description="Insert the paper's cubic (0,0.5), (0.3,0.4), (0.7,0.6), (1,0.5) into the "
        "built-in uniform unit-square mesh of Example 1, write the result and print the "
        "statistics beside the paper's Table 1.",
    )
    demo.add_argument(
        "--size",
        choices=("coarse", "medium", "fine"),
        default="coarse",
        help="which Example 1 mesh: coarse (104 vertices, default), medium (8 314) or "
        "fine (40 009; generated with the optional 'triangle' package)",
    )
    demo.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("example1_result.vtu"),
        metavar="OUT",
        help="result mesh file (default: example1_result.vtu)",
    )
    _add_insertion_options(demo, kind=False)
    _add_common(demo)
    demo.set_defaults(run=_run_demo)

    insert = commands.add_parser(
        "insert",
        help="insert the curve of a file into the mesh of a file",
        description="Insert CURVE into MESH and write the result to OUT (format from its "
        "extension: .vtu .vtk .vtp .msh .obj ...).",
    )
    insert.add_argument(
        "mesh", type=Path, metavar="MESH", help="triangle mesh (.vtu .vtk .msh ...)"
    )
    insert.add_argument(
        "curve",
        type=Path,
        nargs="+",
        metavar="CURVE",
        help="control points: text/CSV with 2 or 3 columns (optional header; blank lines "
        "separate curves), or a VTK polyline (.vtp .vtk; one curve per line cell, an optional "
        "cell array CurveKind gives each line's kind); several files are curves of one call",
    )
    insert.add_argument(
        "-o", "--output", type=Path, required=True, metavar="OUT", help="result mesh file"
    )
    insert.add_argument(
        "--constraints",
        type=Path,
        metavar="FILE",
        help="interfaces to keep: polylines along mesh edges, matched by exact coordinates "
        "(a VTK polyline file such as an earlier run's curve output, or a text file of one "
        "polyline); the interfaces recorded in MESH (field data CurveEdges) are kept anyway",
    )
    _add_insertion_options(insert)
    _add_common(insert)
    insert.set_defaults(run=_run_insert)

    setup = commands.add_parser(
        "paraview-setup",
        help="make ParaView's own Python import pvcurveinsert and load the plugin",
        description="Write a .pth file into ParaView's user site-packages that makes ParaView's "
        "Python (GUI, pvpython, pvbatch) import this pvcurveinsert package -- and nothing else "
        "of this environment -- and restores inspect.getargspec for ParaView 5.11's plugin "
        "loader; then print how to load the plugin.",
    )
    setup.add_argument(
        "--pvpython",
        metavar="PATH",
        help="ParaView's Python interpreter (default: pvpython on PATH)",
    )
    setup.add_argument(
        "--uninstall", action="store_true", help="remove what an earlier paraview-setup wrote"
    )
    setup.set_defaults(run=_run_paraview_setup)
    return parser


def _add_insertion_options(parser: argparse.ArgumentParser, *, kind: bool = True) -> None:
    """One flag per option of the schema (:data:`pvcurveinsert.core.options.OPTIONS`).

    The values are checked by :class:`~pvcurveinsert.core.options.Options`,
    whose message is the one-line error (exit code 2).
    """
    group = parser.add_argument_group("insertion options (see pvcurveinsert.insert_curve)")
    for spec in OPTIONS:
        if spec.name != "kind" or kind:
            _add_option(group, spec)


def _add_option(group, spec: OptionSpec) -> None:
    """The flag(s) of one option: a value, a choice, an on/off switch or an on/off/auto pair."""
    if spec.type is bool and spec.optional:
        (on, off), pair = spec.cli, group.add_mutually_exclusive_group()
        doc = f"{spec.name}=True (default: None). {spec.doc}"
        pair.add_argument(
            on, dest=spec.name, action="store_const", const=True, default=None, help=doc
        )
        pair.add_argument(
            off, dest=spec.name, action="store_const", const=False, help=f"{spec.name}=False"
        )
    elif spec.type is bool:
        # The flag flips the default: --no-smooth for smooth=True.
        action = "store_false" if spec.default else "store_true"
        doc = f"{spec.name}={not spec.default} (default: {spec.default}). {spec.doc}"
        group.add_argument(*spec.cli, dest=spec.name, action=action, help=doc)
    elif spec.choices:
        doc = f"{spec.doc} (default: {spec.default})"
        extra = {}
        if spec.per_curve:
            doc += "; give it once for every curve, or once per curve in the curves' order"
            extra["action"] = _OncePerCurve
        group.add_argument(
            *spec.cli, dest=spec.name, choices=spec.choices, default=spec.default, help=doc, **extra
        )
    else:
        doc = f"{spec.doc} (range {spec.range_text()}, default: {spec.default})"
        group.add_argument(
            *spec.cli,
            dest=spec.name,
            type=spec.type,
            default=spec.default,
            metavar=spec.metavar,
            help=doc.replace("%", "%%"),
        )


def option_values(args: argparse.Namespace) -> dict:
    """The keywords of :func:`~pvcurveinsert.insert_curve` that the parsed flags give.

    A per-curve flag given once is the one value for every curve; given
    several times, the tuple of its values, one per curve.
    """
    values = {spec.name: getattr(args, spec.name) for spec in OPTIONS}
    for spec in OPTIONS:
        value = values[spec.name]
        if spec.per_curve and isinstance(value, tuple):
            values[spec.name] = value[0] if len(value) == 1 else value
    return values


class _OncePerCurve(argparse.Action):
    """``--kind A`` for every curve, or ``--kind A --kind B ...`` one per curve, in order.

    Stores a tuple of the values given (the default stays as it is until the
    flag is given); :func:`option_values` turns a one-value tuple into that value.
    """

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        given = getattr(namespace, self.dest)
        given = given if isinstance(given, tuple) else ()
        setattr(namespace, self.dest, (*given, values))


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--screenshot",
        type=Path,
        metavar="PNG",
        help="also render the result off-screen, coloured by MinAngle, with the curve",
    )
    parser.add_argument(
        "--report",
        type=Path,
        metavar="PNG",
        help="also write a quality report: the minimum angles of the band's cells before and "
        "after, as two histograms (needs matplotlib)",
    )
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    progress = parser.add_mutually_exclusive_group()
    progress.add_argument(
        "--progress",
        dest="progress",
        action="store_const",
        const=True,
        default=None,
        help="always show a progress bar on stderr (default: on a terminal, for large meshes)",
    )
    progress.add_argument(
        "--no-progress",
        dest="progress",
        action="store_const",
        const=False,
        help="never show a progress bar",
    )


# ---------------------------------------------------------------------------
# Commands


def _run_demo(args: argparse.Namespace) -> int:
    from . import datasets

    name = f"example1-{args.size}"
    _check_output(args.output)
    try:
        mesh = datasets.example_mesh(name)
    except ImportError as exc:
        raise CommandLineError(str(exc)) from exc
    points, kind = datasets.example_curve("example1")
    args.kind = kind
    _say(
        args,
        f"Example 1 of Zaide & Ollivier-Gooch: the cubic through "
        f"{_points_text(points)} inserted into {name} ({mesh.n_points} vertices)",
    )
    out, curve = _insert(mesh, points, args)
    paper = datasets.PAPER_TABLE1.get(name)
    rows = [(f"this run ({name})", statistics(out))]
    if paper is not None:
        rows.append(("paper, Table 1", paper))
    _finish(args, out, curve, rows)
    _write_report(args, mesh, out, curve)
    return 0


def _check_output(path: Path | None) -> None:
    """Fail on an output format no writer handles before the insertion runs."""
    from . import io as export

    if path is not None:
        try:
            export.check_format(path)
        except CurveInsertError as exc:
            raise CommandLineError(str(exc)) from exc


def _run_insert(args: argparse.Namespace) -> int:
    _check_output(args.output)
    mesh = read_mesh(args.mesh, quiet=args.quiet)
    curve = read_curves(args.curve, args)
    if args.constraints is not None:
        args.constraint_data = read_curve(args.constraints)
    out, line = _insert(mesh, curve, args)
    _finish(args, out, line, [(args.mesh.name, statistics(out))])
    _write_report(args, mesh, out, line)
    return 0


def _write_report(args: argparse.Namespace, mesh, out, curve) -> None:
    """``--report PNG``: the band's minimum angles before and after."""
    if args.report is None:
        return
    from .plotting import quality_report

    try:
        quality_report(mesh, out, curve=curve, min_angle=args.min_angle, filename=args.report)
    except ImportError as exc:
        raise CommandLineError(f"--report: {exc}") from exc
    except OSError as exc:
        msg = f"cannot write report '{args.report}': {_one_line(exc)}"
        raise CommandLineError(msg) from exc
    _say(args, f"wrote {args.report}")


def _run_paraview_setup(args: argparse.Namespace) -> int:
    from . import paraview_setup

    if args.uninstall:
        removed = paraview_setup.uninstall(args.pvpython)
        for path in removed:
            print(f"removed {path}")
        if not removed:
            print("nothing to remove: paraview-setup had not written anything there")
        return 0
    print(paraview_setup.instructions(paraview_setup.install(args.pvpython)))
    return 0


def _insert(mesh, curve, args: argparse.Namespace):
    """Run :func:`pvcurveinsert.insert_curve`; return the mesh and the curve polyline."""
    from .api import curve_polydata, insert_curve

    progress = args.progress
    if progress is None:
        progress = not args.quiet and sys.stderr.isatty() and mesh.n_cells >= PROGRESS_MIN_CELLS
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out, result = insert_curve(
            mesh,
            curve,
            **option_values(args),
            constraints=getattr(args, "constraint_data", None),
            progress_bar=progress,
            return_result=True,
        )
    if not args.quiet:
        for warning in caught:
            # Ours (QualityWarning, CurveClippedWarning) and the like; not library deprecations.
            if issubclass(warning.category, UserWarning):
                print(f"{PROG}: warning: {_one_line(warning.message)}", file=sys.stderr)
    return out, curve_polydata(result)


def _finish(args: argparse.Namespace, out, curve, rows) -> None:
    save_mesh(out, args.output)
    if args.screenshot is not None:
        screenshot(out, curve, args.screenshot)
    if args.quiet:
        return
    print(format_table(rows))
    print(f"wrote {args.output} ({out.n_points} points, {out.n_cells} triangles)")
    if args.screenshot is not None:
        print(f"wrote {args.screenshot}")


# ---------------------------------------------------------------------------
# Reading and writing


def read_mesh(path: Path, *, quiet: bool = False):
    """Read a triangle mesh with PyVista (meshio for the formats it delegates).

    Vertex and line cells (the boundary elements of a gmsh ``.msh`` file) are
    dropped, with a note on stderr; anything else is left to
    :func:`~pvcurveinsert.insert_curve` to accept or reject.
    """
    import pyvista as pv

    _require_file(path, "mesh")
    mesh = _read_quietly(path, "mesh")
    if isinstance(mesh, pv.MultiBlock):
        msg = f"mesh file '{path}' holds a MultiBlock of {mesh.n_blocks} blocks; give one mesh"
        raise CommandLineError(msg)
    if mesh.n_cells == 0:
        msg = f"mesh file '{path}' has no cells (not a mesh, or unreadable)"
        raise CommandLineError(msg)
    if not isinstance(mesh, (pv.UnstructuredGrid, pv.PolyData)):
        mesh = mesh.cast_to_unstructured_grid()
    return _drop_lower_dimensional_cells(mesh, path, quiet)


def read_curves(paths: Sequence[Path], args: argparse.Namespace | None = None):
    """The curves of the ``insert`` command's CURVE files, as one curve input.

    One file is :func:`read_curve`'s answer, as it is (a polyline dataset keeps
    its ``CurveKind`` cell array).  Several files are their curves in order:
    a list of ``(n, 2|3)`` arrays, file after file.  A ``CurveKind`` array of
    a VTK file then still gives its lines' kinds, unless ``--kind`` was given
    (the other files' curves take the default kind); ``args.kind`` is set to
    the per-curve tuple.
    """
    if len(paths) == 1:
        return read_curve(paths[0])
    from .vtkio import curve_arrays, polydata_kinds

    curves: list = []
    kinds: list = []
    for path in paths:
        data = read_curve(path)
        found = curve_arrays(data)
        given = polydata_kinds(data) if hasattr(data, "GetCellData") else None
        kinds += given if given is not None else [None] * len(found)
        curves += found
    if args is not None and not isinstance(args.kind, tuple) and any(kinds):
        args.kind = tuple(k if k is not None else args.kind for k in kinds)
    return curves


def read_curve(path: Path):
    """Read a curve file: ``(n, 2|3)`` control points, or a polyline ``PolyData``.

    Text files hold one point per line, 2 or 3 numbers separated by commas,
    semicolons or whitespace; an optional first header line and ``#`` comments
    are skipped.  One or more blank lines separate curves: a file of several
    blocks is a list of arrays, one per curve (see :func:`parse_curve_text`).
    """
    _require_file(path, "curve")
    if path.suffix.lower() in VTK_CURVE_SUFFIXES:
        return _read_vtk_curve(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        msg = f"cannot read curve file '{path}': {exc}"
        raise CommandLineError(msg) from exc
    return parse_curve_text(text, str(path))


def parse_curve_text(text: str, source: str = "<text>"):
    """Parse control points from text (see :func:`read_curve`).

    One block of points is one ``(n, 2|3)`` array; blocks separated by blank
    lines (a line with nothing, or only spaces; a ``#`` comment line is no
    separator) are several curves, a list of arrays.  The optional header is
    the file's first non-comment line.

    Examples
    --------
    >>> parse_curve_text("x,y\\n0,0.5\\n1,0.5\\n")
    array([[0. , 0.5],
           [1. , 0.5]])
    >>> [c.tolist() for c in parse_curve_text("0 0\\n1 1\\n\\n0 1\\n1 0\\n")]
    [[[0.0, 0.0], [1.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]]]
    """
    blocks = _text_blocks(text)
    curves = [_parse_block(block, source, k, len(blocks), k == 0) for k, block in enumerate(blocks)]
    if not curves:
        msg = f"curve file '{source}' has 0 points; a curve needs at least 2"
        raise CommandLineError(msg)
    return curves[0] if len(curves) == 1 else curves


def _text_blocks(text: str) -> list[list[tuple[int, str]]]:
    """The runs of non-blank lines, as (line number, line) pairs; comment lines kept."""
    blocks: list[list[tuple[int, str]]] = [[]]
    for number, raw in enumerate(text.splitlines(), start=1):
        if raw.strip():
            blocks[-1].append((number, raw))
        elif blocks[-1]:
            blocks.append([])
    blocks = [b for b in blocks if any(r.split("#", 1)[0].strip() for _, r in b)]
    return blocks


def _parse_block(block, source: str, k: int, n: int, first: bool) -> np.ndarray:
    """One curve's points; a header is allowed in the file's first block only."""
    where = f"curve file '{source}'" + (f" curve {k}" if n > 1 else "")
    rows: list[list[float]] = []
    for number, raw in block:
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = [f for f in _SEPARATOR.split(line) if f]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if first and not rows and not any(_is_number(f) for f in fields):
                continue  # the header line
            msg = f"curve file '{source}' line {number}: expected numbers, got {raw.strip()!r}"
            raise CommandLineError(msg) from None
        if len(values) not in (2, 3) or (rows and len(values) != len(rows[0])):
            want = "2 or 3" if not rows else str(len(rows[0]))
            msg = f"curve file '{source}' line {number}: expected {want} columns, got {len(values)}"
            raise CommandLineError(msg)
        if not all(np.isfinite(values)):
            msg = f"curve file '{source}' line {number}: coordinates must be finite"
            raise CommandLineError(msg)
        rows.append(values)
    if len(rows) < 2:
        line = f" (line {block[0][0]})" if n > 1 else ""
        msg = f"{where}{line} has {len(rows)} points; a curve needs at least 2"
        raise CommandLineError(msg)
    return np.array(rows, dtype=np.float64)


def save_mesh(mesh, path: Path) -> None:
    """Write ``mesh`` in the format of ``path``'s extension (VTK writers, else meshio)."""
    import pyvista as pv

    suffix = path.suffix.lower()
    if suffix == ".vtu" and isinstance(mesh, pv.PolyData):
        mesh = mesh.cast_to_unstructured_grid()
    elif suffix == ".vtp" and isinstance(mesh, pv.UnstructuredGrid):
        mesh = _to_polydata(mesh)
    try:
        if suffix in type(mesh)._WRITERS:
            mesh.save(path)
        else:  # interfaces as line elements, regions as cell sets: see pvcurveinsert.io
            from . import io as export

            with _silenced(), warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")  # (inside: _silenced ignores warnings)
                export.write(path, mesh)
            for warning in caught:
                if issubclass(warning.category, UserWarning):
                    print(f"{PROG}: warning: {_one_line(warning.message)}", file=sys.stderr)
    except CurveInsertError as exc:
        raise CommandLineError(str(exc)) from exc
    except Exception as exc:  # writers raise anything from OSError to KeyError
        msg = f"cannot write '{path}': {_one_line(exc)}"
        raise CommandLineError(msg) from exc


def screenshot(mesh, curve, path: Path) -> None:
    """Render ``mesh`` off-screen, coloured by ``MinAngle``, with edges and ``curve``."""
    import pyvista as pv
    from vtkmodules.vtkCommonCore import vtkLogger

    # Without a display VTK logs a harmless warning before it falls back off-screen.
    verbosity = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
    plotter = pv.Plotter(off_screen=True, window_size=(1100, 1000))
    plotter.add_mesh(
        mesh,
        scalars="MinAngle" if "MinAngle" in mesh.cell_data else None,
        show_edges=True,
        cmap="viridis",
        clim=(0.0, 60.0),
        scalar_bar_args={
            "title": "MinAngle (degrees)",
            "vertical": True,
            "position_x": 0.86,
            "position_y": 0.15,
            "color": "black",
        },
    )
    if curve is not None and curve.n_points:
        plotter.add_mesh(curve, color="red", line_width=4)
    plotter.view_xy()
    plotter.set_background("white")
    try:
        plotter.screenshot(str(path))
    except Exception as exc:
        msg = f"cannot write screenshot '{path}': {_one_line(exc)}"
        raise CommandLineError(msg) from exc
    finally:
        plotter.close()
        vtkLogger.SetStderrVerbosity(verbosity)


# ---------------------------------------------------------------------------
# The statistics table


def format_table(rows: Sequence[tuple[str, dict]]) -> str:
    """Table 1 of the paper: one line per ``(label, statistics)`` row.

    Values missing from a row print as ``-``.

    Examples
    --------
    >>> table = format_table([("run", {"Inserted": 11, "FinalMinAngle": 33.3})])
    >>> table.splitlines()[1].split()
    ['run', '-', '-', '-', '11', '-', '-', '-', '33.30', '-', '-']
    """
    headers = [""] + [header for header, _, _ in COLUMNS]
    table = [headers]
    for label, stats in rows:
        cells = [label]
        for _, key, fmt in COLUMNS:
            value = stats.get(key)
            cells.append("-" if value is None else format(_number(value, fmt), fmt))
        table.append(cells)
    widths = [max(len(row[i]) for row in table) for i in range(len(headers))]
    lines = []
    for row in table:
        first = row[0].ljust(widths[0])
        rest = (cell.rjust(width) for cell, width in zip(row[1:], widths[1:], strict=True))
        lines.append("  ".join([first, *rest]).rstrip())
    return "\n".join(lines)


def statistics(mesh) -> dict:
    """The Table 1 statistics in a result's field data, as plain numbers.

    Examples
    --------
    >>> import pyvista as pv
    >>> mesh = pv.PolyData()
    >>> mesh.field_data["Inserted"] = [11]
    >>> statistics(mesh)
    {'Inserted': 11}
    """
    stats = {}
    for _, key, _ in COLUMNS:
        if key in mesh.field_data:
            values = np.asarray(mesh.field_data[key]).reshape(-1)
            if values.size and values.dtype.kind in "iuf":
                stats[key] = values[0].item()
    return stats


def _number(value, fmt: str):
    return int(value) if fmt == "d" else float(value)


# ---------------------------------------------------------------------------
# Helpers


def _require_file(path: Path, what: str) -> None:
    if not path.exists():
        msg = f"{what} file '{path}' does not exist"
        raise CommandLineError(msg)
    if not path.is_file():
        msg = f"{what} file '{path}' is not a file"
        raise CommandLineError(msg)


def _read_quietly(path: Path, what: str):
    """``pyvista.read`` with VTK's and meshio's chatter silenced and failures caught."""
    import pyvista as pv

    try:
        with _silenced():
            return pv.read(path)
    except SystemExit as exc:  # meshio's gmsh reader exits on some bad files
        msg = f"cannot read {what} file '{path}': not a readable mesh (exit {exc.code})"
        raise CommandLineError(msg) from None
    except Exception as exc:
        msg = f"cannot read {what} file '{path}': {_one_line(exc)}"
        raise CommandLineError(msg) from exc


@contextlib.contextmanager
def _silenced() -> Iterator[None]:
    """Mute VTK's error output, PyVista's logging and stray prints while reading."""
    from vtkmodules.vtkCommonCore import vtkLogger, vtkObject

    shown = vtkObject.GetGlobalWarningDisplay()
    verbosity = vtkLogger.GetCurrentVerbosityCutoff()
    vtkObject.GlobalWarningDisplayOff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    logging.disable(logging.CRITICAL)
    sink = io.StringIO()
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(sink):
            warnings.simplefilter("ignore")
            with contextlib.redirect_stderr(sink):
                yield
    finally:
        logging.disable(logging.NOTSET)
        vtkObject.SetGlobalWarningDisplay(shown)
        vtkLogger.SetStderrVerbosity(verbosity)


def _read_vtk_curve(path: Path):
    import pyvista as pv

    data = _read_quietly(path, "curve")
    if isinstance(data, pv.UnstructuredGrid):
        data = _lines_of_grid(data, path)
    if not isinstance(data, pv.PolyData) or data.n_points < 2:
        msg = f"curve file '{path}' holds no polyline (need a PolyData with lines or points)"
        raise CommandLineError(msg)
    if data.GetNumberOfPolys() or data.GetNumberOfStrips():
        msg = f"curve file '{path}' holds surface cells; a curve file needs lines or points"
        raise CommandLineError(msg)
    if data.n_lines:
        return data
    return np.asarray(data.points, dtype=np.float64)  # bare points, in file order


def _lines_of_grid(grid, path: Path):
    """An unstructured grid of line cells as the equivalent polyline PolyData."""
    import pyvista as pv

    lines = {pv.CellType.LINE, pv.CellType.POLY_LINE}
    if grid.n_cells == 0 or not set(np.unique(grid.celltypes).tolist()) <= lines:
        msg = f"curve file '{path}' holds cells other than lines; a curve file needs lines"
        raise CommandLineError(msg)
    # Both store cells as [n, id_1, ..., id_n, ...].
    return pv.PolyData(np.asarray(grid.points), lines=np.asarray(grid.cells))


def _drop_lower_dimensional_cells(mesh, path: Path, quiet: bool):
    import pyvista as pv

    if isinstance(mesh, pv.PolyData):
        return mesh
    lower = {pv.CellType.VERTEX, pv.CellType.POLY_VERTEX, pv.CellType.LINE, pv.CellType.POLY_LINE}
    drop = np.isin(mesh.celltypes, list(lower))
    if not drop.any() or drop.all():
        return mesh
    kept = mesh.extract_cells(np.flatnonzero(~drop))
    for name in ("vtkOriginalCellIds", "vtkOriginalPointIds"):
        for data in (kept.cell_data, kept.point_data):
            if name in data and name not in mesh.cell_data and name not in mesh.point_data:
                del data[name]
    if not quiet:
        print(
            f"{PROG}: note: ignored {int(drop.sum())} vertex/line cells of '{path}'",
            file=sys.stderr,
        )
    return kept


def _to_polydata(grid):
    import pyvista as pv

    poly = pv.PolyData.from_regular_faces(np.asarray(grid.points), grid.cells_dict[5])
    for source, target in ((grid.point_data, poly.point_data), (grid.cell_data, poly.cell_data)):
        for name in source:
            target[name] = source[name]
    for name in grid.field_data:
        poly.field_data[name] = grid.field_data[name]
    return poly


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _points_text(points: np.ndarray) -> str:
    return ", ".join(f"({x:g}, {y:g})" for x, y in np.asarray(points)[:, :2])


def _one_line(message) -> str:
    return " ".join(str(message).split())


def _say(args: argparse.Namespace, text: str) -> None:
    if not args.quiet:
        print(text)


if __name__ == "__main__":
    raise SystemExit(main())


# --------------------------------------------------------------- example scripts
def run_example(name: str, **options):
    """Insert an example's curve into its mesh (``examples/example*.py``).

    Returns the result mesh (statistics in its field data) and the inserted
    curve as a polyline.
    """
    from . import datasets, insert_curve
    from .api import curve_polydata

    mesh, (points, kind) = datasets.example_inputs(name)
    out, result = insert_curve(mesh, points, kind=kind, return_result=True, **options)
    return out, curve_polydata(result)


def example_parser(
    description: str, choice: str, choices: Sequence[str]
) -> argparse.ArgumentParser:
    """The command line shared by the example scripts."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(f"--{choice}", choices=choices, default=choices[0])
    parser.add_argument("--length-scale-factor", type=float, default=1.0)
    parser.add_argument("-o", "--output", type=Path, help="write the result mesh here")
    parser.add_argument("--screenshot", type=Path, help="render the result to this PNG")
    return parser


def example_main(example: str, argv: Sequence[str] | None, doc: str) -> int:
    """``main`` of examples 1–3: our Table 1 row beside the paper's, then files."""
    from . import datasets

    args = example_parser(doc.splitlines()[0], "size", ("coarse", "medium", "fine")).parse_args(
        argv
    )
    name = f"{example}-{args.size}"
    out, curve = run_example(name, length_scale_factor=args.length_scale_factor)
    rows = [(f"ours ({name})", statistics(out)), ("paper", datasets.PAPER_TABLE1[name])]
    print(format_table(rows))
    write_outputs(out, curve, args)
    return 0


def write_outputs(out, curve, args: argparse.Namespace) -> None:
    """Save the result and/or its screenshot if the example's flags ask for it."""
    if args.output:
        save_mesh(out, args.output)
    if args.screenshot:
        screenshot(out, curve, args.screenshot)
