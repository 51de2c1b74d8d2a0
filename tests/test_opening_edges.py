"""The lining's edges at the opening: a disk sliding from the opening onto the lining.

Without the edge posts of ``common/tunnel_wall_open.in`` the wall (a union of the outside
of the ring and the pocket) meets such a disk only when its radial projection leaves the
pocket, and then at the overlap it already has: on the regression case a 5e4 N contact out
of nothing threw a disk out at 29 m/s. With them, the contact grows at the rate the disk
closes on the lining.
"""
from __future__ import annotations

import math
import pathlib

import lammps
import numpy as np
import pytest

from cavein.coupling.lammps.decks import deck_folder
from cavein.coupling.engines.lammps import open_wall
from cavein.coupling.lammps.plugin import load_plugin
from cavein.coupling.config.run import load_run_config
from cavein.coupling.lammps.wall import wall_contacts

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
SPEED = 0.5   # m/s: a disk of the face sliding along the ring, fast for a leak


def slide_onto_the_lining(config, outside: float, with_edges: bool) -> tuple[np.ndarray, np.ndarray]:
    """Wall force (N) and speed (m/s) of one free disk, every 10 steps, that slides at SPEED
    along the ring, its centre ``outside`` (m) beyond the ring line, from inside the opening
    onto the lining past the opening's lower end."""
    strata = config.strata
    ring, c = strata.tunnel_geometry, strata.contacts
    radius = 0.5 * strata.particles.d_max
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        for key, value in dict(cavein_inputs=deck_folder(), tunnel_cx=ring.cx, tunnel_cy=ring.cy,
                               tunnel_r=ring.radius, wall_kn=c.wall_kn, wall_ks=c.wall_ks,
                               wall_friction=c.wall_friction, damping=0.0).items():
            lmp.command(f'variable {key} string "{value}"')
        lmp.file(str(deck_folder() / "common" / "setup2d.in"))
        lmp.command("atom_style sphere")
        lmp.command(f"region box block 0 {strata.domain.width} 0 {strata.domain.height} -0.5 0.5")
        lmp.command("create_box 1 box")
        half = math.degrees(strata.opening.arc_length / ring.radius) / 2
        theta = math.radians(strata.opening.centre_deg - half + 10.0)   # 10 deg inside the opening
        r = ring.radius + outside
        lmp.command(f"create_atoms 1 single {ring.cx + r * math.sin(theta)!r} {ring.cy + r * math.cos(theta)!r} 0.0")
        lmp.command(f"set atom 1 diameter {2 * radius!r} density/disc 2700")
        # Along the tangent, towards smaller angles: the opening's lower end.
        lmp.command(f"velocity all set {-SPEED * math.cos(theta)!r} {SPEED * math.sin(theta)!r} 0.0")
        lmp.file(str(deck_folder() / "common" / "tunnel_wall.in"))
        lmp.file(str(deck_folder() / "common" / "local_damping.in"))
        if with_edges:
            open_wall(lmp, config, deck="tunnel_wall_open.in")
        else:
            # The wall as it was before the edges: the union alone.
            px, py, pr = strata.pocket
            lmp.command("unfix tunnel_wall")
            lmp.command(f"region tunnel_pocket cylinder z {px!r} {py!r} {pr!r} INF INF side in")
            lmp.command("region tunnel_open union 2 tunnel_outside tunnel_pocket")
            lmp.command(f"fix tunnel_wall all wall/gran/region granular hooke {c.wall_kn} 0.0 tangential "
                        f"linear_history {c.wall_ks} 0.0 {c.wall_friction} damping mass_velocity "
                        f"region tunnel_open contacts")
        lmp.command("fix move all nve/sphere disc")
        lmp.command("fix flat all enforce2d")
        lmp.command("timestep 2e-7")
        lmp.command("thermo_modify lost ignore")   # a disk thrown out of the box is a result here
        forces, speeds = [], []
        for k in range(5000):   # 10 ms: 5 mm of travel, past the end
            lmp.command("run 10 pre no post no" if k else "run 10")
            if lmp.get_natoms() == 0:
                speeds.append(math.inf)
                break
            _, _, fx, fy = wall_contacts(lmp)
            forces.append(math.hypot(fx.sum(), fy.sum()) if fx.size else 0.0)
            v = lmp.numpy.extract_atom("v")
            speeds.append(math.hypot(v[0, 0], v[0, 1]))
        return np.asarray(forces), np.asarray(speeds)
    finally:
        lmp.close()


@pytest.mark.parametrize("outside", [0.5e-3, 1.0e-3], ids=["0.5 mm", "1 mm"])
def test_a_disk_meets_the_lining_at_the_opening_as_a_contact(outside):
    config = load_run_config(EXAMPLES / "tiny.toml")
    strata = config.strata
    mass = 2700 * math.pi * (0.5 * strata.particles.d_max) ** 2
    # A linear spring stops a mass m at speed v with the peak force v sqrt(k m).
    impact = SPEED * math.sqrt(strata.contacts.wall_kn * mass)
    forces, speeds = slide_onto_the_lining(config, outside, with_edges=True)
    assert forces.max() > 0.3 * impact, "the disk never met the edge: not the case to test"
    assert forces.max() < 1.5 * impact
    assert speeds.max() <= SPEED * (1 + 1e-6)
    # The union without edges meets the disk at the overlap it already has, and throws it.
    forces, speeds = slide_onto_the_lining(config, outside, with_edges=False)
    overlap = 0.5 * strata.particles.d_max - outside
    assert forces.max() > 0.5 * strata.contacts.wall_kn * overlap > 10 * impact
    assert speeds.max() > 10 * SPEED
