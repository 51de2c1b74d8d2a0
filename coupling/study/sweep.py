"""``cavein sweep SWEEP.toml --out DIR``: a parameter study, one ``cavein run`` per case.

A sweep file names a base study config and the cases, each a set of overrides of the base's
TOML keys written as dotted paths (the keys and units of the study config)::

    base = "quick.toml"                       # relative to the sweep file

    [[case]]
    name = "soil_A"
    set = { "coupling.soil" = "A", "strata.bonds.tensile_strength_N" = 4.0 }

    [[case]]
    name = "bonds_as_stresses"                # a key of the base left out, back to its default
    unset = ["strata.bonds.tensile_strength_N", "strata.bonds.shear_strength_N"]
    set = { "strata.bonds.tensile_strength_Pa" = 36.0, "strata.bonds.shear_strength_Pa" = 36.0 }

Every case's config is built and checked before the first case runs, so a typo in the last
case fails at once. Cases run one after another into ``DIR/<name>/`` and share one bed cache
(``DIR/beds``): cases that differ only in the water, the opening or the bonds reuse the
consolidated packing. ``DIR/sweep.json`` holds each finished case's headline numbers
(``cases``) and each failed case's reason (``failed``); ``DIR/sweep.png|svg`` compares the
finished ones. Running the sweep again skips the cases that finished with the same
overrides; a case that was stopped (a signal, a full disk, a sitting's end) continues from
its last checkpoint when its overrides are the ones it started with (``DIR/<name>/case.json``),
and starts afresh otherwise; ``--case NAME`` runs only the cases named.

Examples
--------
>>> overridden({"coupling": {"soil": "B"}}, {"coupling.soil": "A", "strata.tunnel.crown_depth_mm": 300})
{'coupling': {'soil': 'A'}, 'strata': {'tunnel': {'crown_depth_mm': 300}}}
"""
from __future__ import annotations

import copy
import json
import pathlib
import re
import sys
from dataclasses import dataclass

from cavein.coupling.config.study import StudyConfig, study_config_from_toml
from cavein.coupling.leakage.run import RunStopped
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.output.rundir import clear_outputs
from cavein.coupling.report.sweep_figure import comparison_figure
from cavein.coupling.study.run import run_study
from cavein.structural.tomlio import read_toml_file

_NAME = re.compile(r"[A-Za-z0-9_.-]+\Z")


@dataclass(frozen=True)
class SweepCase:
    name: str
    overrides: dict
    config: StudyConfig
    unset: tuple[str, ...] = ()


@dataclass(frozen=True)
class Sweep:
    source: pathlib.Path
    cases: tuple[SweepCase, ...]


def overridden(document: dict, overrides: dict, unset: tuple[str, ...] = ()) -> dict:
    """A copy of ``document`` with the dotted keys of ``unset`` left out (back to their
    defaults) and those of ``overrides`` set."""
    result = copy.deepcopy(document)
    for dotted in unset:
        *path, key = dotted.split(".")
        table = result
        for part in path:
            table = table.get(part, {}) if isinstance(table, dict) else {}
        if not isinstance(table, dict) or key not in table:
            raise ValueError(f"unset {dotted!r}: the base config does not set it")
        del table[key]
    for dotted, value in overrides.items():
        *path, key = dotted.split(".")
        table = result
        for part in path:
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                raise ValueError(f"override {dotted!r}: {part!r} is a value, not a table")
        table[key] = value
    return result


def load_sweep(path: pathlib.Path) -> Sweep:
    """Read a sweep file and check every case's config; errors name the case and the key."""
    path = pathlib.Path(path)
    document = read_toml_file(path, "sweep file")
    unknown = set(document) - {"base", "case"}
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)}; a sweep file has 'base' and [[case]] tables")
    if not isinstance(document.get("base"), str):
        raise ValueError(f"{path}: 'base' must name the base study config (a path)")
    base = pathlib.Path(document["base"])
    base = base if base.is_absolute() else path.parent / base
    base_document = read_toml_file(base, f"{path}: base config")
    cases, names = [], set()
    for k, case in enumerate(document.get("case", [])):
        name, overrides, unset = case.get("name"), case.get("set", {}), case.get("unset", [])
        if not isinstance(name, str) or not _NAME.match(name) or name in names or name == "beds":
            raise ValueError(f"{path}: case {k + 1}: name must be a unique folder name (letters, digits, _ . -), "
                             f"got {name!r}")
        extra = set(case) - {"name", "set", "unset"}
        if extra or not isinstance(overrides, dict) or not (
                isinstance(unset, list) and all(isinstance(key, str) for key in unset)):
            raise ValueError(f"{path}: case {name!r}: a case has 'name', a 'set' table of dotted keys and "
                             "optionally 'unset', a list of dotted keys")
        names.add(name)
        try:
            config = study_config_from_toml(overridden(base_document, overrides, tuple(unset)), base=base.parent)
        except (ValueError, FileNotFoundError) as error:
            raise ValueError(f"{path}: case {name!r}: {error}") from None
        cases.append(SweepCase(name, dict(overrides), config, tuple(unset)))
    if not cases:
        raise ValueError(f"{path}: no [[case]] tables")
    return Sweep(path, tuple(cases))


def case_row(case: SweepCase, result) -> dict:
    """The headline numbers of one finished case."""
    summary = json.loads(result.summary.read_text())
    moments = summary["key_moments"]
    convergence = [m["convergence_prototype_mm"] for m in moments if "convergence_prototype_mm" in m]
    ring = summary["ring"] or {}
    return {"name": case.name, "set": case.overrides, "unset": list(case.unset), "folder": case.name,
            "inrush_final_kg_per_m": summary["inrush"]["final_mass_kg_per_m"],
            "impacts_kpa": summary["impacts_kpa"],
            "moments_found": len(moments),
            "largest_convergence_prototype_mm": max(convergence) if convergence else None,
            "collapse_moment": ring.get("collapse_moment"),
            "hinges": [h["angle_deg"] for h in ring.get("hinges_in_order", [])]}


def _previous(out: pathlib.Path) -> tuple[dict, dict]:
    """The finished and the failed cases of ``out/sweep.json``, by name."""
    path = out / "sweep.json"
    if not path.is_file():
        return {}, {}
    try:
        record = json.loads(path.read_text())
        return tuple({row["name"]: row for row in record.get(part, [])} for part in ("cases", "failed"))
    except (ValueError, UnicodeDecodeError, AttributeError, KeyError, TypeError) as error:
        raise ValueError(f"{path} is damaged ({type(error).__name__}: {error}); move it away to run the "
                         "sweep afresh") from None


def finished(case: SweepCase, out: pathlib.Path, previous: dict) -> bool:
    """Whether ``case`` already ran to the end into ``out/<name>`` with the same overrides."""
    row = previous.get(case.name)
    return row is not None and _same_case(row, case) and (
        out / case.name / "summary.json").is_file()


def _started_with(folder: pathlib.Path, case: SweepCase) -> bool:
    """Whether ``folder`` holds a stopped run of ``case`` begun with the same overrides."""
    try:
        record = json.loads((folder / CASE_FILE).read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        return False
    return isinstance(record, dict) and _same_case(record, case)


def _same_case(record: dict, case: SweepCase) -> bool:
    return (record.get("set") == json.loads(json.dumps(case.overrides))
            and record.get("unset", []) == list(case.unset))


CASE_FILE = "case.json"


def run_sweep(sweep: Sweep, out: pathlib.Path, *, cache: pathlib.Path | None = None, comm=None,
              progress: bool = True, only: list[str] | None = None) -> list[dict] | None:
    """Run the cases (collective under MPI); rank 0 returns the rows of ``sweep.json``.

    ``only``: the names of the cases to run (default all). A case that already finished with
    the same overrides (its row in ``sweep.json`` and its ``summary.json``) is skipped. A case
    that fails (unstable, or an error in its inputs found during the run) is recorded in
    ``sweep.json`` under ``failed`` with the reason, and the sweep goes on with the next case.
    A stop signal or a full disk ends the sweep (rerun it to go on: finished cases are kept).
    """
    out = pathlib.Path(out)
    names = [case.name for case in sweep.cases]
    unknown = sorted(set(only or ()) - set(names))
    if unknown:
        raise ValueError(f"{sweep.source}: --case {', '.join(unknown)}: no such case; the cases are {', '.join(names)}")
    rank = 0 if comm is None else comm.rank
    previous, failed_before = _previous(out) if rank == 0 else (None, None)
    if comm is not None:
        previous, failed_before = comm.bcast((previous, failed_before), root=0)
    done = {name: row for name, row in previous.items() if name in names}
    # A failure stays recorded until its case runs again.
    failed = {name: row for name, row in failed_before.items() if name in names and name not in done}

    def record() -> None:
        if rank == 0:
            # After every case, so a stopped sweep keeps the cases it finished.
            write_json_atomic(out / "sweep.json", {
                "source": str(sweep.source), "cases": [done[n] for n in names if n in done],
                "failed": [failed[n] for n in names if n in failed]})

    for case in sweep.cases:
        if only and case.name not in only:
            continue
        if finished(case, out, previous):
            if rank == 0 and progress:
                print(f"sweep: {case.name} finished before: skipped")
            continue
        done.pop(case.name, None)
        folder = out / case.name
        resume = _started_with(folder, case) if rank == 0 else None
        if comm is not None:
            resume = comm.bcast(resume, root=0)
        if rank == 0:
            if folder.is_dir() and not resume:
                clear_outputs(folder)  # a case run before with other overrides
            folder.mkdir(parents=True, exist_ok=True)
            write_json_atomic(folder / CASE_FILE, {"name": case.name, "set": case.overrides,
                                                   "unset": list(case.unset)})
            if progress and resume:
                print(f"sweep: {case.name} stopped before: continuing from its last checkpoint")
        if comm is not None:
            comm.Barrier()
        try:
            result = run_study(case.config, folder, cache=cache or out / "beds", comm=comm, resume=resume,
                               progress=progress)
        except (RunStopped, ValueError) as error:
            failed[case.name] = {"name": case.name, "set": case.overrides, "folder": case.name,
                                 "error": f"{type(error).__name__}: {error}"}
            if rank == 0:
                print(f"sweep: case {case.name} failed: {error}; going on with the next case", file=sys.stderr)
        else:
            failed.pop(case.name, None)
            if result is not None:
                done[case.name] = case_row(case, result)
        record()
    if rank != 0:
        return None
    comparison_figure(out, [name for name in names if name in done], out / "sweep")
    rows = [done[n] for n in names if n in done]
    return rows


def failed_cases(out: pathlib.Path) -> list[dict]:
    """The ``failed`` rows of ``out/sweep.json`` (empty when none failed)."""
    path = pathlib.Path(out) / "sweep.json"
    return json.loads(path.read_text()).get("failed", []) if path.is_file() else []
