"""``cavein run``: the paper's whole study, from the bed to the report, in one run directory.

Data flows one way: config -> strata (the coupled leakage run, every rank) -> loads (key
moments in the sector history) -> ring (scikit-fem, rank 0) -> report (rank 0)::

    DIR/series.h5, snapshots/, dumps/, vtk/   the leakage run (cavein.coupling.leakage.run)
    DIR/ring/loads.csv, ring/ring.json         the sector loads at the key moments, the ring
    DIR/ring/nodes.csv                         the ring's nodes at each analysed moment
    DIR/ring/history.json                      the ring through the whole history (optional:
                                               every load sample, or the interval means)
    DIR/figures/fig08_*.png|svg ... fig16_*    one figure per figure of the paper
    DIR/summary.json, DIR/report.md            the numbers, and a page that shows them

The post-processing reads only the files of the run directory, so :func:`postprocess` can be
rerun on a finished (or killed) run with other moment settings.
"""
from __future__ import annotations

import csv
import pathlib
import time
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.study import StudyConfig
from cavein.coupling.leakage.moments import IMPACT, KeyMoment, crown_pressure_kpa, detect_key_moments
from cavein.coupling.leakage.run import run_leakage
from cavein.coupling.output.atomic import atomic_path
from cavein.coupling.output.series import TimeSeries, read_time_series
from cavein.coupling.report import make_animation, make_figures
from cavein.coupling.report.page import write_report_page
from cavein.coupling.study.history_loads import history_loads
from cavein.coupling.study.summary import build_summary, write_summary
from cavein.structural.angles import SECTOR_ANGLES
from cavein.structural.history import run_history
from cavein.structural.loads import LoadTable
from cavein.coupling.output.manifest import note
from cavein.structural.outputs import write_ring_outputs
from cavein.structural.results import RingResult
from cavein.structural.sequence import analyse

END_OF_RUN = "end_of_run"


@dataclass(frozen=True)
class StudyResult:
    """Where a finished study put its results, and its headline numbers."""

    folder: pathlib.Path
    moments: list[KeyMoment]
    ring: RingResult | None
    summary: pathlib.Path
    report: pathlib.Path
    figures: list


def moment_rows(series: TimeSeries, moments: list[KeyMoment]) -> list[int]:
    """Index of the series row nearest in time to each moment."""
    times = np.asarray(series["time_s"], dtype=float)
    return [int(np.argmin(np.abs(times - m.time_s))) for m in moments]


def load_history(series: TimeSeries) -> dict[str, np.ndarray]:
    """The ring's inputs from a run's series, per row and sector: ``mean`` and ``max`` earth
    pressure over each interval (kPa), ``water`` on the extrados (kPa) and ``bedding``.

    A series written before the loads were sampled inside the run has only the interval-end
    loads: they stand in for mean and maximum, with no water and full bedding.
    """
    end = np.asarray(series["sector_pressure_kpa"], dtype=float)
    data = series.data

    def column(name, default):
        return np.asarray(data[name], dtype=float) if name in data else default

    return {"mean": column("sector_pressure_mean_kpa", end), "max": column("sector_pressure_max_kpa", end),
            "water": column("sector_water_kpa", np.zeros_like(end)),
            "bedding": column("sector_bedding", np.ones_like(end))}


def moment_loads(series: TimeSeries, moments: list[KeyMoment]) -> LoadTable:
    """The ring's load state at each key moment (kPa, as in the series).

    The earth pressure is the interval mean (the paper records each segment's average
    contact force), at impact moments the interval maximum of each sector; with it the
    pore pressure on the extrados and the bedding of the sector. The strata model and the
    ring share the sectors of :mod:`cavein.structural.angles`, so a row maps onto the ring's load
    angles one to one.
    """
    history = load_history(series)
    rows = []
    for m, row in zip(moments, moment_rows(series, moments)):
        pressure = history["max" if m.kind == IMPACT else "mean"][row]
        rows += [(m.number, float(angle), float(pressure[k]), float(history["water"][row, k]),
                  float(history["bedding"][row, k])) for k, angle in enumerate(SECTOR_ANGLES)]
    return LoadTable.from_rows(rows, source="key moments of the sector-load history")


def with_end_of_run(series: TimeSeries, moments: list[KeyMoment]) -> list[KeyMoment]:
    """The key moments and, after them, the last row of the record (kind ``end_of_run``).

    The state the run ended in is what a reader looks for first (the deepest cave, the
    final load redistribution); it is shown and analysed after the paper's moments, and
    marked as not one of them.
    """
    last = series.rows - 1
    if moments and moment_rows(series, moments)[-1] == last:
        return list(moments)
    crown = float(crown_pressure_kpa(np.asarray(series["sector_pressure_kpa"])[last:])[0])
    end = KeyMoment(number=len(moments) + 1, kind=END_OF_RUN, time_s=float(series["time_s"][last]),
                    crown_pressure_kpa=crown, row=last)
    return [*moments, end]


def write_loads_csv(table: LoadTable, path: pathlib.Path) -> pathlib.Path:
    """The table in the ``cavein ring`` input format, so the ring can be rerun alone."""
    path.parent.mkdir(parents=True, exist_ok=True)
    # Through the atomic writer: a run killed here leaves the old table or the whole new one.
    with atomic_path(path) as partial, partial.open("w", newline="") as fh:
        fh.write("# the ring's load states at the key moments of a cavein run: earth pressure (interval\n"
                 "# mean, at impacts the interval maximum) and pore pressure on the extrados (kPa, inward\n"
                 "# positive), bedding (1 soil as at rest, 0 gone)\n")
        writer = csv.writer(fh)
        writer.writerow(["moment", "angle_deg", "pressure_kPa", "water_kPa", "bedding"])
        for state in table.states:
            for angle, p, w, b in zip(SECTOR_ANGLES, state.pressure_kpa, state.water_kpa, state.bedding):
                writer.writerow([state.moment, f"{angle:g}", repr(float(p)), repr(float(w)),
                                 repr(float(b))])
    return path


def run_study(config: StudyConfig, out: pathlib.Path, *, cache: pathlib.Path | None = None,
              comm=None, resume: bool = False, progress: bool = True, bed_strata=None) -> StudyResult | None:
    """Run the whole study; returns the result on rank 0 and None on the other ranks.
    ``bed_strata``: see :func:`cavein.coupling.leakage.run.run_leakage`."""
    out = pathlib.Path(out)
    started = time.perf_counter()
    run_leakage(config.run, out, cache=cache, comm=comm, resume=resume, progress=progress, bed_strata=bed_strata)
    if comm is not None and comm.rank != 0:
        return None
    return postprocess(config, out, strata_seconds=time.perf_counter() - started)


def postprocess(config: StudyConfig, out: pathlib.Path, *, strata_seconds: float | None = None) -> StudyResult:
    """Key moments, ring, figures and summary from the files of a run directory."""
    out = pathlib.Path(out)
    series = read_time_series(out / "series.h5")
    if series.rows < 2:
        raise ValueError(f"{out / 'series.h5'} holds {series.rows} coupling interval(s): nothing to analyse")
    timings = {"strata_s": strata_seconds}
    loads = load_history(series)
    detection = detect_key_moments(series["time_s"], loads["mean"], config.run.strata.opening.open_time,
                                   config.moments, peak_kpa=loads["max"])
    moments = detection.moments
    if config.report.end_of_run:
        moments = with_end_of_run(series, moments)

    started = time.perf_counter()
    ring = None
    if moments:
        table = moment_loads(series, moments)
        note(write_loads_csv(table, out / "ring" / "loads.csv"))
        ring = analyse(config.ring, table)
        note(*write_ring_outputs(ring, config.ring, out / "ring", loads_file=out / "ring" / "loads.csv").values())
    history = None
    if config.report.ring_history:
        report = config.report
        record = history_loads(out, series, loads, samples=report.history_samples,
                               decimation=report.history_decimation, stride=report.history_stride)
        history = run_history(config.ring, record.time_s, record.pressure_pa, water_pa=record.water_pa,
                              bedding=record.bedding, loads=record.source)
        history.write_json(out / "ring" / "history.json")
    timings["ring_s"] = time.perf_counter() - started

    started = time.perf_counter()
    figures = make_figures(out, moments, ring, out / "figures", ring_config=config.ring,
                           friction_angle_deg=config.report.friction_angle_deg)
    animation = None
    if config.report.animation:
        animation = make_animation(out, out / "figures" / "erosion.gif")
        note(out / "figures" / "erosion.gif")
    timings["report_s"] = time.perf_counter() - started

    summary = build_summary(config, series, moments, moment_rows(series, moments), ring, history,
                            figures, animation, timings, detection.notes)
    summary_path = write_summary(summary, out / "summary.json")
    report = write_report_page(summary, figures, animation, out / "report.md")
    return StudyResult(out, moments, ring, summary_path, report, figures)
