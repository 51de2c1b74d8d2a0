"""HHT dynamics: a suddenly applied uniform pressure on the elastic ring excites the
breathing mode, omega = sqrt(E / rho) / R, with twice the static hoop displacement."""
import numpy as np
import pytest

from cavein.structural.config import Joints, Layout, Lining, RingConfig, Soil, Solver
from cavein.structural.dynamic import integrate, lowest_bending_frequency
from cavein.structural.model import LoadLevel, RingModel


def test_step_pressure_doubles_the_static_displacement_at_half_period():
    cfg = RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False), lining=Lining(section="elastic"),
                     layout=Layout((60.0,) * 6, 0.0), solver=Solver(elements=48))
    model = RingModel(cfg, supports="symmetric")
    g, E, rho = cfg.geometry, cfg.lining.elastic_modulus, cfg.lining.density
    R = g.centre_radius
    period = 2 * np.pi * R * np.sqrt(rho / E)
    p = 1e4
    static = p * g.width * g.outer_radius / R * R ** 2 / (E * g.width * g.thickness)
    waist = model.node_nearest(90.0)
    out = integrate(model, np.zeros(model.mesh.n_dofs), model.initial_state(), LoadLevel.uniform(0.0),
                    LoadLevel.uniform(p), rise_time=1e-12, duration=0.75 * period, time_step=period / 80,
                    damping_ratio=0.0, alpha=0.0, measure=lambda u: -u[3 * waist])
    assert out.completed
    k = int(np.argmax(out.history))
    print(f"peak {out.history[k] / static:.4f} x static at {out.times[k] / period:.4f} periods")
    assert out.history[k] / static == pytest.approx(2.0, rel=0.01)
    assert out.times[k] / period == pytest.approx(0.5, abs=0.02)


def test_mass_damping_decays_the_breathing_mode_at_its_ratio():
    cfg = RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False), lining=Lining(section="elastic"),
                     layout=Layout((60.0,) * 6, 0.0), solver=Solver(elements=48))
    model = RingModel(cfg, supports="symmetric")
    g, E, rho = cfg.geometry, cfg.lining.elastic_modulus, cfg.lining.density
    R = g.centre_radius
    omega_b = np.sqrt(E / rho) / R
    period = 2 * np.pi / omega_b
    zeta = 0.05  # at the n = 2 bending mode; mass damping gives the breathing mode zeta * w2 / wb
    zeta_b = zeta * lowest_bending_frequency(model) / omega_b
    p = 1e4
    static = p * g.width * g.outer_radius / R * R ** 2 / (E * g.width * g.thickness)
    waist = model.node_nearest(90.0)
    out = integrate(model, np.zeros(model.mesh.n_dofs), model.initial_state(), LoadLevel.uniform(0.0),
                    LoadLevel.uniform(p), rise_time=1e-12, duration=1.75 * period, time_step=period / 100,
                    damping_ratio=zeta, alpha=0.0, measure=lambda u: -u[3 * waist])
    x = out.history / static - 1.0
    first = x[out.times < period].max()
    second = x[out.times > period].max()
    expected = np.exp(-zeta_b * omega_b * period)
    print(f"amplitude ratio over one period {second / first:.4f}, expected {expected:.4f}")
    assert second / first == pytest.approx(expected, abs=0.01)


def test_a_diverging_newton_correction_ends_the_attempt_at_once(monkeypatch):
    # The step is then retried in halves; iterating a diverging correction to max_iterations
    # (it reached metres within a few) cost four fifths of a sampled ring history's time.
    import cavein.structural.dynamic as dynamic

    cfg = RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False), lining=Lining(section="elastic"),
                     layout=Layout((60.0,) * 6, 0.0), solver=Solver(elements=48))
    model = RingModel(cfg, supports="symmetric")
    radius = cfg.geometry.centre_radius
    calls = {"evaluate": 0}
    evaluate = model.evaluate

    def counted(*args, **kwargs):
        calls["evaluate"] += 1
        return evaluate(*args, **kwargs)

    monkeypatch.setattr(model, "evaluate", counted)
    solve = dynamic._solve
    monkeypatch.setattr(dynamic, "_solve", lambda K, r: np.full_like(solve(K, r), 0.6 * radius))
    q = np.zeros(model.T.shape[1])
    mass = dynamic.mass_matrix(model)
    base, target = LoadLevel.uniform(0.0), LoadLevel.uniform(1e4)
    r0 = model.evaluate(model.T @ q, model.initial_state(), base, target, 0.0).residual
    calls["evaluate"] = 0
    out = dynamic._step(model, mass, 0 * mass, q, q, q, r0, model.initial_state(), base, target, 1.0, 1e-5,
                        -0.1, 0.3025, 0.6)
    assert out is None and calls["evaluate"] == 1
    # A correction within half the radius is iterated on as before.
    monkeypatch.setattr(dynamic, "_solve", solve)
    out = dynamic._step(model, mass, 0 * mass, q, q, q, r0, model.initial_state(), base, target, 1.0, 1e-5,
                        -0.1, 0.3025, 0.6)
    assert out is not None
