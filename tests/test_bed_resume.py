"""A bed build killed while the level bed settles continues from its last checkpoint (issue 18, 4)."""
from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

from coupling.config.run import load_run_config
from coupling.output.series import read_time_series
from coupling.strata import bed as beds

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
BUILD = """
import pathlib, sys
import coupling
from coupling.config.run import load_run_config
from coupling.strata.bed import build_bed
build_bed(load_run_config(pathlib.Path(sys.argv[1])).strata, pathlib.Path(sys.argv[2]))
"""


def kill_after_two_checkpoints(cache: pathlib.Path, config_file: pathlib.Path, command=None,
                               kill: int = signal.SIGKILL, cwd: pathlib.Path | None = None) -> pathlib.Path:
    """Start a bed build in another process (``command``, default: ``build_bed`` alone, in
    ``cwd``, default ``cache``) and send it ``kill`` once the level bed has written both its checkpoint files (the tiny
    preset settles for about 0.12 s: six checkpoints)."""
    level = cache / f"level-{load_run_config(config_file).strata.level_key()}"
    command = command or [sys.executable, "-c", BUILD, str(config_file), str(cache)]
    build = subprocess.Popen(command, cwd=cwd or cache)
    try:
        deadline = time.monotonic() + 600
        while not all((level / name).is_file() for name in beds.CHECKPOINTS):
            assert build.poll() is None, "the build ended before its first checkpoint"
            assert time.monotonic() < deadline
            time.sleep(0.2)
        time.sleep(1.0)     # past the end of the restart file's write
    finally:
        os.kill(build.pid, kill)
        build.wait()
    assert not (level / "level.json").exists()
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
