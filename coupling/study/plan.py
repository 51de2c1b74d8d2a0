"""What a run will cost, before it starts: disks, steps, memory, core-hours, ranks.

Nothing here runs LAMMPS. The disk count is that of the packing (drawn from the preset's
seed before any DEM work) less the tunnel's core, by its share of the box's area (within
about 1 % of the bed's); the cost comes from a measured throughput in atom-steps
per second of one core, by default :data:`MEASURED`, or one read from a ``bench/run``
result or from a run on the host at hand (:func:`throughput_from_run`). Units: seconds,
bytes, core-hours.

Examples
--------
>>> import pathlib
>>> from cavein.coupling.config.run import load_run_config
>>> root = pathlib.Path(__file__).resolve().parents[2]
>>> plan = plan_run(load_run_config(root / "examples" / "tiny.toml"))
>>> plan.disks > 500, plan.suggested_ranks
(True, 1)
"""
from __future__ import annotations

import json
import math
import pathlib
import re
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.run import RunConfig
from cavein.coupling.strata import bed
from cavein.coupling.strata.packing import diameters_for_porosity, soil_area


@dataclass(frozen=True)
class Throughput:
    """Atom-steps per second of one core in the leakage step and in the bed stages (whose
    decks have the region walls and separate force fixes), where they were measured, and
    memory per disk."""

    atom_steps_per_core_second: float
    bytes_per_disk: float
    source: str
    bed_atom_steps_per_core_second: float | None = None

    @property
    def bed_rate(self) -> float:
        return self.bed_atom_steps_per_core_second or self.atom_steps_per_core_second


MEASURED = Throughput(
    atom_steps_per_core_second=12.8e6, bed_atom_steps_per_core_second=8.35e6, bytes_per_disk=1120.0,
    source="bench/run of 2026-12-17 (2-core host): a packed bonded bed of 0.25-2.5 mm disks, the "
           "leakage step's walls and fused pass (bench_polydisperse fine/lean, median; the bed "
           "stages' fixes: fine/bonded); 1.12 kB per disk (bench_growth)")
"""The throughput measured on these machines; ``cavein plan --bench FILE`` reads a newer one."""

BYTES_PER_RANK = 100 * 2 ** 20
"""Fixed memory of one rank (Python, LAMMPS, the flow solver), measured as about 100 MiB."""

DISKS_PER_RANK = 5_000
"""Below a few thousand disks per rank, halo communication costs more than the pair forces
save; the suggested rank count keeps at least this many on each."""


@dataclass(frozen=True)
class RunPlan:
    """The size and cost of one run of a config (per metre of tunnel, SI)."""

    disks: int
    timestep_s: float
    steps_per_interval: int
    intervals: int
    simulated_s: float
    porosity_cells: tuple[int, int]
    pressure_cells: tuple[int, int]
    bed_build_steps_max: int
    memory_bytes_one_rank: float
    core_hours_per_simulated_s: float
    core_hours_leakage: float
    core_hours_bed_max: float
    suggested_ranks: int
    throughput: Throughput

    def wall_hours_per_simulated_s(self, ranks: int) -> float:
        """At ideal scaling, which holds while each rank has :data:`DISKS_PER_RANK` or more."""
        return self.core_hours_per_simulated_s / ranks


def read_throughput(results_json: pathlib.Path) -> Throughput:
    """The throughput of a ``bench/run`` results file (``bench/results.json``)."""
    path = pathlib.Path(results_json)
    try:
        results = json.loads(path.read_text())
        sections = results["sections"]
        measured = sections["polydisperse"]["atom_steps_per_cpu_second"]
        # The leakage step's own throughput where measured (the lean step), else the bed's.
        rate = (measured.get("fine/lean") or measured["fine/bonded"])["median"]
        bed_rate = measured["fine/bonded"]["median"]
        per_disk = sections.get("growth", {}).get("bed_resident_bytes_per_atom_slope") or MEASURED.bytes_per_disk
        started = results.get("environment", {}).get("started_utc", "?")
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a bench/run result with a polydisperse throughput ({error})") from error
    return Throughput(float(rate), float(per_disk), f"{path} ({started})", float(bed_rate))


_LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)


def throughput_from_run(folder: pathlib.Path) -> Throughput:
    """The throughput a finished or stopped run reached on its own host: the median over the
    loops of its LAMMPS logs (``log.lammps`` and those of its resumes) of atom-steps per
    core-second. A median, so that an interval the run spent paused or crowded by other work
    does not set it. The loops leave out the flow solve and the output between intervals
    (about 4 % on the model test). The bed stages' rate is scaled from the run's by
    :data:`MEASURED`'s ratio."""
    folder = pathlib.Path(folder)
    rates = []
    for log in sorted(folder.glob("log*.lammps")):
        for seconds, procs, steps, atoms in _LOOP.findall(log.read_text(errors="replace")):
            if int(steps) > 0 and float(seconds) > 0:
                rates.append(float(atoms) * float(steps) / (float(seconds) * float(procs)))
    if not rates:
        raise ValueError(f"{folder}: no LAMMPS loop with steps in its log*.lammps (a run folder of "
                         "'cavein run' that ran at least one interval)")
    rate = float(np.median(rates))
    return Throughput(rate, MEASURED.bytes_per_disk, f"the run in {folder} (median of {len(rates)} loops)",
                      rate * MEASURED.bed_rate / MEASURED.atom_steps_per_core_second)


def plan_run(config: RunConfig, throughput: Throughput = MEASURED) -> RunPlan:
    """The plan of ``config``'s leakage run and bed build."""
    strata = config.strata
    drawn = int(diameters_for_porosity(strata, np.random.default_rng(strata.particles.seed)).size)
    # The packing fills the whole box; cutting the tunnel out of it deletes the disks inside
    # the wall (a crossed disk keeps its outer part): their share of the box's area, on average.
    core = math.pi * strata.tunnel_geometry.radius ** 2
    disks = int(round(drawn * (1.0 - core / soil_area(strata))))
    dt = config.timestep
    steps = config.steps_per_interval
    per_second = disks * steps / config.coupling.interval
    core_hours = per_second / throughput.atom_steps_per_core_second / 3600.0
    build_time = bed.EXPAND_TIME + bed.RELAX_TIME + bed.MAX_SETTLE_TIME + bed.STATIC_TIME
    build_steps = int(math.ceil(build_time / dt))
    box = strata.domain
    nx, ny = (math.ceil(length / config.coupling.cell - 1e-9) for length in (box.width, box.height))
    refine = config.coupling.refine
    return RunPlan(
        disks=disks, timestep_s=dt, steps_per_interval=steps, intervals=config.intervals,
        simulated_s=config.intervals * config.coupling.interval, porosity_cells=(nx, ny),
        pressure_cells=(nx * refine, ny * refine), bed_build_steps_max=build_steps,
        memory_bytes_one_rank=disks * throughput.bytes_per_disk + BYTES_PER_RANK,
        core_hours_per_simulated_s=core_hours,
        core_hours_leakage=core_hours * config.intervals * config.coupling.interval,
        core_hours_bed_max=disks * build_steps / throughput.bed_rate / 3600.0,
        suggested_ranks=max(1, disks // DISKS_PER_RANK), throughput=throughput)


def format_plan(plan: RunPlan, ranks: int | None = None) -> str:
    """The plan as the lines ``cavein plan`` prints."""
    ranks = ranks or plan.suggested_ranks
    lines = [
        f"disks                 {plan.disks:,}",
        f"timestep              {plan.timestep_s:.3g} s",
        f"steps per interval    {plan.steps_per_interval:,}",
        f"intervals             {plan.intervals:,} ({plan.simulated_s:g} s simulated)",
        f"porosity cells        {plan.porosity_cells[0]} x {plan.porosity_cells[1]}",
        f"pressure cells        {plan.pressure_cells[0]} x {plan.pressure_cells[1]}",
        f"memory                {plan.memory_bytes_one_rank / 2 ** 20:,.0f} MiB on one rank "
        f"(+{BYTES_PER_RANK / 2 ** 20:.0f} MiB per extra rank)",
        f"core-hours            {plan.core_hours_per_simulated_s:,.2f} per simulated second, "
        f"{plan.core_hours_leakage:,.1f} for the leakage run",
        f"bed build             at most {plan.core_hours_bed_max:,.1f} core-hours "
        f"({plan.bed_build_steps_max:,} steps; cached and reused)",
        f"suggested ranks       {plan.suggested_ranks} (at least {DISKS_PER_RANK:,} disks each)",
        f"wall time on {ranks:<4d}     {plan.wall_hours_per_simulated_s(ranks):,.2f} h per simulated second "
        "at ideal scaling",
        f"throughput            {plan.throughput.atom_steps_per_core_second / 1e6:.2f} M atom-steps/s "
        f"per core (bed stages {plan.throughput.bed_rate / 1e6:.2f} M), from {plan.throughput.source}",
    ]
    return "\n".join(lines)


def format_sweep_plan(plans: list[tuple[str, RunPlan]], ranks: int | None = None) -> str:
    """The plans of a sweep's cases, one line each, and their sum (the lines ``cavein plan``
    prints for a sweep file). The bed build is counted once for cases that share a bed's
    size and seed (a sweep caches and reuses it), as an upper bound."""
    ranks = ranks or max(plan.suggested_ranks for _, plan in plans)
    width = max(len(name) for name, _ in plans)
    lines = [f"{'case':<{width}}  {'disks':>8}  {'simulated':>9}  {'core-hours':>10}  wall on {ranks}"]
    for name, plan in plans:
        lines.append(f"{name:<{width}}  {plan.disks:>8,}  {plan.simulated_s:>8g} s  {plan.core_hours_leakage:>10,.2f}  "
                     f"{plan.core_hours_leakage / ranks:,.2f} h")
    beds = {(plan.disks, plan.bed_build_steps_max): plan.core_hours_bed_max for _, plan in plans}
    leakage = sum(plan.core_hours_leakage for _, plan in plans)
    lines += [f"all {len(plans)} cases: {leakage:,.1f} core-hours of leakage runs ({leakage / ranks:,.1f} h on {ranks} "
              f"at ideal scaling), at most {sum(beds.values()):,.1f} core-hours of bed build "
              f"({len(beds)} bed{'s' if len(beds) > 1 else ''})",
              f"throughput: {plans[0][1].throughput.atom_steps_per_core_second / 1e6:.2f} M atom-steps/s per core, "
              f"from {plans[0][1].throughput.source}"]
    return "\n".join(lines)


#: The tables that set a model's size; a config that sets none of their keys would run the
#: built-in defaults (the paper's box) without having asked for them.
SIZE_TABLES = ("domain", "particles")


def refuse_unsized(document: dict, config: RunConfig, source) -> None:
    """Refuse a config that sets no key of ``[strata.domain]`` or ``[strata.particles]``: it
    would run the built-in model (the paper's 800 x 660 mm box) for hours without having
    asked for it. The message names the defaults and what they cost (:func:`plan_run`).

    Examples
    --------
    >>> refuse_unsized({"strata": {"domain": {"width_mm": 800}}}, RunConfig(), "a.toml")
    >>> refuse_unsized({"coupling": {"duration_s": 0.1}}, RunConfig(), "a.toml")
    Traceback (most recent call last):
    ...
    ValueError: a.toml sets no key of [strata.domain] or [strata.particles]: ...
    """
    strata = document.get("strata") or {}
    if any(strata.get(table) for table in SIZE_TABLES):
        return
    plan = plan_run(config)
    box, particles = config.strata.domain, config.strata.particles
    raise ValueError(
        f"{source} sets no key of [strata.domain] or [strata.particles]: it would run the built-in "
        f"defaults, the paper's {box.width * 1e3:g} x {box.height * 1e3:g} mm box of "
        f"{particles.d_min * 1e3:g}-{particles.d_max * 1e3:g} mm disks ({plan.disks:,} disks, "
        f"{plan.core_hours_leakage:,.1f} core-hours for {plan.simulated_s:g} s of leakage run and at most "
        f"{plan.core_hours_bed_max:,.1f} core-hours of bed build; 'cavein plan' gives the details). Write the "
        "model's size to run it (e.g. [strata.domain] width_mm = 800), or start from examples/quick.toml")
