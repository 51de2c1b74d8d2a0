"""The coupled heave demo: the whole chain (solid fraction -> Kozeny-Carman -> Darcy ->
drag) must lift the bed at the critical gradient of the drag law, rho_s/rho_w - 1."""
import csv

import pytest

from cavein.coupling.demo import HeaveDemo, run_demo


def test_bed_lifts_at_the_critical_gradient(tmp_path):
    demo = HeaveDemo(disks=300, width=0.04, settle_time=0.15, intervals_per_level=2,
                     gradients=(0.0, 1.0, 1.6, 1.8, 2.0))
    result = run_demo(demo, tmp_path, progress=False)
    assert result.critical_gradient_expected == pytest.approx(1.7, rel=1e-3)
    assert result.critical_gradient == pytest.approx(1.7, rel=0.05)
    # Below the critical gradient the bed stays on the floor; above it, it rises.
    levels = {level["imposed_gradient"]: level for level in result.levels}
    assert levels[2.0]["bottom_rise_m"] > levels[1.0]["bottom_rise_m"] + 1e-4
    rows = list(csv.DictReader(open(tmp_path / "heave.csv")))
    assert len(rows) == 10
    assert (tmp_path / "summary.json").is_file()


def test_bad_demo_parameter_is_named():
    with pytest.raises(ValueError, match="d_min"):
        HeaveDemo(d_min=0.004, d_max=0.003)
