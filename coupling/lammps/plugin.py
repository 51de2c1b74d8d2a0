"""The bridge to cavein's LAMMPS plugin: find it, load it, and talk to ``fix darcy/drag``
and ``fix sector/loads``.

``fix darcy/drag`` holds its pore-pressure grid in C++; Python hands arrays over through
``extern "C"`` functions of the plugin (no files, no per-atom Python loop), and takes the
samples of ``fix sector/loads`` back the same way (:func:`sector_samples`). Pressures are
in Pa, lengths in m, forces in N (LAMMPS ``units si``).
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from cavein.coupling.geometry.grid import CellGrid
# Found through the installed distribution (cavein.lammps_plugin), never next to this file.
from cavein.lammps_plugin import PLUGIN_FILE, plugin_folder, plugin_path  # noqa: F401

# Return codes of the plugin's C functions (plugin/caveinplugin.cpp).
_STATUS = {
    1: "no fix with ID '{fix_id}'",
    2: "fix '{fix_id}' is not of style darcy/drag",
    3: "array is {got} cells but fix '{fix_id}' holds a {want} grid",
    4: "pressure array holds NaN or infinite values",
}


def load_plugin(lmp) -> ctypes.CDLL:
    """``plugin load`` cavein into a LAMMPS instance and return the loaded library.

    After LAMMPS has opened the plugin, ``ctypes.CDLL`` returns the same loaded copy, so
    its exported functions act on that instance's fixes.
    """
    path = plugin_path()
    lmp.command(f"plugin load {path}")
    library = ctypes.CDLL(str(path))
    _declare(library)
    return library


def _declare(library: ctypes.CDLL) -> None:
    double_p = ctypes.POINTER(ctypes.c_double)
    int_p = ctypes.POINTER(ctypes.c_int)
    library.cavein_darcy_grid.argtypes = [ctypes.c_void_p, ctypes.c_char_p, int_p, int_p, double_p]
    library.cavein_darcy_set_pressure.argtypes = [
        ctypes.c_void_p, ctypes.c_char_p, double_p, ctypes.c_int, ctypes.c_int]
    library.cavein_darcy_solid_fraction.argtypes = [
        ctypes.c_void_p, ctypes.c_char_p, double_p, ctypes.c_int, ctypes.c_int]
    library.cavein_darcy_set_seepage_factor.argtypes = [
        ctypes.c_void_p, ctypes.c_char_p, double_p, ctypes.c_int, ctypes.c_int, ctypes.c_double]
    library.cavein_sector_samples.argtypes = [ctypes.c_void_p, ctypes.c_char_p, double_p, ctypes.c_int,
                                              int_p, double_p]
    for function in (library.cavein_darcy_grid, library.cavein_darcy_set_pressure,
                     library.cavein_darcy_solid_fraction, library.cavein_darcy_set_seepage_factor,
                     library.cavein_sector_samples):
        function.restype = ctypes.c_int


@dataclass
class DarcyDragFix:
    """A ``fix darcy/drag`` that exists in a running LAMMPS instance.

    Every method must be called on every MPI rank: each rank holds its own copy of the
    pressure grid, and the solid fraction is summed over ranks.

    Examples
    --------
    >>> import lammps
    >>> lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none"])
    >>> library = load_plugin(lmp)
    >>> lmp.commands_string('''
    ... units si
    ... dimension 2
    ... atom_style sphere
    ... region box block 0 1 0 1 -0.5 0.5
    ... create_box 1 box
    ... fix water all darcy/drag 0 0 0.1 0.1 10 10''')
    >>> fix = DarcyDragFix.attach(lmp, library, "water")
    >>> fix.grid.shape
    (10, 10)
    """

    lmp: object
    library: ctypes.CDLL
    fix_id: str
    grid: CellGrid
    thickness: float

    @classmethod
    def attach(cls, lmp, library: ctypes.CDLL, fix_id: str) -> "DarcyDragFix":
        nx, ny = ctypes.c_int(), ctypes.c_int()
        geometry = (ctypes.c_double * 5)()
        status = library.cavein_darcy_grid(lmp.lmp, fix_id.encode(), ctypes.byref(nx),
                                           ctypes.byref(ny), geometry)
        _check(status, fix_id)
        x0, y0, dx, dy, thickness = geometry
        grid = CellGrid(x0=x0, y0=y0, dx=dx, dy=dy, nx=nx.value, ny=ny.value)
        return cls(lmp=lmp, library=library, fix_id=fix_id, grid=grid, thickness=thickness)

    def set_pressure(self, pressure: np.ndarray) -> None:
        """Hand the fix a cell-centred pore pressure (Pa) shaped ``(ny, nx)``."""
        values = np.asarray(pressure, dtype=np.float64)
        if values.shape != self.grid.shape:
            raise ValueError(
                f"pressure has shape {values.shape} but fix '{self.fix_id}' holds a grid of "
                f"shape (ny, nx) = {self.grid.shape}")
        values = np.ascontiguousarray(values)
        status = self.library.cavein_darcy_set_pressure(
            self.lmp.lmp, self.fix_id.encode(), values.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
            self.grid.nx, self.grid.ny)
        _check(status, self.fix_id, got=values.size, want=self.grid.shape)

    def set_seepage_factor(self, factor: np.ndarray, gamma_w: float) -> None:
        """Scale the seepage part of the force cell by cell (``factor`` shaped ``(ny, nx)``,
        finite and > 0), keeping the buoyancy ``V gamma_w`` (``gamma_w`` in N/m^3)."""
        values = np.ascontiguousarray(np.asarray(factor, dtype=np.float64))
        if values.shape != self.grid.shape:
            raise ValueError(f"seepage factor has shape {values.shape} but fix '{self.fix_id}' holds a "
                             f"grid of shape (ny, nx) = {self.grid.shape}")
        if not (np.all(np.isfinite(values)) and np.all(values > 0)):
            raise ValueError("seepage factor must be finite and > 0 in every cell")
        status = self.library.cavein_darcy_set_seepage_factor(
            self.lmp.lmp, self.fix_id.encode(), values.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
            self.grid.nx, self.grid.ny, float(gamma_w))
        _check(status, self.fix_id, got=values.size, want=self.grid.shape)

    def solid_fraction(self) -> np.ndarray:
        """Disk area fraction of every cell, shaped ``(ny, nx)`` (a collective call)."""
        out = np.empty(self.grid.shape, dtype=np.float64)
        status = self.library.cavein_darcy_solid_fraction(
            self.lmp.lmp, self.fix_id.encode(), out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
            self.grid.nx, self.grid.ny)
        _check(status, self.fix_id, got=out.size, want=self.grid.shape)
        return out

    def total_drag(self) -> tuple[float, float]:
        """Total seepage force (N) the fix added at the last step, summed over ranks."""
        return (self.lmp.extract_fix(self.fix_id, 0, 1, 0),
                self.lmp.extract_fix(self.fix_id, 0, 1, 1))

    def atoms_outside(self) -> int:
        """Atoms of the fix group whose centre lay outside the grid at the last step."""
        return int(round(self.lmp.extract_fix(self.fix_id, 0, 1, 2)))


def sector_samples(lmp, library: ctypes.CDLL, fix_id: str) -> tuple[int, np.ndarray]:
    """The samples of ``fix sector/loads`` ``fix_id``'s last complete window: the step at
    which the window closed (-1 before any) and the sector pressures (Pa), one row of 12 per
    sample, in the order taken. Call it on every rank (each holds the same copy).

    Examples
    --------
    >>> import lammps
    >>> lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none"])
    >>> library = load_plugin(lmp)
    >>> lmp.commands_string('''
    ... units si
    ... dimension 2
    ... atom_style sphere
    ... region box block 0 1 0 1 -0.5 0.5
    ... create_box 1 box
    ... region outside cylinder z 0.5 0.5 0.1 INF INF side out
    ... fix wall all wall/gran/region granular hooke 1e8 0 tangential linear_history 1e8 0 0.6 region outside contacts
    ... fix loads all sector/loads 2 10 wall 0.5 0.5 0.1
    ... run 13''')
    >>> step, pressure = sector_samples(lmp, library, "loads")
    >>> step, pressure.shape
    (10, (5, 12))
    """
    count, step = ctypes.c_int(), ctypes.c_double()
    capacity = 0
    for _ in range(2):
        out = np.zeros((capacity, 12), dtype=np.float64)
        status = library.cavein_sector_samples(lmp.lmp, fix_id.encode(),
                                               out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                               capacity, ctypes.byref(count), ctypes.byref(step))
        if status == 3:
            # Asked with no room: the plugin says how many rows the fix can hold (W / N).
            capacity = count.value
            continue
        if status == 1:
            raise ValueError(f"fix sector/loads: no fix with ID '{fix_id}'")
        if status == 2:
            raise ValueError(f"fix '{fix_id}' is not of style sector/loads")
        return int(step.value), out[:count.value].copy()
    raise RuntimeError(f"fix sector/loads '{fix_id}': the plugin asked for room twice")


def _check(status: int, fix_id: str, **details) -> None:
    if status:
        message = _STATUS.get(status, "unknown plugin status {status}")
        raise ValueError(f"fix darcy/drag: {message.format(fix_id=fix_id, status=status, **details)}")
