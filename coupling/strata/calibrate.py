"""Calibrate the bonded-disk soil against Mohr-Coulomb c and phi with DEM biaxial tests.

Each test (``lammps_inputs/biaxial.in``) builds a periodic square cell of the config's disks
at its target porosity (no walls, so no wall friction or boundary layer), compacts it
isotropically to a seating stress common to all tests, brings it to the confining stress
sigma3, bonds it there and shortens it axially at a constant strain rate while
``fix press/berendsen`` holds the lateral stress. The largest deviator up to
``axial_strain`` gives sigma1; three or more tests give the line
``sigma1 = Kp sigma3 + 2 c sqrt(Kp)`` with ``Kp = tan^2(45 deg + phi/2)``. The fit uses the
lateral stress measured at the peak, not the target: the servo holds it a few hundred Pa
above the target while the sample dilates.

Which peak that is depends on the confinement. At low sigma3 the bonds give a brittle peak
within the first 0.1 % of axial strain; at higher sigma3 the bonds break early and the
largest deviator is the frictional one after a few % of strain, which needs rolling
resistance (``[strata.contacts] rolling_friction``) to reach a sand's friction angle:
disks that roll freely give about 17 degrees whatever their sliding friction.

Units at the boundary are SI: stresses in Pa, lengths in m, rates in 1/s. Disks are 2D with
a unit thickness of 1 m, so bond strengths and contact forces are forces per metre of
thickness (N), and a stress is a force per metre of length divided by that 1 m.
"""
from __future__ import annotations

import math
import pathlib
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace
from multiprocessing import get_context

import lammps
import numpy as np

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.config.timestep import stable_timestep
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import load_plugin

MAX_INERTIAL_NUMBER = 1e-3
"""Above it a granular flow is no longer quasi-static (GDR MiDi 2004): inertia adds strength."""

DEFAULT_STRESSES = (2e3, 5e3, 10e3)
"""Confining stresses (Pa): the range at the tunnel of the model test (crown 0.4 m deep,
vertical stress about 0.4 m x 17 kN/m^3 = 7 kPa, lateral about half of it)."""


@dataclass(frozen=True)
class BiaxialSettings:
    """How one biaxial test is run (SI units); times in s, stresses in Pa, rates in 1/s.

    Every test compacts the cell to ``seat_stress`` (so all start from one packing), confines
    it to its sigma3, bonds it there and loads it to ``axial_strain``. The frictional peak of
    disks with rolling resistance comes at 3 to 5 % of axial strain (1 % missed it); the
    rate 0.1/s keeps the inertial number below 5e-4 for 2.5 to 5 mm disks at 2 kPa. The
    servo's ``modulus`` (1e6 Pa) is well below the bonded cell's stiffness (about 3e7 Pa:
    13 kPa of deviator at 0.04 % strain): the lower it is, the closer the servo follows the
    dilation (with 1e6 Pa it held sigma3 within 0.6 kPa of its target).
    """

    cell: float = 0.1
    rate: float = 0.1
    axial_strain: float = 0.05
    modulus: float = 1e6
    pdamp: float = 1e-3
    compact_rate: float = 0.5
    prep_friction: float = 0.0
    seat_stress: float = 1e3
    scale: float = 0.43
    expand_time: float = 0.02
    relax_time: float = 0.01
    hold_time: float = 0.02
    confine_time: float = 0.04
    sample_every: int = 500
    smooth: int = 5
    packings: int = 1

    def __post_init__(self) -> None:
        for name in ("cell", "rate", "axial_strain", "modulus", "pdamp", "compact_rate", "expand_time",
                     "relax_time", "hold_time", "confine_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)!r} must be > 0")
        if not 0 < self.scale < 1:
            raise ValueError(f"scale = {self.scale!r} must lie in (0, 1)")
        if not self.seat_stress > 0:
            raise ValueError(f"seat_stress = {self.seat_stress!r} must be > 0 Pa")
        if not (isinstance(self.packings, int) and 1 <= self.packings <= 20):
            raise ValueError(f"packings = {self.packings!r} must be a whole number in [1, 20]")
        if self.sample_every < 1 or self.smooth < 1:
            raise ValueError("sample_every and smooth must be whole numbers >= 1")

    def inertial_number(self, config: StrataConfig, sigma3: float) -> float:
        """``I = rate * d_mean * sqrt(rho / sigma3)``: quasi-static while I << 1e-3."""
        p = config.particles
        return self.rate * 0.5 * (p.d_min + p.d_max) * math.sqrt(p.density / sigma3)

    def check_quasi_static(self, config: StrataConfig, sigma3: float) -> None:
        """Refuse a test whose inertial number reaches ``MAX_INERTIAL_NUMBER``."""
        inertial = self.inertial_number(config, sigma3)
        if inertial >= MAX_INERTIAL_NUMBER:
            raise ValueError(f"rate = {self.rate!r} 1/s gives the inertial number I = {inertial:.2g} at "
                             f"sigma3 = {sigma3:g} Pa: must be < {MAX_INERTIAL_NUMBER:g} (quasi-static); "
                             f"lower the rate below {self.rate * MAX_INERTIAL_NUMBER / inertial:.3g} 1/s")


@dataclass(frozen=True)
class BiaxialResult:
    """Peak of one test: stresses (Pa) as running medians over ``smooth`` samples at the peak.

    ``residual_*`` are the mean stresses of the last quarter of the loading, after the peak:
    what is left once most bonds have broken.
    """

    sigma3_target: float
    packing_seed: int
    sigma3: float
    sigma1: float
    peak_deviator: float
    peak_strain: float
    porosity: float
    atoms: int
    bonds_created: int
    bonds_at_peak: int
    residual_sigma3: float
    residual_sigma1: float
    inertial_number: float
    seconds: float


@dataclass(frozen=True)
class MohrCoulombFit:
    """The line ``sigma1 = kp sigma3 + b`` fitted to the peaks; c in Pa, phi in degrees.

    The standard errors are the least-squares ones from the scatter of the peaks about the
    line (n - 2 degrees of freedom), carried to c and phi to first order: a c smaller than
    its standard error is not told apart from none by these tests.
    """

    cohesion: float
    friction_angle_deg: float
    kp: float
    intercept: float
    r_squared: float
    residuals: tuple[float, ...]
    cohesion_standard_error: float = 0.0
    friction_angle_standard_error_deg: float = 0.0


def _positive_array(name: str, values) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1 or array.size < 3:
        raise ValueError(f"{name} needs at least 3 values (one per test), got {array.size}")
    if not np.all(np.isfinite(array)) or np.any(array <= 0):
        raise ValueError(f"{name} must be finite and > 0 Pa, got {array.tolist()}")
    return array


def mohr_coulomb_fit(sigma3, sigma1) -> MohrCoulombFit:
    """Least-squares Mohr-Coulomb envelope through peak principal stresses (Pa, compression > 0).

    ``sigma1 = Kp sigma3 + 2 c sqrt(Kp)``, ``Kp = tan^2(45 deg + phi / 2)``.

    Examples
    --------
    >>> kp = math.tan(math.radians(45 + 35.56 / 2)) ** 2
    >>> s3 = [2e3, 5e3, 10e3]
    >>> fit = mohr_coulomb_fit(s3, [kp * s + 2 * 1810 * math.sqrt(kp) for s in s3])
    >>> round(fit.cohesion, 6), round(fit.friction_angle_deg, 6), round(fit.r_squared, 9)
    (1810.0, 35.56, 1.0)
    >>> round(fit.cohesion_standard_error, 6)
    0.0
    """
    s3 = _positive_array("sigma3", sigma3)
    s1 = _positive_array("sigma1", sigma1)
    if s1.size != s3.size:
        raise ValueError(f"sigma1 has {s1.size} values but sigma3 has {s3.size}")
    if np.ptp(s3) <= 0:
        raise ValueError("sigma3 must hold at least two different confining stresses")
    design = np.column_stack([s3, np.ones_like(s3)])
    (kp, intercept), *_ = np.linalg.lstsq(design, s1, rcond=None)
    if kp <= 0:
        raise ValueError(f"peak sigma1 falls with sigma3 (slope Kp = {kp:.4g}): no Mohr-Coulomb fit")
    residuals = s1 - (kp * s3 + intercept)
    total = float(np.sum((s1 - s1.mean()) ** 2))
    r_squared = 1.0 - float(np.sum(residuals ** 2)) / total if total > 0 else 1.0
    phi = 2.0 * math.degrees(math.atan(math.sqrt(kp))) - 90.0
    covariance = float(residuals @ residuals) / (s1.size - 2) * np.linalg.inv(design.T @ design)
    root = math.sqrt(kp)
    # c = b / (2 sqrt(kp)) and phi = 2 atan(sqrt(kp)) - 90 deg, linearised about the fit.
    dc = np.array([-intercept / (4.0 * kp * root), 1.0 / (2.0 * root)])
    dphi = math.degrees(1.0 / ((1.0 + kp) * root))
    return MohrCoulombFit(cohesion=float(intercept / (2.0 * root)), friction_angle_deg=phi,
                          kp=float(kp), intercept=float(intercept), r_squared=r_squared,
                          residuals=tuple(float(r) for r in residuals),
                          cohesion_standard_error=float(math.sqrt(max(dc @ covariance @ dc, 0.0))),
                          friction_angle_standard_error_deg=float(dphi * math.sqrt(max(covariance[0, 0], 0.0))))


def peak_of_history(history: np.ndarray, smooth: int) -> tuple[int, np.ndarray]:
    """Index of the peak deviator and the smoothed history (columns as in ``biaxial.in``).

    Stresses of a small cell fluctuate from sample to sample; a centred running median over
    ``smooth`` samples keeps single spikes from being taken for the peak. The first and last
    ``smooth // 2`` samples, whose window is incomplete, are never the peak.

    Examples
    --------
    >>> rows = np.array([[k, 1e-3 * k, 1.0, 1.0 + min(k, 6 - k), 0.2, 10] for k in range(7)], float)
    >>> index, smoothed = peak_of_history(rows, 1)
    >>> index, float(smoothed[index, 3] - smoothed[index, 2])
    (3, 3.0)
    """
    if history.ndim != 2 or history.shape[0] < smooth:
        raise ValueError(f"history holds {history.shape[0]} samples, fewer than smooth = {smooth}")
    edge = smooth // 2
    smoothed = history.copy()
    for column in (2, 3):
        windows = np.lib.stride_tricks.sliding_window_view(history[:, column], smooth)
        smoothed[edge:edge + windows.shape[0], column] = np.median(windows, axis=1)
    deviator = smoothed[:, 3] - smoothed[:, 2]
    deviator[:edge] = -np.inf
    deviator[edge + history.shape[0] - smooth + 1:] = -np.inf
    return int(np.argmax(deviator)), smoothed


def deck_variables(config: StrataConfig, settings: BiaxialSettings, sigma3: float,
                   history: pathlib.Path) -> dict[str, object]:
    """The variables of ``biaxial.in`` for one test of ``config`` at ``sigma3`` (Pa)."""
    p, c, b = config.particles, config.contacts, config.bonds
    dt = stable_timestep(config)
    steps = {name: max(1, int(round(getattr(settings, f"{name}_time") / dt)))
             for name in ("expand", "relax", "hold", "confine")}
    # LAMMPS random seeds must be > 0; a config's seed may be 0.
    return dict(cell=settings.cell, d_min=p.d_min, d_max=p.d_max, density=p.density, porosity=p.target_porosity,
                seed=p.seed + 1, scale=settings.scale, kn=c.kn, ks=c.ks, friction=c.friction,
                rolling_friction=c.rolling_friction,
                damping=c.damping, skin=0.3 * p.d_max, dt=dt, bonding="yes" if b.enabled else "no",
                gap_tolerance=b.gap_tolerance, **b.deck_variables(),
                seat_stress=settings.seat_stress,
                sigma3=sigma3, modulus=settings.modulus, pdamp=settings.pdamp,
                compact_rate=settings.compact_rate, prep_friction=settings.prep_friction,
                **{f"{name}_steps": n for name, n in steps.items()},
                rate=settings.rate, axial_strain=settings.axial_strain,
                sample_every=settings.sample_every, history=history)


def run_biaxial(config: StrataConfig, settings: BiaxialSettings, sigma3: float,
                folder: pathlib.Path) -> BiaxialResult:
    """Run one biaxial test at confining stress ``sigma3`` (Pa); logs go to ``folder``."""
    if not sigma3 > 0:
        raise ValueError(f"sigma3 = {sigma3!r} must be > 0 Pa")
    settings.check_quasi_static(config, sigma3)
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    tag = f"{sigma3:.0f}Pa"
    history_path = folder / f"biaxial_{tag}.txt"
    started = time.perf_counter()
    lmp = lammps.lammps(cmdargs=["-log", str(folder / f"biaxial_{tag}.log"), "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        run_deck(lmp, "biaxial.in", deck_variables(config, settings, sigma3, history_path))
        atoms = int(lmp.get_natoms())
        created = int(round(lmp.extract_fix("cavein_contacts", 0, 1, 0)))
    finally:
        lmp.close()
    history = np.loadtxt(history_path, ndmin=2)
    index, smoothed = peak_of_history(history, settings.smooth)
    sigma3_peak, sigma1_peak = float(smoothed[index, 2]), float(smoothed[index, 3])
    return BiaxialResult(sigma3_target=float(sigma3), packing_seed=config.particles.seed, sigma3=sigma3_peak, sigma1=sigma1_peak,
                         peak_deviator=sigma1_peak - sigma3_peak, peak_strain=float(history[index, 1]),
                         porosity=float(history[0, 4]), atoms=atoms, bonds_created=created,
                         bonds_at_peak=int(history[index, 5]),
                         residual_sigma3=float(history[-len(history) // 4:, 2].mean()),
                         residual_sigma1=float(history[-len(history) // 4:, 3].mean()),
                         inertial_number=settings.inertial_number(config, sigma3),
                         seconds=time.perf_counter() - started)


@dataclass(frozen=True)
class Calibration:
    """The tests of one calibration and their Mohr-Coulomb fit."""

    config: StrataConfig
    settings: BiaxialSettings
    tests: tuple[BiaxialResult, ...]
    fit: MohrCoulombFit
    residual_fit: MohrCoulombFit
    seconds: float

    def as_dict(self) -> dict:
        return {"config": asdict(self.config), "settings": asdict(self.settings),
                "tests": [asdict(t) for t in self.tests], "fit": asdict(self.fit),
                "residual_fit": asdict(self.residual_fit), "seconds": self.seconds}


def _run_one(args) -> BiaxialResult:
    return run_biaxial(*args)


def calibrate(config: StrataConfig, folder: pathlib.Path, stresses=DEFAULT_STRESSES,
              settings: BiaxialSettings = BiaxialSettings(), workers: int = 1) -> Calibration:
    """Biaxial tests at every confining stress of ``stresses`` (Pa) and their Mohr-Coulomb fit.

    With ``workers`` > 1 the tests run in that many separate processes (one LAMMPS each).
    With ``settings.packings`` > 1 every stress is tested on that many packings (particle
    seeds ``seed``, ``seed + 1``, ...; logs in ``folder/packing_<seed>``) and the fit goes
    through all peaks: the peaks of one 700-disk cell scatter by several %, and the fit's
    cohesion with them.
    """
    stresses = tuple(float(s) for s in _positive_array("stresses", stresses))
    for sigma3 in stresses:
        settings.check_quasi_static(config, sigma3)
    started = time.perf_counter()
    jobs = []
    for k in range(settings.packings):
        packing = replace(config, particles=replace(config.particles, seed=config.particles.seed + k))
        where = pathlib.Path(folder) / f"packing_{packing.particles.seed}" if settings.packings > 1 else pathlib.Path(folder)
        jobs += [(packing, settings, s, where) for s in stresses]
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            tests = tuple(pool.map(_run_one, jobs))
    else:
        tests = tuple(_run_one(job) for job in jobs)
    fit = mohr_coulomb_fit([t.sigma3 for t in tests], [t.sigma1 for t in tests])
    residual = mohr_coulomb_fit([t.residual_sigma3 for t in tests], [t.residual_sigma1 for t in tests])
    return Calibration(config=config, settings=settings, tests=tests, fit=fit, residual_fit=residual,
                       seconds=time.perf_counter() - started)


def with_bond_strength(config: StrataConfig, strength: float) -> StrataConfig:
    """``config`` with equal tensile and shear bond strengths ``strength``: N per metre, or Pa
    when the config gives its strengths as stresses."""
    if config.bonds.by_stress:
        return replace(config, bonds=replace(config.bonds, tensile_stress=strength, shear_stress=strength))
    return replace(config, bonds=replace(config.bonds, tensile_strength=strength, shear_strength=strength))
