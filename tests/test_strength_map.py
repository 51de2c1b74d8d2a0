"""The strength map's measures on states whose answer is known: pulses, caves, clusters, cycles."""
from __future__ import annotations

import math
import types

import numpy as np
import pytest

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.study.caves import cave_height, falling_clusters, soil_at_opening
from cavein.coupling.study.impacts import impact_event
from cavein.coupling.study.strength_map import Impact, arch_cycles, regime


@pytest.mark.parametrize("duration", [0.002, 0.02])
def test_impulse_of_a_half_sine_pulse_converges_with_the_sampling(duration):
    # Above the quarter-rise level a half-sine of amplitude A and length T holds
    # A T / pi (1 + sqrt(1 - 1/16)) ... integrated exactly: A T / pi * 2 sin(acos(1/4)) less the level.
    amplitude, base = 6.0, 2.0
    exact_width = duration / math.pi * 2 * math.acos(0.25)
    exact_impulse = amplitude * duration / math.pi * 2 * math.sin(math.acos(0.25))
    errors = []
    for dt in (duration / 20, duration / 80, duration / 320):
        t = np.arange(0.0, 0.2, dt)
        p = base + np.where(np.abs(t - 0.1) < duration / 2, amplitude * np.cos(np.pi * (t - 0.1) / duration), 0.0)
        event = impact_event(t, p, 0.1, window_s=duration)
        assert event.baseline_kpa == pytest.approx(base)
        errors.append(abs(event.impulse_kpa_s - exact_impulse) / exact_impulse)
        assert event.duration_s == pytest.approx(exact_width, rel=0.15)
    assert errors[-1] < 0.02 and errors[2] < errors[0]


def test_a_grain_blow_and_a_block_fall_differ_by_their_impulse_not_their_peak():
    t = np.arange(0.0, 0.3, 2e-5)
    blow = 1.0 + 20.0 * np.exp(-((t - 0.1) / 2e-4) ** 2)
    block = 1.0 + 20.0 * np.exp(-((t - 0.1) / 2e-2) ** 2)
    a, b = impact_event(t, blow, 0.1), impact_event(t, block, 0.1)
    assert a.peak_kpa == pytest.approx(b.peak_kpa, rel=1e-3)
    assert b.impulse_kpa_s > 50 * a.impulse_kpa_s


def _ring():
    return types.SimpleNamespace(cx=0.2, cy=0.2, radius=0.05)


def test_cave_height_is_the_top_of_the_void_connected_to_the_opening():
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.02, dy=0.02, nx=20, ny=20)
    x, y = grid.centres()
    porosity = np.full(grid.shape, 0.2)
    ring = _ring()
    porosity[np.hypot(x - ring.cx, y - ring.cy) < ring.radius] = np.nan
    # A chimney from the left waist (the opening at 270-300 deg) up to y = 0.33 m...
    porosity[(x > 0.12) & (x < 0.16) & (y > 0.18) & (y < 0.33)] = 0.8
    # ... and a void elsewhere, not connected, higher up.
    porosity[(x > 0.30) & (y > 0.34)] = 0.9
    height = cave_height(porosity, grid, ring, (270.0, 300.0))
    assert height == pytest.approx(0.32 - (ring.cy + ring.radius))  # the top of the cells centred below 0.33 m
    porosity[(x > 0.12) & (x < 0.16)] = 0.2
    assert cave_height(porosity, grid, ring, (270.0, 300.0)) == 0.0


def test_falling_clusters_count_bonded_blocks():
    ids = np.arange(1, 11)
    falling = np.array([True] * 8 + [False] * 2)
    # A block of 6 (a chain 1-6), two loose grains (7, 8), a bond to a disk at rest (8-9).
    soil = falling_clusters(ids, falling, np.full(10, 0.002), 2000.0, [1, 2, 3, 4, 5, 8], [2, 3, 4, 5, 6, 9])
    disk = 2000.0 * math.pi * 0.002 ** 2
    assert soil.disks == 8 and soil.bonded_share == pytest.approx(6 / 8)
    assert soil.largest_cluster_kg_per_m == pytest.approx(6 * disk)
    assert soil.falling_kg_per_m == pytest.approx(8 * disk)


def test_the_soil_at_the_opening_counts_its_bonds_and_its_motion():
    # The model test's opening, 285 deg clockwise from the crown: left of the tunnel, 15 deg
    # above its waist.
    from cavein.coupling.config.strata import Opening, StrataConfig

    cx, cy = StrataConfig(opening=Opening(centre_deg=285.0)).opening_centre
    assert cx == pytest.approx(0.4 - 0.062 * math.cos(math.radians(15)))
    assert cy == pytest.approx(0.198 + 0.062 * math.sin(math.radians(15)))
    # A ring of 12 disks around it, 30 mm out, and one far away; six bonds between neighbours
    # at the start, two left at the end; the ring slid 2 mm down, the far disk 5 mm.
    angle = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    x = np.append(cx + 0.03 * np.cos(angle), 0.7)
    y = np.append(cy + 0.03 * np.sin(angle), 0.5)
    ids = np.arange(1, 14)
    frame = lambda t, dy: types.SimpleNamespace(time_s=t, ids=ids, x=x, y=y - dy)
    before, last = frame(1.9, np.zeros(13)), frame(2.0, np.append(np.full(12, 0.002), 0.005))
    ends = dict(xi=x[0:12:2], yi=y[0:12:2], xj=x[1:12:2], yj=y[1:12:2])
    start = types.SimpleNamespace(bonded=[True] * 6, **ends)
    end = types.SimpleNamespace(bonded=[True, True, False, False, False, False], **ends)
    soil = soil_at_opening(before, last, start, end, (cx, cy), 0.05)
    assert (soil.disks, soil.bonds_intact_at_start, soil.bonds_intact) == (12, 6, 2)
    assert soil.moved_max_m == pytest.approx(0.002) and soil.period_s == pytest.approx(0.1)


def test_arch_cycles_are_peaks_each_followed_by_the_trough_before_the_next():
    t = np.arange(0.0, 2.0, 0.01)
    crown = 5.0 + sum(3.0 * np.exp(-((t - c) / 0.05) ** 2) for c in (0.3, 0.9, 1.5))
    crown -= sum(2.0 * np.exp(-((t - c) / 0.05) ** 2) for c in (0.6, 1.2))
    cycles = arch_cycles(t, crown, 1.0)
    assert [round(c["formed_s"], 2) for c in cycles] == [0.3, 0.9, 1.5]
    assert [round(c["failed_s"], 2) for c in cycles][:2] == [0.6, 1.2]


def test_regime_rules():
    strata = types.SimpleNamespace(opening_deg=(270.0, 300.0), tunnel_geometry=_ring(),
                                   particles=types.SimpleNamespace(density=2700.0))
    t = np.arange(0.0, 2.0, 0.01)
    # The opening's breach within its first intervals, then nothing: the face stands; an
    # inrush that went on well past the breach, then stopped: the erosion stopped.
    standing = np.minimum(t, 0.03)
    assert regime(t, standing, 0.0, [], strata, 0.004) == "face stands"
    assert regime(t, np.minimum(t, 0.3), 0.0, [], strata, 0.004) == "erosion stops"
    eroding = t.copy()
    disk = 2700.0 * math.pi * 0.004 ** 2 / 4

    def falling(share, cluster_disks):
        return Impact(1.0, 5.0, 0.01, 0.01, 0.0, 8.0, 0.01, 0.01, falling_disks=100,
                      falling_bonded_share=share, largest_falling_cluster_kg_per_m=cluster_disks * disk)
    assert regime(t, eroding, 0.2, [falling(0.1, 3)], strata, 0.004) == "grain rain"
    assert regime(t, eroding, 0.2, [falling(0.1, 40)], strata, 0.004) == "blocks"
    assert regime(t, eroding, 0.2, [falling(0.7, 3)], strata, 0.004) == "blocks"


def test_regime_figure_of_two_cases(tmp_path):
    from cavein.coupling.report.regime_figure import regime_figure

    rows = [{"name": "a", "bond": "8 N", "face_number": 4.6, "regime": "blocks", "inrush_kg_per_m": {"2": 9.0},
             "impacts": [{"crown_mean_peak_kpa": 6.0, "sector_peak_kpa": 15.0, "falling_bonded_share": 0.8}],
             "paper_sequence": True},
            {"name": "b", "bond": "36 Pa", "face_number": None, "regime": "grain rain",
             "inrush_kg_per_m": {"2": 20.0}, "impacts": [], "paper_sequence": False}]
    png = regime_figure(rows, tmp_path / "map")
    assert png.stat().st_size > 10_000 and png.with_suffix(".svg").is_file()


def test_the_surface_settlement_of_a_run_without_a_surface_layer_comes_from_its_dumps():
    import pathlib
    import types

    from cavein.coupling.config.study import load_study_config
    from cavein.coupling.report.run_data import DiskFrame
    from cavein.coupling.study.strength_map import surface_settlement_from_dumps

    strata = load_study_config(pathlib.Path(__file__).resolve().parents[1] / "examples" / "model_test.toml").run.strata
    d, ring = strata.particles.d_max, strata.tunnel_geometry
    x, y = np.mgrid[d / 2:strata.domain.width:d, d / 3:strata.domain.height - 0.006:d].reshape(2, -1)
    ids = np.arange(1, x.size + 1)
    top = y > y.max() - d / 2
    over = np.abs(x - ring.cx) < ring.radius
    surface = top & over
    # The surface over the tunnel sinks 3 mm by 0.2 s; one of its disks is lost at 0.3 s
    # after falling 10 mm, and keeps that fall; the rest of the box stays.
    frames = []
    lost = ids[surface][0]
    for t, fall in ((0.0, 0.0), (0.1, 0.0005), (0.2, 0.003), (0.3, 0.003)):
        yy = y - np.where(surface, fall, 0.0)
        yy[ids == lost] = y[ids == lost] - (0.010 if t >= 0.2 else fall)
        keep = ids != lost if t >= 0.3 else np.ones(ids.size, bool)
        frames.append(DiskFrame(int(t * 1e4), t, ids[keep], x[keep], yy[keep], np.full(keep.sum(), d / 2)))
    run = types.SimpleNamespace(strata=strata, dumps=tuple((f.time_s, None) for f in frames),
                                first_dump=lambda: frames[0],
                                nearest_dump=lambda t: frames[int(round(t / 0.1))])
    height, times, settlement = surface_settlement_from_dumps(run)
    n = surface.sum()
    assert height == 0.4 and times.tolist() == [0.0, 0.1, 0.2, 0.3]
    np.testing.assert_allclose(settlement, [0.0, 0.0005, ((n - 1) * 0.003 + 0.010) / n, ((n - 1) * 0.003 + 0.010) / n],
                               rtol=1e-9, atol=1e-12)


def test_the_bond_label_reads_the_recorded_config():
    import dataclasses
    import json
    import pathlib

    from cavein.coupling.config.run import load_run_config
    from cavein.coupling.study.strength_map import bond_label

    base = load_run_config(pathlib.Path(__file__).resolve().parents[1] / "examples" / "model_test_table2_pa.toml")
    recorded = json.loads(json.dumps(dataclasses.asdict(base), default=str))   # as the series keeps it
    assert bond_label(recorded) == "36 Pa"
    forces = dataclasses.replace(base.strata.bonds, tensile_stress=None, shear_stress=None, tensile_strength=12.1,
                                 shear_strength=12.1)
    recorded["strata"]["bonds"] = dataclasses.asdict(forces)
    assert bond_label(recorded) == "12.1 N"
    recorded["strata"]["bonds"]["shear_strength"] = 60.0
    assert bond_label(recorded) == "12.1 N tension, 60 N shear"
    recorded["strata"]["bonds"]["enabled"] = False
    assert bond_label(recorded) == "no bonds"


def test_an_impact_is_a_rise_over_five_ms_not_a_standing_load_or_a_grains_blow():
    from dataclasses import asdict

    from cavein.coupling.study.strength_map import CaseOutcome, paper_checks

    def outcome(*impacts):
        return CaseOutcome(name="c", bond="9.2 N", end_time_s=2.0, bonds_broken_at_rest=0, bonds_broken_end=0,
                           bonds_total=1, inrush_kg_per_m={"1": 4.0}, arch_cycles=[], cave_height_max_m=0.0,
                           impacts=[asdict(i) for i in impacts], impacts_grow=False, layer_passes_1mm_s={},
                           load_240_ratio=None, load_60_120_ratio=None, ring=None, face_number=None, regime="")

    key = "an impact rises 10 kPa or more above the load before it, over 5 ms"
    # time, crown mean peak/duration/impulse, sector, its peak, duration (s), impulse (kPa s), before
    standing = Impact(1.5, 8.0, 0.002, 1e-4, 30.0, 19.5, 0.0016, 0.00019, sector_before_kpa=19.3)
    blow = Impact(1.6, 7.8, 1e-4, 1e-4, 330.0, 11.8, 0.00006, 0.00048, sector_before_kpa=0.2)
    block = Impact(1.7, 12.0, 0.01, 0.1, 0.0, 17.0, 0.010, 0.14, sector_before_kpa=3.0)
    assert not paper_checks(outcome(standing, blow))[key]
    assert paper_checks(outcome(standing, block))[key]


def test_the_ring_points_of_the_paper_sequence():
    from cavein.coupling.study.strength_map import _crown_and_invert_first

    def ring(*hinges):
        return {"hinges_in_order": [{"angle_deg": a, "moment": m} for a, m in hinges]}
    # The paper's order: 12 and 168, then 80 and 304 deg.
    assert _crown_and_invert_first(ring((12, 5), (168, 5), (80, 6), (304, 6)))
    # The model test at 9.2 N: 236 (neither), then 304, 12 and 80, then 356; no invert hinge.
    assert not _crown_and_invert_first(ring((236, 1), (304, 4), (12, 4), (80, 4), (356, 5)))
    assert not _crown_and_invert_first(ring((12, 3), (80, 3), (190, 4)))
    assert not _crown_and_invert_first(None)


def test_the_table_against_the_paper_gives_each_point_measured_and_judged_per_run():
    from dataclasses import asdict

    import dataclasses

    from cavein.coupling.study.against_paper import table
    from cavein.coupling.study.strength_map import CaseOutcome, paper_checks

    block = Impact(1.7, 12.0, 0.01, 0.1, 0.0, 17.0, 0.010, 0.14, sector_before_kpa=3.0)
    runs = []
    for name, ratio in (("seed-1", 1.1), ("seed-2", 1.8)):
        outcome = CaseOutcome(name=name, bond="9.2 N", end_time_s=2.0, bonds_broken_at_rest=0, bonds_broken_end=0,
                              bonds_total=1, inrush_kg_per_m={"1": 4.0}, arch_cycles=[{}, {}],
                              cave_height_max_m=0.0, impacts=[asdict(block)], impacts_grow=None,
                              layer_passes_1mm_s={"0.000": 0.5, "0.100": 0.7}, load_240_ratio=0.6,
                              load_60_120_ratio=ratio,
                              ring={"collapse_moment": 5, "collapse_kind": "impact", "hinges_in_order": [
                                  {"angle_deg": 12.0, "moment": 4}, {"angle_deg": 168.0, "moment": 4},
                                  {"angle_deg": 80.0, "moment": 5}]},
                              face_number=None, regime="blocks")
        outcome.paper_checks = paper_checks(outcome)
        runs.append(outcome)
    lines = table(runs).splitlines()
    assert lines[0] == "| the paper | seed-1 | seed-2 |" and len(lines) == 2 + len(runs[0].paper_checks)
    side = next(line for line in lines if line.startswith("| 60-120 deg"))
    assert "x 1.1: holds" in side and "x 1.8: does not hold" in side
    assert "at most 14 kPa: holds" in next(line for line in lines if "over 5 ms" in line)
    assert "at moment 5 (impact): holds" in lines[-1]
    assert "4 kg/m at 1 s: holds" in lines[2]
    # A run that reached the surface before 1 s is judged on its inrush at 0.5 s.
    early = dataclasses.replace(runs[0], inrush_kg_per_m={"0.5": 2.0, "1": None})
    assert paper_checks(early)["inrush above 0.5 kg/m within 1 s"]
    assert "2 kg/m at 0.5 s: holds" in table([dataclasses.replace(early, paper_checks=paper_checks(early))]).splitlines()[2]
    assert "12@4, 168@4, 80@5: holds" in next(line for line in lines if line.startswith("| hinges"))


def test_the_largest_block_is_the_width_where_the_arch_number_is_one():
    from cavein.coupling.study.strength_numbers import arch_number, largest_block

    width, disks = largest_block(250.0, 40.0, 10.2e3, 4.47, 0.00375)
    assert arch_number(250.0, 40.0, 10.2e3, 4.47, width) == pytest.approx(1.0)
    # Width goes as c, a square block's disks as c^2.
    wider, more = largest_block(500.0, 40.0, 10.2e3, 4.47, 0.00375)
    assert wider == pytest.approx(2 * width) and more == pytest.approx(4 * disks)
    assert disks == pytest.approx(width ** 2 * 0.8 / (math.pi * 0.00375 ** 2 / 4))


def test_a_hanging_block_is_as_wide_as_the_tension_over_its_load_carries():
    from cavein.coupling.flow.water import GAMMA_W
    from cavein.coupling.study.strength_numbers import largest_hanging_block

    width, disks = largest_hanging_block(800.0, 10.2e3, 4.47, 0.00375)
    # The tension across the top of the block carries its buoyant weight and the seepage.
    assert 800.0 * width == pytest.approx((10.2e3 + 4.47 * GAMMA_W) * width ** 2)
    wider, more = largest_hanging_block(1600.0, 10.2e3, 4.47, 0.00375)
    assert wider == pytest.approx(2 * width) and more == pytest.approx(4 * disks)
    assert largest_hanging_block(0.0, 10.2e3, 4.47, 0.00375) == (0.0, 0.0)
    with pytest.raises(ValueError, match="tensile_strength"):
        largest_hanging_block(-1.0, 10.2e3, 4.47, 0.00375)


def _row(name, bond, face_number, regime, inrush):
    from cavein.coupling.study.strength_map import CaseOutcome

    return CaseOutcome(name=name, bond=bond, end_time_s=2.0, bonds_broken_at_rest=0, bonds_broken_end=0,
                       bonds_total=1, inrush_kg_per_m={"2": inrush}, arch_cycles=[], cave_height_max_m=0.0,
                       impacts=[], impacts_grow=None, layer_passes_1mm_s={}, load_240_ratio=None,
                       load_60_120_ratio=None, ring=None, face_number=face_number, regime=regime, seed=1)


def test_a_case_measured_again_replaces_its_earlier_row_and_the_rest_are_kept_in_order():
    from cavein.coupling.study.strength_map import merge_cases

    earlier = [_row("bond_8N", "8 N", 4.65, "grain rain", 18.3), _row("bond_20N", "20 N", 11.6, "face stands", 0.14)]
    again = _row("bond_8N", "8 N", 4.65, "grain rain", 25.0)
    new = _row("bond_13.9N", "13.9 N", 8.1, "face stands", 0.14)
    rows = merge_cases([new, again], earlier)
    assert [r.name for r in rows] == ["bond_8N", "bond_13.9N", "bond_20N"]
    assert rows[0].inrush_kg_per_m == {"2": 25.0}


def test_the_map_of_an_empty_sweep_folder_draws_the_cases_measured_before(tmp_path):
    import json
    from dataclasses import asdict

    from cavein.coupling.study.strength_map import main

    before = tmp_path / "before.json"
    before.write_text(json.dumps({"cases": [asdict(_row("bond_8N", "8 N", 4.65, "grain rain", 18.3))]}))
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    assert main([str(sweep), "--measured", str(before)]) == 0
    assert [c["name"] for c in json.loads((sweep / "strength_map.json").read_text())["cases"]] == ["bond_8N"]
    assert "bond_8N" in (sweep / "strength_map.md").read_text()
    assert (sweep / "strength_map.png").is_file()
    with pytest.raises(SystemExit):
        main([str(sweep), "--measured", str(tmp_path / "missing.json")])
