"""The drag laws of ``[coupling] drag_law`` and the nested pressure cells in a coupled run.

``paper``: ``F = V gamma_w i`` (equation 2 of the paper). ``total``: ``F = V gamma_w i / (1 - n)``,
so that the disks of a soil cell carry its whole seepage force ``gamma_w i`` per unit volume
(Darcy's law balances the pressure gradient on the water by the grains' drag: on the grains,
``(1 - n) gamma_w i`` from the pressure and ``n gamma_w i`` from the drag). The buoyancy is
``V gamma_w`` in both.
"""
from __future__ import annotations

import dataclasses
import pathlib

import numpy as np
import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.darcy_numpy import seepage_force, solid_fraction
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.leakage.flow import LOOSEST_SEEPAGE_POROSITY, flow_setup, seepage_factor
from cavein.coupling.leakage.run import run_leakage
from cavein.coupling.output import list_snapshots, read_snapshot, read_time_series

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_total_law_puts_the_whole_seepage_force_of_a_cell_on_its_disks():
    # A square lattice of disks filling one 20 mm cell; a uniform hydraulic gradient.
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.02, dy=0.02, nx=3, ny=3)
    r, pitch = 0.0018, 0.004
    centres = np.arange(0.02 + pitch / 2, 0.04, pitch)
    x, y = (v.ravel() for v in np.meshgrid(centres, centres))
    n = 1.0 - solid_fraction(grid, x, y, np.full(x.size, r))[1, 1]
    ix, iy = 0.8, -1.7
    xc, yc = grid.centres()
    pressure = GAMMA_W * (1.0 - ix * xc - iy * yc - yc)
    factor = np.full(grid.shape, 1.0 / (1.0 - n))
    fx, fy = seepage_force(grid, pressure, x, y, np.full(x.size, r), factor=factor, gamma_w=GAMMA_W)
    buoyancy = GAMMA_W * np.pi * r * r * x.size
    assert fx.sum() == pytest.approx(GAMMA_W * ix * grid.cell_area, rel=1e-12)
    assert fy.sum() - buoyancy == pytest.approx(GAMMA_W * iy * grid.cell_area, rel=1e-12)
    paper_x, _ = seepage_force(grid, pressure, x, y, np.full(x.size, r))
    assert paper_x.sum() == pytest.approx((1.0 - n) * GAMMA_W * ix * grid.cell_area, rel=1e-12)


def test_seepage_factor_per_pressure_cell():
    config = load_run_config(EXAMPLES / "tiny.toml")
    config = dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, pressure_cell=0.005))
    setup = flow_setup(config, 0.2)
    porosity = np.full(setup.porosity_grid.shape, 0.2)
    porosity[0, 0], porosity[0, 1] = np.nan, 0.99
    assert seepage_factor(setup, porosity, "paper") is None
    factor = seepage_factor(setup, porosity, "total")
    assert factor.shape == setup.grid.shape
    assert np.all(factor[:2, :2] == 1.0)                                   # no soil: no factor
    assert np.all(factor[:2, 2:4] == pytest.approx(1 / (1 - LOOSEST_SEEPAGE_POROSITY)))
    assert np.all(factor[2:, :] == pytest.approx(1.25))


def test_bad_drag_law_names_the_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[coupling]\ndrag_law = "stokes"\n')
    with pytest.raises(ValueError, match=r"coupling\.drag_law = 'stokes'.*'paper' or 'total'"):
        load_run_config(path)


def test_coupled_run_on_nested_pressure_cells_with_the_total_law(bed_cache, tmp_path):
    """Two intervals of the tiny case on 5 mm pressure cells in 10 mm porosity cells: the
    porosity record stays on the porosity cells, the drag fix covers every disk, and the
    total law raises the seepage force over the paper's (same bed, same first interval)."""
    tiny = load_run_config(EXAMPLES / "tiny.toml")
    drags = {}
    for law in ("paper", "total"):
        config = dataclasses.replace(tiny, coupling=dataclasses.replace(
            tiny.coupling, duration=0.02, pressure_cell=0.005, drag_law=law, snapshot_every=1))
        out = tmp_path / law
        run_leakage(config, out, cache=bed_cache, progress=False)
        series = read_time_series(out / "series.h5")
        assert series.rows == 3 and np.all(series["atoms_outside_grid"] == 0)
        snapshot = read_snapshot(list_snapshots(out / "snapshots")[-1][1])
        setup = flow_setup(config, 0.2)
        assert snapshot.fields["porosity"].shape == setup.porosity_grid.shape
        # Heads are averaged onto the porosity cells; a cell wholly outside the ring has one.
        assert np.all(np.isfinite(snapshot.fields["head_m"][setup.open_share == 1]))
        drags[law] = series["drag_x_N_per_m"][1]
    # At the opening (left waist) the seepage pulls the soil towards +x.
    assert 0 < drags["paper"] < drags["total"]
