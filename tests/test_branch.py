"""Kept checkpoints (``coupling.keep_checkpoints_every``): the runs that one-change checks
start from keep the checkpoints at those intervals, each with its coupling state."""
from __future__ import annotations

import dataclasses
import json
import pathlib

import numpy as np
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


# ``cavein branch``: a one-change check from a kept checkpoint of a run.

def _tiny_file(path: pathlib.Path, damping: float = 0.2, centre_deg: int = 285) -> pathlib.Path:
    text = (EXAMPLES / "tiny.toml").read_text()
    for old, new in (("checkpoint_every = 5", "checkpoint_every = 5\nkeep_checkpoints_every = 5"),
                     ("damping = 0.2", f"damping = {damping}"), ("centre_deg = 285", f"centre_deg = {centre_deg}")):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def parent(tmp_path_factory, bed_cache):
    from cavein.coupling.cli import main

    folder = tmp_path_factory.mktemp("parent")
    config = _tiny_file(folder / "tiny.toml")
    assert main(["run", str(config), "--out", str(folder / "run"), "--cache", str(bed_cache), "--quiet"]) == 0
    return folder / "run", config


def test_a_branch_goes_on_from_the_kept_checkpoint_with_its_one_change(parent, bed_cache, tmp_path, capsys):
    from cavein.coupling.cli import main
    from cavein.coupling.output.series import read_time_series
    from cavein.coupling.study.branch import read_branch

    run, config = parent
    same, damped = tmp_path / "same", tmp_path / "damped"
    assert main(["branch", str(run), str(config), "--at", "0.07", "--out", str(same), "--cache", str(bed_cache),
                 "--quiet"]) == 0
    more = _tiny_file(tmp_path / "damped.toml", damping=0.6)
    assert main(["branch", str(run), str(more), "--at", "0.07", "--out", str(damped), "--cache", str(bed_cache),
                 "--quiet"]) == 0
    assert read_branch(same).interval == 5 and read_branch(same).changes == ()
    assert read_branch(damped).changes == ("strata.contacts.damping: 0.2 -> 0.6",)
    rows = {name: read_time_series(folder / "series.h5") for name, folder in
            (("parent", run), ("same", same), ("damped", damped))}
    assert all(series.rows == rows["parent"].rows for series in rows.values())
    # Up to the checkpoint (the first row is t = 0, then intervals 1-5) all three are the parent's rows.
    for name in ("same", "damped"):
        assert np.array_equal(rows[name]["layer_settlement_m"][:6], rows["parent"]["layer_settlement_m"][:6])
    # From it the damped disks move less: the branch ran with its change.
    moved = {name: np.abs(rows[name]["layer_settlement_m"][-1] - rows[name]["layer_settlement_m"][5]).sum()
             for name in ("same", "damped")}
    assert moved["damped"] < moved["same"], moved
    assert (damped / "summary.json").is_file() and list((damped / "snapshots").glob("snapshot_*.h5"))
    # A branch continues with 'cavein branch --resume', never with 'cavein run --resume'.
    capsys.readouterr()
    assert main(["run", str(more), "--out", str(damped), "--cache", str(bed_cache), "--resume", "--quiet"]) == 2
    assert "is a branch of" in capsys.readouterr().err


def test_a_branch_refuses_what_it_cannot_change_before_any_work(parent, bed_cache, tmp_path, capsys):
    import re

    from cavein.coupling.cli import main

    run, config = parent
    moved = _tiny_file(tmp_path / "moved.toml", centre_deg=255)
    for argv, message in (
            ([str(run), str(moved), "--at", "0.05"], r"cannot change.*strata.opening.centre_deg: 285.0 -> 255.0"),
            ([str(run), str(config), "--at", "0.02"], r"before the first kept checkpoint.*kept: 0.05, 0.1 s"),
            ([str(run), str(config), "--at", "0.05", "--cache", str(tmp_path)], r"is not in .*give --cache")):
        capsys.readouterr()
        assert main(["branch", *argv, "--out", str(tmp_path / "b"), "--quiet",
                     *([] if "--cache" in argv else ["--cache", str(bed_cache)])]) == 2
        assert re.search(message, capsys.readouterr().err), message
        assert not (tmp_path / "b").exists()


def test_a_member_of_a_sweep_branches_from_its_summary_config(parent, tmp_path):
    # Sweep and ensemble members have no run.json: the config is their summary.json's.
    import shutil

    from cavein.coupling.study.branch import plan_branch

    run, config = parent
    member = tmp_path / "seed-1"
    shutil.copytree(run, member, ignore=shutil.ignore_patterns("run.json", "beds"))
    branch = plan_branch(member, load_run_config(_tiny_file(tmp_path / "more.toml", damping=0.5)), 0.07)
    assert branch.interval == 5 and branch.changes == ("strata.contacts.damping: 0.2 -> 0.5",)
    (member / "summary.json").unlink()
    with pytest.raises(ValueError, match="neither run.json nor summary.json"):
        plan_branch(member, load_run_config(config), 0.07)


def test_the_parents_bed_is_found_in_its_own_cache_or_the_sweeps(parent, bed_cache, tmp_path):
    import shutil

    from cavein.coupling.study.branch import parent_bed_folder, parent_config

    run, _ = parent
    key = f"bed-{parent_config(run).strata.bed_key()}"
    sweep = tmp_path / "sweep"
    shutil.copytree(bed_cache / key, sweep / "beds" / key)
    member = sweep / "case"
    member.mkdir()
    shutil.copy(run / "summary.json", member / "summary.json")
    assert parent_bed_folder(member, None) == sweep / "beds"
    assert parent_bed_folder(member, bed_cache) == bed_cache
    alone = tmp_path / "elsewhere" / "case"
    alone.mkdir(parents=True)
    shutil.copy(run / "summary.json", alone / "summary.json")
    with pytest.raises(ValueError, match=r"is not in .*elsewhere/case/beds or .*elsewhere/beds: give --cache"):
        parent_bed_folder(alone, None)


def test_a_resume_that_keeps_fewer_checkpoints_removes_the_others_whole(tiny, bed_cache, tmp_path):
    config = with_coupling(tiny, duration=4 * tiny.coupling.interval, checkpoint_every=1, keep_checkpoints_every=1)
    out = tmp_path / "run"
    run_leakage(config, out, cache=bed_cache, progress=False)
    assert len(list(out.glob("checkpoint.*.json"))) == 4
    run_leakage(with_coupling(config, duration=6 * tiny.coupling.interval, keep_checkpoints_every=2), out,
                cache=bed_cache, progress=False, resume=True)
    kept = sorted(int(p.name.split(".")[1]) for p in out.glob("checkpoint.*.json"))
    assert kept == [2, 4, 6]
    assert sorted(int(p.name.split(".")[1]) for p in out.glob("checkpoint.*.restart")) == [2, 4, 6]
