"""The run folder's own files: ``DIR/cavein-files.txt``, one path (relative to DIR) a line.

Every file cavein writes into a run folder is added to the list as it is written (by
:func:`note`, called from the writers: :func:`cavein.coupling.output.atomic.atomic_path`, the
figures, the animation, the ring's outputs, LAMMPS's atom dumps), so that ``--force``
deletes exactly those and keeps whatever else a user put in the folder or its
sub-folders (:func:`cavein.coupling.output.rundir.clear_outputs`). The list is begun by the run
folder (:class:`cavein.coupling.output.rundir.RunFolder`); a file written where no list was begun
(a folder that is not a run folder) is noted nowhere.
"""
from __future__ import annotations

import os
import pathlib

MANIFEST = "cavein-files.txt"
#: How far above a written file its run folder may be (DIR/figures/x.png: 1).
_DEPTH = 3


def begin(folder: str | os.PathLike) -> pathlib.Path:
    """Start the list of ``folder`` (kept if it exists: a resumed run goes on adding to it)."""
    path = pathlib.Path(folder) / MANIFEST
    if not path.exists():
        path.write_text("")
    return path


def _run_folder(path: pathlib.Path) -> pathlib.Path | None:
    for depth, folder in enumerate(path.parents):
        if depth >= _DEPTH:
            return None
        if (folder / MANIFEST).is_file():
            return folder
    return None


def note(*paths: str | os.PathLike) -> None:
    """Add ``paths`` (files just written) to the list of the run folder they are in."""
    for path in paths:
        path = pathlib.Path(path).absolute()
        folder = _run_folder(path)
        if folder is None or path.name == MANIFEST:
            continue
        with open(folder / MANIFEST, "a") as stream:
            stream.write(path.relative_to(folder).as_posix() + "\n")


def written(folder: str | os.PathLike) -> set[str]:
    """The relative paths the list of ``folder`` holds (empty if it has none)."""
    path = pathlib.Path(folder) / MANIFEST
    if not path.is_file():
        return set()
    return {line for line in path.read_text().splitlines() if line and ".." not in line.split("/")}
