"""The load record the ring's dynamic history follows (``[report] ring_history``).

Two records, from the files of a run directory:

* **samples** (``DIR/sector_samples.h5``, when the run holds every interval's): the bed at
  rest (the series' row 0, reached statically), then every sample ``fix sector/loads``
  took inside the DEM run, every few steps. The ring then sees each impact as the DEM did,
  as a pulse of some tens of samples, and follows the load piecewise linearly from sample to
  sample (:func:`cavein.structural.history.run_history`). ``decimation = k`` keeps every k-th
  sample of each interval, counted back from its end (so the sample at the interval's series
  row stays; ``k = 0``, the default, keeps that last sample only), and always, in each interval, the sample at which each sector takes its
  largest value: the interval maxima of the series are all in the decimated record, so an
  impact is never lost, only drawn with fewer points on its flanks.
* **interval means** (otherwise, or with ``history_samples = false``): every
  ``stride``-th row of the series, the interval mean of each sector.

The pore pressure on the extrados is the flow solve's, held fixed through each interval in
the DEM: a sample takes the water of its interval's row. The bedding is measured on the
disks at each row: a sample takes it interpolated linearly in time between the rows.
Pressures are in kPa in the files and Pa here.

Examples
--------
>>> import numpy as np
>>> interval = np.repeat([1, 2], 6)
>>> pressure = np.zeros((12, 12))
>>> pressure[1, 0] = 9.0       # interval 1's crown peak, at its second sample
>>> decimate(interval, pressure, 3).tolist()
[1, 2, 5, 8, 11]
>>> decimate(interval, pressure, 0).tolist()
[1, 5, 11]
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np

from cavein.coupling.leakage.outputs import read_sector_samples
from cavein.coupling.output.series import TimeSeries

SAMPLES, MEANS = "samples", "interval means"


@dataclass(frozen=True)
class HistoryLoads:
    """What the ring's history is driven by: times (s), earth and pore pressures (Pa) and
    bedding factors, one row of 12 sectors per time; ``source`` names the record."""

    time_s: np.ndarray
    pressure_pa: np.ndarray
    water_pa: np.ndarray
    bedding: np.ndarray
    source: str


def decimate(interval: np.ndarray, pressure: np.ndarray, every: int) -> np.ndarray:
    """Indices (ascending) of the samples kept: every ``every``-th of each interval counted
    back from its last (``every = 0``: the last only), and in each interval the first sample
    at which each sector that changes in it peaks."""
    interval = np.asarray(interval)
    pressure = np.asarray(pressure)
    keep = np.zeros(len(interval), dtype=bool)
    starts = np.flatnonzero(np.r_[True, interval[1:] != interval[:-1]])
    ends = np.r_[starts[1:], len(interval)]
    for start, end in zip(starts, ends):
        keep[np.arange(end - 1, start - 1, -(every or end - start))] = True
        block = pressure[start:end]
        # A sector that stays flat through the interval has no peak to keep.
        peaked = block.max(axis=0) > block.min(axis=0)
        keep[start + np.argmax(block, axis=0)[peaked]] = True
    return np.flatnonzero(keep)


def history_loads(folder: pathlib.Path, series: TimeSeries, loads: dict[str, np.ndarray], *,
                  samples: bool = True, decimation: int = 0, stride: int = 1) -> HistoryLoads:
    """The record for the ring's history from run directory ``folder``: its samples if
    ``samples`` and it holds every interval's (see the module text), else the interval means
    of every ``stride``-th row; ``loads`` is :func:`cavein.coupling.study.run.load_history`'s."""
    time = np.asarray(series["time_s"], dtype=float)
    # Row 0 is the bed at rest (t = 0) when the engine measured it before the first step.
    at_rest = time[0] == 0.0
    sampled = read_sector_samples(folder, series.rows - 1 if at_rest else series.rows) if samples else None
    if sampled is None:
        rows = slice(None, None, stride)
        return HistoryLoads(time[rows], 1e3 * loads["mean"][rows], 1e3 * loads["water"][rows],
                            loads["bedding"][rows], MEANS)
    sample_time, interval, pressure = sampled
    kept = decimate(interval, pressure, decimation)
    sample_time, interval, pressure = sample_time[kept], interval[kept], pressure[kept]
    # The row of interval k: k with a row at rest, k - 1 without.
    row = interval if at_rest else interval - 1
    water = loads["water"][row]
    bedding = np.column_stack([np.interp(sample_time, time, loads["bedding"][:, k]) for k in range(12)])
    if at_rest:
        sample_time = np.r_[0.0, sample_time]
        pressure = np.vstack([loads["mean"][:1], pressure])
        water = np.vstack([loads["water"][:1], water])
        bedding = np.vstack([loads["bedding"][:1], bedding])
    source = (SAMPLES if decimation == 1 else f"{SAMPLES}, each interval's last and its peaks" if decimation == 0
              else f"{SAMPLES}, every {decimation}th and each interval's peaks")
    return HistoryLoads(sample_time, 1e3 * pressure, 1e3 * water, bedding, source)
