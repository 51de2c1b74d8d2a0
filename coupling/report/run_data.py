"""What the report reads from a leakage run's folder, and which record is nearest a moment.

The folder is the one :mod:`cavein.coupling.leakage.outputs` describes: ``series.h5`` (one row per
coupling interval, the run's config in its metadata), ``snapshots/snapshot_NNNNNN.h5``
(cell fields and contact network) and ``dumps/atoms.<step>.dump`` (the disks, written by
``lammps_inputs/strata_leak.in`` at the same intervals as the snapshots). A dump holds a
step count, not a time: its time is the step times the run's timestep (from its config).

Units: SI (m, s, kPa as in the series).
"""
from __future__ import annotations

import functools
import json
import pathlib
import re
from dataclasses import dataclass

import h5py
import numpy as np

from cavein.coupling.config import strata as parts
from cavein.coupling.config.run import CouplingSettings, RunConfig
from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.output.series import TimeSeries, read_time_series
from cavein.coupling.output.snapshots import Snapshot, list_snapshots, read_snapshot

_DUMP = re.compile(r"atoms\.(\d+)\.dump\Z")


@dataclass(frozen=True)
class DiskFrame:
    """The disks of one dump: IDs sorted, centres and radii (m), at ``time_s``."""

    step: int
    time_s: float
    ids: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray


@dataclass(frozen=True)
class RunData:
    """A run folder opened for the report: its series, config and record times."""

    folder: pathlib.Path
    series: TimeSeries
    strata: StrataConfig
    snapshot_every: int
    layer_heights_m: tuple[float, ...]
    seconds_per_step: float
    snapshots: tuple[tuple[float, pathlib.Path], ...]
    dumps: tuple[tuple[float, pathlib.Path], ...]
    bed: dict | None = None
    """The bed at rest as the run recorded it (porosity, surface_m, sector_pressure_kpa), if it did."""

    @property
    def time_s(self) -> np.ndarray:
        return self.series["time_s"]

    @property
    def sector_kpa(self) -> np.ndarray:
        return self.series["sector_pressure_kpa"]

    def nearest_snapshot(self, time_s: float) -> Snapshot:
        return read_snapshot(_nearest(self.snapshots, time_s, "snapshot", self.folder / "snapshots"))

    def nearest_dump(self, time_s: float) -> DiskFrame:
        return _cached_dump(_nearest(self.dumps, time_s, "dump", self.folder / "dumps"), self.seconds_per_step)

    def first_dump(self) -> DiskFrame:
        if not self.dumps:
            raise FileNotFoundError(f"no dump files in {self.folder / 'dumps'}")
        return _cached_dump(self.dumps[0][1], self.seconds_per_step)

    @classmethod
    def open(cls, folder) -> "RunData":
        """Open ``folder``; a missing series or config is a clear error naming the file."""
        folder = pathlib.Path(folder)
        path = folder / "series.h5"
        if not path.is_file():
            raise FileNotFoundError(f"run folder {folder}: no series.h5 (not a leakage run's output?)")
        series = read_time_series(path)
        if series.rows == 0:
            raise ValueError(f"{path} holds no rows: the run finished no coupling interval")
        config = json.loads(series.metadata["config"])
        strata = strata_config_from_dict(config["strata"])
        seconds_per_step = _timestep(config)
        snapshots = tuple((read_snapshot_time(p), p) for _, p in list_snapshots(folder / "snapshots")) \
            if (folder / "snapshots").is_dir() else ()
        dumps = tuple(sorted((step * seconds_per_step, p) for step, p in _dump_files(folder / "dumps")))
        return cls(folder=folder, series=series, strata=strata,
                   snapshot_every=int(config["coupling"]["snapshot_every"]),
                   layer_heights_m=tuple(json.loads(series.metadata.get("layer_heights_m", "[]"))),
                   seconds_per_step=seconds_per_step, snapshots=snapshots, dumps=dumps,
                   bed=json.loads(series.metadata["bed"]) if "bed" in series.metadata else None)


def strata_config_from_dict(table: dict) -> StrataConfig:
    """The :class:`StrataConfig` of its ``asdict`` form (as stored in the series metadata)."""
    kinds = {"domain": parts.Domain, "tunnel": parts.Tunnel, "opening": parts.Opening,
             "particles": parts.Particles, "contacts": parts.Contacts, "bonds": parts.Bonds}
    return StrataConfig(**{name: kind(**table[name]) for name, kind in kinds.items()})


def _timestep(config: dict) -> float:
    run = RunConfig(strata=strata_config_from_dict(config["strata"]), coupling=CouplingSettings(**config["coupling"]))
    return run.timestep


def read_snapshot_time(path: pathlib.Path) -> float:
    with h5py.File(path, "r") as file:
        return float(file.attrs["time_s"])


def _dump_files(folder: pathlib.Path) -> list[tuple[int, pathlib.Path]]:
    if not folder.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in folder.iterdir() if (m := _DUMP.match(p.name))]
    return sorted(found)


def _nearest(records, time_s: float, what: str, where: pathlib.Path) -> pathlib.Path:
    if not records:
        raise FileNotFoundError(f"no {what} files in {where}")
    times = np.array([t for t, _ in records])
    return records[int(np.argmin(np.abs(times - time_s)))][1]


def _cached_dump(path: pathlib.Path, seconds_per_step: float) -> DiskFrame:
    # Several figures show the same dumps; the file's size and time tell a rewritten one.
    stat = path.stat()
    return _read_dump_once(str(path), stat.st_mtime_ns, stat.st_size, seconds_per_step)


@functools.lru_cache(maxsize=8)
def _read_dump_once(path: str, mtime_ns: int, size: int, seconds_per_step: float) -> DiskFrame:
    return read_dump(path, seconds_per_step)


def read_dump(path, seconds_per_step: float = 0.0) -> DiskFrame:
    """Read one ``atoms.<step>.dump`` (LAMMPS text dump with columns id, x, y, radius, ...).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "atoms.40.dump"
    >>> _ = path.write_text("ITEM: TIMESTEP\\n40\\nITEM: NUMBER OF ATOMS\\n2\\nITEM: BOX BOUNDS ff ff pp\\n"
    ...                     "0 1\\n0 1\\n-0.5 0.5\\nITEM: ATOMS id type x y z radius\\n"
    ...                     "7 1 0.5 0.25 0 0.01\\n3 1 0.1 0.2 0 0.02\\n")
    >>> frame = read_dump(path, seconds_per_step=1e-3)
    >>> frame.step, frame.time_s, frame.ids.tolist(), frame.radius.tolist()
    (40, 0.04, [3, 7], [0.02, 0.01])
    """
    path = pathlib.Path(path)
    with open(path) as stream:
        header = [next(stream) for _ in range(9)]
        if not header[0].startswith("ITEM: TIMESTEP") or not header[8].startswith("ITEM: ATOMS"):
            raise ValueError(f"{path} is not a LAMMPS text dump")
        columns = header[8].split()[2:]
        missing = {"id", "x", "y", "radius"} - set(columns)
        if missing:
            raise ValueError(f"{path}: dump lacks columns {sorted(missing)}")
        table = np.loadtxt(stream, ndmin=2)
    step = int(header[1])
    if table.size == 0:
        table = np.zeros((0, len(columns)))
    col = {name: k for k, name in enumerate(columns)}
    order = np.argsort(table[:, col["id"]], kind="stable")
    table = table[order]
    return DiskFrame(step=step, time_s=step * seconds_per_step, ids=table[:, col["id"]].astype(np.int64),
                     x=table[:, col["x"]], y=table[:, col["y"]], radius=table[:, col["radius"]])
