"""The face of the opening feels the seepage: the drained wall and the pressure cells.

The model test's geometry (800 x 660 mm, the 124 mm tunnel 400 mm deep, the 50 mm opening at
285 degrees) in a uniform soil B at the bed's porosity. The seepage force on the face is
that of the soil within 12.5 mm of the opening's wall (2.5 to 5 smallest disks): the
integral over that zone of ``gamma_w i`` (the field the drag fix applies, less buoyancy),
inwards, per metre of tunnel. Measured with ``/work`` scripts on 2026-12-17 (N/m; inflow
1e-5 m^3/s/m):

=============  ============  ============  ======================  ============
pressure cell  face, before  inflow before  face, wall drained     inflow
=============  ============  ============  ======================  ============
20 mm          13.9          8.33          55.5                    6.97
10 mm          33.8          7.89          53.7                    7.31
5 mm           44.6          7.68          51.1                    7.50
2.5 mm         46.3          7.71          50.8                    7.59
1.25 mm        --            --            51.3                    7.57
0.625 mm       --            --            --                      7.62
=============  ============  ============  ======================  ============

"Before": p = 0 held at the centres of the opening's soil cells, on a single grid.
"""
import dataclasses
import pathlib

import numpy as np
import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.darcy_numpy import seepage_force
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.leakage.flow import cell_fields, flow_setup, solve_flow

MODEL_TEST = pathlib.Path(__file__).resolve().parents[1] / "examples" / "model_test.toml"
FACE_DEPTH = 0.0125


def _config(pressure_cell_mm: float, **settings):
    config = load_run_config(MODEL_TEST)
    coupling = dataclasses.replace(config.coupling, cell=0.02, pressure_cell=pressure_cell_mm * 1e-3, **settings)
    return dataclasses.replace(config, coupling=coupling)


def _solve(pressure_cell_mm: float):
    config = _config(pressure_cell_mm)
    setup = flow_setup(config, 0.2)
    # A uniform bed at its own porosity: each porosity cell's soil part is 80 % disks.
    solid = 0.8 * np.repeat(np.repeat(setup.open_share, setup.refine, 0), setup.refine, 1)
    _, conductivity = cell_fields(setup, solid)
    field, pressure = solve_flow(setup, conductivity, True, "direct")
    return config, setup, field, pressure


def face_force(config, setup, pressure, samples: int = 400) -> float:
    """Inward seepage force (N/m) on the soil within FACE_DEPTH of the opening's wall."""
    ring = config.strata.tunnel_geometry
    start, end = config.strata.opening_deg
    span = (end - start) % 360.0
    angle = np.radians(start + (np.arange(samples) + 0.5) / samples * span)
    radius = ring.radius + (np.arange(samples // 4) + 0.5) / (samples // 4) * FACE_DEPTH
    a, r = np.meshgrid(angle, radius)
    x, y = ring.cx + r * np.sin(a), ring.cy + r * np.cos(a)
    area = r * np.radians(span) / samples * FACE_DEPTH / (samples // 4)
    # A "disk" of unit area samples the field per unit volume; buoyancy is taken off.
    fx, fy = seepage_force(setup.grid, pressure, x.ravel(), y.ravel(), np.full(x.size, np.pi ** -0.5))
    inward = -(fx * np.sin(a).ravel() + (fy - GAMMA_W) * np.cos(a).ravel())
    return float(np.sum(inward * area.ravel()))


@pytest.fixture(scope="module")
def solutions():
    return {size: _solve(size) for size in (5.0, 2.5, 1.25)}


def test_face_force_on_5mm_pressure_cells_is_grid_converged(solutions):
    forces = {size: face_force(config, setup, p) for size, (config, setup, _, p) in solutions.items()}
    print("face seepage force (N/m):", forces)
    assert abs(forces[5.0] / forces[1.25] - 1) < 0.05
    assert abs(forces[2.5] / forces[1.25] - 1) < 0.05


def test_inflow_on_5mm_pressure_cells_is_within_2_percent_of_extrapolated(solutions):
    flow = {size: field.opening_flow_rate for size, (_, _, field, _) in solutions.items()}
    # First order: the flux density is singular at the two ends of the opening (a drained
    # wall meeting a sealed one), which limits the order of the total flux.
    extrapolated = 2 * flow[1.25] - flow[2.5]
    print("inflow (m^3/s/m):", flow, "extrapolated:", extrapolated)
    assert abs(flow[5.0] / extrapolated - 1) < 0.02
    assert all(abs(field.mass_balance_residual) < 1e-10 * field.opening_flow_rate
               for _, _, field, _ in solutions.values())


def test_paper_single_grid_stays_available():
    config, setup, field, pressure = _solve(20.0)
    assert setup.refine == 1 and setup.grid == setup.porosity_grid
    assert (setup.grid.nx, setup.grid.ny) == (40, 33)
    # On one 20 mm grid the face force is already within 10 % once the wall itself is drained.
    assert field.opening_flow_rate > 0 and face_force(config, setup, pressure) > 0


def test_pressure_cells_nest_in_porosity_cells():
    _, setup, _, _ = _solve(5.0)
    assert setup.refine == 4 and setup.grid.shape == (132, 160) and setup.porosity_grid.shape == (33, 40)
    field = np.arange(setup.grid.nx * setup.grid.ny, dtype=float).reshape(setup.grid.shape)
    coarse = setup.to_porosity_cells(field)
    assert coarse[0, 0] == field[:4, :4].mean()
    assert np.array_equal(setup.to_pressure_cells(coarse)[4:8, 4:8], np.full((4, 4), coarse[1, 1]))


@pytest.mark.parametrize("value, settings, message", [(4.0, dict(engine="liggghts"), "d_max"),
                                                      (3.0, {}, "whole fraction"), (30.0, {}, "at most"),
                                                      (-5.0, {}, "> 0 mm")])
def test_pressure_cell_is_checked(value, settings, message):
    with pytest.raises(ValueError, match=message) as error:
        _config(value, **settings)
    assert "coupling.pressure_cell_mm" in str(error.value)
