"""The shipped presets: every one is a valid study; the quick preset starts (CI) and, as a long
test, does what the README says of it: a cave over the opening, a load redistribution on
the crown, a ring analysis in its report."""
from __future__ import annotations

import dataclasses
import json
import pathlib

import numpy as np
import pytest

from cavein.coupling.leakage.moments import crown_pressure_kpa
from cavein.coupling.output.series import read_time_series
from cavein.coupling.study.run import run_study
from cavein.coupling.config.study import load_study_config
from cavein.coupling.study.sweep import load_sweep

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("name, res_at_least", [("quick", 10.0), ("model_test", 16.0), ("model_test_soilB", 16.0),
                                                ("model_test_table2_pa", 16.0), ("paper", 45.0),
                                                ("paper_window", 45.0)])
def test_presets_are_valid_studies_and_meet_the_particle_size_check(name, res_at_least):
    study = load_study_config(EXAMPLES / f"{name}.toml")
    strata = study.run.strata
    assert not strata.particles.allow_small_res and strata.res >= res_at_least
    # The paper's tunnel and opening in every preset: 124 mm, 5 cm of arc over the 270/300 sectors.
    assert strata.tunnel.diameter == pytest.approx(0.124) and strata.opening.arc_length == pytest.approx(0.05)
    start, end = strata.opening_deg
    assert start < 270 < 300 < end
    assert study.run.coupling.interval == pytest.approx(0.01)


def test_paper_preset_is_the_papers_model():
    strata = load_study_config(EXAMPLES / "paper.toml").run.strata
    assert (strata.domain.width, strata.domain.height, strata.tunnel.crown_depth) == pytest.approx((0.8, 0.66, 0.4))
    assert (strata.particles.d_min, strata.particles.d_max) == pytest.approx((0.25e-3, 2.5e-3))
    c = strata.contacts
    assert (c.kn, c.ks, c.friction, c.wall_kn, c.wall_ks, c.wall_friction, c.damping) == pytest.approx(
        (1e8, 5e7, 0.8, 1e8, 1e8, 0.6, 0.7))


def test_paper_window_is_paper_toml_around_the_tunnel():
    # The window keeps paper.toml's grains, contacts, bonds, timestep and coupling; its box is
    # 300 x 300 mm centred on the tunnel, and its water table the paper's ground surface.
    paper, window = (load_study_config(EXAMPLES / f"{name}.toml").run for name in ("paper", "paper_window"))
    for section in ("particles", "contacts", "bonds", "opening"):
        assert getattr(window.strata, section) == getattr(paper.strata, section), section
    assert window.timestep == paper.timestep and window.steps_per_interval == paper.steps_per_interval
    assert (window.coupling.cell, window.coupling.soil, window.coupling.drag_law) == (
        paper.coupling.cell, paper.coupling.soil, paper.coupling.drag_law)
    assert (window.strata.domain.width, window.strata.domain.height) == pytest.approx((0.3, 0.3))
    ring = window.strata.tunnel_geometry
    assert (ring.cx, ring.cy) == pytest.approx((0.15, 0.15))
    paper_surface_above_crown = paper.strata.tunnel.crown_depth
    assert window.water_table == pytest.approx(ring.cy + ring.radius + paper_surface_above_crown)
    assert window.intervals == 3


def test_sweep_example_cases_are_valid():
    sweep = load_sweep(EXAMPLES / "sweep.toml")
    assert {c.config.run.coupling.soil for c in sweep.cases} == {"A", "B", "C", "D"}
    assert len(sweep.cases) >= 8


def _short(study, duration):
    run = dataclasses.replace(study.run, coupling=dataclasses.replace(study.run.coupling, duration=duration))
    return dataclasses.replace(study, run=run)


def test_quick_preset_starts_and_reports(tmp_path, bed_cache):
    study = _short(load_study_config(EXAMPLES / "quick.toml"), 0.03)
    result = run_study(study, tmp_path, cache=bed_cache, progress=False)
    series = read_time_series(tmp_path / "series.h5")
    assert series.rows == 4 and np.all(np.isfinite(series["sector_pressure_kpa"]))
    summary = json.loads(result.summary.read_text())
    assert summary["key_moments"][0]["kind"] == "leak_start" and summary["ring"] is not None
    # The report opens with the bed's loads at rest against the geostatic pressure (Fig. 6).
    assert result.figures[0].number == 6 and result.figures[0].png.is_file()
    assert f"figures/{result.figures[0].png.name}" in result.report.read_text()


@pytest.mark.long
def test_quick_preset_forms_a_cave_and_redistributes_the_crown_load(tmp_path, bed_cache):
    study = load_study_config(EXAMPLES / "quick.toml")
    result = run_study(study, tmp_path, cache=bed_cache, progress=False)
    series = read_time_series(tmp_path / "series.h5")
    settlement = np.asarray(series["layer_settlement_m"])
    # A cave: the layer at the crown settles while the soil a cover's depth above it stays put.
    assert settlement[-1, 0] > 2e-3 and settlement[-1, 0] > 3 * abs(settlement[-1, -1])
    assert series["inrush_mass_kg_per_m"][-1] > 1.0
    crown = crown_pressure_kpa(np.asarray(series["sector_pressure_kpa"]))
    assert crown.max() - crown.min() > 0.2 * crown[0]
    summary = json.loads(result.summary.read_text())
    assert len(summary["key_moments"]) >= 3 and summary["ring"] is not None


def test_model_test_variants_differ_from_the_model_test_only_in_their_bonds():
    # The soil-B and 36 Pa presets and the strength map's cases are the model test but for
    # the bond strength: what the map finds holds for the preset it picks.
    from cavein.coupling.study.sweep import load_sweep

    base = load_study_config(EXAMPLES / "model_test.toml").run
    others = [load_study_config(EXAMPLES / f"{name}.toml").run for name in ("model_test_soilB", "model_test_table2_pa")]
    others += [case.config.run for case in load_sweep(EXAMPLES / "strength_map.toml").cases]
    for run in others:
        for section in ("domain", "tunnel", "opening", "particles", "contacts"):
            assert getattr(run.strata, section) == getattr(base.strata, section), section
        assert (run.coupling.soil, run.coupling.drag_law, run.coupling.cell, run.timestep) == (
            base.coupling.soil, base.coupling.drag_law, base.coupling.cell, base.timestep)
    strengths = sorted(c.config.run.strata.bonds.tensile_strength for c in load_sweep(EXAMPLES / "strength_map.toml").cases
                       if c.config.run.strata.bonds.tensile_stress is None)
    assert len(strengths) >= 10 and strengths[0] <= 0.5 and strengths[-1] >= 54


def test_the_model_test_checks_each_change_one_thing():
    # issue 32, point 6: each check is the model test but for its one change.
    from cavein.coupling.config.physics import changed_physics, physics_keys

    base = load_study_config(EXAMPLES / "model_test.toml")
    expected = {"as_is": set(), "light_damping": {"coupling.damping"},
                "soft_contacts": {"strata.contacts.kn_N_per_m", "strata.contacts.ks_N_per_m",
                                  "strata.contacts.wall_kn_N_per_m", "strata.contacts.wall_ks_N_per_m"}}
    for name, keys in expected.items():
        check = load_study_config(EXAMPLES / "model_test_checks" / f"{name}.toml")
        changed = {c.split(":")[0] for c in changed_physics(physics_keys(base.run), check.run)}
        assert changed == keys, name
        assert check.ring == base.ring, name
