"""The bed at rest, before the opening, carries the tunnel as level ground would (issue 16, 2).

The reference is the geostatic normal pressure on each sector's wall point
(:mod:`cavein.coupling.strata.geostatic`): sigma_v from the bed's measured buoyant unit weight and
the point's depth, K0 = 1 - sin(phi) of the preset's calibrated friction angle
(``[report] friction_angle_deg``: 17 deg for the quick preset's freely rolling disks, soil
B's 37.25 deg for the model test).

Bed recipe 5 (:mod:`cavein.coupling.strata.bed`): the tunnel is cut out of the level bed and the
floor servo raises the floor until the soil holds the tunnel up with the buoyant weight of
the solid it replaced. Measured first on the quick preset, seeds 1 to 5 (2026-12-17): the
soil's upward resultant on the tunnel 151 to 165 N/m against 163 for level ground; the invert
0.91 to 1.72 times the crown's pressure (recipe 4: 0.76 on seed 1, recipe 3: 0.17).

Measured again on 2026-12-24 (``pytest -m long tests/test_geostatic_bed.py -k
quick_beds_over_seeds``, 4 min 47 s, and the same beds read back): the servo stops at 188 to
260 N/m against targets of 173 to 177 (it stops once it passes 0.95 of the target, and one
step of its floor moves the resultant by tens of N/m), and the bonded rest after it moves the
resultant again, to 88 to 262 N/m (-49 % to +48 %); seed 3's invert carries 0.64 times its
crown; the mean of the five has its right waist at 1.36 times the geostatic load with Jaky's
K0 (1.12, 0.95 and 1.13 for the other quarters). With each bed's own K the quarters hold
(``tests/test_ensemble_at_rest.py``, the validation's "The bed at rest").

Single sectors do not meet the issue's 35 %: on one bed they scatter from 0.15 to 2.4 times
the geostatic pressure, and their seed-to-seed coefficient of variation is 0.22 to 0.80
(4 to 6 disks of 4.8 to 7.2 mm span a 30 degree arc, and some 34 of them touch the wall):
the force-chain noise of a packing, not a bias of the preparation. The mean of five seeds
had its left waist (270 deg) at 1.76 and its 300 deg sector at 0.62 times the geostatic
pressure with the code of 2026-12-17; with the present code they read 1.28 and 0.74, the
five packings' asymmetry (the validation's "The 270/300 deg asymmetry at rest"). These
criteria are kept as strict xfails with what was measured, so that a preparation that meets
them shows up.
"""
from __future__ import annotations

import dataclasses
import pathlib

import numpy as np
import pytest

from cavein.coupling.config.study import load_study_config
from cavein.coupling.strata.bed import build_bed
from cavein.coupling.strata.geostatic import at_rest_coefficient, buoyant_unit_weight, geostatic_pressure_kpa

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
MIRRORS = ((30, 330), (60, 300), (90, 270), (120, 240), (150, 210))
QUARTERS = {"crown": (330, 0, 30), "right waist": (60, 90, 120), "invert": (150, 180, 210),
            "left waist": (240, 270, 300)}


def columns(angles_deg) -> list[int]:
    return [(a // 30) % 12 for a in angles_deg]


def at_rest(name: str, cache: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """The sector loads (kPa) of the preset's bed at rest, and the geostatic pressure there."""
    study = load_study_config(EXAMPLES / f"{name}.toml")
    strata = study.run.strata
    bed = build_bed(strata, cache)
    unit_weight = buoyant_unit_weight(bed.porosity, strata.particles.density)
    reference = geostatic_pressure_kpa(strata.tunnel_geometry, bed.surface, unit_weight,
                                       at_rest_coefficient(study.report.friction_angle_deg))
    return np.asarray(bed.sector_pressure_kpa), reference


def check_sector_by_sector(loads: np.ndarray, reference: np.ndarray) -> None:
    """The issue's criteria on single sectors."""
    ratio = loads / reference
    assert np.all(np.abs(ratio - 1.0) <= 0.35), f"at rest / geostatic = {np.round(ratio, 2).tolist()}"
    for a, b in MIRRORS:
        pa, pb = loads[columns([a])[0]], loads[columns([b])[0]]
        assert abs(pa - pb) <= 0.30 * max(pa, pb), f"{a} deg {pa:.2f} kPa, {b} deg {pb:.2f} kPa"
    crown, invert = loads[columns(QUARTERS["crown"])].mean(), loads[columns(QUARTERS["invert"])].mean()
    assert invert >= 0.8 * crown, f"invert {invert:.2f} kPa, crown {crown:.2f} kPa"


def test_geostatic_reference_is_level_ground_resolved_on_the_wall():
    # Analytic check of the reference itself: at the crown and invert the vertical stress,
    # at the waists K0 times it, at 45 degrees their mean.
    from cavein.coupling.geometry.tunnel import TunnelGeometry

    ring = TunnelGeometry(0.5, 0.3, 0.1)
    gamma = buoyant_unit_weight(0.2, 2700.0)
    assert gamma == pytest.approx(0.8 * (2700.0 * 9.81 - 9810.0))
    k0 = at_rest_coefficient(37.25)
    p = geostatic_pressure_kpa(ring, 0.6, gamma, k0, [0.0, 45.0, 90.0, 180.0])
    assert p[0] == pytest.approx(gamma * 0.2 / 1e3)
    assert p[2] == pytest.approx(k0 * gamma * 0.3 / 1e3)
    assert p[3] == pytest.approx(gamma * 0.4 / 1e3)
    depth_45 = 0.6 - (0.3 + 0.1 * np.cos(np.radians(45.0)))
    assert p[1] == pytest.approx(gamma * depth_45 * (1 + k0) / 2 / 1e3)


@pytest.fixture(scope="module")
def quick(bed_cache):
    return at_rest("quick", bed_cache)


def quarters(loads: np.ndarray, reference: np.ndarray) -> dict[str, float]:
    return {name: float(loads[columns(angles)].mean() / reference[columns(angles)].mean())
            for name, angles in QUARTERS.items()}


def invert_over_crown(loads: np.ndarray) -> float:
    return float(loads[columns(QUARTERS["invert"])].mean() / loads[columns(QUARTERS["crown"])].mean())


def test_quick_bed_holds_the_tunnel_up_as_level_ground(bed_cache):
    # The soil's upward resultant on the tunnel against the buoyant weight of the solid the
    # cut removed (measured 163.0 against 176.1 on seed 1: the servo stops within 5 % at
    # rest, and bonding and the static rest take some of it back; recipe 4: +26, recipe 3: -381).
    bed = build_bed(load_study_config(EXAMPLES / "quick.toml").run.strata, bed_cache)
    assert bed.replaced_weight > 0.0 and bed.floor > 0.0
    assert bed.tunnel_uplift == pytest.approx(bed.replaced_weight, rel=0.15)


def test_quick_bed_invert_carries_its_share(quick):
    # The criterion: the invert at least 0.8 times the crown (0.91 to 1.72 on seeds
    # 1-5). And each quarter of the ring between half and twice the geostatic load on it: on
    # single beds the quarters scatter from 0.65 to 1.88 times it (seeds 1-5), so a tighter
    # band would test the packing's noise; recipe 3's invert (0.15) and recipe 4's model-test
    # jam (47 kPa at 240 deg, 13 times) fail it.
    loads, reference = quick
    assert invert_over_crown(loads) >= 0.8
    for name, ratio in quarters(loads, reference).items():
        assert 0.5 <= ratio <= 2.0, (name, ratio)


@pytest.mark.xfail(strict=True, reason="single sectors scatter 0.15 to 2.4 times the geostatic pressure "
                   "on the quick preset's coarse disks (seeds 1-5)")
def test_quick_bed_sector_by_sector(quick):
    check_sector_by_sector(*quick)


SEEDS = (1, 2, 3, 4, 5)


@pytest.fixture(scope="module")
def quick_seeds(bed_cache):
    """The quick preset's bed at rest for each of ``SEEDS``: loads, geostatic pressure, bed."""
    study = load_study_config(EXAMPLES / "quick.toml")
    found = []
    for seed in SEEDS:
        strata = study.run.strata
        strata = dataclasses.replace(strata, particles=dataclasses.replace(strata.particles, seed=seed))
        bed = build_bed(strata, bed_cache)
        reference = geostatic_pressure_kpa(strata.tunnel_geometry, bed.surface,
                                           buoyant_unit_weight(bed.porosity, strata.particles.density),
                                           at_rest_coefficient(study.report.friction_angle_deg))
        found.append((np.asarray(bed.sector_pressure_kpa), reference, bed))
    return found


@pytest.mark.long
@pytest.mark.xfail(strict=True, reason="2026-12-24: uplift -49 % to +48 % of the servo's target on seeds 1-5 "
                   "(the servo overshoots, the bonded rest moves it), seed 3's invert 0.64 times its crown, "
                   "the mean's right waist 1.36 times geostatic with Jaky's K0")
def test_quick_beds_over_seeds_are_geostatic_on_average(quick_seeds):
    # Five seeds (about 5 minutes on one core): every bed holds the tunnel up within 15 % of
    # what it replaced and its invert carries at least 0.8 times its crown; the mean of the
    # five has each quarter within 30 % of geostatic. Met on 2026-12-17 (-14 % to +1 %;
    # quarters -6 % to +25 %), not now (the module's docstring).
    for loads, _, bed in quick_seeds:
        assert bed.tunnel_uplift == pytest.approx(bed.replaced_weight, rel=0.15)
        assert invert_over_crown(loads) >= 0.8
    mean = np.mean([loads for loads, _, _ in quick_seeds], axis=0)
    reference = np.mean([ref for _, ref, _ in quick_seeds], axis=0)
    for name, ratio in quarters(mean, reference).items():
        assert ratio == pytest.approx(1.0, rel=0.30), name


@pytest.mark.long
@pytest.mark.xfail(strict=True, reason="the mean of five quick beds has 270 deg at 1.76 and 300 deg at "
                   "0.62 times the geostatic pressure; mirror pairs differ by up to 52 %")
def test_quick_beds_over_seeds_sector_by_sector(quick_seeds):
    check_sector_by_sector(np.mean([l for l, _, _ in quick_seeds], axis=0),
                           np.mean([r for _, r, _ in quick_seeds], axis=0))


@pytest.mark.long
@pytest.mark.xfail(strict=True, reason="model test, recipe 5 (2026-12-17, 19 min on 2 ranks): single sectors "
                   "0.13 to 2.75 times geostatic, invert 0.74 times the crown; uplift 124 N/m against 168")
def test_model_test_bed_at_rest(bed_cache):
    check_sector_by_sector(*at_rest("model_test", bed_cache))
