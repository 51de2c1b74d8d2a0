"""Section response of a segment: axial force and bending moment from the
centre-line strain and curvature, with the tangent, layer by layer.

Fibre strain is ``eps - z * kappa`` with ``z`` outward from the centre line;
``M = -sum(sigma A z)`` is then positive with tension on the inside, the
paper's sign. Six lining layers sit at Gauss-Legendre points of the depth
(weights as layer areas), so the elastic E A and E I are exact.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import Lining, Geometry
>>> sec = make_section(Lining(section="elastic", elastic_modulus=1e9), Geometry())
>>> st = sec.initial_state(1)
>>> out = sec.response(np.zeros(1), np.array([1.0]), st)
>>> round(float(out.moment[0]) / (1e9 * 0.024 * 0.007**3 / 12), 6)
1.0
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.structural.config import Geometry, Lining
from cavein.structural.materials import ConcreteLaw, SteelLaw


@dataclass
class SectionState:
    """Committed history at each integration point (empty for elastic)."""

    e_min: np.ndarray
    steel_plastic: np.ndarray


@dataclass
class SectionResponse:
    axial: np.ndarray
    moment: np.ndarray
    d_nn: np.ndarray
    d_nm: np.ndarray
    d_mm: np.ndarray
    state: SectionState


@dataclass(frozen=True)
class ElasticSection:
    """Exact linear elastic rectangle."""

    ea: float
    ei: float
    ga: float
    bending_reference: float

    def initial_state(self, n: int) -> SectionState:
        z = np.zeros((n, 0))
        return SectionState(z, z.copy())

    def response(self, eps, kappa, state: SectionState, secant: bool = False) -> SectionResponse:
        one = np.ones_like(eps)
        return SectionResponse(self.ea * eps, self.ei * kappa, self.ea * one,
                               0.0 * one, self.ei * one, state)

    def hinge(self, response: SectionResponse, state: SectionState) -> np.ndarray:
        return np.zeros(response.axial.shape, dtype=bool)


@dataclass(frozen=True)
class LayeredSection:
    """Lining layers plus steel layers."""

    z_c: np.ndarray
    a_c: np.ndarray
    z_s: np.ndarray
    a_s: np.ndarray
    concrete: ConcreteLaw
    steel: SteelLaw
    ga: float
    bending_reference: float

    def initial_state(self, n: int) -> SectionState:
        return SectionState(np.zeros((n, self.z_c.size)), np.zeros((n, self.z_s.size)))

    def response(self, eps, kappa, state: SectionState, secant: bool = False) -> SectionResponse:
        ec = eps[:, None] - self.z_c[None, :] * kappa[:, None]
        sc, dc, emin = self.concrete.stress(ec, state.e_min, secant)
        es = eps[:, None] - self.z_s[None, :] * kappa[:, None]
        ss, ds, ep = self.steel.stress(es, state.steel_plastic)
        ac, zc, as_, zs = self.a_c, self.z_c, self.a_s, self.z_s
        axial = sc @ ac + ss @ as_
        moment = -(sc @ (ac * zc) + ss @ (as_ * zs))
        d_nn = dc @ ac + ds @ as_
        d_nm = -(dc @ (ac * zc) + ds @ (as_ * zs))
        d_mm = dc @ (ac * zc ** 2) + ds @ (as_ * zs ** 2)
        return SectionResponse(axial, moment, d_nn, d_nm, d_mm, SectionState(emin, ep))

    def hinge(self, response: SectionResponse, state: SectionState) -> np.ndarray:
        """A section is a plastic hinge once a layer has crushed and its bending
        stiffness at constant axial force has dropped below 2 % of elastic."""
        d_nn = np.where(np.abs(response.d_nn) > 0, response.d_nn, 1e-30)
        condensed = response.d_mm - response.d_nm ** 2 / d_nn
        crushed = self.concrete.crushed(state.e_min).any(axis=1)
        return crushed & (condensed < 0.02 * self.bending_reference)


def make_section(lining: Lining, geometry: Geometry):
    """The section the lining config asks for."""
    t, b = geometry.thickness, geometry.width
    E = lining.elastic_modulus
    G = E / (2 * (1 + lining.poisson_ratio))
    ga = 5.0 / 6.0 * G * b * t
    ei = E * b * t ** 3 / 12
    if lining.section == "elastic":
        return ElasticSection(E * b * t, ei, ga, ei)
    for z in lining.steel_positions:
        if not abs(z) < t / 2:
            raise ValueError(f"lining.steel_positions must lie inside the section "
                             f"(|z| < {t / 2} m), got {z}")
    x, w = np.polynomial.legendre.leggauss(int(lining.concrete_layers))
    concrete = ConcreteLaw(lining.compressive_strength, E, lining.tensile_strength_ratio,
                           lining.residual_strength_ratio, lining.ultimate_strain_ratio)
    steel = SteelLaw(lining.steel_modulus, lining.steel_yield, lining.steel_hardening_ratio)
    return LayeredSection(0.5 * t * x, 0.5 * t * w * b, np.asarray(lining.steel_positions, float),
                          np.asarray(lining.steel_areas, float), concrete, steel, ga, ei)
