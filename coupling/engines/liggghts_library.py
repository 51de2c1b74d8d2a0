"""ctypes on ``libliggghts.so``: the few C library calls the LIGGGHTS engine needs.

LIGGGHTS 3.8 ships no Python wrapper, only LAMMPS's old C interface (``library.h``). This
module is imported by the engine's child process only: a LIGGGHTS error calls ``exit()``
and ends the process that loaded the library (see :mod:`cavein.coupling.engines.liggghts_process`).
Per-atom arrays are copied out, because LIGGGHTS sorts and regrows them during a run.
"""
from __future__ import annotations

import ctypes
import ctypes.util

import numpy as np

LIBRARY = "libliggghts.so"

# lammps_extract_fix / lammps_extract_compute styles and types (library.cpp).
GLOBAL, PER_ATOM = 0, 1
SCALAR, VECTOR, ARRAY = 0, 1, 2

_DOUBLE_ATOM = {"x": 3, "v": 3, "f": 3, "omega": 3, "radius": 1, "rmass": 1}
_INT_ATOM = {"id": 1, "type": 1}


def library_path() -> str | None:
    """The LIGGGHTS shared library the loader finds, or None when it is not installed."""
    return ctypes.util.find_library("liggghts")


class Liggghts:
    """One LIGGGHTS instance in this process (serial: ``lammps_open_no_mpi``)."""

    def __init__(self, args: list[str], library: str = LIBRARY):
        lib = ctypes.CDLL(library, mode=ctypes.RTLD_GLOBAL)
        lib.lammps_open_no_mpi.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_char_p),
                                           ctypes.POINTER(ctypes.c_void_p)]
        lib.lammps_close.argtypes = [ctypes.c_void_p]
        lib.lammps_file.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
        lib.lammps_command.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
        lib.lammps_command.restype = ctypes.c_char_p
        for name in ("lammps_extract_atom", "lammps_extract_global"):
            getattr(lib, name).argtypes = [ctypes.c_void_p, ctypes.c_char_p]
            getattr(lib, name).restype = ctypes.c_void_p
        lib.lammps_extract_fix.argtypes = [ctypes.c_void_p, ctypes.c_char_p] + [ctypes.c_int] * 4
        lib.lammps_extract_fix.restype = ctypes.c_void_p
        lib.lammps_extract_compute.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int]
        lib.lammps_extract_compute.restype = ctypes.c_void_p
        lib.lammps_free.argtypes = [ctypes.c_void_p]
        self.lib = lib
        argv = [b"liggghts", *(a.encode() for a in args)]
        self.handle = ctypes.c_void_p()
        lib.lammps_open_no_mpi(len(argv), (ctypes.c_char_p * len(argv))(*argv), ctypes.byref(self.handle))

    def command(self, line: str) -> None:
        self.lib.lammps_command(self.handle, line.encode())

    def file(self, path: str) -> None:
        """Run an input file (``include`` works only inside files, not as a single command)."""
        self.lib.lammps_file(self.handle, path.encode())

    def nlocal(self) -> int:
        pointer = self.lib.lammps_extract_global(self.handle, b"nlocal")
        return ctypes.cast(pointer, ctypes.POINTER(ctypes.c_int)).contents.value

    def atom(self, name: str) -> np.ndarray:
        """A copy of per-atom array ``name`` for the owned atoms."""
        n = self.nlocal()
        pointer = self.lib.lammps_extract_atom(self.handle, name.encode())
        if name in _INT_ATOM:
            if not pointer or n == 0:
                return np.zeros(n, dtype=np.int64)
            return np.ctypeslib.as_array(ctypes.cast(pointer, ctypes.POINTER(ctypes.c_int)), (n,)).astype(np.int64)
        columns = _DOUBLE_ATOM[name]
        if not pointer or n == 0:
            return np.zeros((n, columns) if columns > 1 else n)
        if columns == 1:
            return np.ctypeslib.as_array(ctypes.cast(pointer, ctypes.POINTER(ctypes.c_double)), (n,)).copy()
        # 2D arrays are one block with row pointers: rows[0] is the block's start.
        rows = ctypes.cast(pointer, ctypes.POINTER(ctypes.POINTER(ctypes.c_double)))
        return np.ctypeslib.as_array(rows[0], (n, columns)).copy()

    def _fix_vector_atom(self, fix_id: str) -> ctypes.POINTER(ctypes.c_double):
        pointer = self.lib.lammps_extract_fix(self.handle, fix_id.encode(), PER_ATOM, VECTOR, 0, 0)
        if not pointer:
            raise KeyError(f"no per-atom vector fix '{fix_id}'")
        return ctypes.cast(pointer, ctypes.POINTER(ctypes.c_double))

    def set_fix_vector_atom(self, fix_id: str, values: np.ndarray) -> None:
        """Write the owned atoms' values of a ``fix property/atom ... scalar`` (a per-atom vector)."""
        n = self.nlocal()
        values = np.ascontiguousarray(values, dtype=np.float64)
        if values.shape != (n,):
            raise ValueError(f"fix {fix_id}: {values.shape} values for {n} atoms")
        if n:
            np.ctypeslib.as_array(self._fix_vector_atom(fix_id), (n,))[:] = values

    def fix_vector_atom(self, fix_id: str) -> np.ndarray:
        n = self.nlocal()
        return np.ctypeslib.as_array(self._fix_vector_atom(fix_id), (n,)).copy() if n else np.zeros(0)

    def fix_array_atom(self, fix_id: str, columns: int) -> np.ndarray:
        n = self.nlocal()
        pointer = self.lib.lammps_extract_fix(self.handle, fix_id.encode(), PER_ATOM, ARRAY, 0, 0)
        if not pointer:
            raise KeyError(f"no per-atom array fix '{fix_id}'")
        if n == 0:
            return np.zeros((0, columns))
        rows = ctypes.cast(pointer, ctypes.POINTER(ctypes.POINTER(ctypes.c_double)))
        return np.ctypeslib.as_array(rows[0], (n, columns)).copy()

    def compute_scalar(self, compute_id: str) -> float:
        pointer = self.lib.lammps_extract_compute(self.handle, compute_id.encode(), GLOBAL, SCALAR)
        if not pointer:
            raise KeyError(f"no global scalar compute '{compute_id}'")
        return ctypes.cast(pointer, ctypes.POINTER(ctypes.c_double)).contents.value

    def close(self) -> None:
        if self.handle:
            self.lib.lammps_close(self.handle)
            self.handle = ctypes.c_void_p()
