"""The ring's inputs from the strata at its extrados: pore pressure and bedding per sector."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.geometry.tunnel import TunnelGeometry
from cavein.coupling.leakage.extrados import annulus_solid_fraction, sector_bedding, sector_pore_pressure
from cavein.structural.angles import SECTOR_ANGLES

GAMMA_W = 9810.0
TUNNEL = TunnelGeometry(0.4, 0.2, 0.062)


def model_grid(cell: float):
    """The model test's 800 x 660 mm box on square cells, with its cell-centre coordinates."""
    grid = CellGrid.covering(0.0, 0.8, 0.0, 0.66, cell)
    xc = grid.x0 + (np.arange(grid.nx) + 0.5) * grid.dx
    yc = grid.y0 + (np.arange(grid.ny) + 0.5) * grid.dy
    return grid, *np.meshgrid(xc, yc)


@pytest.mark.parametrize("cell", [0.02, 0.01, 0.005])
def test_a_hydrostatic_field_gives_the_closed_form_sector_means(cell):
    # p = gamma_w (h - y) is linear, so bilinear interpolation is exact; the mean over a
    # sector of cos(theta) is cos(theta_k) sin(15 deg) / (15 deg in rad), up to the
    # sampling of POINTS midpoints.
    tunnel = TUNNEL
    grid, _, Y = model_grid(cell)
    table = 0.66
    pressure = GAMMA_W * (table - Y)
    got = sector_pore_pressure(grid, pressure, tunnel)
    half = math.radians(15.0)
    mean_cos = np.cos(np.radians(SECTOR_ANGLES)) * math.sin(half) / half
    expected = GAMMA_W * (table - tunnel.cy - tunnel.radius * mean_cos)
    np.testing.assert_allclose(got, expected, rtol=1e-4)
    assert got[0] < got[3] < got[6]          # crown < waist < invert


def test_a_drained_opening_shows_in_its_sectors_only():
    tunnel = TUNNEL
    grid, X, Y = model_grid(0.005)
    pressure = np.full(grid.shape, 5000.0)
    px, py = tunnel.point(285.0)
    pressure[np.hypot(X - px, Y - py) < 0.03] = 0.0
    got = sector_pore_pressure(grid, pressure, tunnel)
    assert got[9] < 2500 and got[10] < 2500           # 270 and 300 deg
    np.testing.assert_allclose(np.delete(got, [8, 9, 10, 11]), 5000.0)


def test_bedding_follows_the_soil_that_is_left():
    tunnel = TUNNEL
    grid, X, Y = model_grid(0.01)
    rest = np.full(grid.shape, 0.8)
    cave = rest.copy()
    cave[(Y > tunnel.cy + tunnel.radius - 0.005) & (np.abs(X - tunnel.cx) < 0.03)] = 0.0   # above the crown
    depth = 0.01
    factor = sector_bedding(annulus_solid_fraction(grid, cave, tunnel, depth),
                            annulus_solid_fraction(grid, rest, tunnel, depth))
    assert factor[0] < 0.2
    np.testing.assert_allclose(factor[3:10], 1.0)
    assert np.all((0 <= factor) & (factor <= 1))
