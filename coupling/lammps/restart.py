"""Read the disks of a LAMMPS binary restart (a bed, a checkpoint) into numpy, serially.

Per-atom fields come in the restart's own order, as LAMMPS names them (``x`` and ``v`` have
three columns); SI units.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import lammps
import numpy as np

from cavein.coupling.lammps.plugin import load_plugin


@dataclass(frozen=True)
class RestartDisks:
    """The step and timestep (s) a restart was written at, and the per-atom ``fields`` read."""

    step: int
    timestep: float
    fields: dict[str, np.ndarray]


def read_restart_disks(path: pathlib.Path | str, fields: tuple[str, ...]) -> RestartDisks:
    """The per-atom ``fields`` (``extract_atom`` names) of the restart at ``path``."""
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        lmp.command(f"read_restart {path}")
        n = lmp.extract_global("nlocal")
        return RestartDisks(step=int(lmp.extract_global("ntimestep")), timestep=float(lmp.extract_global("dt")),
                            fields={name: np.array(lmp.numpy.extract_atom(name)[:n]) for name in fields})
    finally:
        lmp.close()
