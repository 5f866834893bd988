"""Make ParaView's own Python load the Curve Insert plugin: ``pvcurveinsert paraview-setup``.

ParaView runs its own Python (on Debian 12: the system's Python 3.11 with
ParaView 5.11's VTK), which knows nothing of the environment pvcurveinsert was
installed into.  Two things must hold there before the plugin can load:

1. ``import pvcurveinsert`` finds this package, and nothing else from our
   environment: a virtualenv's ``site-packages`` on ParaView's path would put
   pip's VTK and numpy in front of ParaView's own and break ParaView;
2. ``inspect.getargspec`` exists (ParaView 5.11's plugin loader imports it,
   and Python 3.11 removed it).  It must be restored before the loader runs,
   which a plugin file cannot do for itself.

:func:`install` writes one ``.pth`` file into ParaView's *user* site-packages
that does both: its first line is a folder holding only a link to this
package, its second line restores ``getargspec``.  :func:`uninstall` removes
both again.  Python reads the user site's ``.pth`` files at every start, so
ParaView's GUI, ``pvpython`` and ``pvbatch`` all see it (and so does any other
Python of the same version run by the same user, which then also imports
pvcurveinsert; the getargspec line is harmless there).

Examples
--------
>>> pth_lines(Path("/home/me/.local/lib/python3.11/site-packages/pvcurveinsert-paraview"))[0]
'/home/me/.local/lib/python3.11/site-packages/pvcurveinsert-paraview'
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

PTH_NAME = "pvcurveinsert-paraview.pth"
"""The file written into ParaView's user site-packages."""
LINK_FOLDER = "pvcurveinsert-paraview"
"""Folder beside the ``.pth`` that holds only a link to the package (ParaView's path entry)."""
GETARGSPEC_LINE = (
    'import inspect; inspect.getargspec = getattr(inspect, "getargspec", inspect.getfullargspec)'
)
PLUGIN_FILE = "CurveInsertPlugin.py"
# pvpython needs a few seconds to start; a wedged one must not hang the command.
TIMEOUT = 120
_MARK = "PVCURVEINSERT-SETUP:"

_PROBE = f"""
import json, site, sys
print({_MARK!r} + json.dumps({{
    "user_site": site.getusersitepackages(),
    "user_site_enabled": bool(site.ENABLE_USER_SITE),
    "python": sys.version.split()[0],
}}))
"""

_CHECK = f"""
import inspect, json
try:
    import pvcurveinsert
    found = {{"file": pvcurveinsert.__file__, "version": pvcurveinsert.__version__}}
except Exception as exc:
    found = {{"error": repr(exc)}}
found["getargspec"] = hasattr(inspect, "getargspec")
try:
    from paraview import __version__ as paraview_version
except Exception:
    paraview_version = None
found["paraview"] = paraview_version
print({_MARK!r} + json.dumps(found))
"""


class ParaViewSetupError(Exception):
    """ParaView's Python cannot be found, run or set up (one line, for the command line)."""


@dataclass(frozen=True)
class SetupReport:
    """What :func:`install` did.

    Attributes
    ----------
    pvpython : str
        ParaView's Python interpreter that was set up.
    pth : Path
        The ``.pth`` file written.
    link_folder : Path
        The folder on ParaView's path (holds only the ``pvcurveinsert`` link).
    package : Path
        The package ParaView now imports.
    plugin : Path
        The plugin file to load in ParaView (inside the package).
    paraview_version, python_version : str
        As ParaView's Python reports them.
    """

    pvpython: str
    pth: Path
    link_folder: Path
    package: Path
    plugin: Path
    paraview_version: str
    python_version: str


def find_pvpython(path: str | os.PathLike | None = None) -> str:
    """ParaView's Python: ``path`` if given (a file or a name on PATH), else ``pvpython``.

    Raises
    ------
    ParaViewSetupError
        When it does not exist or is not executable.

    Examples
    --------
    >>> find_pvpython("/no/such/pvpython")
    Traceback (most recent call last):
    ...
    pvcurveinsert.paraview_setup.ParaViewSetupError: pvpython '/no/such/pvpython' does not exist
    """
    if path is None:
        found = shutil.which("pvpython")
        if found is None:
            msg = (
                "pvpython is not on PATH; install ParaView (Debian: apt-get install paraview "
                "python3-paraview) or give its path with --pvpython"
            )
            raise ParaViewSetupError(msg)
        return found
    text = os.fspath(path)
    if os.sep not in text and shutil.which(text):
        return shutil.which(text)
    if not Path(text).exists():
        msg = f"pvpython '{text}' does not exist"
        raise ParaViewSetupError(msg)
    if not os.access(text, os.X_OK) or Path(text).is_dir():
        msg = f"pvpython '{text}' is not an executable file"
        raise ParaViewSetupError(msg)
    return text


def paraview_env() -> dict[str, str]:
    """This process's environment without what points at our own Python or virtualenv."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    venv = env.pop("VIRTUAL_ENV", None)
    if venv:
        parts = env.get("PATH", "").split(os.pathsep)
        env["PATH"] = os.pathsep.join(p for p in parts if not p.startswith(venv))
    return env


def run_in_paraview(pvpython: str, code: str) -> dict:
    """Run ``code`` in ParaView's Python; return the JSON it printed after the marker."""
    try:
        # In an empty folder: ``-c`` puts the working directory first on sys.path,
        # and a checkout's own pvcurveinsert/ there would hide what the .pth does.
        with tempfile.TemporaryDirectory() as cwd:
            done = subprocess.run(
                [pvpython, "-c", code],
                env=paraview_env(),
                cwd=cwd,
                capture_output=True,
                text=True,
                timeout=TIMEOUT,
                check=False,
            )
    except (OSError, subprocess.TimeoutExpired) as exc:
        msg = f"cannot run {pvpython}: {exc}"
        raise ParaViewSetupError(msg) from exc
    for line in done.stdout.splitlines():
        if line.startswith(_MARK):
            return json.loads(line[len(_MARK) :])
    tail = " ".join((done.stderr or done.stdout).split()[-40:])
    msg = f"{pvpython} did not run the setup probe (exit {done.returncode}): {tail}"
    raise ParaViewSetupError(msg)


def user_site(pvpython: str) -> tuple[Path, str]:
    """ParaView's Python's user site-packages folder and its Python version."""
    probe = run_in_paraview(pvpython, _PROBE)
    if not probe["user_site_enabled"]:
        msg = (
            f"ParaView's Python ({pvpython}) runs without a user site-packages folder "
            "(PYTHONNOUSERSITE or -s), so no .pth file there is read; put the folder that "
            "contains pvcurveinsert on PYTHONPATH instead (docs/paraview.md)"
        )
        raise ParaViewSetupError(msg)
    return Path(probe["user_site"]), probe["python"]


def package_dir() -> Path:
    """This pvcurveinsert package's folder (a checkout's, or site-packages' for a wheel)."""
    return Path(__file__).resolve().parent


def plugin_file(package: Path | None = None) -> Path:
    """The plugin file shipped inside the package."""
    return (package or package_dir()) / "paraview_plugin" / PLUGIN_FILE


def pth_lines(link_folder: Path) -> list[str]:
    """The two lines of the ``.pth`` file: the link folder, then the getargspec shim."""
    return [str(link_folder), GETARGSPEC_LINE]


def install(pvpython: str | os.PathLike | None = None) -> SetupReport:
    """Write the ``.pth`` file and the package link into ParaView's user site-packages.

    Running it again replaces both (for instance after moving the package).

    Parameters
    ----------
    pvpython : str or path-like, optional
        ParaView's Python; default ``pvpython`` on PATH.

    Returns
    -------
    SetupReport

    Raises
    ------
    ParaViewSetupError
        When ParaView's Python cannot be run, has no user site, or does not
        import this package afterwards.
    """
    exe = find_pvpython(pvpython)
    site_dir, python_version = user_site(exe)
    package = package_dir()
    link_folder = site_dir / LINK_FOLDER
    try:
        site_dir.mkdir(parents=True, exist_ok=True)
        _remove_link_folder(link_folder)
        link_folder.mkdir()
        # Only the package itself: its neighbours (pip's vtk, numpy) must stay invisible.
        (link_folder / "pvcurveinsert").symlink_to(package, target_is_directory=True)
        (site_dir / PTH_NAME).write_text("\n".join(pth_lines(link_folder)) + "\n")
    except OSError as exc:
        msg = f"cannot write into ParaView's user site-packages '{site_dir}': {exc}"
        raise ParaViewSetupError(msg) from exc
    check = run_in_paraview(exe, _CHECK)
    if "error" in check or Path(check["file"]).resolve().parent != package:
        seen = check.get("error") or check["file"]
        msg = f"ParaView's Python still does not import this pvcurveinsert ({package}): {seen}"
        raise ParaViewSetupError(msg)
    if not check["getargspec"]:
        msg = f"the getargspec line of {site_dir / PTH_NAME} did not take effect"
        raise ParaViewSetupError(msg)
    return SetupReport(
        pvpython=exe,
        pth=site_dir / PTH_NAME,
        link_folder=link_folder,
        package=package,
        plugin=plugin_file(package),
        paraview_version=str(check["paraview"]),
        python_version=python_version,
    )


def uninstall(pvpython: str | os.PathLike | None = None) -> list[Path]:
    """Remove what :func:`install` wrote; return the paths removed (none if nothing was there)."""
    exe = find_pvpython(pvpython)
    site_dir, _ = user_site(exe)
    removed = []
    pth = site_dir / PTH_NAME
    try:
        if pth.exists():
            pth.unlink()
            removed.append(pth)
        if _remove_link_folder(site_dir / LINK_FOLDER):
            removed.append(site_dir / LINK_FOLDER)
    except OSError as exc:
        msg = f"cannot remove the setup from '{site_dir}': {exc}"
        raise ParaViewSetupError(msg) from exc
    return removed


def _remove_link_folder(folder: Path) -> bool:
    """Remove the link folder; never follow the link into the package itself."""
    if not folder.exists() and not folder.is_symlink():
        return False
    if folder.is_symlink() or folder.is_file():
        folder.unlink()
        return True
    for entry in folder.iterdir():
        if entry.is_symlink() or entry.is_file():
            entry.unlink()
        else:
            msg = f"'{folder}' holds '{entry.name}', which paraview-setup did not write"
            raise ParaViewSetupError(msg)
    folder.rmdir()
    return True


def instructions(report: SetupReport) -> str:
    """What to tell the user after :func:`install`: what was written and how to load the plugin."""
    return "\n".join(
        [
            f"ParaView {report.paraview_version} (Python {report.python_version}, "
            f"{report.pvpython})",
            f"wrote {report.pth}",
            f"  - ParaView's Python imports pvcurveinsert from {report.package}",
            f"    (through {report.link_folder}, which holds only a link to it)",
            "  - it restores inspect.getargspec for ParaView 5.11's plugin loader",
            "Now load the plugin, either way:",
            "  GUI: Tools > Manage Plugins... > Load New... and pick",
            f"       {report.plugin}",
            "       then expand its entry and tick Auto Load",
            "  every start (GUI, pvpython, pvbatch):",
            f"       export PV_PLUGIN_PATH={report.plugin.parent}",
            "Undo with: pvcurveinsert paraview-setup --uninstall",
        ]
    )
