"""Ensembles over packing seeds (issue 29, 1): the statistics, the bed's criteria, the parts
of ``ensemble.json`` and the figures, on synthetic member outputs whose answers are known;
and (CI-short) a two-seed ensemble of the tiny preset run end to end by ``cavein ensemble``.
"""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from cavein.coupling.output.series import Column, TimeSeriesWriter, read_time_series
from cavein.coupling.study import ensemble_stats as stats
from cavein.coupling.study.ensemble import (SEED_KEY, history_bands, load_ensemble, member_name, moment_spread,
                                     ring_record)
from cavein.coupling.study.run import write_loads_csv
from cavein.structural.loads import LoadTable

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("text, seeds", [("1-5", (1, 2, 3, 4, 5)), ("1,3,7", (1, 3, 7)), ("4", (4,)),
                                         (" 2 - 3 , 9", (2, 3, 9)), ("0-1", (0, 1))])
def test_seed_lists(text, seeds):
    assert stats.parse_seeds(text) == seeds


@pytest.mark.parametrize("text, words", [("5-1", "backwards"), ("1,1", "twice"), ("a", "not a seed"),
                                         ("-3", "not a seed"), ("1,,2", "not a seed"), ("1.5", "not a seed")])
def test_bad_seed_lists_are_named(text, words):
    with pytest.raises(ValueError, match=words):
        stats.parse_seeds(text)


def test_at_rest_statistics_against_numpy():
    rng = np.random.default_rng(4)
    loads = rng.uniform(1.0, 5.0, (7, 12))
    reference = rng.uniform(2.0, 4.0, (7, 12))
    s = stats.at_rest_statistics(loads, reference)
    assert s.n == 7
    np.testing.assert_allclose(s.mean, loads.mean(axis=0))
    # Sample standard deviation, by hand.
    by_hand = np.sqrt(((loads - loads.mean(axis=0)) ** 2).sum(axis=0) / 6)
    np.testing.assert_allclose(s.std, by_hand)
    np.testing.assert_allclose(s.standard_error, by_hand / np.sqrt(7))
    np.testing.assert_allclose(s.geostatic, reference.mean(axis=0))
    record = json.loads(json.dumps(s.to_dict()))
    assert record["n"] == 7 and len(record["mean_kpa"]) == 12
    np.testing.assert_allclose(record["mean_over_geostatic"], loads.mean(axis=0) / reference.mean(axis=0))


def test_one_member_has_no_spread_and_mirrors_need_the_tolerance():
    loads = np.full((1, 12), 2.0)
    loads[0, 9] = 3.0   # 270 deg 50 % above 90 deg: no standard error to hide it in
    criteria = stats.bed_criteria(stats.at_rest_statistics(loads, np.full(12, 2.0)))
    pair = next(m for m in criteria["mirrors"] if m["pair_deg"] == [90, 270])
    assert not pair["holds"] and pair["relative_difference"] == pytest.approx(1 / 3)
    assert not criteria["holds"]


def symmetric_geostatic() -> np.ndarray:
    return np.array([2.6, 2.6, 2.4, 2.5, 3.0, 3.9, 4.3, 3.9, 3.0, 2.5, 2.4, 2.6])


def test_bed_criteria_each_way_to_fail():
    geo = symmetric_geostatic()
    exact = stats.bed_criteria(stats.at_rest_statistics(np.array([geo, geo]), geo))
    assert exact["holds"] and exact["invert_over_crown"] == pytest.approx(geo[[5, 6, 7]].mean() / geo[[11, 0, 1]].mean())
    # A quarter 30 % high fails the quarter criterion (25 %) and nothing else.
    high = geo.copy()
    high[[2, 3, 4]] *= 1.3
    c = stats.bed_criteria(stats.at_rest_statistics(np.array([high, high]), geo))
    assert not c["quarters"]["right waist"]["holds"] and c["quarters"]["left waist"]["holds"]
    # A weak invert.
    weak = geo.copy()
    weak[[5, 6, 7]] = 0.7 * geo[[11, 0, 1]].mean()
    assert not stats.bed_criteria(stats.at_rest_statistics(np.array([weak, weak]), geo))["invert_holds"]


def test_mirror_pair_within_two_standard_errors_holds():
    geo = symmetric_geostatic()
    # 270 deg averages 1.6 times 90 deg over four members, but scatters widely: the
    # difference (1.5 kPa) is 1.73 standard errors of it (std sqrt(3) kPa, over sqrt(4) members;
    # 90 deg does not scatter).
    members = np.tile(geo, (4, 1))
    members[:, 9] = geo[9] * 1.6 + np.array([-1.5, 1.5, -1.5, 1.5])
    s = stats.at_rest_statistics(members, geo)
    pair = next(m for m in stats.bed_criteria(s)["mirrors"] if m["pair_deg"] == [90, 270])
    assert pair["relative_difference"] > 0.3
    assert pair["difference_in_standard_errors"] == pytest.approx(1.5 / (np.sqrt(3.0) / 2.0), rel=1e-9)
    assert pair["holds"]
    # The same mean with no scatter fails.
    members[:, 9] = geo[9] * 1.6
    pair = next(m for m in stats.bed_criteria(stats.at_rest_statistics(members, geo))["mirrors"]
                if m["pair_deg"] == [90, 270])
    assert not pair["holds"]


def test_bands_are_percentiles_over_members_and_skip_missing():
    values = np.arange(11.0)[:, None] * np.ones((1, 3))
    values[10, 2] = np.nan
    b = stats.bands(values)
    np.testing.assert_allclose(b["median"], [5.0, 5.0, 4.5])
    np.testing.assert_allclose(b["p10"], [1.0, 1.0, 0.9])
    np.testing.assert_allclose(b["p90"], [9.0, 9.0, 8.1])


def write_member_series(path: pathlib.Path, rows: int, scale: float) -> None:
    columns = [Column("time_s", "s"), Column("sector_pressure_kpa", "kPa", 12),
               Column("sector_pressure_mean_kpa", "kPa", 12), Column("inrush_mass_kg_per_m", "kg/m"),
               Column("layer_settlement_m", "m", 2)]
    with TimeSeriesWriter.create(path, columns, {"layer_heights_m": [0.0, 0.01]}) as out:
        for k in range(rows):
            out.append({"time_s": 0.01 * k, "sector_pressure_kpa": [scale * (1 + k)] * 12,
                        "sector_pressure_mean_kpa": [scale * (1 + k)] * 12,
                        "inrush_mass_kg_per_m": scale * k, "layer_settlement_m": [-1e-3 * scale * k, 0.0]})


def test_history_bands_over_synthetic_members(tmp_path):
    # Members scaled 1..5: the median is member 3's, the 10 % point 1.4 times member 1's ...
    series = []
    for scale in (1.0, 2.0, 3.0, 4.0, 5.0):
        write_member_series(tmp_path / f"{scale}.h5", 4 if scale != 5.0 else 3, scale)
        series.append(read_time_series(tmp_path / f"{scale}.h5"))
    h = history_bands(series)
    assert h["members"] == 5 and h["time_s"] == pytest.approx([0.0, 0.01, 0.02])  # the shortest member's rows
    crown = h["crown_pressure_kpa"]
    np.testing.assert_allclose(crown["median"], 3.0 * np.arange(1, 4))
    np.testing.assert_allclose(crown["p10"], 1.4 * np.arange(1, 4))
    np.testing.assert_allclose(crown["p90"], 4.6 * np.arange(1, 4))
    np.testing.assert_allclose(np.asarray(h["layer_settlement_m"]["median"])[:, 0], -3e-3 * np.arange(3))
    np.testing.assert_allclose(h["inrush_mass_kg_per_m"]["median"], 3.0 * np.arange(3))
    json.dumps(h)


def summary(times, crowns, kinds, convergence, collapse=None):
    moments = [{"number": k + 1, "kind": kind, "time_s": t, "crown_pressure_kpa": c,
                "convergence_prototype_mm": u, "hinges_deg": [], "ring_collapsed": False}
               for k, (t, c, kind, u) in enumerate(zip(times, crowns, kinds, convergence))]
    return {"key_moments": moments, "impacts_kpa": [c for c, kind in zip(crowns, kinds) if kind == "impact"],
            "ring": {"collapse_moment": collapse, "hinges_in_order": []}}


def test_moment_spread():
    summaries = [summary([0.0, 0.1, 0.3], [3.0, 1.0, 9.0], ["leak_start", "arch_formed", "impact"], [1.0, 2.0, 5.0]),
                 summary([0.0, 0.2], [3.4, 2.0], ["leak_start", "arch_formed"], [1.4, 4.0])]
    m = moment_spread([1, 2], summaries)
    first, second, third = m["by_number"]
    assert first["crown_pressure_kpa"]["mean"] == pytest.approx(3.2)
    assert first["crown_pressure_kpa"]["std"] == pytest.approx(np.std([3.0, 3.4], ddof=1))
    assert second["time_s"]["min"] == 0.1 and second["time_s"]["max"] == 0.2
    assert third["time_s"]["n"] == 1 and third["time_s"]["std"] is None
    assert m["impacts_kpa"] == [{"n": 1, "mean": 9.0, "std": None, "min": 9.0, "max": 9.0}]
    assert [r["number"] for r in m["members"]["2"]] == [1, 2]


def test_ring_on_the_mean_loads_is_the_ring_on_the_averaged_table(tmp_path):
    # Two members whose loads at moments 1 and 2 average to a known table: the ring on the
    # mean loads must be the ring analysed on that table directly.
    from cavein.coupling.config.study import load_study_config
    from cavein.structural.sequence import analyse

    base = load_study_config(EXAMPLES / "quick.toml")
    angles = np.arange(12) * 30.0
    uniform = 20.0 + 5.0 * np.cos(np.radians(angles))
    files, summaries = [], []
    for k, factor in enumerate((0.8, 1.2)):
        rows = [(m, a, float(p * factor * m), 0.0, 1.0) for m in (1, 2) for a, p in zip(angles, uniform)]
        path = write_loads_csv(LoadTable.from_rows(rows), tmp_path / f"m{k}" / "loads.csv")
        files.append(path)
        summaries.append(summary([0.0, 0.1], [1.0, 2.0], ["leak_start", "impact"], [0.0, 0.0], collapse=None))
    record = ring_record(base, [1, 2], summaries, files)
    expected = analyse(base.ring, LoadTable.from_rows(
        [(m, a, float(p * m), 0.0, 1.0) for m in (1, 2) for a, p in zip(angles, uniform)]))
    got = record["mean_loads"]
    assert got["moments"] == [1, 2]
    np.testing.assert_allclose(got["convergence_prototype_mm"],
                               [r["convergence_prototype_mm"] for r in expected.to_dict()["moments"]], rtol=1e-9)
    assert got["collapse_moment"] == expected.collapse_moment
    assert record["collapse_moment"]["members_collapsed"] == 0
    # Members whose second moments differ in kind share only the first.
    summaries[1] = summary([0.0, 0.1], [1.0, 2.0], ["leak_start", "arch_formed"], [0.0, 0.0])
    assert ring_record(base, [1, 2], summaries, files)["mean_loads"]["moments"] == [1]


def test_ensemble_members_differ_only_in_the_seed():
    ensemble = load_ensemble(EXAMPLES / "tiny.toml", (3, 5))
    assert [c.name for c in ensemble.sweep.cases] == [member_name(3), member_name(5)]
    assert [c.config.run.strata.particles.seed for c in ensemble.sweep.cases] == [3, 5]
    assert all(c.overrides == {SEED_KEY: c.config.run.strata.particles.seed} for c in ensemble.sweep.cases)
    a, b = (c.config.run.strata for c in ensemble.sweep.cases)
    assert a.level_key() != b.level_key()
    import dataclasses
    assert dataclasses.replace(a, particles=b.particles) == b


def test_a_failed_member_is_reported_and_none_finished_gives_an_empty_record(tmp_path):
    from cavein.coupling.study.ensemble import collect

    ensemble = load_ensemble(EXAMPLES / "tiny.toml", (1, 2))
    (tmp_path / "sweep.json").write_text(json.dumps({"source": "x", "cases": [], "failed": [
        {"name": member_name(2), "set": {SEED_KEY: 2}, "folder": member_name(2), "error": "RunStopped: unstable"}]}))
    record = collect(ensemble, tmp_path)
    assert record["failed"] == [{"seed": 2, "error": "RunStopped: unstable"}]
    assert record["seeds"] == [] and record["at_rest"] is None and record["history"] is None


TINY_SHORT_S = 0.03


@pytest.fixture(scope="module")
def tiny_ensemble(tmp_path_factory, bed_cache):
    """``cavein ensemble`` on the tiny preset cut to 0.03 s, seeds 1 and 2, on the session's
    bed cache (most of the time is the two beds, which other tests share)."""
    from cavein.coupling.cli import main

    folder = tmp_path_factory.mktemp("ensemble")
    text = (EXAMPLES / "tiny.toml").read_text().replace("duration_s = 0.1", f"duration_s = {TINY_SHORT_S}")
    assert f"duration_s = {TINY_SHORT_S}" in text
    config = folder / "tiny_short.toml"
    config.write_text(text)
    assert main(["ensemble", str(config), "--seeds", "1,2", "--out", str(folder / "out"),
                 "--cache", str(bed_cache), "--quiet"]) == 0
    return folder / "out", config


def test_tiny_ensemble_end_to_end(tiny_ensemble):
    import cavein
    from cavein.coupling.leakage.moments import crown_pressure_kpa
    from cavein.coupling.study.run import load_history

    out, _ = tiny_ensemble
    record = json.loads((out / "ensemble.json").read_text())
    assert record["format"] == "cavein ensemble" and record["seeds"] == [1, 2] and record["failed"] == []
    members = [json.loads((out / member_name(s) / "summary.json").read_text()) for s in (1, 2)]
    assert [m["config"]["strata"]["particles"]["seed"] for m in members] == [1, 2]
    # At rest: the statistics of the two members' own bed records.
    beds = [json.loads(read_time_series(out / member_name(s) / "series.h5").metadata["bed"]) for s in (1, 2)]
    loads = np.array([b["sector_pressure_kpa"] for b in beds])
    rest = record["at_rest"]
    assert rest["n"] == 2
    np.testing.assert_allclose(rest["mean_kpa"], loads.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(rest["standard_error_kpa"], loads.std(axis=0, ddof=1) / np.sqrt(2), rtol=1e-12)
    assert not np.allclose(loads[0], loads[1])   # two packings, two load sets
    # Through the leak: for two members the median is their mean.
    series = [read_time_series(out / member_name(s) / "series.h5") for s in (1, 2)]
    crown = np.array([crown_pressure_kpa(load_history(s)["mean"]) for s in series])
    np.testing.assert_allclose(record["history"]["crown_pressure_kpa"]["median"], crown.mean(axis=0), rtol=1e-12)
    assert record["history"]["time_s"][-1] == pytest.approx(TINY_SHORT_S, rel=0.01)
    # Key moments and the ring, per member as in its summary.
    for seed, summary in zip((1, 2), members):
        assert [m["time_s"] for m in record["moments"]["members"][str(seed)]] == [m["time_s"] for m in summary["key_moments"]]
    assert record["ring"]["mean_loads"]["moments"][0] == 1
    assert {p.name for p in (out / "figures").glob("*.png")} == set(record["figures"])
    assert "| 1 | leak_start |" in (out / "ensemble.md").read_text()
    # The same through the API, with a seed dimension.
    ds = cavein.open_ensemble(out).to_xarray()
    assert ds.sizes["seed"] == 2 and ds["sector_pressure_kpa"].dims == ("seed", "time", "sector_angle")
    np.testing.assert_allclose(ds["at_rest_kpa"].mean("seed").values, rest["mean_kpa"], rtol=1e-12)


def test_tiny_ensemble_skips_finished_members(tiny_ensemble, bed_cache, capsys):
    from cavein.coupling.cli import main

    out, config = tiny_ensemble
    stamp = [(out / member_name(s) / "summary.json").stat().st_mtime_ns for s in (1, 2)]
    assert main(["ensemble", str(config), "--seeds", "1-2", "--out", str(out), "--cache", str(bed_cache)]) == 0
    assert capsys.readouterr().out.count("finished before: skipped") == 2
    assert [(out / member_name(s) / "summary.json").stat().st_mtime_ns for s in (1, 2)] == stamp


def test_at_rest_only_ensemble_reuses_the_beds_and_agrees(tiny_ensemble, bed_cache, tmp_path):
    from cavein.coupling.cli import main

    out, config = tiny_ensemble
    assert main(["ensemble", str(config), "--seeds", "1,2", "--at-rest", "--cache", str(bed_cache),
                 "--out", str(tmp_path / "rest"), "--quiet"]) == 0
    rest = json.loads((tmp_path / "rest" / "ensemble.json").read_text())
    full = json.loads((out / "ensemble.json").read_text())
    np.testing.assert_allclose(rest["at_rest"]["mean_kpa"], full["at_rest"]["mean_kpa"], rtol=1e-12)
    assert [m["build_s"] for m in rest["members"]] == [0.0, 0.0]   # from the cache
    assert rest["figures"] == ["fig06_ensemble_at_rest.png"]


def test_tables_and_figures_of_a_synthetic_record(tmp_path):
    from cavein.coupling.report.ensemble_figures import ensemble_figures, ensemble_tables
    from cavein.coupling.study.ensemble import at_rest_record

    geo = symmetric_geostatic()
    ensemble = load_ensemble(EXAMPLES / "tiny.toml", (1, 2))
    record = at_rest_record(ensemble, [1, 2], np.array([geo * 0.9, geo * 1.1]), np.array([geo, geo]), [])
    record["moments"] = moment_spread([1, 2], [
        summary([0.0, 0.3], [3.0, 9.0], ["leak_start", "impact"], [1.0, 5.0]),
        summary([0.0, 0.5], [3.4, 7.0], ["leak_start", "impact"], [1.4, 3.0])])
    record["ring"] = {"members": {}, "collapse_moment": {"members_collapsed": 0, "n": 0, "mean": None},
                      "mean_loads": {"moments": [1, 2], "convergence_prototype_mm": [1.2, 4.0], "hinges_deg": [[], [80.0]]}}
    text = ensemble_tables(record)
    assert "| mean / geostatic | 1.00 |" in text
    assert "| 2 | impact | 0.4 ± 0.14 [0.3, 0.5] (n 2) | 8 ± 1.4 [7, 9] (n 2) | 4 ± 1.4 [3, 5] (n 2) | 4, [80.0] |" in text
    assert "Impact 1: 8 ± 1.4 [7, 9] (n 2) kPa." in text
    record["history"] = None
    pngs = ensemble_figures(record, tmp_path)
    assert [p.name for p in pngs] == ["fig06_ensemble_at_rest.png", "fig17_ensemble_moments_ring.png"]
