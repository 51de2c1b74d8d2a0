"""Implicit dynamics with the HHT-alpha method (Newmark for ``alpha = 0``) for impact loads.

The load rises linearly from the base to the target over ``rise_time`` and
then holds; the ring is integrated for ``duration``. Mass is consistent
(``rho A`` for translations, ``rho I`` for the rotation) and damping is
mass-proportional, tuned to ``damping_ratio`` at the ring's lowest bending
mode (``n = 2``, ``omega^2 = 36 E I / (5 rho A R^4)``).

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig, Joints, Soil, Lining
>>> from cavein.structural.model import RingModel, LoadLevel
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

from cavein.structural.model import Evaluation, LoadLevel, ModelState, RingModel
from cavein.structural.static import _diverging, _solve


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
    velocity: np.ndarray | None = None
    kinetic: np.ndarray | None = None
    acceleration: np.ndarray | None = None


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
              measure: Callable | None = None, velocity=None, acceleration=None) -> DynamicResult:
    """Integrate from static equilibrium at ``base`` under the impact to ``target``.

    ``velocity`` and ``acceleration`` (full dofs, default at rest) continue a motion from an
    earlier call; the result's ``velocity`` and ``acceleration`` are those at its end. (A
    continued motion needs both: the first step's trapezoidal velocity update averages the
    accelerations at its two ends.)

    ``measure(u)`` (default: zero) is recorded each step, and so is the kinetic
    energy ``v M v / 2`` (J, the result's ``kinetic``); ``on_step(u, ev, t)``
    may return True to stop (e.g. collapse).
    """
    beta, gamma = (1 - alpha) ** 2 / 4, 0.5 - alpha
    M = mass_matrix(model)
    C = 2 * damping_ratio * lowest_bending_frequency(model) * M
    lam_of = lambda t: min(t / rise_time, 1.0)
    q = _reduce(model, u)
    v = np.zeros_like(q) if velocity is None else _reduce(model, velocity)
    a = np.zeros_like(q) if acceleration is None else _reduce(model, acceleration)
    ev = model.evaluate(u, state, base, target, 0.0)
    r0 = ev.residual
    times, hist = [0.0], [measure(u) if measure else 0.0]
    kinetic = [0.5 * float(v @ (M @ v))]
    done = lambda ok, stop, uu: DynamicResult(uu, state, ev, np.array(times), np.array(hist), ok, stop,
                                              model.T @ v, np.array(kinetic), model.T @ a)
    t, dt = 0.0, time_step
    while t < duration - 1e-12 * duration:
        dt = min(dt, duration - t)
        out = _step(model, M, C, q, v, a, r0, state, base, target, lam_of(t + dt), dt, alpha, beta, gamma)
        if out is None:
            # contact and crushing switches: retry the step in halves
            dt *= 0.5
            if dt < time_step / 64:
                return done(False, False, model.T @ q)
            continue
        q, v, a, ev = out
        r0, state = ev.residual, ev.state
        t += dt
        u1 = model.T @ q
        times.append(t)
        hist.append(measure(u1) if measure else 0.0)
        kinetic.append(0.5 * float(v @ (M @ v)))
        if on_step is not None and on_step(u1, ev, t):
            return done(False, True, u1)
        dt = min(2 * dt, time_step)
    return done(True, False, model.T @ q)


def _step(model, M, C, q, v, a, r0, state, base, target, lam1, dt, alpha, beta, gamma):
    """One HHT step by Newton; returns (q, v, a, evaluation) at the end or None.

    A correction of more than half the ring's radius ends the attempt at once, as in
    :func:`cavein.structural.static.newton`: such an iteration is diverging (it went on to
    metres within a few more), and the step is retried in halves. Running it to
    ``max_iterations`` first cost four fifths of a sampled history's evaluations.
    """
    sc = model.config.solver
    q1 = q + dt * v + 0.5 * dt ** 2 * a
    e0 = None
    for _ in range(sc.max_iterations):
        ev = model.evaluate(model.T @ q1, state, base, target, lam1)
        a1 = (q1 - q - dt * v) / (beta * dt ** 2) - (0.5 - beta) / beta * a
        v1 = v + dt * ((1 - gamma) * a + gamma * a1)
        res = M @ a1 + C @ ((1 + alpha) * v1 - alpha * v) + (1 + alpha) * ev.residual - alpha * r0
        K = M / (beta * dt ** 2) + (1 + alpha) * gamma / (beta * dt) * C + (1 + alpha) * ev.tangent
        dq = _solve(K.tocsc(), -res)
        if dq is None or _diverging(model, model.T @ dq):
            return None
        q1 = q1 + dq
        energy = abs(float(dq @ res))
        e0 = energy if e0 is None else e0
        if energy <= sc.tolerance * e0 or np.abs(dq).max() < 1e-12 * model.mesh.radius:
            ev = model.evaluate(model.T @ q1, state, base, target, lam1)
            a1 = (q1 - q - dt * v) / (beta * dt ** 2) - (0.5 - beta) / beta * a
            v1 = v + dt * ((1 - gamma) * a + gamma * a1)
            return q1, v1, a1, ev
    return None


def _reduce(model: RingModel, u):
    # least squares back from full to reduced dofs (exact: u lies in the range of T)
    return spsolve((model.TT @ model.T).tocsc(), model.TT @ u)
