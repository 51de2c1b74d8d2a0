"""The ring's parameters as typed records, in SI units (m, N, Pa, kg).

Defaults describe the paper's 1:50 gypsum model ring. Without measured gypsum
data the lining modulus is the prototype's C55 concrete modulus (35.5 GPa)
divided by the similarity ratio 50 (stress ratio of the model), i.e. 0.71 GPa;
the reinforcement follows the same stress similarity (E and yield stress / 50).

Examples
--------
>>> cfg = RingConfig()
>>> round(cfg.geometry.centre_radius * 1e3, 2), round(cfg.lining.elastic_modulus / 1e9, 2)
(58.5, 0.71)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SHANGHAI_SEGMENTS_DEG = (16.0, 65.0, 65.0, 84.0, 65.0, 65.0)
SHANGHAI_FIRST_JOINT_DEG = 352.0
PAPER_JOINTS_DEG = (12.0, 80.0, 168.0, 236.0, 304.0, 356.0)


def _positive(name: str, value: float) -> None:
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be > 0, got {value}")


def _integer(name: str, value, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer)) \
            or int(value) != value or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


def _non_negative(name: str, value: float) -> None:
    if not (np.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be >= 0, got {value}")


@dataclass(frozen=True)
class Geometry:
    """Ring dimensions at model scale and the prototype they stand for."""

    outer_diameter: float = 0.124
    thickness: float = 0.007
    width: float = 0.024
    similarity_ratio: float = 50.0
    prototype_outer_diameter: float = 6.2
    prototype_thickness: float = 0.35
    prototype_width: float = 1.2
    prototype_strength: float = 55e6

    def __post_init__(self) -> None:
        for name in ("outer_diameter", "thickness", "width", "similarity_ratio",
                     "prototype_outer_diameter", "prototype_thickness",
                     "prototype_width", "prototype_strength"):
            _positive(f"geometry.{name}", getattr(self, name))
        scale = self.prototype_outer_diameter / self.outer_diameter
        if abs(scale / self.similarity_ratio - 1) > 0.01:
            raise ValueError(f"geometry.similarity_ratio must match prototype_outer_diameter / "
                             f"outer_diameter = {scale:.4g} within 1 %, got {self.similarity_ratio}")
        if not self.thickness < self.outer_diameter / 2:
            raise ValueError(f"geometry.thickness must be < outer_diameter/2 = "
                             f"{self.outer_diameter / 2}, got {self.thickness}")

    @property
    def centre_radius(self) -> float:
        return 0.5 * (self.outer_diameter - self.thickness)

    @property
    def outer_radius(self) -> float:
        return 0.5 * self.outer_diameter


@dataclass(frozen=True)
class Layout:
    """Segment spans in degrees, clockwise from the first joint at ``first_joint_deg``.

    The default is a Shanghai-type ring: key 16 deg at the crown, adjacent and
    standard segments of 65 deg and the bottom segment of 84 deg at the invert.
    ``rotation_deg`` turns the whole layout clockwise.
    """

    segments_deg: tuple[float, ...] = SHANGHAI_SEGMENTS_DEG
    first_joint_deg: float = SHANGHAI_FIRST_JOINT_DEG
    rotation_deg: float = 0.0

    def __post_init__(self) -> None:
        spans = np.asarray(self.segments_deg, dtype=float)
        if spans.size < 2 or np.any(~np.isfinite(spans)) or np.any(spans <= 0):
            raise ValueError(f"layout.segments_deg must be at least 2 spans, each > 0 deg, "
                             f"got {list(self.segments_deg)}")
        if abs(spans.sum() - 360.0) > 1e-6:
            raise ValueError(f"layout.segments_deg must sum to 360 deg, got {spans.sum():g} "
                             f"from {list(self.segments_deg)}")

    @classmethod
    def from_joints(cls, joints_deg, rotation_deg: float = 0.0) -> "Layout":
        """Layout whose joints sit at the given angles (any order, 0-360 deg)."""
        j = np.sort(np.mod(np.asarray(joints_deg, dtype=float), 360.0))
        if j.size < 2 or np.any(np.diff(j) <= 0):
            raise ValueError(f"layout joints must be at least 2 distinct angles, got {list(joints_deg)}")
        spans = np.diff(np.append(j, j[0] + 360.0))
        return cls(tuple(float(s) for s in spans), float(j[0]), rotation_deg)

    @property
    def joints_deg(self) -> np.ndarray:
        starts = self.first_joint_deg + self.rotation_deg + np.concatenate(
            [[0.0], np.cumsum(self.segments_deg)[:-1]])
        return np.mod(starts, 360.0)


@dataclass(frozen=True)
class Lining:
    """Segment material and layered section (six concrete layers, two steel layers).

    ``section = "elastic"`` replaces the layers by an exact linear elastic
    section (E A, E I of the rectangle) for verification.
    Steel positions are measured outward from the centre line.
    """

    compressive_strength: float = 1.1e6
    elastic_modulus: float = 35.5e9 / 50.0
    tensile_strength_ratio: float = 0.1
    residual_strength_ratio: float = 0.2
    ultimate_strain_ratio: float = 2.0
    poisson_ratio: float = 0.2
    density: float = 1200.0
    section: str = "layered"
    concrete_layers: int = 6
    steel_positions: tuple[float, ...] = (-0.0025, 0.0025)
    steel_areas: tuple[float, ...] = (0.8e-6, 0.8e-6)
    steel_modulus: float = 200e9 / 50.0
    steel_yield: float = 400e6 / 50.0
    steel_hardening_ratio: float = 0.01

    def __post_init__(self) -> None:
        for name in ("compressive_strength", "elastic_modulus", "density"):
            _positive(f"lining.{name}", getattr(self, name))
        for name in ("steel_modulus", "steel_yield"):
            _positive(f"lining.{name}", getattr(self, name))
        if not 0 <= self.tensile_strength_ratio < 1:
            raise ValueError(f"lining.tensile_strength_ratio must be in [0, 1), got {self.tensile_strength_ratio}")
        if not 0 <= self.residual_strength_ratio <= 1:
            raise ValueError(f"lining.residual_strength_ratio must be in [0, 1], got {self.residual_strength_ratio}")
        if not self.ultimate_strain_ratio > 1:
            raise ValueError(f"lining.ultimate_strain_ratio must be > 1, got {self.ultimate_strain_ratio}")
        if not 0 <= self.steel_hardening_ratio < 1:
            raise ValueError(f"lining.steel_hardening_ratio must be in [0, 1), got {self.steel_hardening_ratio}")
        if not -1 < self.poisson_ratio < 0.5:
            raise ValueError(f"lining.poisson_ratio must be in (-1, 0.5), got {self.poisson_ratio}")
        if self.section not in ("layered", "elastic"):
            raise ValueError(f"lining.section must be 'layered' or 'elastic', got {self.section!r}")
        _integer("lining.concrete_layers", self.concrete_layers, 2)
        if len(self.steel_positions) != len(self.steel_areas):
            raise ValueError("lining.steel_positions and lining.steel_areas must have the same length")
        for a in self.steel_areas:
            _non_negative("lining.steel_areas", a)


@dataclass(frozen=True)
class Joints:
    """Longitudinal joints: rigid end plates, compression springs and one bolt.

    ``model = "rigid"`` ties the segment ends (monolithic ring). The contact
    zone of height ``contact_height`` (centred on the centre line) carries
    ``compression_springs`` springs of stiffness ``contact_stiffness`` (Pa/m
    of face) that crush at the lining strength. The bolt sits at
    ``bolt_position`` (outward from the centre line) and yields at ``bolt_yield``.
    Model-scale bolt defaults: two M30 grade 5.8 bolts per 1.2 m prototype
    ring (449 kN, 7.5e8 N/m) scaled by force ratio 50**3 and stiffness ratio 50**2.
    """

    model: str = "springs"
    compression_springs: int = 6
    contact_height: float = 0.0042
    contact_stiffness: float = 35.5e9 / 50.0 / 0.007
    bolt_position: float = -0.001
    bolt_stiffness: float = 3.0e5
    bolt_yield: float = 3.6
    shear_stiffness: float = 1.0e7

    def __post_init__(self) -> None:
        if self.model not in ("springs", "rigid"):
            raise ValueError(f"joints.model must be 'springs' or 'rigid', got {self.model!r}")
        _integer("joints.compression_springs", self.compression_springs, 2)
        for name in ("contact_height", "contact_stiffness", "shear_stiffness"):
            _positive(f"joints.{name}", getattr(self, name))
        for name in ("bolt_stiffness", "bolt_yield"):
            _non_negative(f"joints.{name}", getattr(self, name))


@dataclass(frozen=True)
class Soil:
    """Compression-only radial soil springs (bedding) from the soil's stiffness.

    The subgrade modulus (Pa/m of outer surface) is ``modulus`` if given, else
    the radial stiffness of a circular cavity of the ring's outer radius
    ``R`` in an infinite elastic plane-strain medium,
    ``k = E_s / ((1 + nu_s) R)``: Lame's thick-cylinder solution with the
    outer radius taken to infinity gives the wall displacement
    ``u = p (1 + nu_s) R / E_s`` under a uniform pressure ``p`` (Timoshenko
    and Goodier, Theory of Elasticity, 3rd ed. 1970, the thick-walled
    cylinder). It is the stiffness of the uniform (n = 0) mode; for the
    ovalisation mode (a p cos 2 theta pressure, full slip) the Airy solution of
    the same plane gives ``u_r = p R (1 + nu_s)(5 - 6 nu_s) / (3 E_s)``, i.e.
    0.94 k at nu_s = 0.3; Muir Wood (1975, Geotechnique 25(1):115-127) derives
    mode-dependent coefficients of the same order (Zhang et al. 2014, Soils and
    Foundations 54(2):225-232, discuss how k depends on the deformation mode).
    The default ``young_modulus`` 1.5 MPa is the middle of the model soil's
    0.5-3 MPa; it gives 18.6 MPa/m on the 62 mm ring.
    """

    springs: bool = True
    young_modulus: float = 1.5e6
    poisson_ratio: float = 0.3
    modulus: float | None = None

    def __post_init__(self) -> None:
        _positive("soil.young_modulus", self.young_modulus)
        if not -1 < self.poisson_ratio < 0.5:
            raise ValueError(f"soil.poisson_ratio must be in (-1, 0.5), got {self.poisson_ratio}")
        if self.modulus is not None:
            _non_negative("soil.modulus", self.modulus)

    def subgrade_modulus(self, outer_radius: float) -> float:
        """Pa/m of outer surface: the ``modulus`` override, else ``E_s / ((1 + nu_s) R)``.

        >>> round(Soil(young_modulus=3e6).subgrade_modulus(0.062) / 1e6, 1)
        37.2
        >>> Soil(modulus=2e7).subgrade_modulus(0.062)
        20000000.0
        """
        if self.modulus is not None:
            return float(self.modulus)
        return self.young_modulus / ((1.0 + self.poisson_ratio) * outer_radius)


@dataclass(frozen=True)
class Loading:
    """How the loads act.

    Earth pressure is a follower (normal to the deformed ring) or, for
    verification, dead. The pore-water pressure is always a follower: a fluid
    pressure acts normal to the surface it wets whatever the surface's
    rotation. ``water = False`` leaves the table's pore pressure out (the ring
    then carries the effective earth pressure alone, as before issue 17).
    ``negative_pressure = True`` lets a load table give negative earth pressures
    (pulls), for checks against closed forms; earth pressure never pulls, so a
    negative value is refused by default.
    """

    follower: bool = True
    self_weight: bool = False
    gravity: float = 9.81
    water: bool = True
    negative_pressure: bool = False


@dataclass(frozen=True)
class Solver:
    """Discretisation and solver controls.

    Collapse is a loss of equilibrium (see :mod:`structural.sequence`): a
    limit point, a tangent that loses positive definiteness (lowest
    eigenfrequency below ``stability_ratio`` of the ring's lowest bending
    frequency), a dynamic runaway (convergence past
    ``collapse_convergence_ratio`` times the outer diameter, or the motion not
    decaying over the hold of an impact), or a mechanism with no bedding. Four
    plastic hinges (the paper's reading) are only reported.
    """

    elements: int = 192
    load_steps: int = 4
    max_iterations: int = 30
    tolerance: float = 1e-10
    min_step: float = 1e-3
    arc_length_steps: int = 60
    collapse_convergence_ratio: float = 0.25
    stability_ratio: float = 1e-3
    dynamic_moments: tuple[int, ...] = ()
    hht_alpha: float = -0.1
    rise_time: float = 0.01
    duration: float = 0.05
    time_step: float = 0.001
    damping_ratio: float = 0.05

    def __post_init__(self) -> None:
        _integer("solver.elements", self.elements, 12)
        _integer("solver.load_steps", self.load_steps, 1)
        _integer("solver.max_iterations", self.max_iterations, 2)
        _integer("solver.arc_length_steps", self.arc_length_steps, 1)
        _positive("solver.tolerance", self.tolerance)
        _positive("solver.min_step", self.min_step)
        _positive("solver.collapse_convergence_ratio", self.collapse_convergence_ratio)
        _non_negative("solver.stability_ratio", self.stability_ratio)
        if not -1.0 / 3.0 <= self.hht_alpha <= 0.0:
            raise ValueError(f"solver.hht_alpha must be in [-1/3, 0], got {self.hht_alpha}")
        for name in ("rise_time", "duration", "time_step"):
            _positive(f"solver.{name}", getattr(self, name))
        _non_negative("solver.damping_ratio", self.damping_ratio)


@dataclass(frozen=True)
class RingConfig:
    """Everything the ring model needs, in SI units."""

    geometry: Geometry = field(default_factory=Geometry)
    layout: Layout = field(default_factory=Layout)
    lining: Lining = field(default_factory=Lining)
    joints: Joints = field(default_factory=Joints)
    soil: Soil = field(default_factory=Soil)
    loading: Loading = field(default_factory=Loading)
    solver: Solver = field(default_factory=Solver)
