"""Run by test_balance under mpiexec: the leakage deck's fix balance on a bed whose cave has
emptied part of the box, as JSON.

On the tiny preset's bed at rest, the disks left of the tunnel's axis and above its centre
are deleted (a cave that has drained into the tunnel): the left rank then holds fewer disks.
``run 0`` then sets the forces up again: in MODE ``command`` after LAMMPS's ``balance``
command has shifted the subdomains with the deck's parameters (no disk moves). Then one
coupling interval runs, at whose last step the deck's fix balance rebalances (MODE ``fix``
and ``command``: threshold 1.1; ``off``: 1000, never). Usage: ``mpi_balance_check.py
WORKDIR OUT.json MODE BEDS`` (BEDS: the bed cache).
"""
import dataclasses
import json
import pathlib
import sys

import cavein.coupling  # noqa: F401
from mpi4py import MPI
import numpy as np

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.lammps import LammpsEngine
from cavein.coupling.leakage.flow import flow_setup
from cavein.coupling.strata.bed import build_bed

workdir, out, mode, beds = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), sys.argv[3], pathlib.Path(sys.argv[4])
threshold = 1000.0 if mode == "off" else 1.1
comm = MPI.COMM_WORLD
config = load_run_config(pathlib.Path(__file__).resolve().parents[1] / "examples" / "tiny.toml")
config = dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, balance_threshold=threshold))
bed = build_bed(config.strata, beds, comm)
setup = flow_setup(config, bed.porosity)
run = workdir / f"run-{comm.size}-{mode}"
if comm.rank == 0:
    (run / "dumps").mkdir(parents=True, exist_ok=True)
comm.Barrier()
engine = LammpsEngine.start(config=config, setup=setup, bed=bed, out=run, start_file=bed.at_rest, resume=False,
                            comm=comm)
try:
    ring = config.strata.tunnel_geometry
    engine.lmp.command(f"region cave block INF {ring.cx!r} {ring.cy!r} INF INF INF")
    engine.lmp.command("delete_atoms region cave")
    lmp = engine.lmp

    def state():
        x, y, fx, fy = engine.wall_contacts()
        return dict(imbalance=engine.rank_imbalance(), disks=int(lmp.get_natoms()),
                    wall_force=[float(fx.sum()), float(fy.sum())], wall_contacts=int(x.size),
                    drag=list(engine.drag_totals()[:2]), solid_fraction=float(np.sum(engine.solid_fraction())))

    before = state()
    if mode == "command":
        lmp.command(f"balance {threshold} shift xy 10 1.05")
    lmp.command("run 0 pre yes post no")
    set_up = state()
    engine.first_run = False
    engine.advance(config.steps_per_interval)
    after = state()
    after["max_speed"] = engine.max_speed()
finally:
    engine.close()
if comm.rank == 0:
    out.write_text(json.dumps({"ranks": comm.size, "mode": mode, "before": before, "set_up": set_up, "after": after}))
