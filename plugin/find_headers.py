"""Print the include folders of the installed lammps and mpich wheels, ';'-separated.

Run by CMake with the build Python. Nothing is imported from lammps itself: loading it
would need libmpi on the loader path, and only the file locations are wanted.
"""
import importlib.metadata
import importlib.util
import pathlib
import sys


def lammps_include() -> pathlib.Path:
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("the lammps wheel is not installed in the build environment")
    for location in spec.submodule_search_locations:
        candidate = pathlib.Path(location) / "include" / "lammps"
        if (candidate / "fix.h").is_file():
            return candidate
    sys.exit("the lammps wheel ships no include/lammps/fix.h")


def mpi_include() -> pathlib.Path:
    for entry in importlib.metadata.files("mpich") or []:
        if entry.name == "mpi.h":
            return pathlib.Path(entry.locate()).resolve().parent
    sys.exit("the mpich wheel ships no mpi.h")


if __name__ == "__main__":
    print(f"{lammps_include()};{mpi_include()}", end="")
