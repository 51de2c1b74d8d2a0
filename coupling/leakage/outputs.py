"""The files of one leakage run, written by rank 0 as the coupling loop goes.

``DIR/series.h5``: one row per coupling interval, flushed each time (SWMR HDF5; a killed
run leaves every finished row readable); ``DIR/series.csv``: its CSV export at the end.
``DIR/snapshots/``: every ``snapshot_every`` intervals, the cell fields and the contact
network (one HDF5 file each); ``DIR/vtk/``: the same cell fields as VTK ImageData with a
``cells.pvd`` time series for ParaView. LAMMPS writes ``DIR/dumps/atoms.<step>.dump``; the
contact network of each snapshot is also ``DIR/dumps/contacts.<interval>.data``, a LAMMPS
data file whose bonds are the contacts (MDAnalysis reads it as a topology), and
``DIR/dumps/contacts.<step>.dump``, a LAMMPS dump local file of the contacts with their forces
at the step of the atoms dump of the same state (OVITO draws force chains from it;
:mod:`coupling.output.network`).
"""
from __future__ import annotations

import importlib.metadata as md
import json
import pathlib
import re
import threading
from dataclasses import asdict, dataclass, field

import numpy as np

from coupling.geometry.grid import CellGrid
from coupling.output import (Column, ContactNetwork, SnapshotWriter, TimeSeriesWriter, export_csv, write_pvd,
                             write_vtk_cells)
from coupling.output.series import Axis
from coupling.output.network import write_contacts_dump, write_network_data
from structural.angles import SECTOR_ANGLES, SECTORS

#: The named second axes of the series' vector columns (netCDF dimensions).
SECTOR_AXIS, LAYER_AXIS = "sector_angle_deg", "layer_height_m"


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
    _closing: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @classmethod
    def open(cls, folder: pathlib.Path, config, grid: CellGrid, layer_heights, resume_rows: int | None = None,
             resume_interval: int | None = None):
        """Create the outputs, or reopen them to resume after ``resume_rows`` series rows and
        ``resume_interval`` intervals (snapshots of later intervals are dropped)."""
        folder = pathlib.Path(folder)
        metadata = {"config": json.loads(json.dumps(asdict(config), default=str)),
                    "layer_heights_m": list(layer_heights), "software": software_versions()}
        path = folder / "series.h5"
        if resume_rows is None:
            axes = [Axis(SECTOR_AXIS, "deg", SECTOR_ANGLES), Axis(LAYER_AXIS, "m", layer_heights)]
            series = TimeSeriesWriter.create(path, series_columns(len(layer_heights)), metadata, axes)
        else:
            series = TimeSeriesWriter.resume(path, rows=resume_rows)
        snapshots = SnapshotWriter(folder / "snapshots", grid)
        outputs = cls(folder=folder, grid=grid, series=series, snapshots=snapshots,
                      steps_per_interval=config.steps_per_interval)
        if resume_rows is not None:
            last = resume_rows if resume_interval is None else resume_interval
            snapshots.discard_after(last)
            outputs.vtk_entries = [(t, name) for t, name in _vtk_entries(folder) if int(name[6:12]) <= last]
        (folder / "vtk").mkdir(exist_ok=True)
        return outputs

    def row(self, values: dict) -> None:
        self.series.append(values)

    def snapshot(self, index: int, time_s: float, fields: dict[str, np.ndarray], contacts: dict) -> None:
        network = ContactNetwork(**contacts)
        self.snapshots.write(index, time_s, fields, network)
        g = self.grid
        box = (g.x0, g.x0 + g.width, g.y0, g.y0 + g.height)
        write_network_data(self.folder / "dumps" / f"contacts.{index:06d}.data", network, box)
        # At the step of the atoms dump of the same state (a leakage run counts steps from its start).
        step = index * self.steps_per_interval
        write_contacts_dump(self.folder / "dumps" / f"contacts.{step}.dump", network, box, step)
        name = f"cells_{index:06d}.vti"
        write_vtk_cells(self.folder / "vtk" / name, self.grid, fields, time_s)
        self.vtk_entries.append((time_s, name))
        write_pvd(self.folder / "vtk" / "cells.pvd", self.vtk_entries)

    def close(self) -> None:
        """Close ``series.h5`` and write ``series.csv``; once (a second stop signal may call it
        from the signal watcher while the loop's ``finally`` does too)."""
        with self._closing:
            if self.closed:
                return
            self.closed = True
            try:
                self.series.close()
            finally:
                # Also when closing failed (a full disk): the rows on disk are complete.
                export_csv(self.folder / "series.h5", self.folder / "series.csv")


def _vtk_entries(folder: pathlib.Path) -> list[tuple[float, str]]:
    pvd = folder / "vtk" / "cells.pvd"
    if not pvd.is_file():
        return []

    return [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text())]


def software_versions() -> dict[str, str]:
    names = ("cavein", "lammps", "mpi4py", "numpy", "scipy", "scikit-fem", "h5py")
    versions = {}
    for name in names:
        try:
            versions[name] = md.version(name)
        except md.PackageNotFoundError:
            versions[name] = "not installed"
    return versions
