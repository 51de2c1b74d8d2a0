"""The catalogue of bad inputs and faults a user can meet, each one through the command line:
the exit code, the key or path the one-line message names, and that nothing is left
half-written (no ``*.partial`` temporary file, no lock, no output folder made for a refused
command, every JSON file whole).

With the fault tests elsewhere this is the whole catalogue (issue 20, item 7):

* here, no DEM work (fast, in CI): the cases of :data:`CASES` and the sweep tests below;
* ``tests/test_run_folder.py``: the run folder's lock (held, stale, another host, reused
  pid), ``--resume`` with changed physics, a folder holding another run refused then forced,
  ``--out`` a file, ``--resume`` on nothing, ``--resume`` with ``--force``, a damaged
  ``run.json``, a full disk in an atomic write;
* ``tests/test_run_faults.py`` (tiny runs): SIGTERM stopping after the interval and resuming,
  a second SIGTERM stopping at once, a checkpoint failing at any file, a full disk during
  the run, SIGTERM under MPI, signals from Python;
* ``tests/test_leakage.py``, ``tests/test_study.py``, ``tests/test_sweep.py``: bad keys of
  each section named (booleans, nan and inf included);
* ``tests/test_user_outputs.py``: a run killed between rows and inside a row (SIGKILL).
"""
from __future__ import annotations

import json
import os
import pathlib
import re

import pytest

from cavein.coupling.cli import main

REPO = pathlib.Path(__file__).resolve().parents[1]
TINY = (REPO / "examples" / "tiny.toml").read_text()
LOADS = (REPO / "examples" / "ring" / "paper_like_loads.csv").read_text()


def _loads_with(cell_from: str, cell_to: str) -> str:
    lines = LOADS.splitlines()
    data = next(k for k, line in enumerate(lines) if line and line[0].isdigit())
    lines[data + 1] = lines[data + 1].replace(cell_from, cell_to, 1)
    return "\n".join(lines) + "\n"


def _loads_negative() -> str:
    lines = LOADS.splitlines()
    header = next(k for k, line in enumerate(lines) if line.startswith("moment"))
    columns = lines[header].split(",")
    row = lines[header + 2].split(",")
    row[columns.index("pressure_kPa")] = "-5"
    lines[header + 2] = ",".join(row)
    return "\n".join(lines) + "\n"


def _loads_text() -> str:
    lines = LOADS.splitlines()
    header = next(k for k, line in enumerate(lines) if line.startswith("moment"))
    columns = lines[header].split(",")
    row = lines[header + 2].split(",")
    row[columns.index("pressure_kPa")] = "abc"
    lines[header + 2] = ",".join(row)
    return "\n".join(lines) + "\n", header + 3  # the file's line number of that row


TEXT_LOADS, TEXT_LINE = _loads_text()
RUN_MARK = '{"format": "cavein run", "sessions": []}'

# name: (files to make {relative path: text, or None for a folder}, argv, exit code,
#        texts the message holds, the folder that must not be made)
CASES = {
    "bare cavein": ({}, [], 2, ["usage: cavein"], None),
    "config missing": ({}, ["run", "{tmp}/nowhere.toml", "--out", "{tmp}/out"], 2, ["nowhere.toml"], "out"),
    "config is a folder": ({"cfg": None}, ["run", "{tmp}/cfg", "--out", "{tmp}/out"], 2,
                           ["cfg", "is a directory"], "out"),
    "config not TOML": ({"bad.toml": "[coupling\n"}, ["run", "{tmp}/bad.toml", "--out", "{tmp}/out"], 2,
                        ["bad.toml: not valid TOML", "line 1"], "out"),
    "config unknown key": ({"c.toml": TINY + "\n[report]\nframes = 3\n"}, ["run", "{tmp}/c.toml", "--out", "{tmp}/out"],
                           2, ["unknown key 'report.frames'"], "out"),
    "cell_mm negative, in mm": ({"c.toml": TINY.replace("cell_mm = 10", "cell_mm = -5")},
                                ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                ["c.toml", "coupling.cell_mm = -5 is out of range: must be > 0 mm"], "out"),
    "kn negative, in N/m": ({"c.toml": TINY.replace("[strata.contacts]", "[strata.contacts]\nkn_N_per_m = -1e8")}, ["strata", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                            ["strata.contacts.kn_N_per_m = -100000000 is out of range: must be > 0 N/m"], "out"),
    "width inf": ({"c.toml": TINY.replace("width_mm = 160", "width_mm = inf")},
                  ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2, ["strata.domain.width_mm", "finite"], "out"),
    "switch quoted": ({"c.toml": TINY.replace("enabled = false", 'enabled = "false"')},
                      ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2, ["strata.bonds.enabled", "true or false"],
                      "out"),
    "d_max below d_min, in mm": ({"c.toml": TINY.replace("d_max_mm = 5", "d_max_mm = 2")},
                                 ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                 ["strata.particles.d_max_mm = 2 is out of range: must be > "
                                  "strata.particles.d_min_mm = 3 mm"], "out"),
    "times_s not increasing": ({"c.toml": TINY + "\n[moments]\ntimes_s = [0.05, 0.02]\n"},
                               ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2, ["moments.times_s = [0.05, 0.02]"],
                               "out"),
    "ring config_file missing": ({"c.toml": TINY + '\n[ring]\nconfig_file = "gone.toml"\n'},
                                 ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2, ["gone.toml"], "out"),
    "empty config": ({"e.toml": ""}, ["run", "{tmp}/e.toml", "--out", "{tmp}/out"], 2,
                     ["e.toml sets no key of [strata.domain] or [strata.particles]", "800 x 660 mm", "core-hours"],
                     "out"),
    "nearly empty config": ({"e.toml": "[coupling]\nduration_s = 0.1\n"},
                            ["strata", "{tmp}/e.toml", "--out", "{tmp}/out"], 2, ["sets no key", "disks"], "out"),
    "resume and force": ({"c.toml": TINY}, ["strata", "{tmp}/c.toml", "--out", "{tmp}/out", "--resume", "--force"],
                         2, ["exclude each other"], "out"),
    "out is a file": ({"c.toml": TINY, "out": "x"}, ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                      ["out", "is a file, not a folder"], None),
    "checkpoint.json not JSON": ({"c.toml": TINY, "out/checkpoint.json": "{interval: 3"},
                                 ["strata", "{tmp}/c.toml", "--out", "{tmp}/out", "--resume"], 2,
                                 ["checkpoint.json is damaged (not JSON"], None),
    "checkpoint.json keys missing": ({"c.toml": TINY, "out/checkpoint.json": '{"interval": 3}'},
                                     ["strata", "{tmp}/c.toml", "--out", "{tmp}/out", "--resume"], 2,
                                     ["checkpoint.json is damaged", "'restart'"], None),
    "checkpoint restart gone": ({"c.toml": TINY, "out/checkpoint.json": json.dumps(
        {"interval": 3, "time": 0.03, "rows": 4, "restart": "checkpoint.3.restart"})},
        ["strata", "{tmp}/c.toml", "--out", "{tmp}/out", "--resume"], 2,
        ["checkpoint.3.restart, which is not in"], None),
    "report on a missing folder": ({}, ["report", "{tmp}/gone"], 2, ["gone is not a folder"], "gone"),
    "report on a folder without run.json": ({"run": None}, ["report", "{tmp}/run"], 2, ["has no run.json"], None),
    "report with CONFIG on an empty folder": ({"c.toml": TINY, "run": None},
                                              ["report", "{tmp}/c.toml", "--out", "{tmp}/run"], 2,
                                              ["holds no series.h5"], None),
    "report with CONFIG on a missing folder": ({"c.toml": TINY}, ["report", "{tmp}/c.toml", "--out", "{tmp}/gone"], 2,
                                               ["--out", "gone is not a folder"], "gone"),
    "ring out is a file": ({"loads.csv": LOADS, "out": "x"}, ["ring", "{tmp}/loads.csv", "--out", "{tmp}/out"], 2,
                           ["--out", "is a file, not a folder"], None),
    "ring out below a file": ({"loads.csv": LOADS, "f": "x"}, ["ring", "{tmp}/loads.csv", "--out", "{tmp}/f/out"], 2,
                              ["Not a directory", "f"], None),
    "ring loads missing": ({}, ["ring", "{tmp}/none.csv", "--out", "{tmp}/out"], 2, ["none.csv"], "out"),
    "ring loads a folder": ({"l": None}, ["ring", "{tmp}/l", "--out", "{tmp}/out"], 2, ["is a directory"], "out"),
    "ring CSV cell not a number": ({"loads.csv": TEXT_LOADS}, ["ring", "{tmp}/loads.csv", "--out", "{tmp}/out"], 2,
                                   [f"loads.csv, line {TEXT_LINE}: pressure_kPa = 'abc' is not a number"], "out"),
    "ring negative pressure": ({"loads.csv": _loads_negative()}, ["ring", "{tmp}/loads.csv", "--out", "{tmp}/out"], 2,
                               ["pressure_kPa = -5 is out of range: must be >= 0 kPa"], "out"),
    "ring TOML syntax": ({"loads.csv": LOADS, "r.toml": "[joints\n"},
                         ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out", "{tmp}/out"], 2,
                         ["r.toml: not valid TOML"], "out"),
    "ring config a folder": ({"loads.csv": LOADS, "r": None},
                             ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r", "--out", "{tmp}/out"], 2,
                             ["is a directory"], "out"),
    "ring key out of range": ({"loads.csv": LOADS, "r.toml": "[joints]\ncontact_height_mm = -1\n"},
                              ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out", "{tmp}/out"], 2,
                              ["r.toml: joints.contact_height_mm = -1 is out of range: must be > 0 mm"], "out"),
    "ring ratio out of range": ({"loads.csv": LOADS, "r.toml": "[lining]\ntensile_strength_ratio = 1\n"},
                                ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out", "{tmp}/out"], 2,
                                ["lining.tensile_strength_ratio = 1 is out of range: must be in [0, 1)"], "out"),
    "ring too few elements": ({"loads.csv": LOADS, "r.toml": "[solver]\nelements = 6\n"},
                              ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out", "{tmp}/out"], 2,
                              ["solver.elements = 6 is out of range: must be a whole number >= 12"], "out"),
    "ring lining thicker than the ring": ({"loads.csv": LOADS, "r.toml": "[geometry]\nthickness_mm = 70\n"},
                                          ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out",
                                           "{tmp}/out"], 2,
                                          ["geometry.thickness_mm = 70 is out of range: must be < outer_diameter_mm "
                                           "/ 2 = 62 mm"], "out"),
    "ring removed key": ({"loads.csv": LOADS, "r.toml": "[solver]\nfour_hinge_collapse = true\n"},
                         ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out", "{tmp}/out"], 2,
                         ["solver.four_hinge_collapse was removed"], "out"),
    "ring layout twice": ({"loads.csv": LOADS, "r.toml": "[layout]\njoints_deg = [0, 180]\nsegments_deg = [180, 180]\n"},
                          ["ring", "{tmp}/loads.csv", "--config", "{tmp}/r.toml", "--out", "{tmp}/out"], 2,
                          ["layout: give joints_deg or segments_deg, not both"], "out"),
    "study ring key out of range": ({"c.toml": TINY + "\n[ring.soil]\nyoung_modulus_MPa = 0\n"},
                                    ["config", "{tmp}/c.toml"], 2,
                                    ["[ring]: soil.young_modulus_MPa = 0 is out of range: must be > 0 MPa"], None),
    "plan ranks 0": ({"c.toml": TINY}, ["plan", "{tmp}/c.toml", "--ranks", "0"], 2, ["--ranks = 0"], None),
    "config FILE out of range": ({"c.toml": TINY.replace("interval_s = 0.01", "interval_s = -1")},
                                 ["config", "{tmp}/c.toml"], 2, ["coupling.interval_s = -1 is out of range"], None),
    "repair without a series": ({"run": None}, ["repair", "{tmp}/run"], 2, ["holds no series.h5"], None),
    "sweep unknown case": ({"c.toml": TINY, "s.toml": 'base = "c.toml"\n[[case]]\nname = "a"\n'},
                           ["sweep", "{tmp}/s.toml", "--out", "{tmp}/out", "--case", "b"], 2,
                           ["--case b: no such case; the cases are a"], "out"),
    "sweep damaged sweep.json": ({"c.toml": TINY, "s.toml": 'base = "c.toml"\n[[case]]\nname = "a"\n',
                                  "out/sweep.json": "{"}, ["sweep", "{tmp}/s.toml", "--out", "{tmp}/out"], 2,
                                 ["sweep.json is damaged"], None),
    "sweep case unsized": ({"e.toml": "[coupling]\nduration_s = 0.1\n",
                            "s.toml": 'base = "e.toml"\n[[case]]\nname = "a"\n'},
                           ["sweep", "{tmp}/s.toml", "--out", "{tmp}/out"], 2, ["case 'a'", "sets no key"], "out"),
    "calibrate bad stresses": ({"c.toml": TINY}, ["calibrate", "{tmp}/c.toml", "--stresses-kpa", "1", "-2",
                                                  "--out", "{tmp}/out"], 2, ["--stresses-kpa"], "out"),
    # Issue 30: wrong before (exit 0 with a wrong result, or a traceback after the bed build).
    "ring CSV mis-cased column": ({"loads.csv": LOADS.replace("water_kPa", "water_kpa")},
                                  ["ring", "{tmp}/loads.csv", "--out", "{tmp}/out"], 2,
                                  ["unknown column(s) 'water_kpa' (did you mean 'water_kPa'?)",
                                   "moment,angle_deg,pressure_kPa,water_kPa,bedding"], "out"),
    "plan cell_mm beyond memory": ({"c.toml": TINY.replace("cell_mm = 10", "cell_mm = 1e-6")},
                                   ["plan", "{tmp}/c.toml"], 2,
                                   ["coupling.cell_mm = 1e-06 mm is out of range", "must be >= "], None),
    "run cell_mm beyond memory": ({"c.toml": TINY.replace("cell_mm = 10", "cell_mm = 1e-6")},
                                  ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                  ["coupling.cell_mm = 1e-06 mm is out of range"], "out"),
    "disks beyond memory": ({"c.toml": TINY.replace("d_min_mm = 3", "d_min_mm = 0.001").replace("d_max_mm = 5",
                                                                                               "d_max_mm = 0.002")},
                            ["plan", "{tmp}/c.toml"], 2, ["strata.particles.d_min_mm = 0.001", "disks"], None),
    # Issue 30: weak before (a message contradicting itself, the wrong key, a traceback, refused late).
    "snapshot_every not whole": ({"c.toml": TINY.replace("snapshot_every = 5", "snapshot_every = 5.5")},
                                 ["config", "{tmp}/c.toml"], 2,
                                 ["coupling.snapshot_every = 5.5 is out of range: must be a whole number"], None),
    "snapshot_every beyond LAMMPS's integers": ({"c.toml": TINY.replace("snapshot_every = 5", "snapshot_every = 1e20")},
                                                ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                                ["coupling.snapshot_every = 1e+20 is out of range: must be a whole "
                                                 "number <= "], "out"),
    "grid not dividing the height": ({"c.toml": TINY.replace("cell_mm = 10", "cell_mm = 7")},
                                     ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                     ["coupling.cell_mm = 7 mm does not divide strata.domain.height_mm = 120 mm"],
                                     "out"),
    "interval longer than the duration": ({"c.toml": TINY.replace("interval_s = 0.01", "interval_s = 0.5")},
                                          ["strata", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                          ["coupling.interval_s = 0.5 s is longer than coupling.duration_s = 0.1 s"],
                                          "out"),
    "duration not whole intervals": ({"c.toml": TINY.replace("duration_s = 0.1", "duration_s = 0.105")},
                                     ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                     ["coupling.duration_s = 0.105 s is not a whole number of",
                                      "0.1 s (10 intervals) or 0.11 s (11 intervals)"], "out"),
    "times_s past the duration": ({"c.toml": TINY + "\n[moments]\ntimes_s = [0.0, 0.05, 0.3]\n"},
                                  ["run", "{tmp}/c.toml", "--out", "{tmp}/out"], 2,
                                  ["moments.times_s = [0.0, 0.05, 0.3]: [0.3] lie past the run's end"], "out"),
    "ring CSV binary": ({"loads.csv": b"\x89PNG\r\n\x1a\n\x00\xff\xfe binary"},
                        ["ring", "{tmp}/loads.csv", "--out", "{tmp}/out"], 2, ["loads.csv: not a text file"], "out"),
}


def _make(tmp: pathlib.Path, files: dict) -> None:
    for name, text in files.items():
        path = tmp / name
        if text is None:
            path.mkdir(parents=True, exist_ok=True)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(text, bytes):
                path.write_bytes(text)
            else:
                path.write_text(text)


def _nothing_half_written(tmp: pathlib.Path) -> None:
    for path in tmp.rglob("*"):
        assert not path.name.endswith(".partial"), f"temporary file left: {path}"
        assert path.name != "cavein.lock", f"lock left: {path}"
        if path.suffix == ".json" and path.name not in ("checkpoint.json", "sweep.json"):
            json.loads(path.read_text())  # whole (the damaged inputs above are the test's own)


def test_the_catalogue_has_thirty_cases_here():
    assert len(CASES) >= 30


def test_a_count_written_with_a_point_is_that_whole_number(tmp_path, capsys):
    # Issue 30: "snapshot_every = 5.0" was refused with "= 5 ... must be a whole number".
    (tmp_path / "c.toml").write_text(TINY.replace("snapshot_every = 5", "snapshot_every = 5.0"))
    assert main(["config", str(tmp_path / "c.toml")]) == 0
    assert "is valid" in capsys.readouterr().out


@pytest.mark.parametrize("name", list(CASES))
def test_a_bad_input_gives_one_line_its_exit_code_and_no_half_output(name, tmp_path, capsys):
    files, argv, code, texts, not_made = CASES[name]
    _make(tmp_path, files)
    argv = [word.replace("{tmp}", str(tmp_path)) for word in argv]
    assert main(argv) == code
    err = capsys.readouterr().err
    for text in texts:
        assert text in err, f"{text!r} not in {err!r}"
    assert "Traceback" not in err
    if argv:
        assert len([line for line in err.splitlines() if line.strip()]) == 1, err
    if not_made is not None:
        assert not (tmp_path / not_made).exists()
    _nothing_half_written(tmp_path)


def test_every_writing_command_takes_out_and_quiet_with_the_same_default():
    from cavein.coupling.cli import build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    writers = {"run", "strata", "sweep", "calibrate", "ring", "demo", "report"}
    for name in writers:
        options = {o for action in commands[name]._actions for o in action.option_strings}
        assert {"--out", "--quiet"} <= options, name
        out = next(a for a in commands[name]._actions if "--out" in a.option_strings)
        assert not out.required, name
        if name not in ("demo", "report"):
            assert "runs/<" in out.help, (name, out.help)


def _fake_result(folder: pathlib.Path):
    folder.mkdir(parents=True, exist_ok=True)
    summary = folder / "summary.json"
    summary.write_text(json.dumps({"key_moments": [], "inrush": {"final_mass_kg_per_m": 0.5}, "impacts_kpa": [],
                                   "ring": None}))

    class Result:
        pass

    result = Result()
    result.summary = summary
    return result


def test_a_failed_sweep_case_is_recorded_and_the_sweep_goes_on_then_finished_cases_are_skipped(
        tmp_path, monkeypatch, capsys):
    from cavein.coupling.leakage.run import RunStopped
    from cavein.coupling.study import sweep as sweep_module

    (tmp_path / "c.toml").write_text(TINY)
    (tmp_path / "s.toml").write_text('base = "c.toml"\n' + "".join(
        f'[[case]]\nname = "{n}"\nset = {{ "coupling.soil" = "{s}" }}\n' for n, s in (("a", "A"), ("bad", "B"),
                                                                                     ("c", "C"))))
    ran = []

    def fake_run_study(config, folder, **options):
        ran.append(folder.name)
        if folder.name == "bad":
            raise RunStopped("a disk moves at 99 m/s")
        return _fake_result(folder)

    monkeypatch.setattr(sweep_module, "run_study", fake_run_study)
    out = tmp_path / "out"
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--quiet"]) == 3
    assert ran == ["a", "bad", "c"]
    record = json.loads((out / "sweep.json").read_text())
    assert [row["name"] for row in record["cases"]] == ["a", "c"]
    assert [row["name"] for row in record["failed"]] == ["bad"] and "99 m/s" in record["failed"][0]["error"]
    assert "case bad failed" in capsys.readouterr().err
    # Again: the finished cases are skipped, the failed one is tried again.
    ran.clear()
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--quiet"]) == 3
    assert ran == ["bad"]
    # --case runs the one named; a changed override makes a finished case run again.
    ran.clear()
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--quiet", "--case", "a"]) == 3
    assert ran == []
    (tmp_path / "s.toml").write_text((tmp_path / "s.toml").read_text().replace('"A"', '"D"'))
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--quiet", "--case", "a"]) == 3
    assert ran == ["a"]
    _nothing_half_written(tmp_path)


# The 61 cases of issue 30's battery on the tiny preset (a hostile user's bad inputs, faults
# and signals): (family, case, command, exit code, first words of the message, where it is
# tested). "wrong" and "weak" are the 7 and 14 the issue lists, each fixed; "well" the 40 it
# found handled well, in its four families (config checks, SIGKILL at seven moments then
# --resume, a killed MPI rank, a full disk in the leakage). Where: "CASES:<name>" (this
# file's table, run here), "<file>::<test>", or "battery" (measured by hand in the issue's
# battery, no automated test: the command is what was run).
RUN = "cavein run tiny.toml --out runs/t"
STRATA = "cavein strata tiny.toml --out runs/t"
DAMAGE = "tests/test_run_damage.py"
FAULTS = "tests/test_run_faults.py"
CATALOGUE = [
    ("wrong", "series.h5 cut in half", "cavein report runs/t (and repair, --resume, open_run)", 2,
     "cavein report: error: runs/t/series.h5 is damaged: it is cut short",
     f"{DAMAGE}::test_a_series_cut_in_half_is_refused_by_every_reader_naming_it"),
    ("wrong", "sector_samples.h5 cut in half", f"{STRATA} --resume", 2,
     "cavein strata: error: runs/t/sector_samples.h5 is damaged: it is cut short",
     f"{DAMAGE}::test_sector_samples_cut_in_half_is_refused_by_resume"),
    ("wrong", "series.h5 missing its last 4 KB", "cavein repair runs/t", 2,
     "cavein repair: error: runs/t/series.h5 is damaged",
     f"{DAMAGE}::test_a_cut_tail_is_never_read_as_data_repair_keeps_the_whole_rows"),
    ("wrong", "ring CSV water_kpa", "cavein ring loads.csv", 2, "cavein ring: error: loads.csv: unknown column(s)",
     "CASES:ring CSV mis-cased column"),
    ("wrong", "--force and the user's files in sub-folders", f"{RUN} --force", 0, "ring:",
     f"{DAMAGE}::test_force_deletes_only_what_the_run_wrote_in_its_subfolders"),
    ("wrong", "cell_mm = 1e-6", "cavein plan tiny.toml", 2,
     "cavein plan: error: tiny.toml: coupling.cell_mm = 1e-06 mm is out of range", "CASES:plan cell_mm beyond memory"),
    ("wrong", "a restart changed in place", f"{STRATA} --resume", 2,
     "cavein strata: error: runs/t/checkpoint.5.restart is damaged: its sha256 differs",
     f"{DAMAGE}::test_a_restart_changed_after_its_checkpoint_is_refused_by_resume"),
    ("weak", "snapshot_every = 5.0", "cavein config tiny.toml", 0, "key",
     "tests/test_fault_catalogue.py::test_a_count_written_with_a_point_is_that_whole_number"),
    ("weak", "cell_mm not dividing the height", RUN, 2,
     "cavein run: error: tiny.toml: coupling.cell_mm = 7 mm does not divide", "CASES:grid not dividing the height"),
    ("weak", "interval_s > duration_s", STRATA, 2,
     "cavein strata: error: tiny.toml: coupling.interval_s = 0.5 s is longer than",
     "CASES:interval longer than the duration"),
    ("weak", "duration not a whole number of intervals", RUN, 2,
     "cavein run: error: tiny.toml: coupling.duration_s = 0.105 s is not a whole number",
     "CASES:duration not whole intervals"),
    ("weak", "moments.times_s past the duration", RUN, 2,
     "cavein run: error: tiny.toml: moments.times_s = [0.0, 0.05, 0.3]", "CASES:times_s past the duration"),
    ("weak", "snapshot_every = 1e20", RUN, 2,
     "cavein run: error: tiny.toml: coupling.snapshot_every = 1e+20 is out of range",
     "CASES:snapshot_every beyond LAMMPS's integers"),
    ("weak", "a truncated or random restart", f"{STRATA} --resume", 2,
     "cavein strata: error: runs/t/checkpoint.5.restart is damaged",
     f"{DAMAGE}::test_a_restart_changed_after_its_checkpoint_is_refused_by_resume"),
    ("weak", "a binary ring CSV", "cavein ring loads.csv", 2, "cavein ring: error: loads.csv: not a text file",
     "CASES:ring CSV binary"),
    ("weak", "--resume with a shorter duration", f"{RUN} --resume", 2,
     "cavein run: error: --resume: coupling.duration_s = 0.03 s is shorter",
     f"{DAMAGE}::test_resume_with_a_shorter_duration_is_refused"),
    ("weak", "SIGINT during the bed build", f"{STRATA} (SIGINT)", 5, "cavein strata: stopped by SIGINT",
     f"{DAMAGE}::test_a_signal_in_the_bed_build_stops_at_once_with_the_interrupt_code"),
    ("weak", "SIGINT during the report", f"{RUN} (SIGINT in the report)", 5, "cavein run: stopped by SIGINT",
     "battery"),
    ("weak", "SIGTERM during the report", "cavein report runs/t (SIGTERM)", 5, "cavein report: stopped by SIGTERM",
     f"{DAMAGE}::test_sigterm_in_the_report_stops_at_once_and_releases_the_lock"),
    ("weak", "disk full during the bed build", f"{STRATA} --cache FULL", 4,
     "cavein strata: error: no space left on the device",
     f"{FAULTS}::test_a_full_disk_in_the_bed_build_exits_4_with_one_line"),
    ("weak", "SIGTERM to mpiexec in the bed build", f"mpiexec -n 2 {STRATA} (SIGTERM)", 5,
     "cavein strata: stopped by SIGTERM",
     f"{DAMAGE}::test_a_signal_in_the_bed_build_stops_at_once_with_the_interrupt_code"),
]
# Config checks naming the key and its range, paths, run folders, damaged inputs (31).
_WELL_CASES = ["bare cavein", "config missing", "config is a folder", "config not TOML", "config unknown key",
               "cell_mm negative, in mm", "kn negative, in N/m", "width inf", "switch quoted", "d_max below d_min, in mm",
               "times_s not increasing", "ring config_file missing", "empty config", "nearly empty config",
               "resume and force", "out is a file", "checkpoint.json not JSON", "checkpoint.json keys missing",
               "checkpoint restart gone", "report on a missing folder", "report on a folder without run.json",
               "ring loads missing", "ring CSV cell not a number", "ring negative pressure", "ring TOML syntax",
               "ring key out of range", "ring too few elements", "study ring key out of range", "plan ranks 0",
               "repair without a series", "sweep unknown case"]
CATALOGUE += [("well", name, " ".join(["cavein", *CASES[name][1]]).replace("{tmp}/", ""), CASES[name][2],
               CASES[name][3][0], f"CASES:{name}") for name in _WELL_CASES]
CATALOGUE += [
    # SIGKILL at seven moments, then --resume ends with the uninterrupted row count (exit 0).
    ("well", "SIGKILL between two rows", f"{STRATA} --resume", 0, "leakage run:",
     "tests/test_user_outputs.py::test_a_run_killed_between_rows_leaves_a_file_any_tool_opens"),
    ("well", "SIGKILL inside a row", "cavein repair runs/t", 0, "cavein repair:",
     "tests/test_user_outputs.py::test_a_run_killed_inside_a_row_is_repaired_by_one_command"),
    ("well", "SIGKILL inside a checkpoint", f"{STRATA} --resume", 0, "leakage run:",
     f"{FAULTS}::test_a_checkpoint_failing_at_any_file_leaves_the_previous_one_resumable"),
    ("well", "SIGKILL in the bed build", f"{STRATA} --resume", 0, "leakage run:", "battery"),
    ("well", "SIGKILL before the first checkpoint", f"{STRATA} --resume", 0, "leakage run:", "battery"),
    ("well", "SIGKILL inside a snapshot write", f"{STRATA} --resume", 0, "leakage run:", "battery"),
    ("well", "SIGKILL in the report", f"cavein report runs/t", 0, "moment 1", "battery"),
    # A killed MPI rank never hung the job.
    ("well", "a killed MPI rank", f"mpiexec -n 2 {STRATA} (SIGKILL to rank 1)", 9, "", "battery"),
    # A full disk in the leakage exits 4, and --resume goes on once space is freed.
    ("well", "disk full in the leakage", f"{STRATA} on a full disk", 4,
     "cavein strata: error: no space left on the device",
     f"{FAULTS}::test_a_full_disk_gives_one_message_and_a_resumable_run"),
]


def _readme_exit_codes() -> dict[int, str]:
    # The exit-code table lives in the user guide's page on stops and resuming.
    text = (REPO / "docs" / "guide" / "resuming.md").read_text()
    return {int(code): meaning for code, meaning in re.findall(r"^\| (\d) \| (.+) \|$", text, re.MULTILINE)}


def test_the_catalogue_holds_the_61_cases_of_the_battery():
    families = [family for family, *_ in CATALOGUE]
    assert len(CATALOGUE) == 61 and len({name for _, name, *_ in CATALOGUE}) == 61
    assert (families.count("wrong"), families.count("weak"), families.count("well")) == (7, 14, 40)


def test_each_catalogued_case_is_where_it_says():
    for family, name, command, code, words, where in CATALOGUE:
        if where.startswith("CASES:"):
            case = CASES[where.removeprefix("CASES:")]
            assert case[2] == code, name
            # The first words hold the start of a text the case's run checks (after the
            # command's and the file's prefixes, which vary with the folder).
            assert any(text[:12] in words for text in case[3]), (name, words, case[3])
        elif where != "battery":
            file, test = where.split("::")
            assert f"def {test}(" in (REPO / file).read_text(), where


def test_the_readme_exit_code_table_is_the_catalogue_s():
    table = _readme_exit_codes()
    assert sorted(table) == [0, 1, 2, 3, 4, 5]
    from cavein.coupling import cli

    assert (cli.EXIT_USER, cli.EXIT_STOPPED, cli.EXIT_DISK_FULL, cli.EXIT_INTERRUPTED) == (2, 3, 4, 5)
    codes = {code for *_, code, _, where in CATALOGUE if where != "battery"} | {3}  # 3: the sweep test below
    # Every code but 1 (a bug: no case may end in a traceback) is met by a tested case, and
    # no case ends in a code the table does not explain.
    assert codes == set(table) - {1}
    assert all(code in table or code == 9 for *_, code, _, _ in CATALOGUE)  # 9: mpiexec's SIGKILL of a rank
    assert "interrupt" in table[5].lower() or "SIGTERM" in table[5]
    assert "disk is full" in table[4]
