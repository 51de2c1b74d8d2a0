"""The bed's criteria on the ensemble (issue 29, 2): the quick preset's bed at rest on five
packing seeds, judged on the mean (:func:`cavein.coupling.study.ensemble_stats.bed_criteria`):
every quarter within 25 % of geostatic, each mirror pair within 30 % or within two standard
errors of its difference, the invert at least 0.8 times the crown. Geostatic is each bed's
own free field's (K = 0.79-0.86 on seeds 1-5, measured 2026-12-23; Jaky's K0 = 1 - sin 17 deg
= 0.71 puts the right waist quarter at 1.36). Only the bed at rest is
built (:mod:`cavein.coupling.study.bed_ensemble`): about 1.5 to 5 minutes a seed on the shared
2-core machine (2026-12-23), so the five are ``long``; the CI-short check is one seed's bed
of the tiny preset: its seed, its reference and the criteria's record (one tiny bed of 3-5 mm
disks has 2 disks on a 30 deg sector: its loads are not judged).
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

from cavein.coupling.config.study import load_study_config
from cavein.coupling.study.bed_ensemble import bed_member, with_seed
from cavein.coupling.study.ensemble_stats import at_rest_statistics, bed_criteria

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
SEEDS = (1, 2, 3, 4, 5)


def members(name: str, seeds, cache):
    study = load_study_config(EXAMPLES / f"{name}.toml")
    return [bed_member(study, seed, cache) for seed in seeds]


def test_tiny_bed_member_carries_its_seed_and_geostatic_reference(bed_cache):
    (member,) = members("tiny", (2,), bed_cache)
    study = load_study_config(EXAMPLES / "tiny.toml")
    assert member.seed == 2 and member.bed.key == with_seed(study, 2).run.strata.bed_key()
    assert member.bed.key != study.run.strata.bed_key()   # seed 1's
    # The geostatic pressure is largest at the invert and its two waists equal (a symmetric box).
    geo = member.geostatic_kpa
    assert np.argmax(geo) == 6 and geo[3] == pytest.approx(geo[9], rel=1e-12)
    stats = at_rest_statistics(member.loads_kpa[None, :], geo)
    assert stats.n == 1 and np.all(stats.std == 0.0)
    assert set(bed_criteria(stats)) >= {"quarters", "mirrors", "invert_over_crown", "holds"}


@pytest.mark.long
def test_quick_beds_meet_the_criteria_on_the_mean_of_five_seeds(bed_cache):
    found = members("quick", SEEDS, bed_cache)
    stats = at_rest_statistics([m.loads_kpa for m in found], [m.geostatic_kpa for m in found])
    criteria = bed_criteria(stats)
    assert criteria["invert_holds"], criteria["invert_over_crown"]
    for pair in criteria["mirrors"]:
        assert pair["holds"], pair
    for name, quarter in criteria["quarters"].items():
        assert quarter["holds"], (name, quarter)
