"""Cost of the two-way coupling in a leakage run, and its 2-rank speed-up.

The bed is bench_strata's (the paper's box and tunnel, ~14,000 bonded 4-8 mm disks, cached
under --cache), on the paper's 20 mm flow grid (40 x 33 cells), the opening open from the
start. One process holds two LAMMPS instances set up exactly as ``run_leakage`` does
(``strata_leak.in``, the wall opened, fix darcy/drag handed the first solved field):

* ``coupled``: every interval (0.01 s) the calls of ``run_leakage``'s loop, each timed on
  its own: solid fraction -> ``cell_fields`` (porosity, Kozeny-Carman) -> ``solve_flow``
  on rank 0 -> broadcast and ``set_pressure`` -> ``run`` of one interval;
* ``uncoupled``: ``run`` of the same steps, fix darcy/drag holding its first field.

Intervals alternate between the two (rotating order), so both see the same machine load;
the ratio of each repeat's pair is reported (median, spread). The per-interval records of
``run_leakage`` (speed check, soil mass, wall sector loads, layer settlement, bond counts,
drag) are timed on the coupled instance too, outside the ratio: they are not coupling work,
but they are paid every interval. Dumps are left out (their interval is set beyond the run).

The wrapper mode (default) runs this on 1 and 2 ranks (``--ranks-run`` under mpiexec) and
times ``run_leakage`` on examples/tiny.toml on 1 and 2 ranks (``--no-tiny`` skips it).

    python bench/bench_coupled.py [--cache DIR] [--repeats 5] [--out FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_strata import DEFAULT_CACHE, bench_bed, bench_config, run_json, timing_breakdown  # noqa: E402
from bench_json import emit  # noqa: E402

TINY = HERE.parent / "examples" / "tiny.toml"


def run_config():
    from cavein.coupling.config.run import CouplingSettings, RunConfig

    return RunConfig(strata=bench_config(), coupling=CouplingSettings(cell=0.02))


def start(config, bed, setup, comm, log: pathlib.Path, scratch: pathlib.Path, deck: str = "strata_leak.in"):
    """An instance set up as ``run_leakage`` sets it up, the wall open, the first field in
    (``deck``: ``strata_leak_regions.in`` for the leakage deck before issue 18's lean step)."""
    from cavein.coupling.lammps.decks import run_deck
    from cavein.coupling.engines.lammps import leak_variables, open_wall
    from cavein.coupling.lammps.plugin import DarcyDragFix
    from cavein.coupling.strata.bed import open_bed

    lmp, library = open_bed(config.strata, bed, log=log, comm=comm, setup=False)
    (scratch / "dumps").mkdir(exist_ok=True)   # the deck's dump writes step 0 regardless
    variables = leak_variables(config, setup, scratch, floor=bed.floor, ranks=1 if comm is None else comm.size)
    # No dumps or thermo output inside the timed intervals: only the step and the coupling.
    variables.update(bed=bed.at_rest, bed_format="restart", fresh="yes",
                     dump_every=10 ** 8, thermo_every=10 ** 8)
    run_deck(lmp, deck, variables)
    open_wall(lmp, config, deck="tunnel_wall_open.in" if deck == "strata_leak_regions.in" else "lean_wall_open.in")
    lmp.command("run 0 post no")
    fix = DarcyDragFix.attach(lmp, library, "water")
    hand_over(fix, setup, comm, config, {})
    lmp.command("run 200 pre yes post no")  # untimed: the first run's set-up
    return lmp, fix


def hand_over(fix, setup, comm, config, parts: dict) -> None:
    """One coupling step, as in ``run_leakage``, each part's wall time added to ``parts``."""
    from cavein.coupling.leakage.flow import cell_fields, solve_flow

    rank = 0 if comm is None else comm.rank
    t0 = time.perf_counter()
    solid = fix.solid_fraction()
    t1 = time.perf_counter()
    _, conductivity = cell_fields(setup, solid)
    t2 = time.perf_counter()
    if rank == 0:
        _, pressure = solve_flow(setup, conductivity, True, config.coupling.flow_method)
        pressure = np.ascontiguousarray(pressure)
    else:
        pressure = np.empty(setup.grid.shape)
    t3 = time.perf_counter()
    if comm is not None:
        comm.Bcast(pressure, root=0)
    fix.set_pressure(pressure)
    t4 = time.perf_counter()
    for name, seconds in (("solid_fraction", t1 - t0), ("cell_fields", t2 - t1),
                          ("solve_flow", t3 - t2), ("pressure_hand_over", t4 - t3)):
        parts.setdefault(name, []).append(seconds)


def records(lmp, fix, config, layers, comm) -> None:
    """``run_leakage``'s per-interval records (their values are not needed here)."""
    from cavein.coupling.lammps.contacts import bond_counts
    from cavein.coupling.leakage.monitor import layer_settlement
    from cavein.coupling.lammps.wall import wall_contacts
    from cavein.coupling.strata.sectors import sector_loads

    lmp.extract_compute("max_speed", 0, 0)
    lmp.extract_compute("soil_mass", 0, 0)
    lmp.extract_fix("inrush", 0, 0)
    sector_loads(config.strata.tunnel_geometry, *wall_contacts(lmp))
    layer_settlement(lmp, layers, comm)
    bond_counts(lmp)
    fix.total_drag()
    fix.atoms_outside()


def spread(values) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def ranks_run(args) -> dict:
    import cavein.coupling  # noqa: F401  (loads libmpi)
    from mpi4py import MPI

    from cavein.coupling.leakage.flow import flow_setup
    from cavein.coupling.leakage.monitor import pick_layers

    comm = MPI.COMM_WORLD
    _, bed, _ = bench_bed(args.cache, comm)
    config = run_config()
    setup = flow_setup(config, bed.porosity)
    logs = args.cache / "logs"
    scratch = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-coupled-")) if comm.rank == 0 else None
    scratch = pathlib.Path(comm.bcast(str(scratch), root=0))
    names = ("coupled", "uncoupled")
    runs = {n: start(config, bed, setup, comm, logs / f"coupled_{n}_{comm.size}ranks.log", scratch)
            for n in names}
    layers = pick_layers(runs["coupled"][0], config.strata, comm)
    steps = config.steps_per_interval
    wall = {n: [] for n in names}
    cpu = {n: [] for n in names}
    parts: dict[str, list[float]] = {}
    record_seconds = []
    for repeat in range(args.repeats):
        for name in names[:: 1 if repeat % 2 == 0 else -1]:
            lmp, fix = runs[name]
            comm.Barrier()
            t0, c0 = time.perf_counter(), time.process_time()
            if name == "coupled":
                hand_over(fix, setup, comm, config, parts)
            lmp.command(f"run {steps} pre no post no")
            c1 = time.process_time() - c0
            comm.Barrier()
            wall[name].append(time.perf_counter() - t0)
            cpu[name].append(comm.allreduce(c1, op=MPI.MAX))
            if name == "coupled":
                t0 = time.perf_counter()
                records(lmp, fix, config, layers, comm)
                record_seconds.append(time.perf_counter() - t0)
    # One more interval each with post yes: the logs end on LAMMPS' timing breakdown.
    for name in names:
        runs[name][0].command(f"run {steps} pre no post yes")
    atoms = {n: int(runs[n][0].get_natoms()) for n in names}
    for lmp, _ in runs.values():
        lmp.close()

    def ratio(times):
        return spread([u / c for c, u in zip(times["coupled"], times["uncoupled"])])

    interval = statistics.median(wall["coupled"])
    shares = {n: statistics.median(v) / interval for n, v in parts.items()}
    coupling_seconds = [sum(v[k] for v in parts.values()) for k in range(args.repeats)]
    return {
        "ranks": comm.size, "atoms_at_end": atoms, "atoms_at_start": bed.atoms,
        "grid": f"{setup.grid.nx} x {setup.grid.ny} cells of {setup.grid.dx * 1e3:g} mm",
        "steps_per_interval": steps, "intervals_per_case": args.repeats, "timestep_s": config.timestep,
        "interval_wall_seconds": {n: spread(wall[n]) for n in names},
        "interval_cpu_seconds_slowest_rank": {n: spread(cpu[n]) for n in names},
        "speed_coupled_over_uncoupled": {"wall": ratio(wall), "cpu": ratio(cpu)},
        "coupling_part_seconds_median": {n: statistics.median(v) for n, v in parts.items()},
        "coupling_part_share_of_interval_wall": shares,
        "coupling_share_of_interval_wall": spread([s / w for s, w in zip(coupling_seconds, wall["coupled"])]),
        "records_share_of_interval_wall": spread([s / w for s, w in zip(record_seconds, wall["coupled"])]),
        "atom_steps_per_wall_second": {n: bed.atoms * steps / statistics.median(wall[n]) for n in names},
        "lammps_timing_percent": {n: timing_breakdown(logs / f"coupled_{n}_{comm.size}ranks.log") for n in names},
    }


def tiny_run(args) -> dict:
    """``run_leakage`` on examples/tiny.toml, all of it (outputs included), on this process's ranks."""
    import cavein.coupling  # noqa: F401
    from mpi4py import MPI

    from cavein.coupling.leakage.run import run_leakage
    from cavein.coupling.config.run import load_run_config
    from cavein.coupling.strata.bed import build_bed

    comm = MPI.COMM_WORLD
    config = load_run_config(TINY)
    cache = args.cache / "tiny"
    build_bed(config.strata, cache, comm)   # built once, outside the timed run
    out = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-tiny-")) if comm.rank == 0 else None
    out = pathlib.Path(comm.bcast(str(out), root=0))
    comm.Barrier()
    t0 = time.perf_counter()
    run_leakage(config, out, cache=cache, comm=comm, progress=False)
    comm.Barrier()
    return {"ranks": comm.size, "intervals": config.intervals, "wall_seconds": time.perf_counter() - t0}


def launch(ranks: int, args, mode: str) -> dict:
    command = [sys.executable, __file__, mode, "--cache", str(args.cache), "--repeats", str(args.repeats)]
    return run_json(command, ranks)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=pathlib.Path, default=DEFAULT_CACHE)
    parser.add_argument("--repeats", type=int, default=5, help="intervals per case, alternated")
    parser.add_argument("--ranks-run", action="store_true", help="measure on this process's ranks")
    parser.add_argument("--tiny-run", action="store_true", help="time run_leakage on tiny.toml")
    parser.add_argument("--no-tiny", action="store_true")
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    args.cache = args.cache.resolve()
    args.cache.mkdir(parents=True, exist_ok=True)
    (args.cache / "logs").mkdir(exist_ok=True)

    if args.ranks_run or args.tiny_run:
        from mpi4py import MPI

        report = ranks_run(args) if args.ranks_run else tiny_run(args)
        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(report))
        return
    subprocess.run([sys.executable, "-c", "import sys, pathlib; sys.path.insert(0, %r); import cavein.coupling; "
                    "from bench_strata import bench_bed; bench_bed(pathlib.Path(%r))"
                    % (str(HERE), str(args.cache))], check=True, env=os.environ)
    runs = {"1": launch(1, args, "--ranks-run"), "2": launch(2, args, "--ranks-run")}
    report = {
        "benchmark": "two-way coupling cost in a leakage run, 1 and 2 MPI ranks",
        "target_speed_coupled_over_uncoupled_min": 0.9,
        "target_coupling_share_max": 0.02,
        "speed_coupled_over_uncoupled_wall_median": {k: r["speed_coupled_over_uncoupled"]["wall"]["median"]
                                                     for k, r in runs.items()},
        "coupling_share_median": {k: r["coupling_share_of_interval_wall"]["median"] for k, r in runs.items()},
        # Across processes: a ratio of medians, noisier than the in-run ratios.
        "speedup_2_over_1_ranks_coupled_wall": (runs["1"]["interval_wall_seconds"]["coupled"]["median"]
                                                / runs["2"]["interval_wall_seconds"]["coupled"]["median"]),
        "runs": runs,
    }
    if not args.no_tiny:
        tiny = {"1": launch(1, args, "--tiny-run"), "2": launch(2, args, "--tiny-run")}
        report["tiny_run_leakage"] = dict(tiny, speedup_2_over_1_ranks=tiny["1"]["wall_seconds"]
                                          / tiny["2"]["wall_seconds"])
    emit(report, args.out)


if __name__ == "__main__":
    main()
