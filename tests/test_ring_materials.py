"""Layer laws and the layered section against hand results."""
import numpy as np
import pytest

from cavein.structural.config import Geometry, Lining
from cavein.structural.materials import ConcreteLaw, SteelLaw
from cavein.structural.section import make_section


def test_lining_crushes_softens_and_remembers():
    law = ConcreteLaw(strength=1.1e6, modulus=0.71e9)
    e0 = law.peak_strain
    e = -np.array([0.5 * e0, e0, 1.5 * e0, 3 * e0])
    s, d, _ = law.stress(e, np.zeros(4))
    assert s[0] == pytest.approx(-1.1e6 * 0.75)          # parabola at half the peak strain
    assert s[1] == pytest.approx(-1.1e6) and abs(d[1]) < 1e-3 * law.modulus
    assert s[2] == pytest.approx(-1.1e6 * 0.6) and d[2] < 0  # halfway down the softening line
    assert s[3] == pytest.approx(-0.2 * 1.1e6)            # residual
    # unloading from 1.5 e0 goes back along the secant to the origin
    s_back, d_back, e_min = law.stress(np.array([-0.75 * e0]), np.array([-1.5 * e0]))
    assert s_back[0] == pytest.approx(-0.3 * 1.1e6) and d_back[0] == pytest.approx(0.6 * 1.1e6 / (1.5 * e0))
    assert e_min[0] == -1.5 * e0
    # little tension: capped at 10 % of the strength
    s_t, _, _ = law.stress(np.array([1.0]), np.zeros(1))
    assert s_t[0] == pytest.approx(0.11e6)


def test_steel_yields_with_hardening():
    steel = SteelLaw(modulus=4e9, yield_stress=8e6, hardening_ratio=0.01)
    ey = 8e6 / 4e9
    s, d, ep = steel.stress(np.array([3 * ey]), np.zeros(1))
    assert s[0] == pytest.approx(8e6 + 0.01 * 4e9 * 2 * ey)
    assert d[0] == pytest.approx(0.01 * 4e9)
    s2, d2, _ = steel.stress(np.array([2 * ey]), ep)  # elastic unloading
    assert s2[0] == pytest.approx(s[0] - 4e9 * ey) and d2[0] == 4e9


def test_layered_section_is_exact_when_elastic():
    g = Geometry()
    lining = Lining()
    sec = make_section(lining, g)
    st = sec.initial_state(1)
    k = 1e-10  # tiny curvature: all layers on their initial slope
    out = sec.response(np.zeros(1), np.array([k]), st)
    E, b, t = lining.elastic_modulus, g.width, g.thickness
    ei = E * b * t ** 3 / 12 + lining.steel_modulus * sum(a * z ** 2 for a, z in zip(lining.steel_areas, lining.steel_positions))
    assert out.d_mm[0] == pytest.approx(ei, rel=1e-6)
    assert out.d_nn[0] == pytest.approx(E * b * t + lining.steel_modulus * sum(lining.steel_areas), rel=1e-6)
    assert out.moment[0] == pytest.approx(ei * k, rel=1e-3)


def test_crushed_section_is_a_hinge():
    g, lining = Geometry(), Lining()
    sec = make_section(lining, g)
    st = sec.initial_state(1)
    # bend far enough that the outer layers pass the peak strain under compression
    kappa = np.array([8 * 2 * lining.compressive_strength / lining.elastic_modulus / g.thickness])
    out = sec.response(np.array([-1e-3]), kappa, st)
    assert sec.hinge(out, out.state)[0]
    small = sec.response(np.zeros(1), np.array([1e-4]), st)
    assert not sec.hinge(small, small.state)[0]
