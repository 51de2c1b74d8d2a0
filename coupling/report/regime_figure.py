"""The regime figure of a strength map: what a leak did against the bond strength.

Three panels share the bond strength axis (log, N; the face number on top): the inrush at
the end (kg/m), the largest crown impact read both ways (the mean of the 330, 0 and 30 deg
sectors, and the largest single crown sector, kPa, with that sector's load before the impact)
with the paper's 18.68 kPa, and the share
of the falling soil still bonded. Each case's marker says its regime (``face stands``,
``erosion stops``, ``blocks``, ``grain rain``; :func:`cavein.coupling.study.strength_map.regime`); cases whose strata
follow the paper's sequence are ringed.

Examples
--------
>>> import tempfile
>>> rows = [{"name": "a", "bond": "8 N", "face_number": 4.6, "regime": "blocks", "inrush_kg_per_m": {"2": 9.0},
...          "impacts": [{"crown_mean_peak_kpa": 6.0, "sector_peak_kpa": 15.0, "falling_bonded_share": 0.8}],
...          "paper_sequence": True},
...         {"name": "b", "bond": "54 N", "face_number": 31.4, "regime": "face stands", "inrush_kg_per_m": {"2": 0.1},
...          "impacts": [], "paper_sequence": False}]
>>> regime_figure(rows, pathlib.Path(tempfile.mkdtemp()) / "map").name
'map.png'
"""
from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.ticker import FuncFormatter, NullFormatter

from cavein.coupling.report.style import subplots

PAPER_THIRD_IMPACT_KPA = 18.68
MARKERS = {"face stands": ("s", "0.35"), "erosion stops": ("D", "C1"), "blocks": ("o", "C3"), "grain rain": ("^", "C0")}


def _strength_n(bond: str) -> float | None:
    parts = bond.split()
    return float(parts[0]) if len(parts) == 2 and parts[1] == "N" else None


def _last_inrush(row: dict) -> float:
    values = [v for v in row["inrush_kg_per_m"].values() if v is not None]
    return float(values[-1]) if values else np.nan


def within_one_decade(values) -> bool:
    """Whether positive ``values`` lie within one decade, between two powers of ten: a log
    axis over them has no labelled major tick, so its minor ticks carry the numbers.

    Examples
    --------
    >>> within_one_decade([30.3, 41.5]), within_one_decade([0.08, 18.3])
    (True, False)
    """
    finite = [v for v in values if np.isfinite(v) and v > 0]
    return bool(finite) and bool(np.floor(np.log10(min(finite))) == np.floor(np.log10(max(finite))))


def regime_figure(rows: list[dict], stem: pathlib.Path) -> pathlib.Path:
    """Draw the map's rows (``strength_map.json``'s cases) into ``stem.png`` and ``.svg``."""
    fig, (inrush_ax, impact_ax, share_ax) = subplots(3, 1, figsize=(7.5, 9.0), sharex=True, layout="constrained")
    drawn = [r for r in rows if _strength_n(r["bond"]) is not None]
    for row in drawn:
        strength = _strength_n(row["bond"])
        marker, colour = MARKERS.get(row["regime"], ("x", "k"))
        ring = dict(markeredgecolor="k", markeredgewidth=2.0) if row.get("paper_sequence") else {}
        inrush_ax.plot([strength], [max(_last_inrush(row), 1e-3)], marker, color=colour, ms=9, **ring)
        impacts = row["impacts"]
        if impacts:
            mean_peak = max(i["crown_mean_peak_kpa"] for i in impacts)
            largest = max(impacts, key=lambda i: i["sector_peak_kpa"])
            sector_peak = largest["sector_peak_kpa"]
            impact_ax.plot([strength, strength], [mean_peak, sector_peak], "-", color=colour, lw=1)
            before = largest.get("sector_before_kpa")
            if before is not None and np.isfinite(before):
                impact_ax.plot([strength], [before], "_", color=colour, ms=14, mew=2)
            impact_ax.plot([strength], [mean_peak], marker, color=colour, ms=9, **ring)
            impact_ax.plot([strength], [sector_peak], marker, color=colour, ms=9, mfc="none")
            shares = [i.get("falling_bonded_share") for i in impacts if i.get("falling_bonded_share") is not None]
            if shares:
                share_ax.plot([strength], [max(shares)], marker, color=colour, ms=9, **ring)
    for name, (marker, colour) in MARKERS.items():
        inrush_ax.plot([], [], marker, color=colour, label=name)
    if any(row["regime"] not in MARKERS for row in drawn):
        inrush_ax.plot([], [], "x", color="k", label="unfinished (inrush so far)")
    inrush_ax.plot([], [], "o", color="w", markeredgecolor="k", markeredgewidth=2.0, label="the paper's sequence")
    if drawn:
        inrush_ax.set(xscale="log", yscale="log")
        plain = FuncFormatter(lambda value, _: f"{value:g}")
        inrush_ax.xaxis.set_major_formatter(plain)
        inrush_ax.xaxis.set_minor_formatter(plain)
        inrush_ax.yaxis.set_major_formatter(plain)
        one_decade = within_one_decade([_last_inrush(r) for r in drawn])
        inrush_ax.yaxis.set_minor_formatter(plain if one_decade else NullFormatter())
    else:
        inrush_ax.text(0.5, 0.5, "no case with a bond strength in N", ha="center", transform=inrush_ax.transAxes)
    inrush_ax.set(ylabel="inrush at the end (kg/m)")
    inrush_ax.legend(loc="best", fontsize=8)
    impact_ax.axhline(PAPER_THIRD_IMPACT_KPA, color="k", ls="--", lw=0.8)
    impact_ax.text(0.02, PAPER_THIRD_IMPACT_KPA, " paper, third impact", va="bottom", fontsize=8,
                   transform=impact_ax.get_yaxis_transform())
    impact_ax.set(ylabel="largest crown impact (kPa)\nfilled: mean of 330/0/30 deg, open: one sector,\n"
                         "dash: that sector's load before it")
    share_ax.set(xlabel="bond strength, tensile = shear (N per bond)", ylabel="falling soil still bonded",
                 ylim=(-0.05, 1.05))
    numbers = [(r["face_number"], _strength_n(r["bond"])) for r in drawn if r.get("face_number")]
    if len(numbers) >= 2:
        ratio = float(np.median([f / s for f, s in numbers]))
        top = inrush_ax.secondary_xaxis("top", functions=(lambda s: s * ratio, lambda f: f / ratio))
        top.set_xlabel("face number: bond strength / seepage force on a face disk")
        top.xaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
        top.xaxis.set_minor_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    stem = pathlib.Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(stem.with_suffix(".png"), dpi=150)
    fig.savefig(stem.with_suffix(".svg"))
    return stem.with_suffix(".png")
