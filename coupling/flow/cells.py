"""From the DEM's solid fraction per cell to the porosity the flow model uses.

The plugin's solid fraction is disk area over the whole cell area. Cells that the tunnel
wall cuts hold soil only in their open part, so their porosity is taken over that part;
cells with no open part carry no soil and are reported as NaN.
"""
from __future__ import annotations

import numpy as np

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.geometry.tunnel import TunnelGeometry


def open_fraction(grid: CellGrid, tunnel: TunnelGeometry, samples: int = 64) -> np.ndarray:
    """Share of each cell's area outside the tunnel, from ``samples`` x ``samples`` points per cell
    (accurate to about 1/samples in cut cells).

    Examples
    --------
    >>> grid = CellGrid(x0=0.0, y0=0.0, dx=1.0, dy=1.0, nx=2, ny=2)
    >>> f = open_fraction(grid, TunnelGeometry(cx=1.0, cy=1.0, radius=1.0))
    >>> bool(np.allclose(f, 1 - np.pi / 4, atol=5e-3))
    True
    """
    offsets = (np.arange(samples) + 0.5) / samples
    x_left = grid.x0 + np.arange(grid.nx) * grid.dx
    y_low = grid.y0 + np.arange(grid.ny) * grid.dy
    xs = (x_left[:, None] + offsets[None, :] * grid.dx).ravel()
    ys = (y_low[:, None] + offsets[None, :] * grid.dy).ravel()
    outside = ((xs[None, :] - tunnel.cx) ** 2 + (ys[:, None] - tunnel.cy) ** 2) >= tunnel.radius ** 2
    return outside.reshape(grid.ny, samples, grid.nx, samples).mean(axis=(1, 3))


def area_porosity(solid_fraction: np.ndarray, open_share: np.ndarray) -> np.ndarray:
    """2D porosity of the soil part of each cell; NaN where the cell has no soil part."""
    with np.errstate(divide="ignore", invalid="ignore"):
        solid = np.where(open_share > 0, solid_fraction / open_share, np.nan)
    return 1.0 - np.clip(solid, 0.0, 1.0)
