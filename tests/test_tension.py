"""Direct tension tests: the peak reader, bad input, and short real tests on a small cell."""
from __future__ import annotations

import argparse
import doctest
import json
import math
from dataclasses import replace

import numpy as np
import pytest

import cavein.coupling.strata.calibrate_cli as calibrate_cli
import cavein.coupling.strata.tension as tension_module
from cavein.coupling.config.strata import Bonds, Particles, StrataConfig
from cavein.coupling.strata.calibrate import BiaxialSettings, with_bond_strength
from cavein.coupling.strata.tension import TensionSettings, run_tension, tensile_peak, tensile_strength


def history(tension: np.ndarray) -> np.ndarray:
    k = np.arange(tension.size)
    return np.column_stack([k, 1e-5 * k, np.zeros_like(tension), -tension, np.full(k.size, 0.2),
                            np.full(k.size, 500), np.zeros_like(tension), np.zeros_like(tension)])


def test_peak_is_the_largest_tension_and_a_single_spike_is_not_it():
    tension = np.minimum(np.arange(30), 30 - np.arange(30)) * 10.0  # 150 Pa at sample 15
    tension[5] = 900.0  # one noisy sample
    index, peak = tensile_peak(history(tension), smooth=3)
    # The median of three about the apex: 140 Pa.
    assert abs(index - 15) <= 1 and peak == pytest.approx(140.0)
    index, peak = tensile_peak(history(tension), smooth=1)
    assert index == 5 and peak == pytest.approx(900.0)


def test_compression_only_gives_no_positive_tension():
    _, peak = tensile_peak(history(-np.linspace(100.0, 10.0, 12)), smooth=3)
    assert peak < 0


def test_too_short_a_history_is_refused():
    with pytest.raises(ValueError, match="smooth"):
        tensile_peak(history(np.ones(2)), smooth=5)


@pytest.mark.parametrize("values, name", [(dict(rate=0.0), "rate"), (dict(bonding_stress=-1.0), "bonding_stress"),
                                          (dict(axial_strain=0.5), "axial_strain"), (dict(unload_time=0.0), "unload_time"),
                                          (dict(smooth=0), "smooth")])
def test_bad_settings_are_refused_naming_them(values, name):
    with pytest.raises(ValueError, match=name):
        TensionSettings(**values)


def cli_args(config, tmp_path, **extra):
    values = dict(config=config, out=tmp_path, stresses_kpa=[2.0, 5.0, 10.0], workers=1, packings=1,
                  tests=["tension"], bonding_stress_kpa=2.0, quiet=True)
    values.update(extra)
    return argparse.Namespace(**values)


def test_cli_refuses_tension_of_an_unbonded_soil_before_lammps(tmp_path, capsys):
    config = tmp_path / "loose.toml"
    config.write_text("[strata.bonds]\nenabled = false\n")
    assert calibrate_cli.run(cli_args(config, tmp_path)) == 2
    assert "--tests tension" in capsys.readouterr().err
    assert not (tmp_path / "calibration.json").exists()


@pytest.mark.parametrize("stress", [0.0, -2.0, 500.0])
def test_cli_refuses_a_bonding_stress_out_of_range(tmp_path, capsys, stress):
    config = tmp_path / "soil.toml"
    config.write_text("[strata.bonds]\nenabled = true\ntensile_strength_N = 8.0\nshear_strength_N = 8.0\n")
    assert calibrate_cli.run(cli_args(config, tmp_path, bonding_stress_kpa=stress)) == 2
    assert "--bonding-stress-kpa" in capsys.readouterr().err


def test_docstring_examples():
    result = doctest.testmod(tension_module)
    assert result.attempted > 0 and result.failed == 0


# A small, coarse cell (about 110 disks): physics checks, not a calibration.
SMALL = StrataConfig(particles=Particles(d_min=0.004, d_max=0.007, allow_small_res=True))
FAST = TensionSettings(preparation=BiaxialSettings(cell=0.06, modulus=5e6, expand_time=0.01, relax_time=0.005,
                                                   hold_time=0.01, confine_time=0.02),
                       unload_time=0.01, sample_every=50)


def upper_bound(result, strength: float, config: StrataConfig) -> float:
    """No cell can carry more tension than all its bonds at their strength, each at its
    largest lever: sum over bonds of T l (n_y^2 + |n_y t_y|) / A <= 1.21 T N_bonds d_max / A."""
    p = config.particles
    mean_disk = math.pi / 4 * (p.d_min ** 2 + p.d_min * p.d_max + p.d_max ** 2) / 3
    area = result.atoms * mean_disk / (1 - result.porosity)
    return (1 + math.sqrt(2)) / 2 * strength * result.bonds_at_start * p.d_max / area


@pytest.fixture(scope="module")
def strong(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tension")
    return {t: run_tension(with_bond_strength(SMALL, t), FAST, folder / f"{t:g}N") for t in (200.0, 400.0)}


def test_strong_bonds_carry_tension_in_proportion_to_their_strength(strong):
    for t, result in strong.items():
        # Contact forces at 2 kPa are a few N: unloading breaks none of these bonds.
        assert result.bonds_at_start == result.bonds_created > result.atoms
        assert 0.1 * upper_bound(result, t, SMALL) < result.tensile_strength < upper_bound(result, t, SMALL)
        assert abs(result.lateral_stress_at_peak) < 0.1 * result.tensile_strength
    assert strong[400.0].tensile_strength / strong[200.0].tensile_strength == pytest.approx(2.0, rel=0.1)


def test_unbonded_disks_carry_no_tension(tmp_path, strong):
    result = run_tension(replace(SMALL, bonds=Bonds(enabled=False)), FAST, tmp_path)
    assert result.bonds_created == 0
    assert result.tensile_strength < 0.01 * strong[200.0].tensile_strength


def test_bonds_weaker_than_the_contact_forces_break_when_unloaded_and_keep_little_tension(tmp_path, strong):
    # At 2 kPa the mean contact force on 5.5 mm disks is about 2 kPa x 5.5 mm = 11 N. With
    # 5 N bonds, seeds 1-4 kept 0.2-10 % of the strong bonds' tension per newton of bond
    # strength, and 23-77 % of their bonds, after unloading.
    weak = run_tension(with_bond_strength(SMALL, 5.0), FAST, tmp_path)
    assert weak.bonds_at_start < 0.9 * weak.bonds_created
    per_newton_weak = weak.tensile_strength / 5.0
    per_newton_strong = strong[200.0].tensile_strength / 200.0
    assert per_newton_weak < 0.25 * per_newton_strong


def test_packings_are_other_seeds_and_give_a_standard_error(tmp_path):
    settings = replace(FAST, preparation=replace(FAST.preparation, packings=2))
    result = tensile_strength(with_bond_strength(SMALL, 200.0), tmp_path, settings)
    assert [t.packing_seed for t in result.tests] == [1, 2]
    assert (tmp_path / "packing_2" / "tension.txt").is_file()
    values = [t.tensile_strength for t in result.tests]
    assert values[0] != values[1]
    assert result.mean == pytest.approx(np.mean(values))
    assert result.standard_error == pytest.approx(np.std(values, ddof=1) / math.sqrt(2))


def test_cli_writes_the_tension_tests(tmp_path):
    config = tmp_path / "soil.toml"
    config.write_text("[strata.particles]\nd_min_mm = 4.0\nd_max_mm = 7.0\nallow_small_res = true\n"
                      "[strata.bonds]\nenabled = true\ntensile_strength_N = 200.0\nshear_strength_N = 200.0\n")
    assert calibrate_cli.run(cli_args(config, tmp_path / "out")) == 0
    record = json.loads((tmp_path / "out" / "calibration.json").read_text())
    assert set(record) == {"config", "tension"}
    assert record["tension"]["tests"][0]["bonding_stress"] == 2e3
    assert record["tension"]["mean_pa"] > 0
