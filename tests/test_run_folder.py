"""The run folder without LAMMPS: its lock, the refusal of another run's folder, --force,
the physics keys --resume compares, and the record (config.toml, run.json)."""
from __future__ import annotations

import dataclasses
import errno
import hashlib
import json
import os
import pathlib
import socket
import subprocess
import sys

import pytest

from cavein.coupling.config.physics import FREE_KEYS, changed_physics, physics_keys, run_keys
from cavein.coupling.config.run import load_run_config
from cavein.coupling.lammps.plugin import plugin_path
from cavein.coupling.output.atomic import DiskFull, atomic_path, is_disk_full, write_json_atomic
from cavein.coupling.output.lock import LOCK, RunFolderBusy, RunLock
from cavein.coupling.output.rundir import RunFolder, RunFolderError

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def tiny():
    return load_run_config(EXAMPLES / "tiny.toml")


def open_folder(folder, config, **options):
    return RunFolder.open(folder, config, document={"coupling": {"duration_s": 0.1}},
                          config_file=EXAMPLES / "tiny.toml", plugin=plugin_path(), **options)


def replace(config, section, **changes):
    if section == "coupling":
        return dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, **changes))
    part = dataclasses.replace(getattr(config.strata, section), **changes)
    return dataclasses.replace(config, strata=dataclasses.replace(config.strata, **{section: part}))


# -- the lock ------------------------------------------------------------------------------------

def test_a_held_lock_refuses_a_second_holder_naming_folder_and_holder(tmp_path):
    with RunLock(tmp_path):
        with pytest.raises(RunFolderBusy) as refused:
            RunLock(tmp_path).acquire()
    message = str(refused.value)
    assert str(tmp_path) in message and f"pid {os.getpid()}" in message and socket.gethostname() in message
    # Released on exit: the folder can be taken again.
    assert not (tmp_path / LOCK).exists()
    RunLock(tmp_path).acquire().release()


def test_a_stale_lock_of_a_dead_process_on_this_host_is_taken_over(tmp_path, capsys):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    (tmp_path / LOCK).write_text(json.dumps({"pid": int(dead.stdout), "host": socket.gethostname(),
                                             "started": "earlier", "command": ["cavein"]}))
    lock = RunLock(tmp_path).acquire()
    assert json.loads((tmp_path / LOCK).read_text())["pid"] == os.getpid()
    assert "is gone" in capsys.readouterr().err
    lock.release()


def test_a_lock_from_another_host_is_not_guessed_at(tmp_path):
    (tmp_path / LOCK).write_text(json.dumps({"pid": 1, "host": "elsewhere.example", "started": "earlier"}))
    with pytest.raises(RunFolderBusy, match="elsewhere.example") as refused:
        RunLock(tmp_path).acquire()
    assert f"delete {tmp_path / LOCK}" in str(refused.value)


def test_a_live_pid_started_after_the_lock_is_a_reused_pid(tmp_path):
    # Our own pid, but a lock "taken" an hour before this process started: stale.
    (tmp_path / LOCK).write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                             "started": "long ago", "started_epoch_s": 1.0}))
    RunLock(tmp_path).acquire().release()


# -- physics keys ---------------------------------------------------------------------------------

def test_changed_physics_names_each_key_in_its_unit(tiny):
    moved = replace(replace(tiny, "opening", centre_deg=75.0), "contacts", friction=0.5)
    assert changed_physics(physics_keys(tiny), moved) == [
        "strata.opening.centre_deg: 285.0 -> 75.0", "strata.contacts.friction: 0.8 -> 0.5"]
    cell = replace(tiny, "coupling", cell=0.02)
    assert changed_physics(physics_keys(tiny), cell) == ["coupling.cell_mm: 10.0 -> 20.0"]


def test_length_and_cadence_may_change_on_a_resume(tiny):
    free = replace(tiny, "coupling", duration=0.5, snapshot_every=1, checkpoint_every=2, max_speed=5.0)
    assert changed_physics(physics_keys(tiny), free) == []
    assert set(run_keys(tiny)) - set(physics_keys(tiny)) == set(FREE_KEYS)


def test_a_key_the_record_lacks_counts_only_off_its_default(tiny):
    recorded = physics_keys(tiny)
    del recorded["strata.contacts.rolling_friction"]
    assert changed_physics(recorded, tiny) == []
    rolling = replace(tiny, "contacts", rolling_friction=0.1)
    assert changed_physics(recorded, rolling) == [
        "strata.contacts.rolling_friction: not recorded (default 0.0) -> 0.1"]


# -- the folder -----------------------------------------------------------------------------------

def test_the_record_describes_the_run(tiny, tmp_path):
    folder = open_folder(tmp_path / "run", tiny)
    assert (tmp_path / "run" / "config.toml").read_bytes() == (EXAMPLES / "tiny.toml").read_bytes()
    record = json.loads((tmp_path / "run" / "run.json").read_text())
    session = record["sessions"][0]
    assert session["ranks"] == 1 and session["pid"] == os.getpid() and session["exit_status"] is None
    for name in ("python", "cavein", "lammps", "numpy", "scipy", "mpi_library"):
        assert session["versions"][name] and "not installed" not in session["versions"][name], name
    assert session["plugin"]["sha256"] == hashlib.sha256(plugin_path().read_bytes()).hexdigest()
    assert session["git"] is None or len(session["git"]["commit"]) == 40
    assert record["resolved"]["strata.domain.width_mm"] == 160.0
    assert record["config_file"] == str((EXAMPLES / "tiny.toml").resolve())
    folder.close(3)
    session = json.loads((tmp_path / "run" / "run.json").read_text())["sessions"][0]
    assert session["exit_status"] == 3 and session["ended"] >= session["started"]
    assert not (tmp_path / "run" / LOCK).exists()


def test_a_folder_holding_a_run_is_refused_then_forced(tiny, tmp_path):
    out = tmp_path / "run"
    open_folder(out, tiny).close(0)
    for name in ("series.h5", "checkpoint.7.restart", "snapshots/snapshot_000000.h5", "beds/abc/bed.restart",
                 "notes.txt"):
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_text("x")
    # The snapshot as a run writes it: on the run's list (issue 30: only listed files go).
    (out / "cavein-files.txt").write_text("snapshots/snapshot_000000.h5\n")
    with pytest.raises(RunFolderError, match="finished, exit status 0") as refused:
        open_folder(out, tiny)
    assert str(out) in str(refused.value) and "--resume" in str(refused.value) and "--force" in str(refused.value)
    assert not (out / LOCK).exists()
    open_folder(out, tiny, force=True).close(0)
    # The run's outputs went; the bed cache and a file cavein did not write stayed.
    assert not (out / "series.h5").exists() and not (out / "snapshots").exists()
    assert not (out / "checkpoint.7.restart").exists()
    assert (out / "beds" / "abc" / "bed.restart").exists() and (out / "notes.txt").exists()
    assert len(json.loads((out / "run.json").read_text())["sessions"]) == 1


def test_resume_refuses_changed_physics_and_takes_a_longer_run(tiny, tmp_path):
    out = tmp_path / "run"
    open_folder(out, tiny).close(5)
    with pytest.raises(RunFolderError, match=r"strata\.opening\.centre_deg: 285\.0 -> 75\.0"):
        open_folder(out, replace(tiny, "opening", centre_deg=75.0), resume=True)
    longer = replace(tiny, "coupling", duration=0.3)
    open_folder(out, longer, resume=True).close(0)
    record = json.loads((out / "run.json").read_text())
    assert [s["resume"] for s in record["sessions"]] == [False, True]
    assert [s["exit_status"] for s in record["sessions"]] == [5, 0]
    assert record["resolved"]["coupling.duration_s"] == pytest.approx(0.3)


@pytest.mark.parametrize("setup, options, match", [
    (lambda out: out.write_text("x"), {}, "is a file, not a folder"),
    (lambda out: None, {"resume": True}, "holds no run to resume"),
    (lambda out: None, {"resume": True, "force": True}, "exclude each other"),
])
def test_unusable_folders_are_refused_before_any_work(tiny, tmp_path, setup, options, match):
    out = tmp_path / "run"
    setup(out)
    with pytest.raises(RunFolderError, match=match):
        open_folder(out, tiny, **options)


def test_a_damaged_run_json_is_named(tiny, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "run.json").write_text("{ half")
    with pytest.raises(ValueError, match=r"run\.json is not valid JSON"):
        open_folder(out, tiny, resume=True)


# -- disk full through the atomic writer -----------------------------------------------------------

def test_disk_full_in_an_atomic_write_names_the_file_and_leaves_the_old_one(tmp_path, monkeypatch):
    # Injected: a write that fails with ENOSPC after some bytes (no small file system needed).
    target = tmp_path / "checkpoint.json"
    write_json_atomic(target, {"interval": 5})

    def full(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    with pytest.raises(DiskFull) as error:
        write_json_atomic(target, {"interval": 10})
    assert error.value.path == target and "free space on that file system" in str(error.value)
    assert is_disk_full(error.value)
    monkeypatch.undo()
    assert json.loads(target.read_text()) == {"interval": 5}
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.json"]


def test_an_error_other_than_disk_full_passes_unchanged(tmp_path):
    with pytest.raises(KeyError):
        with atomic_path(tmp_path / "x.json"):
            raise KeyError("not a write error")
    assert list(tmp_path.iterdir()) == []
