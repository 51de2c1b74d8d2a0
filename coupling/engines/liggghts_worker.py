"""The child process that holds a LIGGGHTS instance and answers requests over a socket.

Started by :class:`cavein.coupling.engines.liggghts_process.LiggghtsProcess` as a script, not as
``cavein.coupling.engines....``: importing the ``coupling`` package loads the mpich library that
LAMMPS needs, and LIGGGHTS is linked against OpenMPI; the two must never share a process.

Protocol: the parent sends ``(operation, arguments)``; the child answers ``("ok", value)``
or ``("error", message)`` for errors Python sees. A LIGGGHTS error ends this process
(``exit(1)``); the parent then reads the message from the LIGGGHTS log.
"""
from __future__ import annotations

import sys
from multiprocessing.connection import Connection

from liggghts_library import Liggghts


def serve(connection: Connection, engine: Liggghts) -> None:
    def commands(lines):
        for line in lines:
            engine.command(line)

    operations = {
        "commands": commands,
        "file": engine.file,
        "atoms": lambda names: {name: engine.atom(name) for name in names},
        "set_fix_vector_atom": engine.set_fix_vector_atom,
        "fix_vector_atom": engine.fix_vector_atom,
        "fix_array_atom": engine.fix_array_atom,
        "compute_scalar": engine.compute_scalar,
        "ping": lambda: None,
    }
    while True:
        try:
            operation, arguments = connection.recv()
        except EOFError:
            return
        if operation == "close":
            engine.close()
            connection.send(("ok", None))
            return
        try:
            connection.send(("ok", operations[operation](*arguments)))
        except Exception as error:  # noqa: BLE001 - handed to the parent, which raises it
            connection.send(("error", f"{type(error).__name__}: {error}"))


def main() -> None:
    fd, library, *args = sys.argv[1:]
    connection = Connection(int(fd))
    serve(connection, Liggghts(args, library))


if __name__ == "__main__":
    main()
