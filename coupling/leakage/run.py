"""The two-way coupled leakage run: open the tunnel wall and follow the erosion.

Every coupling interval (the paper's 0.01 s, the fluid field held fixed within it):

1. the engine hands back the solid fraction of each flow cell (all ranks, summed);
2. porosity of each cell's soil part -> 3D porosity -> Kozeny-Carman conductivity;
3. rank 0 solves the Darcy flow (the opening's cells at p = 0 once it is open) and the
   pore pressure is broadcast and handed to ``fix darcy/drag`` on every rank;
4. the DEM engine (``config.engine``: LAMMPS or LIGGGHTS, :mod:`cavein.coupling.engines`)
   advances the disks by one interval;
5. disks that passed the opening into the tunnel are deleted and counted (the inrush);
   wall loads, monitoring layers, bonds and porosity are recorded, every row flushed.

Units: SI throughout (m, s, kg, N, Pa), loads per metre of tunnel.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pathlib
from dataclasses import asdict, dataclass

import numpy as np
from tqdm.auto import tqdm

from cavein.coupling.config.run import CouplingSettings, RunConfig
from cavein.coupling.engines import open_engine
from cavein.coupling.leakage.extrados import annulus_solid_fraction, sector_bedding, sector_pore_pressure
from cavein.coupling.leakage.flow import cell_fields, flow_setup, seepage_factor, solve_flow
from cavein.coupling.leakage.monitor import is_surface_layer, layer_settlement, load_layers, pick_layers, save_layers
from cavein.coupling.leakage.outputs import RunOutputs
from cavein.coupling.leakage.signals import RunInterrupted, StopSignals, stopped_at_once
from cavein.coupling.output.atomic import commit_file, restart_failed, write_json_atomic
from cavein.coupling.output.damaged import DamagedFile
from cavein.coupling.output.manifest import begin as begin_manifest
from cavein.coupling.strata.bed import build_bed
from cavein.coupling.strata.sectors import sector_loads
from cavein.structural.tomlio import toml_name

STATE = "checkpoint.json"


class RunStopped(RuntimeError):
    """The run was stopped by one of its checks; the outputs hold every interval before."""


@dataclass
class CouplingState:
    """What the coupling loop carries from one interval to the next (and into checkpoints)."""

    interval: int = 0
    time: float = 0.0
    inrush_mass: float = 0.0
    inrush_count: int = 0
    opened: bool = False
    rows: int = 0
    inrush_before: int = 0
    annulus_at_rest: list[float] | None = None
    surface_settled_at: float | None = None
    """Time (s) at the end of the interval in which the surface layer passed
    ``coupling.stop_at_surface_settlement``; the run ends there."""


def read_checkpoint(out: pathlib.Path) -> dict:
    """The coupling state of ``out/checkpoint.json``, checked: a missing, damaged or
    incomplete file, or a restart it names that is gone, is a ValueError (FileNotFoundError)
    naming the file."""
    path = pathlib.Path(out) / STATE
    if not path.is_file():
        raise FileNotFoundError(f"--resume: no checkpoint in {out} ({STATE} missing)")
    try:
        saved = json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError) as error:
        raise ValueError(f"--resume: {path} is damaged (not JSON: {error})") from None
    known = {f.name for f in dataclasses.fields(CouplingState)} | {"restart", "engine", "layers", "sha256"}
    need = {"restart", "interval", "time", "rows"}
    if not isinstance(saved, dict) or need - set(saved) or set(saved) - known:
        got = sorted(saved) if isinstance(saved, dict) else type(saved).__name__
        raise ValueError(f"--resume: {path} is damaged: it needs the keys {sorted(need)} (and may hold "
                         f"{sorted(known - need)}), got {got}")
    for name in ("restart", "layers"):
        if saved.get(name) is not None and not (pathlib.Path(out) / str(saved[name])).is_file():
            raise FileNotFoundError(f"--resume: {path} names {saved[name]}, which is not in {out}: the "
                                    "checkpoint cannot be resumed (start afresh with --force)")
    sums = saved.pop("sha256", None)
    if sums is not None:
        for name, recorded in dict(sums).items():
            if file_sha256(pathlib.Path(out) / name) != recorded:
                raise DamagedFile(pathlib.Path(out) / name, f"its sha256 differs from the one {path} recorded when "
                                  "the checkpoint was written (the file was changed or damaged since): it cannot "
                                  "be resumed from (start afresh with --force)")
    elif saved.get("engine", "lammps") == "lammps":
        # A checkpoint of an older cavein, without checksums: at least a LAMMPS restart file.
        restart = pathlib.Path(out) / str(saved["restart"])
        with open(restart, "rb") as stream:
            head = stream.read(64)
        if RESTART_MAGIC not in head:
            raise DamagedFile(restart, "it is not a LAMMPS restart file (no 'LammpS RestartT' header): it cannot "
                                       "be resumed from (start afresh with --force)")
    return saved


#: What every LAMMPS binary restart file begins with (since 2016).
RESTART_MAGIC = b"LammpS RestartT"


def file_sha256(path: pathlib.Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def refuse_shorter(config: RunConfig, saved: dict, out: pathlib.Path) -> None:
    """A resume runs as long as or longer than what the run in ``out`` has done."""
    done = int(saved["interval"])
    if config.intervals < done:
        key = toml_name(CouplingSettings, "duration")
        raise ValueError(f"--resume: {key} = {config.coupling.duration:g} s is shorter than the {done} intervals "
                         f"({float(saved['time']):g} s) the run in {out} has done: a resume continues a run, it "
                         f"cannot cut it; give {key} >= {float(saved['time']):g} s, or start afresh with --force "
                         "(or another --out)")


def run_leakage(config: RunConfig, out: pathlib.Path, *, cache: pathlib.Path | None = None,
                comm=None, resume: bool = False, progress: bool = True, stop_after: int | None = None,
                engine_options: dict | None = None, bed_strata=None):
    """Run the coupled leakage stage into ``out``; returns the final :class:`CouplingState`.

    ``comm`` is an mpi4py communicator (None: serial). ``resume`` continues from the last
    checkpoint in ``out``. ``stop_after`` ends the run after that many intervals (tests).
    The DEM engine is ``config.engine``; ``engine_options`` go to its ``start`` (tests and
    benchmarks of one engine's settings). ``bed_strata``: the strata config whose bed the
    run starts from (None: ``config.strata``; a branch, :mod:`cavein.coupling.study.branch`,
    goes on from its parent's bed with other contacts).
    """
    rank = 0 if comm is None else comm.rank
    out = pathlib.Path(out)
    # A run killed before its first checkpoint (in the bed build, which a scheduler's sitting
    # may not outlast, or in its first intervals) resumes from the leak's start, on the bed
    # from where its build stopped: the cache keeps each finished stage and the level bed's
    # settling checkpoints (cavein.coupling.strata.bed).
    resume = resume and (out / STATE).exists()
    # The checkpoint is read before anything is built or written: a damaged one is refused at once.
    saved = read_checkpoint(out) if resume else None
    if saved is not None:
        refuse_shorter(config, saved, out)
    if rank == 0:
        (out / "dumps").mkdir(parents=True, exist_ok=True)
        begin_manifest(out)  # the list of the files this run writes, which --force deletes
    if comm is not None:
        comm.Barrier()
    bed = build_bed(bed_strata or config.strata, cache or out / "beds", comm)
    setup = flow_setup(config, bed.porosity)

    state = CouplingState()
    start_file = bed.at_rest
    saved_layers = None
    if resume:
        start_file = out / saved.pop("restart")
        saved_engine = saved.pop("engine", "lammps")
        saved_layers = saved.pop("layers", None)
        if saved_engine != config.engine:
            raise ValueError(f"--resume: the checkpoint in {out} was written by engine {saved_engine!r}, "
                             f"but the config asks for engine = {config.engine!r}")
        state = CouplingState(**saved)

    engine = open_engine(config.engine, config=config, setup=setup, bed=bed, out=out, start_file=start_file,
                         resume=resume, opened=state.opened, comm=comm, **(engine_options or {}))
    outputs = None
    # From here SIGTERM and SIGINT stop the run cleanly (cavein.coupling.leakage.signals).
    signals = StopSignals(comm, announce=rank == 0).install()
    try:
        # The layers are picked once, on the bed at rest; a resumed run goes on measuring
        # from the same disks and the elevations they were last seen at.
        layers = (load_layers(out / saved_layers) if saved_layers
                  else pick_layers(engine.local_disks(), config.strata, comm))
        if rank == 0:
            outputs = RunOutputs.open(out, config, setup.porosity_grid, layers.heights, resume_rows=state.rows if resume else None,
                                     resume_interval=state.interval if resume else None, bed=bed)
        if rank == 0:
            signals.on_second = lambda name: stopped_at_once(name, outputs, out, 1 if comm is None else comm.size)
        steps = config.steps_per_interval
        total = config.intervals if stop_after is None else min(config.intervals, state.interval + stop_after)
        bar = _progress(total, state.interval, progress and rank == 0)
        previous_mass = engine.soil_mass()
        state.inrush_before = state.inrush_count
        # The solid fraction of the disks as they stand: measured once after each interval,
        # for its row and for the next interval's flow solve (nothing moves in between).
        solid = None
        if state.rows == 0 and state.interval == 0 and engine.loads_at_start:
            # The first row is the leak's start, t = 0: the bed at rest, its loads taken
            # before the wall opens (moment 1 of the key moments).
            loads = sector_loads(config.strata.tunnel_geometry, *engine.wall_contacts())
            settlement = layer_settlement(engine.local_disks(), layers, comm)
            solid = engine.solid_fraction()
            porosity, _ = cell_fields(setup, solid)
            _record(outputs, state, engine, loads, settlement, (porosity, 0.0),
                    _extrados(config, setup, state, solid, hydrostatic_pressure(config, setup)))
        while state.interval < total and state.surface_settled_at is None:
            if not state.opened and state.time >= config.strata.opening.open_time - 1e-12:
                engine.open_wall()
                state.opened = True
            if solid is None:
                solid = engine.solid_fraction()
            porosity, conductivity = cell_fields(setup, solid)
            flow = None
            if rank == 0:
                flow, pressure = solve_flow(setup, conductivity, state.opened, config.coupling.flow_method)
                pressure = np.ascontiguousarray(pressure)
            else:
                pressure = np.empty(setup.grid.shape)
            if comm is not None:
                comm.Bcast(pressure, root=0)
            engine.set_pressure(pressure, seepage_factor(setup, porosity, config.coupling.drag_law))
            if state.interval % config.coupling.snapshot_every == 0:
                # The state at the start of the interval: disks, the porosity measured on
                # them, and the flow field they will feel during it.
                _snapshot(engine, outputs, state, porosity, conductivity, flow, setup)
            engine.advance(steps)
            state.interval += 1
            state.time = state.interval * steps * config.timestep

            _check_speed(engine, config, state)
            # The engine removed the inrush during the interval; the soil lost that mass.
            # (Only when disks went: otherwise the difference is the rounding of a sum taken
            # in another atom order.)
            soil_mass = engine.soil_mass()
            count = state.inrush_before + engine.removed_count()
            if count > state.inrush_count:
                state.inrush_mass += previous_mass - soil_mass
            previous_mass = soil_mass
            state.inrush_count = count

            loads = sector_loads(config.strata.tunnel_geometry, *engine.wall_contacts())
            settlement = layer_settlement(engine.local_disks(), layers, comm)
            solid = engine.solid_fraction()
            counts = _record(outputs, state, engine, loads, settlement,
                             (porosity, flow.opening_flow_rate if rank == 0 and state.opened else 0.0),
                             _extrados(config, setup, state, solid, pressure))
            stopping = signals.stop_now()  # collective: every rank stops after the same interval
            # Collective too: every rank holds the same settlements (gathered).
            if _surface_settled(config, layers, settlement):
                state.surface_settled_at = state.time
            ending = state.interval == total or state.surface_settled_at is not None
            if stopping or state.interval % config.coupling.checkpoint_every == 0 or ending:
                _checkpoint(engine, out, state, rank, comm, layers, config.coupling.keep_checkpoints_every)
            if rank == 0:
                bar.update()
                rate = bar.format_dict.get("rate") or 0.0
                bar.set_postfix(t=f"{state.time:.3f}s", steps_s=f"{rate * steps:.3g}",
                                inrush=f"{state.inrush_mass:.3g}kg/m", bonds_broken=counts["broken"])
            if stopping and state.interval < total:
                raise RunInterrupted(signals.signal_name(), state.interval, state.time, checkpointed=True)
        if rank == 0:
            bar.close()
        return state
    except Exception as error:
        if "Lost atoms" in str(error):
            raise RunStopped(f"disks left the box at t = {state.time:.4g} s (lost atoms): the run "
                             f"was unstable; outputs in {out} hold every interval before") from error
        raise
    finally:
        try:
            if outputs is not None:
                outputs.close()
            engine.close()
        finally:
            signals.uninstall()  # last: a second signal while closing still stops at once


def _surface_settled(config: RunConfig, layers, settlement: np.ndarray) -> bool:
    """Whether the run's stop at a surface settlement (``coupling.stop_at_surface_settlement``)
    is reached: the surface layer has settled at least that much."""
    limit = config.coupling.stop_at_surface_settlement
    if limit is None:
        return False
    surface = [k for k, h in enumerate(layers.heights) if is_surface_layer(h, config.strata)]
    return bool(surface) and float(settlement[surface[0]]) >= limit


def hydrostatic_pressure(config: RunConfig, setup) -> np.ndarray:
    """The pore pressure (Pa) on the cell centres before any flow: hydrostatic below the
    water table, as ``fix darcy/drag ... hydrostatic`` starts."""
    g = setup.grid
    y = g.y0 + (np.arange(g.ny) + 0.5) * g.dy
    return np.repeat((setup.model.gamma_w * (config.water_table - y))[:, None], g.nx, axis=1)


def _extrados(config: RunConfig, setup, state: CouplingState, solid: np.ndarray,
              pressure: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pore pressure on the extrados (kPa) and bedding factor of each sector: what the ring
    takes from the strata besides the contact loads (:mod:`cavein.coupling.leakage.extrados`). The
    bedding compares the soil behind each sector, two largest disks deep, with the bed's at
    rest (the first row's)."""
    tunnel = config.strata.tunnel_geometry
    annulus = annulus_solid_fraction(setup.grid, solid, tunnel, depth=2.0 * config.strata.particles.d_max)
    if state.annulus_at_rest is None:
        state.annulus_at_rest = annulus.tolist()
    water = sector_pore_pressure(setup.grid, pressure, tunnel) / 1e3
    return water, sector_bedding(annulus, np.asarray(state.annulus_at_rest))


def _record(outputs, state: CouplingState, engine, loads, settlement, fields, extrados) -> dict:
    """Append one row of the time series (rank 0 writes; every rank takes part in the sums).

    ``fields`` is ``(porosity, flow rate into the opening)`` of the interval just run (at
    t = 0: the bed's, and no flow yet); ``extrados`` the pore pressure (kPa) and bedding of
    each sector. Returns the bond counts."""
    counts = engine.bond_counts()
    imbalance = engine.rank_imbalance()
    drag_x, drag_y, outside = engine.drag_totals()
    sampled = engine.sector_statistics() if state.rows > 0 else None
    samples = engine.sector_samples() if state.interval > 0 else None
    if outputs is None:
        return counts
    if samples is not None:
        # Before the row: every row of the series has its samples on disk.
        outputs.samples(state.interval, *samples)
    # Row 0 is the bed at rest, a snapshot; an engine that cannot sample gives snapshots too.
    mean_kpa, max_kpa = sampled if sampled is not None else (loads.pressure_kpa, loads.pressure_kpa)
    water_kpa, bedding = extrados
    porosity, flow_rate = fields
    soil = np.isfinite(porosity)
    outputs.row(dict(
        time_s=state.time, sector_pressure_kpa=loads.pressure_kpa,
        sector_pressure_mean_kpa=mean_kpa, sector_pressure_max_kpa=max_kpa,
        sector_water_kpa=water_kpa, sector_bedding=bedding,
        sector_shear_kpa=loads.shear_kpa, layer_settlement_m=settlement,
        inrush_mass_kg_per_m=state.inrush_mass, inrush_count=state.inrush_count,
        flow_rate_m3_s_per_m=flow_rate,
        porosity_mean=float(np.nanmean(porosity)), porosity_max=float(np.nanmax(porosity[soil])),
        bonds_intact=counts["intact"], bonds_broken=counts["broken"],
        drag_x_N_per_m=drag_x, drag_y_N_per_m=drag_y, atoms_outside_grid=outside,
        opened=int(state.opened), rank_imbalance=imbalance))
    state.rows += 1
    return counts


def _check_speed(engine, config: RunConfig, state: CouplingState) -> None:
    speed = engine.max_speed()
    if not math.isfinite(speed) or speed > config.coupling.max_speed:
        limit = toml_name(CouplingSettings, "max_speed")
        raise RunStopped(
            f"a disk moves at {speed:.3g} m/s at t = {state.time:.4g} s (limit {limit} = "
            f"{config.coupling.max_speed} m/s): the run is unstable (timestep {config.timestep:.3g} s); "
            "the outputs hold every interval before")


def _snapshot(engine, outputs, state, porosity, conductivity, flow, setup) -> None:
    """Cell fields and contacts at the start of an interval; the fields are on the porosity
    cells (heads and pressures averaged over their pressure cells)."""
    network = engine.contacts()
    if network is None:
        return
    chains, ids, xy = network
    order = np.argsort(ids)
    position = {"x": xy[order, 0], "y": xy[order, 1]}
    i_at = np.searchsorted(ids[order], chains["i"])
    j_at = np.searchsorted(ids[order], chains["j"])
    contacts = dict(chains, xi=position["x"][i_at], yi=position["y"][i_at],
                    xj=position["x"][j_at], yj=position["y"][j_at])
    nothing = np.full(porosity.shape, np.nan)
    head = setup.to_porosity_cells(flow.head) if flow is not None else nothing
    pressure = setup.to_porosity_cells(flow.pressure) if flow is not None else nothing
    outputs.snapshot(state.interval, state.time, dict(porosity=porosity, conductivity_m_s=conductivity,
                                                       head_m=head, pore_pressure_pa=pressure), contacts)


def _checkpoint(engine, out: pathlib.Path, state: CouplingState, rank: int, comm, layers,
                keep_every: int | None = None) -> None:
    """A restart named by its interval, then the coupling state that points at it.

    The checkpoints at multiples of ``keep_every`` intervals stay, each with a copy of its
    coupling state (``checkpoint.<interval>.json``), for ``cavein branch``.

    Each file is written under a temporary name, synced and renamed, and the state file is
    replaced last: a kill or a full disk at any byte leaves the previous state file, whose
    restart exists and matches it; older restarts are removed only after that.
    """
    name = f"checkpoint.{state.interval}.restart"
    layers_name = f"checkpoint.{state.interval}.layers.npz"
    # The engine writes the restart itself (LAMMPS's write_restart, on rank 0).
    partial = out / f".{name}.partial"
    try:
        engine.checkpoint(partial)
    except Exception as error:
        if rank == 0:
            raise restart_failed(out / name, partial, error) from error
        raise
    if rank == 0:
        commit_file(partial, out / name)
        save_layers(layers, out / layers_name)
        # The checksums let --resume refuse a restart changed after it was written.
        sums = {file: file_sha256(out / file) for file in (name, layers_name)}
        record = dict(asdict(state), restart=name, layers=layers_name, engine=engine.name, sha256=sums)
        if kept(state.interval, keep_every):
            write_json_atomic(out / kept_state_name(state.interval), record)
        write_json_atomic(out / STATE, record)
        for old in [*out.glob("checkpoint.*.restart"), *out.glob("checkpoint.*.layers.npz"),
                    *out.glob("checkpoint.*.json"), *out.glob(".checkpoint.*.partial")]:
            if old.name not in (name, layers_name) and not _kept_file(old.name, keep_every):
                old.unlink()
    if comm is not None:
        comm.Barrier()


def kept(interval: int, keep_every: int | None) -> bool:
    """Whether the checkpoint at ``interval`` is one that stays (``coupling.keep_checkpoints_every``)."""
    return keep_every is not None and interval > 0 and interval % keep_every == 0


def kept_state_name(interval: int) -> str:
    return f"checkpoint.{interval}.json"


def _kept_file(name: str, keep_every: int | None) -> bool:
    parts = name.split(".")
    return (len(parts) >= 3 and parts[0] == "checkpoint" and parts[1].isdigit()
            and kept(int(parts[1]), keep_every))


def _progress(total: int, done: int, enabled: bool):
    return tqdm(total=total, initial=done, disable=not enabled, unit="interval", desc="leakage")
