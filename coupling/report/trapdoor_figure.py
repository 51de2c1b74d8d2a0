"""The trapdoor benchmark's figure: the door's load over the overburden against its
displacement over its width, one curve per H/B, with Terzaghi's arching for K = K0 and
K = 1 (:mod:`cavein.coupling.strata.arching`) as the band each curve's minimum is judged against."""
from __future__ import annotations

import pathlib

import numpy as np

from cavein.coupling.report.style import Drawing, save, subplots
from cavein.coupling.strata.arching import load_ratio


def trapdoor_figure(results: list[dict], friction_angle_deg: float, out_dir: pathlib.Path) -> pathlib.Path:
    """``results``: :meth:`cavein.coupling.strata.trapdoor.TrapdoorResult.to_dict` of each H/B."""
    k0 = 1.0 - np.sin(np.radians(friction_angle_deg))
    fig, (curve_ax, min_ax) = subplots(1, 2, figsize=(11.0, 4.4))
    for k, r in enumerate(results):
        ratio = np.asarray(r["load_N_per_m"]) / r["overburden"]
        curve_ax.plot(np.asarray(r["displacement_m"]) / r["door_width"] * 100, ratio, color=f"C{k}", lw=1.2,
                      label=f"H/B = {r['depth_over_width']:.2f} ({r['atoms']} disks)")
        for kk, ls in ((1.0, "--"), (k0, ":")):
            curve_ax.axhline(load_ratio(r["depth_over_width"], friction_angle_deg, kk), color=f"C{k}", ls=ls, lw=0.9)
    curve_ax.set(xlabel="door displacement δ / B (%)", ylabel="door load / overburden γHB",
                 title=f"dashed: Terzaghi K = 1, dotted: K0 = {k0:.2f} (φ = {friction_angle_deg:.1f}°)")
    curve_ax.set_ylim(bottom=0.0)
    curve_ax.legend(fontsize=8)
    depth = np.linspace(0.2, 3.5, 100)
    min_ax.fill_between(depth, [0.6 * load_ratio(h, friction_angle_deg, 1.0) for h in depth],
                        [1.4 * load_ratio(h, friction_angle_deg, k0) for h in depth], color="0.88",
                        label="K0..1 band widened by 40 %")
    min_ax.plot(depth, [load_ratio(h, friction_angle_deg, 1.0) for h in depth], "k--", label="Terzaghi K = 1")
    min_ax.plot(depth, [load_ratio(h, friction_angle_deg, k0) for h in depth], "k:", label=f"Terzaghi K0 = {k0:.2f}")
    min_ax.plot([r["depth_over_width"] for r in results], [r["minimum_ratio"] for r in results], "o",
                color="tab:red", label="DEM minimum")
    min_ax.set(xlabel="H / B", ylabel="minimum load ratio", title="the minimum against Terzaghi's arching")
    min_ax.set_ylim(bottom=0.0)
    min_ax.legend(fontsize=8)
    drawing = Drawing(fig, 20, "trapdoor", "Trapdoor benchmark: load on a slowly lowered door under dry disks "
                      "of the model test")
    return save(drawing, out_dir).png
