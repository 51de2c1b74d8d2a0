"""pair linear/contactbond and fix bond/contacts through real LAMMPS runs."""
from __future__ import annotations

import json
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cavein.coupling.lammps.contacts import bond_counts, contact_records, force_chains
from cavein.coupling.lammps.plugin import plugin_path
from ranks import results_on_1_and_2_ranks
from disk_beds import DECK_HEAD, write_disk_data

HERE = pathlib.Path(__file__).parent
KN, KS, MU = 1.0e8, 5.0e7, 0.8      # Table 2 of the reference paper
STRENGTH = 36.0                     # N, Table 2's "36" read as a force
DT = 1e-6
SPEED = 1e-3                        # m/s: kn * SPEED * DT = 0.1 N per step, 0.3 % of 36 N


def two_disks(lmp, d1, d2, gap, pair_coeff="* *", extra=""):
    """Disk 1 at the origin (not integrated: it only feels), disk 2 on the +x axis."""
    x2 = (d1 + d2) / 2 + gap
    lmp.commands_string(DECK_HEAD + f"""
newton off
region box block -0.02 0.02 -0.02 0.02 -0.5 0.5
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {x2!r} 0 0
set atom 1 diameter {d1} density/disc 2700
set atom 2 diameter {d2} density/disc 2700
group one id 1
group two id 2
pair_style linear/contactbond
pair_coeff {pair_coeff}
neighbor 0.0005 bin
timestep {DT}
{extra}
""")


def force(lmp, atom_id):
    ids = lmp.numpy.extract_atom("id")
    k = int(np.flatnonzero(ids == atom_id)[0])
    return lmp.numpy.extract_atom("f")[k].copy(), lmp.numpy.extract_atom("torque")[k].copy()


def step_and_record(lmp, steps, library=None):
    """Step one at a time; the force on disk 1 after each step and the bond counts.

    With ``library``, also the pair's own normal and shear force of the 1-2 record
    (zeros once the record is gone), as a third result.
    """
    forces, counts, pair = [], [], []
    for _ in range(steps):
        lmp.command("run 1 pre no post no")
        forces.append(force(lmp, 1)[0][:2])
        counts.append(bond_counts(lmp))
        if library is not None:
            records = force_chains(lmp, library)
            pair.append((records["fn"][0], records["fs"][0]) if records["i"].size else (0.0, 0.0))
    if library is None:
        return np.array(forces), counts
    return np.array(forces), counts, np.array(pair)


def sliding_overlap(contact, overlap, steps):
    """Overlap after `steps` of sliding at SPEED across the line of centres."""
    return contact - np.hypot(contact - overlap, steps * SPEED * DT)


def bond(lmp, tolerance=0.01, tensile=STRENGTH, shear=STRENGTH, group="all", area=None):
    section = "" if area is None else f" area {area}"
    lmp.commands_string(f"""
fix glue {group} bond/contacts tolerance {tolerance} tensile {tensile} shear {shear}{section}
run 0
unfix glue
""")


def test_unbonded_pair_is_the_linear_contact_closed_form(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    overlap = 2.0e-7
    two_disks(lmp, 0.001, 0.0025, -overlap, pair_coeff="* * kn 3e7 ks 1e7 mu 0.5")
    lmp.command("run 0")
    f1, t1 = force(lmp, 1)
    f2, t2 = force(lmp, 2)
    assert f1[0] == pytest.approx(-3e7 * overlap, rel=1e-8)   # disk 1 pushed towards -x
    np.testing.assert_allclose(f2, -f1, rtol=0, atol=1e-15)
    assert abs(f1[1]) < 1e-12 and abs(t1[2]) < 1e-15 and abs(t2[2]) < 1e-15
    assert bond_counts(lmp)["contacts"] == 1 and bond_counts(lmp)["created"] == 0
    chains = force_chains(lmp, library)
    assert chains["fn"][0] == pytest.approx(3e7 * overlap, rel=1e-8) and not chains["bonded"][0]


def test_unbonded_pair_with_a_gap_feels_nothing_and_keeps_no_record(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, 1.0e-9)
    lmp.command("run 0")
    np.testing.assert_array_equal(force(lmp, 1)[0], 0.0)
    assert contact_records(lmp, library)["i"].size == 0


def test_unbonded_contact_slides_at_mu_fn_after_an_elastic_ks_branch(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    overlap = 1.0e-7    # Fn = 10 N, mu Fn = 8 N = ks * 0.16 um of shear
    two_disks(lmp, 0.002, 0.002, -overlap, extra=f"fix slide two move linear 0 {SPEED} 0")
    lmp.command("run 0")
    forces, _, pair = step_and_record(lmp, 400, library)
    shear = np.abs(pair[:, 1])
    steps = np.arange(1, 401)
    elastic = steps * KS * SPEED * DT
    stick = elastic < 0.999 * MU * KN * overlap
    np.testing.assert_allclose(shear[stick], elastic[stick], rtol=1e-8)  # cos of the tilt
    np.testing.assert_allclose(shear[~stick], MU * pair[~stick, 0], rtol=1e-12)
    np.testing.assert_allclose(pair[:, 0], KN * sliding_overlap(0.002, overlap, steps), rtol=1e-6)
    # The pair's numbers are the force the disk feels.
    np.testing.assert_allclose(np.hypot(*forces.T), np.hypot(*pair.T), rtol=1e-12)
    # Each disk's torque is the moment of its force applied at the middle of the overlap.
    ids = lmp.numpy.extract_atom("id")
    x = lmp.numpy.extract_atom("x")[np.argsort(ids)][:2, :2]
    contact = 0.5 * (x[0] + x[1])
    for atom in (1, 2):
        f, torque = force(lmp, atom)
        arm = contact - x[atom - 1]
        assert torque[2] == pytest.approx(arm[0] * f[1] - arm[1] * f[0], rel=1e-9)
        assert abs(torque[2]) > 1e-3
    assert stick.sum() > 100 and (~stick).sum() > 100


def pull_apart_until_broken(lmp):
    """Peak tension on disk 1 (N) while its bond holds, pulling disk 2 away at SPEED."""
    lmp.command(f"fix pull two move linear {SPEED} 0 0")
    lmp.command("run 0")
    forces, counts = step_and_record(lmp, 800)
    broken_at = next(k for k, c in enumerate(counts) if c["broken"] == 1)
    return forces[:broken_at, 0].max()


@pytest.mark.parametrize("stress, area", [(24000.0, 1.0), (48000.0, 0.5)])
def test_strengths_given_as_stresses_act_on_the_bond_section(lmp_with_plugin, stress, area):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.0015, -1.0e-7)
    bond(lmp, tensile=stress, shear=stress, area=area)
    # The section is 2 min(ri, rj) x area (diameters 2 and 1.5 mm): 24 kPa on 1.5 mm x 1 m is 36 N.
    strength = stress * 0.0015 * area
    assert strength == pytest.approx(STRENGTH)
    peak = pull_apart_until_broken(lmp)
    assert abs(peak - strength) / strength < 0.02, peak


def test_area_zero_keeps_strengths_as_forces(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.0015, -1.0e-7)
    bond(lmp, area=0)
    peak = pull_apart_until_broken(lmp)
    assert abs(peak - STRENGTH) / STRENGTH < 0.02, peak


def test_bonded_pair_breaks_at_the_tensile_strength_then_has_no_tension(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    overlap = 1.0e-7
    two_disks(lmp, 0.002, 0.0015, -overlap)
    bond(lmp)
    assert bond_counts(lmp)["intact"] == 1
    # Bonding keeps the compressive force of an overlapping pair.
    assert force(lmp, 1)[0][0] == pytest.approx(-KN * overlap, rel=1e-8)
    lmp.command(f"fix pull two move linear {SPEED} 0 0")
    lmp.command("run 0")
    forces, counts = step_and_record(lmp, 800)
    broken_at = next(k for k, c in enumerate(counts) if c["broken"] == 1)
    peak = forces[:broken_at, 0].max()                 # tension pulls disk 1 towards +x
    assert abs(peak - STRENGTH) / STRENGTH < 0.02, peak
    assert counts[-1]["broken_tension"] == 1 and counts[-1]["broken_shear"] == 0
    assert counts[-1]["intact"] == 0
    # Broken for good: still moving apart, the pair carries no force at all.
    np.testing.assert_array_equal(forces[broken_at:], 0.0)
    # Pushed back together it is a plain compression-only contact.
    lmp.commands_string(f"unfix pull\nfix push two move linear {-SPEED} 0 0\nrun 0")
    forces, counts = step_and_record(lmp, 900)
    assert forces[:, 0].max() <= 0.0                     # never tension
    assert forces[:, 0].min() < -10.0                    # it did come into contact
    x = lmp.numpy.extract_atom("x")
    ids = lmp.numpy.extract_atom("id")
    gap = abs(x[ids == 2][0][0] - x[ids == 1][0][0]) - 0.00175
    assert force(lmp, 1)[0][0] == pytest.approx(KN * gap, rel=1e-6)
    assert counts[-1]["intact"] == 0 and counts[-1]["contacts"] == 1


def test_bonded_pair_breaks_at_the_shear_strength_then_slides_at_mu_fn(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    overlap = 1.0e-7                 # Fn = 10 N: friction alone would hold only 8 N
    two_disks(lmp, 0.002, 0.002, -overlap)
    bond(lmp)
    lmp.commands_string(f"fix slide two move linear 0 {SPEED} 0\nrun 0")
    forces, counts, pair = step_and_record(lmp, 1000, library)
    broken_at = next(k for k, c in enumerate(counts) if c["broken"] == 1)
    peak = np.abs(pair[:broken_at, 1]).max()
    assert abs(peak - STRENGTH) / STRENGTH < 0.02, peak
    assert peak > 4 * MU * KN * overlap                  # no friction cap while bonded
    assert counts[-1]["broken_shear"] == 1 and counts[-1]["broken_tension"] == 0
    after = pair[broken_at:]
    np.testing.assert_allclose(np.abs(after[:, 1]), MU * after[:, 0], rtol=1e-12)
    steps = np.arange(broken_at + 1, 1001)
    np.testing.assert_allclose(after[:, 0], KN * sliding_overlap(0.002, overlap, steps), rtol=1e-6)
    np.testing.assert_allclose(np.hypot(*forces.T), np.hypot(*pair.T), rtol=1e-12)
    # Pulled apart now, the broken contact carries no tension.
    lmp.commands_string(f"unfix slide\nfix pull two move linear {SPEED} 0 0\nrun 0")
    forces, _ = step_and_record(lmp, 300)
    assert forces[:, 0].min() <= 0.0 and forces[:, 0].max() <= 0.0
    np.testing.assert_array_equal(forces[-10:], 0.0)



def counter_rotating_disks(lmp, overlap, rolling, omega1=0.25):
    """Disks of 2 and 3 mm that roll on each other without sliding: at the contact point
    their surfaces move together, so only the rolling spring is loaded. Returns the
    rolling stiffness ks Rbar^2 and the relative angular velocity omega1 - omega2."""
    d1, d2 = 0.002, 0.003
    two_disks(lmp, d1, d2, -overlap, pair_coeff=f"* * rolling {rolling}")
    la, lb = d1 / 2 - overlap / 2, d2 / 2 - overlap / 2
    omega2 = -la / lb * omega1
    lmp.commands_string(f"set atom 1 omega 0 0 {omega1!r}\nset atom 2 omega 0 0 {omega2!r}\nrun 0")
    rbar = (d1 / 2) * (d2 / 2) / (d1 / 2 + d2 / 2)
    return KS * rbar ** 2, rbar, omega1 - omega2


def torques(lmp, steps):
    """Torque (z) on disks 1 and 2 after each of ``steps`` single steps."""
    out = []
    for _ in range(steps):
        lmp.command("run 1 pre no post no")
        out.append((force(lmp, 1)[1][2], force(lmp, 2)[1][2]))
    return np.array(out)


def test_rolling_moment_is_elastic_then_capped_at_mu_r_rbar_fn(lmp_with_plugin):
    lmp, library = lmp_with_plugin
    overlap, mu_r = 1.0e-7, 0.25                     # Fn = 10 N
    kr, rbar, spin = counter_rotating_disks(lmp, overlap, mu_r)
    cap = mu_r * rbar * KN * overlap                 # 1.5e-3 N m, reached after 200 steps
    moment = torques(lmp, 400)
    steps = np.arange(1, 401)
    expected = -np.minimum(kr * spin * DT * steps, cap)   # opposes disk 1's relative spin
    np.testing.assert_allclose(moment[:, 0], expected, rtol=1e-6, atol=1e-12 * cap)
    np.testing.assert_allclose(moment[:, 1], -moment[:, 0], rtol=1e-9)
    assert (expected > -cap).sum() > 150 and (expected == -cap).sum() > 150
    # Rolling without sliding loads no shear spring: the force stays along the centre line.
    f1 = force(lmp, 1)[0]
    assert f1[0] == pytest.approx(-KN * overlap, rel=1e-9) and abs(f1[1]) < 1e-9
    # Turned back, the spring unloads along the elastic slope (the moment is history,
    # not a function of the spin), through zero to the cap on the other side.
    lmp.commands_string(f"set atom 1 omega 0 0 {-0.25!r}\nset atom 2 omega 0 0 "
                        f"{(spin - 0.25)!r}")
    back = torques(lmp, 500)
    expected = np.minimum(-cap + kr * spin * DT * np.arange(1, 501), cap)
    np.testing.assert_allclose(back[:, 0], expected, rtol=1e-6, atol=1e-9 * cap)


def test_without_rolling_friction_disks_roll_freely(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    counter_rotating_disks(lmp, 1.0e-7, 0.0)
    moment = torques(lmp, 50)
    assert np.abs(moment).max() < 1e-15


def test_rolling_moment_needs_compression(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    kr, rbar, spin = counter_rotating_disks(lmp, 0.0, 0.5)   # touching, Fn = 0
    bond(lmp)                                                # a bond with no force
    moment = torques(lmp, 50)
    assert bond_counts(lmp)["intact"] == 1 and np.abs(moment).max() < 1e-15


def test_restart_keeps_the_rolling_moment_and_coefficient(lmp_with_plugin, tmp_path):
    lmp, _ = lmp_with_plugin
    overlap, mu_r = 1.0e-7, 0.25
    kr, rbar, spin = counter_rotating_disks(lmp, overlap, mu_r)
    torques(lmp, 100)                                # half way up the elastic branch
    lmp.command(f"write_restart {tmp_path / 'rolling.restart'}")
    before = torques(lmp, 300)
    lmp.command("clear")
    lmp.commands_string(f"""
atom_modify map array
newton off
read_restart {tmp_path / 'rolling.restart'}
comm_modify vel yes
neighbor 0.0005 bin
run 0
""")
    after = torques(lmp, 300)
    np.testing.assert_allclose(after, before, rtol=1e-12, atol=0)
    assert before[-1, 0] == pytest.approx(-mu_r * rbar * KN * overlap, rel=1e-9)

def test_bond_tolerance_is_relative_to_the_smaller_radius(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    # Gap 0.9 um: bonded with tolerance 0.01 of the 0.1 mm radius? 0.01 * 1e-4 = 1 um: yes.
    two_disks(lmp, 0.0002, 0.004, 0.9e-6)
    bond(lmp, tolerance=0.01)
    assert bond_counts(lmp)["intact"] == 1
    # The bond is force-free at the gap it was made at.
    np.testing.assert_array_equal(force(lmp, 1)[0], 0.0)


def test_bond_tolerance_rejects_a_gap_beyond_it(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.0002, 0.004, 1.1e-6)
    bond(lmp, tolerance=0.01)
    assert bond_counts(lmp)["created"] == 0


def test_bond_contacts_only_bonds_pairs_inside_the_group(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, -1e-8)
    bond(lmp, group="one")
    assert bond_counts(lmp)["created"] == 0


def test_bond_stretched_out_of_the_neighbor_list_is_counted_lost(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, 0.0)
    bond(lmp, tensile=1e9, shear=1e9)     # too strong to break before the skin is passed
    lmp.commands_string("fix pull two move linear 1.0 0 0\nrun 700")   # 0.7 mm > skin 0.5 mm
    counts = bond_counts(lmp)
    assert counts["lost"] == 1 and counts["broken"] == 1 and counts["intact"] == 0
    assert counts["broken_tension"] == 0
    np.testing.assert_array_equal(force(lmp, 1)[0], 0.0)


def test_plain_lammps_deck_bonds_and_reports_counts(tmp_path):
    """A deck run by the wheel's own `lmp`: plugin load, bond, thermo output of the counts."""
    lmp_exe = pathlib.Path(sys.executable).parent / "lmp"
    deck = tmp_path / "in.bonded"
    deck.write_text(DECK_HEAD + f"""
plugin load {plugin_path()}
newton off
region box block -0.01 0.01 -0.01 0.01 -0.5 0.5
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single 0.0019999 0 0
create_atoms 1 single 0.006 0 0
set group all diameter 0.002 density/disc 2700
pair_style linear/contactbond
pair_coeff * * kn 1e8 ks 5e7 mu 0.8
fix glue all bond/contacts tolerance 0.01 tensile 36 shear 36
run 0
unfix glue
thermo_style custom step f_cavein_contacts[1] f_cavein_contacts[2] f_cavein_contacts[3]
run 0
""")
    result = subprocess.run([str(lmp_exe), "-in", str(deck), "-log", "none"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()
    header = max(k for k, line in enumerate(lines) if line.split()[:1] == ["Step"])
    assert [float(v) for v in lines[header + 1].split()[1:]] == [1.0, 1.0, 0.0]


def chain_deck(path: pathlib.Path, n: int = 8) -> str:
    """A vertical chain of touching disks hanging from its fixed top disk."""
    d = np.linspace(0.0015, 0.0025, n)
    y = -np.concatenate([[0.0], np.cumsum((d[:-1] + d[1:]) / 2 - 1e-8)])
    write_disk_data(path, np.zeros(n) + 1e-6 * np.arange(n), y, d, (-0.01, 0.01, -0.05, 0.005))
    return f"""
read_data {path}
group top id 1
group hanging subtract all top
pair_style linear/contactbond
pair_coeff * * damping 0.3
neighbor 0.0005 bin
timestep {DT}
"""


def test_restart_keeps_the_bonds_and_the_trajectory(lmp_with_plugin, tmp_path):
    lmp, library = lmp_with_plugin
    dynamics = "fix move hanging nve/sphere disc\nfix g all gravity 500 vector 0 -1 0\nfix flat all enforce2d\n"
    lmp.commands_string(DECK_HEAD.replace("comm_modify", "newton off\ncomm_modify") + chain_deck(tmp_path / "chain.data"))
    bond(lmp, tolerance=0.01, tensile=1e3, shear=1e3)
    lmp.commands_string(dynamics + "run 300")
    before = sorted(zip(*(contact_records(lmp, library)[k].tolist() for k in ("i", "j", "bonded", "fs", "fn"))))
    counts_before = bond_counts(lmp)
    assert counts_before["intact"] == 7
    lmp.command(f"write_restart {tmp_path / 'chain.restart'}")
    lmp.command("run 500")
    ids = lmp.numpy.extract_atom("id")
    expected = lmp.numpy.extract_atom("x")[np.argsort(ids)].copy()
    lmp.command("clear")
    lmp.commands_string(f"""
atom_modify map array
newton off
read_restart {tmp_path / 'chain.restart'}
comm_modify vel yes
neighbor 0.0005 bin
group top id 1
group hanging subtract all top
""" + dynamics + "run 0")
    after = sorted(zip(*(contact_records(lmp, library)[k].tolist() for k in ("i", "j", "bonded", "fs", "fn"))))
    # Same pairs, bond states and shear forces; the normal force differs by its damping
    # term only (a set-up sees full-step velocities, a step half-step ones).
    assert [r[:4] for r in after] == [r[:4] for r in before]
    np.testing.assert_allclose([r[4] for r in after], [r[4] for r in before], rtol=0, atol=0.05)
    assert bond_counts(lmp)["created"] == 7 and bond_counts(lmp)["intact"] == 7
    lmp.command("run 500")
    ids = lmp.numpy.extract_atom("id")
    np.testing.assert_allclose(lmp.numpy.extract_atom("x")[np.argsort(ids)], expected, rtol=0, atol=1e-12)
    # Without its bonds the chain would have fallen by metres/s^2 * t^2: it still hangs.
    assert expected[-1][1] > -0.05


def hanging_chain_kinetic_energy(lmp, path, damping_fix):
    lmp.commands_string(DECK_HEAD.replace("comm_modify", "newton off\ncomm_modify") + chain_deck(path))
    bond(lmp, tolerance=0.01, tensile=1e3, shear=1e3)
    lmp.commands_string(f"""
fix move hanging nve/sphere disc
fix g all gravity 500 vector 0 -1 0
fix flat all enforce2d
{damping_fix}
run 3000
""")
    v, m = lmp.numpy.extract_atom("v"), lmp.numpy.extract_atom("rmass")
    assert bond_counts(lmp)["intact"] == 7
    energy = 0.5 * float(np.sum(m[:, None] * v[:, :2] ** 2))
    lmp.command("clear")
    return energy


def test_fix_damping_cundall_works_with_the_pair_style(lmp_with_plugin, tmp_path):
    lmp, _ = lmp_with_plugin
    free = hanging_chain_kinetic_energy(lmp, tmp_path / "chain.data", "")
    damped = hanging_chain_kinetic_energy(lmp, tmp_path / "chain.data",
                                          "fix calm all damping/cundall 0.7 0.7")
    # PFC's local damping 0.7 (Table 2) drains the chain's motion under the pair forces.
    assert free > 0 and damped < 0.05 * free, (free, damped)


def test_normal_damping_gives_the_restitution_of_a_linear_dashpot(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    beta = 0.2
    two_disks(lmp, 0.002, 0.002, 1e-8, pair_coeff=f"* * damping {beta}",
              extra="fix move all nve/sphere disc\nfix flat all enforce2d\ntimestep 1e-8")
    lmp.commands_string("velocity one set 0.01 0 0\nvelocity two set -0.01 0 0\nrun 5000")
    v = lmp.numpy.extract_atom("v")
    ids = lmp.numpy.extract_atom("id")
    restitution = (v[ids == 2][0][0] - v[ids == 1][0][0]) / 0.02
    expected = np.exp(-np.pi * beta / np.sqrt(1 - beta ** 2))
    # The no-tension cut ends the contact a little early: the rebound is slightly faster.
    assert expected < restitution < expected + 0.05


@pytest.mark.parametrize("command, message", [
    ("pair_coeff * * kn -1", r"kn must be > 0 \(force/distance\), got -1"),
    ("pair_coeff * * ks -5e7", "ks must be >= 0"),
    ("pair_coeff * * mu -0.1", "mu must be >= 0"),
    ("pair_coeff * * damping 1.5", r"damping must be in \[0, 1\]"),
    ("pair_coeff * * rolling -0.1", r"rolling must be >= 0 \(rolling friction coefficient\)"),
    ("pair_coeff * * colour red", "unknown pair_coeff keyword colour"),
    ("pair_coeff * * kn", "keyword kn needs a value"),
    ("pair_coeff * * kn stiff", "kn must be a finite number"),
    ("fix b all bond/contacts tolerance 0.1 tensile -36 shear 36", r"tensile must be >= 0 \(force, or stress with area\)"),
    ("fix b all bond/contacts tolerance 0.1 tensile 36 shear 36 area -1", r"area must be >= 0 \(the disks' thickness"),
    ("fix b all bond/contacts tolerance 0.1 tensile 36 shear -1", "shear must be >= 0"),
    ("fix b all bond/contacts tolerance -0.1 tensile 36 shear 36", "tolerance must be >= 0"),
    ("fix b all bond/contacts tolerance 0.1 tensile 36 shear 36 colour red", "unknown keyword colour"),
    ("fix b all bond/contacts tolerance 0.1 tensile 36", "expected fix ID group bond/contacts"),
])
def test_bad_arguments_name_the_argument_and_range(lmp_with_plugin, command, message):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, 0.0)
    with pytest.raises(Exception, match=message):
        lmp.command(command)


@pytest.mark.parametrize("setting, message", [
    ("pair_style linear/contactbond maxpartners 0", r"maxpartners must be a whole number in \[1, 1000\]"),
    ("pair_style linear/contactbond colour", "unknown pair_style keyword colour"),
])
def test_bad_pair_style_settings(lmp_with_plugin, setting, message):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, 0.0)
    with pytest.raises(Exception, match=message):
        lmp.command(setting)


def test_newton_pair_on_and_missing_ghost_velocities_are_refused(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, 0.0)
    lmp.command("newton on off")
    with pytest.raises(Exception, match="requires newton_pair off"):
        lmp.command("run 0")
    lmp.command("newton off")
    lmp.command("comm_modify vel no")
    with pytest.raises(Exception, match="comm_modify vel yes"):
        lmp.command("run 0")


def test_bond_contacts_needs_the_pair_style(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, 0.0)
    lmp.commands_string("pair_style granular\npair_coeff * * hooke 1e8 0.5 tangential linear_history 5e7 0.5 0.8")
    lmp.command("fix b all bond/contacts tolerance 0.1 tensile 36 shear 36")
    with pytest.raises(Exception, match="requires pair_style linear/contactbond"):
        lmp.command("run 0")


def test_too_many_partners_is_an_error_naming_maxpartners(lmp_with_plugin):
    lmp, _ = lmp_with_plugin
    two_disks(lmp, 0.002, 0.002, -1e-7)
    lmp.commands_string("create_atoms 1 single 0 0.00199 0\nset atom 3 diameter 0.002 density/disc 2700")
    lmp.command("pair_style linear/contactbond maxpartners 1")
    lmp.command("pair_coeff * *")
    with pytest.raises(Exception, match="raise the maxpartners keyword"):
        lmp.command("run 0")


@pytest.mark.mpi
def test_two_ranks_break_the_same_bonds_as_one(tmp_path):
    results = results_on_1_and_2_ranks(HERE / "mpi_bond_check.py", tmp_path)
    one, two = results[1], results[2]
    assert two["ranks"] == 2 and two["atoms_per_rank_min"] > 0
    assert two["bonds_across_ranks"] > 20, "no bond crossed the rank boundary: not a parallel test"
    assert one["counts"]["created"] == two["counts"]["created"] > 0
    assert 0 < one["counts"]["broken"] < one["counts"]["created"], "the load broke no or all bonds"
    assert two["counts"] == one["counts"]
    assert two["asymmetric_records"] == 0 and one["asymmetric_records"] == 0
    assert two["broken_across_ranks"] > 0, "no bond across the rank boundary broke"
    assert two["migrated"] > 50, "too few atoms changed rank: records did not travel"
    np.testing.assert_allclose(two["x"], one["x"], rtol=0, atol=1e-10)


@pytest.mark.mpi
def test_a_two_rank_restart_reads_back_in_serial_with_its_bonds(tmp_path, lmp_with_plugin):
    mpiexec = shutil.which("mpiexec", path=str(pathlib.Path(sys.executable).parent))
    out = tmp_path / "ranks2.json"
    run = subprocess.run([mpiexec, "-n", "2", sys.executable, str(HERE / "mpi_bond_check.py"),
                          str(tmp_path), str(out)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    two = json.loads(out.read_text())
    lmp, library = lmp_with_plugin
    lmp.commands_string(f"""
atom_modify map array
newton off
read_restart {tmp_path / 'bonded_bed_2.restart'}
comm_modify vel yes
run 0
""")
    counts = bond_counts(lmp)
    assert counts["created"] == two["counts"]["created"]
    assert counts["intact"] == two["counts"]["intact"] and counts["broken"] == two["counts"]["broken"]
    records = contact_records(lmp, library)
    assert records["i"].size == 2 * counts["intact"] and records["bonded"].all()
