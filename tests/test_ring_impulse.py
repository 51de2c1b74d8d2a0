"""The dynamic ring under an impulse on a single sector: before any spring acts, its momentum
changes by exactly the impulse of the load; once bedding springs act, it no longer does.

The load is the crown sector's hat of pressure p (dead, so its direction is fixed) rising
over tau and then held; F is its (downward) resultant. With no bedding (every sector's soil gone) nothing but the load acts on the
ring's vertical translation, so the momentum at time T is F (T - tau / 2): Newmark's
trapezoidal rule (alpha = 0) integrates the piecewise linear force exactly.
"""
import numpy as np
import pytest

from cavein.structural.config import Joints, Layout, Loading, RingConfig, Soil, Solver
from cavein.structural.dynamic import _reduce, integrate, mass_matrix
from cavein.structural.model import LoadLevel, RingModel


def crown_impulse(bedding, alpha=0.0):
    # the Shanghai layout is symmetric about the vertical: the invert ux support carries nothing
    cfg = RingConfig(
                     loading=Loading(follower=False), soil=Soil(), solver=Solver(elements=96))
    model = RingModel(cfg)
    p = np.zeros(12)
    p[0] = 20e3
    tau, T, dt = 2e-4, 1e-3, 2e-5
    out = integrate(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
                    LoadLevel(np.zeros(12), None, None, bedding), LoadLevel(p, None, None, bedding),
                    rise_time=tau, duration=T, time_step=dt, damping_ratio=0.0, alpha=alpha)
    assert out.completed
    M = mass_matrix(model)
    v = _reduce(model, out.velocity)
    e_y = np.zeros(model.mesh.n_dofs)
    e_y[1::3] = 1.0
    e_x = np.zeros(model.mesh.n_dofs)
    e_x[0::3] = 1.0
    # the resultant of the assembled load (on the polygon of nodes: within 1e-3 of the
    # circle's p R_o w 2 (1 - cos t) / t, t = 30 deg, see test_ring_loads)
    F = -float(model.pressure.force(np.zeros(model.mesh.n_dofs), p, follower=False)[1::3].sum())
    momentum_y = float(_reduce(model, e_y) @ (M @ v))
    momentum_x = float(_reduce(model, e_x) @ (M @ v)) if alpha == 0.0 else 0.0
    return momentum_y, momentum_x, -F * (T - tau / 2), out


def test_momentum_equals_the_impulse_without_bedding():
    py, px, impulse, out = crown_impulse(np.zeros(12))
    print(f"momentum {py:.6e} N s, impulse {impulse:.6e} N s, horizontal {px:.2e}")
    assert py == pytest.approx(impulse, rel=1e-6)
    assert abs(px) < 1e-6 * abs(impulse)


def test_bedding_springs_take_momentum_once_they_act():
    py, _, impulse, _ = crown_impulse(np.ones(12))
    # the crown load ovalises the ring before it sinks: the upper waists move out into their
    # springs, whose reaction points inward and down, so here the springs add downward momentum
    print(f"bedded: momentum {py:.4e} of impulse {impulse:.4e}")
    assert abs(py - impulse) > 5e-3 * abs(impulse)
