"""Hold a model-test run folder against the paper's section 4, point by point (issue 16, 5).

    python examples/model_test_check.py RUN_DIR          # prints one JSON record

Reads ``series.h5`` only, so it also works on a run that is still going or was stopped: each
point says what the record so far shows. The points and their thresholds are the issue's:

- inrush above 0.5 kg/m within the first simulated second, and at least two plateaus (inrush
  rate below 10 % of its peak for at least 0.2 s) before the surface subsides;
- the layers 0, 100, 200, 300 mm above the crown (and the surface layer) start settling in that
  order (a layer "starts" when it has settled 1 mm, about a fifth of a largest disk). The
  surface layer is read from the dumps: the disks whose tops lie within a largest diameter of
  the surface, over the tunnel's width, in the first dump, followed by id;
- the crown load rises after the leak, drops, then shows impacts of growing size, the largest
  at least 10 kPa (the paper's third impact: 18.68 kPa), read on the interval maxima;
- the 60-120 deg sectors stay steady (coefficient of variation of their interval means) and
  the 240 deg sector loses load (its last 0.2 s against its first 0.1 s).
"""
from __future__ import annotations

import json
import pathlib
import sys

import numpy as np

from cavein.coupling.config.run import load_run_config
from cavein.coupling.output.series import read_time_series
from cavein.coupling.report.run_data import read_dump

START_SETTLING = 1e-3   # m: a layer has started to settle
PLATEAU_SHARE = 0.1     # of the peak inrush rate
PLATEAU_TIME = 0.2      # s


def plateaus(time: np.ndarray, mass: np.ndarray) -> list[tuple[float, float]]:
    """Spans (start, end, s) of at least ``PLATEAU_TIME`` in which the inrush rate stays below
    ``PLATEAU_SHARE`` of its peak, after the inrush has begun."""
    rate = np.gradient(mass, time)
    if rate.max() <= 0:
        return []
    begun = np.flatnonzero(mass > 0)
    slow = rate < PLATEAU_SHARE * rate.max()
    spans, start = [], None
    for k in range(begun[0] if begun.size else len(time), len(time)):
        if slow[k] and start is None:
            start = k
        if (not slow[k] or k == len(time) - 1) and start is not None:
            end = k if slow[k] else k - 1
            if time[end] - time[start] >= PLATEAU_TIME:
                spans.append((float(time[start]), float(time[end])))
            start = None
    return spans


def surface_settlement(folder: pathlib.Path, tunnel_x: float, half_width: float,
                       dt: float) -> list[tuple[float, float]]:
    """(time s, settlement m) of the surface layer above the tunnel, from the dumps."""
    dumps = sorted((folder / "dumps").glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    if not dumps:
        return []
    first = read_dump(dumps[0], dt)
    top = first.y + first.radius
    surface = np.quantile(top, 0.99)
    d_max = 2 * first.radius.max()
    chosen = first.ids[(top > surface - d_max) & (np.abs(first.x - tunnel_x) < half_width)]
    start = first.y[np.isin(first.ids, chosen)].mean()
    out = []
    for path in dumps:
        frame = read_dump(path, dt)
        out.append((frame.time_s, float(start - frame.y[np.isin(frame.ids, chosen)].mean())))
    return out


def check(folder: pathlib.Path) -> dict:
    series = read_time_series(folder / "series.h5").data
    t = np.asarray(series["time_s"])
    mass = np.asarray(series["inrush_mass_kg_per_m"])
    settlement = np.atleast_2d(np.asarray(series["layer_settlement_m"]).T).T
    mean = np.asarray(series["sector_pressure_mean_kpa"])
    peak = np.asarray(series["sector_pressure_max_kpa"])
    first_second = t <= 1.0
    config = load_run_config(folder / "config.toml")
    ring = config.strata.tunnel_geometry
    surface = surface_settlement(folder, ring.cx, ring.radius, config.timestep)
    started = [float(t[np.argmax(s > START_SETTLING)]) if np.any(s > START_SETTLING) else None
               for s in settlement.T]
    surface_started = next((time for time, fall in surface if fall > START_SETTLING), None)
    started.append(surface_started)
    order_holds = all(a is not None and (b is None or a <= b) for a, b in zip(started, started[1:]))
    crown = peak[:, 0]
    early, late = t <= 0.1, t >= t[-1] - 0.2
    return {
        "simulated_s": float(t[-1]),
        "inrush_kg_per_m_at_1s": float(mass[first_second][-1]),
        "inrush_above_0.5_within_1s": bool(mass[first_second][-1] > 0.5),
        "plateaus_s": plateaus(t, mass),
        "layers_start_settling_s": started,
        "layers_in_order": order_holds,
        "layer_settlement_end_mm": [float(v * 1e3) for v in settlement[-1]],
        "surface_settlement_mm": [(round(time, 4), round(fall * 1e3, 3)) for time, fall in surface],
        "crown_mean_kpa_at_rest": float(mean[0, 0]),
        "crown_mean_kpa_max_after_leak": float(mean[1:, 0].max()),
        "crown_peak_kpa_largest": float(crown.max()),
        "crown_peak_time_s": float(t[np.argmax(crown)]),
        "sectors_60_120_cov": [float(mean[:, k].std() / mean[:, k].mean()) for k in (2, 3, 4)],
        "sector_240_first_0.1s_kpa": float(mean[early, 8].mean()),
        "sector_240_last_0.2s_kpa": float(mean[late, 8].mean()),
    }


if __name__ == "__main__":
    print(json.dumps(check(pathlib.Path(sys.argv[1])), indent=1))
