"""The comparison figure of a sweep: crown load and inrush over time, and the ring's largest
convergence, one colour per case.

Examples
--------
>>> import tempfile
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> comparison_figure(folder, ["never_ran"], folder / "sweep").name
'sweep.png'
"""
from __future__ import annotations

import json
import pathlib

import numpy as np

from cavein.coupling.leakage.moments import crown_pressure_kpa
from cavein.coupling.output.series import read_time_series
from cavein.coupling.report.style import subplots


def comparison_figure(out: pathlib.Path, names: list[str], stem: pathlib.Path) -> pathlib.Path:
    """Draw the cases found in ``out/<name>/`` into ``stem.png`` and ``stem.svg``; returns the PNG."""
    fig, (crown_ax, inrush_ax, ring_ax) = subplots(1, 3, figsize=(15, 4.5), layout="constrained")
    largest = []
    for k, name in enumerate(names):
        folder = pathlib.Path(out) / name
        colour = f"C{k % 10}"
        if (folder / "series.h5").is_file():
            series = read_time_series(folder / "series.h5")
            crown_ax.plot(series["time_s"], crown_pressure_kpa(np.asarray(series["sector_pressure_kpa"])),
                          color=colour, label=name)
            inrush_ax.plot(series["time_s"], series["inrush_mass_kg_per_m"], color=colour, label=name)
        value = np.nan
        if (folder / "summary.json").is_file():
            moments = json.loads((folder / "summary.json").read_text())["key_moments"]
            values = [m["convergence_prototype_mm"] for m in moments if "convergence_prototype_mm" in m]
            value = max(values) if values else np.nan
        largest.append(value)
    ring_ax.bar(range(len(names)), np.nan_to_num(largest), color=[f"C{k % 10}" for k in range(len(names))])
    ring_ax.set_xticks(range(len(names)), names, rotation=30, ha="right")
    crown_ax.set(xlabel="time since the leak started (s)", ylabel="crown load, mean of 330/0/30 deg (kPa)",
                 title="crown load")
    inrush_ax.set(xlabel="time since the leak started (s)", ylabel="inrush (kg per m of tunnel)",
                  title="soil lost into the tunnel")
    ring_ax.set(ylabel="largest convergence, prototype (mm)", title="ring at the key moments")
    if crown_ax.lines:
        crown_ax.legend(fontsize=8)
    fig.suptitle("Parameter study", fontweight="bold")
    png = pathlib.Path(stem).with_suffix(".png")
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=150)
    fig.savefig(png.with_suffix(".svg"))
    return png
