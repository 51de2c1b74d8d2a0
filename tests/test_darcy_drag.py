"""fix darcy/drag through real LAMMPS runs, against closed-form results."""
from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np
import pytest

from cavein.coupling.lammps.plugin import DarcyDragFix, plugin_path
from ranks import results_on_1_and_2_ranks
from disk_beds import DECK_HEAD, random_bed, write_disk_data

GAMMA_W = 9810.0  # N/m^3
HERE = pathlib.Path(__file__).parent


def single_disk(lmp, x, y, diameter, grid="0 0 0.1 0.1 10 10", extra=""):
    lmp.commands_string(DECK_HEAD + f"""
region box block 0 1 0 1 -0.5 0.5
create_box 1 box
create_atoms 1 single {x} {y} 0
set atom 1 diameter {diameter} density/disc 2700
fix water all darcy/drag {grid} {extra}
""")


def test_uniform_gradient_gives_seepage_drag_v_gamma_i(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    diameter, gradient = 0.004, 0.37
    single_disk(lmp, 0.4321, 0.5678, diameter)
    fix = DarcyDragFix.attach(lmp, library, "water")
    # Total head falling along +x with gradient i: p = gamma_w (h0 - i x - y).
    x, y = fix.grid.centres()
    fix.set_pressure(GAMMA_W * (2.0 - gradient * x - y))
    lmp.command("run 0")
    volume = np.pi * (diameter / 2) ** 2 * 1.0
    fx, fy = fix.total_drag()
    assert fx == pytest.approx(volume * GAMMA_W * gradient, rel=1e-12)
    # The vertical part is buoyancy: the same total pore pressure carries it.
    assert fy == pytest.approx(volume * GAMMA_W, rel=1e-12)
    force = lmp.numpy.extract_atom("f")[0]
    assert force[0] == pytest.approx(fx, rel=1e-12)


def test_seepage_factor_scales_the_seepage_and_keeps_the_buoyancy(lmp_with_plugin):
    """F = V [f gamma_w i + gamma_w y^]: with the total drag law (f = 1/(1-n)) the disks of a
    cell carry the whole seepage force of its soil; the buoyancy stays V gamma_w. A square
    between four cell centres takes their mean factor, as the numpy engine does."""
    from cavein.coupling.engines.darcy_numpy import seepage_force
    lmp, library = lmp_with_plugin
    diameter, ix, iy = 0.004, 0.37, -0.21
    single_disk(lmp, 0.4321, 0.5678, diameter)
    fix = DarcyDragFix.attach(lmp, library, "water")
    x, y = fix.grid.centres()
    pressure = GAMMA_W * (2.0 - ix * x - iy * y - y)
    fix.set_pressure(pressure)
    factor = np.full(fix.grid.shape, 1.25)
    fix.set_seepage_factor(factor, GAMMA_W)
    lmp.command("run 0")
    volume = np.pi * (diameter / 2) ** 2
    fx, fy = fix.total_drag()
    assert fx == pytest.approx(1.25 * volume * GAMMA_W * ix, rel=1e-12)
    assert fy == pytest.approx(volume * GAMMA_W * (1.25 * iy + 1.0), rel=1e-12)
    # A factor that varies cell to cell: the plugin and the numpy engine agree.
    factor = 1.0 + np.random.default_rng(5).random(fix.grid.shape)
    fix.set_seepage_factor(factor, GAMMA_W)
    lmp.command("run 0")
    expected = seepage_force(fix.grid, pressure, [0.4321], [0.5678], [diameter / 2], factor=factor, gamma_w=GAMMA_W)
    np.testing.assert_allclose(fix.total_drag(), np.ravel(expected), rtol=1e-12)
    with pytest.raises(ValueError, match="seepage factor"):
        fix.set_seepage_factor(np.zeros(fix.grid.shape), GAMMA_W)


def test_gradient_exact_in_outer_half_cells_and_with_thickness(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    # Inside the first half cell the interpolation extrapolates: still exact for linear p.
    single_disk(lmp, 0.01, 0.99, 0.002, extra="thickness 0.024")
    fix = DarcyDragFix.attach(lmp, library, "water")
    x, y = fix.grid.centres()
    fix.set_pressure(500.0 * x - 800.0 * y + 3.0)
    lmp.command("run 0")
    volume = np.pi * 0.001 ** 2 * 0.024
    assert fix.thickness == 0.024
    np.testing.assert_allclose(fix.total_drag(), (-500.0 * volume, 800.0 * volume), rtol=1e-12)


def test_hydrostatic_keyword_gives_buoyancy_rho_w_g_v(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    diameter = 0.0025
    single_disk(lmp, 0.55, 0.33, diameter, extra=f"hydrostatic {GAMMA_W} 2.0")
    fix = DarcyDragFix.attach(lmp, library, "water")
    lmp.command("run 0")
    volume = np.pi * (diameter / 2) ** 2
    fx, fy = fix.total_drag()
    assert abs(fx) < 1e-15
    assert fy == pytest.approx(1000.0 * 9.81 * volume, rel=1e-12)


def test_atoms_outside_grid_are_counted_and_get_no_force(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    lmp.commands_string(DECK_HEAD + """
region box block 0 1 0 1 -0.5 0.5
create_box 1 box
create_atoms 1 single 0.25 0.25 0
create_atoms 1 single 0.75 0.75 0
create_atoms 1 single 0.95 0.10 0
set group all diameter 0.002 density/disc 2700
fix water all darcy/drag 0 0 0.1 0.1 6 6 hydrostatic 9810 2.0
""")
    fix = DarcyDragFix.attach(lmp, library, "water")
    lmp.command("run 0")
    assert fix.atoms_outside() == 2
    forces = lmp.numpy.extract_atom("f")[:3]
    ids = lmp.numpy.extract_atom("id")[:3]
    inside = forces[ids == 1][0]
    assert inside[1] > 0
    np.testing.assert_array_equal(forces[ids != 1], 0.0)


def test_square_lattice_solid_fraction_is_analytic(lmp_with_plugin, tmp_path):
    lmp, library = lmp_with_plugin
    # Disks on a square lattice of pitch a = cell/4 whose rows and columns lie on the cell
    # faces: the disks are cut by faces and corners, yet every cell holds 16 disk areas.
    cell, pitch, radius = 0.1, 0.025, 0.011
    nodes = np.arange(0, 1.0 + 1e-9, pitch)
    x, y = (a.ravel() for a in np.meshgrid(nodes, nodes))
    write_disk_data(tmp_path / "lattice.data", x, y, np.full(x.size, 2 * radius),
                    (-0.05, 1.05, -0.05, 1.05))
    lmp.commands_string(DECK_HEAD + f"""
read_data {tmp_path / 'lattice.data'}
fix water all darcy/drag 0 0 {cell} {cell} 10 10
""")
    fraction = DarcyDragFix.attach(lmp, library, "water").solid_fraction()
    expected = np.pi * radius ** 2 / pitch ** 2
    np.testing.assert_allclose(fraction, expected, rtol=1e-10)


def test_solid_fraction_conserves_disk_area(lmp_with_plugin, tmp_path):
    lmp, library = lmp_with_plugin
    box = (0.0, 0.8, 0.0, 0.66)
    x, y, d = random_bed(3000, (0.01, 0.79, 0.01, 0.65), 0.001, 0.0025)
    write_disk_data(tmp_path / "bed.data", x, y, d, box)
    lmp.commands_string(DECK_HEAD + f"""
read_data {tmp_path / 'bed.data'}
fix water all darcy/drag 0 0 0.02 0.02 40 33
""")
    fraction = DarcyDragFix.attach(lmp, library, "water").solid_fraction()
    assert fraction.shape == (33, 40)
    assert fraction.sum() * 0.02 ** 2 == pytest.approx(np.sum(np.pi * (d / 2) ** 2), rel=1e-12)


def test_restart_keeps_the_pressure_grid(lmp_with_plugin, tmp_path):
    lmp, library = lmp_with_plugin
    single_disk(lmp, 0.5, 0.5, 0.002)
    fix = DarcyDragFix.attach(lmp, library, "water")
    x, y = fix.grid.centres()
    fix.set_pressure(1234.0 * x + 0.0 * y)
    lmp.command("run 0")
    before = fix.total_drag()
    lmp.commands_string(f"write_restart {tmp_path / 'state.restart'}\nclear")
    lmp.commands_string(f"""
read_restart {tmp_path / 'state.restart'}
fix water all darcy/drag 0 0 0.1 0.1 10 10
compute_modify thermo_temp extra/dof 0
run 0
""")
    after = DarcyDragFix.attach(lmp, library, "water").total_drag()
    np.testing.assert_allclose(after, before, rtol=1e-14)
    assert before[0] == pytest.approx(-1234.0 * np.pi * 0.001 ** 2, rel=1e-12)


@pytest.mark.parametrize("grid, keyword", [
    ("0 0 -0.1 0.1 10 10", "dx"),
    ("0 0 0.1 0 10 10", "dy"),
    ("0 0 0.1 0.1 1 10", "nx"),
    ("0 0 0.1 0.1 10 ten", "ny"),
    ("zero 0 0.1 0.1 10 10", "xlo"),
    ("0 0 0.1 0.1 10 10 thickness -1", "thickness"),
    ("0 0 0.1 0.1 10 10 colour red", "unknown keyword colour"),
    ("0 0 0.1 0.1", "expected fix ID group darcy/drag"),
])
def test_bad_fix_arguments_name_the_argument(lmp_with_plugin, grid, keyword):
    lmp, _ = lmp_with_plugin
    lmp.commands_string(DECK_HEAD + "region box block 0 1 0 1 -0.5 0.5\ncreate_box 1 box")
    with pytest.raises(Exception, match=keyword):
        lmp.command(f"fix water all darcy/drag {grid}")


def test_python_handover_checks_shape_and_values(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    single_disk(lmp, 0.5, 0.5, 0.002)
    fix = DarcyDragFix.attach(lmp, library, "water")
    with pytest.raises(ValueError, match=r"shape \(ny, nx\) = \(10, 10\)"):
        fix.set_pressure(np.zeros((10, 11)))
    with pytest.raises(ValueError, match="NaN"):
        fix.set_pressure(np.full((10, 10), np.nan))
    with pytest.raises(ValueError, match="no fix with ID 'wet'"):
        DarcyDragFix.attach(lmp, library, "wet")
    lmp.command("fix move all nve/sphere disc")
    with pytest.raises(ValueError, match="not of style darcy/drag"):
        DarcyDragFix.attach(lmp, library, "move")


def test_plain_lammps_deck_loads_the_plugin(tmp_path):
    """A deck run by the wheel's own `lmp`, with `plugin load` and no cavein driver."""
    lmp_exe = pathlib.Path(sys.executable).parent / "lmp"
    deck = tmp_path / "in.buoyancy"
    deck.write_text(DECK_HEAD + f"""
plugin load {plugin_path()}
region box block 0 1 0 1 -0.5 0.5
create_box 1 box
create_atoms 1 single 0.5 0.5 0
set atom 1 diameter 0.002 density/disc 2700
fix water all darcy/drag 0 0 0.1 0.1 10 10 hydrostatic 9810 2.0
thermo_style custom step f_water[1] f_water[2] f_water[3]
thermo_modify format float %.15g
run 0
""")
    result = subprocess.run([str(lmp_exe), "-in", str(deck), "-log", "none"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()
    row = lines[lines.index(next(l for l in lines if l.split()[:1] == ["Step"])) + 1].split()
    assert float(row[2]) == pytest.approx(1000 * 9.81 * np.pi * 0.001 ** 2, rel=1e-12)
    assert float(row[3]) == 0.0


@pytest.mark.mpi
def test_two_ranks_give_the_same_drag_and_solid_fraction_as_one(tmp_path):
    results = results_on_1_and_2_ranks(HERE / "mpi_drag_check.py", tmp_path)
    assert results[2]["ranks"] == 2
    assert results[2]["atoms_per_rank_min"] > 0, "the second rank owned no atoms: not a parallel test"
    np.testing.assert_allclose(results[2]["drag"], results[1]["drag"], rtol=1e-10)
    np.testing.assert_allclose(results[2]["solid_fraction"], results[1]["solid_fraction"],
                               rtol=1e-10, atol=1e-14)
    assert results[1]["outside"] == results[2]["outside"] > 0
