"""Moment 2 of the synthetic table loses equilibrium at a limit point, and that limit is a property
of the ring, not of the path following (issue 17, point 6).

Two independent checks: the arc-length peak does not move when every arc-length step is halved,
and a slow, heavily damped dynamic ramp of the same load (HHT, no arc-length at all) settles just
below the peak and runs away just above it. The short CI version of the limit-point machinery is
``tests/test_ring_arclength.py``.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import cavein.structural.static as static
from cavein.structural.dynamic import integrate
from cavein.structural.loads import LoadTable
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.results import convergence
from cavein.structural.tomlconfig import read_config

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "ring"


def moment_two_path(model, table):
    first, second = (LoadLevel.of(s, True) for s in table.states[:2])
    pre = static.follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
                             LoadLevel.uniform(0.0), first)
    assert pre.completed
    path = static.follow_path(model, pre.u, pre.state, first, second)
    return pre, path


def damped_ramp(model, pre, table, lam):
    first, second = (LoadLevel.of(s, True) for s in table.states[:2])
    target = LoadLevel(first.pressure + lam * (second.pressure - first.pressure), None,
                       first.water + lam * (second.water - first.water), second.bedding)
    # 0.4 s ramp (tens of periods of the softest mode) and damping 0.5 of the n = 2 mode:
    # quasi-static; stop once the convergence passes 0.25 D
    out = integrate(model, pre.u, pre.state, first, target, rise_time=0.4, duration=0.7, time_step=2e-3,
                    damping_ratio=0.5, alpha=-0.1,
                    on_step=lambda u, ev, t: abs(convergence(model.mesh, u)) > 0.25 * 0.124)
    settled = out.completed and static.newton(model, out.u, out.state, first, target, 1.0) is not None
    return settled, convergence(model.mesh, out.u)


@pytest.mark.long
def test_moment_two_limit_point_is_the_rings(monkeypatch):
    cfg = read_config(EXAMPLES / "paper_collapse.toml")
    table = LoadTable.read_csv(EXAMPLES / "paper_like_loads.csv")
    model = RingModel(cfg)
    pre, path = moment_two_path(model, table)
    assert path.limit_point and not path.completed
    # every arc-length step at half its length, and half the load steps before the switch
    original = static._arc_step
    monkeypatch.setattr(static, "_arc_step",
                        lambda m, u, s, b, t, lam, dl, *rest: original(m, u, s, b, t, lam, 0.5 * dl, *rest))
    model_half = RingModel(dataclasses.replace(cfg, solver=dataclasses.replace(cfg.solver, load_steps=8,
                                                                               arc_length_steps=240)))
    _, half = moment_two_path(model_half, table)
    monkeypatch.setattr(static, "_arc_step", original)
    print(f"limit load factor {path.lam_max:.4f}, with half the steps {half.lam_max:.4f}")
    # measured 0.3764 and 0.3764 (0.3763 with a quarter)
    assert half.limit_point and half.lam_max == pytest.approx(path.lam_max, abs=2e-3)
    below, c_below = damped_ramp(model, pre, table, 0.95 * path.lam_max)
    above, c_above = damped_ramp(model, pre, table, 1.06 * path.lam_max)
    print(f"damped ramp to 0.95 x: settles {below} at {c_below * 5e4:.1f} mm; "
          f"to 1.06 x: settles {above} ({c_above * 5e4:.1f} mm)")
    assert below and not above
