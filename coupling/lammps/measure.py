"""Measurements of a bed in a running LAMMPS instance (SI units)."""
from __future__ import annotations

import numpy as np
from lammps import LMP_STYLE_ATOM, LMP_TYPE_ARRAY
from mpi4py import MPI

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.lammps.plugin import DarcyDragFix

PROBE = "porosity_probe"


def bed_surface(lmp) -> float:
    """Elevation (m) of the bed surface: the 99th percentile of the disks' tops, over all ranks."""
    y = lmp.numpy.extract_atom("x")[: lmp.extract_global("nlocal"), 1]
    r = lmp.numpy.extract_atom("radius")[: lmp.extract_global("nlocal")]
    tops = _gather(lmp, y + r)
    return float(np.quantile(tops, 0.99))


def bed_porosity(lmp, library, config: StrataConfig, surface: float) -> float:
    """Area porosity of the bulk: cells of 5 d_max clear of the walls, the tunnel and the surface.

    Measured with the exact disk/cell overlap of ``fix darcy/drag`` on a probe grid, so the
    figure is the same quantity the flow coupling sees.
    """
    d_max = config.particles.d_max
    cell = 5 * d_max
    margin = 2 * d_max
    nx = int((config.domain.width - 2 * margin) / cell)
    ny = int((surface - 3 * d_max - margin) / cell)
    if nx < 2 or ny < 2:
        raise ValueError(f"bed too small to measure porosity on cells of 5 d_max = {cell:.4g} m")
    x0 = 0.5 * (config.domain.width - nx * cell)
    lmp.command(f"fix {PROBE} all darcy/drag {x0} {margin} {cell} {cell} {nx} {ny}")
    fraction = DarcyDragFix.attach(lmp, library, PROBE).solid_fraction()
    lmp.command(f"unfix {PROBE}")
    ring = config.tunnel_geometry
    xc = x0 + (np.arange(nx) + 0.5) * cell
    yc = margin + (np.arange(ny) + 0.5) * cell
    X, Y = np.meshgrid(xc, yc)
    # Cells whose square lies clear of the tunnel by a largest disk.
    clear = np.hypot(np.maximum(np.abs(X - ring.cx) - cell / 2, 0), np.maximum(np.abs(Y - ring.cy) - cell / 2, 0))
    keep = clear > ring.radius + d_max
    return float(1.0 - fraction[keep].mean())


def _gather(lmp, values: np.ndarray) -> np.ndarray:
    comm = MPI.COMM_WORLD
    if comm.size == 1:
        return values
    return np.concatenate(comm.allgather(values))


WALLS = ("box_sides", "box_floor", "tunnel_wall")


def wall_reaction(lmp, walls=WALLS) -> tuple[float, float]:
    """Total force (N/m) that the walls exert on the disks, over all ranks."""
    nlocal = lmp.extract_global("nlocal")
    total = np.zeros(2)
    for wall in walls:
        table = lmp.numpy.extract_fix(wall, LMP_STYLE_ATOM, LMP_TYPE_ARRAY)
        if table is not None:
            total += np.asarray(table)[:nlocal, 1:3].sum(axis=0)
    total = _gather(lmp, total[None, :]).sum(axis=0)
    return float(total[0]), float(total[1])


def bed_weight(lmp, gravity: float = 9.81) -> float:
    """Weight (N/m) of all disks, over all ranks."""
    mass = lmp.numpy.extract_atom("rmass")[: lmp.extract_global("nlocal")]
    return float(_gather(lmp, np.array([mass.sum()])).sum() * gravity)
