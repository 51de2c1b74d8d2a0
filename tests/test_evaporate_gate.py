"""fix evaporate/gate: fix evaporate deletes only after a check found atoms in its region."""
from __future__ import annotations

import re

import lammps
import pytest

from cavein.coupling.lammps.plugin import load_plugin
from disk_beds import DECK_HEAD

DT = 1e-5           # s
SPEED = 1.0         # m/s: a disk moves 10 um per step


def instance(log):
    lmp = lammps.lammps(cmdargs=["-log", str(log), "-screen", "none", "-nocite"])
    load_plugin(lmp)
    return lmp


def row_of_disks(lmp, n, vx=0.0):
    """n disks of 2 mm, 4 mm apart along x, the last at 96.2 mm, moving at vx; the sink
    holds x > 0.1 m."""
    lmp.commands_string(DECK_HEAD + f"""
newton off
region box block -0.05 0.2 -0.01 0.01 -0.5 0.5
create_box 1 box
region sink block 0.1 INF INF INF INF INF
""")
    for k in range(n):
        lmp.command(f"create_atoms 1 single {0.0962 - 0.004 * (n - 1 - k)!r} 0 0")
    lmp.commands_string(f"""
set group all diameter 0.002 density/disc 2700
velocity all set {vx} 0 0
pair_style linear/contactbond
pair_coeff * *
neighbor 0.001 bin
neigh_modify every 1 delay 0 check yes
fix move all nve/sphere disc
timestep {DT}
thermo 1000000
""")


def neighbour_builds(log) -> list[int]:
    return [int(n) for n in re.findall(r"Neighbor list builds = (\d+)", log.read_text())]


def test_disks_entering_the_region_are_deleted_at_the_step_after_a_check(tmp_path):
    lmp = instance(tmp_path / "log.lammps")
    try:
        # The leading disk enters the sink at step 381, the next one 4 mm behind it at 781.
        row_of_disks(lmp, 26, vx=SPEED)
        lmp.commands_string("""
fix drain all evaporate 1 1000000000 sink 4927
fix gate all evaporate/gate 50 drain sink
""")
        lmp.command("run 400")      # found by the check at step 400, deleted at step 401
        assert lmp.get_natoms() == 26
        lmp.command("run 1")
        assert lmp.get_natoms() == 25
        assert lmp.extract_fix("drain", 0, 0) == 1.0
        lmp.command("run 399")      # to step 800: the second disk is found, not yet deleted
        assert lmp.get_natoms() == 25
        lmp.command("run 1")
        assert lmp.get_natoms() == 24 and lmp.extract_fix("drain", 0, 0) == 2.0
        assert lmp.extract_fix("gate", 0, 0) >= 2.0     # checks that found a disk
    finally:
        lmp.close()


def test_an_empty_region_costs_no_neighbour_rebuilds(tmp_path):
    builds = {}
    for case in ("gated", "ungated"):
        log = tmp_path / f"{case}.lammps"
        lmp = instance(log)
        try:
            row_of_disks(lmp, 20)       # at rest, nothing ever enters the sink
            if case == "gated":
                lmp.commands_string("fix drain all evaporate 1 1000000000 sink 4927\n"
                                    "fix gate all evaporate/gate 10 drain sink")
            else:
                lmp.command("fix drain all evaporate 10 1000000000 sink 4927")
            lmp.command("run 1000")
            assert lmp.get_natoms() == 20
        finally:
            lmp.close()
        builds[case] = neighbour_builds(log)[-1]
    assert builds["gated"] == 0
    assert builds["ungated"] >= 99      # fix evaporate forces one at every call


@pytest.mark.parametrize("line, message", [
    ("fix gate all evaporate/gate 0 drain sink", r"N must be a whole number of steps in \[1, 1e9\], got 0"),
    ("fix gate all evaporate/gate 2.5 drain sink", r"N must be a whole number of steps in \[1, 1e9\], got 2.5"),
    ("fix gate all evaporate/gate 10 drain", "expected fix ID group evaporate/gate N fix-ID region-ID"),
])
def test_bad_arguments_are_named(tmp_path, line, message):
    lmp = instance(tmp_path / "log.lammps")
    try:
        row_of_disks(lmp, 2)
        lmp.command("fix drain all evaporate 1 1000000000 sink 4927")
        with pytest.raises(Exception, match=message):
            lmp.command(line)
    finally:
        lmp.close()


@pytest.mark.parametrize("target, region, message", [
    ("nosuch", "sink", "no fix with ID nosuch"),
    ("move", "sink", "fix move is of style nve/sphere, not evaporate"),
    ("drain", "nosuch", "no region with ID nosuch"),
])
def test_the_gated_fix_and_region_must_exist(tmp_path, target, region, message):
    lmp = instance(tmp_path / "log.lammps")
    try:
        row_of_disks(lmp, 2)
        lmp.command("fix drain all evaporate 1 1000000000 sink 4927")
        lmp.command(f"fix gate all evaporate/gate 10 {target} {region}")
        with pytest.raises(Exception, match=message):
            lmp.command("run 0")
    finally:
        lmp.close()
