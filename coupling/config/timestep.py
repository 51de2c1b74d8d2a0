"""The timestep formulas: the contact period of the lightest disk, and the fraction of it
cavein runs at (s). Config checks need them, and so do the stages that run the strata.

Examples
--------
>>> from cavein.coupling.config.strata import StrataConfig
>>> config = StrataConfig()
>>> round(stable_timestep(config) / critical_timestep(config), 12)
0.2
"""
from __future__ import annotations

import math

from cavein.coupling.config.strata import StrataConfig


def critical_timestep(config: StrataConfig) -> float:
    """sqrt(m_min / k_max): the contact period scale of the lightest disk on the stiffest spring."""
    p, c = config.particles, config.contacts
    m_min = p.density * math.pi * (p.d_min / 2) ** 2
    return math.sqrt(m_min / max(c.kn, c.ks, c.wall_kn, c.wall_ks))


def stable_timestep(config: StrataConfig) -> float:
    """The timestep cavein uses: a fifth of :func:`critical_timestep`."""
    return 0.2 * critical_timestep(config)
