"""Regression on reference dumps: a short deterministic leakage run against stored frames.

The run is the tiny example for two coupling intervals with a dump at every interval
(serial: the same binaries give the same numbers bit for bit). Its dumps are compared
with ``tests/data/regression/atoms.*.dump`` through MDAnalysis: the same disks, positions
within 1e-7 m (a 30,000th of the smallest disk) and velocities within 1e-5 m/s.

When the physics changes on purpose, regenerate the references and commit them with the
change that explains them::

    python tests/test_regression.py --regenerate
"""
from __future__ import annotations

import dataclasses
import pathlib
import shutil
import sys
import tempfile
import warnings

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REFERENCE = HERE / "data" / "regression"
POSITION_TOLERANCE = 1e-7   # m
VELOCITY_TOLERANCE = 1e-5   # m/s


def regression_run(out: pathlib.Path, cache: pathlib.Path | None = None) -> list[pathlib.Path]:
    from coupling.leakage import run_leakage
    from coupling.run_config import load_run_config

    config = load_run_config(HERE.parent / "examples" / "tiny.toml")
    config = dataclasses.replace(config, coupling=dataclasses.replace(
        config.coupling, duration=0.02, snapshot_every=1, checkpoint_every=2))
    run_leakage(config, out, cache=cache or out / "beds", progress=False)
    return sorted((out / "dumps").glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))


def load(path: pathlib.Path):
    import MDAnalysis as mda

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no masses or dt in a dump: MDAnalysis says so
        universe = mda.Universe(str(path), topology_format="LAMMPSDUMP", format="LAMMPSDUMP")
    atoms = universe.atoms
    order = np.argsort(atoms.ids)
    return atoms.ids[order], atoms.positions[order, :2].astype(float), atoms.velocities[order, :2].astype(float)


def test_dumps_match_the_references(tmp_path, bed_cache):
    references = sorted(REFERENCE.glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    assert len(references) == 3, "reference dumps missing: see the module docstring"
    produced = regression_run(tmp_path, bed_cache)
    assert [p.name for p in produced] == [p.name for p in references]
    for new, old in zip(produced, references):
        ids_new, x_new, v_new = load(new)
        ids_old, x_old, v_old = load(old)
        np.testing.assert_array_equal(ids_new, ids_old)
        np.testing.assert_allclose(x_new, x_old, rtol=0, atol=POSITION_TOLERANCE)
        np.testing.assert_allclose(v_new, v_old, rtol=0, atol=VELOCITY_TOLERANCE)


if __name__ == "__main__" and "--regenerate" in sys.argv:
    with tempfile.TemporaryDirectory() as work:
        dumps = regression_run(pathlib.Path(work))
        shutil.rmtree(REFERENCE, ignore_errors=True)
        REFERENCE.mkdir(parents=True)
        for dump in dumps:
            shutil.copy(dump, REFERENCE / dump.name)
        print(f"wrote {len(dumps)} reference dumps to {REFERENCE}")
