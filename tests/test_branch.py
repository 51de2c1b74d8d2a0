"""Kept checkpoints (``coupling.keep_checkpoints_every``): the runs that one-change checks
start from keep the checkpoints at those intervals, each with its coupling state."""
from __future__ import annotations

import dataclasses
import json
import pathlib

import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.leakage.run import read_checkpoint, run_leakage

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def with_coupling(config, **changes):
    return dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, **changes))


@pytest.fixture(scope="module")
def tiny():
    return load_run_config(EXAMPLES / "tiny.toml")


def test_keep_checkpoints_every_must_be_a_multiple_of_checkpoint_every(tiny):
    with pytest.raises(ValueError, match=r"coupling.keep_checkpoints_every.*multiple of coupling.checkpoint_every = 2"):
        with_coupling(tiny, checkpoint_every=2, keep_checkpoints_every=3)


def test_kept_checkpoints_stay_with_their_state_and_the_others_go(tiny, bed_cache, tmp_path):
    config = with_coupling(tiny, duration=7 * tiny.coupling.interval, checkpoint_every=1, keep_checkpoints_every=3)
    out = tmp_path / "run"
    state = run_leakage(config, out, cache=bed_cache, progress=False)
    assert state.interval == 7
    restarts = sorted(int(p.name.split(".")[1]) for p in out.glob("checkpoint.*.restart"))
    assert restarts == [3, 6, 7]
    assert sorted(p.name for p in out.glob("checkpoint.*.json")) == ["checkpoint.3.json", "checkpoint.6.json"]
    kept = json.loads((out / "checkpoint.3.json").read_text())
    assert kept["interval"] == 3 and kept["restart"] == "checkpoint.3.restart"
    assert (out / kept["layers"]).is_file()
    assert read_checkpoint(out)["interval"] == 7
    # Without the key only the last checkpoint stays.
    plain = tmp_path / "plain"
    run_leakage(with_coupling(config, keep_checkpoints_every=None), plain, cache=bed_cache, progress=False)
    assert [p.name for p in plain.glob("checkpoint.*.restart")] == ["checkpoint.7.restart"]
    assert not list(plain.glob("checkpoint.*.json"))
