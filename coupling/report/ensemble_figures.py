"""The figures of an ensemble (``cavein ensemble``), drawn from ``ensemble.json`` alone:

* Fig. 6: the bed at rest, per sector the members' mean with its standard error and standard
  deviation, each member's loads, and the geostatic pressure;
* Fig. 11: the inrush and the monitoring layers' settlement over time, median and 10-90 % band;
* Fig. 12: the sector loads and the crown load over time, median and 10-90 % band, in the
  paper's groups of sectors;
* Fig. 17: the key moments of each member (time, crown load) and the ring's convergence at
  each moment, per member and on the members' mean loads.

Units: kPa, s, kg/m, mm (settlement and convergence).
"""
from __future__ import annotations

import pathlib

import numpy as np

from cavein.coupling.report.loads import GROUPS, sector_column
from cavein.coupling.report.style import MM, Drawing, save, subplots
from cavein.structural.angles import SECTOR_ANGLES


def _band(ax, time, part, colour, label, scale=1.0):
    median, low, high = (np.asarray(part[k], dtype=float) * scale for k in ("median", "p10", "p90"))
    ax.fill_between(time, low, high, color=colour, alpha=0.25, lw=0)
    ax.plot(time, median, color=colour, lw=1.3, label=label)


def at_rest_figure(record: dict) -> Drawing:
    rest = record["at_rest"]
    mean, se, std = (np.asarray(rest[k], dtype=float) for k in ("mean_kpa", "standard_error_kpa", "std_kpa"))
    fig, ax = subplots(figsize=(8.0, 4.6))
    for k, row in enumerate(rest["members_kpa"].values()):
        ax.plot(SECTOR_ANGLES + 4.0, row, ".", color="0.6", ms=4, label="members" if k == 0 else None)
    ax.plot(SECTOR_ANGLES, rest["geostatic_kpa"], "s-", color="k", ms=4, lw=1.2, label="geostatic (members' mean)")
    ax.errorbar(SECTOR_ANGLES, mean, yerr=std, fmt="none", ecolor="tab:red", alpha=0.35, lw=6, label="± std")
    ax.errorbar(SECTOR_ANGLES, mean, yerr=se, fmt="o", color="tab:red", capsize=4, label="mean ± standard error")
    ax.set_xticks(SECTOR_ANGLES)
    ax.set_xlim(-15.0, 345.0)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("sector centre (degrees from the crown, clockwise)")
    ax.set_ylabel("normal pressure (kPa)")
    holds = rest["criteria"]["holds"]
    ax.set_title(f"n = {rest['n']} seeds; the bed's criteria on the mean {'hold' if holds else 'do not hold'}",
                 fontsize=9, loc="left")
    ax.legend(fontsize=8, loc="upper left")
    return Drawing(fig, 6, "ensemble_at_rest", "Earth pressure on the 12 sectors of the bed at rest over packing "
                   "seeds, against the geostatic pressure")


def settlement_figure(record: dict) -> Drawing:
    history = record["history"]
    time = np.asarray(history["time_s"])
    layers = history.get("layer_settlement_m")
    fig, (inrush_ax, layer_ax) = subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    _band(inrush_ax, time, history["inrush_mass_kg_per_m"], "tab:brown", "median")
    inrush_ax.set_ylabel("inrush (kg per m)")
    inrush_ax.legend(fontsize=8, loc="upper left")
    if layers is not None:
        median = np.asarray(layers["median"], dtype=float)
        for k in range(median.shape[1]):
            part = {name: np.asarray(layers[name], dtype=float)[:, k] for name in ("median", "p10", "p90")}
            _band(layer_ax, time, part, f"C{k % 10}", f"layer {k}", scale=MM)
        layer_ax.legend(fontsize=8, loc="lower left")
    layer_ax.set_ylabel("settlement over the tunnel (mm)")
    layer_ax.set_xlabel("time since the start of the leakage stage (s)")
    inrush_ax.set_title(f"median and 10-90 % band over {history['members']} members", fontsize=9, loc="left")
    return Drawing(fig, 11, "ensemble_settlement", "Inrush and settlement of the monitoring layers over packing seeds")


def sector_figure(record: dict) -> Drawing:
    history = record["history"]
    time = np.asarray(history["time_s"])
    sectors = {k: np.asarray(v, dtype=float) for k, v in history["sector_pressure_kpa"].items()}
    fig, axes = subplots(len(GROUPS), 1, figsize=(8.0, 2.3 * len(GROUPS) + 0.8), sharex=True)
    for ax, (name, angles) in zip(axes, GROUPS):
        for n, angle in enumerate(angles):
            part = {k: v[:, sector_column(angle)] for k, v in sectors.items()}
            _band(ax, time, part, f"C{n}", f"{angle}°")
        if name == "top":
            _band(ax, time, history["crown_pressure_kpa"], "k", "crown\n(mean)")
        ax.set_ylabel("pressure (kPa)")
        ax.set_title(name, fontsize=9, loc="left")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel("time since the start of the leakage stage (s)")
    axes[0].text(0.0, 1.2, f"interval-mean loads: median and 10-90 % band over {history['members']} members",
                 transform=axes[0].transAxes, fontsize=8)
    return Drawing(fig, 12, "ensemble_sector_loads", "Earth pressure on the tunnel sectors over packing seeds")


def moments_figure(record: dict) -> Drawing:
    moments, ring = record["moments"], record["ring"]
    fig, (time_ax, ring_ax) = subplots(1, 2, figsize=(11.0, 4.4))
    for k, (seed, rows) in enumerate(moments["members"].items()):
        time_ax.plot([m["time_s"] for m in rows], [m["crown_pressure_kpa"] for m in rows], "o-", ms=4, lw=0.6,
                     color=f"C{k % 10}", label=f"seed {seed}")
        for m in rows:
            time_ax.annotate(str(m["number"]), (m["time_s"], m["crown_pressure_kpa"]), fontsize=6,
                             xytext=(2, 2), textcoords="offset points")
        ring_ax.plot([m["number"] + 0.06 * (k - 2) for m in rows],
                     [m["convergence_prototype_mm"] if m["convergence_prototype_mm"] is not None else np.nan
                      for m in rows], "o", ms=4, color=f"C{k % 10}")
    mean = ring.get("mean_loads")
    if mean:
        ring_ax.plot(mean["moments"], mean["convergence_prototype_mm"], "k*", ms=11, label="ring on the mean loads")
        ring_ax.legend(fontsize=8)
    time_ax.set(xlabel="time of the key moment (s)", ylabel="crown load at the moment (kPa)",
                title="key moments (numbered) of each member")
    time_ax.legend(fontsize=7)
    ring_ax.set(xlabel="key moment", ylabel="convergence, prototype (mm)", title="the ring at each moment")
    ring_ax.set_yscale("symlog", linthresh=1.0)
    return Drawing(fig, 17, "ensemble_moments_ring", "Key moments and the ring's convergence over packing seeds "
                   "(dots: members; star: the ring on the members' mean loads)")


def ensemble_figures(record: dict, out_dir: pathlib.Path) -> list[pathlib.Path]:
    """Draw the figures the record has the parts for into ``out_dir``; returns the PNGs."""
    drawings = []
    if record.get("at_rest"):
        drawings.append(at_rest_figure(record))
    if record.get("history"):
        drawings += [settlement_figure(record), sector_figure(record)]
    if record.get("moments") and record["moments"]["members"]:
        drawings.append(moments_figure(record))
    return [save(d, out_dir).png for d in drawings]


def _cell(part: dict, digits: int = 3) -> str:
    if not part or part.get("mean") is None:
        return "-"
    text = f"{part['mean']:.{digits}g}"
    if part.get("std") is not None:
        text += f" ± {part['std']:.2g}"
    return text + f" [{part['min']:.{digits}g}, {part['max']:.{digits}g}] (n {part['n']})"


def ensemble_tables(record: dict) -> str:
    """``ensemble.md``: the at-rest table, and per key moment the members' spread and the
    ring on the members' mean loads (mean ± std [min, max] (n) over the members)."""
    lines = [f"# Ensemble of {len(record['seeds'])} packing seeds: {', '.join(map(str, record['seeds']))}", ""]
    rest = record.get("at_rest")
    if rest:
        lines += ["## At rest (kPa)", "", "| sector (deg) | " + " | ".join(f"{a:g}" for a in rest["sector_angles_deg"]) + " |",
                  "| --- " * 13 + "|"]
        for label, key in (("geostatic", "geostatic_kpa"), ("mean", "mean_kpa"), ("std", "std_kpa"),
                           ("standard error", "standard_error_kpa"), ("mean / geostatic", "mean_over_geostatic")):
            lines.append(f"| {label} | " + " | ".join(f"{v:.2f}" for v in rest[key]) + " |")
        lines += ["", f"The bed's criteria on the mean {'hold' if rest['criteria']['holds'] else 'do not hold'} "
                  f"(invert / crown {rest['criteria']['invert_over_crown']:.2f}).", ""]
    moments, ring = record.get("moments"), record.get("ring")
    if moments:
        mean = (ring or {}).get("mean_loads") or {"moments": []}
        on_mean = dict(zip(mean["moments"], zip(mean.get("convergence_prototype_mm", []), mean.get("hinges_deg", []))))
        lines += ["## Key moments and the ring", "",
                  "| moment | kinds | time (s) | crown load (kPa) | convergence, prototype (mm) | ring on the mean loads: "
                  "convergence (mm), hinges (deg) |", "| --- | --- | --- | --- | --- | --- |"]
        for row in moments["by_number"]:
            ring_cell = "-"
            if row["number"] in on_mean:
                u, hinges = on_mean[row["number"]]
                ring_cell = f"{u:.3g}, {hinges or 'none'}"
            lines.append(f"| {row['number']} | {', '.join(row['kinds'])} | {_cell(row['time_s'])} | "
                         f"{_cell(row['crown_pressure_kpa'])} | {_cell(row['convergence_prototype_mm'])} | {ring_cell} |")
        collapse = ring["collapse_moment"] if ring else None
        if collapse is not None:
            lines += ["", f"Collapse: {collapse['members_collapsed']} of {len(record['seeds'])} members "
                      f"(moment {_cell(collapse)}); on the mean loads: {mean.get('collapse_moment')}."]
        for k, impact in enumerate(moments["impacts_kpa"]):
            lines.append(f"Impact {k + 1}: {_cell(impact)} kPa.")
    return "\n".join(lines) + "\n"
