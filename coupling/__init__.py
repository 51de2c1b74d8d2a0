"""cavein's coupling layer: the Darcy flow solver, the LAMMPS plugin bridge and the CLI.

Importing the package loads the MPI library that LAMMPS was linked against, so that
``import lammps`` works afterwards without LD_LIBRARY_PATH.
"""
from coupling._libmpi import load_libmpi

load_libmpi()

__version__ = "0.1.0"
