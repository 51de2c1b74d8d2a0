"""Direct tension tests of the bonded-disk soil: the tension its bonds carry.

A biaxial peak at low bond strengths is friction's (80-93 % of the bonds have broken by
it), so the cohesion fitted through such peaks is an intercept extrapolated to zero
confinement, often within its standard error of none. Friction carries no tension: a cell
pulled apart carries only what its bonds carry, so a direct tension test measures the bonds'
share of the strength directly.

Each test (``lammps_inputs/tension.in``) builds and bonds the cell as a biaxial test does
(``common/bonded_cell.in``: the same packing, confined to ``bonding_stress`` and bonded
there), unloads it to zero stress, then lengthens it at a constant true strain rate while the
lateral stress is held at zero. The tensile strength is the largest tension ``-sigma_yy``,
a running median over ``smooth`` samples. Units are SI at the boundary: stresses in Pa per
unit thickness (1 m), rates in 1/s.

Examples
--------
A history whose tension rises to 1.2 kPa and falls after the bonds break:

>>> rows = [[k, 1e-5 * k, 0.0, -min(k, 12 - k) * 100.0, 0.2, 1000 - 10 * k, 5 * k, 0] for k in range(13)]
>>> index, tension = tensile_peak(np.array(rows, float), smooth=1)
>>> index, float(tension)
(6, 600.0)
"""
from __future__ import annotations

import math
import pathlib
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from multiprocessing import get_context

import lammps
import numpy as np

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.config.timestep import stable_timestep
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import load_plugin
from cavein.coupling.strata.calibrate import BiaxialSettings, deck_variables


@dataclass(frozen=True)
class TensionSettings:
    """How one direct tension test is run (SI units: s, Pa, 1/s).

    ``preparation`` builds and bonds the cell (its cell size, compaction, servo and times;
    its loading fields are not used). The tension peak of a cell of stiffness about 3e7 Pa
    comes at a strain of about 1e-4, a few ms at ``rate`` = 0.01/s: many times the 0.85 ms
    an elastic wave takes across a 0.1 m cell, so the test is quasi-static (halving the rate
    moves the peak by a few %: ``docs/validation.md``). ``axial_strain`` takes the cell well
    past the peak, to where it has parted.
    """

    preparation: BiaxialSettings = field(default_factory=BiaxialSettings)
    bonding_stress: float = 2e3
    rate: float = 0.01
    axial_strain: float = 0.002
    unload_time: float = 0.02
    sample_every: int = 100
    smooth: int = 3

    def __post_init__(self) -> None:
        for name in ("bonding_stress", "rate", "axial_strain", "unload_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)!r} must be > 0")
        if not self.axial_strain < 0.1:
            raise ValueError(f"axial_strain = {self.axial_strain!r} must lie in (0, 0.1): a tension "
                             "test ends once the cell has parted")
        if self.sample_every < 1 or self.smooth < 1:
            raise ValueError("sample_every and smooth must be whole numbers >= 1")


@dataclass(frozen=True)
class TensionResult:
    """Peak of one direct tension test; stresses in Pa (tension positive), counts of bonds.

    ``broken_in_tension`` and ``broken_in_shear`` count the bonds that broke during the pull
    up to the peak; ``bonds_at_start`` are those intact when the pull began.
    """

    packing_seed: int
    bonding_stress: float
    tensile_strength: float
    peak_strain: float
    lateral_stress_at_peak: float
    porosity: float
    atoms: int
    bonds_created: int
    bonds_at_start: int
    bonds_at_peak: int
    broken_in_tension: int
    broken_in_shear: int
    seconds: float


@dataclass(frozen=True)
class TensileStrength:
    """The tests of one soil and their mean tensile strength (Pa) with its standard error.

    With one packing the standard error is not known and is NaN.
    """

    config: StrataConfig
    settings: TensionSettings
    tests: tuple[TensionResult, ...]
    mean: float
    standard_error: float
    seconds: float

    def as_dict(self) -> dict:
        return {"settings": asdict(self.settings), "tests": [asdict(t) for t in self.tests],
                "mean_pa": self.mean, "standard_error_pa": self.standard_error, "seconds": self.seconds}


def tensile_peak(history: np.ndarray, smooth: int) -> tuple[int, float]:
    """Index of the largest tension ``-sigma_yy`` (a centred running median over ``smooth``
    samples) and that tension (Pa). The first and last ``smooth // 2`` samples are never the peak."""
    if history.ndim != 2 or history.shape[0] < smooth:
        raise ValueError(f"history holds {history.shape[0]} samples, fewer than smooth = {smooth}")
    edge = smooth // 2
    windows = np.lib.stride_tricks.sliding_window_view(-history[:, 3], smooth)
    tension = np.full(history.shape[0], -np.inf)
    tension[edge:edge + windows.shape[0]] = np.median(windows, axis=1)
    index = int(np.argmax(tension))
    return index, float(tension[index])


def tension_variables(config: StrataConfig, settings: TensionSettings, history: pathlib.Path) -> dict[str, object]:
    """The variables of ``tension.in`` for one test of ``config``."""
    variables = deck_variables(config, settings.preparation, settings.bonding_stress, history)
    variables.update(rate=settings.rate, axial_strain=settings.axial_strain, sample_every=settings.sample_every,
                     unload_steps=max(1, int(round(settings.unload_time / stable_timestep(config)))))
    return variables


def run_tension(config: StrataConfig, settings: TensionSettings, folder: pathlib.Path) -> TensionResult:
    """Run one direct tension test of ``config``; its log and history go to ``folder``."""
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    history_path = folder / "tension.txt"
    started = time.perf_counter()
    lmp = lammps.lammps(cmdargs=["-log", str(folder / "tension.log"), "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        run_deck(lmp, "tension.in", tension_variables(config, settings, history_path))
        atoms = int(lmp.get_natoms())
        created = int(round(lmp.extract_fix("cavein_contacts", 0, 1, 0)))
    finally:
        lmp.close()
    history = np.loadtxt(history_path, ndmin=2)
    index, tension = tensile_peak(history, settings.smooth)
    start = history[0]
    return TensionResult(packing_seed=config.particles.seed, bonding_stress=settings.bonding_stress,
                         tensile_strength=tension, peak_strain=float(history[index, 1]),
                         lateral_stress_at_peak=float(history[index, 2]), porosity=float(start[4]),
                         atoms=atoms, bonds_created=created, bonds_at_start=int(start[5]),
                         bonds_at_peak=int(history[index, 5]),
                         broken_in_tension=int(history[index, 6] - start[6]),
                         broken_in_shear=int(history[index, 7] - start[7]),
                         seconds=time.perf_counter() - started)


def _run_one(args) -> TensionResult:
    return run_tension(*args)


def tensile_strength(config: StrataConfig, folder: pathlib.Path, settings: TensionSettings = TensionSettings(),
                     workers: int = 1) -> TensileStrength:
    """Direct tension tests of ``config`` on ``settings.preparation.packings`` packings
    (particle seeds ``seed``, ``seed + 1``, ...; logs in ``folder/packing_<seed>``), their
    mean tensile strength and its standard error over the packings."""
    started = time.perf_counter()
    jobs = []
    for k in range(settings.preparation.packings):
        packing = replace(config, particles=replace(config.particles, seed=config.particles.seed + k))
        jobs.append((packing, settings, pathlib.Path(folder) / f"packing_{packing.particles.seed}"))
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            tests = tuple(pool.map(_run_one, jobs))
    else:
        tests = tuple(_run_one(job) for job in jobs)
    strengths = np.array([t.tensile_strength for t in tests])
    error = float(strengths.std(ddof=1) / math.sqrt(strengths.size)) if strengths.size > 1 else math.nan
    return TensileStrength(config=config, settings=settings, tests=tests, mean=float(strengths.mean()),
                           standard_error=error, seconds=time.perf_counter() - started)
