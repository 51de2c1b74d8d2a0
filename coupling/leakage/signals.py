"""SIGTERM and SIGINT during the coupling loop: stop cleanly at the end of the interval.

A batch scheduler ends a job at its walltime with SIGTERM (and SIGKILL some time later), a
user with Ctrl-C. The first signal asks the run to stop at the end of the current coupling
interval: the loop finishes it, writes a checkpoint, closes ``series.h5`` and writes
``series.csv``, and :class:`RunInterrupted` carries the news to the command line. From the
command line (:data:`HARD_STOP`) a second signal stops at once: ``series.h5`` is closed and
``series.csv`` written from the rows so far, and the process exits with
:data:`EXIT_INTERRUPTED`; the last regular checkpoint is the one to resume from. Called from
Python (a notebook), the second signal raises KeyboardInterrupt at the end of the interval
instead, without a new checkpoint.

An interval is one LAMMPS ``run`` call, which Python cannot interrupt (its handlers run
only between Python operations). So a watcher thread reads the signals from Python's
wakeup pipe (:func:`signal.set_wakeup_fd`) while the main thread computes: LAMMPS
releases the interpreter lock while it runs. Under MPI (``mpiexec`` forwards both signals to every
rank) the decision to stop is collective, an ``allreduce`` at the end of each interval, so
every rank stops after the same interval, also when only one of them was signalled.
"""
from __future__ import annotations

import contextlib
import json
import os
import pathlib
import select
import shlex
import signal
import sys
import threading
import time
from typing import Callable, Iterator

from mpi4py import MPI

#: Exit code of a run stopped by SIGTERM or SIGINT (documented in the README).
EXIT_INTERRUPTED = 5

SIGNALS = (signal.SIGTERM, signal.SIGINT)
_RANK0_GRACE_S = 10.0

#: Whether a second signal ends the process (the command line sets it). In a notebook or
#: another program the second signal raises KeyboardInterrupt from the run instead, at the
#: end of the interval, without a new checkpoint; the outputs are closed as it passes.
HARD_STOP = False

# What else must happen before a second signal ends the process (the run folder's record
# and lock, registered by the command line with :func:`last_words`).
_LAST_WORDS: list[Callable[[], None]] = []


@contextlib.contextmanager
def last_words(action: Callable[[], None]) -> Iterator[None]:
    """Run ``action`` if a second signal ends the process while the block runs."""
    _LAST_WORDS.append(action)
    try:
        yield
    finally:
        _LAST_WORDS.remove(action)


class RunInterrupted(RuntimeError):
    """The run stopped on a signal after a checkpoint; ``--resume`` continues it."""

    def __init__(self, signal_name: str, interval: int, time_s: float, checkpointed: bool):
        self.signal_name, self.interval, self.time_s, self.checkpointed = signal_name, interval, time_s, checkpointed
        where = (f"checkpoint written at interval {interval}" if checkpointed
                 else f"resume point: the last checkpoint before interval {interval}")
        super().__init__(f"stopped by {signal_name} after interval {interval} (t = {time_s:.4g} s); "
                         f"series.h5 closed, series.csv written, {where}")


class StopSignals:
    """Catches SIGTERM and SIGINT while installed; :meth:`stop_now` is the collective check.

    ``on_second`` runs (in the watcher thread) when a second signal comes, before the
    process exits with :data:`EXIT_INTERRUPTED`: it closes the outputs and says how to resume.
    """

    def __init__(self, comm=None, on_second: Callable[[str], None] | None = None, announce: bool = True,
                 at_once: bool = False):
        self.comm = comm
        self.on_second = on_second
        self.announce = announce
        # Outside the coupling loop (the bed build, the report) there is no interval to end:
        # the first signal stops at once, as a second one does in the loop.
        self.at_once = at_once
        self.received: list[str] = []
        self._lock = threading.Lock()
        self._done = threading.Event()
        self._thread = None
        self._handlers = {}
        self._read = self._write = self._wakeup = None

    def install(self) -> "StopSignals":
        # Outside the main thread (a notebook's worker, a test runner's thread) signals cannot
        # be caught: the run goes on without the clean stop.
        if threading.current_thread() is not threading.main_thread():
            return self
        # Python's C-level handler writes each signal's number to the wakeup pipe at once,
        # in whichever thread the kernel delivered it to (MPI and OpenMP start threads of
        # their own); the watcher reads it while the main thread is inside LAMMPS.
        self._read, write = os.pipe()
        os.set_blocking(write, False)
        self._write = write
        self._wakeup = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
        for number in SIGNALS:
            self._handlers[number] = signal.signal(number, lambda *_: None)  # the watcher acts
            # Restart interrupted system calls: LAMMPS's own writes must not see EINTR.
            signal.siginterrupt(number, False)
        self._thread = threading.Thread(target=self._watch, name="cavein-signals", daemon=True)
        self._thread.start()
        return self

    def uninstall(self) -> None:
        if self._thread is None:
            return
        self._done.set()
        self._thread.join()
        for number, handler in self._handlers.items():
            signal.signal(number, handler)
        signal.set_wakeup_fd(self._wakeup)
        os.close(self._read)
        os.close(self._write)
        self._handlers, self._thread = {}, None

    def _watch(self) -> None:
        while not self._done.is_set():
            ready, _, _ = select.select([self._read], [], [], 0.2)
            if ready:
                for number in os.read(self._read, 64):
                    if number in SIGNALS:
                        self._received(number)

    def _received(self, number: int) -> None:
        name = signal.Signals(number).name
        with self._lock:
            self.received.append(name)
            count = len(self.received)
        if count == 1 and not self.at_once:
            if self.announce:
                print(f"\ncavein: {name} received: stopping at the end of this coupling interval "
                      f"(checkpoint, series closed); send it again to stop at once", file=sys.stderr, flush=True)
            return
        if not HARD_STOP:
            return  # stop_now raises KeyboardInterrupt (at_once: the block goes on)
        if self.comm is not None and self.comm.rank != 0:
            # Rank 0 writes the files: give it time for its last words; once it has left,
            # mpiexec ends this rank (and if rank 0 was not signalled, leaving ends it).
            time.sleep(_RANK0_GRACE_S)
            os._exit(EXIT_INTERRUPTED)
        try:
            for action in [*reversed(_LAST_WORDS), self.on_second and (lambda: self.on_second(name))]:
                try:
                    if action is not None:
                        action()
                except Exception as error:  # the process ends now: say it, do the rest
                    print(f"cavein: while stopping: {error}", file=sys.stderr)
        finally:
            sys.stderr.flush()
            sys.stdout.flush()
            # At once: the main thread may be inside LAMMPS, which Python cannot stop.
            os._exit(EXIT_INTERRUPTED)

    @property
    def requested(self) -> bool:
        return bool(self.received)

    def stop_now(self) -> bool:
        """True on every rank if any rank was signalled (collective: call it on all ranks);
        KeyboardInterrupt on every rank if one was signalled twice and :data:`HARD_STOP` is off."""
        local = min(len(self.received), 2)
        if self.comm is not None and self.comm.size > 1:
            local = self.comm.allreduce(local, op=MPI.MAX)
        if local == 2:
            raise KeyboardInterrupt(f"{self.signal_name()} twice: stopped without a checkpoint")
        return bool(local)

    def signal_name(self) -> str:
        return self.received[0] if self.received else "a signal to another rank"


@contextlib.contextmanager
def stop_at_once(comm, say: Callable[[str], None]) -> Iterator[None]:
    """While the block runs, SIGTERM or SIGINT ends the process at once with
    :data:`EXIT_INTERRUPTED` (the command line's work outside the coupling loop, which
    installs its own :class:`StopSignals` over this one): ``say(name)`` tells the user, the
    :func:`last_words` record the exit status and release the lock."""
    if not HARD_STOP:
        yield
        return
    signals = StopSignals(comm, on_second=say, announce=False, at_once=True).install()
    try:
        yield
    finally:
        signals.uninstall()


def resume_hint(ranks: int = 1, fresh: bool = False) -> str:
    """How to continue a stopped run: this command line with ``--resume`` (without
    ``--force``); ``fresh``: with ``--force`` instead, for a run with no checkpoint yet."""
    program = pathlib.Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    if program not in ("cavein", "__main__.py", "cli.py"):
        return "call it again with " + ("the same arguments" if fresh else "resume=True")
    drop, add = ("--resume", "--force") if fresh else ("--force", "--resume")
    words = [w for w in sys.argv[1:] if w != drop]
    if add not in words:
        words.append(add)
    launcher = f"mpiexec -n {ranks} " if ranks > 1 else ""
    return launcher + " ".join(shlex.quote(w) for w in ["cavein", *words])


def stopped_at_once(name: str, outputs, out: pathlib.Path, ranks: int = 1) -> None:
    """A second signal's last words on rank 0: close the outputs, say where to resume from."""
    if outputs is not None:
        outputs.close()
    try:
        interval = json.loads((pathlib.Path(out) / "checkpoint.json").read_text())["interval"]
        where = f"resume from the checkpoint at interval {interval}: {resume_hint(ranks)}"
    except (OSError, ValueError, KeyError):
        where = f"no checkpoint was written yet: start again with: {resume_hint(ranks, fresh=True)}"
    print(f"cavein: second {name}: stopped at once; series.h5 closed and series.csv written "
          f"({outputs.series.rows if outputs is not None else 0} rows); {where}", file=sys.stderr, flush=True)
