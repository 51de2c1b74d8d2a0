"""Static path following: load stepping with Newton on the consistent tangent,
switching to a cylindrical arc-length method (Crisfield) when load control
fails, so the path passes limit points and is followed after the peak until
the load has dropped 5 % of the step below its maximum (the limit point is
then confirmed and the moment's load cannot be carried).

The load is ``base + lam * (target - base)`` with ``lam`` from 0 to 1.
Newton stops on an energy norm ``|du . r|`` relative to the first iteration
(a force-residual stop stalls because E A is much larger than the load) or
on a displacement norm below ``1e-12`` of the radius.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig, Joints, Soil, Lining
>>> from cavein.structural.model import RingModel, LoadLevel
>>> cfg = RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False),
...                  lining=Lining(section="elastic"))
>>> model = RingModel(cfg)
>>> path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
...                    LoadLevel.uniform(0.0), LoadLevel.uniform(10e3))
>>> path.completed, path.limit_point
(True, False)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.sparse.linalg import splu

from cavein.structural.model import Evaluation, LoadLevel, ModelState, RingModel


@dataclass
class PathResult:
    """End of a load path: the last converged state and how it ended."""

    u: np.ndarray
    state: ModelState
    evaluation: Evaluation
    lam: float
    lam_max: float
    completed: bool
    limit_point: bool
    stopped: bool
    steps: int


def _diverging(model: RingModel, du) -> bool:
    """A Newton correction ``du`` (full dofs) of more than half the ring's radius: the
    iteration is leaving the ring's scale, not converging."""
    return bool(np.abs(du).max() > 0.5 * model.mesh.radius)


def _solve(K, r):
    try:
        x = splu(K).solve(r)
    except RuntimeError:
        return None
    return x if np.all(np.isfinite(x)) else None


def newton(model: RingModel, u, state, base, target, lam, tol=1e-10, max_iter=30,
           secant: bool = False):
    """Equilibrium at fixed ``lam`` from the guess ``u``; returns (u, evaluation) or None.

    With ``secant`` the lining enters the iteration matrix with its secant
    slope (a fallback that converges linearly where the consistent tangent
    cycles between cracking and unloading branches).

    A step that overshoots along its direction (the directional residual
    ``dq . r`` keeps more than half its size or flips hard) is cut back by a
    secant line search: the spring contacts and the cracking lining make the
    residual piecewise smooth, and full steps can cycle between two states.
    """
    scale = model.mesh.radius
    e0 = None
    u = u.copy()
    ev = model.evaluate(u, state, base, target, lam, secant)
    for _ in range(max_iter):
        dq = _solve(ev.tangent, -ev.residual)
        if dq is None:
            return None
        du = model.T @ dq
        if _diverging(model, du):
            return None
        s0 = float(dq @ ev.residual)
        energy = abs(s0)
        e0 = energy if e0 is None else e0
        trial = model.evaluate(u + du, state, base, target, lam, secant)
        if energy <= tol * e0 or np.abs(du).max() < 1e-12 * scale:
            return u + du, (model.evaluate(u + du, state, base, target, lam) if secant else trial)
        s1 = float(dq @ trial.residual)
        if abs(s1) > 0.5 * abs(s0) and s1 != s0:
            alpha = min(max(s0 / (s0 - s1), 0.1), 1.0)
            if alpha < 1.0:
                du = alpha * du
                trial = model.evaluate(u + du, state, base, target, lam, secant)
        u = u + du
        ev = trial
    return None


def _weights(model: RingModel) -> np.ndarray:
    # rotations scaled by the radius so the arc length is a length
    comp = np.arange(model.mesh.n_dofs) % 3
    rot = (model.TT @ (comp == 2).astype(float)) > 0
    return np.where(rot, model.mesh.radius, 1.0)


def _arc_step(model, u, state, base, target, lam, dl, direction, w, tol, max_iter):
    """One arc-length step of length ``dl``; returns (u, lam, dq_total, ev) or None."""
    ev = model.evaluate(u, state, base, target, lam)
    t = _solve(ev.tangent, ev.reference)
    if t is None:
        return None
    tw = t * w
    dlam = dl / np.linalg.norm(tw)
    if direction is not None and float(tw @ direction) < 0:
        dlam = -dlam
    dq = dlam * t
    u1 = u + model.T @ dq
    lam1 = lam + dlam
    e0 = None
    for _ in range(max_iter):
        ev = model.evaluate(u1, state, base, target, lam1)
        qr = _solve(ev.tangent, -ev.residual)
        qt = _solve(ev.tangent, ev.reference)
        if qr is None or qt is None:
            return None
        a = float((qt * w) @ (qt * w))
        b = 2.0 * float((qt * w) @ ((dq + qr) * w))
        c = float(((dq + qr) * w) @ ((dq + qr) * w)) - dl ** 2
        disc = b * b - 4 * a * c
        if disc < 0:
            return None
        roots = [(-b + np.sqrt(disc)) / (2 * a), (-b - np.sqrt(disc)) / (2 * a)]
        # the root that keeps the step closest to its previous direction
        best = max(roots, key=lambda x: float(((dq + qr + x * qt) * w) @ (dq * w)))
        step = qr + best * qt
        dq = dq + step
        lam1 += best
        u1 = u1 + model.T @ step
        energy = abs(float(step @ ev.residual))
        e0 = energy if e0 is None else e0
        if np.abs(model.T @ step).max() > 0.5 * model.mesh.radius:
            return None
        if energy <= tol * e0 or np.abs(step).max() < 1e-12 * model.mesh.radius:
            return u1, lam1, dq, model.evaluate(u1, state, base, target, lam1)
    return None


def follow_path(model: RingModel, u, state: ModelState, base: LoadLevel, target: LoadLevel,
                on_step: Callable[[np.ndarray, Evaluation, float], bool] | None = None) -> PathResult:
    """Load ``base -> target``; ``on_step(u, evaluation, lam)`` may return True to stop.

    The history (layer damage, plastic strains, joint crushing) is committed
    after every converged step.
    """
    sc = model.config.solver
    tol, max_iter = sc.tolerance, sc.max_iterations
    lam, dlam = 0.0, 1.0 / sc.load_steps
    ev = model.evaluate(u, state, base, target, lam)
    last_dq, steps = None, 0
    while lam < 1.0 - 1e-12:
        dlam = min(dlam, 1.0 - lam)
        guess = u if last_dq is None else u + last_dq * (dlam / max(last_dlam, 1e-300))
        # a consistent Newton that has not converged in half the budget is cycling
        out = newton(model, guess, state, base, target, lam + dlam, tol, max_iter // 2)
        if out is None and last_dq is not None:
            out = newton(model, u, state, base, target, lam + dlam, tol, max_iter // 2)
        if out is None:
            out = newton(model, u, state, base, target, lam + dlam, tol, max_iter, secant=True)
        if out is None:
            dlam *= 0.5
            if dlam < sc.min_step:
                break
            continue
        u_new, ev = out
        last_dq, last_dlam = u_new - u, dlam
        u, state, lam = u_new, ev.state, lam + dlam
        steps += 1
        if on_step is not None and on_step(u, ev, lam):
            return PathResult(u, state, ev, lam, lam, False, False, True, steps)
        dlam *= 1.5
    else:
        return PathResult(u, state, ev, lam, lam, True, False, False, steps)
    return _arc_length(model, u, state, base, target, lam, last_dq, on_step, steps)


def _arc_length(model, u, state, base, target, lam, last_du, on_step, steps) -> PathResult:
    sc = model.config.solver
    w = _weights(model)
    direction = None
    if last_du is not None:
        dq = model.TT @ last_du
        dl = 0.5 * np.linalg.norm(dq * w)
        direction = dq * w
    else:
        dl = 1e-4 * model.mesh.radius
    dl = max(dl, 1e-6 * model.mesh.radius)
    lam_max = lam
    ev = model.evaluate(u, state, base, target, lam)
    for _ in range(sc.arc_length_steps):
        out = None
        while out is None and dl > 1e-9 * model.mesh.radius:
            out = _arc_step(model, u, state, base, target, lam, dl, direction, w,
                            sc.tolerance, sc.max_iterations)
            if out is None:
                dl *= 0.5
        if out is None:
            return PathResult(u, state, ev, lam, lam_max, False, lam_max < 1.0, False, steps)
        u_new, lam_new, dq, ev = out
        if lam_new >= 1.0 and lam < 1.0:
            fin = newton(model, u_new, state, base, target, 1.0, sc.tolerance, sc.max_iterations)
            if fin is not None:
                u_new, ev = fin
                lam_new = 1.0
        u, state, lam = u_new, ev.state, lam_new
        lam_max = max(lam_max, lam)
        direction = dq * w
        steps += 1
        if on_step is not None and on_step(u, ev, lam):
            return PathResult(u, state, ev, lam, lam_max, lam >= 1.0, lam < lam_max, True, steps)
        if lam >= 1.0:
            return PathResult(u, state, ev, lam, lam_max, True, False, False, steps)
        if lam < lam_max - 0.05 or lam < 0.0:
            # past the peak by 5 % of the moment's load: the limit point is confirmed
            return PathResult(u, state, ev, lam, lam_max, False, True, False, steps)
        dl *= 1.2
    return PathResult(u, state, ev, lam, lam_max, False, lam < lam_max, False, steps)
