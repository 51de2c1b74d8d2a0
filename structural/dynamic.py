"""Implicit dynamics with the HHT-alpha method (Newmark for ``alpha = 0``) for impact loads.

The load rises linearly from the base to the target over ``rise_time`` and
then holds; the ring is integrated for ``duration``. Mass is consistent
(``rho A`` for translations, ``rho I`` for the rotation) and damping is
mass-proportional, tuned to ``damping_ratio`` at the ring's lowest bending
mode (``n = 2``, ``omega^2 = 36 E I / (5 rho A R^4)``).

Examples
--------
>>> import numpy as np
>>> from structural.config import RingConfig, Joints, Soil, Lining
>>> from structural.model import RingModel, LoadLevel
>>> model = RingModel(RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False),
...                              lining=Lining(section="elastic")))
>>> out = integrate(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
...                 LoadLevel.uniform(0.0), LoadLevel.uniform(1e3), rise_time=1e-4,
...                 duration=2e-4, time_step=2e-5, damping_ratio=0.0)
>>> out.completed
True
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.sparse.linalg import spsolve
from skfem import BilinearForm

from structural.model import Evaluation, LoadLevel, ModelState, RingModel
from structural.static import _solve


@BilinearForm
def _mass(u, v, w):
    return w["rho_a"] * (u.value[0] * v.value[0] + u.value[1] * v.value[1]) + w["rho_i"] * u.value[2] * v.value[2]


@dataclass
class DynamicResult:
    u: np.ndarray
    state: ModelState
    evaluation: Evaluation
    times: np.ndarray
    history: np.ndarray
    completed: bool
    stopped: bool


def mass_matrix(model: RingModel):
    g, rho = model.config.geometry, model.config.lining.density
    b = model.mesh.basis_load
    shape = b.global_coordinates().value[0].shape
    M = _mass.assemble(b, rho_a=np.full(shape, rho * g.width * g.thickness),
                       rho_i=np.full(shape, rho * g.width * g.thickness ** 3 / 12))
    return (model.TT @ M @ model.T).tocsc()


def lowest_bending_frequency(model: RingModel) -> float:
    g, lin = model.config.geometry, model.config.lining
    a, i = g.width * g.thickness, g.width * g.thickness ** 3 / 12
    return float(np.sqrt(36.0 * lin.elastic_modulus * i / (5.0 * lin.density * a * g.centre_radius ** 4)))


def integrate(model: RingModel, u, state: ModelState, base: LoadLevel, target: LoadLevel,
              rise_time: float, duration: float, time_step: float, damping_ratio: float,
              alpha: float = -0.1, on_step: Callable | None = None,
              measure: Callable | None = None) -> DynamicResult:
    """Integrate from static equilibrium at ``base`` under the impact to ``target``.

    ``measure(u)`` (default: zero) is recorded each step; ``on_step(u, ev, t)``
    may return True to stop (e.g. collapse).
    """
    sc = model.config.solver
    beta, gamma = (1 - alpha) ** 2 / 4, 0.5 - alpha
    M = mass_matrix(model)
    C = 2 * damping_ratio * lowest_bending_frequency(model) * M
    dt = time_step
    n_steps = int(np.ceil(duration / dt))
    lam_of = lambda t: min(t / rise_time, 1.0)
    q = _reduce(model, u)
    v = np.zeros_like(q)
    a = np.zeros_like(q)
    ev0 = model.evaluate(u, state, base, target, 0.0)
    r0 = ev0.residual
    times, hist = [0.0], [measure(u) if measure else 0.0]
    ev = ev0
    for n in range(n_steps):
        t1 = (n + 1) * dt
        lam1 = lam_of(t1)
        q1 = q + dt * v + dt ** 2 * (0.5 - beta) * a + dt ** 2 * beta * a
        e0 = None
        converged = False
        for _ in range(sc.max_iterations):
            u1 = model.T @ q1
            ev = model.evaluate(u1, state, base, target, lam1)
            a1 = (q1 - q - dt * v) / (beta * dt ** 2) - (0.5 - beta) / beta * a
            v1 = v + dt * ((1 - gamma) * a + gamma * a1)
            res = M @ a1 + C @ ((1 + alpha) * v1 - alpha * v) + (1 + alpha) * ev.residual - alpha * r0
            K = M / (beta * dt ** 2) + (1 + alpha) * gamma / (beta * dt) * C + (1 + alpha) * ev.tangent
            dq = _solve(K.tocsc(), -res)
            if dq is None:
                break
            q1 = q1 + dq
            energy = abs(float(dq @ res))
            e0 = energy if e0 is None else e0
            if energy <= sc.tolerance * e0 or np.abs(dq).max() < 1e-12 * model.mesh.radius:
                converged = True
                break
        if not converged:
            return DynamicResult(model.T @ q, state, ev0, np.array(times), np.array(hist), False, False)
        u1 = model.T @ q1
        ev = model.evaluate(u1, state, base, target, lam1)
        a1 = (q1 - q - dt * v) / (beta * dt ** 2) - (0.5 - beta) / beta * a
        v = v + dt * ((1 - gamma) * a + gamma * a1)
        a, q, r0 = a1, q1, ev.residual
        state, ev0 = ev.state, ev
        times.append(t1)
        hist.append(measure(u1) if measure else 0.0)
        if on_step is not None and on_step(u1, ev, t1):
            return DynamicResult(u1, state, ev, np.array(times), np.array(hist), False, True)
    return DynamicResult(model.T @ q, state, ev, np.array(times), np.array(hist), True, False)


def _reduce(model: RingModel, u):
    # least squares back from full to reduced dofs (exact: u lies in the range of T)
    return spsolve((model.TT @ model.T).tocsc(), model.TT @ u)
