"""The bed stages treat left and right alike (issue 29, 3): a pile of disks falling onto the
tunnel and the same pile mirrored about the tunnel's vertical axis (x -> W - x) stay mirror
images, positions and spins, through their first contacts.

The contact law (``pair linear/contactbond``: normal, tangential, Coulomb slip, rolling
resistance), the box and tunnel walls (``wall/gran`` and ``wall/gran/region`` with
``linear_history``), gravity, the buoyancy and local damping are those of
``lammps_inputs/strata_state.in``. A handed term (a sign in a tangential or rolling law, a
wall that is not symmetric) would part the two by the size of that term at the first
contact; round-off alone parts them at 1e-15 m and grows by chaos. Measured on the tiny
preset's 589-disk pile (2026-12-23): the mismatch is 5e-15 m at step 8000 (first spins, 9
rad/s), 5e-11 m at 12000 and 1e-6 m at 16000; the same pile with one disk moved by 1e-15 m
and not mirrored parts from itself just as fast (2e-15, 6e-12, 5e-7 m at 12000, 16000,
20000), and on two ranks the mirror mismatch is the same to the bit. With the touching pairs
bonded at step 8000 (``fix bond/contacts``, the bonded branch of the contact law) the
mismatch is 2e-11 m at 12000. The check's reach: the sliding friction 1 % larger in the
mirrored run alone parts them by 3.5e-6 m and 0.96 rad/s (of 45) at 12000 steps. So the horizon of the
check is about 12000 steps, where a handed term would show at 1e-6 m or more.
"""
from __future__ import annotations

import dataclasses
import pathlib

import lammps
import numpy as np
import pytest

from cavein.coupling.config.study import load_study_config
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import load_plugin
from cavein.coupling.strata.bed import model_variables

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
STEPS = 12000


def pile(config, seed: int = 3):
    """Disks of random size on a staggered grid over the box, clear of the tunnel."""
    p, d, ring = config.particles, config.domain, config.tunnel_geometry
    rng = np.random.default_rng(seed)
    pitch = 1.05 * p.d_max
    xs, ys = [], []
    for j in range(int(d.height / pitch)):
        for i in range(int(d.width / pitch)):
            x, y = (i + 0.5) * pitch + (0.25 * pitch if j % 2 else 0.0), (j + 0.5) * pitch
            if x <= d.width - pitch / 2 and np.hypot(x - ring.cx, y - ring.cy) >= ring.radius + pitch:
                xs.append(x)
                ys.append(y)
    return np.array(xs), np.array(ys), rng.uniform(p.d_min, p.d_max, len(xs))


def fall(config, x, y, diameter, folder: pathlib.Path, bond_at: int | None = None):
    """Positions and spins (sorted by atom ID) after ``STEPS`` steps of the bed stages' forces;
    ``bond_at``: the step at which the touching pairs are bonded, as ``strata_bond.in`` does
    (the quick preset's 14 N bonds)."""
    folder.mkdir(parents=True, exist_ok=True)
    write_disk_data(folder / "pile.data", x, y, diameter, (0.0, config.domain.width, 0.0, config.domain.height),
                    density=config.particles.density)
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        run_deck(lmp, "strata_state.in", dict(model_variables(config), bed=folder / "pile.data", bed_format="data"))
        lmp.command(f"fix local_damping all damping/cundall {config.contacts.damping} {config.contacts.damping}")
        if bond_at is not None:
            lmp.command(f"run {bond_at}")
            lmp.command("fix glue all bond/contacts tolerance 0.1 tensile 14 shear 14 area 0.0")
            lmp.command("run 0")
            lmp.command("unfix glue")
        lmp.command(f"run {STEPS - (bond_at or 0)}")
        n = lmp.extract_global("nlocal")
        order = np.argsort(np.asarray(lmp.numpy.extract_atom("id"))[:n])
        return (np.asarray(lmp.numpy.extract_atom("x"))[:n, :2][order].copy(),
                np.asarray(lmp.numpy.extract_atom("omega"))[:n, 2][order].copy())
    finally:
        lmp.close()


@pytest.mark.parametrize("rolling, bond_at", [(0.0, None), (0.65, None), (0.0, 8000)])
def test_mirrored_pile_stays_the_mirror_image(tmp_path, rolling, bond_at):
    config = load_study_config(EXAMPLES / "tiny.toml").run.strata
    config = dataclasses.replace(config, contacts=dataclasses.replace(config.contacts, rolling_friction=rolling))
    width = config.domain.width
    assert config.tunnel_geometry.cx == pytest.approx(width / 2, abs=1e-15)
    x, y, d = pile(config)
    (xa, spin_a), (xb, spin_b) = (fall(config, x, y, d, tmp_path / "a", bond_at),
                                  fall(config, width - x, y, d, tmp_path / "b", bond_at))
    # The pile has fallen and spun: the check has contacts to fail on.
    assert np.max(y - xa[:, 1]) > 2e-3 and np.max(np.abs(spin_a)) > 10.0
    assert np.max(np.abs(xb[:, 0] - (width - xa[:, 0]))) < 1e-8
    assert np.max(np.abs(xb[:, 1] - xa[:, 1])) < 1e-8
    assert np.max(np.abs(spin_b + spin_a)) < 1e-3 * np.max(np.abs(spin_a))
