"""Build the consolidated bed once, keyed by the parameters that made it, and reuse it.

A bed folder ``<cache>/bed-<key>/`` holds ``bed.restart`` (binary restart: positions, radii
and, once bonded, the bond state), ``bed.data`` (a data file for other tools) and
``bed.json`` (what was measured). Stage 2 bonds the bed (when bonds are on) and brings it
to a static rest; ``at_rest.restart`` holds that state, where the leakage stage starts, and
the loads in ``bed.json`` are measured on it. ``bed.json`` is written last, atomically: a
folder without it is an unfinished build and is built again.

Stage 1 (packing and consolidation, the costly part) does not depend on the bonds, so its
result is also kept in ``<cache>/pack-<key>/`` (``bed.restart``, ``bed.data``, ``pack.json``),
keyed by everything but the bonds: beds that differ only in their bonds (a calibration or
a sweep over bond strength) are bonded from the same consolidated packing.

How the tunnel gets into the bed (``lammps_inputs/strata_pack.in``, recipe 4 of
:data:`coupling.config.strata.BED_RECIPE`). The bed is packed and settled as level ground,
without the tunnel; then the disks whose centres lie within ``CORE_MARGIN d_min`` of the
tunnel's radius are deleted, the wall grows (frictionless) from the largest circle clear
of the rest to its radius, the bed settles again, and stage 2 bonds it at rest.

Why. Beds up to recipe 3 were packed and settled around the fixed wall: the column below
the tunnel compacted away from the invert while the soil above settled onto the crown, so
at rest the ring was loaded like a rigid conduit in a settling fill (quick preset: the
three invert sectors 0.62 kPa against 3.64 at the crown; the soil's vertical resultant on
the tunnel, summed from the sector normal loads, pointed down, -381 N/m, where level ground
would hold it up with the buoyant weight of the soil it replaces, gamma' pi R^2 = 164 N/m). Settled first, the bed carries
its weight geostatically; what the tunnel then takes from it depends only on how the wall
meets the disks that straddle its line. A servo that lowers the tunnel cannot help: the
tunnel must end where the config puts it, and moving it back is the elastic reverse of
the servo. Growing the wall from inside, so that every straddling disk is pushed out, jams
them against the dense bed below (deleting only the centres inside the radius: invert
sectors 13.5 kPa against 3.1 at the crown, resultant +898 N/m); deleting every disk within
d_min / 2 beyond it leaves the invert hanging again (-86 N/m). The margin is therefore a
setting, not a law: 0.375 d_min gave +264 N/m (invert over crown 1.56), 0.425 d_min +26
N/m (0.76), each on one quick bed, and 0.425 is kept, the side that does not overload the
invert. The 12 sector loads of a single bed still scatter far more than 35 % around the
geostatic curve on these coarse disks (4 to 9 per sector arc): the force-chain noise of one
packing, which no choice of the margin removes (README, "The bed at rest").
"""
from __future__ import annotations

import dataclasses
import json
import math
import pathlib
import shutil
from dataclasses import asdict, dataclass

import lammps
import numpy as np

from coupling.config.strata import StrataConfig
from coupling.config.timestep import stable_timestep
from coupling.flow.water import GAMMA_W
from coupling.lammps.contacts import bond_counts
from coupling.lammps.data_files import write_disk_data
from coupling.lammps.decks import run_deck
from coupling.lammps.measure import bed_porosity, bed_surface, bed_weight, wall_reaction
from coupling.lammps.plugin import DarcyDragFix, load_plugin
from coupling.lammps.wall import wall_contacts
from coupling.output.atomic import write_json_atomic
from coupling.strata.packing import loose_cloud
from coupling.strata.sectors import sector_loads

EXPAND_TIME = 0.02      # s: radius growth from the loose cloud to full size
RELAX_TIME = 0.01       # s: frictionless relaxation in the closed box
GROW_TIME = 0.05        # s: growth of the tunnel wall to its radius in the consolidated bed
CORE_MARGIN = 0.425     # x d_min: how far beyond the tunnel's radius disk centres are deleted
MAX_SETTLE_TIME = 1.0   # s: upper bound on settling under gravity
SETTLE_SPEED = 1e-3     # m/s: rms speed below which the bed counts as at rest
STATIC_TIME = 0.6       # s: longest final phase under viscous damping only (0.3 left the tiny
                        # example's recipe-4 bed creeping at 2.2e-4 m/s; it rests after 0.44 s)
STATIC_SPEED = 1e-4     # m/s: rms speed that ends it
STATIC_RELAXATION = 3e-4  # s: relaxation time m/gamma of a mean disk in that phase


@dataclass(frozen=True)
class Bed:
    """A consolidated bed on disk and what was measured of it (SI units; forces per metre).

    ``weight`` is the disks' weight and ``buoyancy`` the upward force of the pore water on
    them; at rest the walls carry the difference (``wall_reaction``).
    """

    folder: pathlib.Path
    key: str
    atoms: int
    porosity: float
    surface: float
    timestep: float
    settle_time: float
    weight: float
    buoyancy: float
    wall_reaction: tuple[float, float]
    sector_pressure_kpa: tuple[float, ...]
    bonds: int = 0
    res: float = 0.0

    @property
    def restart(self) -> pathlib.Path:
        """The consolidated bed before bonding (binary restart, contact history included)."""
        return self.folder / "bed.restart"

    @property
    def at_rest(self) -> pathlib.Path:
        """The bed at static rest, bonded when bonds are on: the start of the leakage stage."""
        return self.folder / "at_rest.restart"

    @property
    def data(self) -> pathlib.Path:
        return self.folder / "bed.data"


def mean_disk_mass(config: StrataConfig) -> float:
    """Mass (kg, unit thickness) of a disk of the mean area of the size distribution."""
    p = config.particles
    return p.density * math.pi / 4 * (p.d_min ** 2 + p.d_min * p.d_max + p.d_max ** 2) / 3


def model_variables(config: StrataConfig, dt: float | None = None,
                    damping: float | None = None) -> dict[str, object]:
    """Deck variables every strata stage shares: box, tunnel wall, contacts, timestep, damping.

    A stage that runs at its own timestep ``dt`` (s) or PFC local ``damping`` passes them
    here; left out, they are the bed stages' (:func:`stable_timestep`, ``contacts.damping``).
    """
    ring, c = config.tunnel_geometry, config.contacts
    dt = stable_timestep(config) if dt is None else dt
    damping = c.damping if damping is None else damping
    return dict(dt=dt, width=config.domain.width, height=config.domain.height,
                gamma_w=GAMMA_W,
                tunnel_cx=ring.cx, tunnel_cy=ring.cy, tunnel_r=ring.radius,
                kn=c.kn, ks=c.ks, friction=c.friction, wall_kn=c.wall_kn, wall_ks=c.wall_ks,
                wall_friction=c.wall_friction, damping=damping, rolling_friction=c.rolling_friction,
                skin=0.3 * config.particles.d_max)


def pack_variables(config: StrataConfig, loose_data: pathlib.Path, scale: float,
                   folder: pathlib.Path) -> dict[str, object]:
    """The variables of ``strata_pack.in`` for this model."""
    dt = stable_timestep(config)
    return dict(model_variables(config), data=loose_data, scale=scale,
                expand_steps=int(EXPAND_TIME / dt), relax_steps=int(RELAX_TIME / dt),
                settle_steps=int(MAX_SETTLE_TIME / dt), settle_speed=SETTLE_SPEED,
                grow_steps=int(GROW_TIME / dt),
                core_r=config.tunnel_geometry.radius + CORE_MARGIN * config.particles.d_min,
                out_restart=folder / "bed.restart", out_data=folder / "bed.data")


def open_bed(config: StrataConfig, bed: "Bed", log: pathlib.Path | None = None, comm=None,
             source: str = "data", setup: bool = True):
    """A LAMMPS instance holding ``bed`` with all its forces set up (``strata_state.in``).

    Returns ``(lmp, plugin_library)``. ``source`` is ``"data"`` (the consolidated bed) or
    ``"restart"`` (the bonded bed, with its bond state). With ``setup=False`` the instance
    only has the plugin loaded, for a deck that sets the bed up itself (``strata_bond.in``,
    ``strata_leak.in``).
    """
    args = ["-log", str(log) if log else "none", "-screen", "none", "-nocite"]
    lmp = lammps.lammps(cmdargs=args) if comm is None else lammps.lammps(comm=comm, cmdargs=args)
    library = load_plugin(lmp)
    if not setup:
        return lmp, library
    path = bed.data if source == "data" else bed.at_rest
    run_deck(lmp, "strata_state.in", dict(model_variables(config), bed=path, bed_format=source))
    return lmp, library


def load_bed(folder: pathlib.Path) -> Bed | None:
    """The finished bed in ``folder``, or None."""
    record = folder / "bed.json"
    if not record.is_file():
        return None
    values = json.loads(record.read_text())
    values["wall_reaction"] = tuple(values["wall_reaction"])
    values["sector_pressure_kpa"] = tuple(values["sector_pressure_kpa"])
    return Bed(folder=folder, **{k: v for k, v in values.items() if k != "folder"})


def pack_key(config: StrataConfig) -> str:
    """The bed key of ``config`` with its bonds left out: what shapes stage 1 alone."""
    return dataclasses.replace(config, bonds=type(config.bonds)()).bed_key()


def build_bed(config: StrataConfig, cache: pathlib.Path, comm=None) -> Bed:
    """Reuse the bed of ``config`` from ``cache`` or build it (collective under MPI)."""
    folder = cache / f"bed-{config.bed_key()}"
    existing = load_bed(folder)
    if existing is not None:
        return existing
    pack_folder = cache / f"pack-{pack_key(config)}"
    packed = _load_pack(pack_folder)
    if packed is None:
        packed = _pack(config, pack_folder, comm)
    rank = 0 if comm is None else comm.rank
    if rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
        for name in ("bed.data", "bed.restart"):
            shutil.copyfile(pack_folder / name, folder / name)
    if comm is not None:
        comm.Barrier()
    bed = Bed(folder=folder, key=config.bed_key(), atoms=packed["atoms"], porosity=packed["porosity"],
              surface=packed["surface"], timestep=stable_timestep(config), settle_time=packed["settle_time"],
              weight=0.0, buoyancy=0.0, wall_reaction=(0.0, 0.0), sector_pressure_kpa=(), res=config.res)
    bed = bring_to_rest(config, bed, comm)
    if rank == 0:
        write_json_atomic(folder / "bed.json", {k: (str(v) if isinstance(v, pathlib.Path) else v)
                                          for k, v in asdict(bed).items()})
    return bed


def _load_pack(folder: pathlib.Path) -> dict | None:
    record = folder / "pack.json"
    return json.loads(record.read_text()) if record.is_file() else None


def _pack(config: StrataConfig, folder: pathlib.Path, comm=None) -> dict:
    """Stage 1 (``strata_pack.in``): pack, consolidate; ``pack.json`` records what was measured."""
    rank = 0 if comm is None else comm.rank
    if rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
        cloud = loose_cloud(config)
        write_disk_data(folder / "loose.data", cloud.x, cloud.y, cloud.diameter * cloud.scale,
                        (0.0, config.domain.width, 0.0, config.domain.height),
                        density=config.particles.density)
        scale = cloud.scale
    else:
        scale = None
    if comm is not None:
        scale = comm.bcast(scale, root=0)
    args = ["-log", str(folder / "pack.log"), "-screen", "none", "-nocite"]
    lmp = lammps.lammps(cmdargs=args) if comm is None else lammps.lammps(comm=comm, cmdargs=args)
    try:
        library = load_plugin(lmp)
        run_deck(lmp, "strata_pack.in", pack_variables(config, folder / "loose.data", scale, folder))
        settle_time = lmp.get_thermo("time") - (EXPAND_TIME + RELAX_TIME)
        surface = bed_surface(lmp)
        porosity = bed_porosity(lmp, library, config, surface)
        atoms = int(lmp.get_natoms())
    finally:
        lmp.close()
    packed = dict(atoms=atoms, porosity=porosity, surface=surface, settle_time=settle_time)
    if rank == 0:
        write_json_atomic(folder / "pack.json", packed)
    return packed


def bring_to_rest(config: StrataConfig, bed: Bed, comm=None) -> Bed:
    """Stage 2 (``strata_bond.in``): bond the bed, bring it to static rest, measure its loads."""
    lmp, library = open_bed(config, bed, log=bed.folder / "rest.log", comm=comm, setup=False)
    try:
        b = config.bonds
        run_deck(lmp, "strata_bond.in", dict(
            model_variables(config), bed=bed.data, bed_format="data",
            bonding="yes" if b.enabled else "no", gap_tolerance=b.gap_tolerance, **b.deck_variables(),
            static_gamma=mean_disk_mass(config) / STATIC_RELAXATION,
            static_steps=int(STATIC_TIME / bed.timestep), settle_speed=STATIC_SPEED,
            out_restart=bed.at_rest))
        loads = sector_loads(config.tunnel_geometry, *wall_contacts(lmp))
        return dataclasses.replace(
            bed, bonds=int(bond_counts(lmp)["intact"]), weight=bed_weight(lmp),
            buoyancy=DarcyDragFix.attach(lmp, library, "pore_water").total_drag()[1],
            wall_reaction=wall_reaction(lmp),
            sector_pressure_kpa=tuple(float(v) for v in loads.pressure_kpa))
    finally:
        lmp.close()
