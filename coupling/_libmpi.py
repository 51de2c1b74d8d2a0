"""Make the mpich wheel's libmpi visible before anything loads liblammps.

The lammps wheel links against ``libmpi.so.12`` but does not say where it lives; the
mpich wheel puts it in the environment's ``lib`` folder, which is not on the loader
path. Opening it once with RTLD_GLOBAL satisfies liblammps and the plugin without the
user setting LD_LIBRARY_PATH.
"""
from __future__ import annotations

import ctypes
import importlib.metadata
import pathlib

_loaded: ctypes.CDLL | None = None


def libmpi_path() -> pathlib.Path:
    """Absolute path of the mpich wheel's ``libmpi.so.12``."""
    for entry in importlib.metadata.files("mpich") or []:
        if entry.name == "libmpi.so.12":
            return pathlib.Path(entry.locate()).resolve()
    raise ImportError("cavein needs the 'mpich' wheel (libmpi.so.12 not found in it)")


def load_libmpi() -> None:
    """Load libmpi globally once; later calls do nothing."""
    global _loaded
    if _loaded is None:
        _loaded = ctypes.CDLL(str(libmpi_path()), mode=ctypes.RTLD_GLOBAL)
