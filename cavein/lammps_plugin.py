"""Where cavein's compiled LAMMPS plugin is, asked of the installed distribution.

The plugin (``caveinplugin.so``) is built by ``pip install`` and lives only in the installed
package, never in the source tree. It is looked up in the files the ``cavein`` distribution
recorded (``importlib.metadata``), not next to ``__file__``: from a checkout's root the source
folder ``cavein/`` shadows the installed package, and its folder holds no plugin.

This module imports only the standard library, because LAMMPS calls :func:`plugin_folder`
(the ``lammps.plugins`` entry point) inside ``import lammps``: whatever goes wrong here must
not break LAMMPS for every user of the environment.

Examples
--------
>>> plugin_path().name
'caveinplugin.so'
"""
from __future__ import annotations

import importlib.metadata
import os
import pathlib
import warnings

PLUGIN_FILE = "caveinplugin.so"
DISTRIBUTION = "cavein"
REINSTALL = "reinstall cavein with 'python3 -m pip install .' from its source folder, which compiles it"


def _recorded(name: str) -> list[pathlib.Path]:
    """The installed files of the distribution whose file name is ``name``."""
    try:
        files = importlib.metadata.files(DISTRIBUTION) or []
    except importlib.metadata.PackageNotFoundError:
        raise FileNotFoundError(f"cavein is not installed in this Python ({DISTRIBUTION!r} distribution "
                                f"not found), so neither is {PLUGIN_FILE}: {REINSTALL}") from None
    return [pathlib.Path(entry.locate()) for entry in files if entry.name == name]


def plugin_path() -> pathlib.Path:
    """Absolute path of the installed plugin; the environment variable ``CAVEIN_PLUGIN``
    overrides it (a plugin built elsewhere).

    Raises
    ------
    FileNotFoundError
        ``CAVEIN_PLUGIN`` names no file, cavein is not installed, or its plugin is missing.
    """
    override = os.environ.get("CAVEIN_PLUGIN")
    if override:
        path = pathlib.Path(override).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"CAVEIN_PLUGIN={override} is not a file: point it at a built {PLUGIN_FILE}, "
                                    "or unset it to use the installed one")
        return path
    recorded = _recorded(PLUGIN_FILE)
    for path in recorded:
        if path.is_file():
            return path.resolve()
    where = f"recorded at {recorded[0]} but missing" if recorded else "not among the installed files"
    raise FileNotFoundError(f"{PLUGIN_FILE} is {where}: {REINSTALL}")


def plugin_folder() -> str:
    """The folder holding the plugin, for the ``lammps.plugins`` entry point: the wheel's
    ``lmp`` launcher auto-loads every ``*plugin.so`` in it.

    Never raises. Without a plugin it warns, naming the fix, and returns a folder that holds
    no plugin, so that ``import lammps`` and ``lmp`` still work (without cavein's styles).
    """
    try:
        return str(plugin_path().parent)
    except Exception as error:  # noqa: BLE001 -- LAMMPS would raise it inside `import lammps`
        warnings.warn(f"cavein's LAMMPS styles are not available: {error}", RuntimeWarning, stacklevel=2)
        # LAMMPS lists each folder of LAMMPS_PLUGIN_PATH; a missing one lists as empty.
        return str(pathlib.Path(__file__).resolve().parent / "no-plugin-installed")
