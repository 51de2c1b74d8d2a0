"""The leakage deck's ``fix balance`` (``[coupling] balance_threshold``) once a cave has
emptied part of the box: on 2 ranks the subdomains shift until each holds about as many
disks, no disk moves for it, and the run goes on; off, the imbalance stays
(``tests/mpi_balance_check.py``)."""
from __future__ import annotations

import json
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.strata.bed import build_bed

HERE = pathlib.Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def tiny_beds(bed_cache):
    """The session's bed cache with the tiny bed built here, on one rank, as the other tests'
    (a bed built on 2 ranks is another member of the ensemble)."""
    build_bed(load_run_config(HERE.parent / "examples" / "tiny.toml").strata, bed_cache)
    return bed_cache


def balance_check(workdir: pathlib.Path, beds: pathlib.Path, ranks: int, mode: str) -> dict:
    mpiexec = shutil.which("mpiexec", path=str(pathlib.Path(sys.executable).parent))
    assert mpiexec, "mpiexec from the mpich wheel is missing"
    out = workdir / f"balance-{ranks}-{mode}.json"
    run = subprocess.run([mpiexec, "-n", str(ranks), sys.executable, str(HERE / "mpi_balance_check.py"),
                          str(workdir), str(out), mode, str(beds)], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr
    return json.loads(out.read_text())


@pytest.mark.mpi
def test_fix_balance_evens_the_ranks_after_a_cave_and_moves_no_disk(tmp_path, tiny_beds):
    on = balance_check(tmp_path, tiny_beds, 2, "fix")
    off = balance_check(tmp_path, tiny_beds, 2, "off")
    shifted = balance_check(tmp_path, tiny_beds, 2, "command")
    # The cave (a quarter of the box) leaves the left rank about a third lighter.
    assert on["before"]["imbalance"] > 1.2
    assert off["before"]["imbalance"] == on["before"]["imbalance"] == shifted["before"]["imbalance"]
    assert off["set_up"]["imbalance"] == off["before"]["imbalance"]
    # Shifting the subdomain boundaries (LAMMPS's balancer with the deck's parameters) moves
    # no disk: the same loads, drag and porosity as without it.
    assert shifted["set_up"]["imbalance"] <= 1.05 + 1e-9
    for key in ("disks", "wall_contacts"):
        assert shifted["set_up"][key] == off["set_up"][key] == off["before"][key]
    for key in ("wall_force", "drag", "solid_fraction"):
        np.testing.assert_allclose(shifted["set_up"][key], off["set_up"][key], rtol=1e-9, atol=1e-12)
    # One interval on, at whose last step the deck's fix balance acts: the disks fall into
    # the cave, none is lost, and the ranks are even again; without it they stay uneven.
    for run in (on, shifted):
        assert run["after"]["disks"] == run["before"]["disks"]
        assert run["after"]["imbalance"] <= 1.1
        assert np.isfinite(run["after"]["max_speed"]) and run["after"]["max_speed"] < 5.0
    assert off["after"]["imbalance"] > 1.2


def test_one_rank_has_no_imbalance(tmp_path, tiny_beds):
    result = balance_check(tmp_path, tiny_beds, 1, "fix")
    assert result["before"]["imbalance"] == result["after"]["imbalance"] == 1.0
