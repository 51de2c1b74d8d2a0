"""The bed's own at-rest stress state, measured in its free field.

The geostatic pressure a bed at rest is judged against needs the ground's horizontal stress,
``K sigma_v``. Jaky's ``K0 = 1 - sin(phi)`` estimates K for a normally consolidated soil; a
DEM bed has the K its preparation leaves (cavein's beds grow their disks without friction in a
closed box and then settle with friction under gravity: :mod:`cavein.coupling.strata.bed`),
and that K can be measured. It is measured here from the contact stresses of the disks
(LAMMPS ``compute stress/atom``, pairs and bonds) in the free field: the columns clear of the
tunnel by ``TUNNEL_CLEARANCE`` radii from its centre line and of the side walls by
``WALL_CLEARANCE`` d_max, between ``EDGE_CLEARANCE`` d_max over the floor and under the surface.

    K = sum(sigma_xx V) / sum(sigma_yy V)      sigma_v = sum(sigma_yy V) / A

over the disks whose centres lie in the columns (``V`` the per-atom volume LAMMPS weights
with, ``A`` the columns' area). SI units; stresses compressive positive.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.coupling.geometry.tunnel import TunnelGeometry

TUNNEL_CLEARANCE = 1.5
"""Tunnel radii from the tunnel's vertical centre line to the free field's inner edge."""
WALL_CLEARANCE = 3.0
"""Largest diameters from each side wall to the free field's outer edge."""
EDGE_CLEARANCE = 2.0
"""Largest diameters from the floor and from the surface to the free field's bottom and top."""
MINIMUM_DISKS = 50
"""Fewer disks than this in the free field give no K (a box too narrow for its tunnel)."""


@dataclass(frozen=True)
class FreeFieldStress:
    """The free field's stress ratio ``lateral_ratio`` (K = sigma_h / sigma_v), its vertical
    stress over gamma' z at the columns' mid-depth (``vertical_over_geostatic``), and the
    number of disks they were summed over."""

    lateral_ratio: float
    vertical_over_geostatic: float
    disks: int


def free_field_stress(positions: np.ndarray, stress_volume: np.ndarray, tunnel: TunnelGeometry, width: float,
                      floor: float, surface: float, d_max: float, unit_weight: float) -> FreeFieldStress:
    """The free field's stress from per-disk ``positions`` (n x 2, m) and compressive
    stress-times-volume ``stress_volume`` (n x 2: xx, yy; N m per metre of thickness).

    Examples
    --------
    A manufactured geostatic field, sigma_v = gamma z and sigma_h = 0.6 sigma_v, on a grid of
    equal disks, is read back:

    >>> g = np.mgrid[0.0025:1.0:0.005, 0.0025:0.5:0.005].reshape(2, -1).T
    >>> z = 0.5 - g[:, 1]; v = 0.005 ** 2
    >>> sv = np.column_stack([0.6 * 1e4 * z * v, 1e4 * z * v])
    >>> f = free_field_stress(g, sv, TunnelGeometry(0.5, 0.25, 0.05), 1.0, 0.0, 0.5, 0.005, 1e4)
    >>> round(f.lateral_ratio, 6), round(f.vertical_over_geostatic, 6)
    (0.6, 1.0)
    """
    x, y = positions[:, 0], positions[:, 1]
    inner, outer = TUNNEL_CLEARANCE * tunnel.radius, WALL_CLEARANCE * d_max
    bottom, top = floor + EDGE_CLEARANCE * d_max, surface - EDGE_CLEARANCE * d_max
    left = (x > outer) & (x < tunnel.cx - inner)
    right = (x > tunnel.cx + inner) & (x < width - outer)
    chosen = (left | right) & (y > bottom) & (y < top)
    disks = int(chosen.sum())
    if disks < MINIMUM_DISKS:
        raise ValueError(f"the free field beside the tunnel holds {disks} disks (fewer than {MINIMUM_DISKS}): "
                         f"strata.domain.width_mm leaves no room {TUNNEL_CLEARANCE:g} tunnel radii from its centre "
                         f"and {WALL_CLEARANCE:g} d_max from the walls")
    horizontal, vertical = stress_volume[chosen, 0].sum(), stress_volume[chosen, 1].sum()
    columns = max(0.0, tunnel.cx - inner - outer) + max(0.0, width - outer - tunnel.cx - inner)
    sigma_v = vertical / (columns * (top - bottom))
    return FreeFieldStress(lateral_ratio=float(horizontal / vertical),
                           vertical_over_geostatic=float(sigma_v / (unit_weight * (surface - 0.5 * (bottom + top)))),
                           disks=disks)


def disk_stresses(lmp, comm=None) -> tuple[np.ndarray, np.ndarray]:
    """Every disk's centre (n x 2, m) and compressive stress times volume (n x 2: xx, yy)
    from its contacts (pairs and bonds) in the LAMMPS instance ``lmp`` (run 0 on its current
    state; gathered over ``comm``, the instance's communicator, when given)."""
    lmp.command("compute cavein_free_field all stress/atom NULL pair bond")
    lmp.command("run 0 post no")
    local = lmp.extract_setting("nlocal")
    positions = np.array(lmp.numpy.extract_atom("x")[:local, :2])
    # LAMMPS's per-atom stress is minus stress times volume, tension positive.
    stress_volume = -np.array(lmp.numpy.extract_compute("cavein_free_field", 1, 2)[:local, :2])
    lmp.command("uncompute cavein_free_field")
    if comm is not None and comm.size > 1:
        positions = np.concatenate(comm.allgather(positions))
        stress_volume = np.concatenate(comm.allgather(stress_volume))
    return positions, stress_volume


def measure_free_field(lmp, tunnel: TunnelGeometry, width: float, floor: float, surface: float, d_max: float,
                       unit_weight: float, comm=None) -> FreeFieldStress:
    """:func:`free_field_stress` of the bed held by the LAMMPS instance ``lmp``
    (:func:`disk_stresses`; every rank gets the result)."""
    positions, stress_volume = disk_stresses(lmp, comm)
    return free_field_stress(positions, stress_volume, tunnel, width, floor, surface, d_max, unit_weight)
