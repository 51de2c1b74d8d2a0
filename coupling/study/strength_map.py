"""The soil-strength map: what each bond strength of a ``cavein sweep`` did to the strata.

``python -m cavein.coupling.study.strength_map DIR`` reads every finished (or stopped) case of the
sweep folder ``DIR`` and writes ``DIR/strength_map.json`` and ``DIR/strength_map.md``, one row
a case: bonds broken, inrush at 0.5, 1 and 2 s and at the end, the crown load's arch cycles
and the cave's height, the crown impacts read two ways (the mean of the 330, 0 and 30 deg
sectors, and the largest single crown sector) with each impact's duration and impulse from
the sampled loads,
how the soil fell (the heaviest bonded cluster of falling disks), when each monitoring layer
passed 1 mm (the surface's from the dumps for a run whose series has no surface layer), the
240 and 60-120 deg loads against their first interval, the ring, the face number
(:mod:`cavein.coupling.study.strength_numbers`), and what holds the soil at the opening at the
end: within ``OPENING_SOIL_CHORDS`` of the opening's chord, the bonds intact against the leak's
start and the largest move of a disk over the last dump period
(:func:`cavein.coupling.study.caves.soil_at_opening`). Units: s, kPa, kg/m, m, N.
``--measured MAP.json`` adds the rows of a map measured earlier, whose run folders are elsewhere
or gone (:func:`measured_before`); a case measured again replaces its earlier row.

The regime of a case is read by rules stated here, not fitted:

* ``face stands``: the inrush grew by less than ``STANDING_GROWTH`` of its total over the last
  ``STANDING_WINDOW_S``, the cave (if any) is lower than the opening's chord, and the inrush
  is at most ``BREACH_FACTOR`` times what came in by ``BREACH_S`` (the opening's own breach);
* ``erosion stops``: as a face that stands, but more came in after the breach: the face
  eroded for a while, then held;
* ``blocks``: otherwise, if the soil falling at the impacts is mostly still bonded (the heaviest
  bonded cluster at least ``BLOCK_DISKS`` mean disks, or half the falling disks bonded);
* ``grain rain``: otherwise;
* ``unfinished``: a case without its ``summary.json`` (running, or stopped before its end),
  whose rows are tabulated but not judged.
"""
from __future__ import annotations

import json
import math
import pathlib
import sys
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.signal import find_peaks

from cavein.coupling.leakage.moments import (CROWN_SECTORS_DEG, LEVEL_FRACTION, NOISE_WIDTHS, crown_columns,
                                             crown_pressure_kpa, noise_width)
from cavein.coupling.leakage.monitor import LAYER_HEIGHTS, is_surface_layer, layer_members
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.output.series import read_time_series
from cavein.coupling.output.snapshots import read_snapshot
from cavein.coupling.report.run_data import RunData
from cavein.coupling.study.caves import (cave_height, falling_between, opening_chord,
                                         soil_at_opening)
from cavein.coupling.study.impacts import impact_event
from cavein.coupling.study.summary import hinge_order

REGIMES = ("face stands", "erosion stops", "blocks", "grain rain")
"""The regimes a finished case is judged into (:func:`regime`)."""
UNFINISHED = "unfinished"
"""The regime of a case still running or stopped before its end (no ``summary.json``): not judged."""
STANDING_WINDOW_S = 0.5
STANDING_GROWTH = 0.05
BREACH_S = 0.05
BREACH_FACTOR = 3.0
BLOCK_DISKS = 20
OPENING_SOIL_CHORDS = 2.0
IMPACT_READING_S = 0.005
LAYER_PASS_M = 1e-3
INRUSH_TIMES_S = (0.5, 1.0, 2.0)


@dataclass(frozen=True)
class Impact:
    time_s: float
    crown_mean_peak_kpa: float
    crown_mean_duration_s: float
    crown_mean_impulse_kpa_s: float
    sector_deg: float
    sector_peak_kpa: float
    sector_duration_s: float
    sector_impulse_kpa_s: float
    crown_mean_before_kpa: float = math.nan  #: the load before the event (its baseline)
    sector_before_kpa: float = math.nan
    falling_disks: int | None = None
    falling_bonded_share: float | None = None
    largest_falling_cluster_kg_per_m: float | None = None


@dataclass
class CaseOutcome:
    name: str
    bond: str
    end_time_s: float
    bonds_broken_at_rest: int
    bonds_broken_end: int
    bonds_total: int
    inrush_kg_per_m: dict
    arch_cycles: list
    cave_height_max_m: float
    impacts: list
    impacts_grow: bool | None
    layer_passes_1mm_s: dict
    load_240_ratio: float | None
    load_60_120_ratio: float | None
    ring: dict | None
    face_number: float | None
    regime: str
    paper_checks: dict = field(default_factory=dict)
    paper_sequence: bool = False
    notes: list = field(default_factory=list)
    opening_soil: dict | None = None  #: what holds the soil at the opening at the end (caves.OpeningSoil)
    seed: int | None = None           #: the packing seed of the case's bed


def bond_label(config: dict) -> str:
    """The bond strength of a run's recorded config (the series' ``config``: the dataclass
    fields, SI), as the map names it: "12.1 N" (a force per bond) or "36 Pa" (a stress over
    the bond's section); "10 N tension, 60 N shear" where the two differ."""
    bonds = config["strata"]["bonds"]
    if not bonds["enabled"]:
        return "no bonds"
    stress = bonds.get("tensile_stress") is not None
    tensile, shear = ((bonds["tensile_stress"], bonds.get("shear_stress")) if stress
                      else (bonds["tensile_strength"], bonds["shear_strength"]))
    unit = "Pa" if stress else "N"
    if shear is not None and shear != tensile:
        return f"{tensile:g} {unit} tension, {shear:g} {unit} shear"
    return f"{tensile:g} {unit}"


def _at(time_s: np.ndarray, values: np.ndarray, t: float) -> float | None:
    return float(np.interp(t, time_s, values)) if time_s[-1] >= t - 1e-9 else None


def _ratio(last: float, first: float) -> float | None:
    return float(last / first) if first > 0 else None


def surface_settlement_from_dumps(run: RunData) -> tuple[float, np.ndarray, np.ndarray] | None:
    """``(height, times, settlement)`` of the surface layer (m above the crown; s; m) from the
    run's dumps, for a run whose series has no surface layer (a run of a version that left it
    out): the top row of disks over the tunnel in the first dump
    (:func:`cavein.coupling.leakage.monitor.layer_members`), each disk's last seen elevation
    as :func:`~cavein.coupling.leakage.monitor.layer_settlement` keeps it. None without a
    surface layer or dumps. Resolution: the dumps' cadence."""
    heights = [h for h in LAYER_HEIGHTS if is_surface_layer(h, run.strata)]
    if not heights or not run.dumps:
        return None
    first = run.first_dump()
    members = np.flatnonzero(layer_members(first.x, first.y, run.strata, heights[0])
                             & (np.abs(first.x - run.strata.tunnel_geometry.cx) < run.strata.tunnel_geometry.radius))
    if members.size == 0:
        return None
    ids, start = first.ids[members], first.y[members]
    last = start.copy()
    times, falls = [], []
    for time_s, _ in run.dumps:
        frame = run.nearest_dump(time_s)
        where = np.minimum(np.searchsorted(frame.ids, ids), len(frame.ids) - 1)
        seen = frame.ids[where] == ids
        last[seen] = frame.y[where[seen]]
        times.append(time_s)
        falls.append(start.mean() - last.mean())
    return heights[0], np.array(times), np.array(falls)


def _first_pass(time_s: np.ndarray, settlement: np.ndarray, limit: float) -> float | None:
    over = np.flatnonzero(settlement > limit)
    return float(time_s[over[0]]) if over.size else None


def arch_cycles(time_s, crown_mean_kpa, threshold_kpa: float, smoothing_rows: int = 5) -> list[dict]:
    """Peaks of the smoothed crown load (an arch carrying the soil above a cave) each followed by
    the lowest load before the next peak (the arch failed): ``[{formed_s, failed_s, ...}]``."""
    crown = np.asarray(crown_mean_kpa, dtype=float)
    width = max(1, smoothing_rows) | 1
    smooth = np.convolve(np.pad(crown, width // 2, mode="edge"), np.ones(width) / width, mode="valid")
    peaks, _ = find_peaks(smooth, prominence=threshold_kpa)
    cycles = []
    for k, peak in enumerate(peaks):
        end = peaks[k + 1] if k + 1 < len(peaks) else smooth.size
        low = peak + int(np.argmin(smooth[peak:end]))
        if smooth[peak] - smooth[low] >= threshold_kpa:
            cycles.append({"formed_s": float(time_s[peak]), "formed_kpa": float(smooth[peak]),
                           "failed_s": float(time_s[low]), "failed_kpa": float(smooth[low])})
    return cycles


def impact_rises_kpa(impacts: list[dict]) -> list[float]:
    """Each impact's rise on its crown sector above the load before it, read over at least
    ``IMPACT_READING_S``: its impulse over its duration or that, the longer (kPa); impacts
    without sampled loads are left out."""
    return [i["sector_impulse_kpa_s"] / max(i["sector_duration_s"], IMPACT_READING_S) for i in impacts
            if math.isfinite(i.get("sector_impulse_kpa_s", math.nan)) and math.isfinite(i.get("sector_duration_s", math.nan))]


def _impacts(run: RunData, summary: dict, folder: pathlib.Path, density: float, drop: float) -> list[Impact]:
    path = folder / "sector_samples.h5"
    samples = read_time_series(path) if path.is_file() else None
    columns = crown_columns()
    found = []
    for moment in summary.get("key_moments", []):
        if moment["kind"] != "impact":
            continue
        t = float(moment["time_s"])
        if samples is not None and samples.rows > 3 and samples["sample_time_s"][0] < t <= samples["sample_time_s"][-1] + 1e-9:
            time = samples["sample_time_s"]
            loads = samples["sector_pressure_samples_kpa"]
            window = float(np.median(np.diff(run.time_s)))  # one coupling interval: the maximum's row
            # The row at t closes the interval (t - interval, t]: the impact lies in it.
            centre = t - 0.5 * window
            mean_event = impact_event(time, loads[:, columns].mean(axis=1), centre, window_s=0.5 * window)
            sector_events = [impact_event(time, loads[:, c], centre, window_s=0.5 * window) for c in columns]
            best = int(np.argmax([e.peak_kpa for e in sector_events]))
            sector = sector_events[best]
            impact = dict(time_s=t, crown_mean_peak_kpa=mean_event.peak_kpa,
                          crown_mean_duration_s=mean_event.duration_s,
                          crown_mean_impulse_kpa_s=mean_event.impulse_kpa_s,
                          sector_deg=CROWN_SECTORS_DEG[best], sector_peak_kpa=sector.peak_kpa,
                          sector_duration_s=sector.duration_s, sector_impulse_kpa_s=sector.impulse_kpa_s,
                          crown_mean_before_kpa=mean_event.baseline_kpa, sector_before_kpa=sector.baseline_kpa)
        else:
            row = int(np.argmin(np.abs(run.time_s - t)))
            maxima = run.series["sector_pressure_max_kpa"][row, columns]
            best = int(np.argmax(maxima))
            impact = dict(time_s=t, crown_mean_peak_kpa=float(moment["crown_pressure_kpa"]),
                          crown_mean_duration_s=math.nan, crown_mean_impulse_kpa_s=math.nan,
                          sector_deg=CROWN_SECTORS_DEG[best], sector_peak_kpa=float(maxima[best]),
                          sector_duration_s=math.nan, sector_impulse_kpa_s=math.nan)
        impact.update(_falling_at(run, t, density, drop))
        found.append(Impact(**impact))
    return found


def _falling_at(run: RunData, t: float, density: float, drop: float) -> dict:
    """The soil that fell over the dump period that ends at or after ``t``."""
    times = [time for time, _ in run.dumps]
    later = [k for k, time in enumerate(times) if time >= t - 1e-9]
    if not later or later[0] == 0 or not run.snapshots:
        return {}
    first, second = run.nearest_dump(times[later[0] - 1]), run.nearest_dump(times[later[0]])
    contacts = run.nearest_snapshot(first.time_s).contacts
    soil = falling_between(first, second, contacts, density, drop)
    return dict(falling_disks=soil.disks, falling_bonded_share=soil.bonded_share,
                largest_falling_cluster_kg_per_m=soil.largest_cluster_kg_per_m)


def _opening_soil(run: RunData) -> dict | None:
    """The soil within ``OPENING_SOIL_CHORDS`` chords of the opening in the run's last dump
    (:func:`cavein.coupling.study.caves.soil_at_opening`); None without two dumps and snapshots."""
    if len(run.dumps) < 2 or not run.snapshots:
        return None
    before, last = run.nearest_dump(run.dumps[-2][0]), run.nearest_dump(run.dumps[-1][0])
    start = run.nearest_snapshot(run.snapshots[0][0]).contacts
    end = run.nearest_snapshot(last.time_s).contacts
    centre = run.strata.opening_centre
    radius = OPENING_SOIL_CHORDS * opening_chord(run.strata.tunnel_geometry, run.strata.opening_deg)
    return asdict(soil_at_opening(before, last, start, end, centre, radius))


def ring_again(folder: pathlib.Path, ring_config: pathlib.Path) -> dict | None:
    """The ring of the run in ``folder`` analysed again with this version's ring model, on the
    load states the run wrote (``ring/loads.csv``) and the ring config ``ring_config``: the
    map's ring part, or None when the run wrote no loads (a run stopped before its ring)."""
    from cavein.structural.loads import LoadTable
    from cavein.structural.sequence import analyse
    from cavein.structural.tomlconfig import read_config

    loads = pathlib.Path(folder) / "ring" / "loads.csv"
    if not loads.is_file():
        return None
    config = read_config(ring_config)
    result = analyse(config, LoadTable.read_csv(loads, negative_pressure=config.loading.negative_pressure))
    analysed = [m for m in result.moments if m.analysed]
    last = analysed[-1] if analysed else None
    return {"collapse_moment": result.collapse_moment,
            "collapse_reason": last.collapse_reason if last is not None and result.collapse_moment else "",
            "hinges_in_order": hinge_order([{"moment": m.moment, "hinges": m.hinges} for m in result.moments]),
            "convergence_prototype_mm": {str(m.moment): m.convergence_prototype_mm for m in result.moments},
            "analysed_with": str(ring_config)}


def measure_case(folder: pathlib.Path, name: str | None = None, face_number: float | None = None,
                 ring_config: pathlib.Path | None = None) -> CaseOutcome:
    """The map's row for the run in ``folder``; with ``ring_config``, its ring analysed again
    (:func:`ring_again`) instead of read from its ``summary.json``."""
    folder = pathlib.Path(folder)
    run = RunData.open(folder)
    series = run.series
    config = json.loads(series.metadata["config"])
    summary_path = folder / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {"key_moments": []}
    notes = [] if summary_path.is_file() else ["no summary.json (stopped run): no moments or ring"]
    time = series["time_s"]
    strata = run.strata
    mean_loads = series["sector_pressure_mean_kpa"]
    crown = crown_pressure_kpa(mean_loads)
    # The moment detector's own threshold: four noise widths, at least 5 % of the starting load.
    threshold = max(NOISE_WIDTHS * noise_width(crown), LEVEL_FRACTION * abs(float(crown[0])))
    cycles = arch_cycles(time, crown, threshold)
    heights = []
    for _, path in run.snapshots:
        snapshot = read_snapshot(path)
        heights.append(cave_height(snapshot.fields["porosity"], snapshot.grid, strata.tunnel_geometry, strata.opening_deg))
    d_mean = 0.5 * (strata.particles.d_min + strata.particles.d_max)
    impacts = _impacts(run, summary, folder, strata.particles.density, strata.particles.d_min)
    # The paper's 18.68 kPa is one sector's peak (its Fig. 12a draws 0, 30 and 330 deg apart):
    # growth and size are read on the largest crown sector of each impact.
    peaks = [i.sector_peak_kpa for i in impacts]
    grows = bool(np.all(np.diff(peaks) > 0)) if len(peaks) >= 2 else None
    layers = {f"{h:.3f}": _first_pass(time, series["layer_settlement_m"][:, k], LAYER_PASS_M)
              for k, h in enumerate(run.layer_heights_m)}
    if not any(is_surface_layer(h, strata) for h in run.layer_heights_m):
        surface = surface_settlement_from_dumps(run)
        if surface is not None:
            layers[f"{surface[0]:.3f}"] = _first_pass(surface[1], surface[2], LAYER_PASS_M)
    first = 1 if series.rows > 1 else 0
    column = {deg: int(deg // 30) for deg in (60, 90, 120, 240)}
    side = [column[60], column[90], column[120]]
    ratio_240 = _ratio(mean_loads[-1, column[240]], mean_loads[first, column[240]])
    ratio_side = _ratio(mean_loads[-1, side].mean(), mean_loads[first, side].mean())
    inrush = series["inrush_mass_kg_per_m"]
    ring = summary.get("ring")
    if ring_config is not None:
        ring = ring_again(folder, ring_config)
    elif ring is not None:
        ring = {"collapse_moment": ring.get("collapse_moment"), "collapse_reason": ring.get("collapse_reason"),
                "hinges_in_order": ring.get("hinges_in_order"),
                "convergence_prototype_mm": {str(m["number"]): m.get("convergence_prototype_mm")
                                             for m in summary["key_moments"]}}
    if ring is not None:
        kinds = {m["number"]: m["kind"] for m in summary.get("key_moments", [])}
        ring["collapse_kind"] = kinds.get(ring.get("collapse_moment"))
    outcome = CaseOutcome(
        name=name or folder.name, bond=bond_label(config), end_time_s=float(time[-1]),
        bonds_broken_at_rest=int(series["bonds_broken"][0]), bonds_broken_end=int(series["bonds_broken"][-1]),
        bonds_total=int(series["bonds_broken"][0] + series["bonds_intact"][0]),
        inrush_kg_per_m={**{f"{t:g}": _at(time, inrush, t) for t in INRUSH_TIMES_S}, "end": float(inrush[-1])},
        arch_cycles=cycles, cave_height_max_m=float(max(heights, default=0.0)),
        impacts=[asdict(i) for i in impacts], impacts_grow=grows, layer_passes_1mm_s=layers,
        load_240_ratio=ratio_240, load_60_120_ratio=ratio_side, ring=ring, face_number=face_number,
        regime=(regime(time, inrush, float(max(heights, default=0.0)), impacts, strata, d_mean)
                if summary_path.is_file() else UNFINISHED), notes=notes, opening_soil=_opening_soil(run),
        seed=config["strata"]["particles"].get("seed"))
    outcome.paper_checks = paper_checks(outcome)
    outcome.paper_sequence = all(outcome.paper_checks.values())
    return outcome


def paper_checks(outcome: CaseOutcome) -> dict[str, bool]:
    """The paper's strata sequence, point by point (issue 32's table): an early inrush, two or
    more arch cycles, the layers passing 1 mm from the crown up in order, growing crown impacts
    of 10 kPa or more (the largest crown sector's peak, as the paper's 18.68 kPa), and one that rises 10 kPa
    or more above its crown sector's load before it over ``IMPACT_READING_S`` (its impulse over
    its duration or that, the longer): an impact, not a standing load or a grain's blow."""
    passes = [t for t in outcome.layer_passes_1mm_s.values()]
    ordered = all(t is not None for t in passes) and all(a <= b for a, b in zip(passes, passes[1:]))
    peaks = [i["sector_peak_kpa"] for i in outcome.impacts]
    # A peak on a sector that already carries most of it is a standing load, not an impact
    # (a coarse bed's strong chain: the model test's 30 deg sector carries 12 kPa at rest).
    # And a grain's blow of a fraction of a millisecond is not one either: the rise is read as
    # the impulse over at least IMPACT_READING_S.
    rises = impact_rises_kpa(outcome.impacts)
    # Within 1 s: at 0.5 s or at 1 s (a run that reached its surface earlier has no 1 s value).
    early = [outcome.inrush_kg_per_m.get(k) or 0.0 for k in ("0.5", "1")]
    return {"inrush above 0.5 kg/m within 1 s": max(early) > 0.5,
            "two or more arch cycles": len(outcome.arch_cycles) >= 2,
            "layers pass 1 mm in order": bool(passes) and ordered,
            "impacts grow": bool(outcome.impacts_grow),
            "largest impact at least 10 kPa": bool(peaks) and max(peaks) >= 10.0,
            "an impact rises 10 kPa or more above the load before it, over 5 ms": bool(rises) and max(rises) >= 10.0,
            "60-120 deg within 25 % of their first interval": outcome.load_60_120_ratio is not None
            and abs(outcome.load_60_120_ratio - 1.0) <= 0.25,
            "240 deg loses load": outcome.load_240_ratio is not None and outcome.load_240_ratio < 1.0,
            "hinges at the crown and invert before the waists": _crown_and_invert_first(outcome.ring),
            "the ring collapses at an impact": bool(outcome.ring) and outcome.ring.get("collapse_moment") is not None
            and outcome.ring.get("collapse_kind") == "impact"}


def _crown_and_invert_first(ring: dict | None) -> bool:
    """Whether the ring's hinges open at the crown (0 +- 30 deg) and the invert (180 +- 30)
    no later than the first at a waist (90 or 270 +- 30), as the paper's 12 and 168, then 80
    and 304 deg."""
    if not ring or not ring.get("hinges_in_order"):
        return False

    def near(angle: float, centre: float) -> bool:
        return abs((angle - centre + 180.0) % 360.0 - 180.0) <= 30.0

    def first(centres) -> int | None:
        moments = [h["moment"] for h in ring["hinges_in_order"] if any(near(h["angle_deg"], c) for c in centres)]
        return min(moments) if moments else None

    crown, invert, waist = first((0.0,)), first((180.0,)), first((90.0, 270.0))
    return crown is not None and invert is not None and (waist is None or max(crown, invert) <= waist)


def regime(time_s, inrush, cave_height_m: float, impacts: list[Impact], strata, mean_diameter: float) -> str:
    """``face stands``, ``blocks`` or ``grain rain``, by the rules of the module's docstring."""
    chord = opening_chord(strata.tunnel_geometry, strata.opening_deg)
    recent = np.asarray(time_s) >= time_s[-1] - STANDING_WINDOW_S
    growth = float(inrush[-1] - inrush[recent][0])
    if growth <= STANDING_GROWTH * max(float(inrush[-1]), 1e-12) and cave_height_m < chord:
        breach = float(np.interp(BREACH_S, time_s, inrush))
        return "face stands" if float(inrush[-1]) <= BREACH_FACTOR * max(breach, 1e-12) else "erosion stops"
    disk = strata.particles.density * math.pi * mean_diameter ** 2 / 4
    measured = [i for i in impacts if i.falling_disks]
    if measured and any(i.largest_falling_cluster_kg_per_m >= BLOCK_DISKS * disk or i.falling_bonded_share >= 0.5
                        for i in measured):
        return "blocks"
    return "grain rain"


def _cell(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}g}" if isinstance(value, float) else str(value)


def _opening_cell(soil: dict | None) -> str:
    if not soil:
        return "-"
    return (f"{soil['bonds_intact']} ({soil['bonds_intact_at_start']}) within {1e3 * soil['radius_m']:.0f} mm, "
            f"{_cell(1e3 * soil['moved_max_m'])} mm in {soil['period_s']:.2g} s")


def markdown_table(rows: list[CaseOutcome]) -> str:
    head = ("| case | bond | end (s) | face no. | broken at rest / end (of) | inrush 0.5/1/2 s/end (kg/m) | arch cycles | "
            "cave (mm) | impacts: crown mean peak / largest sector (kPa) (its load before), duration (ms), impulse (Pa s), bonded share | "
            "layers pass 1 mm (s) | 240 / 60-120 deg vs first | ring collapse | regime | "
            "at the opening at the end: bonds intact (at start), largest move over the last dump period (mm) |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        impacts = "; ".join(
            f"{_cell(i['crown_mean_peak_kpa'])} / {_cell(i['sector_peak_kpa'])} ({_cell(i.get('sector_before_kpa'))}) "
            f"@{i['sector_deg']:g}, "
            f"{_cell(1e3 * i['sector_duration_s'] if i['sector_duration_s'] == i['sector_duration_s'] else None, 2)} ms, "
            f"{_cell(1e3 * i['sector_impulse_kpa_s'] if i['sector_impulse_kpa_s'] == i['sector_impulse_kpa_s'] else None)} Pa s, "
            f"{_cell(i.get('falling_bonded_share'), 2)}" for i in r.impacts) or "-"
        layers = ", ".join(_cell(v) for v in r.layer_passes_1mm_s.values())
        ring = r.ring.get("collapse_moment") if r.ring else None
        lines.append(f"| {r.name} | {r.bond} | {r.end_time_s:.2f} | {_cell(r.face_number)} | "
                     f"{r.bonds_broken_at_rest} / {r.bonds_broken_end} ({r.bonds_total}) | "
                     f"{' / '.join(_cell(v) for v in r.inrush_kg_per_m.values())} | {len(r.arch_cycles)} | "
                     f"{1e3 * r.cave_height_max_m:.0f} | {impacts} | {layers} | "
                     f"{_cell(r.load_240_ratio)} / {_cell(r.load_60_120_ratio)} | {_cell(ring)} | {r.regime} | "
                     f"{_opening_cell(r.opening_soil)} |")
    return "\n".join(lines) + "\n"


def _label_order(label: str) -> tuple:
    """Bond labels by unit, then by strength ("10 N" before "14 N" before "36 Pa")."""
    number, _, rest = label.partition(" ")
    try:
        return rest, float(number)
    except ValueError:
        return label, 0.0


def regimes_over_seeds(rows: list[CaseOutcome]) -> str:
    """A markdown table of how many beds (packing seeds) ended in each regime at each bond
    strength, and on which the face eroded (any regime but ``face stands``), for a sweep
    over seeds; empty when every case has the same seed. Unfinished cases are left out.

    Examples
    --------
    >>> r = lambda bond, seed, regime: CaseOutcome(bond, bond, 1.5, 0, 0, 1, {}, [], 0.0, [], None, {}, None,
    ...                                            None, None, None, regime, seed=seed)
    >>> print(regimes_over_seeds([r("14 N", 1, "face stands"), r("14 N", 2, "grain rain"),
    ...                           r("10 N", 1, "grain rain")]), end="")
    | bond | beds | face stands | erosion stops | blocks | grain rain | face eroded (seeds) |
    |---|---|---|---|---|---|---|
    | 10 N | 1 | 0 | 0 | 0 | 1 | 1 (1) |
    | 14 N | 2 | 1 | 0 | 0 | 1 | 1 (2) |
    """
    done = [r for r in rows if r.regime in REGIMES]
    if len({r.seed for r in done}) < 2:
        return ""
    lines = ["| bond | beds | " + " | ".join(REGIMES) + " | face eroded (seeds) |",
             "|" + "---|" * (len(REGIMES) + 3)]
    for bond in sorted({r.bond for r in done}, key=_label_order):
        here = [r for r in done if r.bond == bond]
        eroding = sorted(r.seed for r in here if r.regime != "face stands")
        counts = " | ".join(str(sum(r.regime == name for r in here)) for name in REGIMES)
        lines.append(f"| {bond} | {len(here)} | {counts} | {len(eroding)} ({', '.join(map(str, eroding)) or '-'}) |")
    return "\n".join(lines) + "\n"


def case_face_number(folder: pathlib.Path) -> float | None:
    """The face number of the run in ``folder`` (None for bond strengths given as stresses).
    The run's config is its ``config.toml``, or the one its series recorded (a run folder
    of a version that wrote none)."""
    from cavein.coupling.config.run import CouplingSettings, RunConfig, load_run_config
    from cavein.coupling.report.run_data import strata_config_from_dict
    from cavein.coupling.study.strength_numbers import face_number, face_seepage

    path = pathlib.Path(folder) / "config.toml"
    if path.is_file():
        config = load_run_config(path)
    else:
        recorded = json.loads(read_time_series(pathlib.Path(folder) / "series.h5").metadata["config"])
        config = RunConfig(strata=strata_config_from_dict(recorded["strata"]),
                           coupling=CouplingSettings(**recorded["coupling"]))
    bonds = config.strata.bonds
    if bonds.tensile_stress is not None or not bonds.enabled:
        return None
    return face_number(min(bonds.tensile_strength, bonds.shear_strength), face_seepage(config))


def measure_sweep(out: pathlib.Path, ring_config: pathlib.Path | None = None) -> list[CaseOutcome]:
    """Every case folder of the sweep folder ``out`` that holds a series, by bond strength
    (``ring_config``: each ring analysed again, :func:`ring_again`)."""
    rows = []
    for folder in sorted(p for p in pathlib.Path(out).iterdir() if (p / "series.h5").is_file()):
        rows.append(measure_case(folder, face_number=case_face_number(folder), ring_config=ring_config))
    return sorted(rows, key=lambda r: (r.face_number is not None, r.face_number or 0.0))


def measured_before(path: pathlib.Path) -> list[CaseOutcome]:
    """The cases of a ``strength_map.json`` written earlier, as they were measured there: the
    rows of runs whose folders are elsewhere or gone, to be tabulated and drawn beside new ones.

    Examples
    --------
    >>> import tempfile
    >>> row = CaseOutcome("bond_8N", "8 N", 2.0, 9188, 45757, 72054, {"2": 18.3}, [], 0.02, [], False, {},
    ...                   None, None, None, 4.65, "grain rain", seed=1)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "strength_map.json"
    >>> _ = path.write_text(json.dumps({"cases": [asdict(row)]}))
    >>> measured_before(path) == [row]
    True
    """
    return [CaseOutcome(**case) for case in json.loads(pathlib.Path(path).read_text())["cases"]]


def merge_cases(measured: list[CaseOutcome], earlier: list[CaseOutcome]) -> list[CaseOutcome]:
    """``measured`` with the ``earlier`` cases of other names, in the map's order (by face
    number, stresses first): a case measured again replaces its earlier record."""
    names = {r.name for r in measured}
    rows = measured + [r for r in earlier if r.name not in names]
    return sorted(rows, key=lambda r: (r.face_number is not None, r.face_number or 0.0))


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m cavein.coupling.study.strength_map",
                                     description="the soil-strength map of a sweep folder")
    parser.add_argument("sweep", type=pathlib.Path, help="the sweep's --out folder")
    parser.add_argument("--ring", type=pathlib.Path, default=None,
                        help="analyse each case's ring again with this ring config (this version's ring model) "
                             "instead of reading its summary.json")
    parser.add_argument("--measured", type=pathlib.Path, action="append", default=[], metavar="JSON",
                        help="add the cases of a strength_map.json measured earlier (repeat for more); "
                             "a case of the sweep folder with the same name replaces its earlier record")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.ring is not None and not args.ring.is_file():
        parser.error(f"--ring {args.ring}: no such ring config")
    for path in args.measured:
        if not path.is_file():
            parser.error(f"--measured {path}: no such strength_map.json")
    out = args.sweep
    earlier = [row for path in args.measured for row in measured_before(path)]
    rows = merge_cases(measure_sweep(out, ring_config=args.ring), earlier)
    from cavein.coupling.report.regime_figure import regime_figure

    cases = [asdict(r) for r in rows]
    write_json_atomic(out / "strength_map.json", {"cases": cases})
    over_seeds = regimes_over_seeds(rows)
    (out / "strength_map.md").write_text(markdown_table(rows) + (f"\nOver the beds:\n\n{over_seeds}" if over_seeds else ""))
    regime_figure(cases, out / "strength_map")
    print(markdown_table(rows) + (f"\nOver the beds:\n\n{over_seeds}" if over_seeds else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
