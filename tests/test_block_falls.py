"""Blocks followed from a cave's roof to where they land (cavein.coupling.study.block_falls)."""
import math

import numpy as np
import pytest

from cavein.coupling.geometry.tunnel import TunnelGeometry
from cavein.coupling.study.block_falls import Frame, follow_blocks, measured_rise

TUNNEL = TunnelGeometry(cx=0.4, cy=0.2, radius=0.062)
R = 0.002
ACCELERATION = 0.7 * 9.81 * (1 - 1000 / 2700)  # local damping 0.3, buoyant


def _square(n: int, x0: float, y0: float, first_id: int = 1):
    gx, gy = np.meshgrid(np.arange(n) * 2 * R, np.arange(n) * 2 * R)
    ids = np.arange(first_id, first_id + n * n)
    pairs = [(int(a), int(b)) for a in ids for b in ids
             if a < b and ((b - a == 1 and (a - first_id + 1) % n) or b - a == n)]
    return ids, gx.ravel() + x0, gy.ravel() + y0, pairs


def _falling_frames(n: int, height: float, x0: float, land_on: float, bonded=True, period=0.01, count=40):
    """An n x n square released at t = 0.05 s whose lowest row stops at ``land_on`` above the lining's top."""
    ids, x, y, pairs = _square(n, x0, TUNNEL.cy + TUNNEL.radius + R + land_on + height)
    stop = math.sqrt(2 * height / ACCELERATION)
    frames = []
    for k in range(count):
        t = k * period
        fall = 0.5 * ACCELERATION * min(max(t - 0.05, 0.0), stop) ** 2
        frames.append(Frame(t, ids, x, y - fall, np.full(ids.size, R), pairs if bonded else []))
    return frames, stop


def test_a_block_that_lands_on_the_crown_falls_at_the_free_fall_speed_and_height():
    height = 0.07
    frames, stop = _falling_frames(6, height, 0.4 - 5 * R, 0.0)
    [block] = follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125)
    assert block.disks == 36 and block.on_lining and block.bonded_share_landed == 1.0
    assert block.mass_kg_per_m == pytest.approx(36 * 2700 * math.pi * R ** 2)
    # Between two dumps the speed is the mean over 10 ms: within one dump's acceleration.
    assert block.peak_speed_m_s == pytest.approx(ACCELERATION * stop, abs=ACCELERATION * 0.01)
    assert block.fall_height_m == pytest.approx(height, rel=0.05)
    assert abs(block.landing_deg) < 15 or block.landing_deg > 345
    assert block.sector_deg in (0.0, 330.0)
    arc = TUNNEL.radius * math.radians(30)
    assert block.blow_bound_kpa == pytest.approx(block.mass_kg_per_m * block.peak_speed_m_s / (arc * 0.005) / 1e3)


def test_a_block_that_lands_on_soil_reads_the_soil_between_it_and_the_lining():
    frames, _ = _falling_frames(5, 0.05, 0.4 - 4 * R, 0.03)
    [block] = follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125)
    assert not block.on_lining
    assert block.gap_to_lining_m == pytest.approx(0.03, abs=1e-4)


def test_loose_grains_make_no_block_and_small_blocks_are_left_out():
    frames, _ = _falling_frames(6, 0.07, 0.39, 0.0, bonded=False)
    assert follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125) == []
    frames, _ = _falling_frames(4, 0.07, 0.39, 0.0)
    assert follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125, min_disks=20) == []
    assert len(follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125, min_disks=16)) == 1


def test_a_block_whose_bonds_break_on_landing_reads_its_largest_piece():
    frames, stop = _falling_frames(6, 0.07, 0.39, 0.0)
    landed = int(math.ceil((0.05 + stop) / 0.01)) + 1
    # From the landing on, only the two lowest rows keep their bonds.
    kept = [(a, b) for a, b in frames[0].bonds if b <= 12]
    frames = frames[:landed] + [Frame(f.time_s, f.ids, f.x, f.y, f.radius, kept) for f in frames[landed:]]
    [block] = follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125)
    assert block.bonded_share_landed == pytest.approx(12 / 36)


def test_a_block_still_falling_at_the_last_dump_has_no_landing():
    frames, _ = _falling_frames(6, 0.2, 0.39, 0.0, count=18)
    [block] = follow_blocks(frames, TUNNEL, density=2700.0, speed=0.125)
    assert block.landed_s is None


def test_the_measured_rise_is_a_blows_5_ms_mean_over_the_load_before():
    t = np.arange(0.0, 0.5, 1e-4)
    load = 2.0 + np.where(np.abs(t - 0.3) <= 0.01, 6.0, 0.0)  # 6 kPa held 20 ms
    assert measured_rise(t, load, 0.305, 0.01) == pytest.approx(6.0, rel=1e-6)
    spike = 2.0 + np.where(np.abs(t - 0.3) < 5e-5, 50.0, 0.0)  # one sample: 50 x 0.1 / 5 ms
    assert measured_rise(t, spike, 0.305, 0.01) == pytest.approx(50.0 * 1e-4 / 0.005, rel=1e-6)
