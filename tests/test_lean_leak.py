"""The lean leakage deck (strata_leak.in: fix tunnel/wall, fix plane/wall, gravity and local
damping inside fix darcy/drag) against the deck before it (strata_leak_regions.in: region
walls, fix gravity, fix damping/cundall) on the tiny preset's bed at rest: the sector loads
of one coupling interval agree within 2 % of the largest sector load; the fused pass gives
the forces of fix gravity + fix darcy/drag + fix damping/cundall bit for bit.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.lammps import leak_variables
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.leakage.flow import flow_setup
from cavein.coupling.strata.bed import build_bed, open_bed

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def sector_loads_at_rest(config, bed, setup, deck: str, out: pathlib.Path) -> np.ndarray:
    """Mean pressure (Pa) of each of the 12 sectors over the first coupling interval of the
    bed at rest, the wall closed, under the deck's hydrostatic field."""
    lmp, _ = open_bed(config.strata, bed, log=out / f"{deck}.log", setup=False)
    try:
        (out / "dumps").mkdir(exist_ok=True)
        variables = leak_variables(config, setup, out, floor=bed.floor)
        variables.update(bed=bed.at_rest, bed_format="restart", fresh="yes", dump_every=10 ** 8,
                         thermo_every=10 ** 8)
        run_deck(lmp, deck, variables)
        lmp.command(f"run {config.steps_per_interval}")
        assert lmp.extract_fix("sector_loads", 0, 1, 24) > 0      # samples in the window
        return np.array([lmp.extract_fix("sector_loads", 0, 1, k) for k in range(12)])
    finally:
        lmp.close()


@pytest.fixture(scope="module")
def tiny_bed(bed_cache):
    config = load_run_config(EXAMPLES / "tiny.toml")
    bed = build_bed(config.strata, bed_cache)
    return config, bed, flow_setup(config, bed.porosity)


def test_sector_loads_at_rest_within_2_percent(tiny_bed, tmp_path):
    config, bed, setup = tiny_bed
    old = sector_loads_at_rest(config, bed, setup, "strata_leak_regions.in", tmp_path)
    new = sector_loads_at_rest(config, bed, setup, "strata_leak.in", tmp_path)
    assert old.max() > 100.0    # the lining carries the soil (Pa)
    assert np.max(np.abs(new - old)) <= 0.02 * old.max(), (old, new)


def test_fused_gravity_drag_damping_bit_for_bit(lmp_with_plugin):
    """Disks in a drag grid with velocities, spins and forces of every sign: one fix
    darcy/drag ... gravity local_damping against fix gravity, darcy/drag, damping/cundall."""
    rng = np.random.default_rng(18)
    positions = rng.uniform(0.01, 0.09, size=(40, 2))
    velocities = rng.normal(0.0, 0.1, size=(40, 2))
    spins = rng.normal(0.0, 10.0, size=40)
    pushes = rng.normal(0.0, 2.0, size=(40, 2))

    def forces(fused: bool):
        import cavein.coupling  # noqa: F401
        import lammps
        from cavein.coupling.lammps.plugin import load_plugin
        lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        try:
            load_plugin(lmp)
            for command in ("units si", "dimension 2", "boundary f f p", "atom_style sphere",
                            "atom_modify map array sort 0 0", "region box block 0 0.1 0 0.1 -0.5 0.5",
                            "create_box 1 box"):
                lmp.command(command)
            for k, (x, y) in enumerate(positions, start=1):
                lmp.command(f"create_atoms 1 single {float(x)!r} {float(y)!r} 0.0")
                lmp.command(f"set atom {k} diameter 0.002 density/disc 2650")
                lmp.command(f"set atom {k} omega 0.0 0.0 {float(spins[k - 1])!r}")
                lmp.command(f"group one id {k}")
                lmp.command(f"velocity one set {float(velocities[k - 1, 0])!r} {float(velocities[k - 1, 1])!r} 0.0")
                lmp.command("group one delete")
            lmp.command("variable push_x atom " + "+".join(f"(id=={k + 1})*{float(p)!r}" for k, p in enumerate(pushes[:, 0])))
            lmp.command("variable push_y atom " + "+".join(f"(id=={k + 1})*{float(p)!r}" for k, p in enumerate(pushes[:, 1])))
            lmp.command("pair_style zero 0.001")
            lmp.command("pair_coeff * *")
            lmp.command("fix push all addforce v_push_x v_push_y 0.0")
            lmp.command("fix move all nve/sphere disc")
            grid = "0 0 0.02 0.02 5 5 hydrostatic 9810 0.08"
            if fused:
                lmp.command(f"fix water all darcy/drag {grid} gravity 9.81 local_damping 0.3 0.2")
            else:
                lmp.command("fix weight all gravity 9.81 vector 0 -1 0")
                lmp.command(f"fix water all darcy/drag {grid}")
                lmp.command("fix damp all damping/cundall 0.3 0.2")
            lmp.command("timestep 1e-6")
            lmp.command("run 5")
            return np.array(lmp.numpy.extract_atom("f")[:40, :2]), np.array(lmp.numpy.extract_atom("torque")[:40, 2])
        finally:
            lmp.close()

    f_ref, t_ref = forces(False)
    f_new, t_new = forces(True)
    assert np.count_nonzero(np.abs(f_ref) > 1e-6) > 60
    np.testing.assert_array_equal(f_new, f_ref)
    np.testing.assert_array_equal(t_new, t_ref)
