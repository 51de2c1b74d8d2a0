"""Write 2D disk packings as LAMMPS data files (``atom_style sphere``, SI units)."""
from __future__ import annotations

import pathlib

import numpy as np

from cavein.coupling.output.atomic import atomic_path


def sphere_style_density(disk_density: float, diameter) -> np.ndarray:
    """The ``density`` column that gives a disk of unit thickness the mass rho * pi r^2 * 1 m.

    ``atom_style sphere`` turns the density of a data file into a sphere's mass; this is the
    value whose sphere mass equals the disk mass, as ``set ... density/disc`` would give.
    """
    # (pi d^2 / 4) / (pi d^3 / 6) = 1.5 / d, written so that it is one correctly rounded
    # division: numpy's ``d ** 3`` goes through a SIMD power whose last bit differs between
    # AVX-512 and AVX2 hosts, and a disk mass off by one ulp sends the bed on another path.
    diameter = np.asarray(diameter, dtype=float)
    return (1.5 * disk_density) / diameter


def write_disk_data(path: pathlib.Path, x, y, diameter, box: tuple[float, float, float, float],
                    density: float = 2700.0, atom_type=1, n_types: int = 1) -> pathlib.Path:
    """Write disks centred at ``(x, y)`` (m) with ``diameter`` (m) into a data file.

    The file is written to a temporary name and renamed, so a reader never sees half of it.

    Examples
    --------
    >>> import tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "two.data"
    >>> _ = write_disk_data(path, [0.1, 0.2], [0.1, 0.1], [0.01, 0.02], (0, 1, 0, 1))
    >>> path.read_text().splitlines()[2]
    '2 atoms'
    """
    x, y, diameter = (np.asarray(a, dtype=float) for a in (x, y, diameter))
    types = np.broadcast_to(np.asarray(atom_type, dtype=int), x.shape)
    rho = sphere_style_density(density, diameter)
    xlo, xhi, ylo, yhi = box
    lines = ["cavein disk packing", "", f"{x.size} atoms", f"{n_types} atom types", "",
             f"{xlo:.17g} {xhi:.17g} xlo xhi", f"{ylo:.17g} {yhi:.17g} ylo yhi", "-0.5 0.5 zlo zhi",
             "", "Atoms # sphere", ""]
    lines += [f"{k + 1} {t} {d:.17g} {r:.17g} {xi:.17g} {yi:.17g} 0.0"
              for k, (t, d, r, xi, yi) in enumerate(zip(types, diameter, rho, x, y))]
    path = pathlib.Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return path
