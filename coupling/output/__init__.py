"""The output layer of a coupled run: what the driver calls, gathered in one import.

* time series, one row per coupling step: :class:`TimeSeriesWriter`, :func:`read_time_series`,
  :func:`truncate_time_series`, :func:`export_csv` (in :mod:`cavein.coupling.output.series`);
* snapshots every K intervals, one HDF5 file each: :class:`SnapshotWriter`,
  :class:`ContactNetwork`, :func:`read_snapshot`, :func:`list_snapshots`
  (in :mod:`cavein.coupling.output.snapshots`);
* cell fields for ParaView: :func:`write_vtk_cells` (``.vtk`` legacy or ``.vti`` XML) and
  :func:`write_pvd` (in :mod:`cavein.coupling.output.vtk`).

The promise shared by all of them: a run killed at any moment leaves every file readable up
to the last completed write. The time series gets it from HDF5 SWMR plus a row counter
written last; every other file is built under a temporary name and renamed into place.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with TimeSeriesWriter.create(folder / "series.h5", [Column("time_s", "s")]) as series:
...     for step in range(3):
...         series.append({"time_s": 0.5 * step})
>>> read_time_series(folder / "series.h5")["time_s"].tolist()
[0.0, 0.5, 1.0]
"""
from cavein.coupling.output.series import (Column, TimeSeries, TimeSeriesWriter, export_csv, read_time_series,
                                    truncate_time_series)
from cavein.coupling.output.snapshots import (CELL_FIELD_UNITS, ContactNetwork, Snapshot, SnapshotWriter,
                                       list_snapshots, read_snapshot)
from cavein.coupling.output.vtk import write_pvd, write_vtk_cells

__all__ = ["CELL_FIELD_UNITS", "Column", "ContactNetwork", "Snapshot", "SnapshotWriter", "TimeSeries",
           "TimeSeriesWriter", "export_csv", "list_snapshots", "read_snapshot", "read_time_series",
           "truncate_time_series", "write_pvd", "write_vtk_cells"]
