"""The bed at rest over packing seeds: one bed per seed (:func:`cavein.coupling.strata.bed.build_bed`,
reused from the bed cache), its 12 sector loads and the geostatic pressure it is judged
against (:mod:`cavein.coupling.report.at_rest`'s reference: the bed's own porosity, surface
and K, measured in its free field), beside the geostatic pressure with Jaky's K0 of
``[report] friction_angle_deg``. ``cavein ensemble --at-rest`` and the bed's ensemble tests
use it; the cost of a whole study per seed is left out.

Loads in kPa, forces in N/m, times in s.
"""
from __future__ import annotations

import dataclasses
import pathlib
import time
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.study import StudyConfig
from cavein.coupling.strata.bed import Bed, build_bed, load_bed
from cavein.coupling.strata.geostatic import at_rest_coefficient, buoyant_unit_weight, geostatic_pressure_kpa


@dataclass(frozen=True)
class BedMember:
    """One seed's bed at rest: its sector loads and geostatic pressure (kPa, with the bed's
    own K), the bed, the wall-clock seconds its build took here (0 when it came from the
    cache), and the geostatic pressure with Jaky's K0 (kPa)."""

    seed: int
    loads_kpa: np.ndarray
    geostatic_kpa: np.ndarray
    bed: Bed
    build_s: float
    jaky_geostatic_kpa: np.ndarray | None = None

    def to_dict(self) -> dict:
        return {"seed": self.seed, "sector_pressure_kpa": [float(v) for v in self.loads_kpa],
                "geostatic_kpa": [float(v) for v in self.geostatic_kpa], "atoms": self.bed.atoms,
                "porosity": self.bed.porosity, "surface_m": self.bed.surface,
                "tunnel_uplift_N_per_m": self.bed.tunnel_uplift,
                "replaced_weight_N_per_m": self.bed.replaced_weight, "bed_key": self.bed.key,
                "build_s": self.build_s, "lateral_stress_ratio": self.bed.lateral_stress_ratio,
                "free_field_vertical_ratio": self.bed.free_field_vertical_ratio,
                "jaky_geostatic_kpa": None if self.jaky_geostatic_kpa is None
                else [float(v) for v in self.jaky_geostatic_kpa]}


def with_seed(study: StudyConfig, seed: int) -> StudyConfig:
    """``study`` with its packing seed (``strata.particles.seed``) set to ``seed``."""
    strata = study.run.strata
    strata = dataclasses.replace(strata, particles=dataclasses.replace(strata.particles, seed=seed))
    return dataclasses.replace(study, run=dataclasses.replace(study.run, strata=strata))


def geostatic_of(study: StudyConfig, bed: Bed, jaky: bool = False) -> np.ndarray:
    """The geostatic normal pressure (kPa) on the 12 sectors of ``bed``: with the bed's own K
    (its free field's, measured at rest), or with Jaky's K0 of ``[report] friction_angle_deg``
    (also when the bed has no free field to measure K in)."""
    strata = study.run.strata
    k = bed.lateral_stress_ratio
    if jaky or k is None:
        k = at_rest_coefficient(study.report.friction_angle_deg)
    return geostatic_pressure_kpa(strata.tunnel_geometry, bed.surface,
                                  buoyant_unit_weight(bed.porosity, strata.particles.density), k)


def bed_member(study: StudyConfig, seed: int, cache: pathlib.Path, comm=None) -> BedMember:
    """Build (or reuse) the bed of ``study`` at packing seed ``seed`` (collective under MPI)."""
    seeded = with_seed(study, seed)
    cached = load_bed(pathlib.Path(cache) / f"bed-{seeded.run.strata.bed_key()}") is not None
    started = time.perf_counter()
    bed = build_bed(seeded.run.strata, pathlib.Path(cache), comm=comm)
    return BedMember(seed, np.asarray(bed.sector_pressure_kpa, dtype=float), geostatic_of(seeded, bed), bed,
                     0.0 if cached else time.perf_counter() - started, geostatic_of(seeded, bed, jaky=True))
