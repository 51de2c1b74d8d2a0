"""Key moments of a leakage run, found in the crown load history (the paper's section 4.1.2).

The paper loads its ring at six moments: 1 the leak starts; 2 the initial soil arch has
formed (the crown load peaks after the leak); 3 the arch has failed (the crown load falls to
its minimum, the crown lies inside the cave); 4 to 6 the successive impacts of falling soil
(peaks of the crown load). The crown load is the mean pressure of the 330, 0 and 30 degree
sectors (the paper's Fig. 12a "top").

The algorithm, on the rows from the leak start on:

1. Smooth the crown load with a centred moving average of ``smoothing_s`` (edges repeat the
   end values). DEM wall loads rattle from interval to interval; the average keeps the
   rattle from making peaks of its own.
2. Peaks of the smoothed load count when their topographic prominence (how far the load
   must fall, on both sides, before it rises higher again; ``scipy.signal.find_peaks``) is
   at least ``prominence_kpa``. When not given, the threshold is the larger of four noise
   widths and 5 % of the crown load at the leak start. The noise width is the robust
   standard deviation (1.4826 median absolute deviation) of the raw row-to-row changes
   from the leak on, over sqrt(2): for noise independent from row to row that is its
   standard deviation, a load that changes slowly adds little to it, and the few sudden
   jumps of impacts do not move a median. The 5 % floor keeps a nearly noise-free load
   from turning every wiggle into a moment. The threshold alone does not keep noise out of
   an unsmoothed history (its peaks reach several noise widths): the smoothing does.
3. Moment 1 is the row nearest the leak start. Moment 2 is the first such peak after it;
   moment 3 is the lowest smoothed load between that peak and the next such peak (or the
   end of the record); moments 4 on are the ``impacts`` most prominent peaks after moment
   3 (the main impacts, not the first small ones), in time order. When the interval maxima
   of the loads are given (a run's ``sector_pressure_max_kpa``, sampled inside the DEM run),
   the impacts are the most prominent peaks of the crown's maxima, unsmoothed, with at least
   four of their noise widths (and the arch's threshold) of prominence: the arch is read
   from the interval means, the impacts from the maxima.
4. Each moment is put on the raw row with the highest (peaks) or lowest (minimum) load
   within half a smoothing window of the smoothed extremum, so the reported pressure is an
   actual row of the series, the one whose 12 sector loads the ring is given.

Fewer moments than asked are returned when the history does not hold them; the reason is
in :attr:`MomentDetection.notes` (and logged by :func:`find_key_moments`). Explicit
``times_s`` override the detection: each is put on the nearest row, kinds follow the order.

Units: s and kPa.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d
from scipy.signal import find_peaks, peak_prominences

from cavein.coupling.config.moments import MomentSettings, is_number
from cavein.structural.angles import SECTORS, SECTOR_DEG
from cavein.structural.tomlio import toml_name

log = logging.getLogger(__name__)

CROWN_SECTORS_DEG = (330.0, 0.0, 30.0)
KINDS = ("leak_start", "arch_formed", "arch_failed")
IMPACT = "impact"
NOISE_WIDTHS = 4.0
LEVEL_FRACTION = 0.05
_MAD_TO_SIGMA = 1.4826


@dataclass(frozen=True)
class KeyMoment:
    """One key moment: ``number`` from 1, ``kind`` (see :data:`KINDS` and ``"impact"``), the
    time (s) and the crown pressure (kPa) of its series row, and that row's index."""

    number: int
    kind: str
    time_s: float
    crown_pressure_kpa: float
    row: int


@dataclass(frozen=True)
class MomentDetection:
    """What :func:`detect_key_moments` found: the moments, why any are missing, the
    prominence threshold used (kPa; None for explicit times) and the smoothed crown load."""

    moments: list[KeyMoment]
    notes: list[str]
    prominence_kpa: float | None
    smoothed_kpa: np.ndarray


def crown_columns() -> list[int]:
    """The sector columns (0-11) of the crown's 330, 0 and 30 degree sectors."""
    return [int(round(deg / SECTOR_DEG)) % SECTORS for deg in CROWN_SECTORS_DEG]


def crown_pressure_kpa(sector_kpa: np.ndarray) -> np.ndarray:
    """Mean pressure of the 330, 0 and 30 degree sectors, per row: ``(n, 12) -> (n,)``.

    Examples
    --------
    >>> loads = np.zeros((2, 12)); loads[:, [11, 0, 1]] = [[3.0, 6.0, 9.0], [1.0, 1.0, 1.0]]
    >>> crown_pressure_kpa(loads).tolist()
    [6.0, 1.0]
    """
    sector_kpa = np.asarray(sector_kpa, dtype=float)
    if sector_kpa.ndim != 2 or sector_kpa.shape[1] != SECTORS:
        raise ValueError(f"sector_kpa must be shaped (n, {SECTORS}), got {sector_kpa.shape}")
    return sector_kpa[:, crown_columns()].mean(axis=1)


def find_key_moments(time_s, sector_kpa, leak_start_s: float, settings: MomentSettings) -> list[KeyMoment]:
    """The key moments of a load history, in time order; notes on missing ones are logged.

    Examples
    --------
    >>> t = np.arange(0, 1.0, 0.01)
    >>> crown = 10 + 5 * np.exp(-((t - 0.2) / 0.03) ** 2) - 8 * np.exp(-((t - 0.4) / 0.05) ** 2)
    >>> crown += 9 * np.exp(-((t - 0.7) / 0.02) ** 2)
    >>> loads = np.repeat(crown[:, None], 12, axis=1)
    >>> found = find_key_moments(t, loads, 0.0, MomentSettings(impacts=1))
    >>> [(m.kind, round(m.time_s, 2)) for m in found]
    [('leak_start', 0.0), ('arch_formed', 0.2), ('arch_failed', 0.4), ('impact', 0.7)]
    """
    detection = detect_key_moments(time_s, sector_kpa, leak_start_s, settings)
    for note in detection.notes:
        log.warning("key moments: %s", note)
    return detection.moments


def detect_key_moments(time_s, sector_kpa, leak_start_s: float, settings: MomentSettings,
                       peak_kpa=None) -> MomentDetection:
    """The key moments with the notes on what is missing (see the module docstring).

    ``sector_kpa`` is the load history the arch is read from (a run's interval means);
    ``peak_kpa``, when given, the interval maxima, on which the impacts are found: an
    impact lasts milliseconds, and an interval's mean dilutes it.
    """
    time_s, crown = _checked_history(time_s, sector_kpa, leak_start_s)
    crown_max = None if peak_kpa is None else _checked_history(time_s, peak_kpa, leak_start_s)[1]
    dt = float(np.median(np.diff(time_s))) if time_s.size > 1 else 0.0
    smoothed = _smooth(crown, settings.smoothing_s, dt)
    if settings.times_s is not None:
        return _at_times(time_s, crown, smoothed, settings.times_s)

    notes: list[str] = []
    start = int(np.argmin(np.abs(time_s - leak_start_s)))
    moments = [KeyMoment(1, KINDS[0], float(time_s[start]), float(crown[start]), start)]
    if settings.prominence_kpa is not None:
        threshold = settings.prominence_kpa
    else:
        threshold = max(NOISE_WIDTHS * noise_width(crown[start:]), LEVEL_FRACTION * abs(float(crown[start])))
        if threshold == 0.0:
            notes.append("the crown load is constant: no peaks to find")
            return MomentDetection(moments, notes, threshold, smoothed)
    half = max(1, int(round(0.5 * settings.smoothing_s / dt))) if dt > 0 else 1

    peaks = _peaks(smoothed, start, threshold)
    after = peaks[peaks > start]
    if after.size == 0:
        notes.append(f"no crown load peak of prominence >= {threshold:.3g} kPa after the leak start: "
                     "no arch-formed moment, nor the moments after it")
        return MomentDetection(moments, notes, threshold, smoothed)
    arch = _refine(crown, after[0], half, np.argmax)
    moments.append(KeyMoment(2, KINDS[1], float(time_s[arch]), float(crown[arch]), arch))

    end = int(after[1]) if after.size > 1 else crown.size - 1
    low = after[0] + int(np.argmin(smoothed[after[0]:end + 1]))
    if smoothed[after[0]] - smoothed[low] < threshold:
        notes.append(f"the crown load falls by less than {threshold:.3g} kPa after the arch peak: no arch-failed "
                     "moment, nor impacts")
        return MomentDetection(moments, notes, threshold, smoothed)
    if after.size == 1 and low == crown.size - 1:
        notes.append("the crown load minimum after the arch peak is the last row: it may still be falling")
    failed = _refine(crown, low, half, np.argmin)
    moments.append(KeyMoment(3, KINDS[2], float(time_s[failed]), float(crown[failed]), failed))

    if settings.impacts == 0:
        return MomentDetection(moments, notes, threshold, smoothed)
    if crown_max is not None:
        return _impacts_on_maxima(time_s, crown_max, start, failed, settings.impacts, moments, notes,
                                  threshold, smoothed)
    candidates = peaks[peaks > low]
    if candidates.size < settings.impacts:
        notes.append(f"{candidates.size} of the {settings.impacts} impact peaks asked for have a prominence "
                     f">= {threshold:.3g} kPa after the arch failed")
    chosen = _most_prominent(smoothed, start, candidates, settings.impacts)
    for k, peak in enumerate(chosen):
        row = _refine(crown, peak, half, np.argmax)
        moments.append(KeyMoment(4 + k, IMPACT, float(time_s[row]), float(crown[row]), row))
    return MomentDetection(moments, notes, threshold, smoothed)


def _impacts_on_maxima(time_s, crown_max, start: int, failed: int, impacts: int, moments, notes,
                       threshold: float, smoothed) -> MomentDetection:
    """Moments 4 on from the interval maxima of the crown load, unsmoothed: the ``impacts``
    most prominent peaks after the arch failed whose prominence is at least the larger of
    four noise widths of the maxima and the arch's own threshold, in time order."""
    level = max(threshold, NOISE_WIDTHS * noise_width(crown_max[start:]))
    found = _peaks(crown_max, start, level)
    candidates = found[found > failed]
    if candidates.size < impacts:
        notes.append(f"{candidates.size} of the {impacts} impact peaks asked for have a prominence "
                     f">= {level:.3g} kPa in the interval maxima after the arch failed")
    chosen = _most_prominent(crown_max, start, candidates, impacts)
    for k, row in enumerate(chosen):
        moments.append(KeyMoment(4 + k, IMPACT, float(time_s[row]), float(crown_max[row]), int(row)))
    return MomentDetection(moments, notes, threshold, smoothed)


def noise_width(values: np.ndarray) -> float:
    """Robust standard deviation of row-to-row noise: 1.4826 MAD of the changes over sqrt(2).

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> round(noise_width(np.linspace(0, 5, 4000) + rng.normal(0, 0.3, 4000)), 2)
    0.3
    """
    steps = np.diff(np.asarray(values, dtype=float))
    if steps.size == 0:
        return 0.0
    return _MAD_TO_SIGMA * float(np.median(np.abs(steps - np.median(steps)))) / math.sqrt(2.0)


def kind_of(number: int) -> str:
    """The kind of moment ``number`` (1, 2, 3 fixed; 4 on are impacts)."""
    return KINDS[number - 1] if number <= len(KINDS) else IMPACT


def _checked_history(time_s, sector_kpa, leak_start_s) -> tuple[np.ndarray, np.ndarray]:
    time_s = np.asarray(time_s, dtype=float)
    crown = crown_pressure_kpa(sector_kpa)
    if time_s.ndim != 1 or time_s.size != crown.size or time_s.size == 0:
        raise ValueError(f"time_s must be 1-D with one entry per row of sector_kpa ({crown.size}), "
                         f"got shape {time_s.shape}")
    if not (np.all(np.isfinite(time_s)) and np.all(np.isfinite(crown))):
        raise ValueError("time_s and the crown sector loads must be finite")
    if np.any(np.diff(time_s) <= 0):
        raise ValueError("time_s must increase strictly")
    if not is_number(leak_start_s):
        raise ValueError(f"leak_start_s = {leak_start_s!r} must be a finite number (s)")
    return time_s, crown


def _smooth(values: np.ndarray, window_s: float, dt: float) -> np.ndarray:
    width = int(round(window_s / dt)) if dt > 0 else 1
    if width < 2:
        return values.copy()
    # An odd width keeps the average centred, so a smoothed peak stays where the raw one is.
    width += 1 - width % 2
    return uniform_filter1d(values, size=width, mode="nearest")


def _peaks(smoothed: np.ndarray, start: int, threshold: float) -> np.ndarray:
    # Only the rows from the leak on: the load before it must not lower a peak's prominence.
    found, _ = find_peaks(smoothed[start:], prominence=threshold)
    return found + start


def _prominences(smoothed: np.ndarray, start: int, peaks: np.ndarray) -> np.ndarray:
    if peaks.size == 0:
        return np.zeros(0)
    return peak_prominences(smoothed[start:], peaks - start)[0]


def _most_prominent(values: np.ndarray, start: int, candidates: np.ndarray, count: int) -> np.ndarray:
    """The ``count`` most prominent of the peaks ``candidates`` of ``values``, in time order."""
    prominence = _prominences(values, start, candidates)
    return np.sort(candidates[np.argsort(-prominence, kind="stable")[:count]])


def _refine(raw: np.ndarray, centre: int, half: int, pick) -> int:
    lo, hi = max(0, int(centre) - half), min(raw.size, int(centre) + half + 1)
    return lo + int(pick(raw[lo:hi]))


def _at_times(time_s, crown, smoothed, times) -> MomentDetection:
    step = float(np.median(np.diff(time_s))) if time_s.size > 1 else 0.0
    lo, hi = time_s[0] - 0.5 * step, time_s[-1] + 0.5 * step
    outside = [t for t in times if not lo <= t <= hi]
    if outside:
        raise ValueError(f"{toml_name(MomentSettings, 'times_s')} = {list(times)}: {outside} lie outside the record "
                         f"[{time_s[0]:.4g}, {time_s[-1]:.4g}] s")
    rows = [int(np.argmin(np.abs(time_s - t))) for t in times]
    if len(set(rows)) != len(rows):
        raise ValueError(f"{toml_name(MomentSettings, 'times_s')} = {list(times)}: two times fall on the same series row "
                         f"(rows are {step:.3g} s apart)")
    moments = [KeyMoment(k + 1, kind_of(k + 1), float(time_s[r]), float(crown[r]), r) for k, r in enumerate(rows)]
    return MomentDetection(moments, [], None, smoothed)
