"""Shared fixtures: a fresh serial LAMMPS instance with cavein's plugin loaded."""
from __future__ import annotations

import pytest

import cavein.coupling  # noqa: F401  (loads libmpi before lammps)
import lammps

from cavein.coupling.lammps.plugin import load_plugin


@pytest.fixture
def lmp_with_plugin():
    """``(lmp, library)``: a quiet LAMMPS instance with the plugin loaded; closed afterwards."""
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    library = load_plugin(lmp)
    yield lmp, library
    lmp.close()


@pytest.fixture(scope="session")
def bed_cache(tmp_path_factory):
    """One folder of consolidated beds for the whole session: a bed is built once per key."""
    return tmp_path_factory.mktemp("beds")

