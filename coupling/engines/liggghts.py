"""The LIGGGHTS engine: the strata leakage stage on LIGGGHTS 3.8 (Debian), serial.

LIGGGHTS starts from the same bed at rest as the LAMMPS engine (``at_rest.restart`` of
:func:`cavein.coupling.strata.bed.build_bed`, read back through LAMMPS and written as a LIGGGHTS
data file): the two engines then differ only in how they run the leak, which is what a
comparison needs, and the bed stages (packing, bonding, rest) keep one implementation.
So this engine also needs the LAMMPS wheel and cavein's plugin, for the bed.

How the LAMMPS engine's pieces map (decks in ``lammps_inputs/liggghts/``):

* contacts: LIGGGHTS's linear ``hooke/stiffness`` with the same kn, ks, friction, no
  dashpot; PFC local damping as ``fix addforce`` of ``-damping |F| sign(v)`` (forces only:
  LIGGGHTS cannot add torques, so spins are undamped).
* drag: LIGGGHTS cannot load plugins. Python computes ``-V grad(p)`` for every disk
  (:func:`cavein.coupling.engines.darcy_numpy.seepage_force`, the plugin's field) and writes it
  into ``fix property/atom`` values that ``fix addforce`` applies. The values are
  refreshed every ``drag_every`` steps (default: the inrush schedule, a hundredth of a
  coupling interval; and at every hand-over of a pressure field), so in between a disk
  carries the force of where it was at the last refresh, and a new value acts half a step
  late (the first half-step of a run reuses the forces of the last one). The LAMMPS
  plugin re-evaluates the force at every step.
* porosity: :func:`cavein.coupling.engines.darcy_numpy.solid_fraction`, the exact overlap.
* inrush: no ``fix evaporate`` in LIGGGHTS; between chunks Python counts and weighs the
  disks inside the inrush region and ``delete_atoms`` removes them.
* tunnel wall: a ring mesh (:mod:`cavein.coupling.engines.ring_mesh`), swapped for the ring less
  the opening arc; wall forces from ``store_force``, the contact point taken as the
  disk centre's projection on the ring. There is no pocket behind the opening: disks
  fall freely into the tunnel until they are removed.
* bonds: none (LIGGGHTS public has no bonded-particle model). A config with
  ``strata.bonds.enabled = true`` is refused. What LIGGGHTS has is offered instead, as
  its own key: ``[coupling] liggghts_cohesion_J_m3`` turns on sjkr cohesion between
  disks, an attraction k A with k the cohesion energy density and A the contact area of
  the overlapping spheres (LIGGGHTS's 3D formula). It acts only while disks overlap and
  has no strength of its own: unlike a contact bond it never breaks, it just lets go
  once the disks part, and it does not hold a pair against shear beyond friction.
* force chains (snapshots): the pairs that overlap, ``fn = kn * overlap``; no shear force.
* checkpoints: the disks (ids, positions, velocities, spins, radii, densities) in an
  ``.npz``; a resumed run restarts the contact history from zero.
"""
from __future__ import annotations

import io
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from cavein.coupling.config.strata import Bonds
from cavein.coupling.engines.darcy_numpy import seepage_force, solid_fraction
from cavein.coupling.engines.lammps import inrush_every, inrush_radius
from cavein.coupling.engines.liggghts_process import LiggghtsProcess
from cavein.coupling.engines.ring_mesh import write_ring_stl
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.lammps.contacts import COUNT_NAMES
from cavein.coupling.lammps.decks import deck_folder
from cavein.coupling.lammps.restart import read_restart_disks
from cavein.coupling.strata.bed import model_variables
from cavein.structural.tomlio import toml_name

ATOM_FIELDS = ("id", "x", "v", "omega", "radius", "rmass")


def write_liggghts_data(path: pathlib.Path, disks: dict[str, np.ndarray], box: tuple[float, ...]) -> None:
    """A LIGGGHTS ``atom_style granular`` data file (id type diameter density x y z; velocities)."""
    xlo, xhi, ylo, yhi, zlo, zhi = box
    r = disks["radius"]
    density = disks["rmass"] / (math.pi * r * r)
    order = np.argsort(disks["id"])
    lines = ["cavein bed for LIGGGHTS", "", f"{len(r)} atoms", "2 atom types", "",
             f"{xlo:.12g} {xhi:.12g} xlo xhi", f"{ylo:.12g} {yhi:.12g} ylo yhi", f"{zlo:.12g} {zhi:.12g} zlo zhi",
             "", "Atoms", ""]
    x, v, w = disks["x"], disks["v"], disks["omega"]
    lines += [f"{disks['id'][k]} 1 {2 * r[k]:.17g} {density[k]:.17g} {x[k, 0]:.17g} {x[k, 1]:.17g} 0"
              for k in order]
    lines += ["", "Velocities", ""]
    lines += [f"{disks['id'][k]} {v[k, 0]:.17g} {v[k, 1]:.17g} 0 0 0 {w[k, 2]:.17g}" for k in order]
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


@dataclass
class LiggghtsEngine:
    """A LIGGGHTS instance in a child process (see :class:`cavein.coupling.engines.Engine`)."""

    process: LiggghtsProcess
    config: object
    grid: CellGrid
    folder: pathlib.Path
    chunk: int
    drag_every: int
    atoms: dict = field(default_factory=dict)
    pressure: np.ndarray | None = None
    factor: np.ndarray | None = None
    step: int = 0
    since_drag: int = 0
    removed: int = 0
    removed_before: int = 0
    outside: int = 0
    drag_total: tuple[float, float] = (0.0, 0.0)
    run_before: bool = False
    needs_setup: bool = False
    name: str = "liggghts"
    # The mesh wall's store_force is empty until a step has run: the series starts after
    # the first interval, where the LAMMPS engine's starts at t = 0.
    loads_at_start: bool = False

    @classmethod
    def start(cls, *, config, setup, bed, out: pathlib.Path, start_file: pathlib.Path, resume: bool,
              opened: bool = False, comm=None, drag_every: int | None = None) -> "LiggghtsEngine":
        if comm is not None and comm.size > 1:
            raise ValueError(f"engine = 'liggghts' runs serially; the run was started on {comm.size} MPI ranks")
        if resume:
            saved = np.load(start_file)
            disks = {name: saved[name] for name in ATOM_FIELDS}
            first_step, removed = int(saved["step"]), int(saved["removed"])
        else:
            disks, first_step, removed = read_restart_disks(start_file, ATOM_FIELDS).fields, 0, 0
        return cls.from_disks(config, setup.grid, out, disks, first_step=first_step, removed_before=removed,
                              opened=opened, drag_every=drag_every, log_name="log.resume.liggghts" if resume else None,
                              floor=bed.floor)

    @classmethod
    def from_disks(cls, config, grid: CellGrid, out: pathlib.Path, disks: dict[str, np.ndarray], *,
                   first_step: int = 0, removed_before: int = 0, opened: bool = False,
                   drag_every: int | None = None, log_name: str | None = None,
                   floor: float = 0.0) -> "LiggghtsEngine":
        """The engine on the disks ``disks`` (arrays ``id, x, v, omega, radius, rmass``), the box
        floor at height ``floor`` (m; the bed's, :attr:`cavein.coupling.strata.bed.Bed.floor`)."""
        if config.strata.bonds.enabled:
            raise ValueError(f"engine = 'liggghts' has no bonded-particle model: set {toml_name(Bonds, 'enabled')} "
                             "= false (or use engine = 'lammps' for bonded soil)")
        chunk = inrush_every(config)
        drag_every = chunk if drag_every is None else int(drag_every)
        if drag_every < 1:
            raise ValueError(f"drag_every = {drag_every} steps is out of range: must be >= 1")
        folder = out / "liggghts"
        folder.mkdir(parents=True, exist_ok=True)
        variables = _deck_variables(config, out, folder, disks, first_step, floor)
        process = LiggghtsProcess(out / (log_name or "log.liggghts"))
        try:
            decks = deck_folder()
            process.commands([f'variable {k} string "{v}"' for k, v in {"cavein_inputs": decks, **variables}.items()])
            process.file(decks / "liggghts" / "strata_leak.in")
            # LIGGGHTS sets fix property/atom values to their defaults at its first set-up:
            # that set-up must come before the driver writes the first drag.
            process.commands(["run 0"])
            engine = cls(process=process, config=config, grid=grid, folder=folder, chunk=chunk,
                         drag_every=drag_every, step=first_step, removed_before=removed_before)
            if opened:
                engine.open_wall()
            engine._fetch()
        except Exception:
            process.close()
            raise
        return engine

    # -- the coupling operations -------------------------------------------------------------

    def open_wall(self) -> None:
        path = write_ring_stl(self.folder / "ring_open.stl", self.config.strata.tunnel_geometry,
                              _half_depth(self.config), gap_deg=self.config.strata.opening_deg)
        self.process.commands([f'variable ring_open_stl string "{path}"'])
        self.process.file(_deck("tunnel_wall_open.in"))
        self.needs_setup = True  # a changed wall needs a set-up before the next run

    def solid_fraction(self) -> np.ndarray:
        a = self.atoms
        return solid_fraction(self.grid, a["x"][:, 0], a["x"][:, 1], a["radius"])

    def set_pressure(self, pressure: np.ndarray, factor: np.ndarray | None = None) -> None:
        self.pressure = self.grid.require_shape("pressure", pressure).copy()
        self.factor = None if factor is None else self.grid.require_shape("factor", factor).copy()
        self._push_drag()

    def advance(self, steps: int) -> None:
        if self.pressure is None:
            raise RuntimeError("set_pressure() must come before advance()")
        piece = min(self.chunk, self.drag_every)
        done = 0
        while done < steps:
            n = min(piece, steps - done)
            pre = "yes" if (not self.run_before or self.needs_setup) else "no"
            self.process.commands([f"run {n} pre {pre} post no"])
            self.run_before, self.needs_setup = True, False
            done += n
            self.step += n
            self.since_drag += n
            self._fetch()
            if done % self.chunk == 0 or done == steps:
                self._remove_inrush()
            if self.since_drag >= self.drag_every:
                self._push_drag()

    def soil_mass(self) -> float:
        return float(self.atoms["rmass"].sum())

    def removed_count(self) -> int:
        return self.removed

    def max_speed(self) -> float:
        v = self.atoms["v"]
        return float(np.hypot(v[:, 0], v[:, 1]).max()) if len(v) else 0.0

    def sector_statistics(self):
        # LIGGGHTS has no cavein plugin: no sampling inside the run.
        return None

    def sector_samples(self):
        # Nor a sampled history (the run folder then has no sector_samples.h5).
        return None

    def wall_contacts(self):
        # No run since the last fetch: the fix's rows are in the order of self.atoms.
        force = self.process.fix_array_atom("force_tunnel_wall", 3)
        touching = np.any(force[:, :2] != 0.0, axis=1)
        xy = self.atoms["x"][touching, :2]
        ring = self.config.strata.tunnel_geometry
        dx, dy = xy[:, 0] - ring.cx, xy[:, 1] - ring.cy
        scale = ring.radius / np.maximum(np.hypot(dx, dy), 1e-30)
        return ring.cx + dx * scale, ring.cy + dy * scale, force[touching, 0], force[touching, 1]

    def local_disks(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.atoms["id"], copy=True), np.array(self.atoms["x"][:, :2], copy=True)

    def bond_counts(self) -> dict[str, int]:
        return dict.fromkeys(COUNT_NAMES, 0)

    def rank_imbalance(self) -> float:
        return 1.0  # one process holds every disk

    def drag_totals(self) -> tuple[float, float, int]:
        return self.drag_total[0], self.drag_total[1], self.outside

    def contacts(self):
        """Disk pairs in contact and their normal force ``kn * overlap`` (exact for the linear
        law without dashpot); the shear force stays in LIGGGHTS's contact history, which
        the library interface does not reach: ``fs`` is NaN."""
        a = self.atoms
        xy, r = a["x"][:, :2], a["radius"]
        pairs = cKDTree(xy).query_pairs(2.0 * float(r.max()) if len(r) else 0.0, output_type="ndarray")
        overlap = r[pairs[:, 0]] + r[pairs[:, 1]] - np.linalg.norm(xy[pairs[:, 0]] - xy[pairs[:, 1]], axis=1)
        touching = pairs[overlap > 0]
        ids = a["id"]
        i, j = np.minimum(ids[touching[:, 0]], ids[touching[:, 1]]), np.maximum(ids[touching[:, 0]], ids[touching[:, 1]])
        chains = {"i": i.astype(np.intc), "j": j.astype(np.intc), "fn": self.config.strata.contacts.kn * overlap[overlap > 0],
                  "fs": np.full(len(i), np.nan), "bonded": np.zeros(len(i), dtype=bool)}
        return chains, ids, xy

    def checkpoint(self, path) -> None:
        buffer = io.BytesIO()
        np.savez(buffer, **self.atoms, step=self.step, removed=self.removed_before + self.removed)
        pathlib.Path(path).write_bytes(buffer.getvalue())

    def close(self) -> None:
        self.process.close()

    # -- internals ------------------------------------------------------------------------------

    def _fetch(self) -> None:
        self.atoms = self.process.atoms(*ATOM_FIELDS)

    def _push_drag(self) -> None:
        self.since_drag = 0
        a = self.atoms
        fx, fy = seepage_force(self.grid, self.pressure, a["x"][:, 0], a["x"][:, 1], a["radius"],
                               factor=self.factor, gamma_w=GAMMA_W)
        self.process.set_fix_vector_atom("drag_x", fx)
        self.process.set_fix_vector_atom("drag_y", fy)
        inside = (fx != 0) | (fy != 0)
        self.outside = int(_outside_grid(self.grid, a["x"]).sum())
        self.drag_total = (float(fx[inside].sum()), float(fy[inside].sum()))

    def _remove_inrush(self) -> None:
        ring, r_in = self.config.strata.tunnel_geometry, inrush_radius(self.config)
        x = self.atoms["x"]
        inside = np.hypot(x[:, 0] - ring.cx, x[:, 1] - ring.cy) < r_in
        if not inside.any():
            return
        self.process.commands(["delete_atoms region tunnel_inside compress no"])
        self.removed += int(inside.sum())
        self.needs_setup = True
        self._fetch()


def _outside_grid(grid: CellGrid, x: np.ndarray) -> np.ndarray:
    return ~((x[:, 0] >= grid.x0) & (x[:, 0] <= grid.x0 + grid.width)
             & (x[:, 1] >= grid.y0) & (x[:, 1] <= grid.y0 + grid.height))


def _deck(name: str) -> pathlib.Path:
    return deck_folder() / "liggghts" / name


def _half_depth(config) -> float:
    """Half the z extent of the 2D box and of the wall meshes (m)."""
    return config.strata.particles.d_max


def _deck_variables(config, out: pathlib.Path, folder: pathlib.Path, disks, first_step: int, floor: float = 0.0):
    strata = config.strata
    ring = strata.tunnel_geometry
    half = _half_depth(config)
    top = max(strata.domain.height, float((disks["x"][:, 1] + disks["radius"]).max()))
    data = folder / "bed.data"
    write_liggghts_data(data, disks, (0.0, strata.domain.width, 0.0, top, -half, half))
    stl = write_ring_stl(folder / "ring.stl", ring, half)
    steps = config.steps_per_interval
    names = ("width", "kn", "ks", "friction", "wall_kn", "wall_ks", "wall_friction", "damping", "skin",
             "tunnel_cx", "tunnel_cy", "dt", "ylo")
    model = model_variables(strata, dt=config.timestep, damping=config.leakage_damping, floor=floor)
    ced = config.coupling.liggghts_cohesion
    return dict({k: model[k] for k in names}, data=data, ring_stl=stl,
                cohesion="sjkr" if ced > 0 else "off", cohesion_energy_density=ced,
                inrush_r=inrush_radius(config), first_step=first_step,
                dump_file=out / "dumps" / "atoms.*.dump", dump_every=steps * config.coupling.snapshot_every,
                thermo_every=steps * config.coupling.snapshot_every)
