"""Key-moment detection on synthetic crown load histories with known peaks and minima."""
import doctest
import logging

import numpy as np
import pytest

import cavein.coupling.leakage.moments
from cavein.coupling.config.moments import MomentSettings, moment_settings_from_toml
from cavein.coupling.leakage.moments import KeyMoment, crown_pressure_kpa, detect_key_moments, find_key_moments

DT = 0.01  # s, the paper's coupling interval
TOLERANCE_S = 0.03  # three intervals
SECTOR_NOISE_KPA = 0.5  # per sector, independent: the crown mean of three carries 0.29 kPa
CROWN = [11, 0, 1]  # columns of the 330, 0, 30 degree sectors

# The paper's story: leak at 0.1 s, arch peak at 0.4 s, arch failure minimum at 0.8 s, impacts
# at 1.2, 1.7, 2.2 s growing in size (fast rise, slower decay as the fallen soil settles).
LEAK, ARCH, FAILED, IMPACTS = 0.1, 0.4, 0.8, (1.2, 1.7, 2.2)


def _bump(t, at, width):
    return np.exp(-0.5 * ((t - at) / width) ** 2)


def _impact(t, at, rise=0.02, decay=0.08):
    return np.where(t < at, np.exp(-0.5 * ((t - at) / rise) ** 2), np.exp(-(t - at) / decay))


def paper_like_crown(t, impacts=IMPACTS, heights=(5.0, 7.0, 9.0)):
    crown = 10.0 + 5.0 * _bump(t, ARCH, 0.06) - 7.0 * _bump(t, FAILED, 0.08)
    for at, height in zip(impacts, heights):
        crown += height * _impact(t, at)
    return crown


def history(crown, seed=0, noise=SECTOR_NOISE_KPA):
    """Sector loads whose crown mean is ``crown`` plus independent noise in every sector."""
    rng = np.random.default_rng(seed)
    loads = np.full((crown.size, 12), 8.0)
    loads[:, CROWN] = crown[:, None]
    return loads + rng.normal(0.0, noise, loads.shape)


TIME = np.arange(0.0, 2.6, DT)


@pytest.mark.parametrize("seed", range(5))
def test_paper_like_history_gives_six_moments_at_their_times(seed):
    loads = history(paper_like_crown(TIME), seed)
    moments = find_key_moments(TIME, loads, LEAK, MomentSettings())
    assert [m.kind for m in moments] == ["leak_start", "arch_formed", "arch_failed", "impact", "impact", "impact"]
    assert [m.number for m in moments] == [1, 2, 3, 4, 5, 6]
    expected = (LEAK, ARCH, FAILED) + IMPACTS
    for moment, at in zip(moments, expected):
        assert abs(moment.time_s - at) <= TOLERANCE_S, (moment, at)
    crown = crown_pressure_kpa(loads)
    for moment in moments:
        # Each moment sits on a series row and reports that row's crown load.
        assert moment.time_s == TIME[moment.row]
        assert moment.crown_pressure_kpa == crown[moment.row]


def test_noise_alone_gives_no_moment_after_the_leak(caplog):
    flat = np.full(TIME.size, 10.0)
    with caplog.at_level(logging.WARNING, logger="cavein.coupling.leakage.moments"):
        moments = find_key_moments(TIME, history(flat, seed=3), LEAK, MomentSettings())
    assert [m.kind for m in moments] == ["leak_start"]
    assert "no crown load peak" in caplog.text


def test_the_same_noise_does_make_peaks_without_smoothing_and_threshold():
    # The control for the test above: this noise is strong enough to fake peaks.
    flat = np.full(TIME.size, 10.0)
    settings = MomentSettings(smoothing_s=0.0, prominence_kpa=0.05)
    moments = find_key_moments(TIME, history(flat, seed=3), LEAK, settings)
    assert len(moments) >= 4


@pytest.mark.parametrize("seed", range(5))
def test_noise_makes_no_false_impacts(seed):
    # Only one impact in the history: the others asked for are missing, not invented.
    crown = paper_like_crown(TIME, impacts=(1.5,), heights=(8.0,))
    detection = detect_key_moments(TIME, history(crown, seed), LEAK, MomentSettings(impacts=3))
    kinds = [m.kind for m in detection.moments]
    assert kinds == ["leak_start", "arch_formed", "arch_failed", "impact"]
    assert abs(detection.moments[-1].time_s - 1.5) <= TOLERANCE_S
    assert any("1 of the 3 impact peaks" in note for note in detection.notes)


def test_the_main_impacts_are_kept_when_more_are_found():
    # A small bump at 1.0 s, then the three real impacts: asked for three, the small one goes.
    crown = paper_like_crown(TIME) + 2.0 * _bump(TIME, 1.0, 0.03)
    moments = find_key_moments(TIME, history(crown, noise=0.0), LEAK, MomentSettings(prominence_kpa=1.0))
    assert [round(m.time_s, 2) for m in moments[3:]] == list(IMPACTS)


def test_the_derived_threshold_follows_the_noise():
    crown = paper_like_crown(TIME)
    quiet = detect_key_moments(TIME, history(crown, noise=0.0), LEAK, MomentSettings())
    noisy = detect_key_moments(TIME, history(crown, noise=2.0), LEAK, MomentSettings())
    # Without noise the 5 % load floor rules: 5 % of the 10 kPa at the leak.
    assert quiet.prominence_kpa == pytest.approx(0.5, rel=0.05)
    # With noise, four widths of the crown's white noise: 2 kPa per sector, 2/sqrt(3) kPa
    # on the mean of three, 4.6 kPa in all.
    assert noisy.prominence_kpa == pytest.approx(4 * 2 / np.sqrt(3), rel=0.15)


def test_no_arch_peak_stops_after_the_leak_start():
    # The load only falls after the leak: no arch formed, so neither failure nor impacts.
    crown = 10.0 - 6.0 / (1 + np.exp(-(TIME - 0.5) / 0.05))
    detection = detect_key_moments(TIME, history(crown, noise=0.2), LEAK, MomentSettings())
    assert [m.kind for m in detection.moments] == ["leak_start"]
    assert detection.notes and "no arch-formed moment" in detection.notes[0]


def test_explicit_times_override_detection_and_sit_on_nearest_rows():
    loads = history(paper_like_crown(TIME), seed=1)
    settings = MomentSettings(times_s=(0.1, 0.5, 0.904, 1.3))
    moments = find_key_moments(TIME, loads, LEAK, settings)
    assert [m.kind for m in moments] == ["leak_start", "arch_formed", "arch_failed", "impact"]
    assert [m.row for m in moments] == [10, 50, 90, 130]
    crown = crown_pressure_kpa(loads)
    assert [m.crown_pressure_kpa for m in moments] == [crown[r] for r in (10, 50, 90, 130)]


@pytest.mark.parametrize("times", [(0.1, 3.0), (0.1, 0.101)])
def test_explicit_times_outside_the_record_or_on_one_row_are_refused(times):
    with pytest.raises(ValueError, match="moments.times_s"):
        find_key_moments(TIME, history(paper_like_crown(TIME)), LEAK, MomentSettings(times_s=times))


def test_the_crown_is_the_mean_of_the_330_0_30_sectors():
    loads = np.arange(24, dtype=float).reshape(2, 12)
    np.testing.assert_allclose(crown_pressure_kpa(loads), [(11 + 0 + 1) / 3, (23 + 12 + 13) / 3])
    with pytest.raises(ValueError, match="sector_kpa"):
        crown_pressure_kpa(np.zeros((3, 11)))


def test_settings_from_toml_convert_and_default():
    settings = moment_settings_from_toml({"smoothing_s": 0.1, "prominence_kpa": 2, "impacts": 2})
    assert settings == MomentSettings(smoothing_s=0.1, prominence_kpa=2.0, impacts=2)
    assert moment_settings_from_toml(None) == MomentSettings()


@pytest.mark.parametrize("table, key", [
    ({"smoothing_s": -0.1}, "moments.smoothing_s"),
    ({"smoothing_s": "wide"}, "moments.smoothing_s"),
    ({"prominence_kpa": 0}, "moments.prominence_kpa"),
    ({"impacts": -1}, "moments.impacts"),
    ({"impacts": 2.5}, "moments.impacts"),
    ({"impacts": True}, "moments.impacts"),
    ({"times_s": []}, "moments.times_s"),
    ({"times_s": [0.5, 0.2]}, "moments.times_s"),
    ({"times_s": [0.1, "x"]}, "moments.times_s"),
    ({"times_s": 0.3}, "moments.times_s"),
    ({"impact": 3}, "moments.impact"),
])
def test_bad_settings_are_refused_naming_the_key(table, key):
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        moment_settings_from_toml(table)


def test_bad_histories_are_refused():
    loads = history(paper_like_crown(TIME))
    with pytest.raises(ValueError, match="time_s"):
        find_key_moments(TIME[:-1], loads, LEAK, MomentSettings())
    with pytest.raises(ValueError, match="increase"):
        find_key_moments(TIME[::-1], loads, LEAK, MomentSettings())
    with pytest.raises(ValueError, match="leak_start_s"):
        find_key_moments(TIME, loads, float("nan"), MomentSettings())


def test_key_moment_is_a_plain_record():
    moment = KeyMoment(4, "impact", 1.2, 18.7, 120)
    assert (moment.number, moment.kind, moment.time_s, moment.crown_pressure_kpa) == (4, "impact", 1.2, 18.7)


def test_docstring_examples():
    result = doctest.testmod(cavein.coupling.leakage.moments, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize("seed", range(3))
def test_impacts_are_found_on_the_interval_maxima_that_the_means_dilute(seed):
    # Means: the arch and its failure, and three impacts 20 times diluted (a block stopped
    # in a millisecond of a 10 ms interval), too small to pass the threshold. Maxima: the
    # means plus the same impacts at full height and their own rattle.
    rng = np.random.default_rng(seed)
    base = paper_like_crown(TIME, heights=(0.0, 0.0, 0.0))
    sharp = sum(h * (np.abs(TIME - at) < 0.5 * DT) for at, h in zip(IMPACTS, (6.0, 8.0, 12.0)))
    means = history(base + sharp / 20, seed)
    maxima = means + 1.0 + np.abs(rng.normal(0.0, 0.3, means.shape))
    maxima[:, CROWN] += sharp[:, None]
    without = detect_key_moments(TIME, means, LEAK, MomentSettings())
    assert [m.kind for m in without.moments].count("impact") == 0
    found = detect_key_moments(TIME, means, LEAK, MomentSettings(), peak_kpa=maxima)
    impacts = [m for m in found.moments if m.kind == "impact"]
    assert [m.number for m in found.moments[:3]] == [1, 2, 3]
    assert [round(m.time_s, 2) for m in impacts] == list(IMPACTS)
    # The moment reports the crown's maximum on its row.
    for m in impacts:
        assert m.crown_pressure_kpa == crown_pressure_kpa(maxima)[m.row]
