"""Where the tunnel is, on the angle convention of :mod:`cavein.structural.angles` (degrees from the
crown, clockwise). Lengths are in metres.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.structural.angles import angle_from_crown, point_on_circle


@dataclass(frozen=True)
class TunnelGeometry:
    """A circular tunnel of outer ``radius`` centred at ``(cx, cy)``.

    Examples
    --------
    >>> tunnel = TunnelGeometry(cx=0.4, cy=0.198, radius=0.062)
    >>> [round(float(v), 3) for v in tunnel.point(90.0)]
    [0.462, 0.198]
    """

    cx: float
    cy: float
    radius: float

    def __post_init__(self) -> None:
        if not self.radius > 0:
            raise ValueError(f"tunnel radius must be > 0 m, got {self.radius}")

    def point(self, angle_deg):
        return point_on_circle(self.cx, self.cy, self.radius, angle_deg)

    def angle_of(self, x, y) -> np.ndarray:
        return angle_from_crown(self.cx, self.cy, x, y)

    def contains(self, x, y) -> np.ndarray:
        """True for points strictly inside the tunnel circle."""
        return (np.asarray(x) - self.cx) ** 2 + (np.asarray(y) - self.cy) ** 2 < self.radius ** 2


def opening_arc(centre_deg: float, length: float, radius: float) -> tuple[float, float]:
    """``(start, end)`` angles (deg from the crown, clockwise) of an arc of ``length`` m
    on a circle of ``radius`` m centred at ``centre_deg``.

    >>> [round(a, 2) for a in opening_arc(285.0, 0.05, 0.062)]
    [261.9, 308.1]
    """
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be > 0 m, got {radius}")
    if not (np.isfinite(length) and 0 < length <= 2 * np.pi * radius * (1 + 1e-12)):
        raise ValueError(f"opening length must be in (0, 2 pi radius] = (0, {2 * np.pi * radius:g}] m, "
                         f"got {length}")
    if not np.isfinite(centre_deg):
        raise ValueError(f"opening centre_deg must be finite, got {centre_deg}")
    span = min(np.degrees(length / radius), 360.0)
    if span >= 360.0 - 1e-9:
        return (0.0, 360.0)
    return (float((centre_deg - span / 2) % 360.0), float((centre_deg + span / 2) % 360.0))
