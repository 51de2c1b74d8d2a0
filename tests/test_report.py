"""The report figures and animation on a small real leakage run (the tiny example, 4 intervals).

The run, its key moments and a ring analysis under the run's own loads at those moments are
made once for the file; the paper-like ring example (hinges, collapse) checks the ring
figures where the tiny run's loads leave the ring standing.
"""
from __future__ import annotations

import dataclasses
import doctest
import importlib
import logging
import pathlib

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from cavein.coupling.leakage.run import run_leakage
from cavein.coupling.config.moments import MomentSettings
from cavein.coupling.leakage.moments import crown_pressure_kpa, find_key_moments
from cavein.coupling.report import Figure, make_animation, make_figures
from cavein.coupling.report.loads import history_figure, moment_loads, polar_figure, sector_column
from cavein.coupling.report.monitoring import layer_profiles
from cavein.coupling.report.ring import collapse_figure, deformed_figure, node_table
from cavein.coupling.report.run_data import RunData
from cavein.coupling.report.strata import CHAIN_SHARE, chain_segments, chains_figure
from cavein.coupling.config.run import load_run_config

ROOT = pathlib.Path(__file__).resolve().parents[1]
INTERVALS = 4


@pytest.fixture(scope="module")
def run_dir(bed_cache, tmp_path_factory):
    config = load_run_config(ROOT / "examples" / "tiny.toml")
    coupling = dataclasses.replace(config.coupling, duration=INTERVALS * config.coupling.interval,
                                   snapshot_every=2, checkpoint_every=INTERVALS)
    out = tmp_path_factory.mktemp("report_run")
    run_leakage(dataclasses.replace(config, coupling=coupling), out, cache=bed_cache, progress=False)
    return out


@pytest.fixture(scope="module")
def run(run_dir):
    return RunData.open(run_dir)


@pytest.fixture(scope="module")
def moments(run):
    # Four rows are too few to hold an arch and its failure: explicit times give three moments.
    times = tuple(float(run.time_s[r]) for r in (0, 1, 3))
    return find_key_moments(run.time_s, run.sector_kpa, 0.0, MomentSettings(times_s=times))


def ring_under(rows):
    from cavein.structural.config import RingConfig
    from cavein.structural.loads import LoadTable
    from cavein.structural.sequence import analyse

    table = LoadTable.from_rows([(k + 1, 30.0 * s, float(p)) for k, row in enumerate(rows) for s, p in enumerate(row)])
    return analyse(RingConfig(), table)


@pytest.fixture(scope="module")
def ring(run, moments):
    return ring_under([run.sector_kpa[m.row] for m in moments])


@pytest.fixture(scope="module")
def paper_ring():
    from cavein.structural.loads import LoadTable
    from cavein.structural.sequence import analyse
    from cavein.structural.tomlconfig import read_config

    config = read_config(ROOT / "examples" / "ring" / "paper_collapse.toml")
    return config, analyse(config, LoadTable.read_csv(ROOT / "examples" / "ring" / "paper_like_loads.csv"))


@pytest.fixture(scope="module")
def figures(run_dir, moments, ring, tmp_path_factory):
    return make_figures(run_dir, moments, ring, tmp_path_factory.mktemp("figures"))


def test_every_figure_6_and_8_to_16_is_a_sensible_png_with_an_svg(figures):
    assert [f.number for f in figures] == [6] + list(range(8, 17))
    for figure in figures:
        assert isinstance(figure, Figure) and figure.title
        with Image.open(figure.png) as image:
            assert image.format == "PNG"
            width, height = image.size
            assert 600 <= width <= 4000 and 400 <= height <= 4000, (figure.png.name, image.size)
            # A blank canvas compresses to almost nothing; a drawn figure does not.
            assert figure.png.stat().st_size > 20_000, figure.png.name
        head = figure.vector.read_text()[:400]
        assert figure.vector.suffix == ".svg" and "<svg" in head
        assert figure.vector.stat().st_size < 5_000_000, figure.vector.name


def test_without_a_ring_figures_14_to_16_are_skipped_and_said_so(run_dir, moments, tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="cavein.coupling.report.figures"):
        figures = make_figures(run_dir, moments[:1], None, tmp_path)
    assert [f.number for f in figures] == [6] + list(range(8, 14))
    assert "figures 14-16" in caplog.text and "skipped" in caplog.text


def test_at_rest_figure_shows_the_beds_loads_against_its_geostatic_pressure(run, bed_cache):
    from cavein.coupling.report.at_rest import at_rest_reference
    from cavein.coupling.strata.bed import build_bed
    from cavein.coupling.strata.geostatic import at_rest_coefficient, buoyant_unit_weight, geostatic_pressure_kpa

    # The run carries the loads of the bed it started from, measured at rest, and the bed's
    # own K from its free field, which the reference uses; Jaky's K0 is kept beside it.
    bed = build_bed(run.strata, bed_cache)
    loads, reference, numbers = at_rest_reference(run, 30.0)
    np.testing.assert_array_equal(loads, bed.sector_pressure_kpa)
    assert numbers["k0"] == pytest.approx(0.5)
    assert numbers["k_source"] == "free field" and numbers["k"] == bed.lateral_stress_ratio
    assert 0.2 < numbers["k"] < 1.5
    expected = geostatic_pressure_kpa(run.strata.tunnel_geometry, bed.surface,
                                      buoyant_unit_weight(bed.porosity, run.strata.particles.density),
                                      bed.lateral_stress_ratio)
    np.testing.assert_allclose(reference, expected, rtol=1e-12)
    # A record without K (from before it was kept) falls back on Jaky's K0.
    old = dataclasses.replace(run, bed={k: v for k, v in run.bed.items() if k != "lateral_stress_ratio"})
    _, reference, numbers = at_rest_reference(old, 30.0)
    assert numbers["k_source"] == "Jaky" and numbers["k"] == numbers["k0"]
    np.testing.assert_allclose(reference, geostatic_pressure_kpa(
        run.strata.tunnel_geometry, bed.surface, buoyant_unit_weight(bed.porosity, run.strata.particles.density),
        at_rest_coefficient(30.0)), rtol=1e-12)


def test_a_run_without_a_bed_record_skips_figure_6_and_says_so(run_dir, moments, tmp_path, caplog):
    import shutil

    import h5py

    # A run from before the series carried its bed: the attribute gone, nothing else changed.
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    with h5py.File(copy / "series.h5", "r+") as file:
        del file.attrs["bed"]
    with caplog.at_level(logging.WARNING, logger="cavein.coupling.report.figures"):
        figures = make_figures(copy, moments[:1], None, tmp_path / "figures")
    assert [f.number for f in figures] == list(range(8, 14))
    assert "figure 6" in caplog.text


def test_dump_times_fall_on_the_snapshot_times(run):
    # Dumps and snapshots are written at the same intervals: the dump times, made from step
    # counts and the run's timestep, must meet the times the snapshots carry.
    dump_times = np.array([t for t, _ in run.dumps])
    assert len(run.snapshots) == INTERVALS // 2 and len(run.dumps) == INTERVALS // 2 + 1
    for time_s, _ in run.snapshots:
        assert np.min(np.abs(dump_times - time_s)) < 1e-9
    assert dump_times[-1] == pytest.approx(run.time_s[-1], rel=1e-12)


def test_polar_loads_at_a_moment_are_its_series_row(run, moments):
    loads = moment_loads(run.sector_kpa, moments)
    drawing = polar_figure(run, moments)
    lines = drawing.fig.axes[0].get_lines()
    for moment, line in zip(moments, lines):
        np.testing.assert_array_equal(loads[moment.number], run.sector_kpa[moment.row])
        np.testing.assert_allclose(line.get_ydata()[:12], run.sector_kpa[moment.row])
        assert line.get_ydata()[12] == line.get_ydata()[0]  # closed polygon
    plt.close(drawing.fig)


def test_history_lines_are_the_sector_columns(run, moments):
    drawing = history_figure(run, moments)
    top = drawing.fig.axes[0]
    for line in top.get_lines()[:3]:
        angle = float(line.get_label().rstrip("°"))
        np.testing.assert_array_equal(line.get_ydata(), run.sector_kpa[:, sector_column(angle)])
    crown = [ln for ln in top.get_lines() if ln.get_label().startswith("mean")]
    np.testing.assert_allclose(crown[0].get_ydata(), run.sector_kpa[:, [11, 0, 1]].mean(axis=1))
    moment_lines = [ln for ln in top.get_lines() if ln.get_linestyle() == "--"]
    assert [ln.get_xdata()[0] for ln in moment_lines] == [m.time_s for m in moments]
    plt.close(drawing.fig)
    assert [sector_column(a) for a in (330, 0, 30, 270)] == [11, 0, 1, 9]


def test_layer_displacements_match_the_series_layer_settlement(run, moments):
    # Independent paths: the run averages the tracked disks over the tunnel in memory; the
    # report reads them back from the dumps (6 significant digits) by their IDs.
    profiles = layer_profiles(run, moments)
    settlement = run.series["layer_settlement_m"]
    assert len(profiles) == len(run.layer_heights_m) >= 1
    for layer, row in enumerate(profiles):
        for moment, profile in zip(moments, row):
            over = profile.over_tunnel & np.isfinite(profile.uy)
            at = int(np.argmin(np.abs(run.time_s - profile.time_s)))
            if profile.time_s == 0.0:
                np.testing.assert_array_equal(profile.uy, 0.0)
            else:
                assert abs(run.time_s[at] - profile.time_s) < 1e-9
                assert -profile.uy[over].mean() == pytest.approx(settlement[at, layer], abs=2e-6)


def test_force_chains_draw_the_snapshot_contacts_above_the_cut(run, moments):
    snapshot = run.nearest_snapshot(moments[-1].time_s)
    segments, fn = chain_segments(snapshot)
    c = snapshot.contacts
    keep = c.fn > CHAIN_SHARE * c.fn.max()
    assert segments.shape == (keep.sum(), 2, 2) and keep.sum() > 100
    np.testing.assert_allclose(segments[:, 0, 0], c.xi[keep] * 1e3)
    np.testing.assert_allclose(segments[:, 1, 1], c.yj[keep] * 1e3)
    drawing = chains_figure(run, moments[-1:])
    widths = drawing.fig.axes[0].collections[0].get_linewidths()
    np.testing.assert_allclose(widths, 0.1 + 2.5 * fn / fn.max())
    plt.close(drawing.fig)


def test_collapse_curve_and_hinges_of_the_paper_like_ring(paper_ring):
    config, result = paper_ring
    assert result.collapse_moment is not None
    drawing = collapse_figure(result)
    ax = drawing.fig.axes[0]
    curve = ax.get_lines()[0]
    analysed = [m for m in result.moments if m.analysed]
    np.testing.assert_allclose(curve.get_xdata(), [m.convergence_prototype_mm for m in analysed])
    labels = " ".join(t.get_text() for t in ax.texts)
    for angle in analysed[-1].hinges:
        assert f"{angle:g}°" in labels
    plt.close(drawing.fig)

    joints = [float(a) for a in config.layout.joints_deg]
    drawing = deformed_figure(result, config.geometry.centre_radius, joints)
    last = drawing.fig.axes[len(analysed) - 1]
    red = [ln for ln in last.get_lines() if ln.get_marker() == "o" and ln.get_markerfacecolor() != "none"]
    nodes = node_table(analysed[-1])
    assert len(red) == 1 and len(red[0].get_xdata()) == len(analysed[-1].hinges)
    # The hinge markers sit on the deformed line at the hinge angles.
    deformed = last.get_lines()[1]
    theta = np.radians(nodes["angle_deg"])
    moved = np.abs(nodes["ux_mm"]) > 1e-3
    shift = deformed.get_xdata()[:-1] - 1e3 * config.geometry.centre_radius * np.sin(theta)
    scale = shift[moved] / nodes["ux_mm"][moved]
    assert np.std(scale) < 1e-6 * np.mean(scale)
    np.testing.assert_allclose(red[0].get_xdata(), np.interp(analysed[-1].hinges, nodes["angle_deg"],
                                                             deformed.get_xdata()[:-1]))
    plt.close(drawing.fig)


def test_animation_is_a_small_gif_of_the_dumps(run_dir, run, tmp_path):
    path = make_animation(run_dir, tmp_path / "erosion.gif")
    with Image.open(path) as image:
        assert image.format == "GIF"
        assert image.n_frames == len(run.dumps)
    assert path.stat().st_size < 5_000_000
    sub = make_animation(run_dir, tmp_path / "two.gif", max_frames=2)
    with Image.open(sub) as image:
        assert image.n_frames == 2
    # Over the size budget: written again with fewer frames, down to two.
    tight = make_animation(run_dir, tmp_path / "tight.gif", max_bytes=1)
    with Image.open(tight) as image:
        assert image.n_frames == 2


def test_bad_inputs_are_refused_before_drawing(run_dir, moments, tmp_path):
    with pytest.raises(ValueError, match="moments"):
        make_figures(run_dir, [], None, tmp_path)
    far = dataclasses.replace(moments[0], row=10_000)
    with pytest.raises(ValueError, match="row 10000"):
        make_figures(run_dir, [far], None, tmp_path)
    with pytest.raises(FileNotFoundError, match="series.h5"):
        make_figures(tmp_path, moments, None, tmp_path)
    with pytest.raises(ValueError, match="max_frames"):
        make_animation(run_dir, tmp_path / "x.gif", max_frames=1)
    assert not list(tmp_path.glob("*.png"))


def test_detection_runs_on_the_real_history(run):
    found = find_key_moments(run.time_s, run.sector_kpa, 0.0, MomentSettings())
    crown = crown_pressure_kpa(run.sector_kpa)
    assert found[0].kind == "leak_start" and found[0].row == 0
    for moment in found:
        assert moment.time_s == run.time_s[moment.row] and moment.crown_pressure_kpa == crown[moment.row]


@pytest.mark.parametrize("name", ["cavein.coupling.report", "cavein.coupling.report.style", "cavein.coupling.report.run_data",
                                  "cavein.coupling.report.strata", "cavein.coupling.report.loads",
                                  "cavein.coupling.report.animation"])
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
