"""The output layer: time series (also after a SIGKILL), resume, snapshots, VTK and PVD, CSV."""
from __future__ import annotations

import csv
import doctest
import importlib
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.output import (CELL_FIELD_UNITS, Column, ContactNetwork, SnapshotWriter, TimeSeriesWriter,
                             export_csv, list_snapshots, read_snapshot, read_time_series,
                             truncate_time_series, write_pvd, write_vtk_cells)

REPO = pathlib.Path(__file__).resolve().parents[1]
COLUMNS = [Column("step", "1", dtype="int64"), Column("time_s", "s"),
           Column("sector_pressure_kpa", "kPa", width=12), Column("opening_flow_m2_s", "m^2/s")]


def row(i: int) -> dict:
    """Row ``i`` of the test series: every value is a known function of ``i``."""
    return {"step": i, "time_s": 0.1 * i, "sector_pressure_kpa": i + np.arange(12) / 100.0,
            "opening_flow_m2_s": -1e-6 * i}


def assert_rows_consistent(series, rows: int) -> None:
    assert series.rows == rows
    for i in range(rows):
        expected = row(i)
        assert series["step"][i] == i
        assert series["time_s"][i] == expected["time_s"]
        np.testing.assert_array_equal(series["sector_pressure_kpa"][i], expected["sector_pressure_kpa"])
        assert series["opening_flow_m2_s"][i] == expected["opening_flow_m2_s"]


@pytest.mark.parametrize("name", ["cavein.coupling.output", "cavein.coupling.output.atomic", "cavein.coupling.output.series",
                                  "cavein.coupling.output.snapshots", "cavein.coupling.output.vtk"])
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


# --- time series -------------------------------------------------------------------------

def test_time_series_round_trip(tmp_path):
    path = tmp_path / "series.h5"
    config = {"grid": {"cell_m": 0.02}, "K": 5}
    with TimeSeriesWriter.create(path, COLUMNS, metadata={"config": config, "lammps": "2025.7.22"}) as out:
        for i in range(7):
            out.append(row(i))
        assert out.rows == 7
    series = read_time_series(path)
    assert_rows_consistent(series, 7)
    assert list(series.keys()) == [c.name for c in COLUMNS]
    assert series["sector_pressure_kpa"].shape == (7, 12)
    assert series["step"].dtype == np.int64 and series["time_s"].dtype == np.float64
    assert series.units == {"step": "1", "time_s": "s", "sector_pressure_kpa": "kPa", "opening_flow_m2_s": "m^2/s"}
    assert json.loads(series.metadata["config"]) == config
    assert series.metadata["lammps"] == "2025.7.22"
    # A cleanly closed file is an ordinary HDF5 file: units sit on the datasets.
    with h5py.File(path, "r") as file:
        assert file["sector_pressure_kpa"].attrs["units"] == "kPa"
        assert int(file["row_count"][()]) == 7


def test_nan_values_survive(tmp_path):
    with TimeSeriesWriter.create(tmp_path / "s.h5", [Column("head_m", "m", width=2)]) as out:
        out.append({"head_m": [np.nan, 1.0]})
    values = read_time_series(tmp_path / "s.h5")["head_m"]
    assert math.isnan(values[0, 0]) and values[0, 1] == 1.0


@pytest.mark.parametrize("values, column", [
    ({k: v for k, v in row(0).items() if k != "time_s"}, "time_s"),                   # missing
    ({**row(0), "tiem_s": 0.0}, "tiem_s"),                                            # unknown
    ({**row(0), "sector_pressure_kpa": np.zeros(11)}, "sector_pressure_kpa"),         # short vector
    ({**row(0), "sector_pressure_kpa": np.zeros((1, 12))}, "sector_pressure_kpa"),    # 2-D
    ({**row(0), "time_s": [0.0, 1.0]}, "time_s"),                                     # array for scalar
    ({**row(0), "step": 1.5}, "step"),                                                # non-integer
    ({**row(0), "time_s": "soon"}, "time_s"),                                         # not a number
])
def test_bad_rows_raise_naming_the_column_and_write_nothing(tmp_path, values, column):
    path = tmp_path / "series.h5"
    with TimeSeriesWriter.create(path, COLUMNS) as out:
        out.append(row(0))
        with pytest.raises(ValueError, match=column):
            out.append(values)
        out.append(row(1))
    assert_rows_consistent(read_time_series(path), 2)


@pytest.mark.parametrize("columns, text", [
    ([Column("a", "1"), Column("a", "1")], "duplicate"),
    ([], "at least one"),
])
def test_bad_column_sets_raise(tmp_path, columns, text):
    with pytest.raises(ValueError, match=text):
        TimeSeriesWriter.create(tmp_path / "s.h5", columns)


@pytest.mark.parametrize("kwargs, text", [
    (dict(name="head m", units="m"), "head m"),
    (dict(name="row_count", units="1"), "row_count"),
    (dict(name="p", units="Pa", width=0), "'p'"),
    (dict(name="p", units="Pa", dtype="float32"), "'p'"),
])
def test_bad_columns_raise(kwargs, text):
    with pytest.raises(ValueError, match=text):
        Column(**kwargs)


def test_resume_truncates_then_appends(tmp_path):
    path = tmp_path / "series.h5"
    with TimeSeriesWriter.create(path, COLUMNS, metadata={"run": "a"}) as out:
        for i in range(10):
            out.append(row(i))
    with TimeSeriesWriter.resume(path, rows=6) as out:
        assert out.rows == 6
        for i in range(6, 9):
            out.append(row(i))
    series = read_time_series(path)
    assert_rows_consistent(series, 9)
    assert series.metadata["run"] == "a" and series.units["sector_pressure_kpa"] == "kPa"
    with TimeSeriesWriter.resume(path, metadata={"resumed_at_row": 9}) as out:  # default: keep all rows
        assert out.rows == 9
    assert read_time_series(path).metadata == {"run": "a", "resumed_at_row": 9}
    with pytest.raises(ValueError, match="9 complete rows"):
        TimeSeriesWriter.resume(path, rows=10)


WRITER = textwrap.dedent("""
    import sys
    import numpy as np
    sys.path.insert(0, {repo!r})
    from tests.test_output import COLUMNS, row
    from cavein.coupling.output import TimeSeriesWriter
    out = TimeSeriesWriter.create({path!r}, COLUMNS, metadata={{"run": "killed"}})
    i = 0
    while True:
        out.append(row(i))
        i += 1
        print(i, flush=True)
""")


def start_writer(path: pathlib.Path) -> subprocess.Popen:
    script = WRITER.format(repo=str(REPO), path=str(path))
    return subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                            cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)})


def rows_reported(process: subprocess.Popen, at_least: int) -> int:
    """Read the writer's stdout until it reports ``at_least`` appended rows."""
    while True:
        line = process.stdout.readline()
        assert line, "writer exited early"
        if int(line) >= at_least:
            return int(line)


@pytest.mark.parametrize("kill_after", [1, 37, 250])
def test_writer_killed_mid_run_leaves_complete_rows(tmp_path, kill_after):
    path = tmp_path / "series.h5"
    process = start_writer(path)
    try:
        done = rows_reported(process, kill_after)
        # The writer is already busy with the next row(s): the kill lands mid-append or so.
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        process.kill()
        process.stdout.close()
    assert process.returncode == -signal.SIGKILL
    series = read_time_series(path)
    assert series.rows >= done
    assert_rows_consistent(series, series.rows)
    assert series.metadata["run"] == "killed"
    # Killed inside a row (this writer does nothing else), the file may carry HDF5's "open
    # for writing" flag; killed between rows it is cleanly closed. truncate_time_series
    # (cavein repair) rewrites it as an ordinary file that plain readers (and a resume) open.
    try:
        h5py.File(path, "r").close()
    except OSError as error:
        assert "already open for write" in str(error)
    assert truncate_time_series(path, done) == done
    with h5py.File(path, "r") as file:
        assert int(file["row_count"][()]) == done
    with TimeSeriesWriter.resume(path) as out:
        out.append(row(done))
    assert_rows_consistent(read_time_series(path), done + 1)


def test_readers_see_complete_rows_while_writing(tmp_path):
    path = tmp_path / "series.h5"
    process = start_writer(path)
    seen = []
    try:
        target = 20
        for _ in range(5):
            done = rows_reported(process, target)
            series = read_time_series(path)
            assert series.rows >= done
            assert_rows_consistent(series, series.rows)
            seen.append(series.rows)
            target = done + 20
    finally:
        process.kill()
        process.wait(timeout=30)
        process.stdout.close()
    assert seen == sorted(seen) and seen[-1] > seen[0]


def test_csv_export(tmp_path):
    path = tmp_path / "series.h5"
    with TimeSeriesWriter.create(path, COLUMNS) as out:
        for i in range(3):
            out.append({**row(i), "opening_flow_m2_s": np.nan if i == 1 else -1e-6 * i})
    header = export_csv(path, tmp_path / "series.csv")
    with open(tmp_path / "series.csv", newline="") as stream:
        table = list(csv.reader(stream))
    assert table[0] == header == ["step", "time_s", *[f"sector_pressure_kpa_{k}" for k in range(12)],
                                  "opening_flow_m2_s"]
    assert len(table) == 4
    for i, line in enumerate(table[1:]):
        assert line[0] == str(i)
        assert float(line[1]) == 0.1 * i
        assert [float(v) for v in line[2:14]] == (i + np.arange(12) / 100.0).tolist()
    assert table[2][14] == "nan" and float(table[3][14]) == -2e-6
    assert not list(tmp_path.glob("*.partial"))


# --- VTK and PVD -------------------------------------------------------------------------

GRID = CellGrid(x0=-0.4, y0=0.1, dx=0.02, dy=0.05, nx=4, ny=3)


def cell_fields():
    """Fields whose value tells the cell: ``100 j + i``; one NaN cell in head."""
    j, i = np.mgrid[0:GRID.ny, 0:GRID.nx]
    head = 1.0 * (100 * j + i)
    head[2, 1] = np.nan
    return {"porosity": 0.3 + 0.001 * (100 * j + i), "head_m": head}


def parse_legacy_vtk(data: bytes) -> dict:
    """A minimal reader of the legacy binary STRUCTURED_POINTS files that cavein writes."""
    out, arrays, at = {}, {}, 0

    def line():
        nonlocal at
        end = data.index(b"\n", at)
        text, at = data[at:end].decode(), end + 1
        return text

    def block(count):
        nonlocal at
        values = np.frombuffer(data, ">f8", count, at)
        at += 8 * count
        assert data[at:at + 1] == b"\n"
        at += 1
        return values

    assert line() == "# vtk DataFile Version 3.0"
    out["title"] = line()
    assert line() == "BINARY"
    assert line() == "DATASET STRUCTURED_POINTS"
    while at < len(data):
        words = line().split()
        if words[0] in ("DIMENSIONS", "ORIGIN", "SPACING"):
            out[words[0]] = [float(w) for w in words[1:]]
        elif words[0] == "FIELD":
            for _ in range(int(words[2])):
                name, components, tuples, kind = line().split()
                assert kind == "double"
                out[name] = block(int(components) * int(tuples))
        elif words[0] == "CELL_DATA":
            out["cells"] = int(words[1])
        elif words[0] == "SCALARS":
            assert words[2:] == ["double", "1"] and line() == "LOOKUP_TABLE default"
            arrays[words[1]] = block(out["cells"])
        else:
            raise AssertionError(f"unexpected line {words}")
    out["arrays"] = arrays
    return out


def test_legacy_vtk_holds_cells_in_x_fastest_order(tmp_path):
    path = write_vtk_cells(tmp_path / "cells_0003.vtk", GRID, cell_fields(), time_s=42.5)
    parsed = parse_legacy_vtk(path.read_bytes())
    assert parsed["DIMENSIONS"] == [5, 3 + 1, 1]
    assert parsed["ORIGIN"] == [-0.4, 0.1, 0.0] and parsed["SPACING"] == [0.02, 0.05, 1.0]
    assert parsed["cells"] == 12 and parsed["TIME"].tolist() == [42.5]
    porosity, head = parsed["arrays"]["porosity"], parsed["arrays"]["head_m"]
    # VTK cell k sits at i = k % nx, j = k // nx (x fastest).
    for k in range(12):
        i, j = k % GRID.nx, k // GRID.nx
        assert porosity[k] == pytest.approx(0.3 + 0.001 * (100 * j + i))
        if (j, i) != (2, 1):
            assert head[k] == 100 * j + i
    assert math.isnan(head[2 * GRID.nx + 1]) and np.isnan(head).sum() == 1
    assert not list(tmp_path.glob("*.partial"))


def parse_vti(data: bytes) -> tuple[ET.Element, dict]:
    """The XML header of a raw-appended .vti and its arrays, decoded by their offsets."""
    marker = data.index(b'<AppendedData encoding="raw">')
    start = data.index(b"_", marker) + 1
    root = ET.fromstring(data[:marker] + b"</VTKFile>")
    arrays = {}
    for array in root.iter("DataArray"):
        assert array.get("type") == "Float64" and array.get("format") == "appended"
        at = start + int(array.get("offset"))
        nbytes = int(np.frombuffer(data, "<u8", 1, at)[0])
        arrays[array.get("Name")] = np.frombuffer(data, "<f8", nbytes // 8, at + 8)
    assert data.endswith(b"</AppendedData>\n</VTKFile>\n")
    return root, arrays


def test_vti_holds_cells_in_x_fastest_order(tmp_path):
    fields = cell_fields()
    path = write_vtk_cells(tmp_path / "cells_0003.vti", GRID, fields, time_s=7.0)
    root, arrays = parse_vti(path.read_bytes())
    image = root.find("ImageData")
    assert image.get("WholeExtent") == "0 4 0 3 0 0"
    assert [float(v) for v in image.get("Origin").split()] == [-0.4, 0.1, 0.0]
    assert [float(v) for v in image.get("Spacing").split()] == [0.02, 0.05, 1.0]
    assert arrays["TimeValue"].tolist() == [7.0]
    np.testing.assert_array_equal(arrays["porosity"], fields["porosity"].ravel())
    np.testing.assert_array_equal(arrays["head_m"], fields["head_m"].ravel())  # NaN compares equal here
    assert root.find("ImageData/Piece/CellData").get("Scalars") == "porosity"


@pytest.mark.parametrize("name, fields, text", [
    ("c.vtk", {"head m": np.zeros((3, 4))}, "head m"),
    ("c.vtk", {"porosity": np.zeros((4, 3, 2))}, "porosity"),
    ("c.vtk", {}, "at least one"),
    ("c.vtu", {"porosity": np.zeros((3, 4))}, ".vtk"),
])
def test_bad_vtk_input_raises_and_leaves_no_file(tmp_path, name, fields, text):
    with pytest.raises(ValueError, match=text):
        write_vtk_cells(tmp_path / name, GRID, fields, time_s=0.0)
    assert list(tmp_path.iterdir()) == []


def test_pvd_lists_entries(tmp_path):
    entries = [(0.0, tmp_path / "vtk" / "cells_000000.vti"), (12.5, "vtk/cells_000005.vti"),
               (25.0, tmp_path / "vtk" / "cells_000010.vti")]
    write_pvd(tmp_path / "cells.pvd", entries)
    root = ET.parse(tmp_path / "cells.pvd").getroot()
    assert root.get("type") == "Collection"
    sets = root.findall("Collection/DataSet")
    assert [(float(s.get("timestep")), s.get("file")) for s in sets] == [
        (0.0, "vtk/cells_000000.vti"), (12.5, "vtk/cells_000005.vti"), (25.0, "vtk/cells_000010.vti")]
    with pytest.raises(ValueError, match="XML"):
        write_pvd(tmp_path / "legacy.pvd", [(0.0, "cells_0.vtk")])


# --- snapshots ---------------------------------------------------------------------------

def contacts(n: int) -> ContactNetwork:
    k = np.arange(n)
    return ContactNetwork(i=k + 1, j=k + 2, fn=10.0 * k, fs=-0.5 * k, bonded=k % 2 == 0,
                          xi=0.01 * k, yi=0.02 * k, xj=0.01 * k + 0.005, yj=0.02 * k - 0.001)


def snapshot_fields(seed: float) -> dict:
    j, i = np.mgrid[0:GRID.ny, 0:GRID.nx]
    base = seed + 100 * j + i
    head = base.astype(float)
    head[0, 0] = np.nan
    return {"porosity": 0.001 * base, "conductivity_m_s": 1e-5 * base, "head_m": head,
            "pore_pressure_pa": 9810.0 * base}


def test_snapshot_round_trip_with_contacts(tmp_path):
    out = SnapshotWriter(tmp_path / "snapshots", GRID, metadata={"config": {"K": 5}})
    for index in (0, 5, 10):
        out.write(index, 2.5 * index, snapshot_fields(index), contacts(index + 3))
    assert [i for i, _ in list_snapshots(tmp_path / "snapshots")] == [0, 5, 10]
    snap = read_snapshot(out.path_of(5))
    assert snap.index == 5 and snap.time_s == 12.5 and snap.grid == GRID
    assert snap.units == CELL_FIELD_UNITS
    for name, values in snapshot_fields(5).items():
        np.testing.assert_array_equal(snap.fields[name], values)
    expected = contacts(8)
    for name in ("i", "j", "fn", "fs", "bonded", "xi", "yi", "xj", "yj"):
        np.testing.assert_array_equal(getattr(snap.contacts, name), getattr(expected, name))
    assert snap.contacts.bonded.dtype == bool and snap.contacts.i.dtype == np.int64
    assert json.loads(snap.metadata["config"]) == {"K": 5}
    # Plain HDF5 tools see the documented layout.
    with h5py.File(out.path_of(10), "r") as file:
        assert file.attrs["time_s"] == 25.0
        assert file["cells/pore_pressure_pa"].attrs["units"] == "Pa"
        assert file["cells/head_m"].attrs["nx"] == 4 and file["cells"].attrs["dy"] == 0.05
        assert file["contacts/fn"].attrs["units"] == "N/m" and file["contacts/i"].shape == (13,)


def test_snapshot_accepts_a_mapping_and_no_contacts(tmp_path):
    out = SnapshotWriter(tmp_path, GRID)
    out.write(1, 0.0, snapshot_fields(0), {name: getattr(contacts(2), name) for name in ContactNetwork.UNITS})
    out.write(2, 1.0, snapshot_fields(0), ContactNetwork.empty())
    assert len(read_snapshot(out.path_of(1)).contacts) == 2
    assert len(read_snapshot(out.path_of(2)).contacts) == 0


def test_snapshot_rejects_bad_input_and_keeps_the_old_file(tmp_path):
    out = SnapshotWriter(tmp_path, GRID)
    out.write(3, 1.0, snapshot_fields(0), contacts(2))
    bad = [({k: v for k, v in snapshot_fields(0).items() if k != "head_m"}, contacts(2), "head_m"),
           ({**snapshot_fields(0), "fines": np.zeros(GRID.shape)}, contacts(2), "fines"),
           ({**snapshot_fields(0), "porosity": np.zeros(5)}, contacts(2), "porosity")]
    for fields, net, text in bad:
        with pytest.raises(ValueError, match=text):
            out.write(3, 9.0, fields, net)
    with pytest.raises(ValueError, match="'fn'"):
        ContactNetwork(i=[1, 2], j=[2, 3], fn=[1.0], fs=[0, 0], bonded=[1, 0], xi=[0, 0], yi=[0, 0],
                       xj=[0, 0], yj=[0, 0])
    with pytest.raises(ValueError, match="'i'"):
        ContactNetwork(i=[1.5], j=[2], fn=[1.0], fs=[0], bonded=[1], xi=[0], yi=[0], xj=[0], yj=[0])
    assert read_snapshot(out.path_of(3)).time_s == 1.0
    assert [p.name for p in tmp_path.iterdir()] == ["snapshot_000003.h5"]


def test_discard_after_for_resume(tmp_path):
    out = SnapshotWriter(tmp_path, GRID)
    for index in (0, 5, 10, 15):
        out.write(index, float(index), snapshot_fields(0), contacts(1))
    (tmp_path / ".snapshot_000020.h5.abc.partial").write_bytes(b"half")  # left by a killed run
    removed = out.discard_after(5)
    assert sorted(p.name for p in removed) == [".snapshot_000020.h5.abc.partial", "snapshot_000010.h5",
                                               "snapshot_000015.h5"]
    assert [i for i, _ in list_snapshots(tmp_path)] == [0, 5]
