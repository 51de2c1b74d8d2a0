"""Build the consolidated bed once, keyed by the parameters that made it, and reuse it.

A bed folder ``<cache>/bed-<key>/`` holds ``bed.restart`` (binary restart: positions, radii
and, once bonded, the bond state), ``bed.data`` (a data file for other tools) and
``bed.json`` (what was measured). Stage 2 bonds the bed (when bonds are on) and brings it
to a static rest; ``at_rest.restart`` holds that state, where the leakage stage starts, and
the loads in ``bed.json`` are measured on it. ``bed.json`` is written last, atomically: a
folder without it is an unfinished build and is built again. The rest writes checkpoints
(``rest.checkpoint.a`` and ``.b``, with ``rest.json``), and a build that finds them continues
the rest from the newest, as the level bed's settling does from its own.

The stages before are kept too, each in its own folder and reused by every bed that shares
it, so that a build killed in a later stage starts from the last finished one: stage 1,
``<cache>/level-<key>/`` (``level.restart``, ``level.json``), the level bed, keyed by the box,
disks and contacts alone (the costly part); stage 1b, ``<cache>/pack-<key>/`` (``bed.restart``,
``bed.data``, ``pack.json``), the tunnel cut into it, keyed by everything but the bonds, so
that beds which differ only in their bonds (a calibration, a sweep over bond strength) are
bonded from the same packing. Stage 2 starts from the restart, so the contacts keep their
tangential history: from the data file the bed re-settled and lost a quarter of the load the
floor servo had put on the invert (quick preset, 5 seeds: the soil's upward resultant on the
tunnel 108 to 144 N/m against 151 to 165 from the restart; level ground 163).

How the tunnel gets into the bed (``lammps_inputs/strata_tunnel.in``, recipe 5 of
:data:`cavein.coupling.config.strata.BED_RECIPE`). The bed is packed and settled as level ground,
without the tunnel (``strata_pack.in``). The tunnel is then cut out of it: disks wholly inside
the wall go, and each disk the wall line crosses is replaced by the largest disk inside its
part outside the wall (tangent to the wall on its radial line, its outer edge where it was;
parts under ``d_min / 2`` go, so the timestep stands). The wall, at its radius, then touches
the bed with no overlap, and the bed rests against it under gravity and buoyancy.

Why. A wall put into a bed in equilibrium should take over what the deleted disks carried
and move nothing else (a "wished-in-place" tunnel). Recipe 3 packed and settled the bed
around the fixed wall: the column below compacted away from the invert while the soil above
settled onto the crown, a rigid conduit in a settling fill (quick preset: invert sectors 0.62
kPa against 3.64 at the crown). Recipe 4 deleted the disks whose centres lay within 0.425
d_min beyond the radius and grew the wall from inside: the growth pushed every disk that
still crossed the line (up to 1.44 mm on the model test's 5 mm disks) into the dense bed,
which jammed them (model test: three contacts carried 2.8 of the wall's 4.1 kN/m, 28 and 47
kPa at 210 and 240 deg against 6 geostatic), and the margin left a gap elsewhere (27
contacts on the whole ring); the margin was a setting, chosen between overloading and
unloading the invert. The cut moves no disk inward or outward: what a crossed disk loses is
the part the tunnel now occupies, and its outer contacts keep their overlaps.
"""
from __future__ import annotations

import dataclasses
import json
import math
import pathlib
import shutil
import warnings
from dataclasses import asdict, dataclass

import lammps
import numpy as np

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.config.timestep import stable_timestep
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.lammps.contacts import bond_counts
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.measure import bed_porosity, bed_surface, bed_weight, wall_reaction
from cavein.coupling.lammps.plugin import DarcyDragFix, load_plugin
from cavein.coupling.lammps.wall import wall_contacts
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.strata.floor_servo import raise_floor, upward_resultant
from cavein.coupling.strata.free_field import FreeFieldStress, measure_free_field
from cavein.coupling.strata.geostatic import GRAVITY, buoyant_unit_weight
from cavein.coupling.strata.packing import loose_cloud
from cavein.coupling.strata.sectors import sector_loads

EXPAND_TIME = 0.02      # s: radius growth from the loose cloud to full size
RELAX_TIME = 0.01       # s: frictionless relaxation in the closed box
MAX_SETTLE_TIME = 1.0   # s: upper bound on settling under gravity
SETTLE_SPEED = 1e-3     # m/s: rms speed below which the bed counts as at rest
STATIC_TIME = 0.6       # s: longest final phase under viscous damping only (0.3 left the tiny
                        # example's recipe-4 bed creeping at 2.2e-4 m/s; it rests after 0.44 s)
STATIC_SPEED = 1e-4     # m/s: rms speed that ends it
STATIC_RELAXATION = 3e-4  # s: relaxation time m/gamma of a mean disk in that phase


@dataclass(frozen=True)
class Bed:
    """A consolidated bed on disk and what was measured of it (SI units; forces per metre).

    ``floor`` is the height of the box floor (m), raised when the tunnel went in
    (:mod:`cavein.coupling.strata.floor_servo`); every stage on this bed puts its floor there.
    ``replaced_weight`` is the buoyant weight of the solid the tunnel replaced and
    ``tunnel_uplift`` the soil's upward resultant on the tunnel at rest (N/m): equal in level
    ground.

    ``weight`` is the disks' weight and ``buoyancy`` the upward force of the pore water on
    them; at rest the walls carry the difference (``wall_reaction``).

    ``lateral_stress_ratio`` is the bed's own K = sigma_h / sigma_v and
    ``free_field_vertical_ratio`` its sigma_v over gamma' z, both measured at rest in the free
    field beside the tunnel (:mod:`cavein.coupling.strata.free_field`); None in a bed record
    from before they were kept (:func:`build_bed` measures them when it reuses such a bed).

    A bed depends on the rank count it was built on, in its last bits: the domain
    decomposition orders the sums of the contact forces differently, and a granular packing
    makes that a different sample within a few thousand steps. So each stage records its
    rank count, and :func:`build_bed` warns (:class:`BedFromOtherRanks`) when it reuses a
    stage built on another one.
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
    floor: float = 0.0
    replaced_weight: float = 0.0
    tunnel_uplift: float = 0.0
    lateral_stress_ratio: float | None = None
    free_field_vertical_ratio: float | None = None
    ranks: int | None = None
    """The MPI rank count of the bonded rest (None in a record from before it was kept)."""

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
                    damping: float | None = None, floor: float = 0.0) -> dict[str, object]:
    """Deck variables every strata stage shares: box, tunnel wall, contacts, timestep, damping.

    A stage that runs at its own timestep ``dt`` (s) or PFC local ``damping`` passes them
    here; left out, they are the bed stages' (:func:`stable_timestep`, ``contacts.damping``).
    ``floor`` (m) is the height of the box floor: a bed's :attr:`Bed.floor` once the tunnel is in.
    """
    ring, c = config.tunnel_geometry, config.contacts
    dt = stable_timestep(config) if dt is None else dt
    damping = c.damping if damping is None else damping
    return dict(dt=dt, width=config.domain.width, height=config.domain.height, ylo=floor,
                gamma_w=GAMMA_W,
                tunnel_cx=ring.cx, tunnel_cy=ring.cy, tunnel_r=ring.radius,
                kn=c.kn, ks=c.ks, friction=c.friction, wall_kn=c.wall_kn, wall_ks=c.wall_ks,
                wall_friction=c.wall_friction, damping=damping, rolling_friction=c.rolling_friction,
                skin=0.3 * config.particles.d_max)


def pack_variables(config: StrataConfig, loose_data: pathlib.Path, scale: float,
                   folder: pathlib.Path) -> dict[str, object]:
    """The variables of ``strata_pack.in`` (the level bed) for this model."""
    dt = stable_timestep(config)
    return dict(model_variables(config), data=loose_data, scale=scale,
                expand_steps=int(EXPAND_TIME / dt), relax_steps=int(RELAX_TIME / dt),
                settle_steps=int(MAX_SETTLE_TIME / dt), settle_speed=SETTLE_SPEED,
                checkpoint_steps=max(1, int(CHECKPOINT_TIME / dt)), checkpoint_a=folder / CHECKPOINTS[0],
                checkpoint_b=folder / CHECKPOINTS[1],
                out_restart=folder / "level.restart", out_data=folder / "level.data")


def tunnel_variables(config: StrataConfig, level: pathlib.Path, folder: pathlib.Path) -> dict[str, object]:
    """The variables of ``strata_tunnel.in`` (the tunnel cut out of the level bed ``level``)."""
    dt = stable_timestep(config)
    return dict(model_variables(config), level=level, r_min=config.particles.d_min / 2,
                density=config.particles.density, settle_steps=int(MAX_SETTLE_TIME / dt),
                settle_speed=SETTLE_SPEED, out_restart=folder / "bed.restart", out_data=folder / "bed.data")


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
    run_deck(lmp, "strata_state.in", dict(model_variables(config, floor=bed.floor), bed=path, bed_format=source))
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


class BedFromOtherRanks(UserWarning):
    """A cached stage of the bed was built on another rank count: it is reused as it is, a
    sample of the packing other than the one this rank count would build."""


def _ranks(comm) -> int:
    return 1 if comm is None else int(comm.size)


def _check_ranks(built_on: int | None, folder: pathlib.Path, comm) -> None:
    """Warn (rank 0) when the stage in ``folder`` was built on another rank count."""
    ranks = _ranks(comm)
    if built_on is None or built_on == ranks or (comm is not None and comm.rank != 0):
        return
    warnings.warn(
        f"{folder} was built on {built_on} rank{'s' if built_on > 1 else ''} and is reused on {ranks}: the bed is "
        f"the {built_on}-rank sample of this config, not the one {ranks} would build (a bed differs with "
        "the rank count in its last bits, and near a change of regime so can the outcome of a run on it). "
        "A new --cache builds this rank count's own bed.", BedFromOtherRanks, stacklevel=3)


def pack_key(config: StrataConfig) -> str:
    """The bed key of ``config`` with its bonds left out: what shapes stage 1 alone."""
    return dataclasses.replace(config, bonds=type(config.bonds)()).bed_key()


def build_bed(config: StrataConfig, cache: pathlib.Path, comm=None) -> Bed:
    """Reuse the bed of ``config`` from ``cache`` or build it (collective under MPI).

    Three folders of ``cache``, each reused by the beds that share it: ``level-<key>`` (the
    level bed: box, disks, contacts), ``pack-<key>`` (the tunnel cut into it, unbonded) and
    ``bed-<key>`` (bonded, at rest). A build killed in a later stage starts from the last
    finished one.
    """
    folder = cache / f"bed-{config.bed_key()}"
    existing = load_bed(folder)
    if existing is not None:
        _check_ranks(existing.ranks, folder, comm)
        return existing if existing.lateral_stress_ratio is not None else _measured_at_rest(config, existing, comm)
    level_folder = cache / f"level-{config.level_key()}"
    level = _load_record(level_folder / "level.json")
    if level is None:
        level = _pack_level(config, level_folder, comm)
    else:
        _check_ranks(level.get("ranks"), level_folder, comm)
    pack_folder = cache / f"pack-{pack_key(config)}"
    packed = _load_record(pack_folder / "pack.json")
    if packed is None:
        packed = _cut_tunnel(config, level_folder, level, pack_folder, comm)
    else:
        _check_ranks(packed.get("ranks"), pack_folder, comm)
    rank = 0 if comm is None else comm.rank
    if rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
        for name in ("bed.data", "bed.restart"):
            shutil.copyfile(pack_folder / name, folder / name)
    if comm is not None:
        comm.Barrier()
    bed = Bed(folder=folder, key=config.bed_key(), atoms=packed["atoms"], porosity=packed["porosity"],
              surface=packed["surface"], timestep=stable_timestep(config), settle_time=packed["settle_time"],
              weight=0.0, buoyancy=0.0, wall_reaction=(0.0, 0.0), sector_pressure_kpa=(), res=config.res,
              floor=packed["floor"], replaced_weight=packed["floor_target_N_per_m"], ranks=_ranks(comm))
    bed = bring_to_rest(config, bed, comm)
    _write_bed_record(bed, comm)
    return bed


def _free_field(config: StrataConfig, bed: Bed, lmp, comm=None) -> FreeFieldStress | None:
    """The free field's stress, or None (with a warning) when the box leaves none beside the
    tunnel: such a bed is judged against Jaky's K0."""
    try:
        return measure_free_field(lmp, config.tunnel_geometry, config.domain.width, bed.floor, bed.surface,
                                  config.particles.d_max,
                                  buoyant_unit_weight(bed.porosity, config.particles.density), comm=comm)
    except ValueError as error:
        warnings.warn(f"no free-field K for this bed: {error}", stacklevel=3)
        return None


def _with_free_field(bed: Bed, free_field: FreeFieldStress | None) -> Bed:
    if free_field is None:
        return bed
    return dataclasses.replace(bed, lateral_stress_ratio=free_field.lateral_ratio,
                               free_field_vertical_ratio=free_field.vertical_over_geostatic)


def _write_bed_record(bed: Bed, comm=None) -> None:
    if comm is None or comm.rank == 0:
        write_json_atomic(bed.folder / "bed.json", {k: (str(v) if isinstance(v, pathlib.Path) else v)
                                                    for k, v in asdict(bed).items()})


def _measured_at_rest(config: StrataConfig, bed: Bed, comm=None) -> Bed:
    """A cached bed from before the free field was measured, with it measured (on its
    at-rest restart, a ``run 0``) and its record rewritten."""
    lmp, _ = open_bed(config, bed, comm=comm, source="restart")
    try:
        measured = _with_free_field(bed, _free_field(config, bed, lmp, comm))
    finally:
        lmp.close()
    if measured is not bed:
        _write_bed_record(measured, comm)
    return measured


def _rest(lmp, last_step: int, piece: int, checkpoints: list[pathlib.Path], speed: float) -> None:
    """Run the rest set up by ``strata_rest.in`` until its ``fix halt`` ends it (checked every
    :data:`HALT_EVERY` steps) or the step count reaches ``last_step``, in pieces of ``piece``
    steps with a checkpoint restart after each piece but the last, to the ``checkpoints`` in turn."""
    turn = 0
    while (step := int(lmp.extract_global("ntimestep"))) < last_step:
        target = min(last_step, step + piece)
        lmp.command(f"run {target} upto")
        reached = int(lmp.extract_global("ntimestep"))
        halted = reached < target or (reached % HALT_EVERY == 0 and lmp.extract_variable("rms_speed") < speed)
        if halted or reached >= last_step:
            return
        lmp.command(f"write_restart {checkpoints[turn]}")
        turn = 1 - turn


def _load_record(path: pathlib.Path) -> dict | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _lammps(folder: pathlib.Path, log: str, comm=None):
    args = ["-log", str(folder / log), "-screen", "none", "-nocite"]
    return lammps.lammps(cmdargs=args) if comm is None else lammps.lammps(comm=comm, cmdargs=args)


def _pack_level(config: StrataConfig, folder: pathlib.Path, comm=None) -> dict:
    """Stage 1 (``strata_pack.in``): pack and consolidate level ground; ``level.json`` records it.

    The settling writes a checkpoint every ``CHECKPOINT_TIME`` to two restart files in turn
    (a kill while one is written leaves the other); a build that finds one continues from the
    newest that LAMMPS can read (``strata_pack_resume.in``), so a long bed (``paper.toml``'s)
    can be built over several sittings.
    """
    rank = 0 if comm is None else comm.rank
    resumed = _from_newest_readable(_checkpoints(folder, comm), lambda checkpoint: _run_level(
        config, folder, comm, "strata_pack_resume.in",
        dict(pack_variables(config, folder / "loose.data", 1.0, folder), checkpoint=checkpoint)))
    if resumed is not None:
        checkpoint, level = resumed
        level["resumed_from"] = checkpoint.name
    else:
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
        level = _run_level(config, folder, comm, "strata_pack.in",
                           pack_variables(config, folder / "loose.data", scale, folder))
    level["at_rest"] = level["rms_speed"] < SETTLE_SPEED
    level["ranks"] = _ranks(comm)
    if rank == 0:
        if not level["at_rest"]:
            warnings.warn(still_consolidating(config, level), BedNotAtRest, stacklevel=2)
        write_json_atomic(folder / "level.json", level)
        for name in CHECKPOINTS:
            (folder / name).unlink(missing_ok=True)
    return level


CHECKPOINTS = ("level.checkpoint.a", "level.checkpoint.b")
CHECKPOINT_TIME = 0.02  # s of settling between two checkpoints of the level bed


def _from_newest_readable(checkpoints: list[pathlib.Path], attempt):
    """``(checkpoint, attempt(checkpoint))`` for the first of ``checkpoints`` that LAMMPS
    reads (a kill while one was written tears it), or None when none does."""
    for checkpoint in checkpoints:
        try:
            return checkpoint, attempt(checkpoint)
        except Exception as error:      # noqa: BLE001 (LAMMPS raises a bare Exception on a torn file)
            if "restart" not in str(error).lower():
                raise
    return None


def _checkpoints(folder: pathlib.Path, comm=None, names=CHECKPOINTS) -> list[pathlib.Path]:
    """The checkpoints ``names`` (default: the level bed's) in ``folder``, newest first
    (rank 0's view, shared)."""
    found = None
    if comm is None or comm.rank == 0:
        files = [folder / name for name in names if (folder / name).is_file()]
        found = sorted(files, key=lambda path: path.stat().st_mtime, reverse=True)
    return found if comm is None else comm.bcast(found, root=0)


def _run_level(config: StrataConfig, folder: pathlib.Path, comm, deck: str, variables: dict) -> dict:
    lmp = _lammps(folder, "level.log" if deck == "strata_pack.in" else "level.resume.log", comm)
    try:
        load_plugin(lmp)
        run_deck(lmp, deck, variables)
        return dict(atoms=int(lmp.get_natoms()), settle_time=lmp.get_thermo("time") - (EXPAND_TIME + RELAX_TIME),
                    rms_speed=float(lmp.extract_variable("rms_speed")))
    finally:
        lmp.close()


class BedNotAtRest(UserWarning):
    """The level bed reached the settling cap still moving: it is taken as it is."""


def still_consolidating(config: StrataConfig, level: dict) -> str:
    """What a user is told when the level bed did not come to rest within :data:`MAX_SETTLE_TIME`.

    Why the porosity is named: a bed packed looser than its disks can stand compacts under
    its own weight, at a rate the local damping sets, for far longer than the cap (the paper's
    0.25-2.5 mm disks at 0.2: README, Performance, "The paper window").
    """
    p = config.particles
    return (f"the level bed is still consolidating after {level['settle_time']:.3g} s of settling "
            f"(rms speed {level['rms_speed']:.2e} m/s; at rest is below {SETTLE_SPEED:.0e}): the bed goes on "
            f"as it is. strata.particles.target_porosity = {p.target_porosity:g} may be looser than "
            f"{p.d_min * 1e3:g}-{p.d_max * 1e3:g} mm disks stand at (level.json in the bed cache records it)")


def _cut_tunnel(config: StrataConfig, level_folder: pathlib.Path, level: dict, folder: pathlib.Path,
                comm=None) -> dict:
    """Stage 1b (``strata_tunnel.in``, :mod:`cavein.coupling.strata.floor_servo`,
    ``strata_tunnel_rest.in``): cut the tunnel out of the level bed, raise the floor until the
    tunnel carries the soil it replaced, let the bed rest; ``pack.json`` records it."""
    rank = 0 if comm is None else comm.rank
    if rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
    if comm is not None:
        comm.Barrier()
    lmp = _lammps(folder, "pack.log", comm)
    try:
        library = load_plugin(lmp)
        variables = tunnel_variables(config, level_folder / "level.restart", folder)
        run_deck(lmp, "strata_tunnel.in", variables)
        # The buoyant weight of the solid the cut removed: what level ground held up there.
        target = lmp.extract_variable("removed_area") * (config.particles.density * GRAVITY - GAMMA_W)
        servo = raise_floor(lmp, config, target, variables["dt"], variables["settle_steps"], SETTLE_SPEED)
        run_deck(lmp, "strata_tunnel_rest.in", variables)
        surface = bed_surface(lmp)
        packed = dict(atoms=int(lmp.get_natoms()), porosity=bed_porosity(lmp, library, config, surface),
                      surface=surface, settle_time=lmp.get_thermo("time") - (EXPAND_TIME + RELAX_TIME),
                      level_atoms=level["atoms"], cut_disks=int(lmp.extract_variable("cut_count")),
                      floor=servo.rise, floor_target_N_per_m=servo.target,
                      floor_reached_N_per_m=servo.reached, floor_moves=servo.moves, floor_servo_time=servo.time,
                      resultant_at_rest_N_per_m=upward_resultant(lmp), ranks=_ranks(comm))
    finally:
        lmp.close()
    if rank == 0:
        write_json_atomic(folder / "pack.json", packed)
    return packed


REST_CHECKPOINTS = ("rest.checkpoint.a", "rest.checkpoint.b")
REST_RECORD = "rest.json"   # the step at which the rest ends at the latest, for a resumed rest
HALT_EVERY = 1000           # steps between two checks of the rest's fix halt


def _static_steps(bed: Bed) -> int:
    return int(STATIC_TIME / bed.timestep)


def rest_variables(config: StrataConfig, bed: Bed) -> dict[str, object]:
    """The variables of the rest's decks (``strata_rest.in``, ``strata_rest_end.in``) for ``bed``."""
    return dict(model_variables(config, floor=bed.floor), bed_format="restart",
                static_gamma=mean_disk_mass(config) / STATIC_RELAXATION, settle_speed=STATIC_SPEED,
                halt_every=HALT_EVERY, checkpoint_steps=max(1, int(CHECKPOINT_TIME / bed.timestep)),
                out_restart=bed.at_rest)


def bonding_variables(config: StrataConfig, bed: Bed) -> dict[str, object]:
    """The variables of ``strata_bond.in`` for ``bed`` (its unbonded restart) and ``config``'s bonds."""
    b = config.bonds
    zone_x, zone_y = config.opening_centre
    return dict(rest_variables(config, bed), bed=bed.restart, bonding="yes" if b.enabled else "no",
                gap_tolerance=b.gap_tolerance, weight_at_bonding=b.weight_at_bonding,
                lighten_steps=_static_steps(bed), **b.deck_variables(),
                zone_radius=b.opening_zone, zone_x=zone_x, zone_y=zone_y,
                zone_strength=b.opening_zone_strength if b.opening_zone > 0 else 0.0)


def bring_to_rest(config: StrataConfig, bed: Bed, comm=None) -> Bed:
    """Stage 2 (``strata_bond.in``, ``strata_rest.in``): bond the bed, bring it to static
    rest, measure its loads.

    The rest runs in pieces of ``CHECKPOINT_TIME`` with a checkpoint restart after each piece
    but the last, to two files in turn (:func:`_rest`; a rest shorter than one piece runs as
    one ``run`` and comes out bit for bit as before the checkpoints); a build that finds one
    continues the rest from the newest that LAMMPS can read (the bonds are in it), up to the
    same last step.
    """
    rank = 0 if comm is None else comm.rank
    folder = bed.folder
    variables = rest_variables(config, bed)
    record = _load_record(folder / REST_RECORD)

    def opened(log: str, deck: str, deck_variables: dict):
        lmp, library = open_bed(config, bed, log=folder / log, comm=comm, setup=False)
        try:
            run_deck(lmp, deck, deck_variables)
        except Exception:
            lmp.close()
            raise
        return lmp, library

    resumed = record and _from_newest_readable(_checkpoints(folder, comm, REST_CHECKPOINTS), lambda checkpoint: opened(
        "rest.resume.log", "strata_state.in", dict(variables, bed=checkpoint)))
    if resumed:
        lmp, library = resumed[1]
    else:
        lmp, library = opened("rest.log", "strata_bond.in", bonding_variables(config, bed))
        record = dict(rest_end_step=int(lmp.extract_global("ntimestep")) + _static_steps(bed))
        if rank == 0:
            write_json_atomic(folder / REST_RECORD, record)
    try:
        run_deck(lmp, "strata_rest.in", variables)
        _rest(lmp, record["rest_end_step"], variables["checkpoint_steps"], [folder / n for n in REST_CHECKPOINTS],
              STATIC_SPEED)
        run_deck(lmp, "strata_rest_end.in", variables)
        loads = sector_loads(config.tunnel_geometry, *wall_contacts(lmp))
        rested = dataclasses.replace(
            bed, bonds=int(bond_counts(lmp)["intact"]), weight=bed_weight(lmp),
            buoyancy=DarcyDragFix.attach(lmp, library, "pore_water").total_drag()[1],
            wall_reaction=wall_reaction(lmp), tunnel_uplift=upward_resultant(lmp),
            sector_pressure_kpa=tuple(float(v) for v in loads.pressure_kpa))
        rested = _with_free_field(rested, _free_field(config, bed, lmp, comm))
    finally:
        lmp.close()
    if rank == 0:
        for name in (*REST_CHECKPOINTS, REST_RECORD):
            (folder / name).unlink(missing_ok=True)
    return rested
