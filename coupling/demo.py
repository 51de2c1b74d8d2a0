"""A small two-way coupled demo: upward seepage lifts a cohesionless bed (heave).

A bed of disks settles in a box under gravity and hydrostatic water. The head at the bottom
of the flow grid is then raised level by level. Every coupling interval the DEM hands back
the solid fraction of each cell, Kozeny-Carman turns it into conductivity, the Darcy solver
finds the head, and ``fix darcy/drag`` applies ``-V grad p`` to every disk.

With the drag of the paper's equation (2), ``V gamma_w i`` on the particle volume only, the
upward water force on the bed, buoyancy included, equals its weight when
``gamma_w (i + 1) = rho_s g``, i.e. at the critical gradient ``i_c = rho_s / rho_w - 1``
(1.7 for quartz), whatever the porosity: the grains no longer press on the floor and the
bed lifts. (A continuum soil heaves at ``(1 - n)(G_s - 1)``: the paper's drag leaves out the
``1/(1 - n)`` share of the seepage force that the pore fluid passes on to the grains.)
The demo measures the hydraulic gradient across the bed, from the solved heads, at which
the total water force on the disks reaches their weight, and compares it with ``i_c``.

Units: SI (m, s, kg, N, Pa); heads in m of water.
"""
from __future__ import annotations

import csv
import pathlib
from dataclasses import asdict, dataclass, field

import lammps
import numpy as np
from tqdm.auto import tqdm

from cavein.coupling.flow.darcy import BoundaryHeads, solve_darcy
from cavein.coupling.flow.permeability import (SOILS, KozenyCarman, conductivity_from_solid_fraction,
                                        porosity_3d_from_area)
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import DarcyDragFix, load_plugin
from cavein.coupling.output.atomic import write_json_atomic

RHO_W = GAMMA_W / 9.81


@dataclass(frozen=True)
class HeaveDemo:
    """Settings of the demo (SI units)."""

    width: float = 0.06
    disks: int = 900
    d_min: float = 0.002
    d_max: float = 0.003
    density: float = 2700.0
    cell: float = 0.006
    kn: float = 1e8
    ks: float = 5e7
    friction: float = 0.5
    damping: float = 0.7
    settle_time: float = 0.25
    interval: float = 0.01
    intervals_per_level: int = 5
    gradients: tuple[float, ...] = (0.0, 0.5, 1.0, 1.4, 1.6, 1.65, 1.75, 1.8, 2.0)
    soil: str = "B"
    seed: int = 1

    def __post_init__(self) -> None:
        checks = [("width", self.width > 0, "> 0 m"), ("disks", self.disks >= 50, ">= 50"),
                  ("d_min", 0 < self.d_min < self.d_max, "0 < d_min < d_max"),
                  ("cell", self.cell >= 2 * self.d_max, ">= 2 d_max"),
                  ("kn", self.kn > 0, "> 0 N/m"), ("ks", self.ks > 0, "> 0 N/m"),
                  ("friction", self.friction >= 0, ">= 0"), ("damping", 0 <= self.damping < 1, "in [0, 1)"),
                  ("interval", self.interval > 0, "> 0 s"), ("settle_time", self.settle_time > 0, "> 0 s"),
                  ("intervals_per_level", self.intervals_per_level >= 1, ">= 1"),
                  ("gradients", len(self.gradients) >= 1 and min(self.gradients) >= 0, "non-empty, >= 0"),
                  ("soil", self.soil in SOILS, f"one of {sorted(SOILS)}")]
        for name, ok, allowed in checks:
            if not ok:
                raise ValueError(f"demo parameter {name} = {getattr(self, name)!r} is out of range: {allowed}")

    @property
    def timestep(self) -> float:
        """A fifth of the contact period sqrt(m_min / kn) of the smallest disk."""
        m_min = self.density * np.pi * (self.d_min / 2) ** 2
        return 0.2 * np.sqrt(m_min / self.kn)

    @property
    def critical_gradient(self) -> float:
        return self.density / RHO_W - 1.0


@dataclass
class HeaveResult:
    """What the demo measured; ``critical_gradient`` is None if the bed never lifted."""

    critical_gradient_expected: float
    critical_gradient: float | None = None
    levels: list[dict] = field(default_factory=list)

    def record(self, level: dict) -> None:
        """Add a gradient level; find where the water force first reaches the weight."""
        if self.critical_gradient is None and self.levels and level["force_ratio"] >= 1.0:
            low = self.levels[-1]
            share = (1.0 - low["force_ratio"]) / (level["force_ratio"] - low["force_ratio"])
            self.critical_gradient = low["bed_gradient"] + share * (level["bed_gradient"] - low["bed_gradient"])
        self.levels.append(level)


def loose_bed(demo: HeaveDemo) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Disks on a jittered square lattice, loose enough that none overlap; returns the box top."""
    rng = np.random.default_rng(demo.seed)
    pitch = 1.05 * demo.d_max
    columns = int(demo.width / pitch)
    rows = int(np.ceil(demo.disks / columns))
    j, i = np.divmod(np.arange(demo.disks), columns)
    slack = (pitch - demo.d_max) / 2
    x = (i + 0.5) * pitch + rng.uniform(-slack, slack, demo.disks) + (demo.width - columns * pitch) / 2
    y = (j + 0.5) * pitch + rng.uniform(-slack, slack, demo.disks)
    d = rng.uniform(demo.d_min, demo.d_max, demo.disks)
    return x, y, d, (rows + 1) * pitch


def run_demo(demo: HeaveDemo, out: pathlib.Path, progress: bool = True) -> HeaveResult:
    """Run the heave demo, writing ``heave.csv`` (appended per interval) and ``summary.json``."""
    out.mkdir(parents=True, exist_ok=True)
    x, y, d, top = loose_bed(demo)
    grid = CellGrid.covering(0.0, demo.width, 0.0, top, demo.cell)
    box = (0.0, demo.width, 0.0, grid.y0 + grid.height)
    data = write_disk_data(out / "bed.data", x, y, d, box, density=demo.density)
    water_table = box[3]

    lmp = lammps.lammps(cmdargs=["-log", str(out / "log.lammps"), "-screen", "none", "-nocite"])
    library = load_plugin(lmp)
    steps_per_interval = int(round(demo.interval / demo.timestep))
    variables = dict(data=data, dt=demo.timestep,
                     settle_steps=int(round(demo.settle_time / demo.timestep)),
                     grid=f"{grid.x0} {grid.y0} {grid.dx} {grid.dy} {grid.nx} {grid.ny}",
                     gamma_w=GAMMA_W, water_table=water_table, kn=demo.kn, ks=demo.ks,
                     friction=demo.friction, wall_kn=demo.kn, wall_ks=demo.ks,
                     # Frictionless sides: the walls must not hold the bed up.
                     wall_friction=0.0, xlo=box[0], xhi=box[1], ylo=box[2],
                     damping=demo.damping, skin=0.25 * demo.d_max)
    run_deck(lmp, "heave_demo.in", variables)
    fix = DarcyDragFix.attach(lmp, library, "water")

    ids = lmp.numpy.extract_atom("id").copy()
    y0 = lmp.numpy.extract_atom("x")[:, 1].copy()
    bottom_ids = ids[y0 < np.quantile(y0, 0.1)]
    bed_top = float(np.quantile(y0, 0.99))
    solid = fix.solid_fraction()
    rows_in_bed = grid.y_centres() < bed_top - grid.dy
    n0 = float(porosity_3d_from_area(1.0 - solid[rows_in_bed].mean()))
    law = KozenyCarman.for_soil(SOILS[demo.soil], n0=n0)

    result = HeaveResult(critical_gradient_expected=demo.critical_gradient)
    csv_path = out / "heave.csv"
    columns = ["time_s", "imposed_gradient", "bed_gradient", "bottom_rise_m", "drag_y_N", "weight_N",
               "flow_m3_s_per_m"]
    total_intervals = len(demo.gradients) * demo.intervals_per_level
    bar = tqdm(total=total_intervals, disable=not progress, unit="interval", desc="heave demo")
    weight = float(np.sum(demo.density * np.pi * (d / 2) ** 2) * 9.81)
    time = 0.0
    with open(csv_path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        for gradient in demo.gradients:
            for _ in range(demo.intervals_per_level):
                solid = fix.solid_fraction()
                k = conductivity_from_solid_fraction(np.clip(solid, 0.0, 1.0), law, grid)
                bottom_head = water_table + gradient * bed_top
                flow = solve_darcy(grid, k, BoundaryHeads(bottom=bottom_head, top=water_table))
                fix.set_pressure(flow.pressure)
                lmp.command(f"run {steps_per_interval} pre no post no")
                time += steps_per_interval * demo.timestep
                rise = _mean_y(lmp, bottom_ids) - float(np.mean(y0[np.isin(ids, bottom_ids)]))
                # Mean gradient over the bed: from the floor (the bottom face, head
                # bottom_head) to the bed surface, where the head is read off the row means.
                surface_head = float(np.interp(bed_top, grid.y_centres(), flow.head.mean(axis=1)))
                bed_gradient = (bottom_head - surface_head) / bed_top
                writer.writerow([f"{time:.6g}", gradient, f"{bed_gradient:.6g}", f"{rise:.6g}",
                                 f"{fix.total_drag()[1]:.6g}", f"{weight:.6g}",
                                 f"{flow.boundary['bottom'].inflow:.6g}"])
                stream.flush()
                bar.update()
                bar.set_postfix(i=f"{gradient:.2f}", rise_mm=f"{rise * 1e3:.2f}")
            result.record({"imposed_gradient": gradient, "bed_gradient": bed_gradient,
                           "force_ratio": fix.total_drag()[1] / weight, "bottom_rise_m": rise})
    bar.close()
    lmp.close()
    write_json_atomic(out / "summary.json", {"settings": asdict(demo), "result": asdict(result),
                                       "initial_porosity_3d": n0, "timestep_s": demo.timestep})
    return result


def _mean_y(lmp, ids: np.ndarray) -> float:
    now_ids = lmp.numpy.extract_atom("id")
    now_y = lmp.numpy.extract_atom("x")[:, 1]
    return float(np.mean(now_y[np.isin(now_ids, ids)]))
