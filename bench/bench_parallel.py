"""2 MPI ranks against 1 on the DEM stage of a preset (default examples/quick.toml).

The instance is set up as ``run_leakage`` sets it up (bench_coupled's ``start``: the preset's
bonded bed at rest, ``strata_leak.in``, the wall open, fix darcy/drag holding the first solved
field) and runs blocks of one coupling interval each, without the coupling work in between:
the DEM stage alone. Two process counts cannot share one process, so the wrapper launches
the 1-rank and the 2-rank measurement alternately (--pairs times, 1 then 2, then 2 then 1,
...) and reports the ratio of each adjacent pair's median block wall times: neighbouring
launches see about the same machine load. Each launch leaves its LAMMPS log, whose last
block ends on LAMMPS' timing breakdown, in --cache/logs.

The preset's bed comes from --cache (built there on first use, serially, before any timing).

    python bench/bench_parallel.py [--config examples/quick.toml] [--cache DIR] [--pairs 3] [--blocks 3] [--inrush-every N]
    mpiexec -n 2 python bench/bench_parallel.py --ranks-run ...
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

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_strata import run_json, timing_breakdown  # noqa: E402
from bench_json import emit  # noqa: E402

QUICK = HERE.parent / "examples" / "quick.toml"


def ranks_run(args) -> dict:
    import cavein.coupling  # noqa: F401  (loads libmpi)
    from mpi4py import MPI

    from bench_coupled import start
    from cavein.coupling.leakage.flow import flow_setup
    from cavein.coupling.config.run import load_run_config
    from cavein.coupling.strata.bed import build_bed

    comm = MPI.COMM_WORLD
    config = load_run_config(args.config)
    bed = build_bed(config.strata, args.cache, comm)
    setup = flow_setup(config, bed.porosity)
    scratch = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-parallel-")) if comm.rank == 0 else None
    scratch = pathlib.Path(comm.bcast(str(scratch), root=0))
    log = args.cache / "logs" / f"parallel_{args.config.stem}_{comm.size}ranks_{args.tag}.log"
    lmp, _ = start(config, bed, setup, comm, log, scratch)
    steps = config.steps_per_interval
    if args.inrush_every:
        # The gate looks for disks in the tunnel every this many steps; a deletion forces a
        # neighbour rebuild (and an atom exchange between ranks).
        lmp.command("unfix inrush_gate")
        lmp.command(f"fix inrush_gate all evaporate/gate {args.inrush_every} inrush tunnel_inside")
        lmp.command("run 0 post no")
    wall, cpu = [], []
    for _ in range(args.blocks):
        comm.Barrier()
        t0, c0 = time.perf_counter(), time.process_time()
        lmp.command(f"run {steps} pre no post no")
        c1 = time.process_time() - c0
        comm.Barrier()
        wall.append(time.perf_counter() - t0)
        cpu.append(comm.allreduce(c1, op=MPI.MAX))
    lmp.command(f"run {steps} pre no post yes")     # untimed: the log ends on the breakdown
    procgrid = list(lmp.extract_global("procgrid"))[:2]
    atoms = int(lmp.get_natoms())
    lmp.close()     # flushes the log before it is read
    return {"ranks": comm.size, "procgrid": procgrid, "atoms": atoms, "steps_per_block": steps,
            "block_wall_seconds": wall, "block_cpu_seconds_slowest_rank": cpu,
            "atom_steps_per_wall_second": atoms * steps / statistics.median(wall),
            "lammps_timing_percent": timing_breakdown(log), "log": str(log)}


def cpu_jiffies() -> tuple[int, int] | None:
    """(stolen, total) CPU jiffies of the machine so far, from /proc/stat; None off Linux.

    On a virtual machine the hypervisor may run other guests on our cores ("steal"). Two
    ranks that synchronise every step both wait when either core is taken away, so the
    stolen share of each launch is reported next to its timing.
    """
    try:
        fields = pathlib.Path("/proc/stat").read_text().splitlines()[0].split()
    except OSError:
        return None
    values = [int(v) for v in fields[1:9]]     # user nice system idle iowait irq softirq steal
    return values[7], sum(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=pathlib.Path, default=QUICK)
    parser.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/cavein-bench-beds"))
    parser.add_argument("--pairs", type=int, default=3, help="1-rank/2-rank launch pairs")
    parser.add_argument("--blocks", type=int, default=3, help="timed intervals per launch")
    parser.add_argument("--ranks-run", action="store_true", help="measure on this process's ranks")
    parser.add_argument("--tag", default="0", help="names the launch's log")
    parser.add_argument("--inrush-every", type=int, default=None,
                        help="steps between looks for inrush (default: the deck's, a hundredth of an interval)")
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    if args.pairs < 1 or args.blocks < 1:
        parser.error(f"--pairs {args.pairs}, --blocks {args.blocks}: both must be >= 1")
    if args.inrush_every is not None and args.inrush_every < 1:
        parser.error(f"--inrush-every {args.inrush_every}: must be >= 1 step")
    args.cache = args.cache.resolve()
    args.config = args.config.resolve()
    (args.cache / "logs").mkdir(parents=True, exist_ok=True)
    if args.ranks_run:
        from mpi4py import MPI

        report = ranks_run(args)
        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(report))
        return
    # The bed first, serially, outside any timing.
    subprocess.run([sys.executable, "-c", "import cavein.coupling, pathlib; from cavein.coupling.config.run import "
                    "load_run_config; from cavein.coupling.strata.bed import build_bed; "
                    f"build_bed(load_run_config(pathlib.Path({str(args.config)!r})).strata, "
                    f"pathlib.Path({str(args.cache)!r}))"], check=True, env=os.environ)
    launches = []
    ratios = []
    for pair in range(args.pairs):
        runs = {}
        for ranks in ((1, 2) if pair % 2 == 0 else (2, 1)):
            command = [sys.executable, __file__, "--ranks-run", "--config", str(args.config),
                       "--cache", str(args.cache), "--blocks", str(args.blocks), "--tag", str(pair)]
            if args.inrush_every:
                command += ["--inrush-every", str(args.inrush_every)]
            before = cpu_jiffies()
            runs[ranks] = run_json(command, ranks)
            after = cpu_jiffies()
            if before and after and after[1] > before[1]:
                runs[ranks]["host_steal_fraction"] = (after[0] - before[0]) / (after[1] - before[1])
            launches.append(runs[ranks])
        ratios.append(statistics.median(runs[1]["block_wall_seconds"])
                      / statistics.median(runs[2]["block_wall_seconds"]))
    one = [r for r in launches if r["ranks"] == 1]
    two = [r for r in launches if r["ranks"] == 2]
    # The first block of a launch against the same block of its 1-rank neighbour: what two
    # ranks give before a sustained two-core load has run for long.
    first = [o["block_wall_seconds"][0] / t["block_wall_seconds"][0]
             for o, t in zip(one, two)]
    steal = {n: [r["host_steal_fraction"] for r in group if "host_steal_fraction" in r]
             for n, group in (("1", one), ("2", two))}
    report = {
        "benchmark": f"DEM stage of {args.config.name}, 2 MPI ranks vs 1 (alternating launches)",
        "target_speedup_min": 1.6,
        "speedup_2_over_1_ranks_wall": {"median": statistics.median(ratios), "min": min(ratios),
                                        "max": max(ratios), "pairs": ratios},
        "speedup_first_block": {"median": statistics.median(first), "min": min(first), "max": max(first)},
        "host_steal_fraction_median": {n: statistics.median(v) if v else None for n, v in steal.items()},
        "atoms": one[0]["atoms"], "steps_per_block": one[0]["steps_per_block"],
        "inrush_every_steps": args.inrush_every or "deck default",
        "procgrid_2_ranks": two[0]["procgrid"],
        "lammps_timing_percent": {"1": one[-1]["lammps_timing_percent"], "2": two[-1]["lammps_timing_percent"]},
        "launches": launches,
    }
    emit(report, args.out)


if __name__ == "__main__":
    main()
