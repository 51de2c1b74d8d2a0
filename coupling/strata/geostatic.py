"""The earth pressure a tunnel in level, saturated ground carries at rest: the reference the
at-rest sector loads of a bed are held against.

In a geostatic state the effective vertical stress at depth ``z`` below the surface is
``sigma_v = gamma' z``, with ``gamma' = (1 - n) (rho_s g - gamma_w)`` the buoyant unit weight
of a bed of porosity ``n`` and grain density ``rho_s``, and the horizontal stress is
``K0 sigma_v`` with Jaky's ``K0 = 1 - sin(phi)``. Resolved normal to the wall at the angle
``theta`` from the crown, the pressure on the lining is
``p_n = sigma_v cos^2(theta) + K0 sigma_v sin^2(theta)``, with ``sigma_v`` taken at the depth
of that wall point. Units: SI in, kPa out.
"""
from __future__ import annotations

import math

import numpy as np

from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.geometry.tunnel import TunnelGeometry
from cavein.structural.angles import SECTOR_ANGLES

GRAVITY = 9.81
"""m/s^2, as the strata decks' ``fix gravity``."""


def buoyant_unit_weight(porosity: float, density: float, gamma_w: float = GAMMA_W) -> float:
    """gamma' (N/m^3) of a saturated bed of area porosity ``porosity`` and grain density (kg/m^3).

    Examples
    --------
    >>> round(buoyant_unit_weight(0.2, 2700.0, 9810.0))
    13342
    """
    return (1.0 - porosity) * (density * GRAVITY - gamma_w)


def at_rest_coefficient(friction_angle_deg: float) -> float:
    """Jaky's K0 = 1 - sin(phi).

    Examples
    --------
    >>> round(at_rest_coefficient(30.0), 12)
    0.5
    """
    return 1.0 - math.sin(math.radians(friction_angle_deg))


def geostatic_pressure_kpa(tunnel: TunnelGeometry, surface: float, unit_weight: float, k0: float,
                           angles_deg=SECTOR_ANGLES) -> np.ndarray:
    """Normal earth pressure (kPa) on the wall points at ``angles_deg`` (from the crown, clockwise).

    ``surface`` is the elevation (m) of the ground surface, ``unit_weight`` gamma' (N/m^3).

    Examples
    --------
    >>> ring = TunnelGeometry(0.0, 0.0, 1.0)
    >>> # Crown 1 m deep, invert 3 m: gamma' z there; the waists K0 gamma' 2 m.
    >>> [round(float(v), 6) for v in geostatic_pressure_kpa(ring, 2.0, 1000.0, 0.5, [0, 90, 180, 270])]
    [1.0, 1.0, 3.0, 1.0]
    """
    theta = np.radians(np.asarray(angles_deg, dtype=float))
    depth = surface - (tunnel.cy + tunnel.radius * np.cos(theta))
    sigma_v = unit_weight * depth
    return sigma_v * (np.cos(theta) ** 2 + k0 * np.sin(theta) ** 2) / 1e3
