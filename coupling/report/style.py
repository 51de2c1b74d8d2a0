"""What every report figure shares: the Figure record, saving, panel grids, labels, the tunnel.

Figures are matplotlib ``Figure`` objects made without pyplot (:func:`subplots`): drawing
a report needs no display and never selects or changes the backend, so a notebook that
imports cavein keeps its own. They are saved as PNG (150 dpi) and SVG. Layers with
thousands of disks or contacts are rasterized inside the SVG, so the vector file stays
small while axes and text stay vector.
"""
from __future__ import annotations

import math
import pathlib
import textwrap
from dataclasses import dataclass

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure as MatplotlibFigure

from cavein.coupling.leakage.moments import KeyMoment
from cavein.coupling.output.atomic import disk_full_names
from cavein.coupling.output.manifest import note

DPI = 150
MM = 1e3  # m -> mm for the axes
RASTER_ABOVE = 500  # artists with more elements than this are rasterized in the SVG
KIND_WORDS = {"leak_start": "leak start", "arch_formed": "arch formed", "arch_failed": "arch failed",
              "end_of_run": "end of run",
              "impact": "impact"}


def subplots(nrows: int = 1, ncols: int = 1, *, figsize, layout: str = "constrained", **kwargs):
    """A figure and its axes as ``pyplot.subplots`` gives them, but not registered with pyplot.

    Examples
    --------
    >>> fig, axes = subplots(2, 1, figsize=(4.0, 3.0), sharex=True)
    >>> type(fig).__name__, len(axes), fig.get_layout_engine().__class__.__name__
    ('Figure', 2, 'ConstrainedLayoutEngine')
    """
    fig = MatplotlibFigure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **kwargs)


@dataclass(frozen=True)
class Figure:
    """One saved report figure: the paper's figure ``number``, its title and its two files."""

    number: int
    title: str
    png: pathlib.Path
    vector: pathlib.Path


@dataclass
class Drawing:
    """A drawn, not yet saved figure: the matplotlib figure and what :func:`save` names it."""

    fig: object
    number: int
    slug: str
    title: str


def save(drawing: Drawing, out_dir: pathlib.Path) -> Figure:
    """Write the drawing as ``figNN_slug.png`` and ``.svg`` in ``out_dir``.

    Examples
    --------
    >>> import tempfile
    >>> fig, ax = subplots(figsize=(4.0, 3.0))
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> saved = save(Drawing(fig, 12, "loads", "Sector loads"), pathlib.Path(tempfile.mkdtemp()))
    >>> saved.png.name, saved.vector.suffix, saved.png.stat().st_size > 1000
    ('fig12_loads.png', '.svg', True)
    """
    fig, number = drawing.fig, drawing.number
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # About nine bold 12-point characters to the inch: wrap rather than run off the figure.
    width = max(30, int(fig.get_figwidth() * 9))
    fig.suptitle(textwrap.fill(f"Fig. {number}. {drawing.title}", width), fontsize=12, fontweight="bold")
    png = out_dir / f"fig{number:02d}_{drawing.slug}.png"
    vector = png.with_suffix(".svg")
    with disk_full_names(png):
        fig.savefig(png, dpi=DPI)
    with disk_full_names(vector):
        fig.savefig(vector)
    note(png, vector)
    return Figure(number=number, title=drawing.title, png=png, vector=vector)


def panel_grid(count: int, panel_in: tuple[float, float], columns: int = 3, **kwargs):
    """A figure with ``count`` panels in rows of ``columns``; the axes as a flat list."""
    columns = max(1, min(columns, count))
    rows = math.ceil(count / columns)
    fig, axes = subplots(rows, columns, figsize=(panel_in[0] * columns, panel_in[1] * rows + 0.6),
                         squeeze=False, **kwargs)
    flat = list(axes.ravel())
    for ax in flat[count:]:
        ax.set_visible(False)
    return fig, flat[:count]


def moment_label(moment: KeyMoment) -> str:
    """``"moment 2: arch formed"`` (impacts are numbered among themselves)."""
    kind = KIND_WORDS.get(moment.kind, moment.kind)
    if moment.kind == "impact":
        kind = f"impact {moment.number - 3}" if moment.number > 3 else kind
    return f"moment {moment.number}: {kind}"


def moment_colors(count: int) -> list:
    """One distinct colour per moment, the same in every figure."""
    cmap = colormaps["tab10"]
    return [cmap(k % 10) for k in range(count)]


def draw_tunnel(ax, strata, color="0.25") -> None:
    """The tunnel wall (mm) with its opening drawn in red."""
    ring = strata.tunnel_geometry
    start, end = strata.opening_deg
    span = (end - start) % 360.0
    angles = np.linspace(0.0, 360.0, 361)
    x, y = ring.point(angles)
    ax.plot(x * MM, y * MM, color=color, lw=2.0, zorder=5)
    gap = start + np.linspace(0.0, span, 30)
    x, y = ring.point(gap)
    ax.plot(x * MM, y * MM, color="red", lw=3.0, zorder=6, solid_capstyle="butt")


def strata_axes(ax, strata) -> None:
    """Axes of a strata panel: the soil box in mm, equal scale."""
    ax.set_xlim(0.0, strata.domain.width * MM)
    ax.set_ylim(0.0, strata.domain.height * MM)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
