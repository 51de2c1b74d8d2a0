"""The trapdoor benchmark (issue 29, 4): Terzaghi's arching (:mod:`cavein.coupling.strata.arching`)
against its closed form, and the DEM trapdoor (:mod:`cavein.coupling.strata.trapdoor`,
``examples/trapdoor``) through the project's pair style, walls and bed preparation.

Measured on 2026-12-23 (``python examples/trapdoor/run_trapdoor.py``, B = 60 mm, the model
test's disks without bonds, 10 mm/s, phi 42.63 deg from ``cavein calibrate``): the door's
load at rest 0.99, 1.09 and 1.31 times the overburden at H/B = 1, 2, 3; within 0.1 % of B it
falls to 0.06-0.10 of it and stays near 0.17, 0.094 and 0.074 (the same 0.17-0.22 gamma B^2
whatever H: a dome of disks carries the rest); the smoothed minima 0.092, 0.054, 0.060,
against Terzaghi's 0.46/0.75, 0.26/0.59, 0.18/0.47 (K = 1 / K0). The CI-short run is a door of
30 mm at H/B = 1 lowered by 2 % of B (about a minute on the shared machine).
"""
from __future__ import annotations

import math
import pathlib
import sys

import numpy as np
import pytest

from cavein.coupling.strata.arching import arching_stress, judge_minima, load_ratio

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_terzaghi_limits_and_closed_form():
    # Shallow: the whole column; deep: gamma B / (2 K tan phi), whatever H.
    assert load_ratio(1e-6, 35.0, 1.0) == pytest.approx(1.0, rel=1e-5)
    deep = arching_stress(18e3, 0.5, 50.0, 35.0, 0.7)
    assert deep == pytest.approx(18e3 * 0.5 / (2 * 0.7 * math.tan(math.radians(35.0))), rel=1e-12)
    # The closed form at one point, by hand: a = 2 K tan(phi) H / B.
    a = 2 * 0.5 * math.tan(math.radians(30.0)) * 2.0
    assert load_ratio(2.0, 30.0, 0.5) == pytest.approx((1 - math.exp(-a)) / a, rel=1e-12)
    # More arching with a larger K and deeper doors.
    assert load_ratio(2.0, 30.0, 1.0) < load_ratio(2.0, 30.0, 0.5) < load_ratio(1.0, 30.0, 0.5)
    with pytest.raises(ValueError, match="phi"):
        arching_stress(1.0, 1.0, 1.0, 95.0, 1.0)


def test_judge_minima_band_and_order():
    phi = 40.0
    k0 = 1 - math.sin(math.radians(phi))
    mid = [0.5 * (load_ratio(h, phi, 1.0) + load_ratio(h, phi, k0)) for h in (1, 2, 3)]
    assert judge_minima([1, 2, 3], mid, phi)["holds"]
    low = [0.55 * load_ratio(h, phi, 1.0) for h in (1, 2, 3)]   # 45 % under K = 1's
    verdict = judge_minima([1, 2, 3], low, phi)
    assert verdict["falls_with_depth"] and not verdict["holds"]
    assert not judge_minima([1, 2, 3], [mid[0], mid[2], mid[1]], phi)["falls_with_depth"]


def _run(tmp_path, **kwargs):
    sys.path.insert(0, str(EXAMPLES / "trapdoor"))
    try:
        import run_trapdoor
    finally:
        sys.path.pop(0)
    return run_trapdoor.run(tmp_path, **kwargs)


def test_trapdoor_short(tmp_path):
    record = _run(tmp_path, only=[1.0], scale=0.5, travel_over_width=0.02)
    (result,) = record["results"]
    assert result["depth_over_width"] == pytest.approx(1.0, abs=0.05)
    # At rest the door carries its column (measured 1.09 on this bed), within the box's
    # side-wall friction and the floor's unevenness.
    assert 0.75 <= result["initial_ratio"] <= 1.35
    ratio = np.asarray(result["load_N_per_m"]) / result["overburden"]
    displacement = np.asarray(result["displacement_m"]) / result["door_width"]
    # Arching: by 1 % of B the door carries less than half of what it did at rest (measured
    # about a tenth), and it never pulls.
    assert np.all(ratio >= 0.0)
    assert ratio[(displacement > 0.005) & (displacement < 0.01)].max() < 0.5 * result["initial_ratio"]
    assert (tmp_path / "fig20_trapdoor.png").is_file()


@pytest.mark.long
@pytest.mark.xfail(strict=True, reason="measured 2026-12-23: minima 0.092, 0.054, 0.060 at H/B = 1, 2, 3, far "
                   "under Terzaghi's K = 1 curve (0.46, 0.26, 0.18); not falling from 2 to 3")
def test_trapdoor_against_terzaghi(tmp_path):
    record = _run(tmp_path)
    assert record["criteria"]["holds"], record["criteria"]
