"""The ring's parameters as typed records, in SI units (m, N, Pa, kg).

Defaults describe the paper's 1:50 gypsum model ring. Without measured gypsum
data the lining modulus is the prototype's C55 concrete modulus (35.5 GPa)
divided by the similarity ratio 50 (stress ratio of the model), i.e. 0.71 GPa;
the reinforcement follows the same stress similarity (E and yield stress / 50).

Each field is set by one TOML key, declared with it (:func:`cavein.structural.tomlio.key`): the key
as written (its unit in its name), the factor to SI and the values it allows, in the key's
unit. The ring's key table, the key list of :mod:`cavein.structural.tomlconfig`, the names in error
messages and the rows of ``cavein config`` are made from these fields (the key list is in
:mod:`cavein.structural.tomlconfig`). Rules across keys are in the records' ``__post_init__``.

Examples
--------
>>> cfg = RingConfig()
>>> round(cfg.geometry.centre_radius * 1e3, 2), round(cfg.lining.elastic_modulus / 1e9, 2)
(58.5, 0.71)
>>> Joints(contact_height=-1e-3)
Traceback (most recent call last):
...
ValueError: joints.contact_height_mm = -1 is out of range: must be > 0 mm
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from cavein.structural.tomlio import (Allowed, above, at_least, check_keys, key, listed, one_of, refuse, setting, switch,
                               whole, within)

SHANGHAI_SEGMENTS_DEG = (16.0, 65.0, 65.0, 84.0, 65.0, 65.0)
SHANGHAI_FIRST_JOINT_DEG = 352.0
PAPER_JOINTS_DEG = (12.0, 80.0, 168.0, 236.0, 304.0, 356.0)
PRESETS = ("shanghai", "paper")

MM, MPA = 1e-3, 1e6
POISSON = within(-1.0, 0.5, "()")
RATIO = within(0.0, 1.0, "[)")


@dataclass(frozen=True)
class Geometry:
    """Ring dimensions at model scale and the prototype they stand for."""

    SECTION: ClassVar[str] = "geometry"

    outer_diameter: float = key("outer_diameter_mm", MM, above(0), default=0.124)
    thickness: float = key("thickness_mm", MM, above(0, "< outer_diameter_mm / 2"), default=0.007)
    width: float = key("width_mm", MM, above(0), default=0.024)
    similarity_ratio: float = key("similarity_ratio", 1.0, above(0, "prototype / model diameter, within 1 %"),
                                  default=50.0)
    prototype_outer_diameter: float = key("prototype_outer_diameter_m", 1.0, above(0), default=6.2)
    prototype_thickness: float = key("prototype_thickness_m", 1.0, above(0), default=0.35)
    prototype_width: float = key("prototype_width_m", 1.0, above(0), default=1.2)
    prototype_strength: float = key("prototype_strength_MPa", MPA, above(0), default=55e6)

    def __post_init__(self) -> None:
        check_keys(self)
        scale = self.prototype_outer_diameter / self.outer_diameter
        if abs(scale / self.similarity_ratio - 1) > 0.01:
            refuse(self, "similarity_ratio", f"within 1 % of prototype_outer_diameter_m / outer_diameter_mm * 1000 "
                                             f"= {scale:.4g}")
        if not self.thickness < self.outer_diameter / 2:
            refuse(self, "thickness", f"< outer_diameter_mm / 2 = {self.outer_diameter / 2 / MM:.10g} mm")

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
    ``rotation_deg`` turns the whole layout clockwise. The TOML section ``[layout]`` is
    read by :class:`LayoutKeys`.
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
class LayoutKeys:
    """The ``[layout]`` section as written: the joints (``joints_deg``), or the segment spans
    (``segments_deg``, from ``first_joint_deg``, 0 when left out), or else a preset
    (``shanghai``: :data:`SHANGHAI_SEGMENTS_DEG` from ``first_joint_deg``, 352 when left out;
    ``paper``: the joints :data:`PAPER_JOINTS_DEG`); ``rotation_deg`` turns any of them.
    :meth:`layout` makes the :class:`Layout`.

    >>> LayoutKeys(preset="paper").layout().segments_deg
    (68.0, 88.0, 68.0, 68.0, 52.0, 16.0)
    >>> LayoutKeys.of(Layout()).segments_deg
    (16.0, 65.0, 65.0, 84.0, 65.0, 65.0)
    """

    SECTION: ClassVar[str] = "layout"

    preset: str | None = key("preset", None, one_of(*PRESETS, note="without joints_deg and segments_deg; "
                                                                     "left out: shanghai"), default=None)
    segments_deg: tuple[float, ...] | None = key(
        "segments_deg", 1.0, listed(above(0), empty=False, note="clockwise from the first joint, summing to 360"),
        default=None)
    first_joint_deg: float | None = key("first_joint_deg", 1.0, Allowed(note="from the crown, clockwise"),
                                        default=None)
    joints_deg: tuple[float, ...] | None = key("joints_deg", 1.0, listed(Allowed(), empty=False,
                                                                         note="instead of segments_deg"),
                                               default=None)
    rotation_deg: float = key("rotation_deg", 1.0, Allowed(note="clockwise"), default=0.0)

    def __post_init__(self) -> None:
        check_keys(self)
        if self.joints_deg is not None and self.segments_deg is not None:
            raise ValueError("layout: give joints_deg or segments_deg, not both")

    def layout(self) -> Layout:
        """The layout these keys describe."""
        if self.joints_deg is not None:
            return Layout.from_joints(self.joints_deg, self.rotation_deg)
        if self.segments_deg is not None:
            return Layout(self.segments_deg, self.first_joint_deg or 0.0, self.rotation_deg)
        if self.preset == "paper":
            return Layout.from_joints(PAPER_JOINTS_DEG, self.rotation_deg)
        first = SHANGHAI_FIRST_JOINT_DEG if self.first_joint_deg is None else self.first_joint_deg
        return Layout(SHANGHAI_SEGMENTS_DEG, first, self.rotation_deg)

    @classmethod
    def of(cls, layout: Layout) -> "LayoutKeys":
        """The keys that write ``layout`` out: its spans, first joint and rotation."""
        return cls(segments_deg=tuple(layout.segments_deg), first_joint_deg=layout.first_joint_deg,
                   rotation_deg=layout.rotation_deg)


@dataclass(frozen=True)
class Lining:
    """Segment material and layered section (six concrete layers, two steel layers).

    ``section = "elastic"`` replaces the layers by an exact linear elastic
    section (E A, E I of the rectangle) for verification.
    Steel positions are measured outward from the centre line.
    """

    SECTION: ClassVar[str] = "lining"

    compressive_strength: float = key("compressive_strength_MPa", MPA, above(0), default=1.1e6)
    elastic_modulus: float = key("elastic_modulus_MPa", MPA, above(0), default=35.5e9 / 50.0)
    tensile_strength_ratio: float = key("tensile_strength_ratio", 1.0, RATIO, default=0.1)
    residual_strength_ratio: float = key("residual_strength_ratio", 1.0, within(0.0, 1.0), default=0.2)
    ultimate_strain_ratio: float = key("ultimate_strain_ratio", 1.0, above(1), default=2.0)
    poisson_ratio: float = key("poisson_ratio", 1.0, POISSON, default=0.2)
    density: float = key("density_kg_m3", 1.0, above(0), default=1200.0)
    section: str = key("section", None, one_of("layered", "elastic"), default="layered")
    concrete_layers: int = key("concrete_layers", None, whole(2), default=6)
    steel_positions: tuple[float, ...] = key("steel_positions_mm", MM, listed(Allowed(note="outward from the centre "
                                                                                          "line")),
                                             default=(-0.0025, 0.0025))
    steel_areas: tuple[float, ...] = key("steel_areas_mm2", MM ** 2, listed(at_least(0), note="one per steel position"),
                                         default=(0.8e-6, 0.8e-6))
    steel_modulus: float = key("steel_modulus_MPa", MPA, above(0), default=200e9 / 50.0)
    steel_yield: float = key("steel_yield_MPa", MPA, above(0), default=400e6 / 50.0)
    steel_hardening_ratio: float = key("steel_hardening_ratio", 1.0, RATIO, default=0.01)

    def __post_init__(self) -> None:
        check_keys(self)
        if len(self.steel_positions) != len(self.steel_areas):
            refuse(self, "steel_areas", f"one value per position of {setting(self, 'steel_positions')}")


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

    SECTION: ClassVar[str] = "joints"

    model: str = key("model", None, one_of("springs", "rigid"), default="springs")
    compression_springs: int = key("compression_springs", None, whole(2), default=6)
    contact_height: float = key("contact_height_mm", MM, above(0), default=0.0042)
    contact_stiffness: float = key("contact_stiffness_MPa_per_mm", MPA / MM, above(0, "per area of face"),
                                   default=35.5e9 / 50.0 / 0.007)
    bolt_position: float = key("bolt_position_mm", MM, Allowed(note="outward from the centre line, inside the "
                                                                    "section"), default=-0.001)
    bolt_stiffness: float = key("bolt_stiffness_N_per_mm", 1 / MM, at_least(0), default=3.0e5)
    bolt_yield: float = key("bolt_yield_N", 1.0, at_least(0), default=3.6)
    shear_stiffness: float = key("shear_stiffness_N_per_mm", 1 / MM, above(0), default=1.0e7)

    def __post_init__(self) -> None:
        check_keys(self)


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

    SECTION: ClassVar[str] = "soil"

    springs: bool = key("springs", None, switch(), default=True)
    young_modulus: float = key("young_modulus_MPa", MPA, above(0), default=1.5e6)
    poisson_ratio: float = key("poisson_ratio", 1.0, POISSON, default=0.3)
    modulus: float | None = key("modulus_MPa_per_m", MPA, at_least(0, "left out: from young_modulus_MPa"),
                                default=None)

    def __post_init__(self) -> None:
        check_keys(self)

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

    SECTION: ClassVar[str] = "loading"

    follower: bool = key("follower", None, switch(), default=True)
    self_weight: bool = key("self_weight", None, switch(), default=False)
    gravity: float = key("gravity_m_s2", 1.0, at_least(0), default=9.81)
    water: bool = key("water", None, switch(), default=True)
    negative_pressure: bool = key("negative_pressure", None, switch(), default=False)

    def __post_init__(self) -> None:
        check_keys(self)


@dataclass(frozen=True)
class Solver:
    """Discretisation and solver controls.

    Collapse is a loss of equilibrium (see :mod:`cavein.structural.sequence`): a
    limit point, a tangent that loses positive definiteness (lowest
    eigenfrequency below ``stability_ratio`` of the ring's lowest bending
    frequency), a dynamic runaway (convergence past
    ``collapse_convergence_ratio`` times the outer diameter, or the motion not
    decaying over the hold of an impact), or a mechanism with no bedding. Four
    plastic hinges (the paper's reading) are only reported.
    """

    SECTION: ClassVar[str] = "solver"

    elements: int = key("elements", None, whole(12), default=192)
    load_steps: int = key("load_steps", None, whole(1), default=4)
    max_iterations: int = key("max_iterations", None, whole(2), default=30)
    tolerance: float = key("tolerance", 1.0, above(0), default=1e-10)
    min_step: float = key("min_step", 1.0, above(0), default=1e-3)
    arc_length_steps: int = key("arc_length_steps", None, whole(1), default=60)
    collapse_convergence_ratio: float = key("collapse_convergence_ratio", 1.0, above(0, "of the outer diameter"),
                                            default=0.25)
    stability_ratio: float = key("stability_ratio", 1.0, at_least(0), default=1e-3)
    dynamic_moments: tuple[int, ...] = key("dynamic_moments", None, listed(Allowed(integer=True),
                                                                           note="moments of the load table"),
                                           default=())
    hht_alpha: float = key("hht_alpha", 1.0, within(-1.0 / 3.0, 0.0, note="-1/3 to 0"), default=-0.1)
    rise_time: float = key("rise_time_s", 1.0, above(0), default=0.01)
    duration: float = key("duration_s", 1.0, above(0), default=0.05)
    time_step: float = key("time_step_s", 1.0, above(0), default=0.001)
    damping_ratio: float = key("damping_ratio", 1.0, at_least(0), default=0.05)

    def __post_init__(self) -> None:
        check_keys(self)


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


#: The ring's TOML sections, in the order they are read and listed.
SECTIONS = (Geometry, LayoutKeys, Lining, Joints, Soil, Loading, Solver)
