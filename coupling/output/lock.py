"""One run at a time in a run folder: the lock file ``DIR/cavein.lock``.

The lock is a file created exclusively (``O_CREAT | O_EXCL``, atomic on local file systems
and on NFS v3 and later), holding the holder's pid, host, command and start time as JSON.
It is removed when the holder ends; a lock left by a killed process is *stale* when its
host is this host and no process with its pid runs (or one runs that started after the
lock was taken), and is then taken over. A lock held from another host cannot be checked
from here: the message says so, and to delete the file if that run is over.
"""
from __future__ import annotations

import datetime
import json
import os
import pathlib
import socket
import sys

LOCK = "cavein.lock"


class RunFolderBusy(ValueError):
    """Another process holds the run folder's lock."""


def _process_started(pid: int) -> float | None:
    """Start time of process ``pid`` (seconds since the epoch), from /proc; None if unknown."""
    try:
        stat = pathlib.Path(f"/proc/{pid}/stat").read_text()
        ticks = int(stat.rsplit(")", 1)[1].split()[19])
        boot = next(float(line.split()[1]) for line in pathlib.Path("/proc/stat").read_text().splitlines()
                    if line.startswith("btime "))
        return boot + ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, StopIteration):
        return None


def _alive(pid: int, since: float | None) -> bool:
    """Whether the lock's holder still runs on this host (a reused pid does not count)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    started = _process_started(pid)
    # A process that started after the lock was taken is another one with the same pid.
    return started is None or since is None or started <= since + 2.0


class RunLock:
    """The lock of one run folder; a context manager, released on exit."""

    def __init__(self, folder: pathlib.Path):
        self.folder = pathlib.Path(folder)
        self.path = self.folder / LOCK
        self.held = False

    def holder(self) -> dict | None:
        """The lock file's record, or None if there is none (or it cannot be read)."""
        try:
            return json.loads(self.path.read_text())
        except (OSError, ValueError):
            return None

    def acquire(self) -> "RunLock":
        """Take the lock, or raise :class:`RunFolderBusy` naming the folder and its holder."""
        record = {"pid": os.getpid(), "host": socket.gethostname(), "command": sys.argv,
                  "started": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
                  "started_epoch_s": _process_started(os.getpid())}
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                if not self._clear_if_stale():
                    raise RunFolderBusy(self._busy_message()) from None
                continue
            with os.fdopen(fd, "w") as stream:
                json.dump(record, stream)
            self.held = True
            return self
        raise RunFolderBusy(self._busy_message())

    def _clear_if_stale(self) -> bool:
        holder = self.holder()
        if holder is None:
            # Being written this instant by its holder, or unreadable: not ours to remove.
            return False
        if holder.get("host") != socket.gethostname():
            return False
        if _alive(int(holder.get("pid", -1)), holder.get("started_epoch_s")):
            return False
        print(f"cavein: {self.path}: the run that held this folder (pid {holder.get('pid')} on "
              f"{holder.get('host')}, since {holder.get('started')}) is gone; taking the folder over",
              file=sys.stderr)
        self.path.unlink(missing_ok=True)
        return True

    def _busy_message(self) -> str:
        holder = self.holder() or {}
        who = (f"pid {holder.get('pid')} on host {holder.get('host')}, since {holder.get('started')}, "
               f"running {' '.join(holder.get('command') or [])!r}") if holder else "a process being started"
        here = socket.gethostname()
        remote = ("" if holder.get("host", here) == here else
                  f"; that host is not this one ({here}), so cavein cannot check whether it still runs: "
                  f"if it does not, delete {self.path}")
        return f"run folder {self.folder} is in use by another cavein run ({who}){remote}"

    def release(self) -> None:
        if self.held:
            holder = self.holder()
            if holder is not None and holder.get("pid") == os.getpid():
                self.path.unlink(missing_ok=True)
            self.held = False

    def __enter__(self) -> "RunLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
