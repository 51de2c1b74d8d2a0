"""DEM engines the coupled leakage run can drive: LAMMPS (with cavein's plugin) and LIGGGHTS.

:mod:`cavein.coupling.leakage.run` runs one coupling loop and talks to the DEM only through the
operations of :class:`Engine`; each engine module adapts one code to them. Every call is
collective under MPI (the LAMMPS engine runs on every rank; LIGGGHTS is serial).
SI units: m, s, kg, N (per metre of tunnel), Pa.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np

from cavein.coupling.config.run import ENGINES
from cavein.coupling.engines.lammps import LammpsEngine
from cavein.coupling.engines.liggghts import LiggghtsEngine


class Engine(Protocol):
    """A DEM instance holding the bed, with the tunnel wall, drag, gravity and inrush set up."""

    name: str
    #: True when the wall forces are known before the first step (a row at t = 0 is written).
    loads_at_start: bool

    def open_wall(self) -> None:
        """Replace the closed tunnel wall by the wall with the opening."""

    def solid_fraction(self) -> np.ndarray:
        """Disk area over cell area of every flow cell, shaped ``(ny, nx)``."""

    def set_pressure(self, pressure: np.ndarray, factor: np.ndarray | None = None) -> None:
        """The pore pressure (Pa, cell centres, ``(ny, nx)``) the disks feel from now on, and
        the seepage factor of each cell (None: 1, the paper's ``V gamma_w i``)."""

    def advance(self, steps: int) -> None:
        """Run ``steps`` timesteps; disks that pass into the tunnel are removed on the way."""

    def soil_mass(self) -> float:
        """Mass of the disks still in the model (kg/m)."""

    def removed_count(self) -> int:
        """Disks removed into the tunnel since this engine instance started."""

    def max_speed(self) -> float:
        """Largest disk speed (m/s)."""

    def wall_contacts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Contact points (x, y) on the tunnel wall and the wall's force (fx, fy) on each disk."""

    def sector_statistics(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Mean and maximum pressure (kPa) of each sector over the interval just run, sampled
        inside the DEM run; None where the engine cannot sample (the caller then takes the
        end-of-interval loads for both)."""

    def sector_samples(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Every sample behind :meth:`sector_statistics`: times (s, from the leak's start) and
        the pressure (kPa) of each sector at each, one row per sample; None where the engine
        cannot sample."""

    def local_disks(self) -> tuple[np.ndarray, np.ndarray]:
        """IDs and (x, y) positions (m) of the disks this rank holds, as copies."""

    def rank_imbalance(self) -> float:
        """Most disks on one rank over the mean per rank (1 on one rank; a collective call)."""

    def bond_counts(self) -> dict[str, int]:
        """Counts as :func:`cavein.coupling.lammps.contacts.bond_counts` (zeros where the engine has no bonds)."""

    def drag_totals(self) -> tuple[float, float, int]:
        """Total seepage force (N/m) at the last step and the disks outside the flow grid."""

    def contacts(self) -> tuple[dict, np.ndarray, np.ndarray] | None:
        """Force chains (``i, j, fn, fs, bonded``), disk IDs and positions; None on ranks > 0."""

    def checkpoint(self, path) -> None:
        """Write a restart file the same engine can resume from."""

    def close(self) -> None:
        """End the instance."""


def open_engine(name: str, **arguments) -> Engine:
    """Start engine ``name`` (one of :data:`ENGINES`); ``arguments`` go to its ``start``."""
    if name == "lammps":
        return LammpsEngine.start(**arguments)
    if name == "liggghts":
        return LiggghtsEngine.start(**arguments)
    raise ValueError(f"engine = {name!r} is not known: must be one of {', '.join(ENGINES)}")
