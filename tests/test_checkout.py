"""One import name, and a source checkout that never breaks an import (issue 31).

Everything installs under ``cavein``; from the checkout's root, where the source folder
``cavein/`` shadows the installed package, ``python -m cavein``, ``import cavein, lammps`` and
LAMMPS with cavein's styles work as they do anywhere else; the ``lammps.plugins`` entry point
warns instead of raising when the plugin is missing. The commands run as a user runs them:
in a subprocess, from the checkout's root, with this environment's Python.
"""
from __future__ import annotations

import importlib.metadata
import json
import os
import pathlib
import subprocess
import sys
import warnings

import pytest

import cavein
import cavein.lammps_plugin as lammps_plugin

REPO = pathlib.Path(__file__).resolve().parents[1]


def from_root(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=300,
                          env={**os.environ, **(env or {})})


def test_the_installed_distribution_has_one_top_level_name():
    dist = importlib.metadata.distribution("cavein")
    names = {str(f) for f in dist.files}
    tops = {pathlib.PurePosixPath(n).parts[0] for n in names}
    tops = {t for t in tops if not t.endswith(".dist-info") and t not in ("..", "__pycache__")}
    # An editable install adds scikit-build-core's loader module (and its .pth) beside the package.
    editable = json.loads(dist.read_text("direct_url.json") or "{}").get("dir_info", {}).get("editable", False)
    loader = {t for t in tops if t.startswith("_editable_skbc_cavein")} if editable else set()
    assert tops - loader == {"cavein"}
    assert "cavein/coupling/_plugin/caveinplugin.so" in names
    assert any(n.startswith("cavein/coupling/lammps_inputs/") for n in names)
    if not editable:  # the wheel's copies of the two folders
        assert {"cavein/coupling/__init__.py", "cavein/structural/__init__.py"} <= names
    scripts = {ep.value for ep in dist.entry_points}
    assert scripts == {"cavein.coupling.cli:main", "cavein.lammps_plugin:plugin_folder"}


def test_python_m_cavein_works_from_the_checkout_root():
    out = from_root("-m", "cavein", "--help")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage: cavein") and "Traceback" not in out.stderr


def test_import_cavein_and_lammps_from_the_checkout_root():
    script = ("import cavein, lammps, cavein.coupling, cavein.structural; "
              "print(cavein.__file__); print(cavein.coupling.__file__); print(cavein.plugin_path())")
    out = from_root("-W", "error::RuntimeWarning", "-c", script)
    assert out.returncode == 0, out.stderr
    package, coupling, plugin = out.stdout.split()
    # The checkout's own Python code ...
    assert pathlib.Path(package) == REPO / "cavein" / "__init__.py"
    assert pathlib.Path(coupling) == REPO / "coupling" / "__init__.py"
    # ... with the plugin of the installed distribution, the one this environment finds anywhere.
    assert pathlib.Path(plugin) == cavein.plugin_path() and not pathlib.Path(plugin).is_relative_to(REPO / "coupling")


def test_lammps_runs_cavein_styles_from_the_checkout_root():
    script = """
import cavein.coupling, lammps
from cavein.coupling.lammps.plugin import DarcyDragFix, load_plugin
lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
library = load_plugin(lmp)
lmp.commands_string('''
units si
dimension 2
atom_style sphere
region box block 0 1 0 1 -0.5 0.5
create_box 1 box
fix water all darcy/drag 0 0 0.1 0.1 10 10''')
print(DarcyDragFix.attach(lmp, library, "water").grid.shape)
"""
    out = from_root("-c", script)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(10, 10)"


def test_a_missing_plugin_warns_inside_import_lammps_and_names_the_fix(tmp_path):
    missing = tmp_path / "caveinplugin.so"
    out = from_root("-c", "import lammps; print('imported')", env={"CAVEIN_PLUGIN": str(missing)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "imported"
    assert "RuntimeWarning: cavein's LAMMPS styles are not available" in out.stderr
    assert f"CAVEIN_PLUGIN={missing} is not a file" in out.stderr and "unset it" in out.stderr


@pytest.mark.parametrize("installed", [[], None])
def test_the_entry_point_never_raises(monkeypatch, installed):
    """A distribution without the plugin (``[]``) or no distribution at all (None)."""
    monkeypatch.delenv("CAVEIN_PLUGIN", raising=False)

    def files(name):
        if installed is None:
            raise importlib.metadata.PackageNotFoundError(name)
        return installed

    monkeypatch.setattr(lammps_plugin.importlib.metadata, "files", files)
    with pytest.raises(FileNotFoundError, match="pip install"):
        lammps_plugin.plugin_path()
    with pytest.warns(RuntimeWarning, match=r"not (installed|among the installed files).*python3 -m pip install \."):
        folder = pathlib.Path(lammps_plugin.plugin_folder())
    assert not folder.exists()  # LAMMPS lists it as an empty folder


def test_the_entry_point_gives_the_plugins_folder():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert pathlib.Path(lammps_plugin.plugin_folder()) == cavein.plugin_path().parent


def test_version_names_cavein_lammps_and_the_plugin():
    out = from_root("-m", "cavein", "--version")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == f"cavein {cavein.__version__}"
    assert lines[1].startswith("LAMMPS ") and f"lammps {importlib.metadata.version('lammps')}" in lines[1]
    assert lines[2] == f"plugin {cavein.plugin_path()}" and len(lines) == 3


def test_the_checkout_is_told_from_an_installed_package(tmp_path):
    installed = tmp_path / "site" / "cavein"
    for name in ("coupling", "structural"):
        (installed / name).mkdir(parents=True)
        (installed / name / "__init__.py").touch()
    assert cavein.checkout_root(installed) is None
    checkout = tmp_path / "clone"
    for name in ("cavein", "coupling", "structural"):
        (checkout / name).mkdir(parents=True)
        (checkout / name / "__init__.py").touch()
    assert cavein.checkout_root(checkout / "cavein") is None  # no pyproject.toml: not a checkout
    (checkout / "pyproject.toml").touch()
    assert cavein.checkout_root(checkout / "cavein") == checkout
    # An installed cavein beside another project's top-level `coupling` is still the installed one.
    (tmp_path / "site" / "coupling").mkdir()
    assert cavein.checkout_root(installed) is None
