"""``mpiexec -n 2 python break_modes.py SWEEP CASE SHARE BED_FOLDER OUT.jsonl``: how the bonds
of a bonded bed break in its rest.

Rebuilds the bonding of ``BED_FOLDER``'s unbonded restart (``bed.restart``) with the sweep
case's bonds at ``strata.bonds.weight_at_bonding = SHARE``, then 0.15 s of the rest under its
whole weight (viscous damping, no halt), and appends the bond counts (made, broken in tension
and in shear) after bonding and every 0.025 s to ``OUT.jsonl``. Nothing is written to the bed
folder. A one-change check of issue 32, point 6: bonded under the whole weight, or lightened
and loaded again.
"""
import dataclasses
import json
import pathlib
import sys

from mpi4py import MPI

import cavein.coupling  # noqa: F401  (loads libmpi before lammps)
from cavein.coupling.lammps.contacts import bond_counts
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.strata import bed as beds
from cavein.coupling.strata.bed import load_bed, open_bed
from cavein.coupling.study.sweep import load_sweep

comm = MPI.COMM_WORLD
sweep, name, share, folder, out = sys.argv[1], sys.argv[2], float(sys.argv[3]), pathlib.Path(sys.argv[4]), sys.argv[5]
strata = next(c for c in load_sweep(pathlib.Path(sweep)).cases if c.name == name).config.run.strata
config = dataclasses.replace(strata, bonds=dataclasses.replace(strata.bonds, weight_at_bonding=share))
bed = load_bed(folder)
variables = beds.bonding_variables(config, bed)
lmp, _ = open_bed(config, bed, comm=comm, setup=False)


def record(time_s: float) -> None:
    counts = bond_counts(lmp)
    if comm.rank == 0:
        with open(out, "a") as fh:
            fh.write(json.dumps(dict(case=name, weight_at_bonding=share, rest_s=time_s, **counts)) + "\n")


run_deck(lmp, "strata_bond.in", variables)
record(0.0)
run_deck(lmp, "strata_rest.in", variables)
lmp.command("unfix at_rest")
steps = int(0.025 / bed.timestep)
for k in range(1, 7):
    lmp.command(f"run {steps}")
    record(0.025 * k)
lmp.close()
