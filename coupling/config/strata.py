"""What defines a strata model, in SI units, checked before LAMMPS starts.

Angles around the tunnel follow :mod:`cavein.coupling.geometry.tunnel` (degrees from the crown, clockwise).
The paper's model (its section 3.1.2 and Table 2) is the default: an 800 x 660 mm soil box,
a tunnel of 124 mm outer diameter with its crown 400 mm below the surface, and a 5 cm
opening at the left waist spanning the 270 and 300 degree sectors.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from typing import ClassVar

from cavein.coupling.geometry.tunnel import TunnelGeometry, opening_arc
from cavein.structural.tomlio import (above, at_least, check_keys, key, read_section, refuse, reject_unknown_sections, setting,
                               switch, whole, within)

BED_RECIPE = 5
"""Version of the bed-building procedure, part of the bed key (3: disk masses and the
packing's overlap test computed without numpy's CPU-dependent SIMD paths; 4: the bed is
settled as level ground and the tunnel put into it afterwards; 5: the tunnel is cut out of
the level bed, each disk the wall line crosses keeping its part outside,
:mod:`cavein.coupling.strata.bed`)."""

LEVEL_RECIPE = 1
"""Version of the level bed's procedure (``strata_pack.in``), part of :meth:`StrataConfig.level_key`."""

RES_MINIMUM = 10.0
"""Deisman's particle-size check: below this the particle size changes the soil's response."""

MM = 1e-3


def _require(condition: bool, name: str, value, allowed: str) -> None:
    # For what no single key states (the tunnel's fit in the box).
    if not condition:
        raise ValueError(f"{name} = {value!r} is out of range: must be {allowed}")


@dataclass(frozen=True)
class Domain:
    """The soil box: ``width`` x ``height`` (m), lower-left corner at the origin."""

    SECTION: ClassVar[str] = "strata.domain"

    width: float = key("width_mm", MM, above(0), default=0.8)
    height: float = key("height_mm", MM, above(0), default=0.66)

    def __post_init__(self) -> None:
        check_keys(self)


@dataclass(frozen=True)
class Tunnel:
    """The rigid tunnel: outer ``diameter`` (m), crown ``crown_depth`` (m) below the surface,
    centre at ``centre_x`` (m; None: the middle of the box)."""

    SECTION: ClassVar[str] = "strata.tunnel"

    diameter: float = key("diameter_mm", MM, above(0), default=0.124)
    crown_depth: float = key("crown_depth_mm", MM, above(0), default=0.4)
    centre_x: float | None = key("centre_x_mm", MM, above(0, "from the box's left side; left out: the middle"),
                                 default=None)

    def __post_init__(self) -> None:
        check_keys(self)


@dataclass(frozen=True)
class Opening:
    """The leak: an arc of ``arc_length`` (m) of the wall centred at ``centre_deg``, removed at
    ``open_time`` (s after the start of the leakage stage)."""

    SECTION: ClassVar[str] = "strata.opening"

    centre_deg: float = key("centre_deg", allowed=within(0, 360, "[)", "from the crown, clockwise"), default=285.0)
    arc_length: float = key("arc_length_mm", MM, above(0), default=0.05)
    open_time: float = key("open_time_s", allowed=at_least(0), default=0.0)

    def __post_init__(self) -> None:
        check_keys(self)


@dataclass(frozen=True)
class Particles:
    """Disk diameters uniform in [``d_min``, ``d_max``] (m), grain density (kg/m^3), and the
    target 2D *area* porosity of the consolidated bed (the paper's 3D 0.4 maps to about 0.2)."""

    SECTION: ClassVar[str] = "strata.particles"

    d_min: float = key("d_min_mm", MM, above(0), default=0.0025)
    d_max: float = key("d_max_mm", MM, above(0, "and > d_min_mm"), default=0.005)
    density: float = key("density_kg_m3", allowed=above(0), default=2700.0)
    target_porosity: float = key("target_porosity", allowed=within(0.05, 0.5, note="2D area porosity"), default=0.2)
    seed: int = key("seed", None, whole(0), default=1)
    allow_small_res: bool = key("allow_small_res", None, switch("run although RES < 10"), default=False)

    def __post_init__(self) -> None:
        check_keys(self)
        if not self.d_max > self.d_min:
            refuse(self, "d_max", f"> {setting(self, 'd_min')} mm")


@dataclass(frozen=True)
class Contacts:
    """Linear contacts (PFC's linear model): stiffnesses in N/m, friction coefficients, and
    PFC local damping (applied by ``fix damping/cundall``).

    ``rolling_friction`` is the rolling resistance coefficient mu_r of disk-disk contacts
    (PFC's rolling resistance linear model: rolling stiffness ks Rbar^2, moment capped at
    mu_r Rbar Fn with Rbar = ri rj / (ri + rj)); 0, the default, is PFC's linear contact
    bond model, in which disks roll freely.
    """

    SECTION: ClassVar[str] = "strata.contacts"

    kn: float = key("kn_N_per_m", allowed=above(0), default=1e8)
    ks: float = key("ks_N_per_m", allowed=above(0), default=5e7)
    friction: float = key("friction", allowed=at_least(0), default=0.8)
    wall_kn: float = key("wall_kn_N_per_m", allowed=above(0), default=1e8)
    wall_ks: float = key("wall_ks_N_per_m", allowed=above(0), default=1e8)
    wall_friction: float = key("wall_friction", allowed=at_least(0), default=0.6)
    damping: float = key("damping", allowed=within(0, 1, "[)", "PFC local damping"), default=0.7)
    # The capped moment is the normal force shifted mu_r Rbar off the line of centres;
    # mu_r <= 1 keeps that point inside the smaller disk (Rbar < min(ri, rj)).
    rolling_friction: float = key("rolling_friction", allowed=within(0, 1, note="0: no rolling resistance"),
                                  default=0.0)

    def __post_init__(self) -> None:
        check_keys(self)


@dataclass(frozen=True)
class Bonds:
    """PFC linear contact bonds, made between disks whose gap is below ``gap_tolerance``
    times the smaller radius when bonding starts.

    The strengths are forces (N, per metre of disk thickness), ``tensile_strength`` and
    ``shear_strength``, unless ``tensile_stress`` and ``shear_stress`` (Pa) are given: then
    each bond's strength is that stress over the bond's section, 2 min(ri, rj) x 1 m, as in
    PFC's parallel bond. The second is the literal reading of the paper's Table 2 ("36 Pa").
    """

    SECTION: ClassVar[str] = "strata.bonds"

    enabled: bool = key("enabled", None, switch(), default=True)
    tensile_strength: float = key("tensile_strength_N", allowed=at_least(0), default=36.0)
    shear_strength: float = key("shear_strength_N", allowed=at_least(0), default=36.0)
    gap_tolerance: float = key("gap_tolerance", allowed=within(0, 1, note="fraction of the smaller radius"),
                               default=0.1)
    tensile_stress: float | None = key("tensile_strength_Pa", allowed=at_least(0, "with shear_strength_Pa"),
                                       default=None)
    shear_stress: float | None = key("shear_strength_Pa", allowed=at_least(0, "with tensile_strength_Pa"),
                                     default=None)
    # 1: the soil is bonded under its own weight, as the map's beds are. Less: it is bonded
    # lightened to that share of its buoyant weight and then loaded to the whole of it, as a
    # soil cemented before it was buried to its depth. (Its bonded contacts cannot slip, so
    # the loading shears some of them apart: at 8 N and one eighth, 13 055 of 72 056 against
    # 9 188 under the whole weight; the validation's "Bonded before the soil carries its weight".)
    weight_at_bonding: float = key("weight_at_bonding", allowed=within(0, 1, "(]", "share of the buoyant weight"),
                                   default=1.0)
    # A one-change check, not a soil: the pairs with both disks within this radius of the
    # opening's midpoint are bonded at opening_zone_strength_N (tensile = shear), the rest as
    # above, so that a face can erode under a roof whose bonds hold blocks (issue 32, point 6).
    opening_zone: float = key("opening_zone_radius_mm", MM, at_least(0, "0: no zone"), default=0.0)
    opening_zone_strength: float | None = key("opening_zone_strength_N",
                                              allowed=at_least(0, "with opening_zone_radius_mm > 0"), default=None)

    def __post_init__(self) -> None:
        check_keys(self)
        if (self.tensile_stress is None) != (self.shear_stress is None):
            raise ValueError("strata.bonds.tensile_strength_Pa and strata.bonds.shear_strength_Pa go together: "
                             "give both (strengths as stresses) or neither (strengths as forces, _N)")
        if (self.opening_zone > 0) != (self.opening_zone_strength is not None):
            raise ValueError("strata.bonds.opening_zone_radius_mm (> 0) and strata.bonds.opening_zone_strength_N "
                             "go together: give both (a zone of other bonds around the opening) or neither")
        if self.opening_zone > 0 and self.by_stress:
            raise ValueError("strata.bonds.opening_zone_strength_N is a force: use it with tensile_strength_N and "
                             "shear_strength_N, not with the _Pa strengths")

    @property
    def by_stress(self) -> bool:
        """True when the strengths are stresses over the bond section (the ``_Pa`` keys)."""
        return self.tensile_stress is not None

    def deck_variables(self) -> dict[str, float]:
        """``tensile_strength``, ``shear_strength`` and ``bond_area`` of the decks'
        ``fix bond/contacts`` (``bond_area``: the disks' thickness, 1 m, for stresses; 0 for forces)."""
        if self.by_stress:
            return dict(tensile_strength=self.tensile_stress, shear_strength=self.shear_stress, bond_area=1.0)
        return dict(tensile_strength=self.tensile_strength, shear_strength=self.shear_strength, bond_area=0.0)


@dataclass(frozen=True)
class StrataConfig:
    """A whole strata model. Construction checks every part and how they fit together."""

    domain: Domain = field(default_factory=Domain)
    tunnel: Tunnel = field(default_factory=Tunnel)
    opening: Opening = field(default_factory=Opening)
    particles: Particles = field(default_factory=Particles)
    contacts: Contacts = field(default_factory=Contacts)
    bonds: Bonds = field(default_factory=Bonds)

    def __post_init__(self) -> None:
        ring, box, d_max = self.tunnel_geometry, self.domain, self.particles.d_max
        # The tunnel must leave room for at least two of the largest disks on every side.
        margin = 2 * d_max
        fits = (ring.cx - ring.radius >= margin and ring.cx + ring.radius <= box.width - margin
                and ring.cy - ring.radius >= margin)
        _require(fits, "strata.tunnel", f"centre ({ring.cx / MM:.4g}, {ring.cy / MM:.4g}) mm, radius "
                 f"{ring.radius / MM:.4g} mm",
                 f"inside the {box.width / MM:g} x {box.height / MM:g} mm box with {margin / MM:.4g} mm (2 d_max) "
                 "to spare at the sides and bottom; check strata.tunnel.diameter_mm, strata.tunnel.crown_depth_mm, "
                 "strata.tunnel.centre_x_mm")
        circumference = 2 * math.pi * ring.radius
        if not self.opening.arc_length < 0.5 * circumference:
            refuse(self.opening, "arc_length", f"< half the ring's circumference ({0.5 * circumference / MM:.4g} mm)")
        if not self.opening.arc_length > d_max:
            refuse(self.opening, "arc_length", f"> {setting(self.particles, 'd_max')} mm, or no disk can pass "
                   "the opening")
        res = self.res
        if res < RES_MINIMUM and not self.particles.allow_small_res:
            raise ValueError(
                f"particle-size check RES = (L/d_min)/(1 + d_max/d_min) = {res:.3g} with L the tunnel "
                f"diameter is below {RES_MINIMUM:g}: use smaller disks (strata.particles.d_min_mm, "
                "strata.particles.d_max_mm) or set strata.particles.allow_small_res = true to run anyway")

    @property
    def tunnel_geometry(self) -> TunnelGeometry:
        cx = self.domain.width / 2 if self.tunnel.centre_x is None else self.tunnel.centre_x
        radius = self.tunnel.diameter / 2
        return TunnelGeometry(cx=cx, cy=self.domain.height - self.tunnel.crown_depth - radius, radius=radius)

    @property
    def res(self) -> float:
        """Deisman's RES with L the tunnel diameter, as the paper uses it (diameters)."""
        p = self.particles
        return (self.tunnel.diameter / p.d_min) / (1.0 + p.d_max / p.d_min)

    @property
    def opening_centre(self) -> tuple[float, float]:
        """The midpoint of the opening's arc on the wall (m)."""
        return tuple(float(v) for v in self.tunnel_geometry.point(self.opening.centre_deg))

    @property
    def opening_deg(self) -> tuple[float, float]:
        """The opening as (start, end) angles from the crown, clockwise."""
        return opening_arc(self.opening.centre_deg, self.opening.arc_length, self.tunnel_geometry.radius)

    @property
    def pocket(self) -> tuple[float, float, float]:
        """Centre (m) and radius (m) of the circle that opens the wall: centred on the ring at
        the opening's middle, it cuts the ring exactly at the opening's two ends."""
        ring = self.tunnel_geometry
        span = self.opening.arc_length / ring.radius
        x, y = ring.point(self.opening.centre_deg)
        return float(x), float(y), 2.0 * ring.radius * math.sin(span / 4.0)

    @property
    def opening_edges(self) -> tuple[tuple[float, float], tuple[float, float], float]:
        """Centres (m) of the rounded edges of the lining at the two ends of the opening, and
        their radius (m), for ``common/tunnel_wall_open.in``.

        Without an edge, a disk straddling an end of the opening meets the wall only once its
        radial projection leaves the opening, and then at the full overlap it already has:
        a 5e4 N contact out of nothing, measured on the regression case, that threw a disk
        out at 29 m/s. A rounded edge of radius ``d_min / 10`` at each end makes that contact
        grow from zero. Its centre lies that radius inside the ring at the end's angle, so
        the edge is tangent to the ring line there and stays within the lining: opening the
        wall overlaps no disk of the bed at rest (an edge centred on the ring line did, and
        gave the first interval's loads a 2.6 MPa spike on the regression case).
        """
        ring = self.tunnel_geometry
        half = math.degrees(self.opening.arc_length / ring.radius) / 2.0
        edge = 0.1 * self.particles.d_min
        inner = TunnelGeometry(ring.cx, ring.cy, ring.radius - edge)
        ends = [tuple(float(v) for v in inner.point(self.opening.centre_deg + side * half)) for side in (-1, 1)]
        return ends[0], ends[1], edge

    def level_key(self) -> str:
        """A short hash of what shapes the level bed the tunnel is cut from: box, disks, contacts."""
        payload = {name: asdict(getattr(self, name)) for name in ("domain", "particles", "contacts")}
        if self.contacts.rolling_friction == 0:
            del payload["contacts"]["rolling_friction"]
        payload["level_recipe"] = LEVEL_RECIPE
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]

    def bed_key(self) -> str:
        """A short hash of everything that shapes the consolidated, bonded bed (not the opening)."""
        payload = {name: asdict(getattr(self, name))
                   for name in ("domain", "tunnel", "particles", "contacts", "bonds")}
        # Rolling resistance came later: left out while off, so that beds built before it
        # keep their keys, and in once on, so that they are not reused for a soil with it.
        if self.contacts.rolling_friction == 0:
            del payload["contacts"]["rolling_friction"]
        # Likewise the strengths as stresses.
        if not self.bonds.by_stress:
            del payload["bonds"]["tensile_stress"], payload["bonds"]["shear_stress"]
        if self.bonds.weight_at_bonding == 1.0:
            del payload["bonds"]["weight_at_bonding"]
        if self.bonds.opening_zone == 0:
            del payload["bonds"]["opening_zone"], payload["bonds"]["opening_zone_strength"]
        else:
            payload["opening"] = asdict(self.opening)  # the zone is placed on it
        # Bumped whenever the way a bed is built changes (2: consolidated under buoyancy),
        # so that beds built the old way are not reused.
        payload["recipe"] = BED_RECIPE
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]


STRATA_SECTIONS = (Domain, Tunnel, Opening, Particles, Contacts, Bonds)
"""The classes of the ``[strata.*]`` tables, in the order the docs list them."""


def strata_from_toml(document: dict) -> StrataConfig:
    """The strata model of a parsed TOML document's ``[strata.*]`` tables (units in key names).

    Examples
    --------
    >>> config = strata_from_toml({"particles": {"d_min_mm": 2.0, "d_max_mm": 4.0}})
    >>> round(config.res, 2), round(config.tunnel_geometry.cy, 3)
    (20.67, 0.198)
    """
    tables = {cls.SECTION.removeprefix("strata."): cls for cls in STRATA_SECTIONS}
    reject_unknown_sections(document, set(tables))
    bonds = document.get("bonds") or {}
    as_force = sorted(k for k in bonds if k.endswith("_strength_N"))
    as_stress = sorted(k for k in bonds if k.endswith("_strength_Pa"))
    if as_force and as_stress:
        raise ValueError(f"strata.bonds: {', '.join(as_force)} and {', '.join(as_stress)} both given: "
                         "bond strengths are either forces (_N) or stresses (_Pa)")
    parts = {name: read_section(cls, document.get(name), cls.SECTION) for name, cls in tables.items()}
    return StrataConfig(**parts)
