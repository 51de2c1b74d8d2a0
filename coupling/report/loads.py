"""Earth pressure on the tunnel: the sector load histories (Fig. 12) and the 12-sector
distributions at the key moments (Fig. 13), both straight from the series rows (kPa).
The top panel also shows the crown load the key moments are found in (the mean of its three
sectors, :func:`cavein.coupling.leakage.moments.crown_pressure_kpa`).

Sector groups follow the paper's Fig. 12: top 330/0/30, waist 60/90/120 (the side away from
the opening) and 240/270/300 (the opening's side), bottom 150/180/210 degrees.
"""
from __future__ import annotations

import numpy as np

from cavein.coupling.leakage.moments import crown_pressure_kpa
from cavein.coupling.report.run_data import RunData
from cavein.coupling.report.style import Drawing, moment_colors, moment_label, subplots
from cavein.structural.angles import SECTOR_ANGLES, SECTOR_DEG

GROUPS = (("top", (330, 0, 30)), ("waist, away from the opening", (60, 90, 120)),
          ("waist, opening side", (240, 270, 300)), ("bottom", (150, 180, 210)))


def sector_column(angle_deg: float) -> int:
    """Column of the series' ``sector_pressure_kpa`` centred at ``angle_deg``.

    Examples
    --------
    >>> sector_column(330), sector_column(0), sector_column(90)
    (11, 0, 3)
    """
    return int(round(angle_deg / SECTOR_DEG)) % len(SECTOR_ANGLES)


def moment_loads(sector_kpa: np.ndarray, moments) -> dict[int, np.ndarray]:
    """The 12 sector pressures (kPa) at each moment: its series row."""
    return {m.number: np.asarray(sector_kpa[m.row], dtype=float) for m in moments}


def history_figure(run: RunData, moments):
    """Fig. 12: sector pressure against time, grouped, with the key moments marked."""
    time, loads = run.time_s, run.sector_kpa
    fig, axes = subplots(len(GROUPS), 1, figsize=(8.0, 2.3 * len(GROUPS) + 0.8), sharex=True,
                             layout="constrained")
    for ax, (name, angles) in zip(axes, GROUPS):
        for angle in angles:
            ax.plot(time, loads[:, sector_column(angle)], lw=1.2, label=f"{angle}°")
        if name == "top":
            ax.plot(time, crown_pressure_kpa(loads), color="k", lw=2.0, label="mean\n(moments)")
        for moment in moments:
            ax.axvline(moment.time_s, color="0.35", lw=0.8, ls="--")
            ax.annotate(str(moment.number), (moment.time_s, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(2, -10), textcoords="offset points", fontsize=8, color="0.2")
        ax.set_ylabel("pressure (kPa)")
        ax.set_title(name, fontsize=9, loc="left")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel("time since the start of the leakage stage (s)")
    # A little room on the right, so the last moment's number stays inside.
    axes[-1].set_xlim(0.0, 1.03 * float(time[-1]))
    listing = "; ".join(f"{m.number} {moment_label(m).split(': ')[1]} {m.time_s:.3f} s" for m in moments)
    axes[0].text(0.0, 1.25, f"key moments (dashed): {listing}", transform=axes[0].transAxes, fontsize=7,
                 va="bottom", wrap=True)
    return Drawing(fig, 12, "sector_loads", "Earth pressure on the tunnel sectors")


def polar_figure(run: RunData, moments):
    """Fig. 13: the 12-sector pressure at moments 1-3 and at moments 4 on, as closed polygons."""
    loads = moment_loads(run.sector_kpa, moments)
    groups = [[m for m in moments if m.number <= 3], [m for m in moments if m.number > 3]]
    groups = [g for g in groups if g]
    colours = dict(zip([m.number for m in moments], moment_colors(len(moments))))
    fig, axes = subplots(1, len(groups), figsize=(5.0 * len(groups), 5.2), squeeze=False,
                             subplot_kw={"projection": "polar"}, layout="constrained")
    largest = max(float(np.max(v)) for v in loads.values()) or 1.0
    smallest = min(float(np.min(v)) for v in loads.values())
    theta = np.radians(np.append(SECTOR_ANGLES, SECTOR_ANGLES[0]))
    for ax, group in zip(axes[0], groups):
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        for moment in group:
            values = loads[moment.number]
            ax.plot(theta, np.append(values, values[0]), marker="o", ms=3, color=colours[moment.number],
                    label=f"{moment_label(moment)}, t = {run.time_s[moment.row]:.3f} s")
        ax.set_ylim(min(0.0, smallest), 1.1 * largest)
        ax.set_xticks(np.radians(SECTOR_ANGLES))
        ax.set_xticklabels([f"{a:.0f}°" for a in SECTOR_ANGLES])
        ax.set_rlabel_position(100)
        first, last = group[0].number, group[-1].number
        ax.set_title(f"moment {first}" + (f" to {last}" if last != first else "") + " (radius: kPa)", fontsize=10)
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.06))
    return Drawing(fig, 13, "polar_loads", "Earth pressure around the tunnel at the key moments "
                "(kPa; angles from the crown, clockwise)")
