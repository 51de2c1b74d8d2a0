"""``summary.json`` of a study: the numbers a tunnel engineer reads first (the page that shows
them with the figures, ``report.md``, is :mod:`cavein.coupling.report.page`).

Units are in the key names (s, kPa, mm, kg/m); convergence is given at model scale and at
prototype scale (times the ring's similarity ratio, 50 in the paper). The paper's own values
(its section 4.2) are recorded next to ours under ``paper``, so that a reader sees at once
how close a run comes.

Examples
--------
>>> hinge_order([{"moment": 4, "hinges": [12.0, 168.0]}, {"moment": 5, "hinges": [12.0, 168.0, 80.0]}])
[{'angle_deg': 12.0, 'moment': 4}, {'angle_deg': 168.0, 'moment': 4}, {'angle_deg': 80.0, 'moment': 5}]
"""
from __future__ import annotations

import json
import pathlib
from dataclasses import asdict

import numpy as np

from cavein.coupling.leakage.monitor import is_surface_layer
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.output.record import software_versions

FORMAT, FORMAT_VERSION = "cavein summary", 1

PAPER = {
    "source": "Numerical Simulation on the Leakage-Induced Collapse of Segmental Tunnels (2024), section 4",
    "impacts_seen": 3,
    "third_impact_kpa": 18.68,
    "convergence_prototype_mm": {"1": 1.14, "2": 20.53, "3": 3.92, "5": 242.82},
    "hinges_in_order_deg": [[12, 168], [80, 304]],
    "hinges_formed_at_moment": [4, 5],
    "collapse_moment": 5,
}


def hinge_order(moments: list[dict]) -> list[dict]:
    """Plastic hinges in the order they formed, each with the moment that formed it."""
    seen, order = set(), []
    for record in moments:
        for angle in record["hinges"]:
            if angle not in seen:
                seen.add(angle)
                order.append({"angle_deg": float(angle), "moment": int(record["moment"])})
    return order


def _ended_by(run, series) -> str:
    """``"surface settlement"`` when the run stopped at ``coupling.stop_at_surface_settlement``,
    else ``"duration"`` (its whole length, or as far as it got)."""
    limit = run.coupling.stop_at_surface_settlement
    heights = json.loads(series.metadata.get("layer_heights_m", "[]"))
    surface = [k for k, h in enumerate(heights) if is_surface_layer(h, run.strata)]
    if limit is None or not surface or series.rows == 0:
        return "duration"
    settled = float(np.atleast_2d(series["layer_settlement_m"])[-1, surface[0]])
    return "surface settlement" if settled >= limit else "duration"


def _finite(values) -> list:
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(values, dtype=float).ravel()]


def build_summary(config, series, moments, rows, ring, history, figures, animation, timings,
                  moment_notes=()) -> dict:
    """Everything ``summary.json`` holds, as plain JSON values."""
    pressures = np.asarray(series["sector_pressure_kpa"], dtype=float)
    records = ring.to_dict()["moments"] if ring is not None else []
    ring_records = {m["moment"]: m for m in records}
    key_moments = []
    for moment, row in zip(moments, rows):
        entry = {"number": moment.number, "kind": moment.kind, "time_s": float(moment.time_s),
                 "crown_pressure_kpa": float(moment.crown_pressure_kpa),
                 "sector_angles_deg": list(range(0, 360, 30)),
                 "sector_pressure_kpa": _finite(pressures[row])}
        record = ring_records.get(moment.number)
        if record is not None:
            entry.update(convergence_mm=record["convergence_mm"],
                         convergence_prototype_mm=record["convergence_prototype_mm"],
                         hinges_deg=record["hinges"], ring_collapsed=record["collapsed"],
                         ring_analysed=record["analysed"])
        key_moments.append(entry)
    ring_part = None
    if ring is not None:
        last = [r for r in records if r["analysed"]][-1] if any(r["analysed"] for r in records) else None
        ring_part = {"collapse_moment": ring.collapse_moment,
                     "collapse_reason": last["collapse_reason"] if last and ring.collapse_moment else "",
                     "hinges_in_order": hinge_order(records),
                     "similarity_ratio": config.ring.geometry.similarity_ratio}
    strata = config.run.strata
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION,
        "run": {"intervals": int(series.rows), "end_time_s": float(series["time_s"][-1]),
                "coupling_interval_s": config.run.coupling.interval,
                "timestep_s": config.run.timestep, "particle_size_check_res": strata.res,
                "opening_deg": list(strata.opening_deg), "opened_at_s": strata.opening.open_time,
                "ended_by": _ended_by(config.run, series)},
        "key_moments": key_moments,
        "moment_notes": list(moment_notes),
        "impacts_kpa": [float(m.crown_pressure_kpa) for m in moments if m.kind == "impact"],
        "inrush": {"time_s": _finite(series["time_s"]),
                   "mass_kg_per_m": _finite(series["inrush_mass_kg_per_m"]),
                   "final_mass_kg_per_m": float(series["inrush_mass_kg_per_m"][-1])},
        "ring": ring_part,
        "ring_history": asdict(history) if history is not None else None,
        "paper": PAPER,
        "figures": [{"number": f.number, "title": f.title, "png": f.png.name, "vector": f.vector.name}
                    for f in figures],
        "animation": animation.name if animation is not None else None,
        "timings_s": timings,
        "config": config.document,
        "versions": software_versions(),
    }


def write_summary(summary: dict, path: pathlib.Path) -> pathlib.Path:
    path = pathlib.Path(path)
    write_json_atomic(path, summary)
    return path
