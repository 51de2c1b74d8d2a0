"""Step cost of pair linear/contactbond, bonded and unbonded, against pair granular.

One process holds one LAMMPS instance per case, each on its own copy of the same bed;
timed blocks of steps alternate between the cases (in rotating order) so that all see
the same machine load. Prints one JSON object with medians, spreads and ratios, of CPU and wall time.

Beds (both from bench_drag.dense_bed: ~20,000 disks on a 2.5 mm hexagonal lattice, in
the walls and gravity of bench_drag):
* ``touching``: every disk 2.5 mm, the lattice lowered onto the floor, so that every
  lattice neighbour touches (3 per atom, all bonded in the bonded case); unbonded,
  gravity presses about 1.9 contacts per atom shut: the contact network of a dense soil.
* ``dense_bed``: bench_drag's diameters (1 to 2.5 mm): few contacts; the literal bed of
  bench_drag, for our unbonded style against pair granular only.

    python bench/bench_bonded.py [--atoms 20000] [--steps 400] [--repeats 7]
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

from cavein.coupling.lammps.contacts import bond_counts
from cavein.coupling.lammps.plugin import load_plugin

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent / "tests")]
from bench_drag import DT, dense_bed  # noqa: E402
from disk_beds import DECK_HEAD, write_disk_data  # noqa: E402

PITCH = 0.0025
GRANULAR = "hooke 1e8 0.5 tangential linear_history 5e7 0.5 0.8 damping mass_velocity"
WALL = "granular hooke 1e8 0.5 tangential linear_history 1e8 0.5 0.6"

CASES = {
    # name: (bed, newton, pair commands, bonded)
    "touching/contactbond_bonded": ("touching", "off",
        "pair_style linear/contactbond\npair_coeff * * damping 0.2", True),
    "touching/contactbond_unbonded": ("touching", "off",
        "pair_style linear/contactbond\npair_coeff * * damping 0.2", False),
    "touching/granular_newton_on": ("touching", "on",
        f"pair_style granular\npair_coeff * * {GRANULAR}", False),
    "touching/granular_newton_off": ("touching", "off",
        f"pair_style granular\npair_coeff * * {GRANULAR}", False),
    "dense_bed/contactbond_unbonded": ("dense_bed", "off",
        "pair_style linear/contactbond\npair_coeff * * damping 0.2", False),
    "dense_bed/granular_newton_on": ("dense_bed", "on",
        f"pair_style granular\npair_coeff * * {GRANULAR}", False),
}


def write_beds(workdir: pathlib.Path, atoms: int) -> dict[str, tuple]:
    x, y, d, box = dense_bed(atoms)
    write_disk_data(workdir / "dense_bed.data", x, y, d, box)
    # Lowered by half a pitch, the bottom row rests on the floor: no fall before contact.
    write_disk_data(workdir / "touching.data", x, y - PITCH / 2, np.full(x.size, PITCH), box)
    return {"dense_bed": box, "touching": box}


def start(case: str, workdir: pathlib.Path, box) -> lammps.lammps:
    bed, newton, pair, bonded = CASES[case]
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    load_plugin(lmp)
    lmp.commands_string(DECK_HEAD + f"""
newton {newton}
read_data {workdir / (bed + '.data')}
{pair}
fix walls all wall/gran {WALL} xplane {box[0]} {box[1]}
fix floor all wall/gran {WALL} yplane {box[2]} NULL
fix move all nve/sphere disc
fix gravity all gravity 9.81 vector 0 -1 0
fix flat all enforce2d
neighbor 0.0005 bin
timestep {DT}
run 0
""")
    if bonded:
        # Table 2's 36 read as newtons; tolerance 1 % of the smaller radius.
        lmp.commands_string("fix glue all bond/contacts tolerance 0.01 tensile 36 shear 36\n"
                            "run 0\nunfix glue")
    lmp.command("run 200")
    lmp.command("run 0 post no")
    return lmp


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--atoms", type=int, default=20000)
    parser.add_argument("--steps", type=int, default=400, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=7, help="blocks per case")
    args = parser.parse_args()

    workdir = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-bonded-"))
    boxes = write_beds(workdir, args.atoms)
    instances = {case: start(case, workdir, boxes[CASES[case][0]]) for case in CASES}
    # Wall time and this process's CPU time per block: on a shared, loaded machine the
    # CPU time is the steadier measure of the work a step takes.
    seconds = {case: [] for case in CASES}
    cpu_seconds = {case: [] for case in CASES}
    order = list(CASES)
    for repeat in range(args.repeats):
        # Rotate the order so that a drift in machine load favours no case.
        shift = repeat % len(order)
        for case in (order[shift:] + order[:shift])[:: 1 if repeat % 2 == 0 else -1]:
            t0, c0 = time.perf_counter(), time.process_time()
            instances[case].command(f"run {args.steps} pre no post no")
            seconds[case].append(time.perf_counter() - t0)
            cpu_seconds[case].append(time.process_time() - c0)

    def rate(case, times):
        return args.atoms * args.steps / statistics.median(times[case])

    def ratio(a, b):
        """Median and spread of the per-repeat speed ratio a/b (same repeat: same load)."""
        out = {}
        for name, times in (("cpu", cpu_seconds), ("wall", seconds)):
            values = [tb / ta for ta, tb in zip(times[a], times[b])]
            out[name] = {"median": statistics.median(values), "min": min(values),
                         "max": max(values)}
        return out

    counts = {}
    for case, lmp in instances.items():
        if CASES[case][2].startswith("pair_style linear/contactbond"):
            c = bond_counts(lmp)
            counts[case] = {"bonds_per_atom": c["intact"] / args.atoms,
                            "contacts_per_atom": c["contacts"] / args.atoms,
                            "bonds_broken": c["broken"]}
    report = {
        "benchmark": "pair linear/contactbond step cost",
        "atoms": args.atoms, "steps": args.steps, "repeats": args.repeats, "timestep": DT,
        "cpu_seconds_median": {case: statistics.median(s) for case, s in cpu_seconds.items()},
        "cpu_seconds_min": {case: min(s) for case, s in cpu_seconds.items()},
        "cpu_seconds_max": {case: max(s) for case, s in cpu_seconds.items()},
        "wall_seconds_median": {case: statistics.median(s) for case, s in seconds.items()},
        "atom_steps_per_cpu_second": {case: rate(case, cpu_seconds) for case in CASES},
        "atom_steps_per_wall_second": {case: rate(case, seconds) for case in CASES},
        "speed_bonded_over_unbonded": ratio("touching/contactbond_bonded",
                                            "touching/contactbond_unbonded"),
        "target_speed_bonded_over_unbonded_min": 0.5,
        "speed_unbonded_over_granular_newton_on": ratio("touching/contactbond_unbonded",
                                                        "touching/granular_newton_on"),
        "speed_unbonded_over_granular_newton_off": ratio("touching/contactbond_unbonded",
                                                         "touching/granular_newton_off"),
        "speed_bonded_over_granular_newton_on": ratio("touching/contactbond_bonded",
                                                      "touching/granular_newton_on"),
        "dense_bed_speed_unbonded_over_granular": ratio("dense_bed/contactbond_unbonded",
                                                        "dense_bed/granular_newton_on"),
        "bed_state": counts,
    }
    for lmp in instances.values():
        lmp.close()
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
