"""Regression on the shipped case: bit-close over a measured horizon, statistics beyond it.

The case, its shipped bed and every reference are described in ``regression_case.py``;
``tests/data/regression/reference.json`` holds what was measured (horizon, seed-to-seed
spread, sensitivities) and when. Regenerate them when the physics changes on purpose::

    python tests/regression_case.py --regenerate
"""
from __future__ import annotations

import pytest

import regression_case as case


@pytest.fixture(scope="module")
def reference():
    return case.load_reference()


def test_the_shipped_bed_is_the_case_bed():
    problem = case.check_bed_matches(case.case_config())
    assert problem is None, problem


def test_positions_match_the_references_over_the_horizon(tmp_path, reference):
    config = case.horizon_config()
    cache = tmp_path / "beds"
    case.install_bed(cache, config)
    produced = {p.name: p for p in case.dumps_by_step(case.run_case(tmp_path / "run", cache, config))}
    references = case.dumps_by_step(case.CASE)
    assert [p.name for p in references] == reference["horizon"]["dumps"] and len(references) >= 2
    for old in references:
        # A host's last-bit difference (OpenBLAS kernels in the flow solve) grows more
        # slowly than the 1e-12 m move that measured this horizon.
        assert case.largest_shift(produced[old.name], old) <= case.POSITION_TOLERANCE, old.name


def failures_from_the_shipped_bed(tmp_path, reference, **options):
    """Run the case from the shipped bed (``options`` go to ``run_case``); its statistics and
    what of them lies outside the ensemble's spread."""
    config = case.case_config()
    cache = tmp_path / "beds"
    case.install_bed(cache, config)
    stats = case.case_statistics(case.run_case(tmp_path / "run", cache, config, **options))
    return stats, case.compare(stats, reference["reference"], reference["tolerance_spread"], case.FLOORS)


def test_statistics_match_the_references_beyond_the_horizon(tmp_path, reference):
    stats, failures = failures_from_the_shipped_bed(tmp_path, reference)
    assert not failures, failures
    assert stats["inrush_count"] > 0 and stats["bonds_broken"] > 0


@pytest.mark.mpi
def test_two_ranks_lie_within_the_ensemble(tmp_path, reference):
    # Two ranks sum forces in another order: from the first steps a run on 2 ranks is
    # another member of the chaotic ensemble of the shipped bed, and is compared as one.
    stats, failures = failures_from_the_shipped_bed(tmp_path, reference, ranks=2)
    assert not failures, failures
    assert stats["inrush_count"] > 0


@pytest.mark.mpi
@pytest.mark.long
@pytest.mark.parametrize("ranks", [4, 8])
def test_more_ranks_than_cores_lie_within_the_ensemble(tmp_path, reference, ranks):
    # Oversubscribed on a 2-core host (issue 18, 3): the domain is cut in 4 or 8, the forces
    # are summed in yet other orders, and disks cross more subdomain boundaries; the
    # statistics must still be those of one rank.
    stats, failures = failures_from_the_shipped_bed(tmp_path, reference, ranks=ranks)
    assert not failures, failures
    assert stats["inrush_count"] > 0 and stats["bonds_broken"] > 0


def test_a_fresh_bed_lies_within_the_seed_spread(tmp_path, reference):
    from cavein.coupling.strata.bed import build_bed

    bed = build_bed(case.case_config().strata, tmp_path)
    failures = case.compare_beds(case.bed_statistics(bed), reference["bed_reference"], reference["bed_spread"])
    assert not failures, failures


@pytest.mark.long
def test_the_statistics_catch_a_change_of_the_physics(tmp_path, reference):
    # The same shipped bed, half the pore pressure handed to the drag fix: caught by the
    # drag, the bottom loads and the porosity change (reference.json records what
    # each change failed on; friction 0.6 instead of 0.8 in the leakage is not caught in
    # 0.2 s of this case: every statistic stayed within 1.4 standard deviations).
    _, failures = failures_from_the_shipped_bed(tmp_path, reference, drag=0.5)
    assert failures
