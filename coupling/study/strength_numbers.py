"""Dimensionless numbers that carry a bond strength from one geometry or disk size to another.

A leak's outcome is set by two contests. At the opening's face each disk is held by its
bonds and pushed by the seepage: the **face number** is the bond strength over the seepage
force on a mean disk at the face, ``T / (V gamma_w i_face / (1 - n))`` for the ``total``
drag law (``T / (V gamma_w i_face)`` for the paper's), with ``V = pi d^2 / 4`` per metre of
thickness and ``i_face`` the mean hydraulic gradient within one mean diameter of the
drained opening on a uniform bed. Above a cave, the roof is held by the soil's unconfined
strength and loaded by its buoyant weight and the seepage: the **arch number** is
``q_u / ((gamma' + i gamma_w) B)`` with ``q_u = 2 c cos(phi) / (1 - sin(phi))`` from the
calibrated c and phi, ``B`` the width of the cave (before any cave, the opening's chord) and
``i`` the mean gradient over the soil within ``B`` of the opening.

Examples
--------
>>> face_number(20.0, FaceSeepage(gradient=6.37, mean_diameter=0.006, porosity=0.35, total=True))
7.357...
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.run import RunConfig
from cavein.coupling.engines.darcy_numpy import seepage_force
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.leakage.flow import cell_fields, flow_setup, solve_flow
from cavein.coupling.flow.permeability import porosity_3d_from_area
from cavein.coupling.study.caves import opening_chord


@dataclass(frozen=True)
class FaceSeepage:
    """The seepage at the opening's face of a uniform bed (SI units)."""
    gradient: float          #: mean hydraulic gradient within one mean diameter of the face
    mean_diameter: float     #: m
    porosity: float          #: the 3D porosity n of the drag law's 1 / (1 - n)
    total: bool              #: the ``total`` drag law (all of gamma_w i on the grains)
    gradient_over_width: float = math.nan  #: mean gradient within the opening's chord

    @property
    def force_on_mean_disk(self) -> float:
        """Seepage force on a face disk of the mean diameter (N per metre of thickness)."""
        volume = math.pi * self.mean_diameter ** 2 / 4.0
        return volume * GAMMA_W * self.gradient / ((1.0 - self.porosity) if self.total else 1.0)


def _mean_gradient(config: RunConfig, setup, pressure, depth: float, samples: int = 200) -> float:
    ring = config.strata.tunnel_geometry
    start, end = config.strata.opening_deg
    span = (end - start) % 360.0
    angle, radius = np.meshgrid(np.radians(start + (np.arange(samples) + 0.5) / samples * span),
                                ring.radius + (np.arange(20) + 0.5) / 20 * depth)
    x, y = ring.cx + radius * np.sin(angle), ring.cy + radius * np.cos(angle)
    # A disk of unit area samples the field per unit volume: -grad p; less buoyancy, gamma_w i.
    fx, fy = seepage_force(setup.grid, pressure, x.ravel(), y.ravel(), np.full(x.size, np.pi ** -0.5))
    weight = radius.ravel()  # equal areas of the annulus
    return float(np.average(np.hypot(fx, fy - GAMMA_W), weights=weight) / GAMMA_W)


def face_seepage(config: RunConfig, bed_area_porosity: float = 0.2) -> FaceSeepage:
    """The face's seepage on a uniform bed of area porosity ``bed_area_porosity``, the wall drained."""
    setup = flow_setup(config, bed_area_porosity)
    solid = (1.0 - bed_area_porosity) * np.repeat(np.repeat(setup.open_share, setup.refine, 0), setup.refine, 1)
    _, conductivity = cell_fields(setup, solid)
    _, pressure = solve_flow(setup, conductivity, True, "direct")
    particles = config.strata.particles
    mean_diameter = 0.5 * (particles.d_min + particles.d_max)
    chord = opening_chord(config.strata.tunnel_geometry, config.strata.opening_deg)
    return FaceSeepage(gradient=_mean_gradient(config, setup, pressure, mean_diameter),
                       mean_diameter=mean_diameter,
                       porosity=float(porosity_3d_from_area(bed_area_porosity)),
                       total=config.coupling.drag_law == "total",
                       gradient_over_width=_mean_gradient(config, setup, pressure, chord))


def face_number(bond_strength: float, face: FaceSeepage) -> float:
    """Bond strength (N) over the seepage force on a mean face disk."""
    return bond_strength / face.force_on_mean_disk


def unconfined_strength(cohesion: float, friction_angle_deg: float) -> float:
    """Mohr-Coulomb unconfined compressive strength (Pa) of cohesion ``c`` (Pa)."""
    phi = math.radians(friction_angle_deg)
    return 2.0 * cohesion * math.cos(phi) / (1.0 - math.sin(phi))


def arch_number(cohesion: float, friction_angle_deg: float, buoyant_unit_weight: float, gradient: float,
                width: float) -> float:
    """Unconfined strength over the load on a roof of width ``width`` (m): (gamma' + i gamma_w) B."""
    return unconfined_strength(cohesion, friction_angle_deg) / ((buoyant_unit_weight + gradient * GAMMA_W) * width)


def _disks_in_square(width: float, mean_diameter: float, area_porosity: float) -> float:
    return width ** 2 * (1.0 - area_porosity) / (math.pi * mean_diameter ** 2 / 4.0)


def largest_block(cohesion: float, friction_angle_deg: float, buoyant_unit_weight: float, gradient: float,
                  mean_diameter: float, area_porosity: float = 0.2) -> tuple[float, float]:
    """The widest square block the soil's strength can hold together under its own buoyant
    weight and the seepage: the width at which the arch number is 1, ``q_u / (gamma' + i
    gamma_w)`` (m), and the mean disks in a block of that width, ``B^2 (1 - n) / (pi d^2 / 4)``.
    A wider piece of the roof breaks up as it comes down.

    Examples
    --------
    c = 0.1 kPa at 41 deg, gamma' = 10.2 kN/m^3, i = 4.47 on 3.75 mm disks:

    >>> width, disks = largest_block(100.0, 41.0, 10.2e3, 4.47, 0.00375)
    >>> round(width * 1e3, 1), round(disks, 1)
    (8.1, 4.8)
    """
    width = unconfined_strength(cohesion, friction_angle_deg) / (buoyant_unit_weight + gradient * GAMMA_W)
    return width, _disks_in_square(width, mean_diameter, area_porosity)


def largest_hanging_block(tensile_strength: float, buoyant_unit_weight: float, gradient: float,
                          mean_diameter: float, area_porosity: float = 0.2) -> tuple[float, float]:
    """The widest square block that hangs from the roof by the tension across its top:
    ``sigma_t B = (gamma' + i gamma_w) B^2``, so ``B = sigma_t / (gamma' + i gamma_w)`` (m),
    and the mean disks in it. ``tensile_strength`` (Pa) is the direct tension test's
    (:mod:`cavein.coupling.strata.tension`), which no friction props up.

    Examples
    --------
    The 1.27 kPa that a 23.5 mm block of 40 disks needs under gamma' = 10.2 kN/m^3, i = 4.47:

    >>> width, disks = largest_hanging_block(1270.0, 10.2e3, 4.47, 0.00375)
    >>> round(width * 1e3, 1), round(disks)
    (23.5, 40)
    """
    if not tensile_strength >= 0:
        raise ValueError(f"tensile_strength = {tensile_strength!r} must be >= 0 Pa")
    width = tensile_strength / (buoyant_unit_weight + gradient * GAMMA_W)
    return width, _disks_in_square(width, mean_diameter, area_porosity)
