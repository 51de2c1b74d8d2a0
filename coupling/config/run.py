"""A whole cavein run read from one TOML file: the strata model and the coupling settings.

TOML layout (units in the key names; every key optional, unknown keys refused)::

{layout}

``strata.bonds``: the strengths are forces (``_N``) or, both given, stresses over the bond
section (``_Pa``). ``coupling``: ``snapshot_every`` and ``checkpoint_every`` count coupling
intervals; ``engine`` is ``"lammps"`` or ``"liggghts"``, the DEM code that runs the strata
stage (:mod:`cavein.coupling.engines`).
"""
from __future__ import annotations

import functools
import math
import pathlib
from dataclasses import dataclass, field
from typing import ClassVar

from cavein.coupling.config.strata import STRATA_SECTIONS, Contacts, Domain, StrataConfig, strata_from_toml
from cavein.coupling.config.limits import check_counts
from cavein.coupling.config.timestep import critical_timestep, stable_timestep
from cavein.coupling.flow.permeability import SOILS
from cavein.coupling.geometry.grid import CellGrid
from cavein.structural.tomlio import (Allowed, above, at_least, check_keys, key, one_of, read_section, read_toml_file, refuse,
                               reject_unknown_sections, setting, toml_layout, toml_name, whole, within)


#: The DEM codes that can run the strata stage (:mod:`cavein.coupling.engines`).
ENGINES = ("lammps", "liggghts")

#: The seepage force laws (``[coupling] drag_law``).
DRAG_LAWS = ("paper", "total")

#: How the leakage run dissipates energy (``[coupling] damping_mode``, see :class:`CouplingSettings`).
DAMPING_MODES = ("local", "viscous", "none")


@dataclass(frozen=True)
class CouplingSettings:
    """How the leakage stage is run (SI units).

    ``interval``: coupling interval (s), the fluid field is held fixed within it (paper:
    0.01 s). ``cell``: porosity cell size (m, paper: 20 mm): the cells whose porosity sets
    the Kozeny-Carman conductivity. ``pressure_cell``: the cells of the pressure and the
    drag (m; None: ``cell``, the paper's single grid); a whole fraction of ``cell`` (at least
    ``d_max`` with the LIGGGHTS engine), so that the head held on the opening's wall reaches the disks of the face
    (:mod:`cavein.coupling.leakage.flow`). ``soil``: Table 1 soil whose
    measured conductivity the bed's initial porosity maps to (Kozeny-Carman is calibrated on
    the consolidated bed's measured area porosity, converted to 3D). ``water_table``: elevation (m; None: the strata top). ``snapshot_every`` and
    ``checkpoint_every``: in intervals. ``keep_checkpoints_every``: the checkpoints at these
    intervals are kept (each with its coupling state, ``checkpoint.<interval>.json``), for
    ``cavein branch`` to start one-change checks from (None: only the last is kept). ``timestep``: None picks a fifth of sqrt(m_min/k).
    ``max_speed``: a disk faster than this stops the run as unstable (m/s).
    ``drag_law``: the seepage force on a disk: ``"paper"``, ``V gamma_w i`` (the paper's
    equation 2, the pore-pressure gradient on the disk's own volume), or ``"total"``,
    ``V gamma_w i / (1 - n)``: the whole seepage force of Darcy flow, ``gamma_w i`` per unit
    volume of soil, shared by its disks (n: the porosity cell's area porosity), which adds
    the fluid-grain drag ``n gamma_w i`` per unit volume that the paper's form leaves out.
    The buoyancy ``V gamma_w`` is the same in both (:mod:`cavein.coupling.leakage.flow`).
    ``stop_at_surface_settlement``: the run ends after the interval in which the surface
    layer (the monitoring layer at the cover's height) has settled this much (m), or at
    ``duration`` (None: at ``duration``). ``balance_threshold``: at the end of each interval, when the rank holding the most disks
    holds more than this times the mean, LAMMPS shifts the ranks' subdomain boundaries until
    they hold about as many (``fix balance``; the cave empties part of the box).
    ``liggghts_cohesion``: cohesion energy density (J/m^3) of LIGGGHTS's sjkr cohesion
    between disks, engine liggghts only (0: none). ``engine``: the
    DEM code of the strata stage, ``"lammps"`` (default) or ``"liggghts"``.
    ``damping_mode``: how the leakage run dissipates energy (:data:`DAMPING_MODES`):
    ``"local"`` (default), PFC local damping of coefficient ``damping`` (None keeps the bed's
    ``strata.contacts.damping``); ``"viscous"``, a normal dashpot of ``contact_damping``
    (fraction of critical, in (0, 1)) on every disk-disk and disk-wall contact, and no local
    damping; ``"none"``, neither (friction alone dissipates). Their laws, measured in
    ``tests/test_damping.py``: local damping scales a free fall to (1 - damping) of the
    buoyant one and gives a wall restitution sqrt((1 - damping)/(1 + damping)); the dashpot
    leaves the free fall buoyant and gives a restitution of about
    exp(-pi beta / sqrt(1 - beta^2)) (a little above: the contact's pull is cut off).
    PFC practice: a bed is prepared quasi-statically with heavy damping, and a flow is then
    run with less, since local damping slows every falling grain (0.7 leaves 0.3 g of free
    fall) and stabilises the arches over an opening.
    """

    SECTION: ClassVar[str] = "coupling"

    interval: float = key("interval_s", allowed=above(0), default=0.01)
    duration: float = key("duration_s", allowed=above(0), default=1.0)
    cell: float = key("cell_mm", 1e-3, above(0), default=0.02)
    pressure_cell: float | None = key("pressure_cell_mm", 1e-3, above(0, "a whole fraction of cell_mm"), default=None)
    soil: str = key("soil", None, one_of(*sorted(SOILS), note="Table 1"), default="B")
    water_table: float | None = key("water_table_mm", 1e-3, Allowed(note="elevation, at or above the strata top"),
                                    default=None)
    snapshot_every: int = key("snapshot_every", None, whole(1, note="intervals"), default=10)
    checkpoint_every: int = key("checkpoint_every", None, whole(1, note="intervals"), default=10)
    keep_checkpoints_every: int | None = key(
        "keep_checkpoints_every", None, whole(1, note="intervals; left out: only the last checkpoint is kept"),
        default=None)
    flow_method: str = key("flow_method", None, one_of("direct", "amg"), default="direct")
    timestep: float | None = key("timestep_s", allowed=above(0, "left out: a fifth of sqrt(m_min/k)"), default=None)
    max_speed: float = key("max_speed_m_s", allowed=above(0), default=20.0)
    engine: str = key("engine", None, one_of(*ENGINES), default="lammps")
    liggghts_cohesion: float = key("liggghts_cohesion_J_m3", allowed=at_least(0, "engine liggghts only"), default=0.0)
    damping_mode: str = key("damping_mode", None, one_of(*DAMPING_MODES), default="local")
    damping: float | None = key("damping", allowed=within(0, 1, "[)", "damping_mode local; left out: the bed's"),
                                default=None)
    contact_damping: float | None = key("contact_damping", allowed=within(0, 1, "()", "damping_mode viscous only"),
                                        default=None)
    drag_law: str = key("drag_law", None, one_of(*DRAG_LAWS), default="paper")
    stop_at_surface_settlement: float | None = key(
        "stop_at_surface_settlement_mm", 1e-3, above(0, "the surface layer's settlement; left out: the whole duration_s"),
        default=None)
    balance_threshold: float = key("balance_threshold", allowed=at_least(
                                   1, "most disks on a rank over the mean; above the rank count: never"),
                                   default=1.1)

    def __post_init__(self) -> None:
        check_keys(self)
        cell = setting(self, "cell")
        rules = [
            ("pressure_cell", self.pressure_cell is None or self.pressure_cell <= self.cell * (1 + 1e-9),
             f"at most {cell} mm"),
            ("pressure_cell", self.pressure_cell is None
             or abs(self.cell / self.pressure_cell - round(self.cell / self.pressure_cell)) < 1e-6,
             f"a whole fraction of {cell} mm (e.g. {self.cell * 1e3 / 2:g}, {self.cell * 1e3 / 4:g} mm)"),
            ("liggghts_cohesion", self.liggghts_cohesion == 0 or self.engine == "liggghts",
             f"0 unless {toml_name(CouplingSettings, 'engine')} = 'liggghts' (the LAMMPS engine's cohesion "
             "is its bonds)"),
            ("damping", self.damping is None or self.damping_mode == "local",
             f"left out unless {toml_name(CouplingSettings, 'damping_mode')} = 'local' (the "
             f"{self.damping_mode!r} mode has no local damping)"),
            ("contact_damping", (self.contact_damping is None) == (self.damping_mode != "viscous"),
             f"given if and only if {toml_name(CouplingSettings, 'damping_mode')} = 'viscous'"),
            ("damping_mode", self.damping_mode != "viscous" or self.engine == "lammps",
             f"'local' or 'none' with {toml_name(CouplingSettings, 'engine')} = {self.engine!r} (the "
             "contact dashpot is set up for the LAMMPS engine only)"),
            ("keep_checkpoints_every", self.keep_checkpoints_every is None
             or self.keep_checkpoints_every % self.checkpoint_every == 0,
             f"a multiple of {toml_name(CouplingSettings, 'checkpoint_every')} = {self.checkpoint_every} (a kept "
             "checkpoint is one that was written)"),
        ]
        for name, ok, allowed in rules:
            if not ok:
                refuse(self, name, allowed)

    @property
    def refine(self) -> int:
        """Pressure cells per porosity cell along x and y."""
        return 1 if self.pressure_cell is None else int(round(self.cell / self.pressure_cell))


@dataclass(frozen=True)
class RunConfig:
    """The strata model and its coupling settings, checked together."""

    strata: StrataConfig = field(default_factory=StrataConfig)
    coupling: CouplingSettings = field(default_factory=CouplingSettings)

    def __post_init__(self) -> None:
        name = functools.partial(toml_name, CouplingSettings)
        _check_duration(self.coupling, name)
        largest = critical_timestep(self.strata)
        if self.coupling.timestep is not None and self.coupling.timestep > largest:
            raise ValueError(
                f"{name('timestep')} = {self.coupling.timestep:.3g} s is too large for kn and the "
                f"lightest disk: the largest stable timestep is sqrt(m_min/k) = {largest:.3g} s "
                f"(cavein's default is a fifth of it, {0.2 * largest:.3g} s)")
        if self.timestep > self.coupling.interval:
            raise ValueError(f"{name('interval')} = {self.coupling.interval} s is shorter than one "
                             f"timestep ({self.timestep:.3g} s)")
        if self.coupling.stop_at_surface_settlement is not None:
            from cavein.coupling.leakage.monitor import LAYER_HEIGHTS, is_surface_layer
            if not any(is_surface_layer(h, self.strata) for h in LAYER_HEIGHTS):
                raise ValueError(
                    f"{name('stop_at_surface_settlement')} needs a surface layer: the monitoring layers lie "
                    f"{', '.join(f'{1e3 * h:g}' for h in LAYER_HEIGHTS)} mm above the crown, and the cover "
                    f"({toml_name(type(self.strata.tunnel), 'crown_depth')} = {1e3 * self.strata.tunnel.crown_depth:g}) "
                    "is none of them (within d_max); leave it out")
        d_max = self.strata.particles.d_max
        pressure_cell = self.coupling.cell / self.coupling.refine
        if self.engine == "liggghts" and pressure_cell < d_max * (1 - 1e-9):
            # The LIGGGHTS engine splits a disk's area over at most 2 x 2 cells.
            raise ValueError(
                f"{name('pressure_cell')} = {pressure_cell * 1e3:g} mm is smaller than the largest disk "
                f"(strata.particles.d_max_mm = {d_max * 1e3:g}): with engine 'liggghts' a pressure cell must be "
                "at least d_max")
        box = self.strata.domain
        top = CellGrid.covering(0.0, box.width, 0.0, box.height, self.coupling.cell)
        top = top.y0 + top.height
        if self.water_table < top - 1e-12 and self.coupling.water_table is None:
            # The user left the water table out (at the strata top): the cell size is what they wrote.
            cell = self.coupling.cell * 1e3
            height = box.height * 1e3
            fits = [d for d in range(1, int(height) + 1) if abs(height / d - round(height / d)) < 1e-9]
            near = sorted(fits, key=lambda d: abs(d - cell))[:3]
            raise ValueError(
                f"{name('cell')} = {cell:g} mm does not divide {toml_name(Domain, 'height')} = {height:g} mm: the "
                f"flow grid's top ({top * 1e3:g} mm, whole cells) is above the strata top, where the water table "
                f"is ({name('water_table')} left out); pick a cell size that divides the height (the nearest whole "
                f"ones: {', '.join(f'{d:g}' for d in sorted(near))} mm), or set {name('water_table')} >= "
                f"{top * 1e3:g}")
        if self.water_table < top - 1e-12:
            raise ValueError(
                f"{name('water_table')} = {self.water_table * 1e3:g} mm is below the top of the flow grid "
                f"({top * 1e3:g} mm: {toml_name(Domain, 'height')} = {box.height * 1e3:g} rounded up to whole "
                f"cells of {name('cell')} = {self.coupling.cell * 1e3:g}); pick a cell size that divides "
                f"the height, or set {name('water_table')} at or above the grid top")
        if self.water_table < self.strata.domain.height - 1e-12:
            raise ValueError(f"{name('water_table')} = {self.water_table * 1e3:g} mm is below the strata "
                             f"top ({self.strata.domain.height * 1e3:g} mm): a free surface inside the soil "
                             "is not modelled")
        check_counts(self, name)

    @property
    def engine(self) -> str:
        return self.coupling.engine

    @property
    def timestep(self) -> float:
        return self.coupling.timestep or stable_timestep(self.strata)

    @property
    def leakage_damping(self) -> float:
        """PFC local damping of the leakage run: 0 unless ``damping_mode`` is ``"local"``;
        then ``[coupling] damping``, else the bed's."""
        if self.coupling.damping_mode != "local":
            return 0.0
        d = self.coupling.damping
        return self.strata.contacts.damping if d is None else float(d)

    @property
    def contact_damping(self) -> float:
        """Normal dashpot of the leakage run's contacts, a fraction of critical (0: none)."""
        d = self.coupling.contact_damping
        return 0.0 if d is None else float(d)

    @property
    def water_table(self) -> float:
        w = self.coupling.water_table
        return self.strata.domain.height if w is None else w

    @property
    def steps_per_interval(self) -> int:
        return max(1, int(round(self.coupling.interval / self.timestep)))

    @property
    def intervals(self) -> int:
        # A whole number by the check of __post_init__ (_check_duration).
        return int(round(self.coupling.duration / self.coupling.interval))


def _check_duration(coupling: CouplingSettings, name) -> None:
    """The run is a whole number of coupling intervals: refuse an interval longer than the
    duration, or a duration between two whole numbers of intervals, naming the nearest two."""
    interval, duration = coupling.interval, coupling.duration
    if interval > duration * (1 + 1e-9):
        raise ValueError(f"{name('interval')} = {interval:g} s is longer than {name('duration')} = {duration:g} s: "
                         f"the run is a whole number of coupling intervals; make {name('duration')} at least "
                         f"{interval:g} s")
    count = duration / interval
    if abs(count - round(count)) > 1e-6 * max(1.0, count):
        below, above_ = math.floor(count), math.floor(count) + 1
        nearest = " or ".join(f"{n * interval:.6g} s ({n:,} intervals)" for n in (below, above_) if n >= 1)
        raise ValueError(f"{name('duration')} = {duration:g} s is not a whole number of {name('interval')} = "
                         f"{interval:g} s intervals ({count:.6g}): the nearest durations are {nearest}")


def run_config_from_toml(document: dict) -> RunConfig:
    """The run described by a parsed TOML document (see the module docstring)."""
    reject_unknown_sections(document, {"strata", "coupling", "ring", "report", "moments"})
    strata = strata_from_toml(document.get("strata", {}))
    coupling = read_section(CouplingSettings, document.get("coupling"), CouplingSettings.SECTION)
    return RunConfig(strata=strata, coupling=coupling)


def load_run_config(path: pathlib.Path) -> RunConfig:
    """Read and check a run config file; errors name the file and the key."""
    path = pathlib.Path(path)
    document = read_toml_file(path)
    try:
        return run_config_from_toml(document)
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from error


# The key list of the module docstring, from the key tables (no docstring under python -OO).
if __doc__:
    __doc__ = __doc__.replace("{layout}", toml_layout(*STRATA_SECTIONS, CouplingSettings))
