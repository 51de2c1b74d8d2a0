"""The ring driven through a whole sector-load history in time, with the dynamic solver.

The paper loads its ring with a handful of load states; here the ring can also follow every
sampled state of the DEM history in order. Between two samples the pressures change linearly
over the time between them (HHT-alpha, :mod:`cavein.structural.dynamic`), and the motion (velocity
and acceleration) carries over from one segment to the next, so that a history cut into
segments is integrated as one. The first sample is reached statically. Hinges and collapse
are watched at every step, as in :func:`cavein.structural.sequence.analyse`.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig, Solver
>>> config = RingConfig(solver=Solver(time_step=2e-3))
>>> times = np.array([0.0, 0.01, 0.02])
>>> pressures = np.full((3, 12), 5e3) * np.array([[1.0], [1.1], [1.2]])
>>> history = run_history(config, times, pressures)
>>> len(history.convergence_mm), history.collapse_time_s is None
(3, True)
>>> bool(history.convergence_mm[2] > history.convergence_mm[0] > 0)
True
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from cavein.structural.config import RingConfig
from cavein.structural.dynamic import integrate
from cavein.structural.hinges import HingeLog
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.results import convergence, write_json_atomic
from cavein.structural.sequence import CollapseMonitor
from cavein.structural.static import follow_path


@dataclass(frozen=True)
class RingHistory:
    """Convergence (mm, model and prototype) at each sample time (s) up to collapse or the end;
    plastic hinges as (angle_deg, time_s) in the order they formed."""

    time_s: list
    convergence_mm: list
    convergence_prototype_mm: list
    hinges: list
    collapse_time_s: float | None
    collapse_reason: str
    #: what the loads were (e.g. the strata run's samples or its interval means)
    loads: str = ""

    def write_json(self, path):
        return write_json_atomic(path, asdict(self))


def run_history(config: RingConfig, times, pressures_pa, model: RingModel | None = None,
                water_pa=None, bedding=None, on_sample=None, loads: str = "") -> RingHistory:
    """Follow ``pressures_pa`` (n x 12, Pa, inward positive) at ``times`` (s, increasing);
    optional ``water_pa`` (n x 12, pore pressure on the extrados, Pa; left out if
    ``loading.water`` is false) and ``bedding`` (n x 12 factors, 0 = soil gone).
    ``on_sample(k, u, velocity)`` is called once each sample k is reached (displacement and
    velocity on the full dofs; velocity None at the static first sample); ``loads`` is
    recorded as the result's description of the loads."""
    times = np.asarray(times, dtype=float)
    pressures = np.asarray(pressures_pa, dtype=float)
    for name, values in (("pressure", pressures), ("water", water_pa), ("bedding", bedding)):
        if values is not None and np.shape(values) != (len(times), 12):
            raise ValueError(f"{name} history must be (samples, 12) with samples = {len(times)}, "
                             f"got {np.shape(values)}")
    water = (np.zeros_like(pressures) if water_pa is None or not config.loading.water
             else np.asarray(water_pa, dtype=float))
    beds = np.ones_like(pressures) if bedding is None else np.asarray(bedding, dtype=float)
    level = lambda k: LoadLevel(pressures[k], None, water[k], beds[k])
    if len(times) < 1 or np.any(np.diff(times) <= 0):
        raise ValueError("history times must be increasing")
    model = model or RingModel(config)
    sc, ratio = config.solver, config.geometry.similarity_ratio
    hinges = HingeLog()
    monitor = CollapseMonitor(model, hinges, beds.max(axis=0))
    u = np.zeros(model.mesh.n_dofs)
    zero = LoadLevel.uniform(0.0)
    path = follow_path(model, u, model.initial_state(), zero, level(0), on_step=monitor)
    u, state = path.u, path.state
    out_t, out_c, formed = [float(times[0])], [convergence(model.mesh, u) * 1e3], {}
    reason = monitor.reason or ("" if path.completed else "no static equilibrium at the first sample")
    velocity = acceleration = None
    if on_sample is not None and not reason:
        on_sample(0, u, velocity)
    for k in range(1, len(times)):
        if reason:
            break
        seen = len(hinges.plastic)
        span = float(times[k] - times[k - 1])
        run = integrate(model, u, state, level(k - 1), level(k), span, span,
                        min(sc.time_step, span), sc.damping_ratio, sc.hht_alpha, on_step=monitor,
                        velocity=velocity, acceleration=acceleration)
        u, state, velocity, acceleration = run.u, run.state, run.velocity, run.acceleration
        for angle in hinges.plastic[seen:]:
            formed.setdefault(float(angle), float(times[k]))
        out_t.append(float(times[k]))
        out_c.append(convergence(model.mesh, u) * 1e3)
        if on_sample is not None and run.completed:
            on_sample(k, u, velocity)
        if not run.completed:
            reason = monitor.reason or "no equilibrium during the load history (singular tangent)"
    collapse = out_t[-1] if reason else None
    return RingHistory(out_t, out_c, [c * ratio for c in out_c],
                       [[a, t] for a, t in formed.items()], collapse, reason, loads)
