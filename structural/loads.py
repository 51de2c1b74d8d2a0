"""Loads on the ring: the load table of moments and its periodic interpolation.

A table gives, for each moment, at the 12 sector angles 0, 30, ..., 330 deg
from the crown (clockwise):

- the effective earth pressure (kPa, as in the CSV, the strata series and the
  report; the ring converts to Pa inside), as the DEM's contacts give it;
- the pore-water pressure on the extrados (optional column ``water_kPa``;
  absent means zero). The ring carries the total load, effective plus pore
  pressure (Terzaghi): the DEM's contact pressure alone leaves the water out;
- the bedding of the sector (optional column ``bedding``, a factor in [0, 1]
  on the soil springs; 1 = soil present, 0 = soil gone, as over a cave or the
  opening; absent means 1).

Between sectors the pressures are interpolated linearly and periodically; the
bedding is constant over each sector's 30 deg span (a sector marked gone
carries nothing anywhere inside it).

Examples
--------
>>> import numpy as np
>>> state = LoadState(1, pressure_kpa=np.arange(12.0))
>>> [round(float(v), 6) for v in state.pressure_kpa_at([15.0, 345.0])]
[0.5, 5.5]
>>> float(state.pressure_pa[1]), float(state.water_kpa.max()), float(state.bedding.min())
(1000.0, 0.0, 1.0)
>>> gap = LoadState(2, pressure_kpa=np.zeros(12), bedding=np.r_[0.0, np.ones(11)])
>>> gap.bedding_at([0.0, 14.9, 15.0, 345.0]).tolist()
[0.0, 0.0, 1.0, 0.0]
"""
from __future__ import annotations

import contextlib
import csv
from dataclasses import KW_ONLY, dataclass
from pathlib import Path

import numpy as np

from cavein.structural.angles import SECTOR_ANGLES, SECTORS

OPTIONAL_COLUMNS = ("water_kPa", "bedding")


@contextlib.contextmanager
def _csv_errors(path: Path):
    """The csv module's own errors (a stray quote) as a ValueError naming the file."""
    try:
        yield
    except csv.Error as error:
        raise ValueError(f"{path}: not a readable CSV ({error})") from None


def _sector_values(name: str, moment: int, values, default: float) -> np.ndarray:
    v = np.full(SECTORS, default) if values is None else np.asarray(values, dtype=float)
    if v.shape != (SECTORS,):
        raise ValueError(f"load state of moment {moment}: {name} must hold 12 sector values, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"load state of moment {moment}: {name} must be finite")
    return v


@dataclass(frozen=True)
class LoadState:
    """One moment: earth pressure and pore pressure (kPa, positive pushing inward, as in the
    load CSV) and the bedding factor (0 to 1) at the 12 sector angles.

    The pressures are keyword-only and named with their unit (``pressure_kpa``,
    ``water_kpa``); ``pressure_pa`` and ``water_pa`` give them in Pa, as the ring uses them.
    """

    moment: int
    _: KW_ONLY
    pressure_kpa: np.ndarray
    water_kpa: np.ndarray | None = None
    bedding: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "pressure_kpa",
                           _sector_values("pressure_kpa", self.moment, self.pressure_kpa, 0.0))
        water = _sector_values("water_kpa", self.moment, self.water_kpa, 0.0)
        if np.any(water < 0):
            raise ValueError(f"load state of moment {self.moment}: water_kpa (pore pressure) must be >= 0, "
                             f"got {water.tolist()}")
        object.__setattr__(self, "water_kpa", water)
        bedding = _sector_values("bedding", self.moment, self.bedding, 1.0)
        if np.any((bedding < 0) | (bedding > 1)):
            raise ValueError(f"load state of moment {self.moment}: bedding must be in [0, 1] "
                             f"(1 soil present, 0 soil gone), got {bedding.tolist()}")
        object.__setattr__(self, "bedding", bedding)

    @property
    def pressure_pa(self) -> np.ndarray:
        return self.pressure_kpa * 1e3

    @property
    def water_pa(self) -> np.ndarray:
        return self.water_kpa * 1e3

    def pressure_kpa_at(self, angle_deg) -> np.ndarray:
        """Earth pressure (kPa) at ``angle_deg``, interpolated between the sectors."""
        return interpolate(self.pressure_kpa, angle_deg)

    def bedding_at(self, angle_deg) -> np.ndarray:
        return sector_of(self.bedding, angle_deg)


def interpolate(sector_values, angle_deg) -> np.ndarray:
    """Linear periodic interpolation of 12 sector values at ``angle_deg``."""
    v = np.asarray(sector_values, dtype=float)
    a = np.mod(np.asarray(angle_deg, dtype=float), 360.0)
    return np.interp(a, np.append(SECTOR_ANGLES, 360.0), np.append(v, v[0]))


def sector_of(sector_values, angle_deg) -> np.ndarray:
    """Value of the sector whose 30 deg span [c - 15, c + 15) holds ``angle_deg``."""
    k = np.floor(np.mod(np.asarray(angle_deg, dtype=float) + 15.0, 360.0) / 30.0).astype(int) % SECTORS
    return np.asarray(sector_values, dtype=float)[k]


def _cell(path: Path, line: int, row: dict, column: str, kind=float):
    """The number in ``column`` of a CSV row, or a ValueError naming the file, line and column."""
    text = row.get(column)
    try:
        value = kind(text)
    except (TypeError, ValueError):
        what = "a whole number" if kind is int else "a number"
        raise ValueError(f"{path}, line {line}: {column} = {text!r} is not {what}") from None
    if not np.isfinite(value):
        raise ValueError(f"{path}, line {line}: {column} = {text!r} is not a finite number")
    return value


@dataclass(frozen=True)
class LoadTable:
    """Load states in the order they act on the ring."""

    states: tuple[LoadState, ...]

    @classmethod
    def read_csv(cls, path, negative_pressure: bool = False) -> "LoadTable":
        """Read ``moment,angle_deg,pressure_kPa`` rows (12 angles a moment), with the optional
        columns ``water_kPa`` (pore pressure on the extrados) and ``bedding`` (0 to 1).
        A negative ``pressure_kPa`` is refused unless ``negative_pressure`` (the ring config's
        ``[loading] negative_pressure``)."""
        path = Path(path)
        if path.is_dir():
            raise ValueError(f"{path}: is a directory, not a load table (CSV)")
        try:
            with path.open(newline="", encoding="utf-8") as fh:
                # Comment lines dropped; their numbers kept, so that errors name the file's line.
                lines = [(number, row) for number, row in enumerate(fh, 1) if not row.lstrip().startswith("#")]
        except UnicodeDecodeError as error:
            raise ValueError(f"{path}: not a text file (byte {error.start} is not UTF-8 text): a load table is a "
                             "CSV with columns moment,angle_deg,pressure_kPa") from None
        if any("\0" in row for _, row in lines):
            raise ValueError(f"{path}: not a text file (it holds NUL bytes): a load table is a CSV with columns "
                             "moment,angle_deg,pressure_kPa")
        with _csv_errors(path):
            reader = csv.DictReader(row for _, row in lines)
            need = {"moment", "angle_deg", "pressure_kPa"}
            if reader.fieldnames is None or not need <= set(reader.fieldnames):
                raise ValueError(f"{path}: load table needs columns moment,angle_deg,pressure_kPa "
                                 f"(optional: {','.join(OPTIONAL_COLUMNS)}), got {reader.fieldnames}")
            allowed = ("moment", "angle_deg", "pressure_kPa", *OPTIONAL_COLUMNS)
            unknown = [name for name in reader.fieldnames if name not in allowed]
            if unknown:
                # A mis-cased water_kpa would otherwise run the ring without its water.
                alike = {right.lower(): right for right in allowed}
                named = [f"{name!r}" + (f" (did you mean {alike[name.strip().lower()]!r}?)"
                                        if name.strip().lower() in alike else "") for name in unknown]
                raise ValueError(f"{path}: unknown column(s) {', '.join(named)}: the columns are "
                                 f"{','.join(allowed)} (names are case-sensitive)")
            water = "water_kPa" in reader.fieldnames
            bedding = "bedding" in reader.fieldnames
            rows = []
            for r in reader:
                line = lines[reader.line_num - 1][0]
                rows.append((_cell(path, line, r, "moment", int), _cell(path, line, r, "angle_deg"),
                             _cell(path, line, r, "pressure_kPa"),
                             _cell(path, line, r, "water_kPa") if water else 0.0,
                             _cell(path, line, r, "bedding") if bedding else 1.0))
        return cls.from_rows(rows, source=str(path), negative_pressure=negative_pressure)

    @classmethod
    def from_rows(cls, rows, source: str = "load table", negative_pressure: bool = False) -> "LoadTable":
        """Rows of ``(moment, angle_deg, pressure_kPa[, water_kPa[, bedding]])``; a negative
        pressure is refused unless ``negative_pressure``."""
        moments: dict[int, dict[float, tuple]] = {}
        for row in rows:
            m, a, p, *rest = row
            w = rest[0] if len(rest) > 0 else 0.0
            b = rest[1] if len(rest) > 1 else 1.0
            moments.setdefault(m, {})
            key = float(np.mod(a, 360.0))
            if key in moments[m]:
                raise ValueError(f"{source}: moment {m} gives angle_deg {a} twice")
            if not (p >= 0 or negative_pressure):
                # Earth pressure on the extrados pushes: a pull would need soil bonded to the lining.
                raise ValueError(f"{source}: moment {m}, angle_deg {a}: pressure_kPa = {p:g} is out of range: "
                                 "must be >= 0 kPa (earth pressure pushes on the ring; the soil holds no tension; "
                                 "[loading] negative_pressure = true in the ring config allows it, for "
                                 "checks against closed forms)")
            moments[m][key] = (p, w, b)
        if not moments:
            raise ValueError(f"{source}: no load rows")
        states = []
        for m in sorted(moments):
            angles = np.array(sorted(moments[m]))
            if angles.size != SECTORS or not np.allclose(angles, SECTOR_ANGLES):
                raise ValueError(f"{source}: moment {m} must give angle_deg 0, 30, ..., 330 "
                                 f"(12 angles), got {angles.tolist()}")
            p, w, b = np.array([moments[m][a] for a in angles]).T
            try:
                states.append(LoadState(m, pressure_kpa=p, water_kpa=w, bedding=b))
            except ValueError as exc:
                raise ValueError(f"{source}: {exc}") from None
        return cls(tuple(states))
