"""Impacts on the crown told apart by their impulse, not their peak.

A crown sector's interval maximum can be one grain's blow: a contact spike of a fraction of
a millisecond. What loads a ring is the impulse of the event, the pressure above the load
before it integrated over the event. An event here is the run of samples around a peak that
stay above the baseline by more than a quarter of the peak's rise; the baseline is the median
of the samples in the ``baseline_s`` before the event starts (kPa and s throughout).

Examples
--------
A half-sine pulse of 6 kPa lasting 20 ms on a 2 kPa load: impulse 2 A T / pi.

>>> t = np.arange(0.0, 0.2, 1e-4)
>>> p = 2.0 + np.where(np.abs(t - 0.1) < 0.01, 6.0 * np.cos(np.pi * (t - 0.1) / 0.02), 0.0)
>>> event = impact_event(t, p, 0.1)
>>> round(event.peak_kpa, 3), round(event.rise_kpa, 3), round(event.impulse_kpa_s / (2 * 6.0 * 0.02 / np.pi), 2)
(8.0, 6.0, 0.97)
>>> round(event.duration_s, 4)
0.0167
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RISE_FRACTION = 0.25


@dataclass(frozen=True)
class ImpactEvent:
    """One impact on one load history (a sector, or the mean of the crown's three)."""

    time_s: float         #: of the peak sample
    peak_kpa: float       #: the largest sample
    baseline_kpa: float   #: the load before the event (median of the ``baseline_s`` before it)
    duration_s: float     #: time the load stays above baseline + RISE_FRACTION of the rise
    impulse_kpa_s: float  #: the load above the baseline, integrated over the event

    @property
    def rise_kpa(self) -> float:
        return self.peak_kpa - self.baseline_kpa

    @property
    def mean_over_event_kpa(self) -> float:
        """The impulse over the duration: the steady load that would give the same impulse."""
        return self.impulse_kpa_s / self.duration_s if self.duration_s > 0 else 0.0


def impact_event(time_s, load_kpa, near_s: float, window_s: float = 0.01, baseline_s: float = 0.02) -> ImpactEvent:
    """The event around the largest sample of ``load_kpa`` within ``window_s`` of ``near_s``."""
    t = np.asarray(time_s, dtype=float)
    p = np.asarray(load_kpa, dtype=float)
    if t.ndim != 1 or t.shape != p.shape or t.size < 3:
        raise ValueError(f"time_s and load_kpa must be 1-D of one length (>= 3), got {t.shape} and {p.shape}")
    near = np.flatnonzero(np.abs(t - near_s) <= window_s)
    if near.size == 0:
        raise ValueError(f"no sample within {window_s} s of t = {near_s} s (samples span {t[0]:.4g}-{t[-1]:.4g} s)")
    top = int(near[np.argmax(p[near])])

    def span_above(baseline: float) -> tuple[int, int]:
        level = baseline + RISE_FRACTION * (p[top] - baseline)
        lo = hi = top
        while lo > 0 and p[lo - 1] > level:
            lo -= 1
        while hi < p.size - 1 and p[hi + 1] > level:
            hi += 1
        return lo, hi

    def baseline_before(start: int) -> float:
        before = np.flatnonzero((t < t[start]) & (t >= t[start] - baseline_s))
        return float(np.median(p[before])) if before.size else float(p[start])

    # The baseline is the load before the event, and the event starts where the load rises
    # above it: for a slow event the first guess lies on its flank, so go back until stable.
    baseline = baseline_before(max(0, int(near[0]) - 1))
    for _ in range(50):
        lo, hi = span_above(baseline)
        earlier = baseline_before(lo)
        if abs(earlier - baseline) <= 1e-9 * max(1.0, abs(baseline)):
            break
        baseline = earlier
    lo, hi = span_above(baseline)
    # Each sample stands for the time to its neighbours (half a step on either side).
    edges = np.concatenate([[t[0]], 0.5 * (t[1:] + t[:-1]), [t[-1]]])
    span = slice(lo, hi + 1)
    widths = edges[1:][span] - edges[:-1][span]
    return ImpactEvent(time_s=float(t[top]), peak_kpa=float(p[top]), baseline_kpa=baseline,
                       duration_s=float(widths.sum()),
                       impulse_kpa_s=float(np.sum((p[span] - baseline) * widths)))
