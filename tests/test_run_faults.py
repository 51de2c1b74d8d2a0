"""Faults during a leakage run on the tiny preset: a second run into the same folder, SIGTERM
(once: stop after the interval; twice: at once), a checkpoint that fails at each of its
files, a full disk (a real small tmpfs where one can be mounted), and SIGTERM under MPI.

The CLI's behaviour is tested on ``cavein`` subprocesses; the checkpoint faults in process,
by making one write fail (the error injected, named in each test)."""
from __future__ import annotations

import errno
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import threading
import time

import h5py
import numpy as np
import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.engines.lammps import LammpsEngine
from cavein.coupling.leakage.run import run_leakage
from cavein.coupling.leakage.signals import RunInterrupted
from cavein.coupling.output.atomic import DiskFull, atomic_path
from cavein.coupling.output.series import read_time_series
from cavein.coupling.strata.bed import build_bed

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
# The installed command: `python -m cavein.coupling.cli` from the source tree (CI runs pytest there)
# would import the uncompiled source package instead of the installed one.
CAVEIN = [str(pathlib.Path(sys.executable).parent / "cavein")]


def write_tiny(path: pathlib.Path, duration: float, checkpoint_every: int, centre_deg: int = 285) -> pathlib.Path:
    text = (EXAMPLES / "tiny.toml").read_text()
    for old, new in (("duration_s = 0.1", f"duration_s = {duration}"),
                     ("checkpoint_every = 5", f"checkpoint_every = {checkpoint_every}"),
                     ("centre_deg = 285", f"centre_deg = {centre_deg}")):
        assert old in text
        text = text.replace(old, new)
    path.write_text(text)
    return path


def strata(config, out, cache, *extra) -> list[str]:
    return [*CAVEIN, "strata", str(config), "--out", str(out), "--cache", str(cache), "--quiet", *extra]


def wait_for_rows(proc: subprocess.Popen, series: pathlib.Path, rows: int, timeout: float = 300.0) -> None:
    """Wait until the running ``proc`` has written ``rows`` rows of ``series``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        if series.is_file():
            try:
                if read_time_series(series).rows >= rows:
                    return
            except (OSError, ValueError, KeyError):
                pass  # being created this instant
        time.sleep(0.2)
    raise AssertionError(f"{series} did not reach {rows} rows in {timeout} s")


@pytest.fixture
def processes():
    """Started subprocesses, killed at the end of a test that failed before they ended."""
    started = []
    yield started
    for proc in started:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def closed_rows(out: pathlib.Path) -> int:
    """Rows of series.h5 opened with plain h5py (which refuses a file left open for write)."""
    with h5py.File(out / "series.h5", "r") as file:
        return int(file["row_count"][()])


def csv_rows(out: pathlib.Path) -> int:
    return len((out / "series.csv").read_text().splitlines()) - 1


def checkpoint_is_whole(out: pathlib.Path) -> dict:
    state = json.loads((out / "checkpoint.json").read_text())
    assert (out / state["restart"]).is_file() and (out / state["layers"]).is_file()
    return state


def sessions(out: pathlib.Path) -> list:
    return json.loads((out / "run.json").read_text())["sessions"]


def test_sigterm_stops_after_the_interval_and_resume_goes_on(bed_cache, tmp_path, processes):
    # 30 intervals: the signal must come while the leakage runs (6 were over, with the lean
    # step, before the refused second run had finished, and a SIGTERM after the leakage
    # finds no handler: it ends the process as the signal's default).
    config = write_tiny(tmp_path / "tiny.toml", duration=0.3, checkpoint_every=5)
    out = tmp_path / "run"
    first = subprocess.Popen(strata(config, out, bed_cache), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    processes.append(first)
    wait_for_rows(first, out / "series.h5", 2)

    # A second run into the folder in use is refused, naming the folder and the holder.
    second = subprocess.run(strata(config, out, bed_cache), capture_output=True, text=True, timeout=300)
    assert second.returncode == 2, second.stderr
    assert f"run folder {out} is in use" in second.stderr and f"pid {first.pid}" in second.stderr

    first.send_signal(signal.SIGTERM)
    _, stderr = first.communicate(timeout=300)
    assert first.returncode == 5, stderr
    assert "stopped by SIGTERM" in stderr and "--resume" in stderr and "Traceback" not in stderr
    state = checkpoint_is_whole(out)
    # The checkpoint is of the last interval run, and series.h5 (closed) and series.csv hold it.
    assert 1 <= state["interval"] < 30
    assert closed_rows(out) == csv_rows(out) == state["interval"] + 1
    assert not (out / "cavein.lock").exists() and [s["exit_status"] for s in sessions(out)] == [5]

    # A resume that moves the opening is refused, naming the key.
    moved = write_tiny(tmp_path / "moved.toml", duration=0.3, checkpoint_every=5, centre_deg=75)
    refused = subprocess.run(strata(moved, out, bed_cache, "--resume"), capture_output=True, text=True, timeout=300)
    assert refused.returncode == 2 and "strata.opening.centre_deg: 285.0 -> 75.0" in refused.stderr

    done = subprocess.run(strata(config, out, bed_cache, "--resume"), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    series = read_time_series(out / "series.h5")
    assert series.rows == 31 and np.all(np.diff(series["time_s"]) > 0)
    assert [s["exit_status"] for s in sessions(out)] == [5, 0]

    # A fresh run into the finished run's folder is refused without --force.
    again = subprocess.run(strata(config, out, bed_cache), capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "finished, exit status 0" in again.stderr


def test_a_second_sigterm_stops_at_once_leaving_readable_outputs(tiny, bed_cache, tmp_path, processes):
    config = write_tiny(tmp_path / "tiny.toml", duration=0.1, checkpoint_every=1)
    out = tmp_path / "run"
    proc = subprocess.Popen(strata(config, out, bed_cache), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    processes.append(proc)
    wait_for_rows(proc, out / "series.h5", 3)
    proc.send_signal(signal.SIGTERM)
    time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 5, stderr
    assert "stopped at once" in stderr and "--resume" in stderr and "Traceback" not in stderr
    rows = closed_rows(out)
    assert rows >= 3 and csv_rows(out) == rows
    assert not (out / "cavein.lock").exists() and sessions(out)[-1]["exit_status"] == 5
    # The resume point is a whole checkpoint at or before the last row, and it resumes.
    state = checkpoint_is_whole(out)
    assert state["interval"] <= rows - 1
    resumed = run_leakage(load_run_config(config), out, cache=bed_cache, progress=False, resume=True, stop_after=1)
    assert resumed.interval == state["interval"] + 1
    series = read_time_series(out / "series.h5")
    assert series.rows == resumed.interval + 1 and np.all(np.diff(series["time_s"]) > 0)


@pytest.fixture(scope="module")
def tiny():
    return load_run_config(EXAMPLES / "tiny.toml")


@pytest.fixture(scope="module")
def checkpointed(tiny, bed_cache, tmp_path_factory):
    """A run stopped after two intervals, its checkpoint at interval 2."""
    out = tmp_path_factory.mktemp("checkpointed")
    run_leakage(tiny, out, cache=bed_cache, progress=False, stop_after=2)
    assert json.loads((out / "checkpoint.json").read_text())["interval"] == 2
    return out


def _full_after_some_bytes(path):
    # A write that stops part-way with ENOSPC, as on a full disk (injected).
    with atomic_path(path) as partial:
        partial.write_bytes(b"\0" * 100)
        raise OSError(errno.ENOSPC, "No space left on device")


def _restart_cut_short(original):
    def checkpoint(self, path):
        original(self, path)
        size = os.path.getsize(path)
        with open(path, "r+b") as stream:
            stream.truncate(size // 2)
        # What LAMMPS says when its fwrite fails (measured on a full tmpfs).
        raise Exception("ERROR: I/O error while writing restart (src/src/write_restart.cpp:375)")
    return checkpoint


@pytest.mark.parametrize("stage, failing", [
    ("restart", "checkpoint.3.restart"),
    ("layers", "checkpoint.3.layers.npz"),
    ("state", "checkpoint.json"),
])
def test_a_checkpoint_failing_at_any_file_leaves_the_previous_one_resumable(
        tiny, bed_cache, checkpointed, tmp_path, monkeypatch, stage, failing):
    out = tmp_path / "run"
    shutil.copytree(checkpointed, out)
    with monkeypatch.context() as patch:
        if stage == "restart":
            patch.setattr(LammpsEngine, "checkpoint", _restart_cut_short(LammpsEngine.checkpoint))
            # The space left when LAMMPS failed: none (else the I/O error is not called a full disk).
            patch.setattr("cavein.coupling.output.atomic.free_bytes", lambda path: 4096)
        elif stage == "layers":
            patch.setattr("cavein.coupling.leakage.run.save_layers", lambda layers, path: _full_after_some_bytes(path))
        else:
            patch.setattr("cavein.coupling.leakage.run.write_json_atomic", lambda path, payload: _full_after_some_bytes(path))
        with pytest.raises(DiskFull) as error:
            run_leakage(tiny, out, cache=bed_cache, progress=False, resume=True, stop_after=1)
    assert error.value.path == out / failing
    assert checkpoint_is_whole(out)["interval"] == 2
    assert not list(out.glob(".*partial")), list(out.glob(".*partial"))
    # The outputs hold the interval run before the failure; the resume starts from interval 2 again.
    assert closed_rows(out) == csv_rows(out) == 4
    state = run_leakage(tiny, out, cache=bed_cache, progress=False, resume=True, stop_after=1)
    assert state.interval == 3 and checkpoint_is_whole(out)["interval"] == 3
    assert read_time_series(out / "series.h5").rows == 4


def _mount_tmpfs(folder: pathlib.Path, size: str) -> bool:
    folder.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                          capture_output=True).returncode == 0


def test_a_full_disk_gives_one_message_and_a_resumable_run(bed_cache, tmp_path):
    disk = tmp_path / "small"
    # A real full file system: 2400 kB holds the first checkpoint (a 450 kB restart) and the
    # samples of two intervals (sector_samples.h5: about 400 kB an interval here) but not the
    # second checkpoint beside them. Mounting needs root; elsewhere the injected tests stand.
    if not _mount_tmpfs(disk, "2400k"):
        pytest.skip("cannot mount a small tmpfs here (not root)")
    try:
        config = write_tiny(tmp_path / "tiny.toml", duration=0.06, checkpoint_every=1)
        out = disk / "run"
        run = subprocess.run(strata(config, out, bed_cache), capture_output=True, text=True, timeout=600)
        assert run.returncode == 4, run.stderr
        lines = [line for line in run.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and "Traceback" not in run.stderr
        assert f"no space left on the device writing {out}" in lines[0] and "free space" in lines[0]
        state = checkpoint_is_whole(out)
        rows = read_time_series(out / "series.h5").rows
        assert rows >= state["interval"] + 1
        assert not (out / "cavein.lock").exists()
        # Moved to a disk with room, the run resumes from its last checkpoint.
        moved = tmp_path / "moved"
        shutil.copytree(out, moved)
    finally:
        subprocess.run(["umount", str(disk)], check=False)
    resumed = run_leakage(load_run_config(config), moved, cache=bed_cache, progress=False, resume=True,
                          stop_after=1)
    assert resumed.interval == state["interval"] + 1


def test_a_full_disk_in_the_bed_build_exits_4_with_one_line(tmp_path):
    # The bed cache on a 600 kB file system: the level bed's restart does not fit. Measured:
    # exit 4, "no space left on the device writing ..." (LAMMPS's write_restart I/O error).
    disk = tmp_path / "small"
    if not _mount_tmpfs(disk, "600k"):
        pytest.skip("cannot mount a small tmpfs here (not root)")
    try:
        config = write_tiny(tmp_path / "tiny.toml", duration=0.02, checkpoint_every=1)
        run = subprocess.run(strata(config, disk / "run", disk / "beds"), capture_output=True, text=True, timeout=600)
    finally:
        subprocess.run(["umount", str(disk)], check=False)
    assert run.returncode == 4, run.stderr
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in run.stderr
    assert lines[0].startswith("cavein strata: error: no space left on the device") and "free space" in lines[0]


@pytest.mark.mpi
def test_sigterm_under_mpi_stops_every_rank_after_the_same_interval(tiny, bed_cache, tmp_path, processes):
    # The bed built serially first (the cache is shared): building it on 2 ranks took 115 s here.
    build_bed(tiny.strata, bed_cache, None)
    mpiexec = pathlib.Path(sys.executable).parent / "mpiexec"
    config = write_tiny(tmp_path / "tiny.toml", duration=0.1, checkpoint_every=5)
    out = tmp_path / "run"
    proc = subprocess.Popen([str(mpiexec), "-n", "2", *strata(config, out, bed_cache)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    processes.append(proc)
    wait_for_rows(proc, out / "series.h5", 2)
    proc.send_signal(signal.SIGTERM)  # mpiexec forwards it to both ranks
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 5, stderr
    assert stderr.count("stopped by SIGTERM") == 1 and "mpiexec -n 2 cavein" in stderr
    state = checkpoint_is_whole(out)
    assert closed_rows(out) == csv_rows(out) == state["interval"] + 1
    assert sessions(out)[-1]["ranks"] == 2 and sessions(out)[-1]["exit_status"] == 5


def _signal_self_when(series: pathlib.Path, rows: int, signals: list) -> threading.Thread:
    """Send this process ``signals`` (distinct), back to back, once ``series`` has ``rows`` rows."""
    # The rows are counted in another process: HDF5 refuses to open a file for writing (the
    # writer opens series.h5 for each row) while the same process holds it open to read.
    probe = ("import sys; from cavein.coupling.output import read_time_series; "
             "print(read_time_series(sys.argv[1]).rows)")

    def send():
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            count = subprocess.run([sys.executable, "-c", probe, str(series)], capture_output=True, text=True)
            if count.returncode == 0 and int(count.stdout.strip() or 0) >= rows:
                break
            time.sleep(0.1)
        # Back to back: with a pause between them the run could end its interval on the first
        # (a clean stop) before the second came, as it did on a loaded host (2026-12-17). The
        # kernel merges a signal into a pending one of the same number, so back-to-back
        # signals must differ.
        assert len(set(signals)) == len(signals), "the kernel would merge repeated signals"
        for number in signals:
            os.kill(os.getpid(), number)
    thread = threading.Thread(target=send, daemon=True)
    thread.start()
    return thread


def test_from_python_one_signal_stops_with_a_checkpoint_two_raise_keyboard_interrupt(
        tiny, bed_cache, checkpointed, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(checkpointed, out)
    sender = _signal_self_when(out / "series.h5", 4, [signal.SIGTERM])
    with pytest.raises(RunInterrupted) as stop:
        run_leakage(tiny, out, cache=bed_cache, progress=False, resume=True)
    sender.join()
    assert stop.value.signal_name == "SIGTERM" and stop.value.checkpointed
    assert checkpoint_is_whole(out)["interval"] == stop.value.interval
    assert closed_rows(out) == csv_rows(out) == stop.value.interval + 1
    # Twice (SIGINT, then SIGTERM: either counts): a KeyboardInterrupt (not the end of the
    # process: a notebook's kernel lives on), the files closed on the way out, the handlers
    # as they were before the run.
    before = signal.getsignal(signal.SIGINT)
    sender = _signal_self_when(out / "series.h5", stop.value.interval + 2, [signal.SIGINT, signal.SIGTERM])
    with pytest.raises(KeyboardInterrupt):
        run_leakage(tiny, out, cache=bed_cache, progress=False, resume=True)
    sender.join()
    assert closed_rows(out) == csv_rows(out) >= stop.value.interval + 2
    assert signal.getsignal(signal.SIGINT) is before
