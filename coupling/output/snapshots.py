"""Snapshots every K intervals: cell fields and the contact network, one HDF5 file each.

Why one file per snapshot rather than one group per snapshot in a single file: HDF5's SWMR
mode (what keeps a file readable after its writer is killed) cannot create groups or
datasets, and outside SWMR a kill during a write can corrupt the metadata of the whole file,
taking the earlier snapshots with it. A snapshot file is built under a temporary name and
renamed into place, so every ``snapshot_NNNNNN.h5`` in the folder is complete, was cleanly
closed, and opens in any HDF5 tool.

Layout of ``snapshot_NNNNNN.h5``: root attributes ``format``, ``format_version``,
``index``, ``time_s`` and the run metadata; group ``cells`` with one ``(ny, nx)`` float64
dataset per field (attribute ``units``) and the grid geometry (``x0, y0, dx, dy`` in m,
``nx, ny``) as attributes of the group and of each dataset; group ``contacts`` with 1-D
datasets ``i, j`` (atom IDs), ``fn, fs`` (N/m), ``bonded`` (bool), ``xi, yi, xj, yj`` (m).
"""
from __future__ import annotations

import os
import pathlib
import re
from dataclasses import dataclass, fields as dataclass_fields
from typing import Any, Mapping

import h5py
import numpy as np

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.output.atomic import atomic_path, check_name, decode_attr, encode_metadata

FORMAT = "cavein snapshot"
FORMAT_VERSION = 1
CELL_FIELD_UNITS = {"porosity": "1", "conductivity_m_s": "m/s", "head_m": "m", "pore_pressure_pa": "Pa"}
_FILE = re.compile(r"snapshot_(\d+)\.h5\Z")
_GRID_ATTRS = ("x0", "y0", "dx", "dy", "nx", "ny")
_RESERVED_ATTRS = ("format", "format_version", "index", "time_s")


@dataclass(frozen=True)
class ContactNetwork:
    """Contacts between atoms ``i`` and ``j`` (IDs): forces in N/m, contact ends in m.

    ``fn`` and ``fs`` are the normal and shear force magnitudes as the DEM reports them;
    ``(xi, yi)`` and ``(xj, yj)`` are the centres of the two atoms (for force-chain plots).

    Examples
    --------
    >>> net = ContactNetwork(i=[1, 2], j=[2, 3], fn=[5.0, 1.5], fs=[0.0, 0.2], bonded=[True, False],
    ...                      xi=[0, 1], yi=[0, 0], xj=[1, 2], yj=[0, 0])
    >>> len(net), net.i.dtype, net.bonded.tolist()
    (2, dtype('int64'), [True, False])
    """

    i: np.ndarray
    j: np.ndarray
    fn: np.ndarray
    fs: np.ndarray
    bonded: np.ndarray
    xi: np.ndarray
    yi: np.ndarray
    xj: np.ndarray
    yj: np.ndarray

    UNITS = {"i": "1", "j": "1", "fn": "N/m", "fs": "N/m", "bonded": "1",
             "xi": "m", "yi": "m", "xj": "m", "yj": "m"}

    def __post_init__(self) -> None:
        length = None
        for item in dataclass_fields(self):
            raw = np.asarray(getattr(self, item.name))
            if raw.ndim != 1:
                raise ValueError(f"contact array {item.name!r} must be 1-D, got shape {raw.shape}")
            if item.name in ("i", "j") and raw.size and not np.all(np.equal(np.mod(raw, 1), 0)):
                raise ValueError(f"contact array {item.name!r} must hold integer atom IDs")
            dtype = {"i": np.int64, "j": np.int64, "bonded": bool}.get(item.name, np.float64)
            object.__setattr__(self, item.name, raw.astype(dtype))
            if length is not None and raw.size != length:
                raise ValueError(f"contact array {item.name!r} has {raw.size} entries, 'i' has {length}")
            length = raw.size

    @classmethod
    def empty(cls) -> "ContactNetwork":
        return cls(**{item.name: np.zeros(0) for item in dataclass_fields(cls)})

    def __len__(self) -> int:
        return int(self.i.size)


@dataclass(frozen=True)
class Snapshot:
    """One snapshot as read back by :func:`read_snapshot`."""

    index: int
    time_s: float
    grid: CellGrid
    fields: dict[str, np.ndarray]
    units: dict[str, str]
    contacts: ContactNetwork
    metadata: dict[str, Any]


@dataclass
class SnapshotWriter:
    """Writes ``snapshot_NNNNNN.h5`` files into ``directory``; each is complete once it exists.

    ``field_units`` names the cell fields every snapshot must hold and their units.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> grid = CellGrid(x0=0.0, y0=0.0, dx=0.1, dy=0.1, nx=3, ny=2)
    >>> out = SnapshotWriter(pathlib.Path(tempfile.mkdtemp()), grid, metadata={"run": "demo"})
    >>> cells = {name: np.zeros(grid.shape) for name in CELL_FIELD_UNITS}
    >>> path = out.write(4, 12.5, cells, ContactNetwork.empty())
    >>> path.name, read_snapshot(path).time_s, [i for i, _ in list_snapshots(out.directory)]
    ('snapshot_000004.h5', 12.5, [4])
    """

    directory: pathlib.Path
    grid: CellGrid
    field_units: Mapping[str, str] | None = None
    metadata: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        self.directory = pathlib.Path(self.directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.field_units = dict(CELL_FIELD_UNITS if self.field_units is None else self.field_units)
        for name in self.field_units:
            check_name("field", name)
        self._attrs = {key: encode_metadata(key, value, _RESERVED_ATTRS)
                       for key, value in (self.metadata or {}).items()}

    def path_of(self, index: int) -> pathlib.Path:
        return self.directory / f"snapshot_{int(index):06d}.h5"

    def write(self, index: int, time_s: float, fields: Mapping[str, np.ndarray],
              contacts: ContactNetwork) -> pathlib.Path:
        """Write snapshot ``index`` at ``time_s``; returns its path (replaced atomically)."""
        if int(index) != index or index < 0:
            raise ValueError(f"snapshot index must be an integer >= 0, got {index}")
        missing = sorted(set(self.field_units) - set(fields))
        unknown = sorted(set(fields) - set(self.field_units))
        if missing or unknown:
            raise ValueError(f"snapshot {index}: missing fields {missing}, unknown fields {unknown}")
        cells = {name: self.grid.require_shape(name, fields[name]) for name in self.field_units}
        if not isinstance(contacts, ContactNetwork):
            contacts = ContactNetwork(**contacts)
        path = self.path_of(index)
        geometry = {name: getattr(self.grid, name) for name in _GRID_ATTRS}
        with atomic_path(path) as tmp:
            with h5py.File(tmp, "w") as file:
                file.attrs.update({"format": FORMAT, "format_version": FORMAT_VERSION,
                                   "index": int(index), "time_s": float(time_s), **self._attrs})
                group = file.create_group("cells")
                group.attrs.update(geometry)
                for name, values in cells.items():
                    dataset = group.create_dataset(name, data=values)
                    dataset.attrs.update({"units": self.field_units[name], **geometry})
                group = file.create_group("contacts")
                for item in dataclass_fields(ContactNetwork):
                    dataset = group.create_dataset(item.name, data=getattr(contacts, item.name))
                    dataset.attrs["units"] = ContactNetwork.UNITS[item.name]
        return path

    def discard_after(self, index: int) -> list[pathlib.Path]:
        """Delete snapshots with an index above ``index`` and leftover temporary files (for resume)."""
        removed = [path for i, path in list_snapshots(self.directory) if i > index]
        removed += sorted(self.directory.glob(".snapshot_*.h5.*.partial"))
        for path in removed:
            path.unlink(missing_ok=True)
        return removed


def list_snapshots(directory: str | os.PathLike) -> list[tuple[int, pathlib.Path]]:
    """``(index, path)`` of the snapshot files in ``directory``, by index."""
    found = []
    for path in pathlib.Path(directory).iterdir():
        match = _FILE.match(path.name)
        if match:
            found.append((int(match.group(1)), path))
    return sorted(found)


def read_snapshot(path: str | os.PathLike) -> Snapshot:
    """Read one snapshot file back."""
    with h5py.File(path, "r") as file:
        if decode_attr(file.attrs.get("format")) != FORMAT:
            raise ValueError(f"{path} is not a {FORMAT} file")
        group = file["cells"]
        grid = CellGrid(**{name: decode_attr(group.attrs[name]) for name in _GRID_ATTRS})
        fields = {name: dataset[...] for name, dataset in group.items()}
        units = {name: decode_attr(dataset.attrs["units"]) for name, dataset in group.items()}
        contacts = ContactNetwork(**{name: dataset[...] for name, dataset in file["contacts"].items()})
        metadata = {key: decode_attr(value) for key, value in file.attrs.items()
                    if key not in _RESERVED_ATTRS}
        return Snapshot(index=int(file.attrs["index"]), time_s=float(file.attrs["time_s"]), grid=grid,
                        fields=fields, units=units, contacts=contacts, metadata=metadata)
