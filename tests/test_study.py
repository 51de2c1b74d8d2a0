"""``cavein run`` end to end on the tiny preset, ``cavein report`` on its run directory, and
study configs that are refused before any LAMMPS work starts."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from cavein.coupling.cli import main
from cavein.coupling.output.series import read_time_series
from cavein.coupling.config.study import load_study_config
from cavein.structural.loads import LoadTable
from cavein.structural.sequence import analyse

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
FIGURES = (6, *range(8, 17))   # Fig. 6: the bed at rest against geostatic


@pytest.fixture(scope="module")
def tiny_study(bed_cache, tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny_study")
    config = folder / "tiny_study.toml"
    config.write_text((EXAMPLES / "tiny.toml").read_text().replace("duration_s = 0.1", "duration_s = 0.08")
                      + "\n[ring]\nconfig_file = \"" + str(EXAMPLES / "ring" / "paper_collapse.toml") + "\"\n")
    out = folder / "run"
    code = main(["run", str(config), "--out", str(out), "--cache", str(bed_cache), "--quiet"])
    assert code == 0
    return config, out


def test_every_artifact_is_written(tiny_study):
    _, out = tiny_study
    for name in ("series.h5", "series.csv", "summary.json", "report.md", "ring/ring.json", "ring/loads.csv",
                 "figures/erosion.gif", "vtk/cells.pvd"):
        assert (out / name).is_file(), name
    pngs = sorted((out / "figures").glob("fig*.png"))
    numbers = sorted({int(p.name[3:5]) for p in pngs})
    assert numbers == list(FIGURES)
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5_000
        assert png.with_suffix(".svg").is_file() or png.with_suffix(".pdf").is_file()
    report = (out / "report.md").read_text()
    for png in pngs:
        assert f"figures/{png.name}" in report
    # The contact network of every snapshot, also as a data file whose bonds are the contacts.
    snapshots = sorted((out / "snapshots").glob("snapshot_*.h5"))
    networks = sorted((out / "dumps").glob("contacts.*.data"))
    assert len(networks) == len(snapshots) >= 2


def test_summary_matches_the_series_and_the_ring(tiny_study):
    config, out = tiny_study
    summary = json.loads((out / "summary.json").read_text())
    series = read_time_series(out / "series.h5")
    moments = summary["key_moments"]
    assert moments[0]["kind"] == "leak_start" and moments[0]["time_s"] == pytest.approx(series["time_s"][0])
    times = np.asarray(series["time_s"])
    for m in moments:
        row = int(np.argmin(np.abs(times - m["time_s"])))
        assert m["sector_pressure_kpa"] == pytest.approx(series["sector_pressure_kpa"][row].tolist())
    assert summary["inrush"]["mass_kg_per_m"] == pytest.approx(series["inrush_mass_kg_per_m"].tolist())
    assert summary["versions"]["lammps"] and summary["config"]["strata"]["domain"]["width_mm"] == 160
    # The ring alone, run on the loads the study handed it, gives the study's convergence.
    study = load_study_config(config)
    alone = analyse(study.ring, LoadTable.read_csv(out / "ring" / "loads.csv"))
    assert [m.convergence_mm for m in alone.moments] == pytest.approx(
        [m["convergence_mm"] for m in moments], rel=1e-9)
    ratio = study.ring.geometry.similarity_ratio
    for m in moments:
        assert m["convergence_prototype_mm"] == pytest.approx(ratio * m["convergence_mm"])


def test_report_reruns_with_explicit_moments(tiny_study, tmp_path):
    config, out = tiny_study
    explicit = tmp_path / "explicit.toml"
    explicit.write_text(config.read_text() + "\n[moments]\ntimes_s = [0.01, 0.03, 0.06]\n"
                        "\n[report]\nanimation = false\n")
    assert main(["report", str(explicit), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [m["kind"] for m in summary["key_moments"]] == ["leak_start", "arch_formed", "arch_failed", "end_of_run"]
    assert [m["time_s"] for m in summary["key_moments"]] == pytest.approx([0.01, 0.03, 0.06, 0.08], abs=0.006)
    assert summary["animation"] is None


@pytest.mark.parametrize("text, key", [
    ("[moments]\nsmoothing = 0.1\n", "moments.smoothing"),
    ("[moments]\nimpacts = -1\n", "moments.impacts"),
    ("[report]\nanimation = \"yes\"\n", "report.animation"),
    ("[report]\nhistory_stride = 0\n", "report.history_stride"),
    ("[report]\nhistory_decimation = 2.5\n", "report.history_decimation"),
    ("[report]\nhistory_samples = 1\n", "report.history_samples"),
    ("[ring.joints]\nbolt_stiffness = 1.0\n", "joints.bolt_stiffness"),
    ("[ring]\nconfig_file = \"no_such_ring.toml\"\n", "ring.config_file"),
    ("[ring.geometry]\nthickness_mm = -5.0\n", "thickness"),
    ("[coupling]\ninterval_ms = 10\n", "coupling.interval_ms"),
    ("[strata.particles]\nd_min_mm = \"3\"\n", "particles.d_min_mm"),
    ("[reprt]\nanimation = false\n", "reprt"),
])
def test_bad_study_config_names_the_key(tmp_path, capsys, text, key):
    config = tmp_path / "bad.toml"
    config.write_text(text)
    assert main(["run", str(config), "--out", str(tmp_path / "never")]) == 2
    assert key in capsys.readouterr().err
    assert not (tmp_path / "never").exists()


def test_missing_study_config_is_named(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nowhere.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "nowhere.toml" in capsys.readouterr().err


def test_ring_through_the_whole_history(tiny_study, tmp_path):
    config, out = tiny_study
    history_config = tmp_path / "history.toml"
    history_config.write_text(config.read_text() + "\n[report]\nanimation = false\nring_history = true\n"
                              "history_stride = 2\nhistory_samples = false\n")
    assert main(["report", str(history_config), "--out", str(out)]) == 0
    history = json.loads((out / "ring" / "history.json").read_text())
    series = read_time_series(out / "series.h5")
    assert history["time_s"] == pytest.approx(series["time_s"][::2].tolist())
    assert len(history["convergence_mm"]) == len(history["time_s"])
    # Its first sample is reached statically, like the sequence's first moment (the same loads).
    summary = json.loads((out / "summary.json").read_text())
    first = summary["key_moments"][0]
    assert first["time_s"] == pytest.approx(history["time_s"][0])
    assert history["convergence_mm"][0] == pytest.approx(first["convergence_mm"], rel=1e-6)
    assert history["loads"] == "interval means"


def test_ring_through_the_sampled_history(tiny_study, tmp_path):
    from cavein.coupling.leakage.outputs import read_sector_samples
    from cavein.coupling.study.history_loads import decimate

    config, out = tiny_study
    history_config = tmp_path / "history.toml"
    history_config.write_text(config.read_text() + "\n[report]\nanimation = false\nring_history = true\n"
                              "history_decimation = 400\n")
    assert main(["report", str(history_config), "--out", str(out)]) == 0
    history = json.loads((out / "ring" / "history.json").read_text())
    series = read_time_series(out / "series.h5")
    time, interval, pressure = read_sector_samples(out, series.rows - 1)
    kept = decimate(interval, pressure, 400)
    # The bed at rest, then the kept samples: each interval's end (its series row) among them.
    assert history["loads"] == "samples, every 400th and each interval's peaks"
    if history["collapse_time_s"] is None:
        assert history["time_s"] == pytest.approx([0.0, *time[kept]])
    else:
        assert history["time_s"] == pytest.approx([0.0, *time[kept]][:len(history["time_s"])])
    assert set(np.round(series["time_s"], 12)) <= set(np.round([0.0, *time[kept]], 12))


def test_the_strength_map_measures_a_real_run_and_leaves_an_unfinished_one_unjudged(tiny_study, tmp_path):
    import shutil

    from cavein.coupling.study.strength_map import REGIMES, UNFINISHED, measure_sweep

    _, out = tiny_study
    sweep = tmp_path / "sweep"
    shutil.copytree(out, sweep / "finished")
    shutil.copytree(out, sweep / "stopped")
    (sweep / "stopped" / "summary.json").unlink()
    rows = {row.name: row for row in measure_sweep(sweep)}
    series = read_time_series(out / "series.h5")
    summary = json.loads((out / "summary.json").read_text())
    finished, stopped = rows["finished"], rows["stopped"]
    # Read from the run's own records: the tiny preset has no bonds, 0.08 s, one layer.
    assert finished.bond == "no bonds" and finished.face_number is None
    assert finished.end_time_s == pytest.approx(float(series["time_s"][-1]))
    assert list(finished.layer_passes_1mm_s) == ["0.000"]
    assert finished.inrush_kg_per_m["0.5"] is None
    assert len(finished.impacts) == len(summary["impacts_kpa"])
    assert finished.regime in REGIMES and stopped.regime == UNFINISHED
    assert stopped.end_time_s == finished.end_time_s and not stopped.impacts
    # The ring analysed again on the loads the run wrote, with the run's own ring config,
    # gives the run's own ring.
    again = {row.name: row for row in measure_sweep(sweep, ring_config=EXAMPLES / "ring" / "paper_collapse.toml")}
    ring = again["finished"].ring
    assert ring["collapse_moment"] == summary["ring"]["collapse_moment"]
    assert ring["hinges_in_order"] == summary["ring"]["hinges_in_order"]
    assert ring["convergence_prototype_mm"] == pytest.approx(
        {str(m["number"]): m["convergence_prototype_mm"] for m in summary["key_moments"]})
