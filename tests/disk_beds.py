"""Small disk beds for plugin tests, written as LAMMPS data files (SI units)."""
from __future__ import annotations

import pathlib

import numpy as np

DENSITY = 2700.0  # kg/m^3


def write_disk_data(path: pathlib.Path, x, y, diameter, box: tuple[float, float, float, float]) -> pathlib.Path:
    """Write disks (atom_style sphere, 2D) into a data file; mass = density * pi r^2 * 1 m."""
    x, y, diameter = (np.asarray(a, dtype=float) for a in (x, y, diameter))
    xlo, xhi, ylo, yhi = box
    # atom_style sphere reads "density" as mass per volume of a sphere; pass the value
    # that gives the disc mass rho * pi r^2 * (1 m) instead.
    sphere_density = DENSITY * (np.pi * (diameter / 2) ** 2) / (np.pi / 6 * diameter ** 3)
    lines = ["cavein test bed", "", f"{x.size} atoms", "1 atom types", "",
             f"{xlo:.17g} {xhi:.17g} xlo xhi", f"{ylo:.17g} {yhi:.17g} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Atoms # sphere", ""]
    lines += [f"{k + 1} 1 {d:.17g} {rho:.17g} {xi:.17g} {yi:.17g} 0.0"
              for k, (d, rho, xi, yi) in enumerate(zip(diameter, sphere_density, x, y))]
    path.write_text("\n".join(lines) + "\n")
    return path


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
