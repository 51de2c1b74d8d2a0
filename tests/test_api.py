"""The public package: ``cavein.run`` and ``cavein.open_run`` on a short tiny-preset run, the
series as pandas and xarray, the notebook example executed cell by cell, ``python -m cavein``,
and a report that leaves the caller's matplotlib backend alone."""
from __future__ import annotations

import json
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import cavein
from cavein.structural.angles import SECTOR_ANGLES

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
DURATION_S, INTERVAL_S = 0.05, 0.01


@pytest.fixture(scope="module")
def tiny_run(bed_cache, tmp_path_factory):
    folder = tmp_path_factory.mktemp("api")
    config = folder / "tiny_api.toml"
    config.write_text((EXAMPLES / "tiny.toml").read_text().replace("duration_s = 0.1", f"duration_s = {DURATION_S}")
                      + "\n[report]\nanimation = false\n")
    run = cavein.run(cavein.load_config(config), folder / "runs" / "tiny", cache=bed_cache, progress=False)
    return run


def test_run_returns_the_opened_run_directory(tiny_run):
    run = tiny_run
    assert isinstance(run, cavein.Run) and run.folder.name == "tiny"
    assert run.series.rows == 1 + round(DURATION_S / INTERVAL_S)  # the state at the opening, then each interval
    assert run.moments[0].kind == "leak_start" and run.moments[0].row == 0
    assert [m.number for m in run.moments] == list(range(1, len(run.moments) + 1))
    assert run.config["coupling"]["duration_s"] == DURATION_S  # the TOML document, units in the keys
    assert run.ring is not None and len(run.ring.moments) == len(run.moments)
    assert sorted(run.figures) == [6, *range(8, 17)] and all(p.is_file() for p in run.figures.values())


def test_xarray_has_time_sector_angle_and_layer_coordinates_with_units(tiny_run):
    run = tiny_run
    ds = run.to_xarray()
    assert ds["time"].values.tolist() == run.series["time_s"].tolist() and ds["time"].attrs["units"] == "s"
    assert ds["sector_angle"].values.tolist() == SECTOR_ANGLES.tolist() and ds["sector_angle"].attrs["units"] == "deg"
    assert ds["layer_height"].values.tolist() == list(run.layer_heights_m) and ds["layer_height"].attrs["units"] == "m"
    assert ds["sector_pressure_kpa"].dims == ("time", "sector_angle")
    assert ds["layer_settlement_m"].dims == ("time", "layer")
    for name, values in run.series.data.items():
        if name != "time_s":
            assert np.array_equal(ds[name].values, values, equal_nan=values.dtype.kind == "f"), name
            assert ds[name].attrs["units"] == run.series.units[name], name
    crown = ds["sector_pressure_kpa"].sel(sector_angle=0)
    assert crown.values.tolist() == run.series["sector_pressure_kpa"][:, 0].tolist()


def test_pandas_frames_by_time(tiny_run):
    run = tiny_run
    scalars = run.to_pandas()
    assert scalars.index.name == "time_s" and scalars.index.tolist() == run.series["time_s"].tolist()
    assert "inrush_mass_kg_per_m" in scalars and "sector_pressure_kpa" not in scalars
    assert scalars.attrs["units"]["inrush_mass_kg_per_m"] == "kg/m"
    sectors = run.to_pandas("sector_water_kpa")
    assert sectors.columns.tolist() == SECTOR_ANGLES.tolist() and sectors.attrs["units"] == "kPa"
    assert np.array_equal(sectors.to_numpy(), run.series["sector_water_kpa"])
    layers = run.to_pandas("layer_settlement_m")
    assert layers.shape == (run.series.rows, len(run.layer_heights_m))
    assert layers.attrs["layer_height_m"] == list(run.layer_heights_m)
    with pytest.raises(KeyError, match="no column 'sector_pressure'"):
        run.to_pandas("sector_pressure")
    with pytest.raises(ValueError, match="one-number column"):
        run.to_pandas("porosity_max")


def test_moments_ring_and_nodes_agree_with_the_summary(tiny_run):
    run = tiny_run
    summary = json.loads((run.folder / "summary.json").read_text())
    assert [(m.number, m.kind, m.time_s) for m in run.moments] == [
        (m["number"], m["kind"], m["time_s"]) for m in summary["key_moments"]]
    assert [m.convergence_mm for m in run.ring.moments] == [m["convergence_mm"] for m in summary["key_moments"]]
    nodes = run.ring_nodes()
    assert list(nodes.columns[:2]) == ["moment", "angle_deg"] and "bending_moment_Nm" in nodes
    analysed = [m for m in run.ring.moments if m.analysed]
    assert nodes.groupby("moment").size().to_dict() == {m.moment: len(m.nodes) for m in analysed}
    # The ring's record keeps the config and the software it ran with.
    ring = json.loads((run.folder / "ring" / "ring.json").read_text())
    assert ring["config"]["geometry"]["similarity_ratio"] == 50.0 and "python" in ring["versions"]


def test_a_run_without_post_processing_opens_with_its_series(tiny_run, tmp_path):
    shutil.copy(tiny_run.folder / "series.h5", tmp_path / "series.h5")
    run = cavein.open_run(tmp_path)
    assert run.moments == [] and run.ring is None and run.summary is None and run.figures == {}
    assert run.config["coupling"]["interval"] == INTERVAL_S  # the leakage settings, SI
    with pytest.raises(FileNotFoundError, match="nodes.csv"):
        run.ring_nodes()
    with pytest.raises(FileNotFoundError, match="no series.h5"):
        cavein.open_run(tmp_path / "nothing")


def test_without_pandas_or_xarray_the_error_names_the_extra(tiny_run, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match=r"Run.to_pandas needs pandas.*cavein\[analysis\]"):
        tiny_run.to_pandas()
    with pytest.raises(ImportError, match=r"Run.to_xarray needs xarray.*cavein\[analysis\]"):
        tiny_run.to_xarray()
    assert tiny_run.series["sector_pressure_kpa"].shape == (tiny_run.series.rows, 12)  # numpy still works


def test_notebook_example_runs_on_a_finished_run(tiny_run, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")  # the test has no display; a notebook keeps its own backend
    import matplotlib.pyplot as plt

    notebook = json.loads((EXAMPLES / "notebook.ipynb").read_text())
    cells = [c for c in notebook["cells"] if c["cell_type"] == "code"]
    assert notebook["nbformat"] == 4 and len(cells) >= 3
    # The notebook opens runs/tiny beside it, as its first cell says to make it.
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "tiny").symlink_to(tiny_run.folder, target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    space: dict = {}
    before = set(plt.get_fignums())
    try:
        for k, cell in enumerate(cells):
            exec(compile("".join(cell["source"]), f"notebook cell {k}", "exec"), space)
        crown = space["crown"]
        assert crown.values.tolist() == tiny_run.series["sector_pressure_kpa"][:, 0].tolist()
        figures = [plt.figure(n) for n in set(plt.get_fignums()) - before]
        lines = sorted(len(fig.axes[0].get_lines()) for fig in figures)
        analysed = sum(m.analysed for m in tiny_run.ring.moments)
        # sector pressures: 4 sectors + one dotted line a moment; bending moment: one line a moment
        assert lines == sorted([4 + len(tiny_run.moments), analysed])
        assert space["sectors"].shape == (tiny_run.series.rows, 12)
    finally:
        for n in set(plt.get_fignums()) - before:
            plt.close(n)


def test_notebook_runs_in_a_kernel_started_at_the_checkout_root(tiny_run):
    """There the source folder ``cavein/`` comes first on ``sys.path`` (issue 31)."""
    notebook = json.loads((EXAMPLES / "notebook.ipynb").read_text())
    code = "\n".join("".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code")
    assert '"runs/tiny"' in code
    script = ("import matplotlib\nmatplotlib.use('Agg')\n" + code.replace('"runs/tiny"', repr(str(tiny_run.folder)))
              + "\nprint(cavein.__file__)\nprint(len(run.moments), sectors.shape[0])")
    root = EXAMPLES.parent
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=root, timeout=300)
    assert out.returncode == 0, out.stderr
    package, counts = out.stdout.splitlines()[-2:]
    assert pathlib.Path(package) == root / "cavein" / "__init__.py"
    assert counts == f"{len(tiny_run.moments)} {tiny_run.series.rows}"


def test_python_m_cavein_is_the_command():
    out = subprocess.run([sys.executable, "-m", "cavein", "--version"], capture_output=True, text=True,
                         cwd="/", timeout=300)
    assert out.returncode == 0 and out.stdout.splitlines()[0] == f"cavein {cavein.__version__}"
    out = subprocess.run([sys.executable, "-m", "cavein", "ring", "--help"], capture_output=True, text=True,
                         cwd="/", timeout=300)
    assert out.returncode == 0 and out.stdout.startswith("usage: cavein ring") and "figures 14-16" in out.stdout


def test_drawing_a_report_figure_keeps_the_callers_backend(tmp_path):
    # Before, importing the report selected Agg over whatever the caller had chosen.
    script = f"""
import matplotlib
matplotlib.use("svg")
import matplotlib.pyplot as plt
import cavein, cavein.coupling.report, cavein.coupling.report.sweep_figure
from cavein.coupling.report.style import Drawing, save, subplots
fig, ax = subplots(figsize=(3.0, 2.0))
ax.plot([0, 1], [1, 0])
saved = save(Drawing(fig, 12, "check", "check"), {str(tmp_path)!r})
print(matplotlib.get_backend(), plt.get_fignums(), saved.png.stat().st_size > 1000)
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd="/", timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["svg", "[]", "True"]
