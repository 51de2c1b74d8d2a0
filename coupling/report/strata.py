"""Strata at the key moments: the disks with their caves (Fig. 8), the porosity of the flow
cells (Fig. 9) and the contact force chains (Fig. 10), one panel per moment.

Each panel shows the record nearest the moment in time (dumps and snapshots are written
every ``snapshot_every`` intervals, not every row), and says which time that is. The disks
are coloured in horizontal bands by where they were at the leak start, as the model tests
colour their sand, so the caves and the sagging of the strata above them read at a glance.
"""
from __future__ import annotations

import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection

from cavein.coupling.report.run_data import DiskFrame, RunData
from cavein.coupling.report.style import (MM, RASTER_ABOVE, Drawing, draw_tunnel, moment_label, panel_grid,
                                   strata_axes)

BANDS = 10  # horizontal colour bands over the box height
BAND_COLOURS = ("#d8b977", "#8c6d3f")
LOST_COLOUR = "#bbbbbb"
CHAIN_SHARE = 0.02  # contacts below this share of the largest normal force are left out
PANEL_IN = (4.2, 3.6)


def band_of(initial: DiskFrame, frame: DiskFrame, height: float) -> np.ndarray:
    """Colour band (0 .. BANDS-1) of each disk of ``frame`` by its elevation in ``initial``;
    -1 for disks that were not there.

    Examples
    --------
    >>> f0 = DiskFrame(0, 0.0, np.array([1, 2]), np.zeros(2), np.array([0.05, 0.95]), np.ones(2))
    >>> f1 = DiskFrame(9, 0.1, np.array([2, 5]), np.zeros(2), np.zeros(2), np.ones(2))
    >>> band_of(f0, f1, 1.0).tolist()
    [9, -1]
    """
    at = np.searchsorted(initial.ids, frame.ids).clip(0, initial.ids.size - 1)
    found = initial.ids[at] == frame.ids
    band = np.clip((initial.y[at] / height * BANDS).astype(int), 0, BANDS - 1)
    return np.where(found, band, -1)


def draw_disks(ax, frame: DiskFrame, bands: np.ndarray):
    colours = np.array([LOST_COLOUR] + [BAND_COLOURS[k % 2] for k in range(BANDS)])
    disks = EllipseCollection(2 * frame.radius * MM, 2 * frame.radius * MM, np.zeros(frame.ids.size),
                              units="xy", offsets=np.column_stack([frame.x, frame.y]) * MM,
                              offset_transform=ax.transData, facecolors=colours[bands + 1],
                              edgecolors="none")
    disks.set_rasterized(frame.ids.size > RASTER_ABOVE)
    ax.add_collection(disks)
    return disks


def strata_figure(run: RunData, moments):
    """Fig. 8: the disks at each moment, banded by their elevation at the leak start."""
    initial = run.first_dump()
    fig, axes = panel_grid(len(moments), PANEL_IN)
    for ax, moment in zip(axes, moments):
        frame = run.nearest_dump(moment.time_s)
        draw_disks(ax, frame, band_of(initial, frame, run.strata.domain.height))
        draw_tunnel(ax, run.strata)
        strata_axes(ax, run.strata)
        ax.set_title(f"{moment_label(moment)}\ndisks at t = {frame.time_s:.3f} s "
                     f"({initial.ids.size - frame.ids.size} lost)", fontsize=9)
    return Drawing(fig, 8, "strata", "Strata and soil caves at the key moments "
                "(disks banded by their height at the leak start; red: opening)")


def porosity_figure(run: RunData, moments):
    """Fig. 9: the area porosity of the flow cells at each moment (one colour scale)."""
    snapshots = [run.nearest_snapshot(m.time_s) for m in moments]
    values = np.concatenate([s.fields["porosity"][np.isfinite(s.fields["porosity"])] for s in snapshots])
    low, high = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
    fig, axes = panel_grid(len(moments), PANEL_IN)
    image = None
    for ax, moment, snap in zip(axes, moments, snapshots):
        g = snap.grid
        extent = np.array([g.x0, g.x0 + g.nx * g.dx, g.y0, g.y0 + g.ny * g.dy]) * MM
        image = ax.imshow(snap.fields["porosity"], origin="lower", extent=extent, vmin=low, vmax=high,
                          cmap="viridis", interpolation="nearest")
        draw_tunnel(ax, run.strata, color="white")
        strata_axes(ax, run.strata)
        ax.set_title(f"{moment_label(moment)}\ncells at t = {snap.time_s:.3f} s", fontsize=9)
    fig.colorbar(image, ax=axes, shrink=0.8, label="area porosity of the cell's soil (-)")
    return Drawing(fig, 9, "porosity", "Porosity of the flow cells at the key moments")


def chain_segments(snapshot) -> tuple[np.ndarray, np.ndarray]:
    """Contact segments (mm, shape (n, 2, 2)) and their normal forces (N/m), compressive
    contacts above :data:`CHAIN_SHARE` of the largest force only."""
    c = snapshot.contacts
    if len(c) == 0:
        return np.zeros((0, 2, 2)), np.zeros(0)
    keep = c.fn > CHAIN_SHARE * max(float(c.fn.max()), 0.0)
    segments = np.stack([np.column_stack([c.xi, c.yi]), np.column_stack([c.xj, c.yj])], axis=1)[keep] * MM
    return segments, c.fn[keep]


def chains_figure(run: RunData, moments):
    """Fig. 10: the contact network at each moment, line width in proportion to fn."""
    snapshots = [run.nearest_snapshot(m.time_s) for m in moments]
    drawn = [chain_segments(s) for s in snapshots]
    largest = max([float(fn.max()) for _, fn in drawn if fn.size] or [1.0])
    fig, axes = panel_grid(len(moments), PANEL_IN)
    for ax, moment, snap, (segments, fn) in zip(axes, moments, snapshots, drawn):
        lines = LineCollection(segments, linewidths=0.1 + 2.5 * fn / largest, colors="k", capstyle="round")
        lines.set_rasterized(fn.size > RASTER_ABOVE)
        ax.add_collection(lines)
        draw_tunnel(ax, run.strata)
        strata_axes(ax, run.strata)
        ax.set_title(f"{moment_label(moment)}\ncontacts at t = {snap.time_s:.3f} s "
                     f"(max fn {fn.max() if fn.size else 0:.3g} N/m)", fontsize=9)
    return Drawing(fig, 10, "force_chains", f"Contact force chains at the key moments (line width "
                f"~ normal force; widest {largest:.3g} N/m; below {CHAIN_SHARE:.0%} of it not drawn)")
