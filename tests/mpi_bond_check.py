"""Run by test_bonded_contact under mpiexec: a bonded bed loaded until some bonds break.

Writes, as JSON: bond counts, final positions, the number of bonds whose atoms sit on
different ranks (at bonding) and of those that broke, and the number of pair records
whose two copies (one per atom, maybe on different ranks) disagree in any bit.
"""
import json
import pathlib
import sys

import cavein.coupling  # noqa: F401
from mpi4py import MPI
import lammps
import numpy as np

from cavein.coupling.lammps.contacts import bond_counts, contact_records
from cavein.coupling.lammps.plugin import load_plugin
from disk_beds import DECK_HEAD, write_disk_data

workdir, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
comm = MPI.COMM_WORLD
data = workdir / "bonded_bed.data"
pitch, columns, rows = 0.002, 30, 16
if comm.rank == 0 and not data.exists():
    j, i = np.divmod(np.arange(columns * rows), columns)
    x = (i + 0.5 * (j % 2) + 1) * pitch
    y = (j * np.sqrt(3) / 2 + 1) * pitch
    d = pitch * np.random.default_rng(11).uniform(0.94, 1.0, x.size)
    write_disk_data(data, x, y, d, (0.0, (columns + 2) * pitch, 0.0, (rows + 2) * pitch))
comm.Barrier()

lmp = lammps.lammps(comm=comm, cmdargs=["-log", "none", "-screen", "none", "-nocite"])
library = load_plugin(lmp)
width = (columns + 2) * pitch
lmp.commands_string(DECK_HEAD + f"""
processors * 1 1
newton off
read_data {data}
pair_style linear/contactbond
pair_coeff * * damping 0.2
neighbor 0.0003 bin
timestep 2e-7
region grip_left block INF {0.25 * width} INF INF INF INF
region grip_right block {0.75 * width} INF INF INF INF INF
region left block INF {0.5 * width} INF INF INF INF
group base region grip_left
group lid region grip_right
group left region left
group right subtract all left
group free subtract all base lid
# Strong bonds within each half, weak ones across the middle, where the two ranks meet:
# the crack runs through the bonds that cross ranks.
fix glue_left left bond/contacts tolerance 0.08 tensile 50 shear 50
fix glue_right right bond/contacts tolerance 0.08 tensile 50 shear 50
run 0
unfix glue_left
unfix glue_right
fix glue_middle all bond/contacts tolerance 0.08 tensile 8 shear 8
run 0
unfix glue_middle
""")


def gather(records):
    return comm.allgather({key: value.tolist() for key, value in records.items()})


def owners():
    ids = lmp.numpy.extract_atom("id")[: lmp.extract_global("nlocal")]
    return {int(t): comm.rank for t in ids}


owner = {}
for part in comm.allgather(owners()):
    owner.update(part)
start = [r for part in gather(contact_records(lmp, library)) for r in zip(part["i"], part["j"], part["bonded"])]
across = {(i, j) for i, j, b in start if b and i < j and owner[i] != owner[j]}

lmp.commands_string("""
fix move free nve/sphere disc
fix pull lid move linear 0.02 0.005 0
fix flat all enforce2d
fix g all gravity 9.81 vector 0 -1 0
run 8000
""")
# Move the rank boundary: the atoms between the old and the new cut change rank and take
# their records along (pack_exchange / unpack_exchange); then load on.
before_balance = {}
for part in comm.allgather(owners()):
    before_balance.update(part)
if comm.size == 2:
    lmp.command("balance 1.0 x 0.3")
lmp.command("run 2000")
after_balance = {}
for part in comm.allgather(owners()):
    after_balance.update(part)
migrated = sum(1 for t in after_balance if after_balance[t] != before_balance[t])
counts = bond_counts(lmp)
lmp.command(f"write_restart {workdir / f'bonded_bed_{comm.size}.restart'}")
records = {}
for part in gather(contact_records(lmp, library)):
    for i, j, fn, fs, b in zip(part["i"], part["j"], part["fn"], part["fs"], part["bonded"]):
        records[(i, j)] = (fn, fs, b)
asymmetric = sum(1 for (i, j), value in records.items() if records.get((j, i)) != value)
bonded_now = {(i, j) for (i, j), value in records.items() if value[2]}
x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)[:, :2]
nlocal = comm.allgather(lmp.extract_global("nlocal"))
if comm.rank == 0:
    out.write_text(json.dumps({
        "ranks": comm.size, "counts": counts, "x": x.tolist(), "atoms_per_rank_min": min(nlocal),
        "bonds_across_ranks": len(across), "broken_across_ranks": len(across - bonded_now),
        "asymmetric_records": asymmetric, "migrated": migrated}))
lmp.close()
