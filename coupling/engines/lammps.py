"""The LAMMPS engine: cavein's plugin (``fix darcy/drag``, linear contact bonds) on the PyPI wheel.

The set-up is the deck ``lammps_inputs/strata_leak.in`` on the bed at rest; drag and
porosity go through :class:`cavein.coupling.lammps.plugin.DarcyDragFix`, the inrush through ``fix
evaporate``, wall loads through the per-atom contacts of cavein's ``fix tunnel/wall``. Runs on every MPI rank.
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

import numpy as np

from cavein.coupling.lammps.contacts import bond_counts, force_chains
from cavein.coupling.lammps.decks import deck_folder, run_deck
from cavein.coupling.lammps.plugin import DarcyDragFix, sector_samples
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.lammps.wall import wall_contacts
from cavein.coupling.strata.bed import model_variables, open_bed


def leak_variables(config, setup, out: pathlib.Path, floor: float = 0.0, ranks: int = 1) -> dict[str, object]:
    """Variables of ``strata_leak.in`` for this run (``setup``: the run's flow set-up; ``floor``:
    the bed's floor height, m; ``ranks``: MPI ranks running it)."""
    g = setup.grid
    steps = config.steps_per_interval
    return dict(model_variables(config.strata, dt=config.timestep, damping=config.leakage_damping, floor=floor),
                grid=f"{g.x0} {g.y0} {g.dx} {g.dy} {g.nx} {g.ny}", water_table=config.water_table,
                # A disk counts as inrush once its centre is a smallest radius inside the ring.
                inrush_r=inrush_radius(config),
                inrush_every=inrush_every(config),
                loads_every=loads_every(config), loads_window=steps,
                dump_file=out / "dumps" / "atoms.*.dump", dump_every=steps * config.coupling.snapshot_every,
                thermo_every=steps * config.coupling.snapshot_every,
                ranks=ranks, balance_every=steps, balance_threshold=config.coupling.balance_threshold,
                **contact_dashpot_variables(config.contact_damping))


def contact_dashpot_variables(beta: float) -> dict[str, object]:
    """Deck variables of the contact dashpot (``common/linear_contacts.in``,
    ``common/wall_damping.in``): damping ratio ``beta`` on the disk pairs, and on the walls
    the restitution of that ratio, from which LAMMPS's ``coeff_restitution`` model makes the
    same dashpot 2 beta sqrt(m kn). ``beta`` 0: the decks' defaults (no dashpot)."""
    if beta == 0.0:
        return {}
    restitution = math.exp(-math.pi * beta / math.sqrt(1.0 - beta * beta))
    return dict(contact_damping=beta, wall_dashpot=repr(restitution),
                wall_damping="coeff_restitution limit_damping")


def inrush_radius(config) -> float:
    """A disk counts as inrush once its centre is a smallest radius inside the ring (m)."""
    return config.strata.tunnel_geometry.radius - 0.5 * config.strata.particles.d_min


def inrush_every(config) -> int:
    """Steps between two removals of the inrush: a hundred per coupling interval."""
    return max(1, config.steps_per_interval // 100)


def loads_every(config) -> int:
    """Steps between two samples of the sector loads: an eighth of the shortest wall contact,
    pi sqrt(m_min / k_wall), so that a sampled maximum lies within 2 % of the contact's peak
    (1 - cos(pi / 16)); at most 20."""
    p = config.strata.particles
    m_min = p.density * np.pi * (0.5 * p.d_min) ** 2
    contact = np.pi * np.sqrt(m_min / config.strata.contacts.wall_kn)
    return int(min(20, max(1, contact / (8 * config.timestep))))


def open_wall(lmp, config, deck: str = "lean_wall_open.in") -> None:
    """Open the tunnel wall: ``common/lean_wall_open.in`` for the leakage deck's fix
    tunnel/wall, ``common/tunnel_wall_open.in`` for the bed stages' region wall (which it
    swaps for the region with the opening)."""
    x, y, r = config.strata.pocket
    (ax, ay), (bx, by), edge_r = config.strata.opening_edges
    for name, value in (("pocket_x", x), ("pocket_y", y), ("pocket_r", r), ("edge_a_x", ax), ("edge_a_y", ay),
                        ("edge_b_x", bx), ("edge_b_y", by), ("edge_r", edge_r)):
        lmp.command(f'variable {name} string "{value!r}"')
    lmp.file(str(deck_folder() / "common" / deck))


@dataclass
class LammpsEngine:
    """A LAMMPS instance running ``strata_leak.in`` (see :class:`cavein.coupling.engines.Engine`)."""

    lmp: object
    library: object
    fix: object
    config: object
    comm: object = None
    first_run: bool = True
    name: str = "lammps"
    loads_at_start: bool = True

    @classmethod
    def start(cls, *, config, setup, bed, out: pathlib.Path, start_file: pathlib.Path, resume: bool,
              opened: bool = False, comm=None) -> "LammpsEngine":
        log = out / ("log.lammps" if not resume else "log.resume.lammps")
        lmp, library = open_bed(config.strata, bed, log=log, comm=comm, setup=False)
        try:
            variables = leak_variables(config, setup, out, floor=bed.floor, ranks=1 if comm is None else comm.size)
            variables.update(bed=start_file, bed_format="restart", fresh="no" if resume else "yes")
            run_deck(lmp, "strata_leak.in", variables)
            if opened:
                open_wall(lmp, config)
            # One set-up step, so that the contact records exist before the first snapshot.
            lmp.command("run 0 post no")
            fix = DarcyDragFix.attach(lmp, library, "water")
        except Exception:
            lmp.close()
            raise
        return cls(lmp=lmp, library=library, fix=fix, config=config, comm=comm)

    def open_wall(self) -> None:
        open_wall(self.lmp, self.config)

    def solid_fraction(self) -> np.ndarray:
        return self.fix.solid_fraction()

    def set_pressure(self, pressure: np.ndarray, factor: np.ndarray | None = None) -> None:
        self.fix.set_pressure(pressure)
        if factor is not None:
            self.fix.set_seepage_factor(factor, GAMMA_W)

    def advance(self, steps: int) -> None:
        self.lmp.command(f"run {steps} {'pre yes' if self.first_run else 'pre no'} post no")
        self.first_run = False

    def soil_mass(self) -> float:
        return self.lmp.extract_compute("soil_mass", 0, 0)

    def removed_count(self) -> int:
        return int(round(self.lmp.extract_fix("inrush", 0, 0)))

    def max_speed(self) -> float:
        return self.lmp.extract_compute("max_speed", 0, 0)

    def wall_contacts(self):
        return wall_contacts(self.lmp)

    def sector_statistics(self) -> tuple[np.ndarray, np.ndarray]:
        """Mean and maximum pressure (kPa) of each sector over the interval just run."""
        values = np.array([self.lmp.extract_fix("sector_loads", 0, 1, i) for i in range(24)]) / 1e3
        return values[:12], values[12:]

    def sector_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Every sample of the interval just run: times (s, from the leak's start, each sample
        at the end of its step) and the pressure (kPa) of each sector, one row per sample."""
        closed, pressure = sector_samples(self.lmp, self.library, "sector_loads")
        step = int(self.lmp.extract_global("ntimestep"))
        if closed != step:
            raise RuntimeError(f"fix sector/loads closed its last window at step {closed}, not at this "
                               f"interval's end (step {step}): intervals must be whole windows")
        every = loads_every(self.config)
        steps = step - every * np.arange(len(pressure) - 1, -1, -1)
        return steps * self.config.timestep, pressure / 1e3

    def local_disks(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.lmp.extract_global("nlocal")
        return (self.lmp.numpy.extract_atom("id")[:n].copy(), self.lmp.numpy.extract_atom("x")[:n, :2].copy())

    def bond_counts(self) -> dict[str, int]:
        return bond_counts(self.lmp)

    def rank_imbalance(self) -> float:
        n = self.lmp.extract_global("nlocal")
        counts = [n] if self.comm is None or self.comm.size == 1 else self.comm.allgather(n)
        return max(counts) / (sum(counts) / len(counts)) if sum(counts) else 1.0

    def drag_totals(self) -> tuple[float, float, int]:
        fx, fy = self.fix.total_drag()
        return fx, fy, self.fix.atoms_outside()

    def contacts(self):
        lmp = self.lmp
        chains = force_chains(lmp, self.library)
        n = lmp.extract_global("nlocal")
        ids = lmp.numpy.extract_atom("id")[:n].copy()
        xy = lmp.numpy.extract_atom("x")[:n, :2].copy()
        comm = self.comm
        if comm is not None and comm.size > 1:
            gathered = comm.gather((chains, ids, xy), root=0)
            if comm.rank != 0:
                return None
            chains = {k: np.concatenate([g[0][k] for g in gathered]) for k in chains}
            ids = np.concatenate([g[1] for g in gathered])
            xy = np.concatenate([g[2] for g in gathered])
        return chains, ids, xy

    def checkpoint(self, path) -> None:
        self.lmp.command(f"write_restart {path}")

    def close(self) -> None:
        self.lmp.close()

