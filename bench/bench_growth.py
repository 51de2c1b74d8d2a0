"""Growth with the bed size: cost per simulated second and peak memory per disk.

The bed is bench_bonded's ``touching`` lattice (2.5 mm disks on a hexagonal lattice resting
on the floor, every neighbour bonded by ``fix bond/contacts``, pair linear/contactbond), at
--sizes disks (default 5,000, 20,000 and 80,000). One process holds all sizes; timed blocks
alternate between them (rotating order), each block holding about the same number of
atom-steps, so all sizes see the same machine load. The cost per simulated second is the CPU
time of a step over the timestep; the exponent b of cost = a N^b is fitted to the medians
(least squares in log-log; linear growth is b = 1). The same lattice under LAMMPS' own
pair granular, timed in the same rotation, gives the machine's own growth as a reference.

Peak memory is measured apart: one child process per size builds that bed alone, runs a
block and reports its peak resident size (``resource.getrusage``: ``ru_maxrss``) and how much
its resident size grew from before the bed to after the block. The per-disk figures are the
slopes of those against disks (the interpreter's and LAMMPS' fixed footprint is the intercept).

    python bench/bench_growth.py [--sizes 5000 20000 80000] [--atom-steps 4e6] [--repeats 5]
"""
from __future__ import annotations

import argparse
import json
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from bench_json import emit  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

CASE = "touching/contactbond_bonded"
# The same lattice under LAMMPS' own pair granular: how the machine alone (caches, memory)
# makes the cost per disk grow with the bed, the reference for cavein's exponent.
REFERENCE = "touching/granular_newton_on"


def open_bed(atoms: int, case: str = CASE):
    """A touching lattice of ``atoms`` disks (bench_bonded's bed and deck), ``case`` of bench_bonded."""
    from bench_bonded import start, write_beds

    workdir = pathlib.Path(tempfile.mkdtemp(prefix=f"cavein-bench-growth-{atoms}-"))
    boxes = write_beds(workdir, atoms)
    return start(case, workdir, boxes["touching"])


def resident_bytes() -> int:
    """This process's resident set size now (Linux: VmRSS of /proc/self/status)."""
    for line in pathlib.Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def memory_run(atoms: int, steps: int) -> dict:
    import cavein.coupling  # noqa: F401
    import lammps  # noqa: F401

    before = resident_bytes()
    lmp = open_bed(atoms)
    lmp.command(f"run {steps} pre no post no")
    natoms = int(lmp.get_natoms())
    held = resident_bytes() - before
    lmp.close()
    # Linux reports ru_maxrss in kilobytes.
    return {"atoms": natoms, "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
            "bed_resident_bytes": held}


def fit_power_law(n, cost) -> tuple[float, float]:
    """(a, b) of cost = a n^b, least squares in log-log."""
    b, log_a = np.polyfit(np.log(n), np.log(cost), 1)
    return float(np.exp(log_a)), float(b)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[5000, 20000, 80000])
    parser.add_argument("--atom-steps", type=float, default=4e6, help="atom-steps per timed block")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--memory-run", type=int, default=None, help="child: peak memory of one size")
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    if args.memory_run is not None:
        print(json.dumps(memory_run(args.memory_run, 50)))
        return
    if len(args.sizes) < 2 or min(args.sizes) < 100:
        parser.error(f"--sizes {args.sizes}: give at least two sizes, each >= 100 disks")

    from bench_drag import DT

    keys = [(case, n) for case in (CASE, REFERENCE) for n in args.sizes]
    instances = {(case, n): open_bed(n, case) for case, n in keys}
    atoms = {n: int(instances[(CASE, n)].get_natoms()) for n in args.sizes}
    steps = {n: max(10, int(args.atom_steps / atoms[n])) for n in args.sizes}
    cpu = {key: [] for key in keys}
    for repeat in range(args.repeats):
        shift = repeat % len(keys)
        for case, n in (keys[shift:] + keys[:shift])[:: 1 if repeat % 2 == 0 else -1]:
            c0 = time.process_time()
            instances[(case, n)].command(f"run {steps[n]} pre no post no")
            cpu[(case, n)].append((time.process_time() - c0) / steps[n])
    for lmp in instances.values():
        lmp.close()
    per_second = {n: statistics.median(cpu[(CASE, n)]) / DT for n in args.sizes}
    reference = {n: statistics.median(cpu[(REFERENCE, n)]) / DT for n in args.sizes}
    a, b = fit_power_law([atoms[n] for n in args.sizes], [per_second[n] for n in args.sizes])
    _, b_ref = fit_power_law([atoms[n] for n in args.sizes], [reference[n] for n in args.sizes])
    cpu = {n: cpu[(CASE, n)] for n in args.sizes}

    memory = [json.loads(subprocess.run([sys.executable, __file__, "--memory-run", str(n)], check=True,
                                        capture_output=True, text=True).stdout) for n in args.sizes]
    slope, intercept = np.polyfit([m["atoms"] for m in memory], [m["peak_rss_bytes"] for m in memory], 1)
    held = np.polyfit([m["atoms"] for m in memory], [m["bed_resident_bytes"] for m in memory], 1)[0]
    report = {
        "benchmark": "growth with bed size (bonded touching lattice, pair linear/contactbond)",
        "timestep_s": DT, "blocks_per_size": args.repeats, "steps_per_block": steps,
        "atoms": atoms,
        "cpu_seconds_per_simulated_second": {
            n: {"median": per_second[n], "min": min(cpu[n]) / DT, "max": max(cpu[n]) / DT} for n in args.sizes},
        "atom_steps_per_cpu_second": {n: atoms[n] / statistics.median(cpu[n]) for n in args.sizes},
        "power_law_exponent": b, "power_law_prefactor": a,
        "reference": {"case": REFERENCE, "power_law_exponent": b_ref,
                      "atom_steps_per_cpu_second": {n: atoms[n] / (reference[n] * DT) for n in args.sizes}},
        "peak_memory": memory,
        "peak_memory_bytes_per_atom_slope": float(slope),
        "peak_memory_fixed_bytes_intercept": float(intercept),
        # The peak can be set by the imports, before the bed exists: the growth of the resident
        # size across building and running the bed is the steadier per-disk figure.
        "bed_resident_bytes_per_atom_slope": float(held),
    }
    emit(report, args.out)


if __name__ == "__main__":
    main()
