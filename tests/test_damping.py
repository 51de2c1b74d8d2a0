"""Damping of the leakage stage (``[coupling] damping_mode``): each mode's law, measured.

A disk is released in the water of the empty box of the tiny preset, through the leakage
deck itself (``strata_leak.in``: gravity, ``fix darcy/drag`` with the hydrostatic pore
pressure, the mode's damping), and falls with the buoyant acceleration (1 - rho_w/rho_s) g,
times (1 - damping) under local damping. A disk thrown at the box floor and two disks thrown
at each other rebound with the mode's restitution: 1 without damping, sqrt((1 - a)/(1 + a))
under local damping a (the net force is damped by a while the disk approaches, raised by a
while it leaves), and for a dashpot of ratio beta the restitution of a linear spring-dashpot
whose pull is cut off (:func:`dashpot_restitution`).
"""
from __future__ import annotations

import dataclasses
import math
import pathlib

import numpy as np
import pytest

import cavein.coupling  # noqa: F401  (loads libmpi before lammps)
import lammps

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.lammps import leak_variables
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import load_plugin
from cavein.coupling.leakage.flow import flow_setup

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
G = 9.81
MODES = {"none": dict(damping_mode="none"),
         "local 0.3": dict(damping_mode="local", damping=0.3),
         "local 0.7": dict(damping_mode="local", damping=0.7),
         "viscous 0.2": dict(damping_mode="viscous", contact_damping=0.2)}


def tiny_with(**coupling_keys):
    """The tiny preset with these ``[coupling]`` settings."""
    config = load_run_config(EXAMPLES / "tiny.toml")
    return dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, **coupling_keys))


def leak_deck(config, tmp_path: pathlib.Path, x, y, diameter):
    """A LAMMPS instance running ``strata_leak.in`` on the given disks in ``config``'s box."""
    box = config.strata.domain
    data = write_disk_data(tmp_path / "disks.data", x, y, diameter, (0.0, box.width, 0.0, box.height),
                           density=config.strata.particles.density)
    (tmp_path / "dumps").mkdir(exist_ok=True)
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    load_plugin(lmp)
    variables = leak_variables(config, flow_setup(config, 0.2), tmp_path)
    variables.update(bed=data, bed_format="data", fresh="yes")
    run_deck(lmp, "strata_leak.in", variables)
    return lmp


def local_factor(config) -> float:
    return 1.0 - config.leakage_damping


def dashpot_restitution(beta: float) -> float:
    """Restitution of a linear spring-dashpot of damping ratio ``beta`` whose total force is
    cut off at zero (no pull): the contact ends when k x + c x' = 0, at the phase
    pi - atan2(2 beta s, 1 - 2 beta^2) of the damped oscillation (s = sqrt(1 - beta^2)),
    where the speed is exactly exp(-beta phase / s) times the impact's."""
    s = math.sqrt(1.0 - beta * beta)
    return math.exp(-beta / s * (math.pi - math.atan2(2.0 * beta * s, 1.0 - 2.0 * beta * beta)))


def expected_restitution(config) -> float:
    if config.coupling.damping_mode == "viscous":
        return dashpot_restitution(config.contact_damping)
    a = config.leakage_damping
    return math.sqrt((1.0 - a) / (1.0 + a))


def test_dashpot_restitution_has_its_limits():
    assert dashpot_restitution(1e-9) == pytest.approx(1.0)
    # Without the cut-off the restitution is exp(-pi beta / s); the cut ends the contact early.
    beta = 0.2
    assert math.exp(-math.pi * beta / math.sqrt(1 - beta ** 2)) < dashpot_restitution(beta) < 0.6


@pytest.mark.parametrize("mode", list(MODES))
def test_disk_released_in_water_falls_with_the_modes_buoyant_acceleration(tmp_path, mode):
    config = tiny_with(**MODES[mode])
    lmp = leak_deck(config, tmp_path, [0.02], [0.10], [config.strata.particles.d_max])
    try:
        steps = int(round(0.05 / config.timestep))
        lmp.command(f"run {steps}")
        t = steps * config.timestep
        vy = float(lmp.numpy.extract_atom("v")[0, 1])
        y = float(lmp.numpy.extract_atom("x")[0, 1])
    finally:
        lmp.close()
    rho_w = GAMMA_W / G
    buoyant = (1.0 - rho_w / config.strata.particles.density) * G * local_factor(config)
    # The disk stays well away from the tunnel and the floor (it falls some 8 mm).
    assert y > 0.085
    # Local damping leaves the first step undamped (the disk starts at rest: no sign yet),
    # the only departure from the law: measured within 1e-4 of it.
    assert -vy == pytest.approx(buoyant * t, rel=1e-3), (mode, -vy / (buoyant * t))
    assert 0.1 - y == pytest.approx(0.5 * buoyant * t * t, rel=1e-3)


def _without_body_forces(lmp, config):
    """Gravity and the pore water off: the rebound is the contact law's (and the damping's) alone.
    The deck's fix darcy/drag does gravity, drag and local damping in one pass: it is
    replaced by one over a dry grid that keeps the local damping."""
    lmp.command("thermo_style custom step")   # the deck's thermo names the water fix
    lmp.command("unfix water")
    a = config.leakage_damping
    if a > 0.0:
        lmp.command(f"fix water all darcy/drag 0 0 1 1 2 2 local_damping {a!r} {a!r}")


@pytest.mark.parametrize("mode", list(MODES))
def test_disk_thrown_at_the_floor_rebounds_with_the_modes_restitution(tmp_path, mode):
    config = tiny_with(**MODES[mode])
    d = config.strata.particles.d_max
    lmp = leak_deck(config, tmp_path, [0.02], [0.5 * d + 2e-4], [d])
    try:
        _without_body_forces(lmp, config)
        lmp.command("velocity all set 0.0 -1.0 0.0")
        lmp.command(f"run {int(round(1e-3 / config.timestep))}")
        vy = float(lmp.numpy.extract_atom("v")[0, 1])
    finally:
        lmp.close()
    # The timestep (a fifth of sqrt(m_min/k)) resolves the contact to some 0.5 %.
    assert vy == pytest.approx(expected_restitution(config), rel=0.01), mode


@pytest.mark.parametrize("mode", list(MODES))
def test_two_disks_thrown_at_each_other_rebound_with_the_modes_restitution(tmp_path, mode):
    config = tiny_with(**MODES[mode])
    # Two of the largest disks (18 steps per contact): with a 5 and a 3 mm disk a contact
    # lasts 13 steps, its compression under local damping 0.7 four, and the step at which
    # the damping turns sign is a large share of it (measured: 0.49 against 0.42).
    da = db = config.strata.particles.d_max
    xa, xb = 0.02, 0.02 + 0.5 * (da + db) + 2e-4
    lmp = leak_deck(config, tmp_path, [xa, xb], [0.1, 0.1], [da, db])
    try:
        _without_body_forces(lmp, config)
        # Zero total momentum: both disks turn round together, so local damping acts on
        # both alike (it opposes each disk's own velocity).
        ma, mb = da ** 2, db ** 2
        ids = lmp.numpy.extract_atom("id")
        first = 1 if lmp.numpy.extract_atom("x")[ids == 1][0][0] < 0.5 * (xa + xb) else 2
        lmp.command("velocity all set 0 0 0")
        lmp.command(f"group a id {first}")
        lmp.command(f"group b id {3 - first}")
        lmp.command(f"velocity a set {mb / (ma + mb)!r} 0 0")
        lmp.command(f"velocity b set {-ma / (ma + mb)!r} 0 0")
        lmp.command(f"run {int(round(1e-3 / config.timestep))}")
        v = lmp.numpy.extract_atom("v")
        ids = lmp.numpy.extract_atom("id")
        separation = float(v[ids == 3 - first][0][0] - v[ids == first][0][0])
    finally:
        lmp.close()
    assert separation == pytest.approx(expected_restitution(config), rel=0.01), mode


@pytest.mark.parametrize("text, key", [
    ('damping_mode = "stokes"', "coupling.damping_mode"),
    ('damping_mode = "viscous"', "coupling.contact_damping"),          # no dashpot given
    ('damping_mode = "viscous"\ncontact_damping = 1.0', "coupling.contact_damping"),
    ('damping_mode = "viscous"\ncontact_damping = 0.0', "coupling.contact_damping"),
    ('damping_mode = "viscous"\ncontact_damping = 0.3\ndamping = 0.3', "coupling.damping"),
    ('damping_mode = "none"\ndamping = 0.3', "coupling.damping"),
    ('contact_damping = 0.3', "coupling.contact_damping"),             # local mode has no dashpot
    ('damping_mode = "viscous"\ncontact_damping = 0.3\nengine = "liggghts"', "coupling.damping_mode"),
])
def test_bad_damping_keys_name_the_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text((EXAMPLES / "tiny.toml").read_text().replace("[coupling]\n", f"[coupling]\n{text}\n"))
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        load_run_config(path)


def test_default_mode_is_todays_local_damping_and_no_dashpot(tmp_path):
    """Left out, damping_mode is "local" with the bed's coefficient: the shipped regression
    case keeps its meaning (the decks' dashpot defaults are today's zero coefficients)."""
    config = load_run_config(EXAMPLES / "tiny.toml")
    variables = leak_variables(config, flow_setup(config, 0.2), tmp_path)
    assert config.coupling.damping_mode == "local"
    assert variables["damping"] == config.strata.contacts.damping == 0.2
    assert not {"contact_damping", "wall_dashpot", "wall_damping"} & set(variables)
    viscous = tiny_with(damping_mode="viscous", contact_damping=0.5)
    variables = leak_variables(viscous, flow_setup(viscous, 0.2), tmp_path)
    assert variables["damping"] == 0.0 and variables["contact_damping"] == 0.5
    assert float(variables["wall_dashpot"]) == pytest.approx(math.exp(-math.pi * 0.5 / math.sqrt(0.75)))
    # The bed is the same whatever the leakage's damping: the mode is a leakage setting.
    assert viscous.strata.bed_key() == config.strata.bed_key()


def bed_drift(config, out: pathlib.Path, cache: pathlib.Path, duration: float = 0.1) -> tuple[float, float]:
    """RMS displacement and mean vertical displacement (m) of the disks of ``config``'s bed
    at rest over ``duration`` of the leakage stage with the opening kept closed."""
    import regression_case as case
    from cavein.coupling.leakage.run import run_leakage

    strata = dataclasses.replace(config.strata, opening=dataclasses.replace(config.strata.opening,
                                                                            open_time=10 * duration))
    settings = dataclasses.replace(config.coupling, duration=duration,
                                   snapshot_every=int(round(duration / config.coupling.interval)))
    run_leakage(dataclasses.replace(config, strata=strata, coupling=settings), out, cache=cache, progress=False)
    dumps = case.dumps_by_step(out)
    ids0, x0 = case.read_positions(dumps[0])
    ids1, x1 = case.read_positions(dumps[-1])
    assert np.array_equal(ids0, ids1)      # nothing entered the closed tunnel
    moved = x1 - x0
    return float(np.sqrt(np.mean(np.sum(moved ** 2, axis=1)))), float(moved[:, 1].mean())


def test_shipped_bed_stays_at_rest_under_the_regression_cases_local_damping(tmp_path):
    """The regression case (2 N bonds, local damping 0.2) over 0.1 s, opening closed: the disks
    move 0.015 d_min rms (measured; a few disks below the invert move up to a third of d_min)
    and the bed settles 0.0004 d_min. Without local damping the same bed does not stay: a
    cascade of bond breaks (see the README, "Damping of the leakage stage")."""
    import regression_case as case

    config = case.case_config()
    assert config.coupling.damping_mode == "local"
    case.install_bed(tmp_path / "beds", config)
    rms, settled = bed_drift(config, tmp_path / "run", tmp_path / "beds")
    d_min = config.strata.particles.d_min
    assert rms < 0.05 * d_min, rms / d_min
    assert abs(settled) < 0.01 * d_min, settled / d_min


@pytest.mark.long
@pytest.mark.parametrize("mode", ["local 0.3", "none", "viscous 0.2"])
def test_quick_presets_bed_stays_at_rest_in_every_mode(tmp_path, bed_cache, mode):
    """The quick preset's bed (14 N bonds) over 0.1 s, opening closed: 0.004 d_min rms in each
    mode (measured; one loose disk moves 0.18 d_min), no settlement."""
    config = load_run_config(EXAMPLES / "quick.toml")
    keys = {"damping": None, "contact_damping": None, **MODES[mode]}
    config = dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, **keys))
    rms, settled = bed_drift(config, tmp_path / "run", bed_cache)
    d_min = config.strata.particles.d_min
    assert rms < 0.05 * d_min, rms / d_min
    assert abs(settled) < 0.01 * d_min, settled / d_min
