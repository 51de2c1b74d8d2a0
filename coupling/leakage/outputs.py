"""The files of one leakage run, written by rank 0 as the coupling loop goes.

``DIR/series.h5``: one row per coupling interval, flushed each time (SWMR HDF5; a killed
run leaves every finished row readable); ``DIR/series.csv``: its CSV export at the end.
``DIR/sector_samples.h5``: every sample of the sector pressures taken inside the DEM run
(``fix sector/loads``, every few steps), one row per sample, each interval's samples
flushed as one block after its run, in the same format (no CSV: a run holds 10^5-10^6
samples); an engine that cannot sample writes none.
``DIR/snapshots/``: every ``snapshot_every`` intervals, the cell fields and the contact
network (one HDF5 file each); ``DIR/vtk/``: the same cell fields as VTK ImageData with a
``cells.pvd`` time series for ParaView. LAMMPS writes ``DIR/dumps/atoms.<step>.dump``; the
contact network of each snapshot is also ``DIR/dumps/contacts.<interval>.data``, a LAMMPS
data file whose bonds are the contacts (MDAnalysis reads it as a topology), and
``DIR/dumps/contacts.<step>.dump``, a LAMMPS dump local file of the contacts with their forces
at the step of the atoms dump of the same state (OVITO draws force chains from it;
:mod:`cavein.coupling.output.network`).
"""
from __future__ import annotations

import json
import pathlib
import re
import threading
from dataclasses import asdict, dataclass, field

import numpy as np

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.output import (Column, ContactNetwork, SnapshotWriter, TimeSeriesWriter, export_csv,
                             read_time_series, write_pvd, write_vtk_cells)
from cavein.coupling.output.series import Axis
from cavein.coupling.output.manifest import note
from cavein.coupling.output.network import write_contacts_dump, write_network_data
from cavein.coupling.output.record import software_versions
from cavein.structural.angles import SECTOR_ANGLES, SECTORS

#: The named second axes of the series' vector columns (netCDF dimensions).
SECTOR_AXIS, LAYER_AXIS = "sector_angle_deg", "layer_height_m"


SAMPLES_FILE = "sector_samples.h5"


#: Series columns added after runs had been written; a resumed older run leaves them out.
ADDED_COLUMNS = ("rank_imbalance",)


def sample_columns() -> list[Column]:
    """Columns of ``sector_samples.h5``: the time of each sample (s, from the leak's start),
    the coupling interval whose run took it (1 for the first), the 12 sector pressures."""
    return [Column("sample_time_s", "s"), Column("interval", "1", dtype="int64"),
            Column("sector_pressure_samples_kpa", "kPa", SECTORS)]


def series_columns(layers: int) -> list[Column]:
    return [
        Column("time_s", "s"),
        Column("sector_pressure_kpa", "kPa", SECTORS, axis=SECTOR_AXIS),
        Column("sector_pressure_mean_kpa", "kPa", SECTORS, axis=SECTOR_AXIS),
        Column("sector_pressure_max_kpa", "kPa", SECTORS, axis=SECTOR_AXIS),
        Column("sector_water_kpa", "kPa", SECTORS, axis=SECTOR_AXIS),
        Column("sector_bedding", "1", SECTORS, axis=SECTOR_AXIS),
        Column("sector_shear_kpa", "kPa", SECTORS, axis=SECTOR_AXIS),
        Column("layer_settlement_m", "m", layers, axis=LAYER_AXIS),
        Column("inrush_mass_kg_per_m", "kg/m"),
        Column("inrush_count", "1", dtype="int64"),
        Column("flow_rate_m3_s_per_m", "m^3/s/m"),
        Column("porosity_mean", "1"),
        Column("porosity_max", "1"),
        Column("bonds_intact", "1", dtype="int64"),
        Column("bonds_broken", "1", dtype="int64"),
        Column("drag_x_N_per_m", "N/m"),
        Column("drag_y_N_per_m", "N/m"),
        Column("atoms_outside_grid", "1", dtype="int64"),
        Column("opened", "1", dtype="int64"),
        Column("rank_imbalance", "1"),
    ]


@dataclass
class RunOutputs:
    folder: pathlib.Path
    grid: CellGrid
    series: TimeSeriesWriter
    snapshots: SnapshotWriter
    vtk_entries: list[tuple[float, str]] = field(default_factory=list)
    closed: bool = False
    steps_per_interval: int = 1
    sample_series: TimeSeriesWriter | None = None
    dump_every: int = 1
    _closing: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @classmethod
    def open(cls, folder: pathlib.Path, config, grid: CellGrid, layer_heights, resume_rows: int | None = None,
             resume_interval: int | None = None, bed=None):
        """Create the outputs, or reopen them to resume after ``resume_rows`` series rows and
        ``resume_interval`` intervals (snapshots of later intervals are dropped).

        ``bed`` (a :class:`cavein.coupling.strata.bed.Bed`) puts what was measured of the bed at rest
        into the metadata as ``bed``: its key, porosity, surface (m), sector loads (kPa) and its
        free field's K and sigma_v / (gamma' z).
        """
        folder = pathlib.Path(folder)
        metadata = {"config": json.loads(json.dumps(asdict(config), default=str)),
                    "layer_heights_m": list(layer_heights), "software": software_versions()}
        if bed is not None:
            metadata["bed"] = {"key": bed.key, "porosity": bed.porosity, "surface_m": bed.surface,
                               "sector_pressure_kpa": list(bed.sector_pressure_kpa),
                               "lateral_stress_ratio": bed.lateral_stress_ratio,
                               "free_field_vertical_ratio": bed.free_field_vertical_ratio}
        path = folder / "series.h5"
        if resume_rows is None:
            axes = [Axis(SECTOR_AXIS, "deg", SECTOR_ANGLES), Axis(LAYER_AXIS, "m", layer_heights)]
            series = TimeSeriesWriter.create(path, series_columns(len(layer_heights)), metadata, axes)
        else:
            series = TimeSeriesWriter.resume(path, rows=resume_rows)
        snapshots = SnapshotWriter(folder / "snapshots", grid)
        if resume_rows is None:
            snapshots.discard_after(-1)     # a run begun afresh where an earlier one was killed
        outputs = cls(folder=folder, grid=grid, series=series, snapshots=snapshots,
                      steps_per_interval=config.steps_per_interval,
                      dump_every=config.steps_per_interval * config.coupling.snapshot_every,
                      sample_series=_open_samples(folder / SAMPLES_FILE, resume_rows, resume_interval))
        if resume_rows is not None:
            last = resume_rows if resume_interval is None else resume_interval
            snapshots.discard_after(last)
            outputs.vtk_entries = [(t, name) for t, name in _vtk_entries(folder) if int(name[6:12]) <= last]
        (folder / "vtk").mkdir(exist_ok=True)
        return outputs

    def row(self, values: dict) -> None:
        # A run resumed from a file begun before a column was added goes on without it.
        self.series.append({k: v for k, v in values.items() if k in self.series.columns or k not in ADDED_COLUMNS})

    def samples(self, interval: int, time_s, pressure_kpa) -> None:
        """Append the samples of ``interval`` (times in s, pressures in kPa, one row of 12 each)."""
        if self.sample_series is None:
            self.sample_series = TimeSeriesWriter.create(self.folder / SAMPLES_FILE, sample_columns())
        self.sample_series.extend(dict(sample_time_s=time_s, interval=np.full(len(time_s), interval),
                                       sector_pressure_samples_kpa=pressure_kpa))

    def snapshot(self, index: int, time_s: float, fields: dict[str, np.ndarray], contacts: dict) -> None:
        network = ContactNetwork(**contacts)
        self.snapshots.write(index, time_s, fields, network)
        g = self.grid
        box = (g.x0, g.x0 + g.width, g.y0, g.y0 + g.height)
        write_network_data(self.folder / "dumps" / f"contacts.{index:06d}.data", network, box)
        # At the step of the atoms dump of the same state (a leakage run counts steps from its start).
        step = index * self.steps_per_interval
        write_contacts_dump(self.folder / "dumps" / f"contacts.{step}.dump", network, box, step)
        # LAMMPS wrote the atoms dump of this state itself (dump_every: steps x snapshot_every).
        note(self.folder / "dumps" / f"atoms.{step}.dump")
        name = f"cells_{index:06d}.vti"
        write_vtk_cells(self.folder / "vtk" / name, self.grid, fields, time_s)
        self.vtk_entries.append((time_s, name))
        write_pvd(self.folder / "vtk" / "cells.pvd", self.vtk_entries)

    def close(self) -> None:
        """Close ``series.h5`` (and ``sector_samples.h5``) and write ``series.csv``; once (a
        second stop signal may call it from the signal watcher while the loop's ``finally``
        does too)."""
        with self._closing:
            if self.closed:
                return
            self.closed = True
            try:
                self.series.close()
                if self.sample_series is not None:
                    self.sample_series.close()
            finally:
                # Also when closing failed (a full disk): the rows on disk are complete.
                export_csv(self.folder / "series.h5", self.folder / "series.csv")
                # The run's last atoms dump comes after the last snapshot (and LAMMPS's log).
                note(*(path for path in (self.folder / "dumps").glob("atoms.*.dump")
                       if re.fullmatch(r"atoms\.(\d+)\.dump", path.name)
                       and int(path.name.split(".")[1]) % self.dump_every == 0), *self.folder.glob("log*.lammps"))


def _open_samples(path: pathlib.Path, resume_rows: int | None, resume_interval: int | None):
    """The samples file of a resumed run, cut after the samples of ``resume_interval`` (those
    of later intervals were taken after the checkpoint and are taken again); None for a new
    run (the file is made at its first samples; a stale one from an earlier run is removed)."""
    if resume_rows is None:
        path.unlink(missing_ok=True)
        return None
    if not path.is_file():
        return None
    intervals = read_time_series(path)["interval"]
    keep = len(intervals) if resume_interval is None else int(np.searchsorted(intervals, resume_interval, "right"))
    return TimeSeriesWriter.resume(path, rows=keep)


def read_sector_samples(folder: pathlib.Path, intervals: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Times (s), intervals and sector pressures (kPa) of ``DIR/sector_samples.h5``, if it
    holds intervals 1 to ``intervals`` each whole and in order (then the sampled history is
    complete up to that interval's series row); None otherwise (no file, a file begun in a
    resumed run, an engine that did not sample)."""
    path = pathlib.Path(folder) / SAMPLES_FILE
    if not path.is_file() or intervals < 1:
        return None
    samples = read_time_series(path)
    interval = samples["interval"]
    if not len(interval) or np.any(np.diff(interval) < 0) or interval[0] != 1 or interval[-1] < intervals:
        return None
    if not np.array_equal(np.unique(interval), np.arange(1, interval[-1] + 1)):
        return None
    end = int(np.searchsorted(interval, intervals, "right"))
    time = samples["sample_time_s"][:end]
    if np.any(np.diff(time) <= 0):
        return None
    return time, interval[:end], samples["sector_pressure_samples_kpa"][:end]


def _vtk_entries(folder: pathlib.Path) -> list[tuple[float, str]]:
    pvd = folder / "vtk" / "cells.pvd"
    if not pvd.is_file():
        return []

    return [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text())]

