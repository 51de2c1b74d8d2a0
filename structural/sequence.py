"""The load sequence: moments applied one after another on one ring, carrying the
layer damage, steel plasticity and joint crushing from each to the next, with
hinge tracking and collapse detection.

A moment ends in collapse when the ring becomes a mechanism (four or more
hinges and no soil springs to hold it), when the path meets a limit point
below the moment's load (the load cannot be carried), when the tangent turns
singular and no equilibrium is found, or when the convergence runs away past
``collapse_convergence_ratio`` times the diameter; optionally (the paper's
reading) as soon as four plastic hinges have formed.

Examples
--------
>>> import numpy as np
>>> from structural.config import RingConfig
>>> from structural.loads import LoadState, LoadTable
>>> table = LoadTable((LoadState(1, np.full(12, 5e3)),))
>>> result = analyse(RingConfig(), table)
>>> result.moments[0].collapsed, result.moments[0].convergence_mm < 0.01
(False, True)
"""
from __future__ import annotations

import numpy as np

from structural.config import RingConfig
from structural.dynamic import integrate
from structural.hinges import HingeLog
from structural.loads import LoadTable
from structural.model import LoadLevel, RingModel
from structural.results import MomentRecord, RingResult, convergence, node_records
from structural.static import follow_path, newton


class CollapseMonitor:
    """Watches every converged step for hinges and collapse."""

    def __init__(self, model: RingModel, hinges: HingeLog) -> None:
        self.model = model
        self.hinges = hinges
        self.limit = model.config.solver.collapse_convergence_ratio * model.config.geometry.outer_diameter
        self.reason = ""
        self.peak = 0.0

    def __call__(self, u, ev, lam) -> bool:
        self.hinges.update(self.model, ev)
        c = convergence(self.model.mesh, u)
        self.peak = max(self.peak, abs(c))
        if abs(c) > self.limit:
            self.reason = f"convergence ran away past {self.limit * 1e3:.3g} mm"
        elif len(self.hinges.angles) >= 4 and self.model.soil is None:
            self.reason = (f"mechanism: {len(self.hinges.plastic)} plastic hinges and "
                           f"{len(self.hinges.open_joints)} open joints, no soil springs")
        elif len(self.hinges.plastic) >= 4 and self.model.config.solver.four_hinge_collapse:
            self.reason = f"{len(self.hinges.plastic)} plastic hinges (four-hinge collapse criterion)"
        return bool(self.reason)


def analyse(config: RingConfig, table: LoadTable, model: RingModel | None = None) -> RingResult:
    """Run the moments of ``table`` in order on one ring; returns the records."""
    model = model or RingModel(config)
    sc = config.solver
    ratio = config.geometry.similarity_ratio
    u = np.zeros(model.mesh.n_dofs)
    state = model.initial_state()
    hinges = HingeLog()
    base = LoadLevel.uniform(0.0)
    ev = model.evaluate(u, state, base, base, 0.0)
    records, collapse_moment = [], None
    for load in table.states:
        if collapse_moment is not None:
            c = convergence(model.mesh, u)
            records.append(MomentRecord(load.moment, c * 1e3, c * 1e3 * ratio, hinges.plastic, hinges.open_joints,
                                        True, False, 0.0, "none", c * 1e3,
                                        f"ring collapsed at moment {collapse_moment}",
                                        node_records(model, ev, u)))
            continue
        target = LoadLevel(load.pressure)
        monitor = CollapseMonitor(model, hinges)
        dynamic = load.moment in sc.dynamic_moments
        lam = 1.0
        if dynamic:
            out = integrate(model, u, state, base, target, sc.rise_time, sc.duration, sc.time_step,
                            sc.damping_ratio, sc.hht_alpha, on_step=monitor)
            u, state, ev = out.u, out.state, out.evaluation
            ok = out.completed
            lam = min(float(out.times[-1]) / sc.rise_time, 1.0)
            if ok:
                settled = newton(model, u, state, base, target, 1.0, sc.tolerance, sc.max_iterations)
                if settled is None:
                    ok, monitor.reason = False, "no static equilibrium after the impact"
                else:
                    u, ev = settled
                    state = ev.state
                    monitor(u, ev, 1.0)
            elif not monitor.reason:
                monitor.reason = "no equilibrium during the impact (singular tangent)"
        else:
            path = follow_path(model, u, state, base, target, on_step=monitor)
            u, state, ev, lam = path.u, path.state, path.evaluation, path.lam
            ok = path.completed
            if not ok and not monitor.reason:
                monitor.reason = (f"limit point at load factor {path.lam_max:.3f} of the moment"
                                  if path.limit_point else
                                  f"no equilibrium beyond load factor {path.lam:.3f} (singular tangent)")
        collapsed = bool(monitor.reason)
        c = convergence(model.mesh, u)
        records.append(MomentRecord(load.moment, c * 1e3, c * 1e3 * ratio, hinges.plastic, hinges.open_joints,
                                    collapsed, True, float(lam), "dynamic" if dynamic else "static",
                                    max(monitor.peak, abs(c)) * 1e3, monitor.reason,
                                    node_records(model, ev, u)))
        if collapsed:
            collapse_moment = load.moment
        base = target
    return RingResult(records, collapse_moment)
