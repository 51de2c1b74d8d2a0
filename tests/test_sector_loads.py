"""fix sector/loads: interval means, maxima and samples of the sector pressures, sampled in LAMMPS."""
from __future__ import annotations

import math

import lammps
import numpy as np
import pytest

from cavein.coupling.geometry.tunnel import TunnelGeometry
from cavein.coupling.lammps.decks import deck_folder
from cavein.coupling.lammps.plugin import load_plugin, sector_samples
from cavein.coupling.lammps.wall import wall_contacts
from cavein.coupling.strata.sectors import sector_loads

RING = TunnelGeometry(0.08, 0.06, 0.02)
KN, DENSITY, RADIUS = 1e8, 2700.0, 2.5e-3
DT = 2.76e-6   # s: the tiny preset's timestep; this contact lasts pi sqrt(m/k) = 26 steps


def tunnel_deck(lmp, disks, every: int, window: int) -> None:
    """The decks' tunnel wall, gravity and fix sector/loads ``every`` ``window`` on disks
    of radius RADIUS at ``disks`` (x, y)."""
    for key, value in dict(cavein_inputs=deck_folder(), tunnel_cx=RING.cx, tunnel_cy=RING.cy,
                           tunnel_r=RING.radius, wall_kn=KN, wall_ks=KN, wall_friction=0.6).items():
        lmp.command(f'variable {key} string "{value}"')
    lmp.file(str(deck_folder() / "common" / "setup2d.in"))
    lmp.command("atom_style sphere")
    lmp.command("region box block 0 0.16 0 0.12 -0.5 0.5")
    lmp.command("create_box 1 box")
    for x, y in disks:
        lmp.command(f"create_atoms 1 single {x!r} {y!r} 0.0")
    lmp.command(f"set group all diameter {2 * RADIUS!r} density/disc {DENSITY!r}")
    lmp.file(str(deck_folder() / "common" / "tunnel_wall.in"))
    lmp.command("fix move all nve/sphere disc")
    lmp.command("fix weight all gravity 9.81 vector 0 -1 0")
    lmp.command("fix flat all enforce2d")
    lmp.command(f"fix loads all sector/loads {every} {window} tunnel_wall {RING.cx!r} {RING.cy!r} {RING.radius!r}")
    lmp.command(f"timestep {DT}")


def drop_on_the_crown(height: float, every: int, window: int, steps: int, fine: bool = False,
                      then_empty: bool = False):
    """A disk released ``height`` (m) above the crown (gap between disk and wall) onto the
    tunnel wall of the decks; returns fix sector/loads' vector after ``steps`` and, with
    ``fine``, the crown sector's pressure (Pa) at every step from the contacts themselves.
    With ``then_empty`` the disk is deleted after ``steps`` and one more window is run."""
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        for key, value in dict(cavein_inputs=deck_folder(), tunnel_cx=RING.cx, tunnel_cy=RING.cy,
                               tunnel_r=RING.radius, wall_kn=KN, wall_ks=KN, wall_friction=0.6).items():
            lmp.command(f'variable {key} string "{value}"')
        lmp.file(str(deck_folder() / "common" / "setup2d.in"))
        lmp.command("atom_style sphere")
        lmp.command("region box block 0 0.16 0 0.12 -0.5 0.5")
        lmp.command("create_box 1 box")
        y = RING.cy + RING.radius + RADIUS + height
        lmp.command(f"create_atoms 1 single {RING.cx!r} {y!r} 0.0")
        lmp.command(f"set atom 1 diameter {2 * RADIUS!r} density/disc {DENSITY!r}")
        lmp.file(str(deck_folder() / "common" / "tunnel_wall.in"))
        lmp.command("fix move all nve/sphere disc")
        lmp.command("fix weight all gravity 9.81 vector 0 -1 0")
        lmp.command("fix flat all enforce2d")
        lmp.command(f"fix loads all sector/loads {every} {window} tunnel_wall {RING.cx!r} {RING.cy!r} {RING.radius!r}")
        lmp.command(f"timestep {DT}")
        crown = []
        if fine:
            lmp.command("run 0")
            for k in range(steps):
                lmp.command("run 1 pre no post no")
                crown.append(float(sector_loads(RING, *wall_contacts(lmp)).pressure_kpa[0]) * 1e3)
        else:
            lmp.command(f"run {steps}")
        if then_empty:
            lmp.command("delete_atoms group all")
            lmp.command(f"run {window}")
        vector = np.array([lmp.extract_fix("loads", 0, 1, i) for i in range(24)])
        return vector, np.array(crown)
    finally:
        lmp.close()


def peak_force(height: float) -> float:
    """Largest force of a linear spring k stopping a mass m that fell ``height`` under g."""
    m = DENSITY * math.pi * RADIUS ** 2
    g = 9.81
    v2 = 2 * g * height
    return m * g + math.sqrt((m * g) ** 2 + KN * m * v2)


@pytest.mark.parametrize("every", [1, 2])
def test_the_interval_maximum_catches_an_impact_on_the_crown(every):
    height = 0.01
    fall = math.sqrt(2 * height / 9.81)
    steps = 2 * int(math.ceil(fall / DT / 2 / every)) * every + 400 * every
    vector, _ = drop_on_the_crown(height, every, steps, steps)
    arc = RING.radius * math.radians(30.0)
    assert vector[12] * arc == pytest.approx(peak_force(height), rel=0.1)
    # Only the crown sector was touched.
    assert np.count_nonzero(vector[12:]) == 1 and np.count_nonzero(vector[:12]) == 1


def test_the_interval_mean_is_the_time_average_of_the_sampled_load():
    height = 0.0005
    fall = math.sqrt(2 * height / 9.81)
    steps = int(fall / DT) + 600
    vector, crown = drop_on_the_crown(height, 1, steps, steps, fine=True)
    assert crown.max() > 0
    assert vector[0] == pytest.approx(crown.mean(), rel=1e-9)
    assert vector[12] == pytest.approx(crown.max(), rel=1e-9)


def test_each_window_starts_its_statistics_afresh():
    # The impact's window, then a window with the disk gone: nothing of the impact is left.
    height = 0.0005
    steps = int(math.sqrt(2 * height / 9.81) / DT) + 600
    vector, _ = drop_on_the_crown(height, 1, steps, steps, then_empty=True)
    np.testing.assert_array_equal(vector, 0.0)


def five_disks_fall_on_the_upper_ring(gap: float, every: int, window: int):
    """Five disks ``gap`` (m) off the wall at -60, -30, 0, 25 and 55 deg, thrown at it at
    0.2 m/s, for one window of ``window`` steps. Returns the fix's sample array read through compute_array,
    the same through the plugin's bulk copy (with its closing step), the fix's vector, and
    the pressures (Pa) of all sectors from ``wall_contacts`` every ``every`` steps."""
    lift = RING.radius + RADIUS + gap
    angles = np.radians([-60.0, -30.0, 0.0, 25.0, 55.0])
    disks = [(RING.cx + lift * math.sin(a), RING.cy + lift * math.cos(a)) for a in angles]
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        library = load_plugin(lmp)
        tunnel_deck(lmp, disks, every, window)
        for i, a in enumerate(angles, start=1):
            lmp.command(f"set atom {i} vx {-0.2 * math.sin(a)!r} vy {-0.2 * math.cos(a)!r}")
        lmp.command("run 0")
        python_side = []
        for _ in range(window // every):
            lmp.command(f"run {every} pre no post no")
            python_side.append(sector_loads(RING, *wall_contacts(lmp)).pressure_kpa * 1e3)
        rows = window // every
        array = np.array([[lmp.extract_fix("loads", 0, 2, i, k) for k in range(12)] for i in range(rows)])
        vector = np.array([lmp.extract_fix("loads", 0, 1, i) for i in range(26)])
        return array, sector_samples(lmp, library, "loads"), vector, np.array(python_side)
    finally:
        lmp.close()


@pytest.mark.parametrize("every", [1, 4])
def test_the_samples_are_the_sector_loads_every_n_steps(every):
    window = 2400
    array, (closed, bulk), vector, python_side = five_disks_fall_on_the_upper_ring(0.0001, every, window)
    # Each disk hits the wall once, for one contact of 26 steps, and bounces off: five
    # sectors loaded, each during 26 / N samples.
    touched = (python_side > 0).sum(axis=0)
    assert np.count_nonzero(touched) == 5
    assert np.all(np.abs(touched[touched > 0] - 26 / every) <= 1)
    assert vector[24] == window // every and vector[25] == window == closed
    np.testing.assert_array_equal(bulk, array)
    # The same contacts summed in C++ (normal by dx / r) and in numpy (by sin and cos of the
    # angle): equal to rounding.
    np.testing.assert_allclose(array, python_side, rtol=1e-12, atol=1e-12 * python_side.max())
    np.testing.assert_allclose(array.mean(axis=0), vector[:12], rtol=1e-12, atol=0)
    np.testing.assert_array_equal(array.max(axis=0), vector[12:24])


def test_a_window_cut_short_is_dropped_and_the_last_complete_one_kept(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    tunnel_deck(lmp, [(RING.cx, RING.cy + RING.radius + RADIUS)], 2, 10)
    lmp.command("run 14")
    closed, first = sector_samples(lmp, library, "loads")
    assert closed == 10 and first.shape == (5, 12) and first[:, 0].min() > 0
    # Steps 12 and 14 went into the window closing at 20; a count reset to 0 starts over:
    # the window closing at step 10 gets its 5 samples, not 7.
    lmp.command("reset_timestep 0")
    lmp.command("run 10")
    closed, second = sector_samples(lmp, library, "loads")
    assert closed == 10 and second.shape == (5, 12)
    assert lmp.extract_fix("loads", 0, 1, 24) == 5


@pytest.mark.parametrize("args, message", [
    ("0 10 tunnel_wall 0 0 1", "N must be a whole number"),
    ("3 10 tunnel_wall 0 0 1", "must be a multiple of N"),
    ("1 10 tunnel_wall 0 0 -1", "R must be > 0"),
    ("1 10 tunnel_wall 0 nan 1", "cy must be a finite number"),
    ("1 10 nowall 0 0 1", "no fix with ID nowall"),
])
def test_bad_arguments_are_refused_with_the_argument_named(lmp_with_plugin, args, message):
    lmp, _ = lmp_with_plugin
    lmp.command("dimension 2")
    lmp.command("atom_style sphere")
    lmp.command("region box block 0 1 0 1 -0.5 0.5")
    lmp.command("create_box 1 box")
    lmp.command("region outside cylinder z 0.5 0.5 0.1 INF INF side out")
    lmp.command("fix tunnel_wall all wall/gran/region granular hooke 1e8 0.0 tangential linear_history "
                "1e8 0.0 0.6 region outside contacts")
    with pytest.raises(Exception, match=message):
        lmp.command(f"fix loads all sector/loads {args}")
        lmp.command("run 0")
