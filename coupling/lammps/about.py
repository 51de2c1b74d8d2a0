"""What ``cavein --version`` prints: cavein's version, the LAMMPS it runs on and the plugin.

Examples
--------
>>> print(version_report())  # doctest: +ELLIPSIS
cavein 0.1.0
LAMMPS ... (library version ...; Python package lammps ...)
plugin .../caveinplugin.so
"""
from __future__ import annotations

import datetime
import importlib.metadata

import cavein
from cavein.lammps_plugin import plugin_path


def lammps_version() -> str:
    """The LAMMPS library's version, as its release date (e.g. ``22 Jul 2025``), with the
    number the library reports and the version of the ``lammps`` Python package."""
    import lammps  # here: it starts the library, which only this question needs

    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        number = lmp.version()
    finally:
        lmp.close()
    try:
        released = datetime.datetime.strptime(str(number), "%Y%m%d").strftime("%-d %b %Y")
    except ValueError:
        released = str(number)
    return f"{released} (library version {number}; Python package lammps {importlib.metadata.version('lammps')})"


def version_report() -> str:
    """Three lines: cavein's version, LAMMPS's, and the plugin's path (or why there is none)."""
    try:
        plugin = str(plugin_path())
    except FileNotFoundError as error:
        plugin = f"not found: {error}"
    return f"cavein {cavein.__version__}\nLAMMPS {lammps_version()}\nplugin {plugin}"
