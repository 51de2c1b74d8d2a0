"""Cost of fix darcy/drag on a 20,000-disk pair granular bed, as a ratio in one run.

Two LAMMPS instances in this process hold copies of the same bed, one with the fix and one
without; timed blocks of steps alternate between them (in rotating order), so both see the
same machine load, and the CPU time of this process is what is compared. The bed is a
hexagonal lattice of 2.5 mm disks resting on the floor, every lattice neighbour touching:
the contact network of a dense soil (with bench_drag's older 1-2.5 mm lattice few disks
touch and the pair cost is unrealistically low). The solid-fraction request, made once per
coupling interval, is timed on its own and spread over the interval's steps.

    python bench/bench_drag.py [--atoms 20000] [--steps 400] [--repeats 9]

Prints one JSON object.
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

import cavein.coupling  # noqa: F401  (loads libmpi)
import lammps

from cavein.coupling.lammps.plugin import DarcyDragFix, load_plugin

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
from disk_beds import DECK_HEAD, write_disk_data  # noqa: E402

DT = 5e-7           # s, below the critical step of 1 mm disks with kn = 1e8 N/m
INTERVAL = 0.01     # s of coupling interval: steps between two solid-fraction requests
PITCH = 0.0025      # m
WALL = "granular hooke 1e8 0.5 tangential linear_history 1e8 0.5 0.6"
GRANULAR = "hooke 1e8 0.5 tangential linear_history 5e7 0.5 0.8 damping mass_velocity"


def dense_bed(n: int, seed: int = 3):
    """Disks of 1 to 2.5 mm on a hexagonal lattice of pitch 2.5 mm (used by bench_bonded too)."""
    columns = int(np.sqrt(n * 2))
    rows = int(np.ceil(n / columns))
    j, i = np.divmod(np.arange(n), columns)
    x = (i + 0.5 * (j % 2) + 1) * PITCH
    y = (j * np.sqrt(3) / 2 + 1) * PITCH
    d = np.random.default_rng(seed).uniform(0.001, 0.0025, n)
    box = (0.0, (columns + 2) * PITCH, 0.0, (rows + 2) * PITCH)
    return x, y, d, box


def touching_bed(n: int):
    """The lattice of :func:`dense_bed` with every disk one pitch wide, resting on the floor."""
    x, y, _, box = dense_bed(n)
    return x, y - PITCH / 2, np.full(x.size, PITCH), box


def start(data: pathlib.Path, box, with_fix: bool):
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    library = load_plugin(lmp)
    nx, ny = int(np.ceil(box[1] / 0.02)), int(np.ceil(box[3] / 0.02))
    water = (f"fix water all darcy/drag 0 0 0.02 0.02 {nx} {ny} hydrostatic 9810 {box[3]}"
             if with_fix else "")
    lmp.commands_string(DECK_HEAD + f"""
read_data {data}
pair_style granular
pair_coeff * * {GRANULAR}
fix walls all wall/gran {WALL} xplane {box[0]} {box[1]}
fix floor all wall/gran {WALL} yplane {box[2]} NULL
fix move all nve/sphere disc
fix gravity all gravity 9.81 vector 0 -1 0
{water}
fix flat all enforce2d
neighbor 0.0005 bin
timestep {DT}
run 200
run 0 post no
""")
    fix = DarcyDragFix.attach(lmp, library, "water") if with_fix else None
    return lmp, fix


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--atoms", type=int, default=20000)
    parser.add_argument("--steps", type=int, default=400, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=9, help="blocks per case, alternated")
    args = parser.parse_args()

    workdir = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-"))
    x, y, d, box = touching_bed(args.atoms)
    write_disk_data(workdir / "bed.data", x, y, d, box)
    runs = {"without": start(workdir / "bed.data", box, False),
            "with": start(workdir / "bed.data", box, True)}
    cpu = {name: [] for name in runs}
    for repeat in range(args.repeats):
        order = list(runs) if repeat % 2 == 0 else list(runs)[::-1]
        for name in order:
            lmp, _ = runs[name]
            start_cpu = time.process_time()
            lmp.command(f"run {args.steps} pre no post no")
            cpu[name].append(time.process_time() - start_cpu)
    fix = runs["with"][1]
    solid = []
    for _ in range(args.repeats):
        start_cpu = time.process_time()
        fix.solid_fraction()
        solid.append(time.process_time() - start_cpu)
    ratios = [w / o - 1.0 for w, o in zip(cpu["with"], cpu["without"])]
    step_seconds = statistics.median(cpu["without"]) / args.steps
    steps_per_interval = int(round(INTERVAL / DT))
    solid_share = statistics.median(solid) / steps_per_interval / step_seconds
    print(json.dumps({
        "benchmark": "fix darcy/drag overhead (CPU time, alternating blocks)",
        "atoms": args.atoms, "steps_per_block": args.steps, "blocks_per_case": args.repeats,
        "cpu_seconds_without_fix_median": statistics.median(cpu["without"]),
        "cpu_seconds_with_fix_median": statistics.median(cpu["with"]),
        "overhead_fraction_median": statistics.median(ratios),
        "overhead_fraction_min": min(ratios), "overhead_fraction_max": max(ratios),
        "solid_fraction_cpu_seconds_median": statistics.median(solid),
        "steps_per_coupling_interval": steps_per_interval,
        "solid_fraction_share_of_step": solid_share,
        "total_overhead_fraction_median": statistics.median(ratios) + solid_share,
        "target_overhead_fraction_max": 0.05,
        "atom_steps_per_cpu_second_without_fix": args.atoms * args.steps / statistics.median(cpu["without"]),
    }, indent=2))


if __name__ == "__main__":
    main()
