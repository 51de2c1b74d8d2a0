"""The bed at rest, before the opening: the 12 sector loads against the geostatic pressure.

The loads are the bed's own (``bed.json``, carried into the run's series metadata as
``bed``); the reference is :func:`cavein.coupling.strata.geostatic.geostatic_pressure_kpa` for the
bed's measured porosity and surface, with the bed's own K = sigma_h / sigma_v measured in its
free field (:mod:`cavein.coupling.strata.free_field`): the geostatic state is that of the same
ground without the tunnel. Jaky's K0 = 1 - sin(phi) of the soil's calibrated friction angle
(``[report] friction_angle_deg``) is drawn beside it, and is the reference of a bed record
from before K was kept. Numbered 6 after the paper's Fig. 6, the 12 monitoring points these
loads are taken on.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from cavein.coupling.report.run_data import RunData
from cavein.coupling.report.style import Drawing
from cavein.coupling.strata.geostatic import at_rest_coefficient, buoyant_unit_weight, geostatic_pressure_kpa
from cavein.structural.angles import SECTOR_ANGLES

TOLERANCE = 0.35
"""The band drawn around the geostatic curve: the at-rest test's 35 %."""


def at_rest_reference(run: RunData, friction_angle_deg: float) -> tuple[np.ndarray, np.ndarray, dict]:
    """The at-rest sector loads (kPa), the geostatic pressure at the sector centres (kPa) and
    the numbers the reference was made from (``k`` the K it used, ``k_source`` whose, ``k0``
    Jaky's)."""
    bed = run.bed
    if bed is None:
        raise ValueError(f"{run.folder / 'series.h5'} carries no bed record (a run from before it was kept)")
    unit_weight = buoyant_unit_weight(bed["porosity"], run.strata.particles.density)
    k0 = at_rest_coefficient(friction_angle_deg)
    measured = bed.get("lateral_stress_ratio")
    k, source = (k0, "Jaky") if measured is None else (float(measured), "free field")
    reference = geostatic_pressure_kpa(run.strata.tunnel_geometry, bed["surface_m"], unit_weight, k)
    numbers = dict(unit_weight=unit_weight, k0=k0, k=k, k_source=source, surface=bed["surface_m"],
                   porosity=bed["porosity"])
    return np.asarray(bed["sector_pressure_kpa"], dtype=float), reference, numbers


def at_rest_figure(run: RunData, friction_angle_deg: float):
    """Fig. 6: the at-rest sector pressures with the geostatic curve and its 35 % band."""
    loads, _, numbers = at_rest_reference(run, friction_angle_deg)
    angles = np.linspace(0.0, 360.0, 361)
    curve = geostatic_pressure_kpa(run.strata.tunnel_geometry, numbers["surface"], numbers["unit_weight"],
                                   numbers["k"], angles)
    jaky = geostatic_pressure_kpa(run.strata.tunnel_geometry, numbers["surface"], numbers["unit_weight"],
                                  numbers["k0"], angles)
    fig, ax = plt.subplots(figsize=(8.0, 4.6), layout="constrained")
    ax.fill_between(angles, (1 - TOLERANCE) * curve, (1 + TOLERANCE) * curve, color="0.85",
                    label=f"geostatic ± {TOLERANCE:.0%}")
    own = "the bed's free field" if numbers["k_source"] == "free field" else "Jaky's"
    ax.plot(angles, curve, color="k", lw=1.5,
            label=f"geostatic: γ' = {numbers['unit_weight'] / 1e3:.2f} kN/m³, K = {numbers['k']:.3f} ({own})")
    if numbers["k_source"] == "free field":
        ax.plot(angles, jaky, color="k", lw=1.0, ls="--",
                label=f"geostatic with Jaky's K0 = 1 - sin φ = {numbers['k0']:.3f} (φ = {friction_angle_deg:g}°)")
    ax.plot(SECTOR_ANGLES, loads, "o", color="tab:red", ms=7, label="sector loads of the bed at rest")
    ax.set_xticks(SECTOR_ANGLES)
    ax.set_xlim(-10.0, 340.0)
    ax.set_ylim(0.0, 1.1 * max(float(np.max(loads)), float(np.max(curve)) * (1 + TOLERANCE)))
    ax.set_xlabel("sector centre (degrees from the crown, clockwise)")
    ax.set_ylabel("normal pressure (kPa)")
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"porosity {numbers['porosity']:.3f}, surface at {numbers['surface'] * 1e3:.1f} mm; "
                 "the pressure normal to the wall is σv cos²θ + K σv sin²θ", fontsize=9, loc="left")
    return Drawing(fig, 6, "at_rest_loads", "Earth pressure on the 12 monitoring sectors of the bed at rest, "
                   "before the opening, against the geostatic pressure")
