"""Step speed of the strata bed, bonded and unbonded, on 1 and 2 MPI ranks, and its build time.

The bed is the paper's 800 x 660 mm box and tunnel with coarse disks (4 to 8 mm, RES 10.3:
about 14,000 disks), built once by ``build_bed`` into --cache and reused; the time of the
first build is kept in the cache (``bench_build.json``) and reported on every rerun.

One process holds two LAMMPS instances on that bed, both set up by ``strata_state.in``
(walls, tunnel, gravity, local damping, the same timestep): ``bonded`` from
``at_rest.restart`` (its bonds), ``unbonded`` from ``bed.data`` (the same disks, no bonds).
Timed blocks of steps alternate between them, so both see the same machine load; CPU time
of this process (on each rank: the slowest rank's) and wall time are reported, as medians
and spreads, and the ratios from blocks of one repeat. The wrapper mode (default) launches
this script on 1 and 2 ranks (``--ranks-run``) and puts both reports and the speed-ups in
one JSON object; ``--layout grid`` adds the same 2-rank run with ``processors * 1 1``
forced (the slab decomposition), issued before the deck's ``read_restart``.

    python bench/bench_strata.py [--cache DIR] [--steps 500] [--repeats 7] [--out FILE]
    mpiexec -n 2 python bench/bench_strata.py --ranks-run [--processors "* 1 1"]
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time
from bench_json import emit  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_CACHE = pathlib.Path("/tmp/cavein-bench-beds")
MPIEXEC = pathlib.Path(sys.executable).parent / "mpiexec"


def bench_config():
    """The paper's box and tunnel, disks coarse enough for ~14k of them (RES just above 10)."""
    from cavein.coupling.config.strata import Particles, StrataConfig

    return StrataConfig(particles=Particles(d_min=0.004, d_max=0.008))


def bench_bed(cache: pathlib.Path, comm=None):
    """The bench bed from ``cache`` (built on first use) and the seconds its first build took."""
    from cavein.coupling.strata.bed import build_bed, load_bed

    config = bench_config()
    folder = cache / f"bed-{config.bed_key()}"
    record = folder / "bench_build.json"
    built_here = load_bed(folder) is None
    start = time.perf_counter()
    bed = build_bed(config, cache, comm)
    seconds = time.perf_counter() - start
    if built_here and (comm is None or comm.rank == 0):
        ranks = 1 if comm is None else comm.size
        record.write_text(json.dumps({"build_wall_seconds": seconds, "ranks": ranks}))
    if comm is not None:
        comm.Barrier()
    # A bed built by something else than this script has no build time on record.
    build = json.loads(record.read_text()) if record.is_file() else {"build_wall_seconds": None, "ranks": None}
    return config, bed, build


def open_case(config, bed, source: str, comm, processors: str | None, log: pathlib.Path | None):
    """``open_bed``'s instance, with an optional ``processors`` layout before the box exists."""
    from cavein.coupling.lammps.decks import run_deck
    from cavein.coupling.strata.bed import model_variables, open_bed

    lmp, library = open_bed(config, bed, log=log, comm=comm, setup=False)
    if processors:
        # Must precede read_data/read_restart: the deck creates the box, so set it here.
        lmp.command(f"processors {processors}")
    path = bed.data if source == "data" else bed.at_rest
    run_deck(lmp, "strata_state.in", dict(model_variables(config), bed=path, bed_format=source))
    lmp.command("thermo_modify norm no")
    lmp.command("run 100")     # neighbour lists, contact records; not timed
    return lmp, library


def max_over_ranks(comm, value: float) -> float:
    """A step ends when the slowest rank is done: compare that rank's CPU time."""
    from mpi4py import MPI

    return comm.allreduce(value, op=MPI.MAX)


def timing_breakdown(log: pathlib.Path) -> dict[str, float]:
    """The share of each section in the last 'MPI task timing breakdown' of a LAMMPS log."""
    lines = log.read_text().splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith("MPI task timing breakdown")]
    if not starts:
        return {}
    shares = {}
    for line in lines[starts[-1] + 3:]:
        parts = [p.strip() for p in line.split("|")]
        if len(parts) < 6 or not parts[0]:
            break
        shares[parts[0]] = float(parts[5])   # %total
    return shares


def ranks_run(args) -> dict:
    """Measure on the ranks this process has (``MPI.COMM_WORLD``)."""
    import cavein.coupling  # noqa: F401  (loads libmpi)
    from mpi4py import MPI

    from cavein.coupling.lammps.contacts import bond_counts

    comm = MPI.COMM_WORLD
    config, bed, build = bench_bed(args.cache, comm)
    logs = args.cache / "logs"
    if comm.rank == 0:
        logs.mkdir(exist_ok=True)
    comm.Barrier()
    tag = f"{comm.size}ranks" + ("_" + args.processors.replace("*", "x").replace(" ", "") if args.processors else "")
    cases = {"bonded": "restart", "unbonded": "data"}
    instances = {name: open_case(config, bed, source, comm, args.processors,
                                 logs / f"strata_{name}_{tag}.log")[0]
                 for name, source in cases.items()}
    cpu = {name: [] for name in cases}
    wall = {name: [] for name in cases}
    for repeat in range(args.repeats):
        for name in list(cases)[:: 1 if repeat % 2 == 0 else -1]:
            comm.Barrier()
            t0, c0 = time.perf_counter(), time.process_time()
            instances[name].command(f"run {args.steps} pre no post no")
            c1 = time.process_time() - c0
            comm.Barrier()
            wall[name].append(time.perf_counter() - t0)
            cpu[name].append(max_over_ranks(comm, c1))
    # One last block with post yes, so that each log ends on LAMMPS' timing breakdown.
    for lmp in instances.values():
        lmp.command(f"run {args.steps} pre no post yes")
    counts = bond_counts(instances["bonded"])
    atoms = int(instances["bonded"].get_natoms())
    decomposition = list(instances["bonded"].extract_global("procgrid"))[:2]
    for lmp in instances.values():
        lmp.close()

    def speeds(times):
        values = [atoms * args.steps / t for t in times]
        return {"median": statistics.median(values), "min": min(values), "max": max(values)}

    def ratio(times):
        values = [u / b for b, u in zip(times["bonded"], times["unbonded"])]
        return {"median": statistics.median(values), "min": min(values), "max": max(values)}

    return {
        "ranks": comm.size, "processors": args.processors or "default (LAMMPS picks)",
        "procgrid": decomposition,
        "atoms": atoms, "bonds_intact": counts["intact"], "timestep_s": bed.timestep,
        "steps_per_block": args.steps, "blocks_per_case": args.repeats,
        "atom_steps_per_cpu_second": {n: speeds(cpu[n]) for n in cases},
        "atom_steps_per_wall_second": {n: speeds(wall[n]) for n in cases},
        "speed_bonded_over_unbonded": {"cpu": ratio(cpu), "wall": ratio(wall)},
        "lammps_timing_percent": {n: timing_breakdown(logs / f"strata_{n}_{tag}.log") for n in cases},
        "bed_build": build,
    }


def launch(ranks: int, args, processors: str | None = None) -> dict:
    command = [sys.executable, __file__, "--ranks-run", "--cache", str(args.cache),
               "--steps", str(args.steps), "--repeats", str(args.repeats)]
    if processors:
        command += ["--processors", processors]
    return run_json(command, ranks)


def run_json(command: list[str], ranks: int) -> dict:
    """Run ``command`` (under mpiexec when ``ranks`` > 1) and read the JSON it prints."""
    if ranks > 1:
        command = [str(MPIEXEC), "-n", str(ranks)] + command
    done = subprocess.run(command, capture_output=True, text=True, env=os.environ)
    if done.returncode:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=pathlib.Path, default=DEFAULT_CACHE)
    parser.add_argument("--steps", type=int, default=500, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=7, help="blocks per case, alternated")
    parser.add_argument("--ranks-run", action="store_true",
                        help="measure on this process's MPI ranks only (run under mpiexec)")
    parser.add_argument("--processors", default=None, help='a processors layout, e.g. "* 1 1"')
    parser.add_argument("--layout", action="store_true",
                        help='wrapper: also run 2 ranks with processors "* 1 1"')
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    args.cache = args.cache.resolve()
    args.cache.mkdir(parents=True, exist_ok=True)

    if args.ranks_run:
        report = ranks_run(args)
        from mpi4py import MPI

        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(report, indent=2))
        return
    # Build (or find) the bed first, serially, so that no timed run includes it.
    launch_build = [sys.executable, "-c",
                    "import sys, pathlib; sys.path.insert(0, %r); import cavein.coupling; "
                    "from bench_strata import bench_bed; bench_bed(pathlib.Path(%r))"
                    % (str(HERE), str(args.cache))]
    subprocess.run(launch_build, check=True, env=os.environ)
    runs = {"1": launch(1, args), "2": launch(2, args)}
    if args.layout:
        runs["2_slabs"] = launch(2, args, "* 1 1")

    def speedup(two, one, case, measure):
        return (runs[two][f"atom_steps_per_{measure}_second"][case]["median"]
                / runs[one][f"atom_steps_per_{measure}_second"][case]["median"])

    report = {
        "benchmark": "strata bed step speed, bonded vs unbonded, 1 and 2 MPI ranks",
        "bed_build_wall_seconds_first_build": runs["1"]["bed_build"]["build_wall_seconds"],
        "bed_build_ranks": runs["1"]["bed_build"]["ranks"],
        "target_speed_bonded_over_unbonded_min": 0.5,
        "speed_bonded_over_unbonded_cpu_median": {k: r["speed_bonded_over_unbonded"]["cpu"]["median"]
                                                  for k, r in runs.items()},
        # Across processes, not in one: a ratio of medians, noisier than the in-run ratios.
        "speedup_2_over_1_ranks_wall": {c: speedup("2", "1", c, "wall") for c in ("bonded", "unbonded")},
        "runs": runs,
    }
    if "2_slabs" in runs:
        report["speed_slabs_over_default_2_ranks_wall"] = {
            c: speedup("2_slabs", "2", c, "wall") for c in ("bonded", "unbonded")}
    emit(report, args.out)


if __name__ == "__main__":
    main()
