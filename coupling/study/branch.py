"""``cavein branch PARENT CONFIG --at SECONDS --out DIR``: a one-change check from a moment
of a run.

A question such as "would this cave's roof hit harder with less damping?" is answered by
running the same cave twice from the same state, once as it was and once with one thing
changed. A run that keeps checkpoints (``coupling.keep_checkpoints_every``) can be branched
from any kept one: DIR starts as a copy of PARENT up to that checkpoint (its series, sampled
loads, snapshots, dumps and cell fields before it, and the checkpoint itself), and the run
goes on from there with CONFIG, then the study's post-processing runs on DIR as on any run.

CONFIG may differ from PARENT's recorded config in the keys a resume may change
(:data:`cavein.coupling.config.physics.FREE_KEYS`), the ``[ring]``, ``[moments]`` and
``[report]`` tables, and the keys of :data:`BRANCH_KEYS`: the contacts (stiffness, friction,
rolling resistance) and the leakage run's damping, which act on the disks as they stand.
The bonds (their strengths live in each bond, set when it formed), the grains, the
geometry, the opening, the flow grid and the timestep (the dumps and the sampled loads are
laid out on the parent's steps) are the state itself and cannot change.

The bed is PARENT's (its at-rest references: bed.json, the free field), looked up in the
cache PARENT ran with. ``DIR/branch.json`` records the parent, the checkpoint and the
changes; ``--resume`` continues a stopped branch.
"""
from __future__ import annotations

import json
import pathlib
import re
import shutil
from dataclasses import asdict, dataclass

from cavein.coupling.config.physics import FREE_KEYS, changed_physics, physics_keys
from cavein.coupling.config.run import RunConfig, run_config_from_toml
from cavein.coupling.leakage.run import STATE, kept_state_name, read_checkpoint
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.output.record import read_record
from cavein.coupling.strata.bed import load_bed

#: Physics keys a branch may change (a key, or a section ending in a dot).
BRANCH_KEYS = ("strata.contacts.", "coupling.damping_mode", "coupling.damping", "coupling.contact_damping")
BRANCH_JSON = "branch.json"
_KEPT = re.compile(r"checkpoint\.(\d+)\.json")


@dataclass(frozen=True)
class Branch:
    """Where a branch starts: ``parent`` run folder, its kept checkpoint at ``interval``
    (``time_s`` s of leakage), and the physics keys changed (``key: parent -> branch``)."""

    parent: str
    interval: int
    time_s: float
    changes: tuple[str, ...]


def parent_config(parent: pathlib.Path) -> RunConfig:
    """The run config of ``parent``: the one its ``run.json`` records (``cavein run``), or its
    ``summary.json``'s (a member of a sweep or ensemble, which has no run.json)."""
    parent = pathlib.Path(parent)
    record = read_record(parent)
    source = parent / "run.json"
    if record is None:
        source = parent / "summary.json"
        if not source.is_file():
            raise ValueError(f"{parent} holds neither run.json nor summary.json: not a finished run folder "
                             "cavein can branch from")
        record = json.loads(source.read_text())
    try:
        return run_config_from_toml(record["config"])
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{source}: the recorded config: {error}") from error


def kept_checkpoints(parent: pathlib.Path) -> dict[int, float]:
    """The kept checkpoints of ``parent``: interval -> leakage time (s), counted in whole
    coupling intervals as the user gives times (the steps' sum falls a rounding short)."""
    interval_s = parent_config(parent).coupling.interval
    parent, kept = pathlib.Path(parent), {}
    for path in parent.glob("checkpoint.*.json"):
        match = _KEPT.fullmatch(path.name)
        if match and (parent / f"checkpoint.{match.group(1)}.restart").is_file():
            kept[int(match.group(1))] = round(int(match.group(1)) * interval_s, 12)
    return dict(sorted(kept.items()))


def plan_branch(parent: pathlib.Path, config: RunConfig, at_s: float) -> Branch:
    """The kept checkpoint of ``parent`` at or before ``at_s``, and the changes of ``config``
    against ``parent``'s; a ValueError names what cannot be branched."""
    parent = pathlib.Path(parent)
    kept = kept_checkpoints(parent)
    if not kept:
        raise ValueError(f"{parent} keeps no checkpoints to branch from: run it with "
                         "coupling.keep_checkpoints_every (e.g. 10) and branch from that run")
    before = [i for i, t in kept.items() if t <= at_s + 1e-9]
    if not before:
        raise ValueError(f"--at {at_s:g} s is before the first kept checkpoint of {parent} "
                         f"({min(kept.values()):g} s); kept: {_times(kept)}")
    interval = before[-1]
    recorded = physics_keys(parent_config(parent))
    changes = changed_physics(recorded, config)
    fixed = [c for c in changes if not any(c.split(":")[0] == k or (k.endswith(".") and c.startswith(k))
                                           for k in BRANCH_KEYS)]
    if fixed:
        raise ValueError(f"the config changes keys a branch cannot change (they are the state "
                         f"{parent} is in): {'; '.join(fixed)}. A branch may change "
                         f"{', '.join(k + '*' if k.endswith('.') else k for k in BRANCH_KEYS)}, "
                         f"and {', '.join(FREE_KEYS)}")
    return Branch(parent=str(parent.resolve()), interval=interval, time_s=kept[interval], changes=tuple(changes))


def _times(kept: dict[int, float]) -> str:
    times = [f"{t:g}" for t in kept.values()]
    return ", ".join(times if len(times) <= 8 else [*times[:4], "...", *times[-3:]]) + " s"


def parent_bed_folder(parent: pathlib.Path, cache: pathlib.Path | None) -> pathlib.Path:
    """The cache holding ``parent``'s bed: ``cache``, or else ``parent/beds`` (a ``cavein run``)
    or the folder beside it (a sweep's or ensemble's shared ``beds``); a ValueError if the bed
    is not there (rebuilding it would take longer than most branches run)."""
    parent = pathlib.Path(parent)
    key = f"bed-{parent_config(parent).strata.bed_key()}"
    places = [pathlib.Path(cache)] if cache is not None else [parent / "beds", parent.parent / "beds"]
    for place in places:
        if load_bed(place / key) is not None:
            return place
    raise ValueError(f"the bed {parent} ran on ({key}) is not in {' or '.join(map(str, places))}: give "
                     "--cache, the bed cache the parent ran with")


def seed_branch(branch: Branch, out: pathlib.Path, steps_per_interval: int) -> None:
    """Fill ``out`` with ``branch.parent`` up to its checkpoint: the checkpoint (as
    ``checkpoint.json``), the series and sampled loads (cut there when the run resumes), and
    the snapshots, cell fields and dumps taken before it (the resumed run takes that
    interval's again)."""
    parent, out = pathlib.Path(branch.parent), pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    record = json.loads((parent / kept_state_name(branch.interval)).read_text())
    for name in (record["restart"], record.get("layers")):
        if name:
            shutil.copy2(parent / name, out / name)
    for name in ("series.h5", "sector_samples.h5"):
        if (parent / name).is_file():
            shutil.copy2(parent / name, out / name)
    for folder, pattern, limit in (("snapshots", r"snapshot_(\d+)\.h5", branch.interval),
                                   ("vtk", r"cells_(\d+)\.vti", branch.interval),
                                   ("dumps", r"atoms\.(\d+)\.dump", branch.interval * steps_per_interval)):
        source = parent / folder
        if not source.is_dir():
            continue
        (out / folder).mkdir(exist_ok=True)
        for path in source.iterdir():
            match = re.fullmatch(pattern, path.name)
            if match and int(match.group(1)) < limit:
                shutil.copy2(path, out / folder / path.name)
    if (parent / "vtk" / "cells.pvd").is_file():
        shutil.copy2(parent / "vtk" / "cells.pvd", out / "vtk" / "cells.pvd")
    write_json_atomic(out / STATE, record)
    write_json_atomic(out / BRANCH_JSON, asdict(branch))
    read_checkpoint(out)  # the copy checked against the sums the parent recorded


def read_branch(out: pathlib.Path) -> Branch | None:
    """``out/branch.json``, or None for a folder that is not a branch."""
    path = pathlib.Path(out) / BRANCH_JSON
    if not path.is_file():
        return None
    values = json.loads(path.read_text())
    return Branch(**{**values, "changes": tuple(values["changes"])})
