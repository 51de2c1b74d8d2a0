"""Bedding: the subgrade modulus from the soil's stiffness, and a gap in the bedding lowers the
ring's stiffness as an independent model says.

The independent model is a Ritz solution of a thin inextensible ring on compression-only
Winkler springs: radial displacement w(a) = sum_{n>=1} c_n cos(n a) (symmetric about the
vertical; n = 1 is the rigid vertical translation), bending energy
(EI / 2 R^3) int (w'' + w)^2 da = (pi EI / 2 R^3) sum c_n^2 (n^2 - 1)^2, spring energy
(1/2) int k(a) w^2 R da with k = modulus x width x R_o / R x bedding of the sector, and the
spring slack (0.1 %) where w < 0, found by iterating the active set; a crown point load P.
It shares no code with the finite elements.
"""
import numpy as np
import pytest

from cavein.structural.config import Geometry, Joints, Layout, Lining, RingConfig, Soil, Solver
from cavein.structural.loads import sector_of
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.soil import SLACK
from cavein.structural.static import follow_path


def ring(modulus):
    return RingConfig(geometry=Geometry(thickness=0.001), layout=Layout((60.0,) * 6, 30.0),
                      joints=Joints(model="rigid"), soil=Soil(modulus=modulus), lining=Lining(section="elastic"),
                      solver=Solver(elements=192, load_steps=2))


def ritz_crown_deflection(cfg, P, bedding, terms=60):
    g, E = cfg.geometry, cfg.lining.elastic_modulus
    R, EI = g.centre_radius, E * g.width * g.thickness ** 3 / 12
    k = cfg.soil.modulus * g.width * g.outer_radius / R
    a = np.linspace(0.0, 2 * np.pi, 7201)[:-1]
    da = a[1] - a[0]
    n = np.arange(1, terms + 1)
    C = np.cos(np.outer(a, n))
    bed = sector_of(bedding, np.degrees(a))
    Kb = np.diag(np.pi * EI / R ** 3 * (n ** 2 - 1.0) ** 2)
    active = np.ones_like(a, bool)
    for _ in range(50):
        ks = k * bed * np.where(active, 1.0, SLACK) * R * da
        c = np.linalg.solve(Kb + C.T @ (ks[:, None] * C), -P * np.ones(terms))
        w = C @ c
        new = w >= 0
        if np.array_equal(new, active):
            break
        active = new
    return -w[0]


def fe_crown_deflection(cfg, P, bedding):
    model = RingModel(cfg)
    f = np.zeros(model.mesh.n_dofs)
    f[3 * model.node_nearest(0.0) + 1] = -P
    path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
                       LoadLevel(np.zeros(12), 0 * f, None, bedding), LoadLevel(np.zeros(12), f, None, bedding))
    assert path.completed
    return -path.u[3 * model.node_nearest(0.0) + 1]


def test_subgrade_modulus_is_the_cavity_stiffness():
    # Lame: a cavity of radius R in an infinite plane-strain medium under p moves p (1 + nu) R / E
    soil, R = Soil(young_modulus=2e6, poisson_ratio=0.25), 0.062
    assert soil.subgrade_modulus(R) == pytest.approx(2e6 / (1.25 * R))
    model = RingModel(RingConfig(soil=soil))
    assert model.soil.modulus == pytest.approx(2e6 / (1.25 * model.config.geometry.outer_radius))
    assert RingModel(RingConfig(soil=Soil(modulus=5e6))).soil.modulus == 5e6


@pytest.mark.parametrize("gone", [(), (180.0,), (90.0, 270.0), (150.0, 180.0, 210.0)])
def test_bedding_gap_lowers_the_stiffness_as_the_ritz_ring(gone):
    base = ring(1.0)
    g, E = base.geometry, base.lining.elastic_modulus
    EI, R = E * g.width * g.thickness ** 3 / 12, g.centre_radius
    # relative soil stiffness k R^4 / EI = 20: the springs and the bending share the load
    cfg = ring(20 * EI / (R ** 4 * g.width * g.outer_radius / R))
    P = 1e-4 * EI / R ** 2
    bedding = np.array([0.0 if a in gone else 1.0 for a in np.arange(0.0, 360.0, 30.0)])
    fe_full, ritz_full = fe_crown_deflection(cfg, P, np.ones(12)), ritz_crown_deflection(cfg, P, np.ones(12))
    fe, ritz = fe_crown_deflection(cfg, P, bedding), ritz_crown_deflection(cfg, P, bedding)
    print(f"gap {gone}: FE {fe / fe_full:.4f} x full-bedding deflection, Ritz {ritz / ritz_full:.4f}; "
          f"FE/Ritz {fe / ritz:.4f}")
    assert fe == pytest.approx(ritz, rel=0.02)
    assert fe / fe_full == pytest.approx(ritz / ritz_full, rel=0.01)
    if gone:
        assert fe > 1.05 * fe_full


def test_gone_sector_carries_nothing():
    cfg = ring(2e7)
    model = RingModel(cfg)
    u = np.zeros(model.mesh.n_dofs)
    u[1::3] = -1e-5                       # the ring sinks: the invert pushes into the soil
    bedding = np.ones(12)
    bedding[6] = 0.0
    f, _ = model.soil.evaluate(u, bedding)
    invert = model.soil.sector == 6
    assert np.all(f[1::3][invert] == 0.0) and np.all(f[0::3][invert] == 0.0)
    assert np.abs(f[1::3][model.soil.sector == 5]).max() > 0


def _crown_load_level(cfg, P, bedding):
    model = RingModel(cfg)
    nodal = np.zeros(model.mesh.n_dofs)
    nodal[3 * model.node_nearest(0.0) + 1] = -P
    return model, LoadLevel(np.zeros(12), nodal, None, bedding)


def test_the_bedding_goes_with_the_load_factor_from_the_last_equilibrium():
    base_cfg = ring(1.0)
    g, E = base_cfg.geometry, base_cfg.lining.elastic_modulus
    EI, R = E * g.width * g.thickness ** 3 / 12, g.centre_radius
    cfg = ring(20 * EI / (R ** 4 * g.width * g.outer_radius / R))
    P = 1e-4 * EI / R ** 2
    model, first = _crown_load_level(cfg, P, np.ones(12))
    path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(), LoadLevel.uniform(0.0), first)
    assert path.completed
    # The next moment: the same load, the soil gone behind the invert's three sectors.
    gone = np.ones(12)
    gone[5:8] = 0.0
    second = LoadLevel(np.zeros(12), first.nodal, None, gone)
    start = model.evaluate(path.u, path.state, first, second, 0.0)
    jump = model.evaluate(path.u, path.state, second, second, 0.0)   # the gapped bedding at once
    # At lam = 0 the model is the last moment's: its equilibrium holds, where the gapped
    # bedding put in at once leaves the springs' share out of balance.
    assert np.linalg.norm(start.residual) <= 1e-4 * np.linalg.norm(jump.residual)
    assert np.linalg.norm(jump.residual) == pytest.approx(np.linalg.norm(start.reference), rel=1e-9)
    # The springs' change enters d(residual)/d(lam) as the load rate the arc length follows.
    h = 1e-6
    up = model.evaluate(path.u, path.state, first, second, 0.5 + h).residual
    down = model.evaluate(path.u, path.state, first, second, 0.5 - h).residual
    rate = model.evaluate(path.u, path.state, first, second, 0.5).reference
    np.testing.assert_allclose((up - down) / (2 * h), -rate, rtol=1e-6, atol=1e-6 * np.abs(rate).max())
    # And the end is the target's equilibrium: the elastic ring on the gapped bedding.
    after = follow_path(model, path.u, path.state, first, second)
    assert after.completed
    crown = 3 * model.node_nearest(0.0) + 1
    assert -after.u[crown] == pytest.approx(fe_crown_deflection(cfg, P, gone), rel=1e-5)
