"""Is a bed still consolidating? Compare two restarts of the same disks.

The level bed's settling (:mod:`cavein.coupling.strata.bed`) writes ``level.checkpoint.a`` and
``.b`` in turn; any two restarts of the same disks do. :func:`creep_report` says how far the
disks moved between them: the mean settlement of each band of height, and the rms speed of
the smaller and the larger half of the disks. A bed at rest moves by a fraction of a
micrometre; a consolidating one settles more the higher it lies. Units: m, s (printed in
um and m/s).

    python -m cavein.coupling.strata.creep CACHE/level-KEY/level.checkpoint.a CACHE/level-KEY/level.checkpoint.b

Examples
--------
>>> ids, r = np.arange(1, 5), np.array([1e-3, 2e-3, 1e-3, 2e-3])
>>> xy = np.array([[0.0, 0.01], [0.0, 0.02], [0.0, 0.06], [0.0, 0.07]])
>>> v = np.array([[0.0, -2e-3], [0.0, -1e-3], [0.0, -2e-3], [0.0, -1e-3]])
>>> before = DiskState(0, 1e-6, ids, xy, v, r)
>>> after = DiskState(1000, 1e-6, ids, xy - [[0, 1e-6], [0, 1e-6], [0, 3e-6], [0, 3e-6]], v, r)
>>> print("\\n".join(creep_report(before, after)))
steps 0 -> 1000 (0.001 s): mean settlement 2.00 um, rms speed 1.581e-03 m/s (smaller half 2.000e-03, larger half 1.000e-03)
      0-   50 mm:       2 disks, settlement     1.00 um, rms speed 1.58e-03 m/s
     50-  100 mm:       2 disks, settlement     3.00 um, rms speed 1.58e-03 m/s
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

from cavein.coupling.lammps.restart import read_restart_disks


@dataclass(frozen=True)
class DiskState:
    """The disks of one restart, sorted by id (SI units)."""

    step: int
    timestep: float
    ids: np.ndarray
    xy: np.ndarray
    velocity: np.ndarray
    radius: np.ndarray


def read_restart(path: str) -> DiskState:
    disks = read_restart_disks(path, ("id", "x", "v", "radius"))
    f = disks.fields
    order = np.argsort(f["id"])
    return DiskState(step=disks.step, timestep=disks.timestep, ids=f["id"][order], xy=f["x"][order, :2],
                     velocity=f["v"][order, :2], radius=f["radius"][order])


def creep_report(first: DiskState, second: DiskState, band: float = 0.05) -> list[str]:
    if first.step > second.step:
        first, second = second, first
    if not np.array_equal(first.ids, second.ids):
        raise ValueError("the two restarts hold different disks")
    moved = second.xy - first.xy
    elapsed = (second.step - first.step) * second.timestep
    speed2 = (second.velocity ** 2).sum(axis=1)
    small = second.radius < np.median(second.radius)
    lines = [f"steps {first.step} -> {second.step} ({elapsed:.4g} s): mean settlement "
             f"{-moved[:, 1].mean() * 1e6:.2f} um, rms speed {math.sqrt(speed2.mean()):.3e} m/s "
             f"(smaller half {math.sqrt(speed2[small].mean()):.3e}, larger half {math.sqrt(speed2[~small].mean()):.3e})"]
    top = first.xy[:, 1].max()
    for low in np.arange(0.0, top, band):
        inside = (first.xy[:, 1] >= low) & (first.xy[:, 1] < low + band)
        if inside.any():
            lines.append(f"  {low * 1e3:5.0f}-{(low + band) * 1e3:5.0f} mm: {inside.sum():7d} disks, settlement "
                         f"{-moved[inside, 1].mean() * 1e6:8.2f} um, rms speed "
                         f"{math.sqrt(speed2[inside].mean()):.2e} m/s")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first")
    parser.add_argument("second")
    parser.add_argument("--band-mm", type=float, default=50.0, help="height of a band (mm)")
    args = parser.parse_args()
    print("\n".join(creep_report(read_restart(args.first), read_restart(args.second), args.band_mm * 1e-3)))


if __name__ == "__main__":
    main()
