"""The cost of ``examples/paper.toml`` from a ``bench/run`` result: particles, timestep, steps,
core-hours, and how to run it under ``mpiexec``.

The throughput is the measured one of bench_polydisperse's packed bed of the paper's disks
(0.25-2.5 mm, pair linear/contactbond bonded) under the leakage step's own walls and fused
pass (``fine/lean``; the bed stages' fixes, ``fine/bonded``, in results from before it), in
atom-steps per CPU second of one core. Particle count and timestep are the preset's own (cavein's packing draws
its disks before any LAMMPS work, so the count is exact); the bed build's steps are an upper
bound (settling ends early once the bed is at rest).
"""
from __future__ import annotations

import math
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"
RANKS = (16, 64, 256)


def paper_numbers() -> dict:
    """Particles, timestep and steps of the paper preset (no LAMMPS needed)."""
    from cavein.coupling.config.run import load_run_config
    from cavein.coupling.strata import bed
    from cavein.coupling.strata.packing import diameters_for_porosity

    config = load_run_config(PAPER)
    disks = diameters_for_porosity(config.strata, np.random.default_rng(config.strata.particles.seed)).size
    dt = config.timestep
    build_time = bed.EXPAND_TIME + bed.RELAX_TIME + bed.MAX_SETTLE_TIME + bed.STATIC_TIME
    return {"config": str(PAPER.relative_to(ROOT)), "disks": int(disks), "timestep_s": dt,
            "steps_per_interval": config.steps_per_interval, "intervals": config.intervals,
            "leakage_steps": config.steps_per_interval * config.intervals,
            "simulated_s": config.coupling.duration,
            "bed_build_steps_max": int(math.ceil(build_time / dt)), "bed_build_simulated_s_max": build_time}


def _median(results: dict, *keys):
    value = results["sections"]
    for key in keys:
        if not isinstance(value, dict) or key not in value:
            return None
        value = value[key]
    return value


def cost_model_markdown(results: dict) -> tuple[dict, str]:
    """(numbers, markdown section) of the paper preset's cost from ``results``."""
    paper = paper_numbers()
    # The leakage step's throughput (its plugin walls and fused pass, issue 18) where the
    # polydisperse section measured it, else the bed stages' (wall/gran walls, separate fixes).
    throughput = (_median(results, "polydisperse", "atom_steps_per_cpu_second", "fine/lean", "median")
                  or _median(results, "polydisperse", "atom_steps_per_cpu_second", "fine/bonded", "median"))
    coupled = _median(results, "coupled", "speed_coupled_over_uncoupled", "cpu", "median")
    per_atom = _median(results, "growth", "bed_resident_bytes_per_atom_slope")
    model = {"paper": paper, "atom_steps_per_core_second": throughput, "coupled_over_uncoupled": coupled}
    lines = ["## Cost model: `examples/paper.toml` (the paper's resolution)", ""]
    if throughput is None:
        lines.append("No throughput measured (the polydisperse section did not run): no estimate.")
        return model, "\n".join(lines) + "\n"
    fine_atoms = results["sections"]["polydisperse"]["beds"]["fine"]["atoms"]
    atom_steps = paper["disks"] * paper["leakage_steps"]
    build_atom_steps = paper["disks"] * paper["bed_build_steps_max"]
    # The coupling's share, measured on a 14k bed at 2,700 steps per interval, only shrinks at
    # 43,000 steps per interval (the flow grid is the same 40 x 33): dividing by it is an upper bound.
    slow = 1.0 / min(1.0, coupled) if coupled else 1.0
    leak_hours = atom_steps / throughput / 3600 * slow
    build_hours = build_atom_steps / throughput / 3600
    model.update(leakage_core_hours=leak_hours, bed_build_core_hours_max=build_hours,
                 memory_bytes=per_atom * paper["disks"] if per_atom else None)
    env = results["environment"]
    # The throughput's own run, which after `--merge` may be older than the file's last run.
    measured = results["sections"]["polydisperse"].get("section", {})
    started = measured.get("run_started_utc") or env["started_utc"]
    load = (measured.get("loadavg_before") or env["loadavg_1_5_15"])[0]
    lines += [
        f"From `bench/run` of {started} ({env['cpus']} cores, load {load:g}; "
        "see `bench/results.json`):", "",
        "| quantity | value | from |", "| --- | --- | --- |",
        f"| disks | {paper['disks']:,} | the preset's packing (0.25-2.5 mm, 800 x 660 mm, porosity 0.2) |",
        f"| timestep | {paper['timestep_s']:.3g} s | a fifth of sqrt(m_min/kn), m_min of a 0.25 mm disk |",
        f"| steps, leakage ({paper['simulated_s']:g} s) | {paper['leakage_steps']:,} "
        f"({paper['intervals']} intervals of {paper['steps_per_interval']:,}) | duration / timestep |",
        f"| steps, bed build (at most) | {paper['bed_build_steps_max']:,} | expansion, relaxation, settling <= 1 s, "
        "static phase <= 0.3 s |",
        f"| atom-steps, leakage | {atom_steps:.3g} | disks x steps |",
        f"| throughput | {throughput / 1e6:.2f} M atom-steps/s per core | packed 0.25-2.5 mm bed, bonded, "
        "the leakage step's walls and fused pass (bench_polydisperse `fine/lean`; the bed stages' fixes "
        "where that was not measured) |",
        f"| coupling factor | {slow:.3f} | 1 / (coupled/uncoupled speed), an upper bound here |",
        f"| core-hours, leakage | {leak_hours:,.0f} | atom-steps / throughput x coupling factor |",
        f"| core-hours, bed build (at most) | {build_hours:,.0f} | built once, reused from the cache |",
    ]
    if per_atom:
        lines.append(f"| memory | {per_atom * paper['disks'] / 2**20:,.0f} MiB in all | "
                     f"{per_atom / 1e3:.2f} kB per disk (bench_growth), plus ~100 MiB per rank |")
    lines += ["", "Wall time at ideal scaling (it is not: see below):", "",
              "| ranks | disks per rank | leakage wall time |", "| --- | --- | --- |"]
    for ranks in RANKS:
        lines.append(f"| {ranks} | {paper['disks'] // ranks:,} | {leak_hours / ranks:,.1f} h |")
    lines += [
        "",
        "Run it with LAMMPS's own MPI decomposition (every rank runs the Python driver; rank 0",
        "solves the 40 x 33 flow grid and broadcasts the pressure):",
        "",
        "```",
        "mpiexec -n 64 cavein run examples/paper.toml --out runs/paper --cache beds   # builds the bed once",
        "mpiexec -n 64 cavein run examples/paper.toml --out runs/paper --resume       # after a time limit",
        "```",
        "",
        f"What this does not know: the throughput is one core's, measured on {fine_atoms:,} disks on a",
        "shared 2-core machine; scaling past 2 ranks was not measured here. Short-range granular",
        "LAMMPS runs keep their per-core speed while each rank holds a few thousand disks; below that",
        "communication dominates, so 256 ranks (under 1,000 disks each) will fall well short of the",
        "ideal line. Once the cave empties part of the box, ranks there idle: `balance` /",
        "`fix balance` (not used by cavein's decks yet) would even them out. Snapshots and dumps",
        "(every 10 intervals) are not in the throughput.",
    ]
    return model, "\n".join(lines) + "\n"
