"""Statistics over the members of an ensemble (one study per packing seed): the at-rest
sector loads against geostatic, the bed's criteria on their mean, and percentile bands of a
history.

Units are those of the inputs (kPa for loads); nothing here touches a run folder.

The bed's criteria on an ensemble (issue 29, 2), on the mean over the seeds:

* every quarter of the ring (three sectors) within :data:`QUARTER_TOLERANCE` of the
  geostatic load on it;
* each mirror pair (30/330, 60/300, 90/270, 120/240, 150/210) within
  :data:`MIRROR_TOLERANCE` of the larger, or its difference within two standard errors of
  the difference (the pair's two standard errors added in quadrature);
* the invert (150/180/210) carrying at least :data:`INVERT_SHARE` times the crown (330/0/30).

Examples
--------
>>> loads = np.array([[1.0] * 12, [3.0] * 12])
>>> stats = at_rest_statistics(loads, np.full((2, 12), 2.0))
>>> float(stats.mean[0]), round(float(stats.std[0]), 3), round(float(stats.standard_error[0]), 3), stats.n
(2.0, 1.414, 1.0, 2)
>>> criteria = bed_criteria(stats)
>>> criteria["holds"], criteria["invert_over_crown"]
(True, 1.0)
>>> parse_seeds("1-3,7")
(1, 2, 3, 7)
"""
from __future__ import annotations

import re
import warnings
from dataclasses import dataclass

import numpy as np

from cavein.structural.angles import SECTOR_DEG, SECTORS

QUARTERS = {"crown": (330, 0, 30), "right waist": (60, 90, 120), "invert": (150, 180, 210),
            "left waist": (240, 270, 300)}
MIRRORS = ((30, 330), (60, 300), (90, 270), (120, 240), (150, 210))
QUARTER_TOLERANCE = 0.25
MIRROR_TOLERANCE = 0.30
MIRROR_STANDARD_ERRORS = 2.0
INVERT_SHARE = 0.8
BAND = (10.0, 50.0, 90.0)   # percentiles of the history bands: 10-90 % and the median

_SEED_PART = re.compile(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?\Z")


def parse_seeds(text: str) -> tuple[int, ...]:
    """The seeds of a list such as ``"1-5"``, ``"1,3,7"`` or ``"1-3,7"`` (whole numbers >= 0,
    each once, in the order given)."""
    seeds: list[int] = []
    for part in str(text).split(","):
        match = _SEED_PART.match(part)
        if not match:
            raise ValueError(f"--seeds {text!r}: {part.strip()!r} is not a seed or a range a-b of whole "
                             "numbers >= 0 (e.g. 1-5 or 1,3,7)")
        low, high = int(match[1]), int(match[2] if match[2] is not None else match[1])
        if high < low:
            raise ValueError(f"--seeds {text!r}: range {low}-{high} runs backwards")
        seeds += range(low, high + 1)
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds {text!r}: a seed is given twice")
    if len(seeds) < 1:
        raise ValueError(f"--seeds {text!r}: no seed")
    return tuple(seeds)


def column(angle_deg: float) -> int:
    """The sector index of a sector centre (deg from the crown, clockwise)."""
    return int(round(angle_deg / SECTOR_DEG)) % SECTORS


@dataclass(frozen=True)
class AtRestStatistics:
    """The at-rest sector loads over ``n`` members (kPa, per sector): the mean, the sample
    standard deviation (ddof 1; 0 for one member), the standard error of the mean, and the
    members' mean geostatic pressure."""

    mean: np.ndarray
    std: np.ndarray
    standard_error: np.ndarray
    n: int
    geostatic: np.ndarray

    @property
    def ratio(self) -> np.ndarray:
        """Mean load over geostatic, per sector."""
        return self.mean / self.geostatic

    def to_dict(self) -> dict:
        return {"sector_angles_deg": [k * SECTOR_DEG for k in range(SECTORS)], "n": self.n,
                "mean_kpa": _floats(self.mean), "std_kpa": _floats(self.std),
                "standard_error_kpa": _floats(self.standard_error), "geostatic_kpa": _floats(self.geostatic),
                "mean_over_geostatic": _floats(self.ratio)}


def at_rest_statistics(loads, geostatic) -> AtRestStatistics:
    """Statistics of ``loads`` (members x 12, kPa) against ``geostatic`` (members x 12 or 12)."""
    loads = np.asarray(loads, dtype=float)
    if loads.ndim != 2 or loads.shape[1] != SECTORS or loads.shape[0] < 1:
        raise ValueError(f"at-rest loads: expected members x {SECTORS} values, got shape {loads.shape}")
    reference = np.broadcast_to(np.asarray(geostatic, dtype=float), loads.shape)
    n = loads.shape[0]
    std = loads.std(axis=0, ddof=1) if n > 1 else np.zeros(SECTORS)
    return AtRestStatistics(mean=loads.mean(axis=0), std=std, standard_error=std / np.sqrt(n), n=n,
                            geostatic=reference.mean(axis=0))


def bed_criteria(stats: AtRestStatistics) -> dict:
    """The bed's criteria (module text) on the members' mean, each with its numbers and
    whether it holds; ``holds``: all of them."""
    quarters = {}
    for name, angles in QUARTERS.items():
        cols = [column(a) for a in angles]
        ratio = float(stats.mean[cols].mean() / stats.geostatic[cols].mean())
        quarters[name] = {"over_geostatic": ratio, "holds": bool(abs(ratio - 1.0) <= QUARTER_TOLERANCE)}
    mirrors = []
    for a, b in MIRRORS:
        pa, pb = float(stats.mean[column(a)]), float(stats.mean[column(b)])
        spread = float(np.hypot(stats.standard_error[column(a)], stats.standard_error[column(b)]))
        relative = abs(pa - pb) / max(pa, pb) if max(pa, pb) > 0 else 0.0
        within = relative <= MIRROR_TOLERANCE
        within_se = stats.n > 1 and abs(pa - pb) <= MIRROR_STANDARD_ERRORS * spread
        mirrors.append({"pair_deg": [a, b], "mean_kpa": [pa, pb], "relative_difference": relative,
                        "difference_in_standard_errors": abs(pa - pb) / spread if spread > 0 else None,
                        "holds": bool(within or within_se)})
    crown = float(stats.mean[[column(a) for a in QUARTERS["crown"]]].mean())
    invert = float(stats.mean[[column(a) for a in QUARTERS["invert"]]].mean())
    share = invert / crown if crown > 0 else float("inf")
    holds = all(q["holds"] for q in quarters.values()) and all(m["holds"] for m in mirrors) and share >= INVERT_SHARE
    return {"quarters": quarters, "mirrors": mirrors, "invert_over_crown": share,
            "invert_holds": bool(share >= INVERT_SHARE), "holds": bool(holds),
            "tolerances": {"quarter": QUARTER_TOLERANCE, "mirror": MIRROR_TOLERANCE,
                           "mirror_standard_errors": MIRROR_STANDARD_ERRORS, "invert_share": INVERT_SHARE}}


def bands(values, axis: int = 0) -> dict[str, np.ndarray]:
    """The 10 %, 50 % and 90 % points of ``values`` over the members (``axis``), NaN-aware:
    ``{"p10", "median", "p90"}``. A member that has no value at a time (NaN) is left out there."""
    values = np.asarray(values, dtype=float)
    with warnings.catch_warnings():
        # A time at which no member has a value is NaN in the bands, not a warning.
        warnings.simplefilter("ignore", RuntimeWarning)
        low, mid, high = np.nanpercentile(values, BAND, axis=axis)
    return {"p10": low, "median": mid, "p90": high}


def spread(values) -> dict:
    """Mean, sample std, min, max and n of the finite ``values`` (None where undefined)."""
    finite = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if finite.size == 0:
        return {"n": 0, "mean": None, "std": None, "min": None, "max": None}
    return {"n": int(finite.size), "mean": float(finite.mean()),
            "std": float(finite.std(ddof=1)) if finite.size > 1 else None,
            "min": float(finite.min()), "max": float(finite.max())}


def _floats(values) -> list:
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(values, dtype=float).ravel()]
