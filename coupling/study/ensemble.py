"""``cavein ensemble CONFIG --seeds 1-5 --out DIR``: one study per packing seed, and the
statistics over them.

One bed of coarse disks gives sector loads whose scatter is its packing's (a 30 deg sector of
the model test scatters by about 110 %), so a load a reader can trust is a statistic over
packings. The members are the cases of a sweep (:mod:`cavein.coupling.study.sweep`) that differ only
in ``strata.particles.seed``: they run one after another into ``DIR/seed-<n>/`` on the given
ranks, share the bed cache ``DIR/beds`` (one bed per seed), are skipped when finished, and a
member that fails is recorded in ``DIR/sweep.json`` while the others go on. Then, on rank 0,
``DIR/ensemble.json`` (:func:`collect`), the figures and ``DIR/ensemble.md``, its tables
(:mod:`cavein.coupling.report.ensemble_figures`)::

    at_rest        per sector mean, std, standard error and n of the bed's loads, the
                   geostatic pressure (each bed's own K, measured in its free field; the
                   mean over Jaky's K0 beside it), and the bed's criteria on the mean
                   (:func:`cavein.coupling.study.ensemble_stats.bed_criteria`)
    history        time, and per quantity (sector loads, crown load, inrush, the layers'
                   settlement) the median and the 10 % and 90 % points over the members
    moments        each member's key moments, and per moment number the spread of its time,
                   crown load and the ring's convergence; the impacts' sizes likewise
    ring           each member's collapse moment and hinges, and the ring on the members'
                   mean loads at each moment (convergence, hinges, collapse moment)

``--at-rest`` builds only each seed's bed at rest (minutes, not a study each) and writes the
``at_rest`` part. :func:`cavein.open_ensemble` opens ``DIR`` as xarray with a ``seed`` dimension.
"""
from __future__ import annotations

import json
import pathlib
import sys
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.study import StudyConfig, study_config_from_toml
from cavein.coupling.leakage.moments import crown_pressure_kpa
from cavein.coupling.output.atomic import atomic_path, write_json_atomic
from cavein.coupling.output.series import read_time_series
from cavein.coupling.report.at_rest import at_rest_reference
from cavein.coupling.report.run_data import RunData
from cavein.coupling.strata.geostatic import geostatic_pressure_kpa
from cavein.coupling.study.bed_ensemble import bed_member
from cavein.coupling.study.ensemble_stats import at_rest_statistics, bands, bed_criteria, spread
from cavein.coupling.study.run import load_history
from cavein.coupling.study.sweep import Sweep, SweepCase, overridden, run_sweep
from cavein.structural.angles import SECTOR_ANGLES
from cavein.structural.loads import LoadTable
from cavein.structural.sequence import analyse
from cavein.structural.tomlio import read_toml_file

FORMAT, FORMAT_VERSION = "cavein ensemble", 1
SEED_KEY = "strata.particles.seed"


def member_name(seed: int) -> str:
    """The folder of seed ``seed``'s member in the ensemble's folder."""
    return f"seed-{seed}"


@dataclass(frozen=True)
class Ensemble:
    """A study config and the packing seeds to run it at; ``sweep`` holds one case per seed."""

    source: pathlib.Path
    seeds: tuple[int, ...]
    base: StudyConfig
    sweep: Sweep


def load_ensemble(path: pathlib.Path, seeds: tuple[int, ...]) -> Ensemble:
    """Read the study config ``path`` and check it at every seed before any run starts."""
    path = pathlib.Path(path)
    document = read_toml_file(path, "study config")
    base = study_config_from_toml(document, base=path.parent)
    cases = []
    for seed in seeds:
        overrides = {SEED_KEY: int(seed)}
        config = study_config_from_toml(overridden(document, overrides), base=path.parent)
        cases.append(SweepCase(member_name(seed), overrides, config))
    return Ensemble(path, tuple(int(s) for s in seeds), base, Sweep(path, tuple(cases)))


def run_ensemble(ensemble: Ensemble, out: pathlib.Path, *, cache: pathlib.Path | None = None, comm=None,
                 progress: bool = True, at_rest_only: bool = False) -> dict | None:
    """Run the members (collective under MPI) and write ``out/ensemble.json`` and the
    figures; rank 0 returns the record, the other ranks None."""
    out = pathlib.Path(out)
    rank = 0 if comm is None else comm.rank
    cache = cache or out / "beds"
    if at_rest_only:
        members, failed = [], []
        for seed in ensemble.seeds:
            try:
                members.append(bed_member(ensemble.base, seed, cache, comm=comm))
            except ValueError as error:
                failed.append({"seed": seed, "error": f"{type(error).__name__}: {error}"})
                if rank == 0:
                    print(f"ensemble: seed {seed} failed: {error}; going on", file=sys.stderr)
            else:
                if rank == 0 and progress:
                    print(f"ensemble: seed {seed}: bed at rest ({members[-1].build_s:.0f} s)")
        if rank != 0:
            return None
        record = at_rest_record(ensemble, [m.seed for m in members], np.array([m.loads_kpa for m in members]),
                                np.array([m.geostatic_kpa for m in members]), failed,
                                jaky=np.array([m.jaky_geostatic_kpa for m in members]),
                                lateral_ratios=[m.bed.lateral_stress_ratio for m in members])
        record["members"] = [m.to_dict() for m in members]
    else:
        run_sweep(ensemble.sweep, out, cache=cache, comm=comm, progress=progress)
        if rank != 0:
            return None
        record = collect(ensemble, out)
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "ensemble.json", record)
    # Written before the figures too, so that a failed drawing leaves the numbers.
    from cavein.coupling.report.ensemble_figures import ensemble_figures, ensemble_tables  # matplotlib, rank 0 only
    record["figures"] = [str(p.name) for p in ensemble_figures(record, out / "figures")]
    write_json_atomic(out / "ensemble.json", record)
    with atomic_path(out / "ensemble.md") as partial:
        partial.write_text(ensemble_tables(record))
    return record


def _header(ensemble: Ensemble, failed: list[dict]) -> dict:
    return {"format": FORMAT, "format_version": FORMAT_VERSION, "source": str(ensemble.source),
            "seed_key": SEED_KEY, "seeds_asked": list(ensemble.seeds), "failed": failed}


def at_rest_record(ensemble: Ensemble, seeds: list[int], loads: np.ndarray, geostatic: np.ndarray,
                   failed: list[dict], jaky: np.ndarray | None = None, lateral_ratios=None) -> dict:
    """The ``at_rest`` part (and the header) of ``ensemble.json`` from the members' loads and
    geostatic pressures (kPa; with each bed's own K), and, when given, the geostatic pressures
    with Jaky's K0 (``jaky``) and each bed's K (``lateral_ratios``)."""
    record = _header(ensemble, failed)
    record["seeds"] = list(seeds)
    if not seeds:
        record["at_rest"] = None
        return record
    stats = at_rest_statistics(loads, geostatic)
    record["at_rest"] = {**stats.to_dict(), "criteria": bed_criteria(stats),
                         "friction_angle_deg": ensemble.base.report.friction_angle_deg,
                         "members_kpa": {str(s): [float(v) for v in row] for s, row in zip(seeds, loads)},
                         "members_geostatic_kpa": {str(s): [float(v) for v in row] for s, row in zip(seeds, geostatic)}}
    if lateral_ratios is not None:
        ratios = [None if k is None else float(k) for k in lateral_ratios]
        record["at_rest"]["members_lateral_stress_ratio"] = dict(zip(map(str, seeds), ratios))
    if jaky is not None:
        record["at_rest"]["mean_over_jaky_geostatic"] = _floats_of(stats.mean / np.asarray(jaky, dtype=float).mean(axis=0))
    return record


def _floats_of(values) -> list[float]:
    return [float(v) for v in values]


def _member_states(out: pathlib.Path, ensemble: Ensemble) -> tuple[list[int], list[dict]]:
    """The seeds whose member finished (``summary.json`` written) and those recorded as failed."""
    record = json.loads((out / "sweep.json").read_text()) if (out / "sweep.json").is_file() else {}
    failed = {row["name"]: row for row in record.get("failed", [])}
    done, bad = [], []
    for seed in ensemble.seeds:
        name = member_name(seed)
        if name in failed:
            bad.append({"seed": seed, "error": failed[name]["error"]})
        elif (out / name / "summary.json").is_file():
            done.append(seed)
    return done, bad


def collect(ensemble: Ensemble, out: pathlib.Path) -> dict:
    """``ensemble.json`` from the finished members' folders in ``out`` (rank 0's work)."""
    out = pathlib.Path(out)
    seeds, failed = _member_states(out, ensemble)
    friction = ensemble.base.report.friction_angle_deg
    loads, geostatic, jaky, ratios, runs = [], [], [], [], []
    for seed in seeds:
        folder = out / member_name(seed)
        run = RunData.open(folder)
        at_rest, reference, numbers = at_rest_reference(run, friction)
        loads.append(at_rest)
        geostatic.append(reference)
        jaky.append(geostatic_pressure_kpa(run.strata.tunnel_geometry, numbers["surface"], numbers["unit_weight"],
                                           numbers["k0"]))
        ratios.append(numbers["k"] if numbers["k_source"] == "free field" else None)
        runs.append((read_time_series(folder / "series.h5"), json.loads((folder / "summary.json").read_text())))
    record = at_rest_record(ensemble, seeds, np.array(loads), np.array(geostatic), failed,
                            jaky=np.array(jaky) if seeds else None, lateral_ratios=ratios)
    if not seeds:
        record.update(history=None, moments=None, ring=None)
        return record
    record["history"] = history_bands([series for series, _ in runs])
    record["moments"] = moment_spread(seeds, [summary for _, summary in runs])
    record["ring"] = ring_record(ensemble.base, seeds, [summary for _, summary in runs],
                                 [out / member_name(seed) / "ring" / "loads.csv" for seed in seeds])
    return record


def member_histories(series_list) -> dict[str, np.ndarray]:
    """The members' histories on their common rows (members x rows [x sectors or layers]):
    ``time_s``, ``sector_pressure_kpa`` (interval means), ``crown_pressure_kpa``,
    ``inrush_mass_kg_per_m``, ``layer_settlement_m``. The members share the coupling
    interval; a member that stopped early shortens the common record to its rows."""
    rows = min(s.rows for s in series_list)
    time = np.asarray(series_list[0]["time_s"], dtype=float)[:rows]
    for s in series_list[1:]:
        if not np.allclose(np.asarray(s["time_s"], dtype=float)[:rows], time, rtol=1e-9, atol=1e-12):
            raise ValueError("ensemble members do not share their record times (coupling.interval_s differs?)")
    sectors = np.array([load_history(s)["mean"][:rows] for s in series_list])
    found = {"time_s": time, "sector_pressure_kpa": sectors,
             "crown_pressure_kpa": np.array([crown_pressure_kpa(m) for m in sectors]),
             "inrush_mass_kg_per_m": np.array([np.asarray(s["inrush_mass_kg_per_m"], dtype=float)[:rows]
                                               for s in series_list])}
    if all("layer_settlement_m" in s.data for s in series_list):
        layers = min(np.asarray(s["layer_settlement_m"]).shape[1] for s in series_list)
        found["layer_settlement_m"] = np.array([np.asarray(s["layer_settlement_m"], dtype=float)[:rows, :layers]
                                                for s in series_list])
    return found


def history_bands(series_list) -> dict:
    """The ``history`` part: the median and the 10-90 % band of each history over the members."""
    histories = member_histories(series_list)
    result = {"time_s": histories["time_s"].tolist(), "members": len(series_list)}
    for name, values in histories.items():
        if name != "time_s":
            result[name] = {k: np.where(np.isfinite(v), v, np.nan).tolist() for k, v in bands(values).items()}
    return result


def _moment_rows(summary: dict) -> list[dict]:
    return summary.get("key_moments", [])


def moment_spread(seeds: list[int], summaries: list[dict]) -> dict:
    """Each member's key moments and, per moment number, the spread over the members that
    reached it of its time (s), crown load (kPa) and prototype convergence (mm); the impacts'
    sizes (kPa) per impact, first, second, ..."""
    per_member = {str(seed): [{k: m.get(k) for k in ("number", "kind", "time_s", "crown_pressure_kpa",
                                                     "convergence_prototype_mm", "hinges_deg", "ring_collapsed")}
                              for m in _moment_rows(summary)] for seed, summary in zip(seeds, summaries)}
    numbers = sorted({m["number"] for rows in per_member.values() for m in rows})
    by_number = []
    for number in numbers:
        found = [m for rows in per_member.values() for m in rows if m["number"] == number]
        by_number.append({"number": number, "kinds": sorted({m["kind"] for m in found}),
                          "time_s": spread([m["time_s"] for m in found]),
                          "crown_pressure_kpa": spread([m["crown_pressure_kpa"] for m in found]),
                          "convergence_prototype_mm": spread([m["convergence_prototype_mm"] for m in found])})
    impacts = [summary.get("impacts_kpa", []) for summary in summaries]
    most = max((len(i) for i in impacts), default=0)
    return {"members": per_member, "by_number": by_number,
            "impacts_kpa": [spread([i[k] for i in impacts if len(i) > k]) for k in range(most)]}


def mean_loads(tables: list[LoadTable], number: int) -> list[tuple]:
    """The rows (moment, angle, pressure, water, bedding) of the members' mean load state at
    moment ``number``."""
    states = [next(s for s in t.states if s.moment == number) for t in tables]
    pressure = np.mean([s.pressure_kpa for s in states], axis=0)
    water = np.mean([s.water_kpa if s.water_kpa is not None else np.zeros(12) for s in states], axis=0)
    bedding = np.mean([s.bedding if s.bedding is not None else np.ones(12) for s in states], axis=0)
    return [(number, float(a), float(p), float(w), float(b)) for a, p, w, b in
            zip(SECTOR_ANGLES, pressure, water, bedding)]


def ring_record(base: StudyConfig, seeds: list[int], summaries: list[dict], loads_files: list[pathlib.Path]) -> dict:
    """The ``ring`` part: each member's collapse moment and hinges, and the ring on the
    members' mean loads at each moment every member reached with the same kind."""
    members = {}
    for seed, summary in zip(seeds, summaries):
        ring = summary.get("ring") or {}
        members[str(seed)] = {"collapse_moment": ring.get("collapse_moment"),
                              "hinges_in_order": ring.get("hinges_in_order", [])}
    collapse = [m["collapse_moment"] for m in members.values()]
    present = [path.is_file() for path in loads_files]
    result = {"members": members,
              "collapse_moment": {"members_collapsed": sum(c is not None for c in collapse),
                                  **spread([c for c in collapse if c is not None])},
              "mean_loads": None}
    if not all(present):
        result["note"] = "a member has no ring/loads.csv (no key moment): no ring on the mean loads"
        return result
    tables = [LoadTable.read_csv(path, negative_pressure=base.ring.loading.negative_pressure) for path in loads_files]
    kinds = [{m["number"]: m["kind"] for m in _moment_rows(summary)} for summary in summaries]
    common = sorted(set.intersection(*(set(k) for k in kinds)))
    shared = [n for n in common if len({k[n] for k in kinds}) == 1]
    # The ring runs the moments in order on one ring: stop at the first that differs in kind.
    numbers = [n for k, n in enumerate(shared) if n == k + 1]
    if not numbers:
        result["note"] = "the members share no first moment of the same kind"
        return result
    rows = [row for n in numbers for row in mean_loads(tables, n)]
    ring = analyse(base.ring, LoadTable.from_rows(rows, source="mean of the ensemble members' key-moment loads"))
    records = ring.to_dict()["moments"]
    result["mean_loads"] = {"moments": numbers, "kinds": [kinds[0][n] for n in numbers],
                            "collapse_moment": ring.collapse_moment,
                            "convergence_prototype_mm": [r["convergence_prototype_mm"] for r in records],
                            "hinges_deg": [r["hinges"] for r in records],
                            "collapsed": [r["collapsed"] for r in records]}
    return result
