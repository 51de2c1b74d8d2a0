"""Read a study config and run the whole study, as ``cavein run`` does."""
from __future__ import annotations

import os
import pathlib

from mpi4py import MPI

from cavein.rundir import Run, open_run
from cavein.coupling.config.study import StudyConfig, load_study_config
from cavein.coupling.study.run import run_study


def load_config(path: str | os.PathLike) -> StudyConfig:
    """Read and check a study config (TOML), as ``cavein run CONFIG`` does.

    Every section is checked here, before any work starts; an error is a ``ValueError``
    naming the file and the key.

    Parameters
    ----------
    path : str or path
        A study config, e.g. ``examples/tiny.toml`` (units in the key names).

    Returns
    -------
    cavein.coupling.config.study.StudyConfig
        The checked config (SI inside); ``.document`` is the TOML as read.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "study.toml"
    >>> _ = path.write_text("[coupling]\\ninterval_s = 0.01\\nduration_s = 0.05\\n")
    >>> config = load_config(path)
    >>> config.run.coupling.duration, config.document["coupling"]["interval_s"]
    (0.05, 0.01)
    >>> _ = path.write_text("[coupling]\\ninterval_s = -1\\n")
    >>> load_config(path)
    Traceback (most recent call last):
    ...
    ValueError: ...study.toml: ...coupling.interval_s...
    """
    return load_study_config(pathlib.Path(path))


def run(config: StudyConfig | str | os.PathLike, out: str | os.PathLike, *, cache=None, resume: bool = False,
        progress: bool = True, comm=None, **options) -> Run | None:
    """Run the whole study, as ``cavein run``: bed, coupled leakage run, key moments, ring, report.

    Parameters
    ----------
    config : StudyConfig, str or path
        A config from :func:`load_config`, or the path of a study TOML file.
    out : str or path
        The run directory (``--out``).
    cache : str or path, optional
        Folder of reusable consolidated beds (default ``out/beds``).
    resume : bool
        Continue from the last checkpoint in ``out``.
    progress : bool
        Show a progress bar (``tqdm.auto``: a widget in a notebook).
    comm : mpi4py communicator, optional
        Default ``MPI.COMM_WORLD``, as the command: serial, or every rank of ``mpiexec -n N``.
    **options
        Passed on to :func:`cavein.coupling.study.run.run_study`.

    Returns
    -------
    Run or None
        The finished run opened with :func:`open_run` on rank 0; None on the other ranks.
        A run that stops early raises :class:`cavein.coupling.leakage.run.RunStopped`; its outputs
        up to the last interval stay in ``out`` and open with :func:`open_run`.
    """
    if not isinstance(config, StudyConfig):
        config = load_config(config)
    if comm is None:
        comm = MPI.COMM_WORLD
    result = run_study(config, pathlib.Path(out), cache=None if cache is None else pathlib.Path(cache), comm=comm,
                       resume=resume, progress=progress, **options)
    return None if result is None else open_run(result.folder)
