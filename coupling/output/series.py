"""Run time series: one HDF5 row per coupling step, readable while written and after a kill.

Layout of the file: one resizable dataset per column at the root (scalar columns shaped
``(n,)``, vector columns ``(n, k)``), each with a ``units`` attribute; a scalar dataset
``row_count`` holding the number of complete rows; file attributes ``format``,
``format_version``, ``column_order`` (JSON list) and the run metadata.

Named axes: the row axis of every column is the ``time_s`` column itself, and the second axis
of a vector column is an :class:`Axis` dataset (``sector_angle_deg``, ``layer_height_m``; a
vector column without one gets ``<column>_index``), all of them HDF5 dimension scales with
``units``. The file is thereby also a netCDF-4 file: ``xarray.open_dataset(path,
engine="h5netcdf")`` gives the columns as variables over the dimensions ``time_s``,
``sector_angle_deg`` and ``layer_height_m`` with those coordinates (no ``phony_dim_*``).

Robustness: the file is closed between rows, so whenever no row is being written it is a
cleanly closed HDF5 file that any tool opens (``h5py.File(path)``, xarray, ``h5dump``), also
after the writer was killed. A row is written in HDF5 SWMR mode, in which the library orders
its metadata writes so that the file on disk is consistent at every instant: open, grow every
dataset, write the values, flush, write ``row_count``, flush, close. A reader that trusts
``row_count`` sees only complete rows, whether the writer is running or was killed at any
moment. Nothing is fsynced per row: a killed process loses nothing already flushed (the
data is in the OS), a crash of the machine may lose the last rows. Measured cost of the
open and close: ``bench/bench_series.py``, README "series.h5".

A writer killed while it wrote a row (the row's few milliseconds) leaves HDF5's "open for
writing" flag set: ordinary tools refuse the file until :func:`truncate_time_series`
rewrites it (``cavein repair DIR``); :func:`read_time_series` reads it as it is
(``swmr=True``). The writer opens the file without HDF5's file lock, so that a reader that
holds the file open (a notebook) cannot stop the run; such a reader sees the rows there were
when it opened the file.
"""
from __future__ import annotations

import json
import os
import pathlib
import shutil
import time
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

import h5py
import numpy as np

from cavein.coupling.output.atomic import (DiskFull, atomic_path, check_name, decode_attr, disk_full_names, encode_metadata,
                                    free_bytes)
from cavein.coupling.output.damaged import DamagedFile, check_hdf5, superblock_end

FORMAT = "cavein time series"
FORMAT_VERSION = 1
ROW_COUNT = "row_count"
ROW_CHECK = "row_check"
"""Dataset of one checksum a row (:func:`row_checks`), written with the row, before the count."""
ROOM_MARGIN = 256 * 1024
"""Bytes a write leaves free beyond twice its data: HDF5 metadata, chunk growth."""
_RESERVED_ATTRS = ("format", "format_version", "column_order")
_DTYPES = {"float64": np.float64, "int64": np.int64}
# Rows per HDF5 chunk: large enough that growing by one row rarely allocates a chunk,
# small enough that a short run does not carry a big empty tail.
_CHUNK_ROWS = 256


@dataclass(frozen=True)
class Axis:
    """A named second axis of vector columns: ``values`` in ``units`` (a dimension scale).

    >>> Axis("sector_angle_deg", "deg", [0.0, 30.0]).values
    (0.0, 30.0)
    """

    name: str
    units: str
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        check_name("axis", self.name)
        object.__setattr__(self, "values", tuple(float(v) for v in self.values))
        if not self.values:
            raise ValueError(f"axis {self.name!r} needs at least one value")


@dataclass(frozen=True)
class Column:
    """One named column of the time series.

    ``width`` is ``None`` for a scalar column (one number per row) or ``k`` for a vector
    column (``k`` numbers per row, e.g. 12 sector pressures). ``dtype`` is ``"float64"`` or
    ``"int64"``. ``axis`` names the :class:`Axis` of a vector column's second dimension
    (None: ``<name>_index``, 0 .. k-1).

    Examples
    --------
    >>> Column("sector_pressure_kpa", "kPa", width=12).shape(5)
    (5, 12)
    >>> Column("time_s", "s").shape(5)
    (5,)
    """

    name: str
    units: str
    width: int | None = None
    dtype: str = "float64"
    axis: str | None = None

    def __post_init__(self) -> None:
        check_name("column", self.name)
        if self.name in (ROW_COUNT, ROW_CHECK):
            raise ValueError(f"column name {self.name!r} is reserved for the row counter and checksums")
        if self.width is not None and (int(self.width) != self.width or self.width < 1):
            raise ValueError(f"column {self.name!r}: width must be None or an integer >= 1, got {self.width}")
        if self.dtype not in _DTYPES:
            raise ValueError(f"column {self.name!r}: dtype must be one of {sorted(_DTYPES)}, got {self.dtype!r}")

    def shape(self, rows: int) -> tuple[int, ...]:
        return (rows,) if self.width is None else (rows, int(self.width))

    def row(self, value: Any) -> np.ndarray:
        """``value`` as this column's one-row array, or a ValueError naming the column."""
        array = np.asarray(value)
        want = self.shape(1)[1:]
        if array.shape != want:
            kind = "a scalar" if self.width is None else f"shape ({self.width},)"
            raise ValueError(f"column {self.name!r} takes {kind} per row, got shape {array.shape}")
        if not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
            raise ValueError(f"column {self.name!r} takes numbers, got dtype {array.dtype}")
        if self.dtype == "int64" and not np.all(np.equal(np.mod(array, 1), 0)):
            raise ValueError(f"column {self.name!r} is int64 but got non-integer {value!r}")
        return array.astype(_DTYPES[self.dtype])

    def block(self, value: Any, rows: int) -> np.ndarray:
        """``value`` as ``rows`` rows of this column, or a ValueError naming the column."""
        array = np.asarray(value)
        if array.shape != self.shape(rows):
            raise ValueError(f"column {self.name!r} takes shape {self.shape(rows)} for {rows} rows, "
                             f"got shape {array.shape}")
        if not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
            raise ValueError(f"column {self.name!r} takes numbers, got dtype {array.dtype}")
        if self.dtype == "int64" and not np.all(np.equal(np.mod(array, 1), 0)):
            raise ValueError(f"column {self.name!r} is int64 but got non-integer values")
        return array.astype(_DTYPES[self.dtype])


@dataclass(frozen=True)
class TimeSeries:
    """What :func:`read_time_series` returns: ``data[name]`` holds ``rows`` rows per column."""

    data: dict[str, np.ndarray]
    units: dict[str, str]
    metadata: dict[str, Any]
    rows: int

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def keys(self):
        return self.data.keys()


class TimeSeriesWriter:
    """Appends rows to a time series HDF5 file; a row survives a kill once :meth:`append` returns.

    Create a new file with :meth:`create`, or continue an existing one with :meth:`resume`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "series.h5"
    >>> columns = [Column("time_s", "s"), Column("sector_pressure_kpa", "kPa", width=12)]
    >>> with TimeSeriesWriter.create(path, columns, metadata={"config": {"K": 5}}) as out:
    ...     out.append({"time_s": 0.5, "sector_pressure_kpa": np.full(12, 3.0)})
    >>> series = read_time_series(path)
    >>> series.rows, series["sector_pressure_kpa"].shape, series.units["time_s"]
    (1, (1, 12), 's')
    >>> series.metadata["config"]
    '{"K": 5}'
    """

    def __init__(self, path: pathlib.Path, columns: list[Column], rows: int):
        # Use create() or resume(): they build the file this appends to.
        self.path = path
        self.columns = {column.name: column for column in columns}
        self.rows = rows
        self._closed = False

    @classmethod
    def create(cls, path: str | os.PathLike, columns: Iterable[Column],
               metadata: Mapping[str, Any] | None = None, axes: Iterable[Axis] = ()) -> "TimeSeriesWriter":
        """Create (or overwrite) ``path`` with the given columns, their ``axes`` and run metadata."""
        columns = list(columns)
        path = pathlib.Path(path)
        _build(path, columns, dict(metadata or {}), {}, 0, list(axes))
        return cls._open(path, columns, 0)

    @classmethod
    def resume(cls, path: str | os.PathLike, rows: int | None = None,
               metadata: Mapping[str, Any] | None = None) -> "TimeSeriesWriter":
        """Continue ``path`` after its first ``rows`` rows (default: all complete rows).

        Later rows are dropped; ``metadata`` is merged into the file's metadata. Works on files
        whose writer was killed: the trusted rows are copied into a fresh file that replaces
        the old one in one rename (HDF5 refuses to reopen such a file for writing in place).
        """
        path = pathlib.Path(path)
        series = read_time_series(path)
        rows = series.rows if rows is None else rows
        if int(rows) != rows or not 0 <= rows <= series.rows:
            raise ValueError(f"{path} holds {series.rows} complete rows; cannot resume after row {rows}")
        columns, axes = _columns_of(path)
        data = {name: values[:rows] for name, values in series.data.items()}
        _build(path, columns, {**series.metadata, **(metadata or {})}, data, int(rows), axes)
        return cls._open(path, columns, int(rows))

    @classmethod
    def _open(cls, path: pathlib.Path, columns: list[Column], rows: int) -> "TimeSeriesWriter":
        return cls(path, columns, rows)

    def append(self, values: Mapping[str, Any]) -> None:
        """Add one row holding ``values[name]`` for every column, then flush it to the file."""
        self._require_columns(values, "row")
        # Check every value before touching the file, so a bad row leaves no partial row.
        checked = {name: column.row(values[name]) for name, column in self.columns.items()}
        self._write({name: np.asarray(value)[np.newaxis] for name, value in checked.items()}, 1)

    def extend(self, values: Mapping[str, Any]) -> None:
        """Add a block of rows at once, ``values[name]`` holding the same number of rows for
        every column, flushed as :meth:`append` does: a reader sees the whole block or none of it.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "samples.h5"
        >>> with TimeSeriesWriter.create(path, [Column("t_s", "s"), Column("p_kpa", "kPa", width=2)]) as out:
        ...     out.extend({"t_s": [0.1, 0.2, 0.3], "p_kpa": np.ones((3, 2))})
        >>> read_time_series(path).rows
        3
        """
        self._require_columns(values, "rows")
        rows = {np.shape(value)[0] if np.ndim(value) else 0 for value in values.values()}
        if len(rows) != 1 or 0 in rows:
            raise ValueError(f"rows for {self.path.name}: every column takes the same number (>= 1) of rows, "
                             f"got {sorted(rows)}")
        m = rows.pop()
        self._write({name: column.block(values[name], m) for name, column in self.columns.items()}, m)

    def _require_columns(self, values: Mapping[str, Any], what: str) -> None:
        missing = sorted(set(self.columns) - set(values))
        unknown = sorted(set(values) - set(self.columns))
        if missing or unknown:
            raise ValueError(f"{what} for {self.path.name}: missing columns {missing}, unknown columns {unknown}")

    def _write(self, block: Mapping[str, np.ndarray], m: int) -> None:
        """Append ``m`` checked rows per column: grow, write, flush, then the row count, flush."""
        if self._closed:
            raise ValueError(f"{self.path} was closed: no more rows")
        n = self.rows + m
        self._require_room(block)
        with disk_full_names(self.path):
            # Open for these rows only: between writes the file is closed and whole. No file
            # lock, so that a reader holding the file open does not stop the run.
            with h5py.File(self.path, "r+", libver="latest", locking=False) as file:
                file.swmr_mode = True
                for name in self.columns:
                    dataset = file[name]
                    dataset.resize(n, axis=0)
                    dataset[self.rows:n] = block[name]
                if ROW_CHECK in file:
                    file[ROW_CHECK].resize(n, axis=0)
                    file[ROW_CHECK][self.rows:n] = row_checks(block, list(self.columns), self.rows)
                # Rows first, count second, each flushed: a reader trusting row_count never
                # sees a row that is not completely on its way to disk.
                file.flush()
                file[ROW_COUNT][()] = n
                file.flush()
        self.rows = n

    def _require_room(self, values: Mapping[str, Any]) -> None:
        """Refuse a write the file system cannot hold, before HDF5 starts it: HDF5 that runs
        out of space inside a write leaves objects whose freeing fails again and again and
        can crash the process (measured: exit -11 on a full tmpfs)."""
        need = 2 * sum(np.asarray(v).nbytes for v in values.values()) + ROOM_MARGIN
        free = free_bytes(self.path)
        if free is not None and free < need:
            raise DiskFull(self.path, free)

    def close(self) -> None:
        """No more rows (the file is already closed between rows)."""
        self._closed = True

    def __enter__(self) -> "TimeSeriesWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _build(path: pathlib.Path, columns: list[Column], metadata: dict[str, Any],
           data: Mapping[str, np.ndarray], rows: int, axes: list[Axis] = ()) -> None:
    """Write a complete, closed file (columns, axes, first ``rows`` rows, metadata) atomically."""
    names = [column.name for column in columns]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate column names in {names}")
    if not columns:
        raise ValueError("a time series needs at least one column")
    axes = {axis.name: axis for axis in axes}
    for column in columns:
        if column.axis is not None:
            axis = axes.get(column.axis)
            if axis is None:
                raise ValueError(f"column {column.name!r} names axis {column.axis!r}, which is not given")
            if column.width is None or len(axis.values) != column.width:
                raise ValueError(f"column {column.name!r} (width {column.width}) does not fit axis "
                                 f"{axis.name!r} of {len(axis.values)} values")
    clash = sorted(set(axes) & set(names))
    if clash:
        raise ValueError(f"axes {clash} have the names of columns")
    attrs = {key: encode_metadata(key, value, _RESERVED_ATTRS) for key, value in metadata.items()}
    with atomic_path(path) as tmp:
        # libver="latest" is what SWMR needs; the file is built closed and renamed into place,
        # so a kill during creation never leaves a half-made file under the final name.
        with h5py.File(tmp, "w", libver="latest") as file:
            for column in columns:
                chunk = column.shape(_CHUNK_ROWS)
                dataset = file.create_dataset(column.name, shape=column.shape(rows),
                                              maxshape=column.shape(None), chunks=chunk,
                                              dtype=_DTYPES[column.dtype])
                if rows:
                    dataset[...] = data[column.name]
                dataset.attrs["units"] = column.units
                dataset.attrs["width"] = 0 if column.width is None else int(column.width)
            _scales(file, columns, axes)
            checks = file.create_dataset(ROW_CHECK, shape=(rows,), maxshape=(None,), chunks=(_CHUNK_ROWS,),
                                         dtype=np.uint64)
            if rows:
                checks[...] = row_checks(data, names, 0)
            checks.attrs["units"] = "1"
            file.create_dataset(ROW_COUNT, data=np.int64(rows))
            file[ROW_COUNT].attrs["units"] = "1"
            file.attrs["format"] = FORMAT
            file.attrs["format_version"] = FORMAT_VERSION
            file.attrs["column_order"] = json.dumps(names)
            for key, value in attrs.items():
                file.attrs[key] = value


def _scales(file: h5py.File, columns: list[Column], axes: dict[str, Axis]) -> None:
    """Make the named axes dimension scales and attach them (netCDF-4's dimensions)."""
    row_axis = file["time_s"] if "time_s" in file and file["time_s"].ndim == 1 else None
    if row_axis is not None:
        row_axis.make_scale("time_s")
    for axis in axes.values():
        scale = file.create_dataset(axis.name, data=np.asarray(axis.values, dtype=np.float64))
        scale.attrs["units"] = axis.units
        scale.make_scale(axis.name)
    for column in columns:
        dataset = file[column.name]
        if row_axis is not None and column.name != "time_s":
            dataset.dims[0].attach_scale(row_axis)
        if column.width is not None:
            if column.axis is None:
                name = f"{column.name}_index"
                scale = file.create_dataset(name, data=np.arange(column.width, dtype=np.int64))
                scale.attrs["units"] = "1"
                scale.make_scale(name)
            else:
                scale = file[column.axis]
            dataset.dims[1].attach_scale(scale)
            dataset.attrs["axis"] = "" if column.axis is None else column.axis


OPEN_TRIES = 20
"""Attempts to open a file a writer is opening: between its open and its switch to SWMR
(a moment per row) HDF5 refuses a SWMR reader ("not already open for SWMR writing")."""


_SEED = np.uint64(0x243F6A8885A308D3)
_MIX = np.uint64(0x9E3779B97F4A7C15)


def row_checks(data: Mapping[str, np.ndarray], names: list[str], first: int) -> np.ndarray:
    """One 64-bit checksum per row of ``data`` (rows ``first``, ``first + 1``, ...): a mix of
    the row's values (their bytes, in the order ``names``) and its index. A row HDF5 reads
    back as zeros or garbage (its bytes lost with a file's cut tail) fails its check.

    >>> a = {"t": np.array([0.0, 0.5])}
    >>> bool(np.all(row_checks(a, ["t"], 0) == row_checks(a, ["t"], 0)))
    True
    >>> bool(row_checks({"t": np.zeros(1)}, ["t"], 1)[0] == 0)
    False
    """
    rows = len(np.asarray(data[names[0]]))
    words = np.hstack([np.ascontiguousarray(np.asarray(data[name]).reshape(rows, -1)).view(np.uint64)
                       for name in names]) if rows else np.zeros((0, 1), np.uint64)
    # Each word is mixed (multiplied by an odd constant, its high bits folded down) with
    # a weight of its place in the row, so that swapped or zeroed values change the sum.
    weights = (np.arange(words.shape[1], dtype=np.uint64) * np.uint64(2) + np.uint64(1)) * _MIX
    mixed = words * weights
    mixed ^= mixed >> np.uint64(29)
    index = np.arange(first, first + rows, dtype=np.uint64)
    return mixed.sum(axis=1, dtype=np.uint64) + (index + np.uint64(1)) * _MIX + _SEED


def _verified(path, data: Mapping[str, np.ndarray], names: list[str], checks: np.ndarray) -> int:
    """How many leading rows of ``data`` match their checksums ``checks``."""
    good = row_checks(data, names, 0) == checks
    return int(good.size if good.all() else np.argmin(good))


def _open_read(path: str | os.PathLike) -> h5py.File:
    # A file cut short is refused before HDF5 sees it: the SWMR open below retries on it for ever.
    check_hdf5(path)
    # swmr=True opens files that are being written and files whose writer was killed.
    for attempt in range(OPEN_TRIES):
        try:
            file = h5py.File(path, "r", libver="latest", swmr=True)
            break
        except OSError as error:
            if "not already open for SWMR writing" not in str(error) or attempt == OPEN_TRIES - 1:
                raise
            time.sleep(0.01)
    if decode_attr(file.attrs.get("format")) != FORMAT:
        file.close()
        raise ValueError(f"{path} is not a {FORMAT} file")
    return file


def _columns_of(path: str | os.PathLike) -> tuple[list[Column], list[Axis]]:
    with _open_read(path) as file:
        return _columns_in(file)


def _columns_in(file: h5py.File) -> tuple[list[Column], list[Axis]]:
    """The columns and axes of an open time series file."""
    names = json.loads(decode_attr(file.attrs["column_order"]))
    columns, axes = [], {}
    for name in names:
        dataset = file[name]
        width = int(dataset.attrs["width"]) or None
        axis = decode_attr(dataset.attrs.get("axis", "")) or None
        if axis is not None and axis not in axes:
            axes[axis] = Axis(axis, decode_attr(file[axis].attrs["units"]), file[axis][()])
        columns.append(Column(name, decode_attr(dataset.attrs["units"]), width, str(dataset.dtype), axis))
    return columns, list(axes.values())


def read_time_series(path: str | os.PathLike) -> TimeSeries:
    """Read the complete rows of a time series file, also while it is being written."""
    with _open_read(path) as file:
        counter = file[ROW_COUNT]
        counter.refresh()
        rows = int(counter[()])
        names = json.loads(decode_attr(file.attrs["column_order"]))
        data, units = {}, {}
        for name in names:
            dataset = file[name]
            # The writer grows a dataset before it counts the row, so after a refresh the
            # dataset is at least `rows` long; rows beyond the count are not trusted.
            dataset.refresh()
            if dataset.shape[0] < rows:
                raise ValueError(f"{path}: column {name!r} has {dataset.shape[0]} rows, row_count says {rows}")
            data[name] = dataset[:rows]
            units[name] = decode_attr(dataset.attrs["units"])
        if ROW_CHECK in file and rows:
            # Files of older cavein versions have no checksums: read as they are.
            file[ROW_CHECK].refresh()
            checks = file[ROW_CHECK][:rows]
            good = _verified(path, data, names, checks) if len(checks) == rows else 0
            if good < rows:
                raise DamagedFile(path, f"row {good} of its {rows} rows does not match its checksum (the file's "
                                        "bytes were changed or lost); 'cavein repair DIR' keeps the rows before it")
        metadata = {key: decode_attr(value) for key, value in file.attrs.items() if key not in _RESERVED_ATTRS}
    return TimeSeries(data=data, units=units, metadata=metadata, rows=rows)


def truncate_time_series(path: str | os.PathLike, rows: int | None = None) -> int:
    """Rewrite ``path`` as a cleanly closed file of its first ``rows`` rows; return the count.

    Use it after a writer was killed inside a row, so that ordinary HDF5 tools open the file
    again (``cavein repair DIR``).
    """
    path = pathlib.Path(path)
    try:
        check_hdf5(path)
    except DamagedFile as damaged:
        if "cut short" not in str(damaged):
            raise
        return _salvage(path, damaged)
    try:
        series = read_time_series(path)
    except DamagedFile as damaged:
        if "checksum" not in str(damaged):
            raise
        return _salvage(path, damaged)
    rows = series.rows if rows is None else rows
    TimeSeriesWriter.resume(path, rows).close()
    return read_time_series(path).rows


def _salvage(path: pathlib.Path, damaged: DamagedFile) -> int:
    """Rewrite a series whose tail was cut off (or whose bytes changed) as its rows that match
    their checksums, up to the first that does not; a file without checksums (an older cavein's)
    or whose HDF5 structure was in the lost part is refused (:class:`DamagedFile`)."""
    _, end = superblock_end(path) or (0, path.stat().st_size)
    padded = path.with_name(f".{path.name}.salvage.partial")
    try:
        # The lost bytes as zeros: HDF5 opens the file at its recorded length, and every row
        # that lay in the lost part fails its checksum.
        shutil.copyfile(path, padded)
        os.truncate(padded, max(end, padded.stat().st_size))
        try:
            # A plain open: SWMR's reader retries for ever on records that fail their checksums.
            with h5py.File(padded, "r", libver="latest") as file:
                names = json.loads(decode_attr(file.attrs["column_order"]))
                if ROW_CHECK not in file:
                    raise DamagedFile(path, f"{str(damaged).split(': ', 1)[1]}; it holds no row checksums (written "
                                            "by an older cavein), so the whole rows cannot be told from the lost ones")
                rows = min(int(file[ROW_COUNT][()]) or file[ROW_CHECK].shape[0],
                           *(file[name].shape[0] for name in [*names, ROW_CHECK]))
                data = {name: file[name][:rows] for name in names}
                good = _verified(path, data, names, file[ROW_CHECK][:rows])
                metadata = {key: decode_attr(value) for key, value in file.attrs.items()
                            if key not in _RESERVED_ATTRS}
                columns, axes = _columns_in(file)
        except (OSError, KeyError, ValueError) as error:
            if isinstance(error, DamagedFile):
                raise
            raise DamagedFile(path, f"{str(damaged).split(': ', 1)[1]}; the lost part held HDF5's own records "
                                    f"({error}): no row can be recovered") from None
        if good == 0:
            raise DamagedFile(path, f"{str(damaged).split(': ', 1)[1]}; no row matches its checksum (the lost "
                                    "part held data of every row): nothing can be recovered")
        # The damaged file is kept beside the repaired one: nothing the run wrote is thrown away.
        shutil.copyfile(path, path.with_name(path.name + ".damaged"))
        _build(path, columns, metadata, {name: values[:good] for name, values in data.items()}, good, axes)
    finally:
        padded.unlink(missing_ok=True)
    return good


def export_csv(h5_path: str | os.PathLike, csv_path: str | os.PathLike) -> list[str]:
    """Write the complete rows as CSV (vector column ``v`` becomes ``v_0 .. v_{k-1}``).

    Returns the header. Floats are written as the shortest text that reads back
    exactly; the CSV file is replaced atomically.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with TimeSeriesWriter.create(folder / "s.h5", [Column("step", "1", dtype="int64"),
    ...                                                Column("flow_m2_s", "m^2/s", width=2)]) as out:
    ...     out.append({"step": 3, "flow_m2_s": [0.25, -1.0]})
    >>> export_csv(folder / "s.h5", folder / "s.csv")
    ['step', 'flow_m2_s_0', 'flow_m2_s_1']
    >>> print((folder / "s.csv").read_text().strip())
    step,flow_m2_s_0,flow_m2_s_1
    3,0.25,-1.0
    """
    series = read_time_series(h5_path)
    header, cells = [], []
    for name, values in series.data.items():
        # repr gives the shortest text that reads back to the same float (nan stays 'nan').
        text = str if np.issubdtype(values.dtype, np.integer) else (lambda x: repr(float(x)))
        if values.ndim == 1:
            header.append(name)
            cells.append((text, values))
        else:
            header += [f"{name}_{k}" for k in range(values.shape[1])]
            cells += [(text, values[:, k]) for k in range(values.shape[1])]
    with atomic_path(csv_path) as tmp:
        with open(tmp, "w", newline="") as stream:
            stream.write(",".join(header) + "\n")
            for i in range(series.rows):
                stream.write(",".join(text(column[i]) for text, column in cells) + "\n")
    return header
