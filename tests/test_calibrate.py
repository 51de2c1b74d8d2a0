"""Calibration: the Mohr-Coulomb fit, bad input, and short real biaxial tests."""
from __future__ import annotations

import doctest
import json
import math
import pathlib
from dataclasses import replace

import numpy as np
import pytest

import cavein.coupling.strata.calibrate as calibrate_module
import cavein.coupling.strata.calibrate_cli as calibrate_cli
from cavein.coupling.strata.calibrate import (BiaxialSettings, calibrate, mohr_coulomb_fit, peak_of_history,
                                       run_biaxial, with_bond_strength)
from cavein.coupling.config.strata import Bonds, Particles, StrataConfig

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples" / "strata"


@pytest.mark.parametrize("c, phi", [(1810.0, 35.56), (340.0, 40.17), (0.0, 25.0), (4280.0, 34.16)])
def test_fit_recovers_cohesion_and_friction_angle(c, phi):
    kp = math.tan(math.radians(45 + phi / 2)) ** 2
    sigma3 = np.array([2e3, 5e3, 10e3, 20e3])
    fit = mohr_coulomb_fit(sigma3, kp * sigma3 + 2 * c * math.sqrt(kp))
    assert fit.cohesion == pytest.approx(c, abs=1e-6)
    assert fit.friction_angle_deg == pytest.approx(phi, abs=1e-9)
    assert fit.kp == pytest.approx(kp, rel=1e-12)
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(fit.residuals, 0.0, atol=1e-6)


def test_fit_reports_scatter():
    fit = mohr_coulomb_fit([2e3, 5e3, 10e3], [8e3, 15e3, 30e3])
    assert 0.9 < fit.r_squared < 1.0
    assert sum(fit.residuals) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("sigma3, sigma1, name", [
    ([2e3, 5e3], [8e3, 15e3], "sigma3"),
    ([2e3, 5e3, 10e3], [8e3, 15e3], "sigma1"),
    ([0.0, 5e3, 10e3], [8e3, 15e3, 30e3], "sigma3"),
    ([-2e3, 5e3, 10e3], [8e3, 15e3, 30e3], "sigma3"),
    ([2e3, 5e3, 10e3], [8e3, -15e3, 30e3], "sigma1"),
    ([5e3, 5e3, 5e3], [8e3, 15e3, 30e3], "sigma3"),
    ([2e3, 5e3, 10e3], [30e3, 15e3, 8e3], "sigma1"),
])
def test_fit_refuses_bad_input_naming_it(sigma3, sigma1, name):
    with pytest.raises(ValueError, match=name):
        mohr_coulomb_fit(sigma3, sigma1)


@pytest.mark.parametrize("stresses", [(2e3, 5e3), (0.0, 5e3, 10e3), (2e3, -5e3, 10e3)])
def test_calibrate_refuses_bad_stresses_before_lammps(stresses, tmp_path):
    with pytest.raises(ValueError, match="stresses"):
        calibrate(StrataConfig(), tmp_path, stresses)


@pytest.mark.parametrize("values, name", [(dict(rate=0.0), "rate"), (dict(scale=1.2), "scale"),
                                          (dict(seat_stress=-1.0), "seat_stress"), (dict(packings=0), "packings")])
def test_bad_settings_are_refused(values, name):
    with pytest.raises(ValueError, match=name):
        BiaxialSettings(**values)


def test_cli_refuses_too_few_stresses(tmp_path, capsys):
    code = calibrate_cli.run(calibrate_cli.argparse.Namespace(
        config=EXAMPLES / "soil_B.toml", out=tmp_path, stresses_kpa=[2.0, 5.0], workers=1, packings=1))
    assert code == 2 and "stresses-kpa" in capsys.readouterr().err


def test_peak_ignores_a_single_spike():
    strain = np.linspace(0, 0.01, 41)
    deviator = 1e3 * np.minimum(strain / 0.004, 1.0)
    deviator[8] = 5e3  # one noisy sample at small strain
    rows = np.column_stack([np.arange(41), strain, np.full(41, 2e3), 2e3 + deviator,
                            np.full(41, 0.2), np.full(41, 100)])
    index, _ = peak_of_history(rows, 5)
    assert strain[index] >= 0.004


@pytest.mark.parametrize("name", ["soil_A", "soil_B", "soil_C", "soil_D"])
def test_presets_read(name):
    config = calibrate_cli.read_strata(EXAMPLES / f"{name}.toml")
    assert config.bonds.enabled and config.bonds.tensile_strength > 0
    assert config.res >= 10


def test_docstring_examples():
    for module in (calibrate_module, calibrate_cli):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0


# A small, coarse, fast cell: physics checks, not a calibration.
SMALL = StrataConfig(particles=Particles(d_min=0.004, d_max=0.007, allow_small_res=True))
FAST = BiaxialSettings(cell=0.06, rate=0.02, axial_strain=0.005, modulus=5e6, expand_time=0.01, relax_time=0.005,
                       hold_time=0.01, confine_time=0.02, sample_every=250, smooth=3)
STRESSES = (2e3, 6e3, 18e3)


@pytest.fixture(scope="module")
def unbonded(tmp_path_factory):
    config = replace(SMALL, bonds=Bonds(enabled=False))
    return calibrate(config, tmp_path_factory.mktemp("unbonded"), STRESSES, FAST)


@pytest.fixture(scope="module")
def strong(tmp_path_factory):
    return calibrate(with_bond_strength(SMALL, 200.0), tmp_path_factory.mktemp("strong"), STRESSES, FAST)


def test_biaxial_peak_grows_with_confinement(unbonded):
    peaks = [t.peak_deviator for t in unbonded.tests]
    assert all(q > 0 for q in peaks)
    assert peaks[0] < peaks[1] < peaks[2]
    for t in unbonded.tests:
        # The lateral stress is held near its target, and the test was quasi-static.
        assert t.sigma3 == pytest.approx(t.sigma3_target, rel=0.3)
        assert t.inertial_number < 1e-3
        assert t.bonds_created == 0


def test_bonds_give_cohesion(unbonded, strong):
    assert all(t.bonds_created > t.atoms for t in strong.tests)
    assert strong.fit.cohesion > unbonded.fit.cohesion + 1e3
    assert all(s.peak_deviator > u.peak_deviator for s, u in zip(strong.tests, unbonded.tests))


# Long enough for the frictional peak of unbonded disks (a few % of axial strain).
FRICTIONAL = replace(FAST, rate=0.1, axial_strain=0.03, modulus=1e6)


def with_rolling(config: StrataConfig, rolling: float) -> StrataConfig:
    return replace(config, contacts=replace(config.contacts, rolling_friction=rolling),
                   bonds=Bonds(enabled=False))


@pytest.fixture(scope="module")
def free_rolling(tmp_path_factory):
    return calibrate(with_rolling(SMALL, 0.0), tmp_path_factory.mktemp("free"), STRESSES, FRICTIONAL)


@pytest.fixture(scope="module")
def rolling_resistance(tmp_path_factory):
    return calibrate(with_rolling(SMALL, 0.5), tmp_path_factory.mktemp("rolling"), STRESSES, FRICTIONAL)


def test_free_disks_are_weak_and_rolling_resistance_makes_them_a_sand(free_rolling, rolling_resistance):
    # Disks with friction 0.8 that roll freely: the envelope of cavein's cells is near
    # 17 deg, far below a sand's 30-40 deg; resisting the rolling raises it.
    free, rolling = free_rolling.fit, rolling_resistance.fit
    assert free.friction_angle_deg < 25.0
    assert rolling.friction_angle_deg > free.friction_angle_deg + 8.0
    assert all(r.peak_deviator > f.peak_deviator for r, f in zip(rolling_resistance.tests, free_rolling.tests))
    for fit in (free, rolling):
        # Unbonded: no cohesion beyond the scatter of a 120-disk cell (a few % of sigma3).
        assert abs(fit.cohesion) < 0.05 * max(STRESSES) and fit.r_squared > 0.95


def test_packings_are_other_seeds_and_all_enter_the_fit(tmp_path):
    config = replace(SMALL, bonds=Bonds(enabled=False))
    both = calibrate(config, tmp_path, STRESSES, replace(FAST, packings=2))
    assert [t.packing_seed for t in both.tests] == [1, 1, 1, 2, 2, 2]
    assert (tmp_path / "packing_2" / "biaxial_6000Pa.txt").is_file()
    first, second = both.tests[:3], both.tests[3:]
    # Another packing of the same disks: another peak at the same confinement.
    assert all(a.peak_deviator != b.peak_deviator for a, b in zip(first, second))
    fit = mohr_coulomb_fit([t.sigma3 for t in both.tests], [t.sigma1 for t in both.tests])
    assert both.fit == fit and len(both.fit.residuals) == 6


def test_a_test_that_is_not_quasi_static_is_refused_before_lammps(tmp_path):
    with pytest.raises(ValueError, match="inertial number"):
        calibrate(SMALL, tmp_path, STRESSES, replace(FAST, rate=5.0))


def test_single_test_writes_history(tmp_path):
    result = run_biaxial(with_bond_strength(SMALL, 5.0), FAST, 4e3, tmp_path)
    rows = np.loadtxt(tmp_path / "biaxial_4000Pa.txt", ndmin=2)
    assert rows.shape[1] == 6 and rows[-1, 1] == pytest.approx(FAST.axial_strain, rel=0.05)
    assert 0 < result.peak_strain <= rows[-1, 1]
    assert result.bonds_at_peak <= result.bonds_created
    assert 0.1 < result.porosity < 0.3


@pytest.mark.long
def test_cli_calibrates_soil_b(tmp_path, capsys):
    parser = calibrate_cli.argparse.ArgumentParser(prog="cavein")
    calibrate_cli.register(parser.add_subparsers(dest="command"))
    # As the preset was calibrated (its header): two packings at each of 2, 5, 10 kPa.
    args = parser.parse_args(["calibrate", str(EXAMPLES / "soil_B.toml"), "--out", str(tmp_path),
                              "--packings", "2"])
    assert args.func(args) == 0
    record = json.loads((tmp_path / "calibration.json").read_text())
    assert len(record["tests"]) == 6
    # Soil B of the paper's Table 1, the model-test soil: within 15 % on both.
    assert record["fit"]["cohesion"] == pytest.approx(1810.0, rel=0.15)
    assert record["fit"]["friction_angle_deg"] == pytest.approx(35.56, rel=0.15)
    assert "Mohr-Coulomb" in capsys.readouterr().out


def test_fit_standard_errors_are_those_of_least_squares_and_match_the_scatter_of_refits():
    from scipy import stats

    kp = math.tan(math.radians(45 + 40.0 / 2)) ** 2
    sigma3 = np.repeat([2e3, 5e3, 10e3], 3)
    rng = np.random.default_rng(7)
    noise = 300.0
    sigma1 = kp * sigma3 + 2 * 200.0 * math.sqrt(kp) + rng.normal(0.0, noise, sigma3.size)
    fit = mohr_coulomb_fit(sigma3, sigma1)
    line = stats.linregress(sigma3, sigma1)
    # The intercept's and the slope's standard errors (and their covariance, -mean(sigma3)
    # times the slope's variance), carried to c and phi.
    dc_db, dc_dk = 1 / (2 * math.sqrt(line.slope)), -line.intercept / (4 * line.slope ** 1.5)
    variance = (dc_db ** 2 * line.intercept_stderr ** 2 + dc_dk ** 2 * line.stderr ** 2
                - 2 * dc_db * dc_dk * sigma3.mean() * line.stderr ** 2)
    assert fit.cohesion_standard_error == pytest.approx(math.sqrt(variance), rel=1e-9)
    assert fit.friction_angle_standard_error_deg == pytest.approx(
        math.degrees(line.stderr / ((1 + line.slope) * math.sqrt(line.slope))), rel=1e-9)
    # Over many draws of the same scatter, the fitted c spreads as the standard error says.
    refits = [mohr_coulomb_fit(sigma3, kp * sigma3 + 2 * 200.0 * math.sqrt(kp) + rng.normal(0.0, noise, sigma3.size))
              for _ in range(2000)]
    spread = np.std([f.cohesion for f in refits])
    assert np.mean([f.cohesion_standard_error for f in refits]) == pytest.approx(spread, rel=0.1)
