"""Fig. 11: vertical displacement along x of the monitoring layers above the crown.

A layer is picked as :func:`cavein.coupling.leakage.monitor.pick_layers` picks it (disks within half a
largest diameter of ``crown + max(h, d_max)``, or the top row for the surface), but across the whole box width rather than
only over the tunnel, so the settlement trough shows its width; the band over the tunnel
that the series' ``layer_settlement_m`` averages is shaded. Positions are those of the dump
at the leak start and the dump nearest each moment. Disks that went into the tunnel have
no displacement: they are marked at the bottom of their panel ("lost").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.coupling.leakage.monitor import is_surface_layer, layer_members
from cavein.coupling.report.run_data import DiskFrame, RunData
from cavein.coupling.report.style import MM, Drawing, moment_colors, moment_label, subplots


@dataclass(frozen=True)
class LayerProfile:
    """One layer at one moment: initial x (m) of its disks, their vertical displacement (m,
    NaN once lost), and whether each lies over the tunnel (the series' band)."""

    height_m: float
    time_s: float
    x: np.ndarray
    uy: np.ndarray
    over_tunnel: np.ndarray


def layer_ids(initial: DiskFrame, strata, height_m: float) -> np.ndarray:
    """Indices into ``initial`` of the disks of the layer ``height_m`` above the crown, across
    the box (:func:`cavein.coupling.leakage.monitor.layer_members`)."""
    band = np.abs(initial.x - strata.tunnel_geometry.cx) < strata.tunnel_geometry.radius
    return np.flatnonzero(layer_members(initial.x, initial.y, strata, height_m, band))


def layer_profiles(run: RunData, moments) -> list[list[LayerProfile]]:
    """``profiles[k][j]``: layer ``k`` of ``run.layer_heights_m`` at moment ``j``."""
    initial = run.first_dump()
    frames = [run.nearest_dump(m.time_s) for m in moments]
    ring = run.strata.tunnel_geometry
    profiles = []
    for height in run.layer_heights_m:
        picked = layer_ids(initial, run.strata, height)
        order = picked[np.argsort(initial.x[picked])]
        x0, y0, ids = initial.x[order], initial.y[order], initial.ids[order]
        over = np.abs(x0 - ring.cx) < ring.radius
        row = []
        for frame in frames:
            at = np.searchsorted(frame.ids, ids).clip(0, max(frame.ids.size - 1, 0))
            present = frame.ids[at] == ids if frame.ids.size else np.zeros(ids.size, bool)
            uy = np.where(present, frame.y[at] - y0, np.nan)
            row.append(LayerProfile(height, frame.time_s, x0, uy, over))
        profiles.append(row)
    return profiles


def monitoring_figure(run: RunData, moments):
    profiles = layer_profiles(run, moments)
    if not profiles:
        raise ValueError("the run has no monitoring layers (series metadata layer_heights_m is empty)")
    colours = moment_colors(len(moments))
    fig, axes = subplots(len(profiles), 1, figsize=(7.5, 1.9 * len(profiles) + 1.2), sharex=True,
                             squeeze=False, layout="constrained")
    axes = axes[:, 0]
    ring = run.strata.tunnel_geometry
    # The highest layer on top, as in the ground.
    for ax, row in zip(axes, profiles[::-1]):
        ax.axvspan((ring.cx - ring.radius) * MM, (ring.cx + ring.radius) * MM, color="0.92", zorder=0)
        ax.axhline(0.0, color="0.6", lw=0.8)
        lowest = min([np.nanmin(p.uy) for p in row if np.isfinite(p.uy).any()] + [0.0]) * MM
        for colour, moment, profile in zip(colours, moments, row):
            ax.plot(profile.x * MM, profile.uy * MM, color=colour, lw=1.2, marker=".", ms=3,
                    label=f"{moment_label(moment)} (t = {profile.time_s:.3f} s)")
            lost = ~np.isfinite(profile.uy)
            if lost.any():
                ax.plot(profile.x[lost] * MM, np.full(lost.sum(), lowest * 1.1 - 0.2), "x", color=colour, ms=5)
        ax.set_ylabel("uy (mm)")
        surface = ": the surface" if is_surface_layer(row[0].height_m, run.strata) else ""
        ax.set_title(f"layer {row[0].height_m * MM:.0f} mm above the crown{surface} ({row[0].x.size} disks; "
                     "x at the bottom: lost into the tunnel)", fontsize=9, loc="left")
    axes[-1].set_xlabel("x at the leak start (mm)")
    axes[-1].set_xlim(0.0, run.strata.domain.width * MM)
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return Drawing(fig, 11, "monitoring_layers", "Vertical displacement of the monitoring layers "
                "(grey band: over the tunnel, the series' layer average)")
