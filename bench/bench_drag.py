"""Cost of fix darcy/drag on a 20,000-disk pair granular bed, as a ratio in one run.

The same bed is stepped alternately with and without the fix, several times, so both
sides see the same machine load; the solid-fraction request, made once per coupling
interval, is timed on its own and spread over the interval's steps. Prints one JSON object.

    python bench/bench_drag.py [--atoms 20000] [--steps 1000] [--repeats 5]
"""
from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import sys
import tempfile
import time

import numpy as np

import coupling  # noqa: F401  (loads libmpi)
import lammps

from coupling.plugin import DarcyDragFix, load_plugin

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
from disk_beds import DECK_HEAD, write_disk_data  # noqa: E402

DT = 5e-7           # s, below the critical step of 1 mm disks with kn = 1e8 N/m
INTERVAL = 0.01     # s of coupling interval: steps between two solid-fraction requests


def dense_bed(n: int, seed: int = 3):
    """Disks of 1 to 2.5 mm on a hexagonal lattice of pitch 2.5 mm, touching under gravity."""
    pitch = 0.0025
    columns = int(np.sqrt(n * 2))
    rows = int(np.ceil(n / columns))
    j, i = np.divmod(np.arange(n), columns)
    x = (i + 0.5 * (j % 2) + 1) * pitch
    y = (j * np.sqrt(3) / 2 + 1) * pitch
    d = np.random.default_rng(seed).uniform(0.001, 0.0025, n)
    box = (0.0, (columns + 2) * pitch, 0.0, (rows + 2) * pitch)
    return x, y, d, box


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--atoms", type=int, default=20000)
    parser.add_argument("--steps", type=int, default=400, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=15, help="pairs of blocks, alternated")
    args = parser.parse_args()

    workdir = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-"))
    x, y, d, box = dense_bed(args.atoms)
    write_disk_data(workdir / "bed.data", x, y, d, box)
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    library = load_plugin(lmp)
    nx, ny = int(np.ceil(box[1] / 0.02)), int(np.ceil(box[3] / 0.02))
    lmp.commands_string(DECK_HEAD + f"""
read_data {workdir / 'bed.data'}
pair_style granular
pair_coeff * * hooke 1e8 0.5 tangential linear_history 5e7 0.5 0.8 damping mass_velocity
fix walls all wall/gran granular hooke 1e8 0.5 tangential linear_history 1e8 0.5 0.6 xplane {box[0]} {box[1]}
fix floor all wall/gran granular hooke 1e8 0.5 tangential linear_history 1e8 0.5 0.6 yplane {box[2]} NULL
fix move all nve/sphere disc
fix gravity all gravity 9.81 vector 0 -1 0
fix flat all enforce2d
neighbor 0.0005 bin
timestep {DT}
run 2000
""")
    steps_per_interval = max(1, int(round(INTERVAL / DT)))

    def timed_run(with_fix: bool) -> float:
        if with_fix:
            lmp.command(f"fix water all darcy/drag 0 0 0.02 0.02 {nx} {ny} hydrostatic 9810 {box[3]}")
            fix = DarcyDragFix.attach(lmp, library, "water")
        # A full setup outside the timed part: adding or removing a fix re-initialises.
        lmp.command("run 0 post no")
        start = time.perf_counter()
        lmp.command(f"run {args.steps} pre no post no")
        elapsed = time.perf_counter() - start
        if with_fix:
            start = time.perf_counter()
            fix.solid_fraction()
            solid_fraction_seconds.append(time.perf_counter() - start)
            lmp.command("unfix water")
            lmp.command("run 0 post no")
        return elapsed

    lmp.command("run 0")
    ratios, plain, coupled, solid_fraction_seconds = [], [], [], []
    for _ in range(args.repeats):
        # Alternate the order so that a drift in machine load favours neither side.
        if len(ratios) % 2:
            t_fix, t_plain = timed_run(True), timed_run(False)
        else:
            t_plain, t_fix = timed_run(False), timed_run(True)
        plain.append(t_plain)
        coupled.append(t_fix)
        ratios.append(t_fix / t_plain - 1.0)
    step_seconds = statistics.median(plain) / args.steps
    # One solid-fraction request per coupling interval, spread over its steps.
    per_step_share = statistics.median(solid_fraction_seconds) / steps_per_interval / step_seconds
    print(json.dumps({
        "benchmark": "fix darcy/drag overhead",
        "atoms": args.atoms, "steps": args.steps, "repeats": args.repeats,
        "seconds_without_fix_median": statistics.median(plain),
        "seconds_with_fix_median": statistics.median(coupled),
        "overhead_fraction_median": statistics.median(ratios),
        "overhead_fraction_min": min(ratios), "overhead_fraction_max": max(ratios),
        "solid_fraction_seconds_median": statistics.median(solid_fraction_seconds),
        "steps_per_coupling_interval": steps_per_interval,
        "solid_fraction_share_of_step": per_step_share,
        "total_overhead_fraction_median": statistics.median(ratios) + per_step_share,
        "target_overhead_fraction_max": 0.05,
        "atom_steps_per_second_without_fix": args.atoms * args.steps / statistics.median(plain),
    }, indent=2))


if __name__ == "__main__":
    main()
