"""The two things ``fix darcy/drag`` does in C++, done in numpy for engines without the plugin.

* :func:`solid_fraction`: the exact disk area inside every flow cell over the cell area
  (the disk/rectangle overlap in closed form, as ``plugin/disk_cell_overlap.cpp``).
* :func:`seepage_force`: ``F = -V grad(p)`` on every disk, ``V = pi r^2 t``, with ``grad(p)``
  the gradient of the bilinear interpolant of the cell-centred pressures (linear
  extrapolation in the outer half cells), the same field the plugin applies.

Lengths m, pressures Pa, forces N (per ``thickness`` m of tunnel; cavein uses 1 m).
"""
from __future__ import annotations

import numpy as np

from cavein.coupling.geometry.grid import CellGrid


def _chord_antiderivative(r, x):
    """Antiderivative of sqrt(r^2 - x^2) (x already clipped to [-r, r])."""
    s = np.sqrt(np.maximum(0.0, r * r - x * x))
    return 0.5 * (x * s + r * r * np.arcsin(np.clip(x / r, -1.0, 1.0)))


def _chord_area(r, a, b):
    """Integral of sqrt(r^2 - x^2) over [a, b] (zero where b <= a)."""
    a, b = np.clip(a, -r, r), np.clip(b, -r, r)
    return np.where(b > a, _chord_antiderivative(r, b) - _chord_antiderivative(r, a), 0.0)


def _corner_area(r, a, b):
    """Area of the disk of radius r at the origin inside the quadrant {x <= a, y <= b}."""
    xa = np.clip(a, -r, r)
    bb = np.clip(b, -r, r)
    # |x| < xb is where the disk's upper boundary lies above y = b.
    xb = np.sqrt(np.maximum(0.0, r * r - bb * bb))
    hi = np.minimum(xa, xb)
    cut = np.where(hi > -xb, bb * (hi + xb) + _chord_area(r, -xb, hi), 0.0)
    # Where the disk lies wholly below y = b (only when b > 0) the whole chord counts.
    below = 2.0 * (_chord_area(r, -r, np.minimum(xa, -xb)) + _chord_area(r, xb, xa))
    area = cut + np.where(bb > 0.0, below, 0.0)
    area = np.where(b >= r, 2.0 * _chord_area(r, -r, xa), area)
    return np.where((a <= -r) | (b <= -r), 0.0, area)


def disk_rectangle_overlap(r, x0, x1, y0, y1):
    """Area of the disk of radius ``r`` at the origin inside ``[x0, x1] x [y0, y1]`` (broadcasts).

    Examples
    --------
    >>> round(float(disk_rectangle_overlap(1.0, -2, 2, -2, 2)), 12) == round(np.pi, 12)
    True
    >>> round(float(disk_rectangle_overlap(1.0, 0, 2, 0, 2)), 12) == round(np.pi / 4, 12)
    True
    """
    r = np.asarray(r, dtype=float)
    area = _corner_area(r, x1, y1) - _corner_area(r, x0, y1) - _corner_area(r, x1, y0) + _corner_area(r, x0, y0)
    return np.maximum(0.0, area)


def solid_fraction(grid: CellGrid, x, y, radius) -> np.ndarray:
    """Disk area fraction of every cell, shaped ``(ny, nx)``.

    Every disk is split over the cells its bounding box touches; disks must be smaller
    than a cell (cavein's models are: cells of 10-20 mm, disks of a few mm), so a disk
    touches at most 2 x 2 cells.

    Examples
    --------
    >>> grid = CellGrid(x0=0.0, y0=0.0, dx=1.0, dy=1.0, nx=2, ny=2)
    >>> # A disk of radius 0.5 centred on the grid's middle corner: a quarter in each cell.
    >>> f = solid_fraction(grid, [1.0], [1.0], [0.5])
    >>> bool(np.allclose(f, np.pi * 0.25 / 4))
    True
    """
    x, y, r = (np.asarray(v, dtype=float).ravel() for v in (x, y, radius))
    if r.size and 2.0 * r.max() > min(grid.dx, grid.dy):
        raise ValueError(f"solid_fraction: disks up to {2 * r.max():.3g} m across are larger than a "
                         f"flow cell ({min(grid.dx, grid.dy):.3g} m): use larger cells")
    area = np.zeros(grid.nx * grid.ny)
    i0 = np.floor((x - r - grid.x0) / grid.dx).astype(int)
    j0 = np.floor((y - r - grid.y0) / grid.dy).astype(int)
    for di in (0, 1):
        for dj in (0, 1):
            i, j = i0 + di, j0 + dj
            inside = (i >= 0) & (i < grid.nx) & (j >= 0) & (j < grid.ny)
            cx0 = grid.x0 + i * grid.dx - x
            cy0 = grid.y0 + j * grid.dy - y
            share = disk_rectangle_overlap(r, cx0, cx0 + grid.dx, cy0, cy0 + grid.dy)
            np.add.at(area, (j * grid.nx + i)[inside], share[inside])
    return area.reshape(grid.shape) / grid.cell_area


def seepage_force(grid: CellGrid, pressure: np.ndarray, x, y, radius, thickness: float = 1.0,
                  factor: np.ndarray | None = None, gamma_w: float = 0.0):
    """Seepage force ``(fx, fy)`` (N) on every disk from the cell-centred ``pressure`` (Pa).

    Disks whose centre lies outside the grid get no force (as in the plugin). ``factor``
    (one per cell) scales the seepage part and keeps the buoyancy ``V gamma_w``, with the
    mean of the four cells around the disk, as the plugin's ``set_seepage_factor``.

    Examples
    --------
    >>> grid = CellGrid(x0=0.0, y0=0.0, dx=0.1, dy=0.1, nx=4, ny=4)
    >>> # Hydrostatic water (gamma_w = 9810 N/m^3) with its table at y = 0.4 m: buoyancy.
    >>> p = 9810.0 * (0.4 - grid.centres()[1])
    >>> fx, fy = seepage_force(grid, p, [0.17], [0.03], [0.01])
    >>> abs(float(fx[0])) < 1e-12, round(float(fy[0]) / (9810.0 * np.pi * 1e-4), 9)
    (True, 1.0)
    """
    p = grid.require_shape("pressure", pressure)
    x, y, r = (np.asarray(v, dtype=float).ravel() for v in (x, y, radius))
    sx = (x - grid.x0) / grid.dx - 0.5
    sy = (y - grid.y0) / grid.dy - 0.5
    inside = (sx >= -0.5) & (sx <= grid.nx - 0.5) & (sy >= -0.5) & (sy <= grid.ny - 0.5)
    i = np.clip(np.floor(sx).astype(int), 0, grid.nx - 2)
    j = np.clip(np.floor(sy).astype(int), 0, grid.ny - 2)
    tx, ty = sx - i, sy - j
    p00, p10 = p[j, i], p[j, i + 1]
    p01, p11 = p[j + 1, i], p[j + 1, i + 1]
    dpdx = ((p10 - p00) + ty * ((p11 - p01) - (p10 - p00))) / grid.dx
    dpdy = ((p01 - p00) + tx * ((p11 - p10) - (p01 - p00))) / grid.dy
    if factor is not None:
        f = grid.require_shape("factor", factor)
        f = 0.25 * (f[j, i] + f[j, i + 1] + f[j + 1, i] + f[j + 1, i + 1])
        dpdx, dpdy = f * dpdx, f * dpdy + (f - 1.0) * gamma_w
    volume = np.pi * r * r * thickness
    return np.where(inside, -volume * dpdx, 0.0), np.where(inside, -volume * dpdy, 0.0)
