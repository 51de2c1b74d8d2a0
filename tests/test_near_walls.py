"""cavein's near-wall fixes (tunnel/wall, plane/wall) against LAMMPS's wall/gran/region and
wall/gran on the same disks: the same forces and torques, step by step, to 1e-9 relative.

Each case places free disks (no disk-disk forces: they are spaced apart) against the ring,
inside the opening's pocket, across its ends (on the rounded edges, and on an edge and the
ring at once) and on the box walls, with velocities and spins, and pulls them onto the wall
(towards the tunnel's centre, or across the box wall), so that contacts last, stick and
slide. One LAMMPS instance runs the decks' regions (common/tunnel_wall.in,
common/tunnel_wall_open.in, bed_setup.in's walls), another cavein's fixes
(common/lean_walls.in, common/lean_wall_open.in).
"""
from __future__ import annotations

import math
import pathlib

import lammps
import numpy as np
import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.lammps import contact_dashpot_variables
from cavein.coupling.lammps.decks import deck_folder
from cavein.coupling.lammps.plugin import load_plugin

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
PULL = 2000.0        # N: pull of each disk onto its wall (an overlap of 2e-5 m at rest on it)
DT = 2e-7
STEPS = 400
TOLERANCE = 1e-9


def _opening_variables(strata) -> dict[str, float]:
    x, y, r = strata.pocket
    (ax, ay), (bx, by), edge_r = strata.opening_edges
    return dict(pocket_x=x, pocket_y=y, pocket_r=r, edge_a_x=ax, edge_a_y=ay, edge_b_x=bx, edge_b_y=by,
                edge_r=edge_r)


def disks_against_the_walls(strata) -> list[tuple[float, float, float, float, float, float, str]]:
    """(x, y, radius, vx, vy, spin, pull) of each disk; pull "ring" (towards the tunnel's
    centre), "left", "right" or "down". Overlaps of 1e-6 to 3e-5 m, sliding and rolling."""
    ring = strata.tunnel_geometry
    r_disk = 0.5 * strata.particles.d_min
    half = math.degrees(strata.opening.arc_length / ring.radius) / 2
    centre = strata.opening.centre_deg
    (ax, ay), (bx, by), edge_r = strata.opening_edges
    px, py, pr = strata.pocket
    disks = []

    def at(angle_deg, beyond, vt, vn, spin):
        a = math.radians(angle_deg)
        rr = ring.radius + beyond
        ux, uy = math.sin(a), math.cos(a)          # outward; angles from the crown, clockwise
        tx, ty = uy, -ux                            # clockwise tangent
        disks.append((ring.cx + rr * ux, ring.cy + rr * uy, r_disk, vt * tx + vn * ux, vt * ty + vn * uy,
                      spin, "ring"))

    # on the closed part of the ring: sticking, sliding, rolling, approaching, leaving
    for k, (angle, overlap, vt, vn, spin) in enumerate([(0, 1e-5, 0.0, 0.0, 0.0), (40, 2e-5, 0.3, 0.0, 0.0),
                                                         (90, 5e-6, -0.02, 0.01, 40.0), (150, 3e-5, 0.5, -0.05, -80.0),
                                                         (200, 1e-6, 0.001, 0.0, 0.0), (330, 1e-5, -0.2, 0.02, 10.0)]):
        at(angle, r_disk - overlap, vt, vn, spin)
    # across the opening's ends: on the ring just past an end, on an edge post
    for side, (ex, ey) in ((-1, (ax, ay)), (1, (bx, by))):
        end = centre + side * half
        at(end + side * math.degrees(0.3 * r_disk / ring.radius), r_disk - 1e-5, side * 0.1, 0.0, 0.0)
        # on the edge post, from the opening's side: centre beyond the ring line, its radial
        # projection inside the opening
        a = math.radians(end)
        out_x, out_y = math.sin(a), math.cos(a)
        toward_x, toward_y = -side * math.cos(a), side * math.sin(a)
        ux, uy = out_x + toward_x, out_y + toward_y
        norm = math.hypot(ux, uy)
        d = edge_r + r_disk - 5e-6
        disks.append((ex + d * ux / norm, ey + d * uy / norm, r_disk, -0.05 * toward_x, -0.05 * toward_y,
                      0.0, "ring"))
    # inside the pocket, on its arc inside the tunnel
    ux, uy = ring.cx - px, ring.cy - py
    norm = math.hypot(ux, uy)
    d = pr - r_disk + 1e-5
    disks.append((px + d * ux / norm, py + d * uy / norm, r_disk, 0.1 * uy / norm, -0.1 * ux / norm, 5.0, "ring"))
    # box walls
    w = strata.domain.width
    y0 = 0.5 * strata.domain.height + ring.radius + 3 * r_disk
    disks.append((r_disk - 1e-5, y0, r_disk, 0.0, 0.2, 0.0, "left"))
    disks.append((w - r_disk + 2e-5, y0 + 4 * r_disk, r_disk, 0.0, -0.01, 3.0, "right"))
    disks.append((0.3 * w, r_disk - 1e-5, r_disk, 0.3, 0.0, 0.0, "down"))
    disks.append((r_disk - 5e-6, r_disk - 5e-6, r_disk, -0.01, -0.01, 0.0, "down"))   # in a corner
    return disks


def run_walls(config, disks, lean: bool, opened: bool, damping_beta: float = 0.0, mass_velocity: float = 0.0):
    """Force (N) and torque (N m) on every disk at each step, and the per-atom contact table
    of the tunnel wall at the end."""
    strata = config.strata
    ring, c = strata.tunnel_geometry, strata.contacts
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        variables = dict(cavein_inputs=deck_folder(), tunnel_cx=ring.cx, tunnel_cy=ring.cy, tunnel_r=ring.radius,
                         wall_kn=c.wall_kn, wall_ks=c.wall_ks, wall_friction=c.wall_friction, xlo=0.0,
                         xhi=strata.domain.width, ylo=0.0, **_opening_variables(strata),
                         **contact_dashpot_variables(damping_beta))
        if mass_velocity:
            variables.update(wall_dashpot=mass_velocity, wall_damping="mass_velocity")
        for key, value in variables.items():
            lmp.command(f'variable {key} string "{value}"')
        lmp.file(str(deck_folder() / "common" / "setup2d.in"))
        lmp.command("atom_style sphere")
        lmp.command("atom_modify sort 0 0")
        lmp.command(f"region box block 0 {strata.domain.width} 0 {strata.domain.height} -0.5 0.5")
        lmp.command("create_box 1 box")
        for x, y, r, vx, vy, spin, _ in disks:
            lmp.command(f"create_atoms 1 single {x!r} {y!r} 0.0")
        for k, (x, y, r, vx, vy, spin, pull) in enumerate(disks, start=1):
            lmp.command(f"set atom {k} diameter {2 * r!r} density/disc 2650")
            lmp.command(f"group one id {k}")
            lmp.command(f"velocity one set {vx!r} {vy!r} 0.0")
            lmp.command(f"set atom {k} omega 0.0 0.0 {spin!r}")
            lmp.command("group one delete")
        pulls = {"left": (-1.0, 0.0), "right": (1.0, 0.0), "down": (0.0, -1.0)}
        fx = np.zeros(len(disks))
        fy = np.zeros(len(disks))
        for k, (x, y, r, vx, vy, spin, pull) in enumerate(disks):
            if pull == "ring":
                ux, uy = ring.cx - x, ring.cy - y
                norm = math.hypot(ux, uy)
                fx[k], fy[k] = PULL * ux / norm, PULL * uy / norm
            else:
                fx[k], fy[k] = PULL * pulls[pull][0], PULL * pulls[pull][1]
        lmp.command("pair_style zero 0.001")
        lmp.command("pair_coeff * *")
        lmp.command("neighbor 0.002 bin")
        lmp.command("neigh_modify delay 0 every 1 check yes")
        if lean:
            lmp.file(str(deck_folder() / "common" / "lean_walls.in"))
            if opened:
                lmp.file(str(deck_folder() / "common" / "lean_wall_open.in"))
        else:
            lmp.file(str(deck_folder() / "common" / "wall_damping.in"))
            wall = ("granular hooke ${wall_kn} ${wall_dashpot} tangential linear_history ${wall_ks} 0.0 "
                    "${wall_friction} damping ${wall_damping}")
            lmp.command(f"fix box_sides all wall/gran {wall} xplane ${{xlo}} ${{xhi}} contacts")
            lmp.command(f"fix box_floor all wall/gran {wall} yplane ${{ylo}} NULL contacts")
            lmp.file(str(deck_folder() / "common" / "tunnel_wall.in"))
            if opened:
                lmp.command('variable damping string "0.0"')
                lmp.file(str(deck_folder() / "common" / "local_damping.in"))
                lmp.file(str(deck_folder() / "common" / "tunnel_wall_open.in"))
                lmp.command("unfix local_damping")
        lmp.command("variable pull_x atom " + "+".join(f"(id=={k + 1})*{float(fx[k])!r}" for k in range(len(disks))))
        lmp.command("variable pull_y atom " + "+".join(f"(id=={k + 1})*{float(fy[k])!r}" for k in range(len(disks))))
        lmp.command("fix pull all addforce v_pull_x v_pull_y 0.0")
        lmp.command("fix move all nve/sphere disc")
        lmp.command("fix flat all enforce2d")
        lmp.command(f"timestep {DT!r}")
        lmp.command("thermo_modify lost ignore")
        forces, torques = [], []
        lmp.command("run 0")
        for step in range(STEPS):
            lmp.command("run 1 pre no post no")
            f = np.array(lmp.numpy.extract_atom("f")[: len(disks), :2])
            t = np.array(lmp.numpy.extract_atom("torque")[: len(disks), 2])
            forces.append(f - np.column_stack([fx, fy]))
            torques.append(t)
        table = np.array(lmp.numpy.extract_fix("tunnel_wall", lammps.LMP_STYLE_ATOM, lammps.LMP_TYPE_ARRAY)[: len(disks)])
        return np.array(forces), np.array(torques), table
    finally:
        lmp.close()


@pytest.fixture(scope="module")
def config():
    return load_run_config(EXAMPLES / "quick.toml")


def _close(a, b, scale):
    return np.max(np.abs(a - b)) <= TOLERANCE * scale


@pytest.mark.parametrize("opened", [False, True])
@pytest.mark.parametrize("damping", ["none", "viscous", "mass_velocity"])
def test_same_forces_as_wall_gran(config, opened, damping):
    disks = disks_against_the_walls(config.strata)
    kwargs = dict(damping_beta=0.1 if damping == "viscous" else 0.0,
                  mass_velocity=200.0 if damping == "mass_velocity" else 0.0)
    f_ref, t_ref, table_ref = run_walls(config, disks, lean=False, opened=opened, **kwargs)
    f_new, t_new, table_new = run_walls(config, disks, lean=True, opened=opened, **kwargs)
    scale = np.max(np.abs(f_ref))
    # every disk touches a wall at some step (closed: but the one in the pocket), and
    # the forces are those of LAMMPS's walls
    touched = np.max(np.hypot(f_ref[..., 0], f_ref[..., 1]), axis=0) > 1.0
    assert touched.sum() == len(disks) - (0 if opened else 1)
    for step in range(STEPS):
        assert _close(f_new[step], f_ref[step], scale), (step, np.abs(f_new[step] - f_ref[step]).max(axis=1))
        assert _close(t_new[step], t_ref[step], np.max(np.abs(t_ref)) + 1e-300), step
    # the per-atom contacts that sector/loads and wall_contacts read: flag, force, point
    touching = table_ref[:, 0] > 0
    np.testing.assert_array_equal(table_new[:, 0] > 0, touching)
    assert _close(table_new[touching][:, [1, 2, 4, 5]], table_ref[touching][:, [1, 2, 4, 5]],
                  max(scale, 1.0))
