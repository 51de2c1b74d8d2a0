"""Step speed of the LIGGGHTS engine against the LAMMPS engine on the same bed at rest.

Both engines are started as the leakage run starts them (the closed tunnel wall, the flow
field of the bed handed to the drag), on one bed from ``build_bed`` (default: the tiny
example's, about 1,100 disks; ``--config`` another cohesionless config). Timed blocks of
``--steps`` steps alternate between three cases in one process:

* ``lammps``: ``LammpsEngine.advance`` (the plugin's drag at every step);
* ``liggghts``: ``LiggghtsEngine.advance`` as the coupled run uses it: runs of a
  hundredth of an interval, with the inrush check and the drag refreshed from Python
  between them (the child-process round trips included);
* ``liggghts_bare``: one ``run`` of the whole block in the LIGGGHTS child, drag held
  (LIGGGHTS's own speed, without the coupling's chunks).

Wall time is the measure (LIGGGHTS computes in a child process); the CPU seconds of both
processes are reported too. Ratios are taken within one repeat.

    python bench/bench_liggghts.py [--config examples/tiny.toml] [--steps 2000] [--repeats 5]
                                   [--cache DIR] [--out FILE]
"""
from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import tempfile
import time
from bench_json import emit  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_CACHE = pathlib.Path("/tmp/cavein-bench-beds")


def child_cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a running process (Linux /proc)."""
    fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start_engines(config, cache: pathlib.Path, scratch: pathlib.Path):
    from cavein.coupling.engines import open_engine
    from cavein.coupling.leakage.flow import cell_fields, flow_setup, solve_flow
    from cavein.coupling.strata.bed import build_bed

    bed = build_bed(config.strata, cache)
    setup = flow_setup(config, bed.porosity)
    engines = {}
    for name in ("lammps", "liggghts"):
        out = scratch / name
        (out / "dumps").mkdir(parents=True)
        engines[name] = open_engine(name, config=config, setup=setup, bed=bed, out=out, start_file=bed.at_rest,
                                    resume=False, comm=None)
    _, conductivity = cell_fields(setup, engines["lammps"].solid_fraction())
    _, pressure = solve_flow(setup, conductivity, False, config.coupling.flow_method)
    for engine in engines.values():
        engine.set_pressure(pressure)
        engine.advance(100)   # neighbour lists and set-up; not timed
    return bed, engines


def measure(args) -> dict:
    import dataclasses

    from cavein.coupling.config.run import load_run_config

    config = load_run_config(args.config)
    # Dumps and thermo only at the end of a long run: they are not what is measured.
    config = dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, snapshot_every=10 ** 4))
    with tempfile.TemporaryDirectory() as folder:
        bed, engines = start_engines(config, args.cache, pathlib.Path(folder))
        lammps, liggghts = engines["lammps"], engines["liggghts"]
        pid = liggghts.process.process.pid

        def bare(steps):
            liggghts.process.commands([f"run {steps} pre no post no"])
            liggghts._fetch()

        cases = {"lammps": lammps.advance, "liggghts": liggghts.advance, "liggghts_bare": bare}
        wall = {name: [] for name in cases}
        cpu = {name: [] for name in cases}
        for repeat in range(args.repeats):
            order = list(cases) if repeat % 2 == 0 else list(cases)[::-1]
            for name in order:
                t0, c0, k0 = time.perf_counter(), time.process_time(), child_cpu_seconds(pid)
                cases[name](args.steps)
                wall[name].append(time.perf_counter() - t0)
                cpu[name].append(time.process_time() - c0 + child_cpu_seconds(pid) - k0)
        atoms = len(liggghts.atoms["id"])
        for engine in engines.values():
            engine.close()

    def spread(values):
        return {"median": statistics.median(values), "min": min(values), "max": max(values)}

    def speeds(times):
        return spread([atoms * args.steps / t for t in times])

    def ratio(times, a, b):
        return spread([tb / ta for ta, tb in zip(times[a], times[b])])

    return {
        "config": str(args.config), "atoms": atoms, "timestep_s": config.timestep,
        "steps_per_block": args.steps, "blocks_per_case": args.repeats,
        "drag_refresh_steps_liggghts": liggghts.drag_every,
        "atom_steps_per_wall_second": {n: speeds(wall[n]) for n in cases},
        "atom_steps_per_cpu_second": {n: speeds(cpu[n]) for n in cases},
        "speed_liggghts_over_lammps": {"wall": ratio(wall, "liggghts", "lammps"),
                                       "cpu": ratio(cpu, "liggghts", "lammps")},
        "speed_liggghts_bare_over_lammps": {"wall": ratio(wall, "liggghts_bare", "lammps"),
                                            "cpu": ratio(cpu, "liggghts_bare", "lammps")},
        "speed_liggghts_over_liggghts_bare": {"wall": ratio(wall, "liggghts", "liggghts_bare")},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=pathlib.Path, default=HERE.parent / "examples" / "tiny.toml")
    parser.add_argument("--cache", type=pathlib.Path, default=DEFAULT_CACHE)
    parser.add_argument("--steps", type=int, default=2000, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=5, help="blocks per case, alternated")
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    args.cache = args.cache.resolve()
    args.cache.mkdir(parents=True, exist_ok=True)
    report = measure(args)
    emit(report, args.out)


if __name__ == "__main__":
    main()
