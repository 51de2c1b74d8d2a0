"""An impact's peak as other samplings of the wall load read it.

The sector loads are sampled inside the run every few steps (an eighth of the shortest wall
contact), so a contact's spike is caught within 2 %. A record that averages the load over a
window (a load cell, a PFC history of the wall's mean force) or samples it every so often
reads a short blow lower than a long one of the same peak. For each impact this gives the
peak of the running mean over windows of 1 to 20 ms, and the expected largest value of the
samples taken every 1 to 20 ms (averaged over where the first sample falls): a falling block
keeps its peak under both, a grain's blow does not (kPa and s throughout).

    python -m cavein.coupling.study.impact_sampling RUN_DIR [RUN_DIR ...] [--out FILE.json] [--rise START_S END_S]

prints the table of the largest crown sector's readings (and writes every reading to FILE).

Examples
--------
A 2 ms half-sine blow and a 40 ms one, both 10 kPa, sampled every 0.05 ms, averaged over
10 ms: the blow's impulse over the window, 10 x 2 x 2 / (pi 10) = 1.27 kPa; the block's
peak times sinc(pi 10 / 80), 9.74 kPa.

>>> t = np.arange(0.0, 0.4, 5e-5)
>>> blow = np.where(np.abs(t - 0.2) < 0.001, 10 * np.cos(np.pi * (t - 0.2) / 0.002), 0.0)
>>> block = np.where(np.abs(t - 0.2) < 0.02, 10 * np.cos(np.pi * (t - 0.2) / 0.04), 0.0)
>>> [round(running_mean_peak(t, p, 0.2, 0.01), 2) for p in (blow, block)]
[1.27, 9.74]
"""
from __future__ import annotations

import argparse
import json
import pathlib
from dataclasses import asdict, dataclass

import numpy as np

from cavein.coupling.leakage.moments import CROWN_SECTORS_DEG, crown_columns

WINDOWS_S = (0.001, 0.002, 0.005, 0.01, 0.02)


def running_mean_peak(time_s, load_kpa, near_s: float, window_s: float, search_s: float = 0.02) -> float:
    """The largest mean of ``load_kpa`` over ``window_s`` whose window centre lies within
    ``search_s`` of ``near_s`` (samples evenly spaced)."""
    t, p = np.asarray(time_s, float), np.asarray(load_kpa, float)
    step = float(np.median(np.diff(t)))
    width = max(1, int(round(window_s / step)))
    if width >= p.size:
        return float(p.mean())
    mean = np.convolve(p, np.ones(width) / width, mode="same")
    near = np.abs(t - near_s) <= search_s
    return float(mean[near].max())


def decimated_peak(time_s, load_kpa, near_s: float, every_s: float, search_s: float = 0.02) -> float:
    """The largest of the samples taken every ``every_s`` within ``search_s`` of ``near_s``,
    averaged over every phase of the first sample."""
    t, p = np.asarray(time_s, float), np.asarray(load_kpa, float)
    step = float(np.median(np.diff(t)))
    every = max(1, int(round(every_s / step)))
    near = np.flatnonzero(np.abs(t - near_s) <= search_s)
    chunk = p[near]
    return float(np.mean([chunk[phase::every].max() for phase in range(min(every, chunk.size))]))


@dataclass(frozen=True)
class ImpactReadings:
    """One impact's peak (kPa) on its largest crown sector and on the crown's mean, as sampled
    in the run and under each window of :data:`WINDOWS_S`."""

    time_s: float
    sector_deg: float
    sector_before_kpa: float  #: the sector's load before the impact (median over 10-30 ms before its peak)
    sector_sampled_kpa: float
    sector_running_mean_kpa: tuple[float, ...]
    sector_decimated_kpa: tuple[float, ...]
    crown_sampled_kpa: float
    crown_running_mean_kpa: tuple[float, ...]
    crown_decimated_kpa: tuple[float, ...]


def readings(time_s, sector_kpa, impact_times_s, interval_s: float) -> list[ImpactReadings]:
    """The readings of each impact (each key moment of kind impact, whose row closes the
    interval that holds it) from the samples ``sector_kpa`` (rows: samples, 12 sectors)."""
    t, loads = np.asarray(time_s, float), np.asarray(sector_kpa, float)
    columns = crown_columns()
    crown = loads[:, columns].mean(axis=1)
    found = []
    for moment in impact_times_s:
        centre = moment - 0.5 * interval_s
        inside = np.abs(t - centre) <= 0.5 * interval_s
        if not inside.any():
            continue
        best = int(np.argmax(loads[inside][:, columns].max(axis=0)))
        sector = loads[:, columns[best]]
        peak = int(np.flatnonzero(inside)[np.argmax(sector[inside])])
        crown_peak = int(np.flatnonzero(inside)[np.argmax(crown[inside])])
        found.append(ImpactReadings(
            time_s=float(moment), sector_deg=CROWN_SECTORS_DEG[best],
            sector_before_kpa=float(np.median(sector[(t >= t[peak] - 0.03) & (t <= t[peak] - 0.01)]))
            if t[peak] - t[0] >= 0.03 else float("nan"),
            sector_sampled_kpa=float(sector[peak]),
            sector_running_mean_kpa=tuple(running_mean_peak(t, sector, t[peak], w) for w in WINDOWS_S),
            sector_decimated_kpa=tuple(decimated_peak(t, sector, t[peak], w) for w in WINDOWS_S),
            crown_sampled_kpa=float(crown[crown_peak]),
            crown_running_mean_kpa=tuple(running_mean_peak(t, crown, t[crown_peak], w) for w in WINDOWS_S),
            crown_decimated_kpa=tuple(decimated_peak(t, crown, t[crown_peak], w) for w in WINDOWS_S)))
    return found


def largest_rise(time_s, sector_kpa, start_s: float, end_s: float, window_s: float = 0.005) -> tuple[float, float, float]:
    """The largest rise of a crown sector's running mean over ``window_s`` above its load at
    ``start_s`` (the mean over the window before it), between ``start_s`` and ``end_s``, with
    no moment detector in between: ``(rise kPa, time s, sector deg)``. For comparing branches
    from one checkpoint (``cavein branch``)."""
    t, loads = np.asarray(time_s, float), np.asarray(sector_kpa, float)
    step = float(np.median(np.diff(t)))
    width = max(1, int(round(window_s / step)))
    before = (t > start_s - window_s) & (t <= start_s)
    inside = (t > start_s) & (t <= end_s)
    best = (-np.inf, float("nan"), float("nan"))
    for deg, column in zip(CROWN_SECTORS_DEG, crown_columns()):
        p = loads[:, column]
        mean = np.convolve(p, np.ones(width) / width, mode="same")
        if not before.any() or not inside.any():
            continue
        rise = mean[inside] - float(p[before].mean())
        k = int(np.argmax(rise))
        if rise[k] > best[0]:
            best = (float(rise[k]), float(t[inside][k]), deg)
    return best


def run_readings(folder: pathlib.Path) -> list[ImpactReadings]:
    """:func:`readings` for the impacts of the run in ``folder`` (its summary.json and
    sector_samples.h5)."""
    from cavein.coupling.output.series import read_time_series

    folder = pathlib.Path(folder)
    summary = json.loads((folder / "summary.json").read_text())
    samples = read_time_series(folder / "sector_samples.h5")
    times = [float(m["time_s"]) for m in summary.get("key_moments", []) if m["kind"] == "impact"]
    interval = float(summary["run"]["coupling_interval_s"])
    return readings(samples["sample_time_s"], samples["sector_pressure_samples_kpa"], times, interval)


def table(rows: list[tuple[str, ImpactReadings]]) -> str:
    heads = " | ".join(f"{1e3 * w:g} ms" for w in WINDOWS_S)
    lines = [f"| run | impact (s) | sector | load before | sampled | running mean over {heads} | sampled every {heads} |",
             "|---|---|---|---|---|" + "---|" * (2 * len(WINDOWS_S))]
    for name, r in rows:
        means = " | ".join(f"{v:.3g}" for v in r.sector_running_mean_kpa)
        every = " | ".join(f"{v:.3g}" for v in r.sector_decimated_kpa)
        lines.append(f"| {name} | {r.time_s:.2f} | {r.sector_deg:g} | {r.sector_before_kpa:.3g} | "
                     f"{r.sector_sampled_kpa:.3g} | {means} | {every} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cavein.coupling.study.impact_sampling", description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=pathlib.Path, help="run folders (summary.json, sector_samples.h5)")
    parser.add_argument("--out", type=pathlib.Path, default=None, help="JSON file for every reading")
    parser.add_argument("--rise", nargs=2, type=float, metavar=("START_S", "END_S"), default=None,
                        help="also the largest 5 and 20 ms rise of a crown sector between these times above "
                             "its load at START_S (branches from one checkpoint)")
    args = parser.parse_args(argv)
    if args.rise is not None:
        from cavein.coupling.output.series import read_time_series
        for folder in args.runs:
            samples = read_time_series(folder / "sector_samples.h5")
            for window in (0.005, 0.02):
                rise, when, deg = largest_rise(samples["sample_time_s"], samples["sector_pressure_samples_kpa"],
                                               *args.rise, window_s=window)
                print(f"{folder.name}: largest {1e3 * window:g} ms rise {rise:.3g} kPa at {when:.3f} s, {deg:g} deg")
    rows = [(folder.name, r) for folder in args.runs for r in run_readings(folder)]
    if args.out is not None:
        args.out.write_text(json.dumps({"windows_s": WINDOWS_S, "impacts": [
            dict(run=name, **asdict(r)) for name, r in rows]}, indent=1))
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
