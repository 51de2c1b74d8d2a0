"""cavein's coupled strata model, the study and the CLI, in folders by concept: ``geometry``
(grid, tunnel), ``config`` (TOML settings), ``flow`` (Darcy, Kozeny-Carman), ``lammps`` (all that
talks to LAMMPS), ``strata`` (the DEM soil), ``engines`` (LAMMPS, LIGGGHTS), ``output``,
``leakage`` (the coupled run), ``study`` and ``report``. The ring is :mod:`cavein.structural`.

Importing the package loads the MPI library that LAMMPS was linked against, so that
``import lammps`` works afterwards without LD_LIBRARY_PATH.
"""
from cavein import __version__  # noqa: F401  (one version: cavein's)
from cavein.coupling._libmpi import load_libmpi

load_libmpi()
