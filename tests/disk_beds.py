"""Small disk beds for plugin tests."""
from __future__ import annotations

import numpy as np

from cavein.coupling.lammps.data_files import write_disk_data  # noqa: F401  (re-exported for the tests)


def random_bed(n: int, box: tuple[float, float, float, float], d_min: float, d_max: float,
               seed: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres and diameters of ``n`` disks at random positions in the box (overlaps allowed)."""
    rng = np.random.default_rng(seed)
    xlo, xhi, ylo, yhi = box
    return (rng.uniform(xlo, xhi, n), rng.uniform(ylo, yhi, n), rng.uniform(d_min, d_max, n))


DECK_HEAD = """
units si
dimension 2
atom_style sphere
boundary f f p
atom_modify map array
comm_modify vel yes
"""
