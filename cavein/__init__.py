"""cavein's Python API: run the study of a leakage-induced tunnel collapse, and open its
results as pandas and xarray.

Everything installs under this one name: the model is :mod:`cavein.coupling` (the strata,
the coupled run, the study, the report) and :mod:`cavein.structural` (the segmental ring);
this package is the short way in.

Functions
---------
load_config(path) -> cavein.coupling.config.study.StudyConfig
    Read and check a study config (TOML), as ``cavein run`` does before any work.
run(config, out, ...) -> Run
    The whole study, as ``cavein run CONFIG --out OUT``: the run directory ``out``, opened.
open_ensemble(folder) -> EnsembleRun
    An ensemble folder (``cavein ensemble``): ``EnsembleRun.record`` (``ensemble.json``),
    ``EnsembleRun.runs`` (each member's Run, by seed), ``EnsembleRun.to_xarray()`` (the
    members stacked along a ``seed`` dimension).
open_run(folder) -> Run
    A finished (or stopped) run directory: ``Run.to_pandas()``, ``Run.to_xarray()`` (time,
    sector-angle and layer coordinates, units in ``attrs``), ``Run.moments``, ``Run.ring``,
    ``Run.ring_nodes()``, ``Run.config``, ``Run.figures``.
plugin_path() -> pathlib.Path
    The installed LAMMPS plugin (:mod:`cavein.lammps_plugin`).

pandas and xarray are optional: ``pip install 'cavein[analysis]'``; without them the
series is still there as numpy (``Run.series``), and ``to_pandas``/``to_xarray`` raise an
ImportError that names the extra. ``python -m cavein`` is the ``cavein`` command.

The names above load on first use, so ``import cavein`` is cheap and never starts MPI.

In a source checkout
--------------------
The repository keeps the model in top-level folders (``coupling/``, ``structural/``) that
the build maps to ``cavein/coupling`` and ``cavein/structural`` in the wheel. From the
checkout's root, Python finds this source folder ``cavein/`` before the installed package
(the current folder comes first on ``sys.path``), and this folder has no ``coupling``
inside. So when this file runs from a checkout, ``cavein.coupling`` and
``cavein.structural`` are imported from the checkout's sibling folders: the Python code is
the checkout's own, and the compiled plugin still comes from the installed distribution
(:func:`plugin_path`). After changing ``plugin/``, reinstall to rebuild it.

Examples
--------
>>> import cavein
>>> sorted(cavein.__all__)
['EnsembleRun', 'Run', '__version__', 'load_config', 'open_ensemble', 'open_run', 'plugin_path', 'run']

A notebook, after ``cavein run examples/tiny.toml --out runs/tiny``::

    run = cavein.open_run("runs/tiny")
    crown = run.to_xarray()["sector_pressure_kpa"].sel(sector_angle=0)
    crown.plot()
    [(m.number, m.kind, m.time_s) for m in run.moments]
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import pathlib
import sys

__version__ = "0.1.0"

_LAZY = {"Run": "cavein.rundir", "open_run": "cavein.rundir", "load_config": "cavein.study",
         "run": "cavein.study", "plugin_path": "cavein.lammps_plugin",
         "EnsembleRun": "cavein.ensemble", "open_ensemble": "cavein.ensemble"}
__all__ = ["EnsembleRun", "Run", "__version__", "load_config", "open_ensemble", "open_run", "plugin_path", "run"]
#: Subpackages that live in top-level folders of the repository (mapped in the wheel).
CHECKOUT_SUBPACKAGES = ("coupling", "structural")


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'cavein' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


class _CheckoutFinder(importlib.abc.MetaPathFinder):
    """Finds ``cavein.coupling`` and ``cavein.structural`` in the checkout's top-level folders."""

    def __init__(self, root: pathlib.Path):
        self.root = root

    def find_spec(self, fullname, path=None, target=None):
        package, _, leaf = fullname.partition(".")
        if package != __name__ or leaf not in CHECKOUT_SUBPACKAGES:
            return None
        folder = self.root / leaf
        return importlib.util.spec_from_file_location(fullname, folder / "__init__.py",
                                                      submodule_search_locations=[str(folder)])


def checkout_root(package_folder: pathlib.Path) -> pathlib.Path | None:
    """The source checkout ``package_folder`` (this package's folder) sits in, or None when it
    is an installed package (one that holds its subpackages itself)."""
    if all((package_folder / name / "__init__.py").is_file() for name in CHECKOUT_SUBPACKAGES):
        return None
    root = package_folder.parent
    looks_like_checkout = (root / "pyproject.toml").is_file() and all(
        (root / name / "__init__.py").is_file() for name in CHECKOUT_SUBPACKAGES)
    return root if looks_like_checkout else None


_root = checkout_root(pathlib.Path(__file__).resolve().parent)
if _root is not None and not any(isinstance(f, _CheckoutFinder) for f in sys.meta_path):
    # Appended: an editable install's own finder, which maps the same folders, stays first.
    sys.meta_path.append(_CheckoutFinder(_root))
