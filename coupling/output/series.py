"""Run time series: one HDF5 row per coupling step, readable while written and after a kill.

Layout of the file: one resizable dataset per column at the root (scalar columns shaped
``(n,)``, vector columns ``(n, k)``), each with a ``units`` attribute; a scalar dataset
``row_count`` holding the number of complete rows; file attributes ``format``,
``format_version``, ``column_order`` (JSON list) and the run metadata.

Robustness: the file is written in HDF5 SWMR mode, in which the library orders its metadata
writes so that the file on disk is consistent at every instant. A row (or a block of rows,
:meth:`TimeSeriesWriter.extend`) is written as: grow every dataset, write the values, flush,
then write ``row_count``, flush. A reader that
trusts ``row_count`` therefore sees only complete rows, whether the writer is still running
or was killed at any moment. Nothing is fsynced per row: a killed process loses nothing
already flushed (the data is in the OS), a crash of the machine may lose the last rows.

A file whose writer was killed still carries HDF5's "open for writing" flag, so tools that
open it normally (``h5dump``, ``h5py.File(path)``) refuse it; open it with ``swmr=True``
(as :func:`read_time_series` does), or rewrite it cleanly with :func:`truncate_time_series`.
"""
from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

import h5py
import numpy as np

from coupling.output.atomic import atomic_path, check_name, decode_attr, encode_metadata

FORMAT = "cavein time series"
FORMAT_VERSION = 1
ROW_COUNT = "row_count"
_RESERVED_ATTRS = ("format", "format_version", "column_order")
_DTYPES = {"float64": np.float64, "int64": np.int64}
# Rows per HDF5 chunk: large enough that growing by one row rarely allocates a chunk,
# small enough that a short run does not carry a big empty tail.
_CHUNK_ROWS = 256


@dataclass(frozen=True)
class Column:
    """One named column of the time series.

    ``width`` is ``None`` for a scalar column (one number per row) or ``k`` for a vector
    column (``k`` numbers per row, e.g. 12 sector pressures). ``dtype`` is ``"float64"`` or
    ``"int64"``.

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

    def __post_init__(self) -> None:
        check_name("column", self.name)
        if self.name == ROW_COUNT:
            raise ValueError(f"column name {ROW_COUNT!r} is reserved for the row counter")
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

    def __init__(self, path: pathlib.Path, columns: list[Column], file: h5py.File, rows: int):
        # Use create() or resume(); this only wraps an already-open SWMR file.
        self.path = path
        self.columns = {column.name: column for column in columns}
        self._file = file
        self._datasets = {name: file[name] for name in self.columns}
        self._row_count = file[ROW_COUNT]
        self.rows = rows

    @classmethod
    def create(cls, path: str | os.PathLike, columns: Iterable[Column],
               metadata: Mapping[str, Any] | None = None) -> "TimeSeriesWriter":
        """Create (or overwrite) ``path`` with the given columns and run metadata."""
        columns = list(columns)
        path = pathlib.Path(path)
        _build(path, columns, dict(metadata or {}), {}, 0)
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
        columns = _columns_of(path)
        data = {name: values[:rows] for name, values in series.data.items()}
        _build(path, columns, {**series.metadata, **(metadata or {})}, data, int(rows))
        return cls._open(path, columns, int(rows))

    @classmethod
    def _open(cls, path: pathlib.Path, columns: list[Column], rows: int) -> "TimeSeriesWriter":
        file = h5py.File(path, "r+", libver="latest")
        file.swmr_mode = True
        return cls(path, columns, file, rows)

    def append(self, values: Mapping[str, Any]) -> None:
        """Add one row holding ``values[name]`` for every column, then flush it to the file."""
        missing = sorted(set(self.columns) - set(values))
        unknown = sorted(set(values) - set(self.columns))
        if missing or unknown:
            raise ValueError(f"row for {self.path.name}: missing columns {missing}, unknown columns {unknown}")
        # Check every value before touching the file, so a bad row leaves no partial row.
        checked = {name: column.row(values[name]) for name, column in self.columns.items()}
        n = self.rows + 1
        for name, dataset in self._datasets.items():
            dataset.resize(n, axis=0)
            dataset[n - 1] = checked[name]
        # Row first, count second, each flushed: a reader trusting row_count never sees a
        # row that is not completely on its way to disk.
        self._file.flush()
        self._row_count[()] = n
        self._file.flush()
        self.rows = n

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
        missing = sorted(set(self.columns) - set(values))
        unknown = sorted(set(values) - set(self.columns))
        if missing or unknown:
            raise ValueError(f"rows for {self.path.name}: missing columns {missing}, unknown columns {unknown}")
        rows = {np.shape(value)[0] if np.ndim(value) else 0 for value in values.values()}
        if len(rows) != 1 or 0 in rows:
            raise ValueError(f"rows for {self.path.name}: every column takes the same number (>= 1) of rows, "
                             f"got {sorted(rows)}")
        m = rows.pop()
        checked = {name: column.block(values[name], m) for name, column in self.columns.items()}
        n = self.rows + m
        for name, dataset in self._datasets.items():
            dataset.resize(n, axis=0)
            dataset[self.rows:n] = checked[name]
        self._file.flush()
        self._row_count[()] = n
        self._file.flush()
        self.rows = n

    def close(self) -> None:
        if self._file.id.valid:
            self._file.close()

    def __enter__(self) -> "TimeSeriesWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _build(path: pathlib.Path, columns: list[Column], metadata: dict[str, Any],
           data: Mapping[str, np.ndarray], rows: int) -> None:
    """Write a complete, closed file (columns, first ``rows`` rows, metadata) atomically."""
    names = [column.name for column in columns]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate column names in {names}")
    if not columns:
        raise ValueError("a time series needs at least one column")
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
            file.create_dataset(ROW_COUNT, data=np.int64(rows))
            file[ROW_COUNT].attrs["units"] = "1"
            file.attrs["format"] = FORMAT
            file.attrs["format_version"] = FORMAT_VERSION
            file.attrs["column_order"] = json.dumps(names)
            for key, value in attrs.items():
                file.attrs[key] = value


def _open_read(path: str | os.PathLike) -> h5py.File:
    # swmr=True opens files that are being written and files whose writer was killed.
    file = h5py.File(path, "r", libver="latest", swmr=True)
    if decode_attr(file.attrs.get("format")) != FORMAT:
        file.close()
        raise ValueError(f"{path} is not a {FORMAT} file")
    return file


def _columns_of(path: str | os.PathLike) -> list[Column]:
    with _open_read(path) as file:
        names = json.loads(decode_attr(file.attrs["column_order"]))
        columns = []
        for name in names:
            dataset = file[name]
            width = int(dataset.attrs["width"]) or None
            columns.append(Column(name, decode_attr(dataset.attrs["units"]), width, str(dataset.dtype)))
        return columns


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
        metadata = {key: decode_attr(value) for key, value in file.attrs.items() if key not in _RESERVED_ATTRS}
    return TimeSeries(data=data, units=units, metadata=metadata, rows=rows)


def truncate_time_series(path: str | os.PathLike, rows: int | None = None) -> int:
    """Rewrite ``path`` as a cleanly closed file of its first ``rows`` rows; return the count.

    Use it after a killed run so that ordinary HDF5 tools open the file again.
    """
    TimeSeriesWriter.resume(path, rows).close()
    return read_time_series(path).rows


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
