"""``pvcurveinsert paraview-setup``: the .pth route into ParaView's Python, from a wheel install.

The fast tests stand a stub "pvpython" (the system's Python 3) in for ParaView;
the ``paraview`` test builds a wheel, installs it into a fresh virtualenv,
runs ``paraview-setup`` from there and has Debian's real pvpython load the
plugin and run the filter. Every test uses a temporary HOME, so the ``.pth``
file lands in a temporary user site and never leaks into other tests.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from pvcurveinsert import cli, paraview_setup
from pvcurveinsert.paraview_setup import ParaViewSetupError

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "tests" / "paraview_scripts"
MESH = ROOT / "pvcurveinsert" / "data" / "example1-coarse.vtu"
SYSTEM_PYTHON = "/usr/bin/python3"  # Debian's Python 3.11, ParaView's interpreter
TIMEOUT = 300


def clean_env(home: Path) -> dict[str, str]:
    """No trace of this venv, and a temporary HOME (so a temporary user site)."""
    return paraview_setup.paraview_env() | {"HOME": str(home)}


def user_site_of(python: str, home: Path) -> Path:
    done = subprocess.run(
        [python, "-c", "import site; print(site.getusersitepackages())"],
        env=clean_env(home),
        capture_output=True,
        text=True,
        check=True,
    )
    return Path(done.stdout.split()[-1])


@pytest.fixture
def home(tmp_path, monkeypatch):
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    return home


@pytest.fixture
def stub_pvpython(tmp_path) -> str:
    """A "pvpython" that is Debian's plain Python 3: same user site, no ParaView."""
    if not os.access(SYSTEM_PYTHON, os.X_OK):
        pytest.skip(f"{SYSTEM_PYTHON} not found")
    stub = tmp_path / "bin" / "pvpython"
    stub.parent.mkdir()
    stub.write_text(f'#!/bin/sh\nexec {SYSTEM_PYTHON} "$@"\n')
    stub.chmod(0o755)
    return str(stub)


# ----------------------------------------------------------------------------- without ParaView


def test_find_pvpython_refuses_a_missing_or_non_executable_file(tmp_path):
    with pytest.raises(ParaViewSetupError, match="does not exist"):
        paraview_setup.find_pvpython(tmp_path / "nope")
    plain = tmp_path / "plain"
    plain.write_text("")
    with pytest.raises(ParaViewSetupError, match="not an executable"):
        paraview_setup.find_pvpython(plain)
    with pytest.raises(ParaViewSetupError, match="not an executable"):
        paraview_setup.find_pvpython(tmp_path)


def test_find_pvpython_without_one_on_path_says_how_to_get_it(monkeypatch):
    monkeypatch.setenv("PATH", "")
    with pytest.raises(ParaViewSetupError, match="apt-get install paraview"):
        paraview_setup.find_pvpython()


def test_cli_reports_a_missing_pvpython_in_one_line(tmp_path, capsys):
    code = cli.main(["paraview-setup", "--pvpython", str(tmp_path / "no-pvpython")])
    err = capsys.readouterr().err
    assert code == cli.EXIT_ERROR
    assert err.startswith("pvcurveinsert: error: pvpython") and err.count("\n") == 1


def test_a_pvpython_that_does_not_run_python_is_an_error(tmp_path):
    fake = tmp_path / "pvpython"
    fake.write_text("#!/bin/sh\necho not python >&2\nexit 3\n")
    fake.chmod(0o755)
    with pytest.raises(ParaViewSetupError, match=r"did not run the setup probe \(exit 3\)"):
        paraview_setup.install(fake)


def test_install_and_uninstall_with_a_stub_pvpython(home, stub_pvpython, capsys):
    assert cli.main(["paraview-setup", "--pvpython", stub_pvpython]) == 0
    printed = capsys.readouterr().out
    site = user_site_of(stub_pvpython, home)
    pth = site / paraview_setup.PTH_NAME
    assert str(site).startswith(str(home))
    lines = pth.read_text().splitlines()
    assert lines == [str(site / paraview_setup.LINK_FOLDER), paraview_setup.GETARGSPEC_LINE]
    # The path entry holds the package link and nothing else of this environment.
    link_folder = Path(lines[0])
    assert [p.name for p in link_folder.iterdir()] == ["pvcurveinsert"]
    assert (link_folder / "pvcurveinsert").resolve() == paraview_setup.package_dir()
    plugin = paraview_setup.plugin_file()
    assert plugin.is_file()
    assert f"PV_PLUGIN_PATH={plugin.parent}" in printed and str(plugin) in printed
    assert "Manage Plugins" in printed

    # Installing again replaces it; uninstalling removes both and only those.
    assert cli.main(["paraview-setup", "--pvpython", stub_pvpython]) == 0
    (site / "other.pth").write_text("")
    capsys.readouterr()
    assert cli.main(["paraview-setup", "--pvpython", stub_pvpython, "--uninstall"]) == 0
    assert not pth.exists() and not link_folder.exists()
    assert (site / "other.pth").exists() and paraview_setup.package_dir().is_dir()
    assert "removed" in capsys.readouterr().out
    assert cli.main(["paraview-setup", "--pvpython", stub_pvpython, "--uninstall"]) == 0
    assert "nothing to remove" in capsys.readouterr().out


def test_uninstall_refuses_a_link_folder_holding_foreign_files(home, stub_pvpython):
    site = user_site_of(stub_pvpython, home)
    folder = site / paraview_setup.LINK_FOLDER / "somebody-elses"
    folder.mkdir(parents=True)
    with pytest.raises(ParaViewSetupError, match="did not write"):
        paraview_setup.uninstall(stub_pvpython)
    assert folder.is_dir()


def test_a_python_without_user_site_is_refused(tmp_path, home):
    if not os.access(SYSTEM_PYTHON, os.X_OK):
        pytest.skip(f"{SYSTEM_PYTHON} not found")
    stub = tmp_path / "pvpython"
    stub.write_text(f'#!/bin/sh\nexec {SYSTEM_PYTHON} -s "$@"\n')
    stub.chmod(0o755)
    with pytest.raises(ParaViewSetupError, match="without a user site-packages"):
        paraview_setup.install(stub)


# ----------------------------------------------------------------------------- real ParaView


def build_wheel(tmp_path: Path) -> Path:
    """A wheel of this checkout, built from a copy (no build/ left in the tree)."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(
        ROOT / "pvcurveinsert", src / "pvcurveinsert", ignore=shutil.ignore_patterns("__pycache__")
    )
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", wheels, src],
        check=True,
        capture_output=True,
        timeout=TIMEOUT,
    )
    (wheel,) = wheels.glob("pvcurveinsert-*.whl")
    return wheel


@pytest.mark.paraview
def test_wheel_install_then_paraview_setup_loads_the_plugin_in_pvpython(tmp_path):
    pvpython = shutil.which("pvpython")
    if pvpython is None or not os.access(SYSTEM_PYTHON, os.X_OK):
        msg = "pvpython not found: apt-get install paraview python3-paraview"
        if os.environ.get("CI", "").lower() not in ("", "0", "false", "no"):
            pytest.fail(msg)
        pytest.skip(msg)
    wheel = build_wheel(tmp_path)
    names = zipfile.ZipFile(wheel).namelist()
    assert "pvcurveinsert/paraview_plugin/CurveInsertPlugin.py" in names
    # Nothing else of the plugin folder: ParaView loads every .py file on PV_PLUGIN_PATH.
    assert [n for n in names if n.startswith("pvcurveinsert/paraview_plugin/")] == [
        "pvcurveinsert/paraview_plugin/CurveInsertPlugin.py"
    ]

    # A user's venv on Debian's Python (its numpy from python3-numpy), the wheel in it.
    home = tmp_path / "home"
    home.mkdir()
    venv = tmp_path / "venv"
    env = clean_env(home)
    subprocess.run([SYSTEM_PYTHON, "-m", "venv", "--system-site-packages", venv], check=True)
    subprocess.run(
        [venv / "bin" / "python", "-m", "pip", "install", "-q", "--no-deps", "--no-index", wheel],
        check=True,
        env=env,
        capture_output=True,
        timeout=TIMEOUT,
    )
    setup = subprocess.run(
        [venv / "bin" / "pvcurveinsert", "paraview-setup"],
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert setup.returncode == 0, setup.stderr
    installed = next((venv / "lib").glob("python3*/site-packages/pvcurveinsert"))
    plugin_dir = installed / "paraview_plugin"
    assert f"PV_PLUGIN_PATH={plugin_dir}" in setup.stdout
    pth = user_site_of(pvpython, home) / paraview_setup.PTH_NAME
    assert pth.exists() and str(pth).startswith(str(home))

    # The user's next pvpython: no LoadPlugin, no PYTHONPATH, no getargspec line.
    for entry in (plugin_dir, ROOT / "paraview_plugin"):
        report = tmp_path / f"report-{entry.parent.name}.json"
        done = subprocess.run(
            [pvpython, SCRIPTS / "autoloaded.py", MESH, report],
            env=env | {"PV_PLUGIN_PATH": str(entry)},
            capture_output=True,
            text=True,
            timeout=TIMEOUT,
        )
        result = json.loads(report.read_text()) if report.exists() else {}
        assert result.get("autoloaded"), done.stderr
        assert result["cells"] > 100, done.stderr
        assert result["package"] == str(installed.resolve()), result

    undo = subprocess.run(
        [venv / "bin" / "pvcurveinsert", "paraview-setup", "--uninstall"],
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert undo.returncode == 0, undo.stderr
    assert not pth.exists()
    gone = subprocess.run(
        [pvpython, "-c", "import importlib.util as u; print(u.find_spec('pvcurveinsert'))"],
        env=env,
        cwd=tmp_path,  # -c puts the working directory on sys.path: not the checkout
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert gone.stdout.split()[-1] == "None"
