"""An ensemble folder (``cavein ensemble``), opened for analysis: :func:`open_ensemble` gives
an :class:`EnsembleRun` with ``ensemble.json`` (``record``), each member's run
(:func:`cavein.open_run`, by seed) and ``to_xarray()``, the members' histories, at-rest loads
and key moments stacked along a ``seed`` dimension.

Units as in the runs: s, kPa, kg/m, m (settlement), mm (convergence, prototype scale).
"""
from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass, field

import numpy as np

from cavein.rundir import _COORD_ATTRS, LAYER, SECTOR, TIME, Run, _optional, open_run
from cavein.coupling.study.ensemble import member_histories, member_name
from cavein.structural.angles import SECTOR_ANGLES

SEED, MOMENT = "seed", "moment"
_UNITS = {"sector_pressure_kpa": "kPa", "crown_pressure_kpa": "kPa", "inrush_mass_kg_per_m": "kg/m",
          "layer_settlement_m": "m"}


@dataclass(frozen=True)
class EnsembleRun:
    """One ensemble folder: ``record`` is ``ensemble.json``; ``runs`` the finished members'
    runs by seed (none for an ``--at-rest`` ensemble)."""

    folder: pathlib.Path
    record: dict = field(repr=False)
    runs: dict[int, Run] = field(repr=False)

    @property
    def seeds(self) -> list[int]:
        return [int(s) for s in self.record["seeds"]]

    def to_xarray(self):
        """The ensemble as an ``xarray.Dataset`` with a ``seed`` dimension.

        ``at_rest_kpa`` and ``geostatic_kpa`` (seed, sector_angle); with member runs also
        ``sector_pressure_kpa`` (seed, time, sector_angle: interval means),
        ``crown_pressure_kpa``, ``inrush_mass_kg_per_m`` (seed, time), ``layer_settlement_m``
        (seed, time, layer) on the members' common rows, and per key moment number
        ``moment_time_s``, ``moment_crown_pressure_kpa``, ``convergence_prototype_mm``
        (seed, moment; NaN where a member did not reach it). ``attrs["criteria"]``: the
        bed's criteria on the mean, as JSON.
        """
        xr = _optional("xarray", "EnsembleRun.to_xarray")
        rest = self.record["at_rest"] or {}
        seeds = self.seeds
        coords = {SEED: (SEED, np.asarray(seeds, dtype=int), {"long_name": "packing seed (strata.particles.seed)"}),
                  SECTOR: (SECTOR, SECTOR_ANGLES.astype(float), _COORD_ATTRS[SECTOR])}
        variables = {}
        members = rest.get("members_kpa", {})
        if members:
            variables["at_rest_kpa"] = ((SEED, SECTOR), np.array([members[str(s)] for s in seeds], dtype=float),
                                        {"units": "kPa", "long_name": "sector load of the bed at rest"})
        geostatic = rest.get("members_geostatic_kpa", {})
        if geostatic:
            variables["geostatic_kpa"] = ((SEED, SECTOR), np.array([geostatic[str(s)] for s in seeds], dtype=float),
                                          {"units": "kPa", "long_name": "geostatic pressure on the sector"})
        runs = [self.runs[s] for s in seeds if s in self.runs]
        if runs and len(runs) == len(seeds):
            histories = member_histories([run.series for run in runs])
            coords[TIME] = (TIME, histories.pop("time_s"), _COORD_ATTRS[TIME])
            for name, values in histories.items():
                dims = (SEED, TIME) if values.ndim == 2 else (SEED, TIME, SECTOR if name.startswith("sector") else LAYER)
                variables[name] = (dims, values, {"units": _UNITS[name]})
            if "layer_settlement_m" in histories:
                coords[LAYER] = (LAYER, np.arange(histories["layer_settlement_m"].shape[2]))
            variables.update(self._moments(seeds))
            numbers = sorted({m["number"] for rows in self.record["moments"]["members"].values() for m in rows})
            coords[MOMENT] = (MOMENT, np.asarray(numbers, dtype=int), {"long_name": "key moment number"})
        return xr.Dataset(variables, coords=coords,
                          attrs={"source": str(self.folder),
                                 "criteria": json.dumps(rest.get("criteria")) if rest else "null"})

    def _moments(self, seeds) -> dict:
        per_member = self.record["moments"]["members"]
        numbers = sorted({m["number"] for rows in per_member.values() for m in rows})
        found = {}
        for name, key, unit in (("moment_time_s", "time_s", "s"), ("moment_crown_pressure_kpa", "crown_pressure_kpa", "kPa"),
                                ("convergence_prototype_mm", "convergence_prototype_mm", "mm")):
            table = np.full((len(seeds), len(numbers)), np.nan)
            for i, seed in enumerate(seeds):
                for m in per_member.get(str(seed), []):
                    if m.get(key) is not None:
                        table[i, numbers.index(m["number"])] = m[key]
            found[name] = ((SEED, MOMENT), table, {"units": unit})
        return found


def open_ensemble(folder) -> EnsembleRun:
    """Open an ensemble folder written by ``cavein ensemble`` (its ``ensemble.json`` and the
    finished members' run folders ``seed-N``).

    Raises FileNotFoundError naming the folder when it holds no ``ensemble.json``.
    """
    folder = pathlib.Path(folder)
    path = folder / "ensemble.json"
    if not path.is_file():
        raise FileNotFoundError(f"{folder}: no ensemble.json here, so not a cavein ensemble folder")
    record = json.loads(path.read_text())
    runs = {int(seed): open_run(folder / member_name(int(seed))) for seed in record.get("seeds", [])
            if (folder / member_name(int(seed)) / "series.h5").is_file() and record.get("history") is not None}
    return EnsembleRun(folder, record, runs)
