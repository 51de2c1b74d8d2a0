"""The files of one leakage run, written by rank 0 as the coupling loop goes.

``DIR/series.h5``: one row per coupling interval, flushed each time (SWMR HDF5; a killed
run leaves every finished row readable); ``DIR/series.csv``: its CSV export at the end.
``DIR/snapshots/``: every ``snapshot_every`` intervals, the cell fields and the contact
network (one HDF5 file each); ``DIR/vtk/``: the same cell fields as VTK ImageData with a
``cells.pvd`` time series for ParaView. LAMMPS writes ``DIR/dumps/atoms.<step>.dump``; the
contact network of each snapshot is also ``DIR/dumps/contacts.<interval>.data``, a LAMMPS
data file whose bonds are the contacts (MDAnalysis reads it as a topology).
"""
from __future__ import annotations

import importlib.metadata as md
import json
import pathlib
import re
from dataclasses import asdict, dataclass, field

import numpy as np

from coupling.geometry.grid import CellGrid
from coupling.output import (Column, ContactNetwork, SnapshotWriter, TimeSeriesWriter, export_csv, write_pvd,
                             write_vtk_cells)
from coupling.output.network import write_network_data
from structural.angles import SECTORS


def series_columns(layers: int) -> list[Column]:
    return [
        Column("time_s", "s"),
        Column("sector_pressure_kpa", "kPa", SECTORS),
        Column("sector_pressure_mean_kpa", "kPa", SECTORS),
        Column("sector_pressure_max_kpa", "kPa", SECTORS),
        Column("sector_water_kpa", "kPa", SECTORS),
        Column("sector_bedding", "1", SECTORS),
        Column("sector_shear_kpa", "kPa", SECTORS),
        Column("layer_settlement_m", "m", layers),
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

    @classmethod
    def open(cls, folder: pathlib.Path, config, grid: CellGrid, layer_heights, resume_rows: int | None = None,
             resume_interval: int | None = None, bed=None):
        """Create the outputs, or reopen them to resume after ``resume_rows`` series rows and
        ``resume_interval`` intervals (snapshots of later intervals are dropped).

        ``bed`` (a :class:`coupling.strata.bed.Bed`) puts what was measured of the bed at rest
        into the metadata as ``bed``: its key, porosity, surface (m) and sector loads (kPa).
        """
        folder = pathlib.Path(folder)
        metadata = {"config": json.loads(json.dumps(asdict(config), default=str)),
                    "layer_heights_m": list(layer_heights), "software": software_versions()}
        if bed is not None:
            metadata["bed"] = {"key": bed.key, "porosity": bed.porosity, "surface_m": bed.surface,
                               "sector_pressure_kpa": list(bed.sector_pressure_kpa)}
        path = folder / "series.h5"
        if resume_rows is None:
            series = TimeSeriesWriter.create(path, series_columns(len(layer_heights)), metadata)
        else:
            series = TimeSeriesWriter.resume(path, rows=resume_rows)
        snapshots = SnapshotWriter(folder / "snapshots", grid)
        outputs = cls(folder=folder, grid=grid, series=series, snapshots=snapshots)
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
        write_network_data(self.folder / "dumps" / f"contacts.{index:06d}.data", network,
                           (g.x0, g.x0 + g.width, g.y0, g.y0 + g.height))
        name = f"cells_{index:06d}.vti"
        write_vtk_cells(self.folder / "vtk" / name, self.grid, fields, time_s)
        self.vtk_entries.append((time_s, name))
        write_pvd(self.folder / "vtk" / "cells.pvd", self.vtk_entries)

    def close(self) -> None:
        self.series.close()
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
