"""Run by test_darcy_drag under mpiexec: drag and solid fraction of one bed, as JSON."""
import json
import pathlib
import sys

import cavein.coupling  # noqa: F401
from mpi4py import MPI
import lammps
import numpy as np

from cavein.coupling.lammps.plugin import DarcyDragFix, load_plugin
from disk_beds import DECK_HEAD, random_bed, write_disk_data

workdir, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
comm = MPI.COMM_WORLD
data = workdir / "mpi_bed.data"
if comm.rank == 0 and not data.exists():
    x, y, d = random_bed(4000, (0.005, 0.795, 0.005, 0.655), 0.001, 0.0025, seed=7)
    write_disk_data(data, x, y, d, (0.0, 0.8, 0.0, 0.66))
comm.Barrier()

lmp = lammps.lammps(comm=comm, cmdargs=["-log", "none", "-screen", "none", "-nocite"])
library = load_plugin(lmp)
# The grid leaves the right-most strip uncovered so that some atoms are outside it.
lmp.commands_string(DECK_HEAD + f"""
processors * 1 1
read_data {data}
fix water all darcy/drag 0 0 0.02 0.02 38 33
""")
fix = DarcyDragFix.attach(lmp, library, "water")
x, y = fix.grid.centres()
# A smooth non-linear field so that the bilinear gradient varies cell to cell.
fix.set_pressure(9810.0 * (0.9 - y) + 300.0 * np.sin(7.0 * x) * np.cos(5.0 * y))
lmp.command("run 0")
fraction = fix.solid_fraction()
drag, outside = fix.total_drag(), fix.atoms_outside()
counts = comm.allgather(lmp.extract_global("nlocal"))
if comm.rank == 0:
    out.write_text(json.dumps({
        "ranks": comm.size, "drag": list(drag), "outside": outside,
        "solid_fraction": fraction.ravel().tolist(), "atoms_per_rank_min": min(counts)}))
lmp.close()
