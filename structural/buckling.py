"""Critical pressure of the ring from the tangent along the fundamental path.

Under a dead radial load a rigid spin of the ring is itself unstable, so
build the model with ``supports="symmetric"`` to look at ovalisation.
The tangent is linear in the load level to first order, so with tangents at
two levels ``K(l) ~ K0 + l (K1 - K0) / l1`` the critical level solves the
generalised eigenproblem ``K0 x = -mu (K1 - K0) x``. One refinement re-linearises
at 90 % of the first estimate.

Examples
--------
>>> from cavein.structural.config import RingConfig, Joints, Soil, Lining, Layout
>>> cfg = RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False),
...                  lining=Lining(section="elastic"))
>>> q = critical_pressure(RingModel(cfg), 1e3)
>>> q > 0
True
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import eig

from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.static import newton


def _level(model, p, u):
    base, target = LoadLevel.uniform(0.0), LoadLevel.uniform(p)
    out = newton(model, u, model.initial_state(), base, target, 1.0)
    if out is None:
        raise RuntimeError(f"no equilibrium on the fundamental path at {p} Pa")
    return out


def _lowest(K0, K1, p1):
    vals = eig(K0.toarray(), -(K1 - K0).toarray(), right=False)
    vals = vals[np.isfinite(vals)]
    real = vals[(np.abs(vals.imag) < 1e-6 * np.abs(vals)) & (vals.real > 0)].real
    return float(real.min()) * p1


def critical_pressure(model: RingModel, trial_pressure: float) -> float:
    """Uniform sector pressure (Pa) at which the tangent becomes singular."""
    u0 = np.zeros(model.mesh.n_dofs)
    state = model.initial_state()
    flat = LoadLevel.uniform(0.0)
    K0 = model.evaluate(u0, state, flat, flat, 0.0).tangent
    u1, ev1 = _level(model, trial_pressure, u0)
    estimate = _lowest(K0, ev1.tangent, trial_pressure)
    p_near = 0.9 * estimate
    u2, ev2 = _level(model, p_near, u1 * p_near / trial_pressure)
    u3, ev3 = _level(model, 0.95 * p_near, u2 * 0.95)
    # linearise between two nearby levels just below the critical one
    dK = (ev2.tangent - ev3.tangent)
    vals = eig(ev2.tangent.toarray(), -dK.toarray(), right=False)
    vals = vals[np.isfinite(vals)]
    real = vals[(np.abs(vals.imag) < 1e-6 * np.abs(vals)) & (vals.real > 0)].real
    return p_near + float(real.min()) * 0.05 * p_near
