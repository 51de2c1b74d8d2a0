"""A bed build killed while the level bed settles, or while the bonded bed comes to rest,
continues from its last checkpoint (issue 18, 4)."""
from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.output.series import read_time_series
from cavein.coupling.strata import bed as beds

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
BUILD = """
import pathlib, sys
import cavein.coupling
from cavein.coupling.config.run import load_run_config
from cavein.coupling.strata.bed import build_bed
build_bed(load_run_config(pathlib.Path(sys.argv[1])).strata, pathlib.Path(sys.argv[2]))
"""


def kill_after_two_checkpoints(cache: pathlib.Path, config_file: pathlib.Path, command=None,
                               kill: int = signal.SIGKILL, cwd: pathlib.Path | None = None,
                               stage: str = "level") -> pathlib.Path:
    """Start a bed build in another process (``command``, default: ``build_bed`` alone, in
    ``cwd``, default ``cache``) and send it ``kill`` once the level bed has written both its checkpoint files (the tiny
    preset settles for about 0.12 s: six checkpoints), or, with ``stage="rest"``, once the
    bonded bed's rest has."""
    strata = load_run_config(config_file).strata
    level = cache / (f"level-{strata.level_key()}" if stage == "level" else f"bed-{strata.bed_key()}")
    names = beds.CHECKPOINTS if stage == "level" else beds.REST_CHECKPOINTS
    command = command or [sys.executable, "-c", BUILD, str(config_file), str(cache)]
    build = subprocess.Popen(command, cwd=cwd or cache)
    try:
        deadline = time.monotonic() + 600
        while not all((level / name).is_file() for name in names):
            assert build.poll() is None, "the build ended before its first checkpoint"
            assert time.monotonic() < deadline
            time.sleep(0.2)
        time.sleep(1.0)     # past the end of the restart file's write
    finally:
        if build.poll() is None:
            os.kill(build.pid, kill)
        build.wait()
    assert not (level / ("level.json" if stage == "level" else "bed.json")).exists()
    return level


def test_a_killed_bed_build_continues_from_its_checkpoint(tmp_path):
    config_file = EXAMPLES / "tiny.toml"
    level = kill_after_two_checkpoints(tmp_path, config_file)
    # The newest checkpoint torn, as by a kill during its write: the other one is taken.
    older, newer = sorted((level / name for name in beds.CHECKPOINTS), key=lambda p: p.stat().st_mtime)
    newer.write_bytes(newer.read_bytes()[:200])
    bed = beds.build_bed(load_run_config(config_file).strata, tmp_path)
    record = json.loads((level / "level.json").read_text())
    assert record["resumed_from"] == older.name
    assert not any((level / name).exists() for name in beds.CHECKPOINTS)
    assert bed.atoms > 0 and 0.1 < bed.porosity < 0.3


def test_resume_continues_a_run_killed_in_its_bed_build(tmp_path):
    # A scheduler's SIGTERM in the bed build ends the sitting at once (the build is LAMMPS
    # work that Python cannot interrupt); the next sitting's --resume, finding no leakage
    # checkpoint, continues the bed from its level checkpoint and runs the leakage from its start.
    config_file = EXAMPLES / "tiny.toml"
    out = tmp_path / "run"
    out.mkdir()
    cavein = [str(pathlib.Path(sys.executable).parent / "cavein"), "strata", str(config_file), "--out", str(out),
              "--quiet"]
    level = kill_after_two_checkpoints(out / "beds", config_file, command=cavein, kill=signal.SIGTERM, cwd=out)
    assert (out / "run.json").is_file() and not (out / "checkpoint.json").exists()
    refused = subprocess.run(cavein, capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2 and "--resume" in refused.stderr
    resumed = subprocess.run([*cavein, "--resume"], capture_output=True, text=True, timeout=900)
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert json.loads((level / "level.json").read_text())["resumed_from"] in beds.CHECKPOINTS
    series = read_time_series(out / "series.h5")
    config = load_run_config(config_file)
    assert series.rows == config.intervals + 1 and series["time_s"][0] == 0.0


def test_a_bed_killed_while_it_comes_to_rest_continues_from_its_checkpoint(tmp_path, bed_cache):
    # The tiny preset's rest under viscous damping runs about 0.15 s: several checkpoints. (A
    # bonded bed comes to rest within a thousand steps, too soon to be killed on the way; its
    # bonds are in the restart, as in at_rest.restart: test_bonded_contact reads them back.)
    config_file = EXAMPLES / "tiny.toml"
    strata = load_run_config(config_file).strata
    (tmp_path / "killed").mkdir()
    folder = kill_after_two_checkpoints(tmp_path / "killed", config_file, stage="rest")
    assert (folder / beds.REST_RECORD).is_file()
    resumed = beds.build_bed(strata, tmp_path / "killed")
    assert (folder / "rest.resume.log").is_file()
    assert not any((folder / name).exists() for name in (*beds.REST_CHECKPOINTS, beds.REST_RECORD))
    assert "halt condition for fix-id at_rest met" in (folder / "rest.resume.log").read_text()
    whole = beds.build_bed(strata, bed_cache)   # the uninterrupted build, shared with other tests
    # The same bed until the kill; from the checkpoint on, the resumed rest is another member
    # of the ensemble (LAMMPS rebuilds its neighbour lists), so its sector loads differ as
    # chaotic members do (on the tiny bed up to a tenth of the largest; the seed-to-seed
    # spread of such a bed is of the loads' own size, tests/data/regression). What must hold:
    # the same disks and bonds, and the walls carrying the same share of their weight.
    assert resumed.atoms == whole.atoms and resumed.bonds == whole.bonds
    assert resumed.weight == pytest.approx(whole.weight, rel=1e-9)
    assert resumed.wall_reaction[1] == pytest.approx(whole.wall_reaction[1], rel=0.01)
