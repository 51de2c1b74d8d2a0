"""The tension a bonded soil keeps once unloaded, against the unloading number
(:mod:`cavein.coupling.study.tension_map`): over the bond strength per mean diameter, T / d,
which makes it a number (a 2D cell whose bonds all hold carries a tension of order T / d), and
the share of the bonds kept, one marker per disk size and bonding stress."""
from __future__ import annotations

import pathlib

import numpy as np

from cavein.coupling.report.style import Drawing, save, subplots


def tension_figure(cases, out_dir: pathlib.Path) -> pathlib.Path:
    """``cases``: :class:`cavein.coupling.study.tension_map.TensionCase` records."""
    fig, (tension_ax, kept_ax) = subplots(1, 2, figsize=(11.0, 4.4))
    groups = sorted({(c.mean_diameter, c.bonding_stress) for c in cases})
    markers = "osD^v<>ph*"
    for k, (diameter, stress) in enumerate(groups):
        members = sorted((c for c in cases if (c.mean_diameter, c.bonding_stress) == (diameter, stress)),
                         key=lambda c: c.unloading_number)
        u = np.array([c.unloading_number for c in members])
        label = f"{diameter * 1e3:.2f} mm disks, bonded at {stress / 1e3:g} kPa"
        scale = np.array([c.bond_strength / c.mean_diameter for c in members])
        tension_ax.errorbar(u, [c.tensile_strength for c in members] / scale,
                            yerr=[c.standard_error for c in members] / scale, fmt=markers[k % len(markers)],
                            ls="-", lw=0.8, ms=5, color=f"C{k}", label=label, capsize=2)
        kept_ax.plot(u, [100 * 0.5 * sum(c.bonds_kept) for c in members], marker=markers[k % len(markers)],
                     ls="-", lw=0.8, ms=5, color=f"C{k}", label=label)
    tension_ax.set(xscale="log", xlabel="unloading number T / (σ_b d)", ylabel="tension kept / (T / d)",
                   title="tension after unloading (mean ± standard error over packings)")
    tension_ax.set_ylim(bottom=0.0)
    kept_ax.set(xscale="log", xlabel="unloading number T / (σ_b d)", ylabel="bonds kept after unloading (%)",
                title="bonds intact after unloading")
    kept_ax.set_ylim(0.0, 102.0)
    for ax in (tension_ax, kept_ax):
        ax.legend(fontsize=7)
    drawing = Drawing(fig, 21, "tension_map", "Direct tension of the bonded soil after unloading from its bonding "
                      "stress")
    return save(drawing, out_dir).png
