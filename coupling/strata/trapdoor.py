"""The trapdoor benchmark: a dry, cohesionless bed over a door in the floor that is lowered
slowly, and the load on the door against its displacement (``examples/trapdoor``; the
reference is :mod:`cavein.coupling.strata.arching`).

The bed is the project's level bed (:mod:`cavein.coupling.strata.packing`'s loose cloud, grown and
settled by ``lammps_inputs/strata_pack.in`` with the disks' own contact law and local
damping), here dry: the deck's pore water is given a unit weight of 1e-6 N/m^3 (the drag
fix needs one > 0), which leaves 1e-10 of the disks' weight as buoyancy. The door is a
``fix wall/gran/region`` block with the project's wall contact law between two fixed floor
blocks (``lammps_inputs/trapdoor.in``); its contacts give its load (N per metre of tunnel
length, i.e. of the 2D model's unit thickness).

Units: SI (m, s, N/m, Pa).
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
import time
from dataclasses import dataclass

import lammps
import numpy as np

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import load_plugin
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.strata.bed import model_variables, pack_variables
from cavein.coupling.strata.geostatic import GRAVITY
from cavein.coupling.strata.packing import loose_cloud

DRY_GAMMA_W = 1e-6   # N/m^3: "no water" for the drag fix, which needs a unit weight > 0
SMOOTH = 5           # sampling windows in the running mean the minimum is taken on


@dataclass(frozen=True)
class Trapdoor:
    """A trapdoor test: the bed's box and disks (``strata``: its domain is the box, its
    tunnel unused), the door's width (m), the lowering rate (m/s), how far it goes (m), the
    rest before it moves (s) and the load's sampling window (s)."""

    strata: StrataConfig
    door_width: float
    rate: float = 0.01
    travel: float = 0.006
    rest_time: float = 0.02
    sample_time: float = 0.002
    ramp_time: float = 0.01

    def position(self, elapsed) -> np.ndarray:
        """How far the door has gone (m) ``elapsed`` s after it started (``trapdoor.in``'s ramp)."""
        elapsed = np.asarray(elapsed, dtype=float)
        return self.rate * (elapsed - self.ramp_time * -np.expm1(-elapsed / self.ramp_time))

    def __post_init__(self) -> None:
        width = self.strata.domain.width
        if not 0 < self.door_width < width:
            raise ValueError(f"trapdoor door_width = {self.door_width} m: must be in (0, box width {width}) m")
        for name in ("rate", "travel", "rest_time", "sample_time", "ramp_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"trapdoor {name} = {getattr(self, name)}: must be > 0")


@dataclass(frozen=True)
class TrapdoorResult:
    """The door's load against its displacement, and the bed it was measured on.

    ``displacement`` (m, downward positive) and ``load`` (N/m, the soil's push on the door,
    each a window mean); ``initial_load`` (N/m) the door's load at rest before it moved;
    ``overburden`` (N/m) the bed's weight over the door's width: its total weight times
    B / box width (gamma H B of level ground); ``depth`` the bed's surface above the floor (m).
    """

    door_width: float
    depth: float
    porosity: float
    atoms: int
    initial_load: float
    overburden: float
    displacement: np.ndarray
    load: np.ndarray
    seconds: float

    @property
    def ratio(self) -> np.ndarray:
        """Load over overburden: sigma_v / (gamma H)."""
        return self.load / self.overburden

    @property
    def smoothed_ratio(self) -> np.ndarray:
        """:attr:`ratio` after the door moved, as a running mean over :data:`SMOOTH` windows
        (the minimum of the raw window means would pick the deepest of their scatter)."""
        moving = self.ratio[1:]
        width = min(SMOOTH, moving.size)
        return np.convolve(moving, np.ones(width) / width, mode="valid")

    @property
    def minimum_ratio(self) -> float:
        return float(np.min(self.smoothed_ratio))

    @property
    def minimum_at(self) -> float:
        """The door's displacement (m) at the smoothed minimum (the middle of its windows)."""
        k = int(np.argmin(self.smoothed_ratio))
        return float(np.mean(self.displacement[1:][k:k + min(SMOOTH, self.displacement.size - 1)]))

    @property
    def final_ratio(self) -> float:
        """The mean ratio over the last third of the travel: the steady state."""
        last = self.displacement >= self.displacement[-1] * 2 / 3
        return float(np.mean(self.ratio[last]))

    def to_dict(self) -> dict:
        out = {k: v for k, v in dataclasses.asdict(self).items() if k not in ("displacement", "load")}
        return {**out, "depth_over_width": self.depth / self.door_width, "minimum_ratio": self.minimum_ratio,
                "minimum_at_m": self.minimum_at, "final_ratio": self.final_ratio,
                "initial_ratio": self.initial_load / self.overburden,
                "displacement_m": self.displacement.tolist(), "load_N_per_m": self.load.tolist()}


def _lammps(folder: pathlib.Path, log: str, comm=None):
    args = ["-log", str(folder / log), "-screen", "none", "-nocite"]
    return lammps.lammps(cmdargs=args) if comm is None else lammps.lammps(comm=comm, cmdargs=args)


def dry_level_bed(config: StrataConfig, folder: pathlib.Path, comm=None) -> dict:
    """The level bed of ``config``'s box, dry, in ``folder`` (reused when ``level.json`` is there)."""
    folder = pathlib.Path(folder)
    record = folder / "level.json"
    if record.is_file():
        return json.loads(record.read_text())
    rank = 0 if comm is None else comm.rank
    scale = None
    if rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
        cloud = loose_cloud(config)
        write_disk_data(folder / "loose.data", cloud.x, cloud.y, cloud.diameter * cloud.scale,
                        (0.0, config.domain.width, 0.0, config.domain.height), density=config.particles.density)
        scale = cloud.scale
    if comm is not None:
        scale = comm.bcast(scale, root=0)
    lmp = _lammps(folder, "level.log", comm)
    try:
        load_plugin(lmp)
        run_deck(lmp, "strata_pack.in", dict(pack_variables(config, folder / "loose.data", scale, folder),
                                             gamma_w=DRY_GAMMA_W))
        level = {"atoms": int(lmp.get_natoms()), "rms_speed": float(lmp.extract_variable("rms_speed")),
                 "time_s": float(lmp.get_thermo("time"))}
    finally:
        lmp.close()
    if rank == 0:
        write_json_atomic(record, level)
    return level


def _gathered(lmp, name: str, comm) -> np.ndarray:
    values = np.asarray(lmp.numpy.extract_atom(name))[: lmp.extract_global("nlocal")].copy()
    return values if comm is None else np.concatenate(comm.allgather(values))


def lower_door(test: Trapdoor, folder: pathlib.Path, comm=None) -> TrapdoorResult:
    """Build (or reuse) the dry level bed, let it rest on the closed door, lower the door by
    ``test.travel`` at ``test.rate``, and record its load every ``test.sample_time``."""
    folder = pathlib.Path(folder)
    started = time.perf_counter()
    config = test.strata
    dry_level_bed(config, folder, comm)
    centre = config.domain.width / 2
    variables = dict(model_variables(config), level=folder / "level.restart",
                     door_lo=centre - test.door_width / 2, door_hi=centre + test.door_width / 2,
                     box_bottom=-(test.travel + 4 * config.particles.d_max), door_ramp=test.ramp_time)
    dt = variables["dt"]
    window = max(1, int(round(test.sample_time / dt)))
    lmp = _lammps(folder, "trapdoor.log", comm)
    try:
        load_plugin(lmp)
        run_deck(lmp, "trapdoor.in", variables)
        lmp.command(f"fix door_mean all ave/time 1 {window} {window} c_door_load")
        y, r, mass = (_gathered(lmp, name, comm) for name in ("x", "radius", "rmass"))
        depth = float(np.quantile(y[:, 1] + r, 0.99))
        porosity = 1.0 - float(np.sum(np.pi * r ** 2)) / (config.domain.width * depth)
        overburden = float(np.sum(mass)) * GRAVITY * test.door_width / config.domain.width
        rest_windows = max(1, int(round(test.rest_time / (window * dt))))
        rest = []
        for _ in range(rest_windows):
            lmp.command(f"run {window}")
            rest.append(lmp.extract_fix("door_mean", 0, 0))
        initial = float(np.mean(rest[len(rest) // 2:]))
        now = float(lmp.get_thermo("time"))
        lmp.command(f"variable door_t0 internal {now!r}")
        lmp.command(f"variable door_rate internal {test.rate!r}")
        displacement, load = [0.0], [initial]
        while displacement[-1] < test.travel:
            lmp.command(f"run {window}")
            load.append(float(lmp.extract_fix("door_mean", 0, 0)))
            # The window's mean load goes with its middle displacement.
            displacement.append(float(test.position(float(lmp.get_thermo("time")) - now - 0.5 * window * dt)))
    finally:
        lmp.close()
    return TrapdoorResult(door_width=test.door_width, depth=depth, porosity=porosity, atoms=int(y.shape[0]),
                          initial_load=initial, overburden=overburden, displacement=np.asarray(displacement),
                          load=np.asarray(load), seconds=time.perf_counter() - started)


def trapdoor_strata(model: dict, box_width: float, box_height: float) -> StrataConfig:
    """The strata config of a trapdoor box (m) with the disks and contacts of the study
    config ``model`` (a parsed TOML document: its ``[strata.particles]`` and
    ``[strata.contacts]``), bonds off. The config's tunnel, which the level bed never sees, is
    a 2 d_max circle low in the box corner, to satisfy the config's checks."""
    from cavein.coupling.config.strata import strata_from_toml

    strata = model.get("strata", {})
    particles = dict(strata.get("particles", {}), allow_small_res=True)
    d_max_mm = float(particles.get("d_max_mm", 5.0))
    document = {"domain": {"width_mm": box_width * 1e3, "height_mm": box_height * 1e3},
                "tunnel": {"diameter_mm": 2 * d_max_mm, "crown_depth_mm": box_height * 1e3 - 5 * d_max_mm,
                           "centre_x_mm": 4 * d_max_mm},
                "opening": {"arc_length_mm": 1.5 * d_max_mm},
                "particles": particles, "contacts": dict(strata.get("contacts", {})), "bonds": {"enabled": False}}
    return strata_from_toml(document)
