"""What closing ``series.h5`` between rows costs: the time of one row of the leakage run's
columns appended by :class:`cavein.coupling.output.series.TimeSeriesWriter` (opened in SWMR mode,
written, flushed, closed), against the same row written to a file held open in SWMR mode
(how the writer worked before). Usage: ``python bench/bench_series.py [--rows N] [--out F]``.
"""
from __future__ import annotations

import argparse
import pathlib
import statistics
import tempfile
import time

import h5py
import numpy as np

from bench_json import emit
from cavein.coupling.leakage.outputs import LAYER_AXIS, SECTOR_AXIS, series_columns
from cavein.coupling.output.series import ROW_COUNT, Axis, TimeSeriesWriter
from cavein.structural.angles import SECTOR_ANGLES


def _row(columns, k: int) -> dict:
    return {c.name: (k if c.width is None else np.full(c.width, float(k))) for c in columns}


def measure(rows: int, folder: pathlib.Path) -> dict:
    columns = series_columns(5)
    axes = [Axis(SECTOR_AXIS, "deg", SECTOR_ANGLES), Axis(LAYER_AXIS, "m", [0.1, 0.2, 0.3, 0.4, 0.5])]
    closing = []
    with TimeSeriesWriter.create(folder / "closing.h5", columns, {}, axes) as out:
        for k in range(rows):
            start = time.perf_counter()
            out.append(_row(columns, k))
            closing.append(time.perf_counter() - start)
    TimeSeriesWriter.create(folder / "held.h5", columns, {}, axes).close()
    held = []
    with h5py.File(folder / "held.h5", "r+", libver="latest") as file:
        file.swmr_mode = True
        for k in range(rows):
            start = time.perf_counter()
            values = _row(columns, k)
            for c in columns:
                file[c.name].resize(k + 1, axis=0)
                file[c.name][k] = values[c.name]
            file.flush()
            file[ROW_COUNT][()] = k + 1
            file.flush()
            held.append(time.perf_counter() - start)
    return {"rows": rows, "columns": len(columns),
            "closing_ms_per_row_median": 1e3 * statistics.median(closing),
            "held_open_ms_per_row_median": 1e3 * statistics.median(held),
            "closing_ms_per_row_p90": 1e3 * float(np.percentile(closing, 90)),
            "file_bytes": (folder / "closing.h5").stat().st_size}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=500)
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        emit(measure(args.rows, pathlib.Path(folder)), args.out)


if __name__ == "__main__":
    main()
