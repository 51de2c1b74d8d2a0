"""How key moments are found: the ``[moments]`` section of a run config (s, kPa).

The detection itself is :mod:`cavein.coupling.leakage.moments`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from cavein.structural.tomlio import Allowed, above, at_least, check_keys, key, read_section, whole


@dataclass(frozen=True)
class MomentSettings:
    """How key moments are found (section ``[moments]`` of the run config).

    ``smoothing_s``: width (s) of the moving average (0: none). ``prominence_kpa``: least
    prominence of a counted peak (None: derived from the noise and load level, see the
    module docstring). ``impacts``: how many impact peaks to look for. ``times_s``: explicit
    moment times (s) that replace the detection.

    Examples
    --------
    >>> MomentSettings(smoothing_s=0.05, impacts=2).impacts
    2
    >>> MomentSettings(smoothing_s=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: moments.smoothing_s = -1 is out of range: must be >= 0 s (0: none)
    """

    SECTION: ClassVar[str] = "moments"

    smoothing_s: float = key("smoothing_s", allowed=at_least(0, "0: none"), default=0.05)
    prominence_kpa: float | None = key("prominence_kpa", allowed=above(0, "left out: from the noise"), default=None)
    impacts: int = key("impacts", None, whole(0, 50), default=3)
    times_s: tuple[float, ...] | None = key("times_s", None, Allowed(low=0, sequence=True, note="replace the detection"),
                                            default=None)

    def __post_init__(self) -> None:
        check_keys(self)
        if self.times_s is not None:
            object.__setattr__(self, "times_s", tuple(float(t) for t in self.times_s))


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def moment_settings_from_toml(table: dict | None) -> MomentSettings:
    """The settings of a parsed ``[moments]`` table; unknown keys are refused, naming them.

    Examples
    --------
    >>> moment_settings_from_toml({"impacts": 2, "times_s": [0, 0.3, 0.5]}).times_s
    (0.0, 0.3, 0.5)
    >>> moment_settings_from_toml({"smoothing": 0.1})
    Traceback (most recent call last):
    ...
    ValueError: unknown key 'moments.smoothing'; allowed keys in [moments]: smoothing_s, prominence_kpa, impacts, times_s
    """
    return read_section(MomentSettings, table, MomentSettings.SECTION)
