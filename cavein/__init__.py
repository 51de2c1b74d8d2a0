"""cavein's Python API: run the study of a leakage-induced tunnel collapse, and open its
results as pandas and xarray.

The model lives in :mod:`coupling` (the strata, the coupled run, the study, the report)
and :mod:`structural` (the segmental ring); this package is the short way in.

Functions
---------
load_config(path) -> coupling.config.study.StudyConfig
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

pandas and xarray are optional: ``pip install 'cavein[analysis]'``; without them the
series is still there as numpy (``Run.series``), and ``to_pandas``/``to_xarray`` raise an
ImportError that names the extra. ``python -m cavein`` is the ``cavein`` command.

Examples
--------
>>> import cavein
>>> sorted(cavein.__all__)
['EnsembleRun', 'Run', '__version__', 'load_config', 'open_ensemble', 'open_run', 'run']

A notebook, after ``cavein run examples/tiny.toml --out runs/tiny``::

    run = cavein.open_run("runs/tiny")
    crown = run.to_xarray()["sector_pressure_kpa"].sel(sector_angle=0)
    crown.plot()
    [(m.number, m.kind, m.time_s) for m in run.moments]
"""
from cavein.ensemble import EnsembleRun, open_ensemble
from cavein.rundir import Run, open_run
from cavein.study import load_config, run
from coupling import __version__

__all__ = ["EnsembleRun", "Run", "__version__", "load_config", "open_ensemble", "open_run", "run"]
