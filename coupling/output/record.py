"""A run folder that describes itself: ``DIR/config.toml`` and ``DIR/run.json``.

``config.toml`` is the config file as given, byte for byte (the latest session's).
``run.json`` holds what is needed to know how the outputs were made and to redo the
analysis without the original file::

    config_file   the config's absolute path when given
    config        the config as parsed (JSON), ring.config_file read in: what
                  ``cavein report DIR`` runs from
    resolved      every [strata.*] and [coupling] key with its value in the key's unit,
                  defaults filled in (what ``--resume`` compares: cavein.coupling.config.physics)
    sessions      one entry per start or resume: command line, working folder, host, pid,
                  MPI ranks, versions (Python, cavein, LAMMPS, numpy, scipy, ...), git
                  commit of the source tree, the plugin's path and sha256, start and end
                  times, exit status (null while running, or if the process was killed)
"""
from __future__ import annotations

import datetime
import hashlib
import importlib.metadata as md
import json
import os
import pathlib
import platform
import shutil
import socket
import subprocess
import sys
from typing import Any

from cavein.coupling.output.atomic import atomic_path, write_json_atomic

RUN_JSON = "run.json"
CONFIG_COPY = "config.toml"
FORMAT = "cavein run record"


def now() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


def software_versions() -> dict[str, str]:
    """The installed versions of the packages a run's numbers depend on."""
    names = ("cavein", "lammps", "mpi4py", "numpy", "scipy", "scikit-fem", "h5py")
    found = {}
    for name in names:
        try:
            found[name] = md.version(name)
        except md.PackageNotFoundError:
            found[name] = "not installed"
    return found


def versions() -> dict[str, str]:
    """Python, the platform, the MPI library and the packages a run's numbers depend on."""
    found = {"python": sys.version.split()[0], "platform": platform.platform(), **software_versions()}
    try:
        # Imported here: importing mpi4py starts MPI, and only a session being recorded needs
        # the library's name (software_versions, in every summary, and reading a record do not).
        from mpi4py import MPI

        found["mpi_library"] = MPI.Get_library_version().splitlines()[0].strip()
    except Exception as error:  # a broken MPI is recorded, not fatal for the record
        found["mpi_library"] = f"unknown ({error})"
    return found


def git_commit() -> dict[str, Any] | None:
    """The commit of the source tree cavein runs from (an editable install in a git
    checkout), and whether it had uncommitted changes; None when it is not a git tree."""
    source = pathlib.Path(__file__).resolve().parents[2]
    git = shutil.which("git")
    if git is None or not (source / ".git").exists():
        return None
    try:
        commit = subprocess.run([git, "-C", str(source), "rev-parse", "HEAD"], capture_output=True,
                                text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run([git, "-C", str(source), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": commit, "uncommitted_changes": bool(dirty), "tree": str(source)}


def plugin_record(path: pathlib.Path | None) -> dict[str, str | None]:
    """Path and sha256 of the LAMMPS plugin the run loads (None: no plugin was found)."""
    if path is None or not pathlib.Path(path).is_file():
        return {"path": None if path is None else str(path), "sha256": None, "error": "plugin not found"}
    return {"path": str(path), "sha256": hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()}


def read_record(folder: pathlib.Path) -> dict | None:
    """``DIR/run.json``, or None if the folder has none; a corrupt one is named in a ValueError."""
    path = pathlib.Path(folder) / RUN_JSON
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except ValueError as error:
        raise ValueError(f"{path} is not valid JSON ({error}): the run record is damaged") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise ValueError(f"{path} is not a {FORMAT}")
    return record


def start_session(folder: pathlib.Path, *, config_file: pathlib.Path | None, document: dict,
                  resolved: dict, ranks: int, resume: bool, plugin: pathlib.Path | None = None) -> dict:
    """Copy the config into the folder and add this session to ``run.json``; returns the record.
    ``plugin``: the path of the LAMMPS plugin the run loads, recorded with its sha256."""
    folder = pathlib.Path(folder)
    if config_file is not None:
        with atomic_path(folder / CONFIG_COPY) as partial:
            partial.write_bytes(pathlib.Path(config_file).read_bytes())
    record = (read_record(folder) if resume else None) or {"format": FORMAT, "format_version": 1, "sessions": []}
    # A resume starts only if its physics keys match the record's (cavein.coupling.config.physics),
    # so the latest values are the run's, with the latest length and cadence.
    record.update(config_file=None if config_file is None else str(pathlib.Path(config_file).resolve()),
                  config=document, resolved=resolved)
    record["sessions"].append({
        "command": list(sys.argv), "cwd": os.getcwd(), "host": socket.gethostname(), "pid": os.getpid(),
        "ranks": ranks, "resume": resume, "versions": versions(), "git": git_commit(), "plugin": plugin_record(plugin),
        "started": now(), "ended": None, "exit_status": None})
    write_json_atomic(folder / RUN_JSON, record)
    return record


def end_session(folder: pathlib.Path, record: dict, exit_status: int) -> None:
    """Write the end time and exit status of the session :func:`start_session` began."""
    record["sessions"][-1].update(ended=now(), exit_status=int(exit_status))
    write_json_atomic(pathlib.Path(folder) / RUN_JSON, record)


def json_document(document: dict) -> dict:
    """A parsed TOML document as JSON can hold it (TOML dates become text)."""
    return json.loads(json.dumps(document, default=str))
