"""Earth pressure on the ring: the load table of moments and its periodic interpolation.

A table gives, for each moment, the pressure (kPa at the boundary, Pa inside)
at the 12 sector angles 0, 30, ..., 330 deg from the crown (clockwise).
Between sectors the pressure is interpolated linearly and periodically.

Examples
--------
>>> import numpy as np
>>> state = LoadState(1, np.arange(12) * 1000.0)
>>> [round(float(v), 6) for v in state.pressure_at([15.0, 345.0])]
[500.0, 5500.0]
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SECTOR_ANGLES = np.arange(0.0, 360.0, 30.0)


@dataclass(frozen=True)
class LoadState:
    """Pressure (Pa, positive pushing inward) at the 12 sector angles for one moment."""

    moment: int
    pressure: np.ndarray

    def __post_init__(self) -> None:
        p = np.asarray(self.pressure, dtype=float)
        if p.shape != (12,):
            raise ValueError(f"load state of moment {self.moment}: pressure must hold 12 sector values, "
                             f"got shape {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError(f"load state of moment {self.moment}: pressure must be finite")
        object.__setattr__(self, "pressure", p)

    def pressure_at(self, angle_deg) -> np.ndarray:
        a = np.mod(np.asarray(angle_deg, dtype=float), 360.0)
        return np.interp(a, np.append(SECTOR_ANGLES, 360.0), np.append(self.pressure, self.pressure[0]))


@dataclass(frozen=True)
class LoadTable:
    """Load states in the order they act on the ring."""

    states: tuple[LoadState, ...]

    @classmethod
    def read_csv(cls, path) -> "LoadTable":
        """Read ``moment,angle_deg,pressure_kPa`` rows (12 angles a moment)."""
        path = Path(path)
        with path.open(newline="") as fh:
            reader = csv.DictReader(row for row in fh if not row.lstrip().startswith("#"))
            need = {"moment", "angle_deg", "pressure_kPa"}
            if reader.fieldnames is None or not need <= set(reader.fieldnames):
                raise ValueError(f"{path}: load table needs columns moment,angle_deg,pressure_kPa, "
                                 f"got {reader.fieldnames}")
            rows = [(int(r["moment"]), float(r["angle_deg"]), float(r["pressure_kPa"])) for r in reader]
        return cls.from_rows(rows, source=str(path))

    @classmethod
    def from_rows(cls, rows, source: str = "load table") -> "LoadTable":
        moments: dict[int, dict[float, float]] = {}
        for m, a, p in rows:
            moments.setdefault(m, {})
            key = float(np.mod(a, 360.0))
            if key in moments[m]:
                raise ValueError(f"{source}: moment {m} gives angle_deg {a} twice")
            moments[m][key] = p * 1e3
        if not moments:
            raise ValueError(f"{source}: no load rows")
        states = []
        for m in sorted(moments):
            angles = np.array(sorted(moments[m]))
            if angles.size != 12 or not np.allclose(angles, SECTOR_ANGLES):
                raise ValueError(f"{source}: moment {m} must give angle_deg 0, 30, ..., 330 "
                                 f"(12 angles), got {angles.tolist()}")
            states.append(LoadState(m, np.array([moments[m][a] for a in angles])))
        return cls(tuple(states))
