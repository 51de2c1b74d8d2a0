"""LIGGGHTS in a child process, so that its errors become Python exceptions.

A LIGGGHTS error in library mode calls ``exit(1)``: loaded into the driver's process it
would end the run with no message and leave half-written outputs. The instance lives in a
child process (:mod:`cavein.coupling.engines.liggghts_worker`) instead, behind a socket pair;
when the child dies, the parent raises :class:`LiggghtsError` with the ``ERROR:`` line of
the LIGGGHTS log, and the driver's ``finally`` closes its outputs as for any exception.
Arrays travel pickled (a 20k-disk position array is about 0.5 MB).
"""
from __future__ import annotations

import pathlib
import socket
import subprocess
import sys
from multiprocessing.connection import Connection

import numpy as np

from cavein.coupling.engines.liggghts_library import library_path

WORKER = pathlib.Path(__file__).with_name("liggghts_worker.py")


class LiggghtsError(RuntimeError):
    """LIGGGHTS stopped with an error (its message and log file are in the text)."""


class LiggghtsProcess:
    """A LIGGGHTS instance in a child process; ``log`` receives its log and screen output.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> if library_path():
    ...     with tempfile.TemporaryDirectory() as folder:
    ...         engine = LiggghtsProcess(pathlib.Path(folder) / "log.liggghts")
    ...         engine.commands(["units si", "atom_style granular"])
    ...         try:
    ...             engine.commands(["no_such_command"])
    ...         except LiggghtsError as error:
    ...             print("Unknown command" in str(error))
    ... else:
    ...     print(True)
    True
    """

    def __init__(self, log: pathlib.Path, library: str | None = None):
        library = library or library_path()
        if library is None:
            raise FileNotFoundError("libliggghts.so not found: install the Debian packages liggghts and "
                                    "libliggghts-dev (apt-get install -y liggghts libliggghts-dev)")
        self.log = pathlib.Path(log)
        self.screen = self.log.with_suffix(".screen")
        parent, child = socket.socketpair()
        args = [sys.executable, str(WORKER), str(child.fileno()), library,
                "-log", str(self.log), "-screen", str(self.screen)]
        self.process = subprocess.Popen(args, pass_fds=(child.fileno(),), stdin=subprocess.DEVNULL)
        child.close()
        self.connection = Connection(parent.detach())

    def _call(self, operation: str, *arguments):
        try:
            self.connection.send((operation, arguments))
            status, value = self.connection.recv()
        except (EOFError, BrokenPipeError, ConnectionResetError):
            raise LiggghtsError(self._death_message()) from None
        if status == "error":
            raise LiggghtsError(value)
        return value

    def _death_message(self) -> str:
        code = self.process.wait()
        lines = []
        for path in (self.screen, self.log):
            if path.is_file():
                lines = [line for line in path.read_text(errors="replace").splitlines() if "ERROR" in line]
                if lines:
                    break
        reason = lines[-1].strip() if lines else "no ERROR line in its log"
        return f"LIGGGHTS stopped (exit code {code}): {reason} (log: {self.log})"

    def commands(self, lines) -> None:
        """Run input lines one by one (a string is split into lines; blank lines and # comments skipped)."""
        if isinstance(lines, str):
            lines = lines.splitlines()
        kept = [line.strip() for line in lines if line.strip() and not line.strip().startswith("#")]
        self._call("commands", kept)

    def file(self, path: pathlib.Path) -> None:
        """Run an input file (LIGGGHTS's ``include`` works only inside one)."""
        self._call("file", str(path))

    def atoms(self, *names: str) -> dict[str, np.ndarray]:
        """Copies of per-atom arrays (``x``, ``v``, ``radius``, ``rmass``, ``id``, ...)."""
        return self._call("atoms", names)

    def set_fix_vector_atom(self, fix_id: str, values: np.ndarray) -> None:
        self._call("set_fix_vector_atom", fix_id, np.asarray(values, dtype=float))

    def fix_vector_atom(self, fix_id: str) -> np.ndarray:
        return self._call("fix_vector_atom", fix_id)

    def fix_array_atom(self, fix_id: str, columns: int) -> np.ndarray:
        return self._call("fix_array_atom", fix_id, columns)

    def compute_scalar(self, compute_id: str) -> float:
        return self._call("compute_scalar", compute_id)

    def ping(self) -> None:
        self._call("ping")

    def close(self) -> None:
        """End the instance and its process (safe to call twice, or after the child died)."""
        if self.process.poll() is None:
            try:
                self._call("close")
            except LiggghtsError:
                pass
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.connection.close()
