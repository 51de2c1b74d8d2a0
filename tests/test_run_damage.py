"""Damaged run files and signals outside the coupling loop, on one finished tiny run (issue 30).

One ``cavein run`` of the tiny preset (0.05 s, no animation) is shared by the session; each
test copies it and damages the copy as a user, a full disk or an interrupted copy would:

* a ``series.h5`` or ``sector_samples.h5`` cut short is refused within seconds by every
  reader (report, repair, ``--resume``, :func:`cavein.open_run`), naming the file;
* a cut tail is never read as data: repair keeps the rows that match their checksums;
* ``--force`` deletes only the files the run's list names, in its sub-folders too;
* a restart changed in place, cut, or replaced by random bytes is refused by ``--resume``;
* ``--resume`` with a shorter duration is refused;
* SIGINT in the bed build, SIGTERM in the report, SIGTERM to ``mpiexec`` in the bed build
  stop at once with exit 5 (the Slurm script's requeue code), the lock released and
  ``run.json`` recording 5.
"""
from __future__ import annotations

import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import cavein
from cavein.coupling.output.damaged import DamagedFile
from cavein.coupling.output.rundir import clear_outputs
from cavein.coupling.output.series import read_time_series

REPO = pathlib.Path(__file__).resolve().parents[1]
CAVEIN = str(pathlib.Path(sys.executable).parent / "cavein")
TINY = (REPO / "examples" / "tiny.toml").read_text()
# Within seconds: the hang was for ever (one resume waited over 10 minutes).
SECONDS = 120


def tiny_text(duration: float = 0.05) -> str:
    return TINY.replace("duration_s = 0.1", f"duration_s = {duration}") + "\n[report]\nanimation = false\n"


@pytest.fixture(scope="session")
def finished(bed_cache, tmp_path_factory) -> tuple[pathlib.Path, pathlib.Path]:
    """``(config, run folder)`` of one finished tiny run with its report."""
    folder = tmp_path_factory.mktemp("finished")
    config = folder / "tiny.toml"
    config.write_text(tiny_text())
    out = folder / "ref"
    done = subprocess.run([CAVEIN, "run", str(config), "--out", str(out), "--cache", str(bed_cache), "--quiet"],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    return config, out


def copy_of(finished, tmp_path: pathlib.Path) -> pathlib.Path:
    out = tmp_path / "run"
    shutil.copytree(finished[1], out, symlinks=True)
    return out


def cavein_cli(*argv, timeout: float = SECONDS) -> subprocess.CompletedProcess:
    return subprocess.run([CAVEIN, *map(str, argv)], capture_output=True, text=True, timeout=timeout)


def cut(path: pathlib.Path, size: int) -> None:
    os.truncate(path, size)


def test_a_series_cut_in_half_is_refused_by_every_reader_naming_it(finished, bed_cache, tmp_path):
    out = copy_of(finished, tmp_path)
    series = out / "series.h5"
    cut(series, series.stat().st_size // 2)
    for argv in (["report", out], ["repair", out],
                 ["strata", finished[0], "--out", out, "--cache", bed_cache, "--resume", "--quiet"]):
        done = cavein_cli(*argv)
        assert done.returncode == 2, (argv, done.stderr)
        assert f"{series} is damaged: it is cut short" in done.stderr and "Traceback" not in done.stderr, done.stderr
    with pytest.raises(DamagedFile, match="series.h5 is damaged: it is cut short"):
        cavein.open_run(out)


def test_sector_samples_cut_in_half_is_refused_by_resume(finished, bed_cache, tmp_path):
    out = copy_of(finished, tmp_path)
    samples = out / "sector_samples.h5"
    cut(samples, samples.stat().st_size // 2)
    done = cavein_cli("strata", finished[0], "--out", out, "--cache", bed_cache, "--resume", "--quiet")
    assert done.returncode == 2 and f"{samples} is damaged: it is cut short" in done.stderr, done.stderr


def test_a_cut_tail_is_never_read_as_data_repair_keeps_the_whole_rows(finished, tmp_path):
    out = copy_of(finished, tmp_path)
    before = read_time_series(out / "series.h5")
    cut(out / "series.h5", (out / "series.h5").stat().st_size - 4096)
    done = cavein_cli("repair", out)
    if done.returncode == 2:
        # The cut took HDF5's own records: nothing is recovered, and nothing is made up.
        assert "series.h5 is damaged" in done.stderr, done.stderr
        return
    assert done.returncode == 0, done.stderr
    after = read_time_series(out / "series.h5")
    assert after.rows <= before.rows
    for name in before.keys():
        np.testing.assert_array_equal(after[name], before[name][:after.rows])


def test_force_deletes_only_what_the_run_wrote_in_its_subfolders(finished, tmp_path):
    out = copy_of(finished, tmp_path)
    mine = [out / name / "mine.txt" for name in ("figures", "ring", "snapshots", "dumps", "vtk")] + [out / "notes.md"]
    for path in mine:
        path.write_text("the user's")
    listed = (out / "cavein-files.txt").read_text().split()
    assert "figures/fig12_sector_loads.png" in listed and "ring/ring.json" in listed
    assert any(name.startswith("dumps/atoms.") for name in listed)
    clear_outputs(out)
    assert all(path.read_text() == "the user's" for path in mine)
    left = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert left == sorted(p.relative_to(out).as_posix() for p in mine), left


def _restart(out: pathlib.Path) -> pathlib.Path:
    return out / json.loads((out / "checkpoint.json").read_text())["restart"]


@pytest.mark.parametrize("damage", ["moved", "cut", "random"])
def test_a_restart_changed_after_its_checkpoint_is_refused_by_resume(finished, bed_cache, tmp_path, damage):
    out = copy_of(finished, tmp_path)
    restart = _restart(out)
    data = bytearray(restart.read_bytes())
    if damage == "moved":
        # 20 doubles in the middle changed in place (positions moved): the length is the same.
        middle = len(data) // 2
        data[middle:middle + 160] = np.frombuffer(bytes(data[middle:middle + 160]), np.float64).__add__(5e-4).tobytes()
        restart.write_bytes(bytes(data))
        expect = f"{restart} is damaged: its sha256 differs"
    elif damage == "cut":
        restart.write_bytes(bytes(data[:len(data) // 2]))
        expect = f"{restart} is damaged: its sha256 differs"
    else:
        # Random bytes, with a checkpoint.json of an older cavein (no checksums).
        restart.write_bytes(np.random.default_rng(3).bytes(len(data)))
        state = json.loads((out / "checkpoint.json").read_text())
        state.pop("sha256")
        (out / "checkpoint.json").write_text(json.dumps(state))
        expect = f"{restart} is damaged: it is not a LAMMPS restart file"
    done = cavein_cli("strata", finished[0], "--out", out, "--cache", bed_cache, "--resume", "--quiet")
    assert done.returncode == 2 and expect in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_resume_with_a_shorter_duration_is_refused(finished, bed_cache, tmp_path):
    out = copy_of(finished, tmp_path)
    shorter = tmp_path / "short.toml"
    shorter.write_text(tiny_text(0.03))
    done = cavein_cli("run", shorter, "--out", out, "--cache", bed_cache, "--resume", "--quiet")
    assert done.returncode == 2, done.stderr
    assert "--resume: coupling.duration_s = 0.03 s is shorter than the 5 intervals" in done.stderr
    assert json.loads((out / "summary.json").read_text()) == json.loads((finished[1] / "summary.json").read_text())


def _wait_for(path: pathlib.Path, proc: subprocess.Popen, timeout: float = 300) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"{path} did not appear"
        time.sleep(0.05)


def _requeue_codes() -> set[int]:
    """The exit codes examples/cluster/paper.slurm requeues on."""
    script = (REPO / "examples" / "cluster" / "paper.slurm").read_text()
    return {int(code) for code in re.findall(r'"\$status" -eq (\d+)', script)}


# The MPI library's own mpiexec (the one beside the installed cavein), as tests/test_run_faults.py.
MPIEXEC = str(pathlib.Path(sys.executable).parent / "mpiexec")


@pytest.mark.parametrize("launcher", [[], [MPIEXEC, "-n", "2"]], ids=["serial SIGINT", "mpiexec SIGTERM"])
def test_a_signal_in_the_bed_build_stops_at_once_with_the_interrupt_code(launcher, tmp_path):
    config = tmp_path / "tiny.toml"
    config.write_text(tiny_text())
    out = tmp_path / "run"
    # A cache of its own: the bed is built, not found.
    proc = subprocess.Popen([*launcher, CAVEIN, "strata", str(config), "--out", str(out), "--cache",
                             str(tmp_path / "beds"), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        _wait_for(out / "run.json", proc)
        time.sleep(1.0)  # inside LAMMPS's first bed stage
        proc.send_signal(signal.SIGTERM if launcher else signal.SIGINT)
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 5 and proc.returncode in _requeue_codes(), stderr
    assert "outside the coupling loop" in stderr and "--resume" in stderr and "Traceback" not in stderr, stderr
    assert not (out / "cavein.lock").exists()
    assert [s["exit_status"] for s in json.loads((out / "run.json").read_text())["sessions"]] == [5]


def test_sigterm_in_the_report_stops_at_once_and_releases_the_lock(finished, tmp_path):
    out = copy_of(finished, tmp_path)
    proc = subprocess.Popen([CAVEIN, "report", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(out / "cavein.lock", proc, timeout=60)
        time.sleep(0.5)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 5, stderr
    assert "cavein report: stopped by SIGTERM" in stderr and "Traceback" not in stderr, stderr
    assert not (out / "cavein.lock").exists()
