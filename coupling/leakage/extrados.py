"""What the ring feels of the strata at its extrados, sector by sector: pore pressure and bedding.

The ring model takes, at each key moment, three things per 30 deg sector: the effective earth
pressure (the DEM's contact loads), the pore-water pressure on the extrados, and whether the
soil behind the lining is still there to bed it. The last two come from the cell fields of the
coupled run:

- the pore pressure is the field the drag fix interpolates (bilinear between cell centres),
  sampled on the ring at ``POINTS`` angles per sector and averaged;
- the bedding of a sector is the solid fraction of the annulus ``R < r < R + depth`` behind
  it, relative to the same annulus in the bed at rest, clipped to [0, 1]: 1 where the soil is
  as it was, 0 where it has gone (the cave, the drained pocket of the opening).

Lengths in m, pressures in Pa.
"""
from __future__ import annotations

import numpy as np

from cavein.structural.angles import SECTOR_ANGLES, SECTOR_DEG

POINTS = 7
"""Sample points per sector, spread evenly over its 30 deg."""


def sector_sample_angles(points: int = POINTS) -> np.ndarray:
    """Angles (deg from the crown, clockwise), shape (12, points), at the middles of equal
    sub-arcs of each sector.

    >>> a = sector_sample_angles(3)
    >>> a.shape, [round(float(v), 1) for v in a[0]]
    ((12, 3), [-10.0, 0.0, 10.0])
    """
    offsets = (np.arange(points) + 0.5) / points * SECTOR_DEG - SECTOR_DEG / 2
    return SECTOR_ANGLES[:, None] + offsets[None, :]


def bilinear(grid, values: np.ndarray, x, y) -> np.ndarray:
    """Cell-centred ``values`` (shape ``grid.shape``) interpolated bilinearly at ``(x, y)``;
    points beyond the outermost centres take the nearest edge value.

    >>> from cavein.coupling.geometry.grid import CellGrid
    >>> grid = CellGrid(0.0, 0.0, 1.0, 1.0, 3, 2)
    >>> field = np.array([[0.0, 1.0, 2.0], [10.0, 11.0, 12.0]])   # 10 y + x at the centres
    >>> float(bilinear(grid, field, 1.25, 1.0))
    5.75
    """
    fx = np.clip((np.asarray(x, dtype=float) - grid.x0) / grid.dx - 0.5, 0.0, grid.nx - 1)
    fy = np.clip((np.asarray(y, dtype=float) - grid.y0) / grid.dy - 0.5, 0.0, grid.ny - 1)
    i0 = np.minimum(np.floor(fx).astype(int), max(grid.nx - 2, 0))
    j0 = np.minimum(np.floor(fy).astype(int), max(grid.ny - 2, 0))
    i1, j1 = np.minimum(i0 + 1, grid.nx - 1), np.minimum(j0 + 1, grid.ny - 1)
    tx, ty = fx - i0, fy - j0
    v = np.asarray(values, dtype=float)
    return ((1 - tx) * (1 - ty) * v[j0, i0] + tx * (1 - ty) * v[j0, i1]
            + (1 - tx) * ty * v[j1, i0] + tx * ty * v[j1, i1])


def sector_pore_pressure(grid, pressure: np.ndarray, tunnel, points: int = POINTS) -> np.ndarray:
    """Mean pore pressure (Pa) on the extrados of each of the 12 sectors.

    ``pressure`` is the cell-centred field the drag fix is given; ``tunnel`` has ``cx``,
    ``cy``, ``radius`` and ``point(angle_deg)``.
    """
    x, y = tunnel.point(sector_sample_angles(points))
    # The flow model has no suction: a value below zero is the solve's rounding next to the
    # drained opening (a fraction of a pascal), not a pull on the lining.
    return np.maximum(bilinear(grid, pressure, x, y).mean(axis=1), 0.0)


def annulus_solid_fraction(grid, solid: np.ndarray, tunnel, depth: float, points: int = POINTS,
                           rings: int = 3) -> np.ndarray:
    """Mean cell solid fraction behind each sector, over ``rings`` radii in (R, R + depth)."""
    angles = sector_sample_angles(points)
    theta = np.radians(angles)
    total = np.zeros(angles.shape[0])
    for k in range(rings):
        r = tunnel.radius + (k + 0.5) / rings * depth
        x, y = tunnel.cx + r * np.sin(theta), tunnel.cy + r * np.cos(theta)
        total += bilinear(grid, solid, x, y).mean(axis=1)
    return total / rings


def sector_bedding(solid_now: np.ndarray, solid_at_rest: np.ndarray) -> np.ndarray:
    """Bedding factor per sector: the annulus's solid fraction now over at rest, in [0, 1].

    >>> sector_bedding(np.array([0.8, 0.4, 0.0, 0.9]), np.array([0.8, 0.8, 0.8, 0.8]))
    array([1. , 0.5, 0. , 1. ])
    """
    rest = np.asarray(solid_at_rest, dtype=float)
    ratio = np.divide(np.asarray(solid_now, dtype=float), rest, out=np.zeros_like(rest), where=rest > 0)
    return np.clip(ratio, 0.0, 1.0)
