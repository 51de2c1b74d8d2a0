"""Outputs the field's tools open: series.h5 as netCDF (xarray, named axes), readable by
plain h5py after a SIGKILL (or after ``cavein repair``), and the contacts as LAMMPS dump
local files (the layout OVITO's dump local reader takes)."""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

from cavein.coupling.cli import main
from cavein.coupling.leakage.outputs import LAYER_AXIS, SECTOR_AXIS, series_columns
from cavein.coupling.output.network import DUMP_COLUMNS, OVITO_COLUMNS, write_contacts_dump
from cavein.coupling.output.series import Axis, TimeSeriesWriter, read_time_series
from cavein.coupling.output.snapshots import ContactNetwork
from cavein.structural.angles import SECTOR_ANGLES

REPO = pathlib.Path(__file__).resolve().parents[1]
HEIGHTS = (0.02, 0.05, 0.08)


def _row(k: int) -> dict:
    return {c.name: (0.01 * k if c.name == "time_s" else (k if c.width is None else np.full(c.width, float(k))))
            for c in series_columns(len(HEIGHTS))}


def _create(path: pathlib.Path) -> TimeSeriesWriter:
    axes = [Axis(SECTOR_AXIS, "deg", SECTOR_ANGLES), Axis(LAYER_AXIS, "m", HEIGHTS)]
    return TimeSeriesWriter.create(path, series_columns(len(HEIGHTS)), {"run": "test"}, axes)


def test_series_opens_in_xarray_with_named_axes_and_units(tmp_path):
    xarray = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    path = tmp_path / "series.h5"
    with _create(path) as out:
        for k in range(3):
            out.append(_row(k))
    with xarray.open_dataset(path, engine="h5netcdf") as ds:
        assert not [d for d in ds.dims if str(d).startswith("phony_dim")]
        assert ds["sector_pressure_kpa"].dims == ("time_s", SECTOR_AXIS)
        assert ds["layer_settlement_m"].dims == ("time_s", LAYER_AXIS)
        assert ds["time_s"].values.tolist() == [0.0, 0.01, 0.02]
        assert ds[SECTOR_AXIS].values.tolist() == SECTOR_ANGLES.tolist()
        assert ds[LAYER_AXIS].values.tolist() == list(HEIGHTS)
        assert (ds["time_s"].attrs["units"], ds[SECTOR_AXIS].attrs["units"], ds[LAYER_AXIS].attrs["units"],
                ds["sector_pressure_kpa"].attrs["units"]) == ("s", "deg", "m", "kPa")
        np.testing.assert_array_equal(ds["sector_pressure_kpa"].sel({SECTOR_AXIS: 90.0}).values, [0.0, 1.0, 2.0])
    # A resumed file keeps its axes.
    with TimeSeriesWriter.resume(path, rows=2) as out:
        out.append(_row(7))
    with xarray.open_dataset(path, engine="h5netcdf") as ds:
        assert ds["layer_settlement_m"].dims == ("time_s", LAYER_AXIS) and ds.sizes["time_s"] == 3
        assert ds[LAYER_AXIS].values.tolist() == list(HEIGHTS)


WRITER = textwrap.dedent("""
    import sys, time
    sys.path.append({repo!r})  # for tests/ only: coupling is the installed one
    from tests.test_user_outputs import _create, _row
    out = _create({path!r})
    k = 0
    while True:
        out.append(_row(k))
        k += 1
        print(k, flush=True)
        time.sleep(0.05)  # a coupling interval's DEM work: the file is closed meanwhile
""")


def test_a_run_killed_between_rows_leaves_a_file_any_tool_opens(tmp_path):
    path = tmp_path / "series.h5"
    process = subprocess.Popen([sys.executable, "-c", WRITER.format(repo=str(REPO), path=str(path))],
                               stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        while int(process.stdout.readline()) < 5:
            pass
        # The row was written and the writer sleeps: a kill now lands between rows.
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        process.kill()
        process.stdout.close()
    with h5py.File(path, "r") as file:  # no repair, no swmr=True
        rows = int(file["row_count"][()])
        assert rows >= 5 and file["time_s"].shape == (rows,)
    xarray = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    with xarray.open_dataset(path, engine="h5netcdf") as ds:
        assert ds.sizes["time_s"] == rows


KILLED_INSIDE_A_ROW = textwrap.dedent("""
    import os, sys
    import h5py
    sys.path.append({repo!r})  # for tests/ only: coupling is the installed one
    from tests.test_user_outputs import _create, _row
    out = _create({path!r})
    for k in range(4):
        out.append(_row(k))
    # What a SIGKILL inside append leaves: the file open in SWMR write mode, its row half made.
    file = h5py.File({path!r}, "r+", libver="latest", locking=False)
    file.swmr_mode = True
    file["time_s"].resize(5, axis=0)
    file.flush()
    os._exit(9)
""")


def test_a_run_killed_inside_a_row_is_repaired_by_one_command(tmp_path, capsys):
    folder = tmp_path / "run"
    folder.mkdir()
    path = folder / "series.h5"
    subprocess.run([sys.executable, "-c", KILLED_INSIDE_A_ROW.format(repo=str(REPO), path=str(path))], cwd=tmp_path)
    with pytest.raises(OSError, match="already open for write"):
        h5py.File(path, "r").close()
    assert read_time_series(path).rows == 4  # the trusted rows, also before the repair
    assert main(["repair", str(folder)]) == 0
    assert "4 complete rows" in capsys.readouterr().out
    with h5py.File(path, "r") as file:
        assert int(file["row_count"][()]) == 4 and file["time_s"].shape == (4,)
    assert (folder / "series.csv").read_text().count("\n") == 5
    assert main(["repair", str(tmp_path / "nowhere")]) == 2


def parse_dump_local(path: pathlib.Path) -> list[dict]:
    """Read a LAMMPS dump local file the way its doc lays it out (docs.lammps.org/dump.html):
    per snapshot ``ITEM: TIMESTEP``, the step, ``ITEM: NUMBER OF ENTRIES``, the count,
    ``ITEM: BOX BOUNDS`` with three lines of bounds, ``ITEM: ENTRIES`` and the column
    names, then one line per entry."""
    lines = path.read_text().splitlines()
    frames, k = [], 0
    while k < len(lines):
        assert lines[k] == "ITEM: TIMESTEP"
        step = int(lines[k + 1])
        assert lines[k + 2] == "ITEM: NUMBER OF ENTRIES"
        count = int(lines[k + 3])
        flags = lines[k + 4].split()[3:]
        assert lines[k + 4].startswith("ITEM: BOX BOUNDS") and len(flags) == 3
        bounds = [tuple(float(v) for v in lines[k + 5 + d].split()) for d in range(3)]
        assert lines[k + 8].startswith("ITEM: ENTRIES ")
        names = lines[k + 8].split()[2:]
        rows = [line.split() for line in lines[k + 9:k + 9 + count]]
        assert all(len(row) == len(names) for row in rows)
        frames.append({"step": step, "bounds": bounds, "flags": flags,
                       "columns": {n: np.array([float(r[c]) for r in rows]) for c, n in enumerate(names)}})
        k += 9 + count
    return frames


def test_contacts_dump_local_holds_ids_forces_and_the_bonded_flag(tmp_path):
    network = ContactNetwork(i=[3, 3, 8], j=[5, 9, 9], fn=[12.5, 0.25, -1.5], fs=[0.0, 0.125, 2.0],
                             bonded=[True, False, True], xi=[0, 0, 1], yi=[0, 0, 1], xj=[1, 1, 2], yj=[1, 1, 2])
    path = write_contacts_dump(tmp_path / "contacts.8686.dump", network, (0.0, 0.16, 0.0, 0.12), 8686)
    (frame,) = parse_dump_local(path)
    columns = frame["columns"]
    assert frame["step"] == 8686 and frame["bounds"][0] == (0.0, 0.16) and frame["flags"] == ["ff", "fm", "pp"]
    assert tuple(columns) == DUMP_COLUMNS and len(OVITO_COLUMNS) == len(DUMP_COLUMNS)
    assert columns["index"].tolist() == [1, 2, 3]
    assert columns["batom1"].tolist() == [3, 3, 8] and columns["batom2"].tolist() == [5, 9, 9]
    assert columns["fn"].tolist() == [12.5, 0.25, -1.5] and columns["fs"].tolist() == [0.0, 0.125, 2.0]
    assert columns["bonded"].tolist() == [1, 0, 1] and columns["btype"].tolist() == [1, 2, 1]
    # An empty network is a valid snapshot too (no entries).
    empty = ContactNetwork(i=[], j=[], fn=[], fs=[], bonded=[], xi=[], yi=[], xj=[], yj=[])
    (frame,) = parse_dump_local(write_contacts_dump(tmp_path / "e.dump", empty, (0, 1, 0, 1), 0))
    assert frame["columns"]["fn"].size == 0


def _ranged_keys():
    import dataclasses

    from cavein.coupling.config.moments import MomentSettings
    from cavein.coupling.config.run import CouplingSettings
    from cavein.coupling.config.strata import STRATA_SECTIONS
    from cavein.coupling.config.study import ReportSettings
    from cavein.structural.tomlio import ALLOWED, TOML

    for cls in (*STRATA_SECTIONS, CouplingSettings, MomentSettings, ReportSettings):
        for item in dataclasses.fields(cls):
            allowed = item.metadata.get(ALLOWED)
            if allowed is not None and not allowed.boolean:
                yield cls, item.metadata[TOML], allowed


@pytest.mark.parametrize("cls, key, allowed", list(_ranged_keys()),
                         ids=[f"{c.SECTION}.{k}" for c, k, _ in _ranged_keys()])
def test_every_key_out_of_its_range_is_named_with_the_value_as_written(cls, key, allowed):
    from cavein.coupling.config.study import study_config_from_toml
    from cavein.structural.tomlio import value_text

    if allowed.words:
        bad = "nonsense"
    elif allowed.low is not None:
        bad = allowed.low - 1 if allowed.integer or allowed.ends[0] == "[" else allowed.low
        bad = [bad] if allowed.sequence else bad
    else:
        pytest.skip(f"{key}: no bound of its own (checked against other keys)")
    document: dict = {}
    table = document
    for part in cls.SECTION.split("."):
        table = table.setdefault(part, {})
    table[key] = bad
    with pytest.raises(ValueError) as error:
        study_config_from_toml(document)
    assert f"{cls.SECTION}.{key} = {value_text(bad)} is out of range: must be" in str(error.value)


def test_cavein_config_prints_every_key_with_its_unit_default_and_range(capsys):
    from cavein.structural.tomlio import describe_keys

    assert main(["config", str(REPO / "examples" / "tiny.toml")]) == 0
    lines = capsys.readouterr().out.splitlines()
    printed = {line.split()[0]: line for line in lines[1:-1]}
    for cls, key, allowed in _ranged_keys():
        (row,) = [r for r in describe_keys(cls) if r["key"] == f"{cls.SECTION}.{key}"]
        line = printed[row["key"]]
        assert line.rstrip().endswith(row["allowed"]) and f" {row['unit']} " in line and f" {row['default']} " in line
    # The file's values, in the key's unit: tiny.toml's cell_mm = 10 (the default is 20).
    assert printed["coupling.cell_mm"].split()[1:4] == ["10", "mm", "20"]
    assert printed["ring.geometry.thickness_mm"].split()[1:4] == ["7", "mm", "7"]


def test_cavein_config_prints_every_ring_key_with_its_unit_default_and_range(capsys):
    import dataclasses

    from cavein.structural.config import SECTIONS
    from cavein.structural.tomlio import ALLOWED, TOML, key_unit

    assert main(["config", str(REPO / "examples" / "tiny.toml")]) == 0
    out = capsys.readouterr().out
    assert "checked when read" not in out
    printed = {line.split()[0]: line for line in out.splitlines()[1:-1]}
    count = 0
    for cls in SECTIONS:
        for item in dataclasses.fields(cls):
            name = f"ring.{cls.SECTION}.{item.metadata[TOML]}"
            line = printed[name]
            range_text = item.metadata[ALLOWED].describe(key_unit(item.metadata[TOML]))
            assert range_text in line and f" {key_unit(item.metadata[TOML]) or '-'} " in line, line
            count += 1
    assert count == len([key for key in printed if key.startswith("ring.")]) == 58
    # The layout the ring resolved to: the Shanghai preset's spans from its first joint.
    assert printed["ring.layout.segments_deg"].split("]")[0].endswith("[16, 65, 65, 84, 65, 65")
    assert printed["ring.layout.first_joint_deg"].split()[1:4] == ["352", "deg", "(left"]

