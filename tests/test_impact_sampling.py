"""An impact's peak under other samplings, against the half-sine pulse's closed forms."""
from __future__ import annotations

import numpy as np
import pytest

from cavein.coupling.study.impact_sampling import decimated_peak, readings, running_mean_peak

T = np.arange(0.0, 0.4, 2e-5)


def half_sine(amplitude, duration, centre=0.2):
    return np.where(np.abs(T - centre) < duration / 2, amplitude * np.cos(np.pi * (T - centre) / duration), 0.0)


@pytest.mark.parametrize("duration, window", [(0.002, 0.01), (0.004, 0.02), (0.001, 0.005)])
def test_a_window_longer_than_a_blow_reads_its_impulse_over_the_window(duration, window):
    assert running_mean_peak(T, half_sine(10.0, duration), 0.2, window) == pytest.approx(
        10.0 * 2 * duration / (np.pi * window), rel=0.02)


@pytest.mark.parametrize("duration, window", [(0.04, 0.01), (0.08, 0.02), (0.02, 0.002)])
def test_a_window_shorter_than_a_block_keeps_its_peak_times_the_sinc(duration, window):
    x = np.pi * window / (2 * duration)
    assert running_mean_peak(T, half_sine(10.0, duration), 0.2, window) == pytest.approx(
        10.0 * np.sin(x) / x, rel=0.005)


def test_sampling_a_blow_rarely_misses_it_on_average_and_a_steady_load_never():
    every = 0.01
    blow = decimated_peak(T, half_sine(10.0, 0.002), 0.2, every)
    # Over the phases, the largest sample is the pulse's value at the sample nearest its centre:
    # mean over offsets u in (-every/2, every/2) of 10 cos(pi u / 0.002) where |u| < 1 ms.
    assert blow == pytest.approx(10.0 * 2 * 0.002 / (np.pi * every), rel=0.05)
    assert decimated_peak(T, np.full(T.size, 7.0), 0.2, every) == pytest.approx(7.0)


def test_readings_pick_the_largest_crown_sector_and_the_load_before_it():
    loads = np.zeros((T.size, 12))
    loads[:, 1] = 12.0 + half_sine(6.0, 0.002)      # 30 deg: a steady 12 kPa and a blow
    loads[:, 11] = 2.0 + half_sine(4.0, 0.04)       # 330 deg: a block's push
    (r,) = readings(T, loads, [0.205], 0.01)
    assert r.sector_deg == 30.0 and r.sector_before_kpa == pytest.approx(12.0)
    assert r.sector_sampled_kpa == pytest.approx(18.0, rel=1e-3)
    # Over 10 ms the blow adds its impulse over the window to the steady load.
    assert r.sector_running_mean_kpa[3] == pytest.approx(12.0 + 6.0 * 2 * 0.002 / (np.pi * 0.01), rel=0.01)


def test_the_largest_rise_is_over_the_load_at_the_start_and_ignores_blows():
    from cavein.coupling.study.impact_sampling import largest_rise

    loads = np.zeros((T.size, 12))
    loads[:, 1] = 12.0 + half_sine(8.0, 0.0005, 0.15)   # 30 deg: steady, and a 0.5 ms blow
    loads[:, 0] = 3.0 + half_sine(10.0, 0.04, 0.25)     # 0 deg: a block's 40 ms push
    rise, when, deg = largest_rise(T, loads, 0.1, 0.35)
    assert deg == 0.0 and when == pytest.approx(0.25, abs=1e-3)
    x = np.pi * 0.005 / (2 * 0.04)
    assert rise == pytest.approx(10.0 * np.sin(x) / x, rel=0.01)
