"""The tension map: reading tension calibrations, the unloading number, the table and figure."""
from __future__ import annotations

import doctest
import json

import numpy as np
import pytest

import cavein.coupling.study.tension_map as tension_map
from cavein.coupling.study.tension_map import TensionCase, bond_strength_of, find_cases, read_case, table, write


def record(tmp_path, name, strength=8.0, stress=2e3, tensions=(90.0, 110.0), kept=(700, 800), by_stress=False):
    bonds = ({"tensile_stress": strength, "tensile_strength": None} if by_stress
             else {"tensile_stress": None, "tensile_strength": strength})
    tests = [{"tensile_strength": t, "bonds_created": 1000, "bonds_at_start": k} for t, k in zip(tensions, kept)]
    payload = {"config": {"bonds": bonds, "particles": {"d_min": 0.0025, "d_max": 0.005}},
               "tension": {"settings": {"bonding_stress": stress}, "tests": tests, "mean_pa": float(np.mean(tensions)),
                           "standard_error_pa": float(np.std(tensions, ddof=1) / np.sqrt(len(tensions)))}}
    path = tmp_path / name / "calibration.json"
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps(payload))
    return path


def test_a_case_is_read_with_its_unloading_number(tmp_path):
    case = read_case(record(tmp_path, "bond_8N"))
    assert case.bond_strength == 8.0 and case.bonding_stress == 2e3
    assert case.mean_diameter == pytest.approx(0.00375)
    assert case.tensile_strength == pytest.approx(100.0) and case.bonds_kept == (0.7, 0.8)
    assert case.per_packing == (90.0, 110.0)
    # Bond strength over the mean contact force per metre at the bonding stress.
    assert case.unloading_number == pytest.approx(8.0 / (2e3 * 0.00375))
    assert case.tension_per_newton == pytest.approx(12.5)
    assert case.relative_tension == pytest.approx(100.0 * 0.00375 / 8.0)


def test_a_strength_given_as_a_stress_acts_on_the_mean_smaller_diameter():
    rng = np.random.default_rng(3)
    pairs = rng.uniform(0.0025, 0.005, size=(200_000, 2))
    config = {"bonds": {"tensile_stress": 36.0}, "particles": {"d_min": 0.0025, "d_max": 0.005}}
    assert bond_strength_of(config) == pytest.approx(36.0 * pairs.min(axis=1).mean(), rel=2e-3)


def test_a_calibration_without_tension_tests_is_refused_by_name(tmp_path):
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps({"config": {}, "tests": []}))
    with pytest.raises(ValueError, match="tension"):
        read_case(path)
    assert find_cases([tmp_path]) == []


def test_cases_are_found_and_ordered_and_written(tmp_path):
    record(tmp_path, "a/bond_20N", strength=20.0)
    record(tmp_path, "a/bond_8N", strength=8.0)
    record(tmp_path, "b/bond_8N", strength=8.0, stress=4e3, tensions=(10.0, 20.0))
    cases = find_cases([tmp_path / "a", tmp_path / "b"])
    assert [(c.bonding_stress, c.bond_strength) for c in cases] == [(2e3, 8.0), (2e3, 20.0), (4e3, 8.0)]
    text = table(cases)
    assert len(text.splitlines()) == 2 + 3 and "| 1.07 |" in text
    assert all(line.count("|") == 10 for line in text.splitlines())
    paths = write(cases, tmp_path / "out")
    assert [p.name for p in paths] == ["tension_map.json", "tension_map.md", "fig21_tension_map.png"]
    saved = json.loads(paths[0].read_text())
    assert saved["cases"][2]["unloading_number"] == pytest.approx(8.0 / (4e3 * 0.00375))
    assert paths[2].stat().st_size > 10_000


def test_the_tallest_hanging_block_follows_the_tension(tmp_path):
    weak = TensionCase("w", 8.0, 2e3, 0.00375, 97.0, 16.0, (0.75, 0.77))
    strong = TensionCase("s", 54.0, 2e3, 0.00375, 4280.0, 230.0, (1.0, 1.0))
    rows = table([weak, strong]).splitlines()[2:]
    # 97 Pa over (10.2 kN/m^3 + 4.47 gamma_w) = 1.8 mm; 4.28 kPa: 79 mm.
    assert rows[0].endswith("| 1.8 (0.23) |") and rows[1].endswith("| 79 (4.5e+02) |")


def test_main_refuses_folders_without_tension_tests(tmp_path, capsys):
    with pytest.raises(SystemExit):
        tension_map.main([str(tmp_path), "--out", str(tmp_path / "out")])
    assert "no calibration.json with tension tests" in capsys.readouterr().err


def test_docstring_examples():
    result = doctest.testmod(tension_map)
    assert result.attempted > 0 and result.failed == 0
