"""The load sequence: moments applied one after another on one ring, carrying the
layer damage, steel plasticity and joint crushing from each to the next, with
hinge tracking and collapse detection.

Collapse is a loss of equilibrium, by one of these criteria (``collapse_criterion``):

- ``"limit point"``: the static path reaches a maximum of the load factor below the
  moment's load (arc-length, :mod:`cavein.structural.static`), or no equilibrium is found
  beyond some load factor (the tangent turns singular);
- ``"unstable"``: the equilibrium reached has a tangent that is no longer positive
  definite (lowest eigenfrequency below ``solver.stability_ratio`` of the free ring's
  lowest bending frequency, :mod:`cavein.structural.stability`);
- ``"runaway"``: the convergence passes ``collapse_convergence_ratio`` times the
  outer diameter, or, under a dynamic impact, the motion does not decay over the
  hold (mean kinetic energy over its last third at least that over its first
  third, with damping on), or the ring finds no static rest after it;
- ``"mechanism"``: four or more hinges (plastic or open joints) and no bedding at
  all (no soil springs, or every sector's soil gone).

Four or more plastic hinges (the paper's reading, "four plastic hinges appeared in
the tunnel and the tunnel was destabilized") is reported as ``four_hinge_mechanism``
only: in bedding springs a four-hinge ring can still carry its load.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig
>>> from cavein.structural.loads import LoadState, LoadTable
>>> table = LoadTable((LoadState(1, pressure_kpa=np.full(12, 5.0)),))
>>> result = analyse(RingConfig(), table)
>>> result.moments[0].collapsed, result.moments[0].convergence_mm < 0.01
(False, True)
>>> result.moments[0].four_hinge_mechanism, result.moments[0].lowest_frequency_ratio > 0
(False, True)
"""
from __future__ import annotations

import numpy as np

from cavein.structural.angles import SECTOR_ANGLES
from cavein.structural.config import RingConfig
from cavein.structural.dynamic import integrate, mass_matrix
from cavein.structural.hinges import HingeLog
from cavein.structural.loads import LoadTable
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.results import MomentRecord, RingResult, convergence, node_records
from cavein.structural.stability import lowest_frequency_ratio
from cavein.structural.static import follow_path, newton


class CollapseMonitor:
    """Watches every converged step for hinges, runaway and a mechanism without bedding."""

    def __init__(self, model: RingModel, hinges: HingeLog, bedding=None) -> None:
        self.model = model
        self.hinges = hinges
        self.limit = model.config.solver.collapse_convergence_ratio * model.config.geometry.outer_diameter
        self.unbedded = model.soil is None or (bedding is not None and not np.any(np.asarray(bedding) > 0))
        self.reason = ""
        self.criterion = ""
        self.peak = 0.0

    def fail(self, criterion: str, reason: str) -> None:
        self.criterion, self.reason = criterion, reason

    def __call__(self, u, ev, lam) -> bool:
        self.hinges.update(self.model, ev)
        c = convergence(self.model.mesh, u)
        self.peak = max(self.peak, abs(c))
        if abs(c) > self.limit:
            self.fail("runaway", f"convergence ran away past {self.limit * 1e3:.3g} mm")
        elif len(self.hinges.angles) >= 4 and self.unbedded:
            self.fail("mechanism", f"mechanism: {len(self.hinges.plastic)} plastic hinges and "
                      f"{len(self.hinges.open_joints)} open joints, no bedding")
        return bool(self.reason)


def motion_decays(times, kinetic, rise_time: float) -> bool:
    """True if the mean kinetic energy over the last third of the hold is below that over the first.

    >>> t = np.linspace(0.0, 0.05, 51)
    >>> motion_decays(t, np.exp(-100 * t) * np.sin(900 * t) ** 2, 0.01)
    True
    >>> motion_decays(t, t ** 2, 0.01)
    False
    """
    t, e = np.asarray(times), np.asarray(kinetic)
    hold = t > rise_time
    if hold.sum() < 6:
        return True
    th, eh = t[hold], e[hold]
    span = th[-1] - th[0]
    first, last = eh[th <= th[0] + span / 3], eh[th >= th[-1] - span / 3]
    return bool(last.mean() < first.mean())


def analyse(config: RingConfig, table: LoadTable, model: RingModel | None = None) -> RingResult:
    """Run the moments of ``table`` in order on one ring; returns the records."""
    model = model or RingModel(config)
    sc = config.solver
    ratio = config.geometry.similarity_ratio
    water = config.loading.water
    mass = mass_matrix(model)
    u = np.zeros(model.mesh.n_dofs)
    state = model.initial_state()
    hinges = HingeLog()
    base = LoadLevel.uniform(0.0)
    ev = model.evaluate(u, state, base, base, 0.0)
    records, collapse_moment = [], None
    for load in table.states:
        gone = [float(a) for a, b in zip(SECTOR_ANGLES, load.bedding) if b == 0.0]
        if collapse_moment is not None:
            c = convergence(model.mesh, u)
            records.append(MomentRecord(load.moment, c * 1e3, c * 1e3 * ratio, hinges.plastic, hinges.open_joints,
                                        True, False, 0.0, "none", c * 1e3,
                                        f"ring collapsed at moment {collapse_moment}",
                                        node_records(model, ev, u), len(hinges.plastic) >= 4, "",
                                        None, gone))
            continue
        target = LoadLevel.of(load, water)
        monitor = CollapseMonitor(model, hinges, load.bedding)
        dynamic = load.moment in sc.dynamic_moments
        lam = 1.0
        if dynamic:
            out = integrate(model, u, state, base, target, sc.rise_time, sc.duration, sc.time_step,
                            sc.damping_ratio, sc.hht_alpha, on_step=monitor)
            u, state, ev = out.u, out.state, out.evaluation
            ok = out.completed
            lam = min(float(out.times[-1]) / sc.rise_time, 1.0)
            if ok and sc.damping_ratio > 0 and not motion_decays(out.times, out.kinetic, sc.rise_time):
                ok = False
                monitor.fail("runaway", "the motion does not decay over the hold of the impact")
            if ok:
                settled = newton(model, u, state, base, target, 1.0, sc.tolerance, sc.max_iterations)
                if settled is None:
                    ok = False
                    monitor.fail("runaway", "no static equilibrium after the impact")
                else:
                    u, ev = settled
                    state = ev.state
                    monitor(u, ev, 1.0)
            elif not monitor.reason:
                monitor.fail("mechanism" if monitor.unbedded else "limit point",
                             "no equilibrium during the impact (singular tangent)")
        else:
            path = follow_path(model, u, state, base, target, on_step=monitor)
            u, state, ev, lam = path.u, path.state, path.evaluation, path.lam
            ok = path.completed
            if not ok and not monitor.reason:
                monitor.fail("mechanism" if monitor.unbedded else "limit point",
                             f"limit point at load factor {path.lam_max:.3f} of the moment"
                             if path.limit_point else
                             f"no equilibrium beyond load factor {path.lam:.3f} (singular tangent)")
        stability = lowest_frequency_ratio(model, ev, mass)
        if not monitor.reason and stability < sc.stability_ratio:
            monitor.fail("mechanism" if monitor.unbedded else "unstable",
                         f"tangent not positive definite (lowest frequency ratio {stability:.3g})")
        collapsed = bool(monitor.reason)
        c = convergence(model.mesh, u)
        records.append(MomentRecord(load.moment, c * 1e3, c * 1e3 * ratio, hinges.plastic, hinges.open_joints,
                                    collapsed, True, float(lam), "dynamic" if dynamic else "static",
                                    max(monitor.peak, abs(c)) * 1e3, monitor.reason,
                                    node_records(model, ev, u), len(hinges.plastic) >= 4,
                                    monitor.criterion, stability, gone))
        if collapsed:
            collapse_moment = load.moment
        base = target
    return RingResult(records, collapse_moment)
