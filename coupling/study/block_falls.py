"""Blocks of bonded soil followed from a cave's roof to where they land.

A falling block can load the lining only if it lands on it. For a run with a dump and a
snapshot every coupling interval, this finds the bonded clusters of at least ``min_disks``
disks that start to move down (each disk faster than ``speed``, 0.025 m/s unless told: a
mass that sags onto the soil below it is followed as well as one that falls free) and
follows each one, dump by dump, until its centre of mass has slowed to a fifth of its
fastest (it has landed) or the dumps end. For each block it gives its mass, the fall height
and speed, how much of it is still one bonded piece, and where it lands: the gap between its
lowest disk and the lining (zero or less: on the lining; more: on that much soil) and the
sector there. Against it, the blow it could give and the one the wall measured: the block's
momentum m v delivered to one 30 deg sector over 5 ms without rebound, and that sector's
largest 5 ms mean in the 20 ms around the landing over its median in the 20 ms before.
Lengths m, masses kg per metre of tunnel, pressures kPa, times s.

    python -m cavein.coupling.study.block_falls RUN_DIR [--min-disks 20] [--speed 0.025] [--out FILE.json]

Examples
--------
Twenty-five bonded disks fall under gravity from rest for 0.2 s and stop on the lining:

>>> from cavein.coupling.geometry.tunnel import TunnelGeometry
>>> tunnel = TunnelGeometry(cx=0.0, cy=0.0, radius=0.1)
>>> gx, gy = np.meshgrid(np.arange(5) * 0.004, np.arange(5) * 0.004)
>>> ids, r = np.arange(1, 26), np.full(25, 0.002)
>>> pairs = [(a, b) for a in ids for b in ids if a < b and (b - a == 1 and a % 5 or b - a == 5)]
>>> def frame(t):
...     drop = 0.5 * 4.0 * min(t, 0.2) ** 2
...     return Frame(t, ids, gx.ravel() - 0.008, gy.ravel() + 0.102 + 0.08 - drop, r, pairs)
>>> frames = [frame(0.01 * k) for k in range(31)]
>>> [block] = follow_blocks(frames, tunnel, density=2700.0, speed=0.15)
>>> block.disks, round(block.peak_speed_m_s, 2), round(block.fall_height_m, 3), block.on_lining
(25, 0.78, 0.077, True)
>>> round(block.landing_deg), block.bonded_share_landed
(0, 1.0)
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
from dataclasses import asdict, dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from cavein.coupling.leakage.moments import SECTOR_DEG, SECTORS
from cavein.coupling.study.impact_sampling import running_mean_peak

LANDED_SPEED_SHARE = 0.2
BLOW_S = 0.005
WINDOW_S = 0.02


@dataclass(frozen=True)
class Frame:
    """The disks of one dump (ids sorted) and the bonded pairs of its snapshot."""

    time_s: float
    ids: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    bonds: list  #: (id, id) pairs


@dataclass(frozen=True)
class BlockFall:
    started_s: float            #: the dump at which its disks were first seen dropping
    landed_s: float | None      #: None: still moving at the last dump
    disks: int
    mass_kg_per_m: float
    peak_speed_m_s: float       #: of its centre of mass, between two dumps
    fall_height_m: float        #: its centre of mass, from start to landing (or the last dump)
    bonded_share_landed: float  #: of its disks, those in its largest bonded piece at landing
    landing_deg: float          #: angle from the crown (clockwise) of its disk nearest the lining
    gap_to_lining_m: float      #: from that disk's surface to the lining (<= 0: touching)
    on_lining: bool
    into_tunnel: bool           #: its centre of mass inside the tunnel circle at the end
    sector_deg: float           #: the 30 deg sector under the landing
    blow_bound_kpa: float       #: m v spread over that sector for 5 ms, no rebound
    measured_rise_kpa: float = math.nan  #: the sector's largest 5 ms mean over its load before


def _clusters(members: np.ndarray, bonds) -> list[np.ndarray]:
    index = {int(k): n for n, k in enumerate(members)}
    pairs = [(index[a], index[b]) for a, b in bonds if a in index and b in index]
    rows, cols = (np.array(pairs).T if pairs else (np.zeros(0, int), np.zeros(0, int)))
    graph = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(members.size, members.size))
    count, label = connected_components(graph, directed=False)
    return [members[label == k] for k in range(count)]


def _largest_piece(members: np.ndarray, bonds) -> int:
    return max((piece.size for piece in _clusters(members, bonds)), default=0)


def _where(frame: Frame, members: np.ndarray) -> np.ndarray:
    at = np.clip(np.searchsorted(frame.ids, members), 0, max(0, frame.ids.size - 1))
    return at[frame.ids[at] == members] if frame.ids.size else at[:0]


def follow_blocks(frames: list[Frame], tunnel, density: float, speed: float = 0.025, min_disks: int = 20) -> list[BlockFall]:
    """The blocks of at least ``min_disks`` bonded disks that move down faster than ``speed``
    over ``frames`` (evenly spaced)."""
    taken: set[int] = set()
    found = []
    for k in range(len(frames) - 1):
        first, second = frames[k], frames[k + 1]
        drop = speed * (second.time_s - first.time_s)
        at = _where(second, first.ids)
        present = np.isin(first.ids, second.ids)
        dropping = np.zeros(first.ids.size, dtype=bool)
        dropping[present] = first.y[present] - second.y[at] > drop
        bonded = [(int(a), int(b)) for a, b in first.bonds]
        for members in _clusters(first.ids[dropping], bonded):
            if members.size < min_disks or np.isin(members, list(taken)).mean() > 0.5:
                continue
            taken.update(int(m) for m in members)
            found.append(_follow(frames[k:], members, tunnel, density))
    return found


def _follow(frames: list[Frame], members: np.ndarray, tunnel, density: float) -> BlockFall:
    start = frames[0]
    at = _where(start, members)
    mass = density * math.pi * start.radius[at] ** 2

    def centre(frame: Frame) -> tuple[float, float] | None:
        here = _where(frame, members)
        if here.size < 0.5 * members.size:
            return None  # most of it has left the domain (into the tunnel, out of the dumps)
        w = density * math.pi * frame.radius[here] ** 2
        return float(np.average(frame.x[here], weights=w)), float(np.average(frame.y[here], weights=w))

    path = [centre(start)]
    peak, landed, last = 0.0, None, 0
    for k in range(1, len(frames)):
        point = centre(frames[k])
        if point is None:
            break
        path.append(point)
        last = k
        speed = math.dist(path[-1], path[-2]) / (frames[k].time_s - frames[k - 1].time_s)
        peak = max(peak, speed)
        if peak > 0 and speed < LANDED_SPEED_SHARE * peak and path[-1][1] < path[0][1]:
            landed = k
            break
    end = frames[landed if landed is not None else last]
    here = _where(end, members)
    gap = np.hypot(end.x[here] - tunnel.cx, end.y[here] - tunnel.cy) - tunnel.radius - end.radius[here]
    nearest = int(np.argmin(gap))
    angle = float(tunnel.angle_of(end.x[here][nearest], end.y[here][nearest]))
    sector = (int(round(angle / SECTOR_DEG)) % SECTORS) * SECTOR_DEG
    arc = tunnel.radius * math.radians(SECTOR_DEG)
    total = float(mass.sum())
    return BlockFall(
        started_s=start.time_s, landed_s=end.time_s if landed is not None else None,
        disks=int(members.size), mass_kg_per_m=total, peak_speed_m_s=peak,
        fall_height_m=path[0][1] - path[-1][1],
        bonded_share_landed=_largest_piece(end.ids[here], [(int(a), int(b)) for a, b in end.bonds]) / members.size,
        landing_deg=angle, gap_to_lining_m=float(gap[nearest]), on_lining=bool(gap[nearest] <= 0.1 * end.radius[here][nearest]),
        into_tunnel=bool(tunnel.contains(*path[-1])), sector_deg=float(sector),
        blow_bound_kpa=total * peak / (arc * BLOW_S) / 1e3)


def measured_rise(time_s, sector_kpa, landed_s: float, period_s: float) -> float:
    """The largest 5 ms mean of one sector's samples within ``period_s`` before and
    ``WINDOW_S`` after ``landed_s``, over their median in the ``WINDOW_S`` before that."""
    t, p = np.asarray(time_s, float), np.asarray(sector_kpa, float)
    lo, hi = landed_s - period_s, landed_s + WINDOW_S
    before = (t < lo) & (t >= lo - WINDOW_S)
    if ((t >= lo) & (t <= hi)).sum() < 2 or not before.any():
        return math.nan
    peak = running_mean_peak(t, p, 0.5 * (lo + hi), BLOW_S, search_s=0.5 * (hi - lo))
    return float(peak - np.median(p[before]))


def read_frames(folder: pathlib.Path, start_s: float = 0.0, end_s: float = math.inf) -> tuple[list[Frame], object]:
    """The dumps of the run in ``folder`` between ``start_s`` and ``end_s`` that have a snapshot
    at their time, each with that snapshot's bonds, and the run's RunData. They must be evenly
    spaced (a run with ``coupling.snapshot_every = 1``: its last dump, written at the end,
    has none and is left out)."""
    from cavein.coupling.report.run_data import RunData

    run = RunData.open(folder)
    snapshot_times = np.array([t for t, _ in run.snapshots])
    frames = []
    for time_s, _ in run.dumps:
        if not start_s - 1e-9 <= time_s <= end_s + 1e-9 or snapshot_times.size == 0:
            continue
        if np.abs(snapshot_times - time_s).min() > 0.5 * run.seconds_per_step:
            continue
        snapshot = run.nearest_snapshot(time_s)
        disks = run.nearest_dump(time_s)
        c = snapshot.contacts
        bonded = np.asarray(c.bonded, dtype=bool)
        frames.append(Frame(time_s, disks.ids, disks.x, disks.y, disks.radius,
                            list(zip(c.i[bonded].astype(int), c.j[bonded].astype(int)))))
    gaps = np.diff([f.time_s for f in frames])
    if gaps.size and gaps.max() > 1.01 * gaps.min():
        raise ValueError(f"{folder}: the dumps with a snapshot are {gaps.min():.4g}-{gaps.max():.4g} s apart, not evenly "
                         f"spaced (run with coupling.snapshot_every = 1 to follow block falls)")
    return frames, run


def main(argv=None) -> None:
    from cavein.coupling.output.series import read_time_series

    parser = argparse.ArgumentParser(prog="python -m cavein.coupling.study.block_falls", description=__doc__.split("\n\n")[0])
    parser.add_argument("run", type=pathlib.Path, help="a run folder with a dump and snapshot every interval")
    parser.add_argument("--min-disks", type=int, default=20, help="the smallest block followed (default 20 disks)")
    parser.add_argument("--speed", type=float, default=0.025, help="the downward speed from which a disk counts as moving (m/s)")
    parser.add_argument("--start", type=float, default=0.0, help="first dump (s)")
    parser.add_argument("--end", type=float, default=math.inf, help="last dump (s)")
    parser.add_argument("--out", type=pathlib.Path, help="write the blocks as json")
    args = parser.parse_args(argv)
    if not args.speed > 0:
        parser.error(f"--speed must be > 0 m/s, got {args.speed}")
    if args.min_disks < 2:
        parser.error(f"--min-disks must be >= 2, got {args.min_disks}")
    try:
        frames, run = read_frames(args.run, args.start, args.end)
    except (FileNotFoundError, ValueError) as error:
        parser.error(str(error))
    if len(frames) < 2:
        parser.error(f"{args.run}: fewer than two dumps between {args.start} and {args.end} s")
    particles = run.strata.particles
    blocks = follow_blocks(frames, run.strata.tunnel_geometry, particles.density,
                           speed=args.speed, min_disks=args.min_disks)
    samples = read_time_series(args.run / "sector_samples.h5")
    period = frames[1].time_s - frames[0].time_s
    measured = []
    for b in blocks:
        rise = math.nan
        if b.landed_s is not None:
            column = int(round(b.sector_deg / SECTOR_DEG)) % SECTORS
            rise = measured_rise(samples["sample_time_s"], samples["sector_pressure_samples_kpa"][:, column], b.landed_s, period)
        measured.append(BlockFall(**{**asdict(b), "measured_rise_kpa": rise}))
    print("| starts (s) | disks | kg/m | fastest (m/s) | falls (mm) | one piece at landing | lands (s) | at (deg) | gap to lining (mm) | blow bound / the sector's rise then (kPa) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for b in measured:
        lands = "moving" if b.landed_s is None else f"{b.landed_s:.2f}"
        print(f"| {b.started_s:.2f} | {b.disks} | {b.mass_kg_per_m:.2f} | {b.peak_speed_m_s:.2f} | {1e3 * b.fall_height_m:.0f} | "
              f"{100 * b.bonded_share_landed:.0f} % | {lands} | {b.landing_deg:.0f} | {1e3 * b.gap_to_lining_m:.1f} | "
              f"{b.blow_bound_kpa:.1f} / {b.measured_rise_kpa:.2f} |")
    if args.out:
        args.out.write_text(json.dumps([asdict(b) for b in measured], indent=1) + "\n")


if __name__ == "__main__":
    main()
