"""Taking a run folder for a run: the lock, another run's outputs, the resume check, the record.

:meth:`RunFolder.open` is called on every rank before any LAMMPS work; rank 0 does the
file work and the other ranks raise the same error as rank 0, so a refused run exits
on every rank. In order:

1. ``DIR`` must be a folder (it is made if missing) that cavein can write;
2. the lock (:mod:`cavein.coupling.output.lock`): a folder in use by a live run is refused;
3. a folder that holds another run (``run.json``, ``series.h5`` or ``checkpoint.json``)
   is refused unless ``--resume`` continues it or ``--force`` first deletes its outputs
   (:data:`RUN_OUTPUTS`; the cache of beds, ``DIR/beds``, is kept: it is keyed by the bed's
   settings);
4. ``--resume`` compares the physics keys with the record and refuses a change, naming
   the keys (:mod:`cavein.coupling.config.physics`);
5. ``config.toml`` and the session in ``run.json`` are written (:mod:`cavein.coupling.output.record`).
"""
from __future__ import annotations

import pathlib
import shutil

from cavein.coupling.config.physics import FREE_KEYS, changed_physics, run_keys
from cavein.coupling.config.run import RunConfig
from cavein.coupling.output.lock import RunLock
from cavein.coupling.output.manifest import begin, written
from cavein.coupling.output.record import end_session, json_document, read_record, start_session

#: What a run writes at the top of its folder, deleted by ``--force`` (names and glob
#: patterns); inside :data:`RUN_SUBFOLDERS` only the files the run's list names.
RUN_OUTPUTS = ("cavein-files.txt", "series.h5", "series.h5.damaged", "series.csv", "sector_samples.h5", "checkpoint.json", "checkpoint.*.json", "checkpoint.*.restart", "checkpoint.*.layers.npz",
               ".checkpoint.*", "summary.json", "report.md", "log*.lammps", "run.json", "config.toml", "case.json")
#: The sub-folders a run writes into: ``--force`` deletes the files of them that the run's
#: list (:mod:`cavein.coupling.output.manifest`) names, and a sub-folder left empty.
RUN_SUBFOLDERS = ("snapshots", "dumps", "vtk", "ring", "figures")
#: Any of these means the folder holds a run.
RUN_MARKERS = ("run.json", "series.h5", "checkpoint.json")


class RunFolderError(ValueError):
    """The run folder cannot be used as asked (the message says why and what to do)."""


def holds_run(folder: pathlib.Path) -> bool:
    return any((pathlib.Path(folder) / name).exists() for name in RUN_MARKERS)


def clear_outputs(folder: pathlib.Path) -> list[str]:
    """Delete a run's outputs from ``folder``: the top-level :data:`RUN_OUTPUTS`, and in the
    :data:`RUN_SUBFOLDERS` the files the run's list names (a file a user put there is kept,
    and so is its sub-folder); returns the relative paths removed."""
    folder = pathlib.Path(folder)
    listed = written(folder)
    removed = []
    for name in RUN_SUBFOLDERS:
        sub = folder / name
        if not sub.is_dir() or sub.is_symlink():
            continue
        for path in sorted(sub.rglob("*")):
            relative = path.relative_to(folder).as_posix()
            if relative in listed and (path.is_file() or path.is_symlink()):
                path.unlink()
                removed.append(relative)
        for path in sorted((p for p in [sub, *sub.rglob("*")] if p.is_dir()), key=lambda p: -len(p.parts)):
            if not any(path.iterdir()):
                path.rmdir()
    for pattern in RUN_OUTPUTS:
        for path in sorted(folder.glob(pattern)):
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink()
            removed.append(path.name)
    return removed


def _state_of(folder: pathlib.Path) -> str:
    record = read_record(folder)
    if record is None or not record.get("sessions"):
        return "a run with no run.json (made by an older cavein, or not started by the command line)"
    last = record["sessions"][-1]
    status = last.get("exit_status")
    if status is None:
        how = "unfinished: its last session was killed or is still running elsewhere"
    elif status == 0:
        how = f"finished, exit status 0, at {last.get('ended')}"
    else:
        how = f"unfinished: its last session ended with exit status {status} at {last.get('ended')}"
    return f"a run started {record['sessions'][0].get('started')} ({how})"


class RunFolder:
    """A run folder taken for one session; :meth:`close` records its exit status and unlocks."""

    def __init__(self, folder: pathlib.Path, lock: RunLock | None, record: dict | None):
        self.folder, self.lock, self.record = folder, lock, record

    @classmethod
    def open(cls, folder, config: RunConfig, *, document: dict, config_file=None, resume: bool = False,
             force: bool = False, comm=None, record: bool = True, plugin=None) -> "RunFolder":
        """Take ``folder`` for a run of ``config`` (see the module docstring); every rank calls it.
        ``plugin``: the path of the LAMMPS plugin the run loads, for ``run.json``."""
        folder = pathlib.Path(folder)
        rank = 0 if comm is None else comm.rank
        taken, failure = None, None
        if rank == 0:
            try:
                taken = cls._take(folder, config, document, config_file, resume, force,
                                  1 if comm is None else comm.size, record, plugin)
            except (ValueError, OSError) as error:
                failure = error
        if comm is not None and comm.size > 1:
            message = comm.bcast(None if failure is None else (type(failure).__name__, str(failure)), root=0)
            if message is not None and rank != 0:
                raise RunFolderError(message[1])
        if failure is not None:
            raise failure
        return taken if rank == 0 else cls(folder, None, None)

    @classmethod
    def _take(cls, folder, config, document, config_file, resume, force, ranks, record, plugin) -> "RunFolder":
        if resume and force:
            raise RunFolderError("--resume and --force exclude each other: --resume continues the run in "
                                 f"{folder}, --force deletes it")
        if folder.exists() and not folder.is_dir():
            raise RunFolderError(f"--out {folder} is a file, not a folder")
        try:
            folder.mkdir(parents=True, exist_ok=True)
            lock = RunLock(folder).acquire()
        except OSError as error:
            raise RunFolderError(f"cannot use {folder} as the run folder: {error.strerror or error}") from None
        try:
            if resume:
                if not holds_run(folder):
                    raise RunFolderError(f"--resume: {folder} holds no run to resume")
                recorded = read_record(folder)
                if recorded is not None and "resolved" in recorded:
                    changes = changed_physics(recorded["resolved"], config)
                    if changes:
                        raise RunFolderError(
                            f"--resume: the config changes physics keys of the run in {folder}: "
                            + "; ".join(changes) + ". Only " + ", ".join(FREE_KEYS) + " may change on a "
                            "resume (and the [ring], [moments], [report] tables); start a new run for "
                            "other changes (another --out, or --force to replace this one)")
            elif holds_run(folder):
                if not force:
                    raise RunFolderError(
                        f"--out {folder} holds {_state_of(folder)}: pass --resume to continue it, --force to "
                        "delete its outputs and start afresh, or choose another --out")
                clear_outputs(folder)
            begin(folder)
            started = (start_session(folder, config_file=config_file, document=json_document(document),
                                     resolved=run_keys(config), ranks=ranks, resume=resume, plugin=plugin) if record else None)
        except BaseException:
            lock.release()
            raise
        return cls(folder, lock, started)

    def close(self, exit_status: int) -> None:
        """Record the session's exit status (rank 0) and release the lock."""
        try:
            if self.record is not None:
                end_session(self.folder, self.record, exit_status)
        finally:
            if self.lock is not None:
                self.lock.release()
