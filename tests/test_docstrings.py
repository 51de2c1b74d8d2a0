"""The runnable examples in the docstrings of the installed modules run and hold."""
import doctest
import importlib

import pytest

MODULES = ["cavein.coupling." + m for m in (
    "geometry.grid", "geometry.tunnel",
    "config.strata", "config.study", "config.moments", "config.timestep",
    "flow.darcy", "flow.permeability", "flow.cells",
    "lammps.plugin", "lammps.data_files",
    "output.series", "output.snapshots", "output.vtk", "output.network",
    "leakage.monitor", "leakage.extrados", "strata.packing", "strata.sectors", "strata.geostatic",
    "strata.floor_servo", "strata.creep",
    "study.summary", "study.sweep", "report.sweep_figure", "report.style", "study.ensemble_stats",
    "strata.arching", "study.impacts", "study.caves", "study.strength_numbers", "report.regime_figure", "study.impact_sampling")]
MODULES += ["cavein", "cavein.rundir", "cavein.study", "cavein.lammps_plugin", "cavein.coupling.lammps.about"]
MODULES += ["cavein.structural"] + ["cavein.structural." + m for m in (
    "angles", "tomlio", "config", "materials", "section", "mesh", "beam", "loads", "pressure", "soil", "joint", "model",
    "static", "buckling", "dynamic", "hinges", "results", "sequence", "tomlconfig", "cli", "history",
    "stability", "outputs")]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no docstring example"
    assert result.failed == 0
