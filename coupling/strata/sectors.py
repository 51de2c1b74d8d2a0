"""Earth pressure on the tunnel: wall contact forces summed over the 12 sectors of 30 degrees
of :mod:`cavein.structural.angles` (sector ``k`` centred at ``30 k`` degrees from the crown, clockwise,
spanning ``[30 k - 15, 30 k + 15)``); the contacts come from :mod:`cavein.coupling.lammps.wall`. Forces are per metre of tunnel (the disks have unit thickness);
the pressure of a sector is its summed normal force over its arc length ``R pi / 6``.
Signs: the normal load is positive when the soil presses on the tunnel; the shear load is
positive when the soil drags the wall clockwise.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.coupling.geometry.tunnel import TunnelGeometry
from cavein.structural.angles import SECTORS, SECTOR_DEG

# Contact points closer to the centre than (1 - RING_TOLERANCE) R are not on the lining.
RING_TOLERANCE = 1e-6


@dataclass(frozen=True)
class SectorLoads:
    """Loads of the soil on the tunnel (N/m and kPa), one value per sector."""

    normal_force: np.ndarray
    shear_force: np.ndarray
    pressure_kpa: np.ndarray
    shear_kpa: np.ndarray
    force_x: np.ndarray
    force_y: np.ndarray
    contacts: np.ndarray

    @property
    def total_force(self) -> tuple[float, float]:
        """Resultant force of the soil on the tunnel (N/m)."""
        return float(self.force_x.sum()), float(self.force_y.sum())


def sector_of(angle_deg) -> np.ndarray:
    """Index of the sector holding each angle (degrees from the crown, clockwise)."""
    return (np.floor((np.asarray(angle_deg) + SECTOR_DEG / 2) / SECTOR_DEG).astype(int)) % SECTORS


def sector_loads(tunnel: TunnelGeometry, contact_x, contact_y, force_x, force_y) -> SectorLoads:
    """Sum wall contacts into sectors.

    ``contact_x, contact_y`` are the contact points on the wall (m) and ``force_x, force_y``
    the forces the wall exerts on the disks (N/m); the soil loads the tunnel with the
    opposite force. Contact points inside the ring (the opening's pocket) are left out.

    Examples
    --------
    >>> tunnel = TunnelGeometry(0.0, 0.0, 0.062)
    >>> # One disk on the crown pushed up by the wall with 10 N/m.
    >>> loads = sector_loads(tunnel, [0.0], [0.062], [0.0], [10.0])
    >>> float(loads.normal_force[0]), round(float(loads.pressure_kpa[0]), 4)
    (10.0, 0.308)
    >>> # A contact inside the ring (on the opening's pocket) is not a load on the lining.
    >>> float(sector_loads(tunnel, [0.0], [0.05], [0.0], [-10.0]).normal_force.sum())
    0.0
    """
    px, py, fx, fy = (np.asarray(a, dtype=float) for a in (contact_x, contact_y, force_x, force_y))
    # Only the lining carries earth pressure. Once the wall is open, disks that have passed
    # the opening touch the pocket's arc inside the ring (common/tunnel_wall_open.in) until
    # they are removed as inrush; those contacts are not loads on the tunnel.
    on_ring = np.hypot(px - tunnel.cx, py - tunnel.cy) >= tunnel.radius * (1.0 - RING_TOLERANCE)
    px, py, fx, fy = px[on_ring], py[on_ring], fx[on_ring], fy[on_ring]
    angle = tunnel.angle_of(px, py)
    theta = np.radians(angle)
    # Outward normal and clockwise tangent at the contact point.
    er_x, er_y = np.sin(theta), np.cos(theta)
    et_x, et_y = np.cos(theta), -np.sin(theta)
    # The wall pushes the disk outward; the disk presses the wall inward by the same force.
    normal = fx * er_x + fy * er_y
    shear = -(fx * et_x + fy * et_y)
    index = sector_of(angle)
    arc = tunnel.radius * np.radians(SECTOR_DEG)

    def per_sector(values):
        return np.bincount(index, weights=values, minlength=SECTORS)

    normal_sum, shear_sum = per_sector(normal), per_sector(shear)
    return SectorLoads(normal_force=normal_sum, shear_force=shear_sum,
                       pressure_kpa=normal_sum / arc / 1e3, shear_kpa=shear_sum / arc / 1e3,
                       force_x=per_sector(-fx), force_y=per_sector(-fy),
                       contacts=np.bincount(index, minlength=SECTORS))
