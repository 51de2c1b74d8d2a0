"""The ring's history driven by sampled loads: the load is followed piecewise linearly from
sample to sample, so a single sample's peak on one sector is a hat-shaped pulse whose
impulse the free ring takes as momentum; decimation keeps the peak.

The sampled crown load is 0 except at one sample, p at t_p; between samples it is linear,
so the force is a hat of height F (the load's resultant) over the neighbouring samples
t_a < t_p < t_b, an impulse F (t_b - t_a) / 2. With no bedding nothing else acts on the
ring's vertical translation, and Newmark's trapezoidal rule (alpha = 0) on steps that meet
the samples integrates a piecewise linear force exactly: the momentum after the pulse is
the impulse (tests/test_ring_impulse.py does the same for one ramp).
"""
import numpy as np
import pytest

from cavein.coupling.study.history_loads import decimate
from cavein.structural.config import Joints, Lining, Loading, RingConfig, Soil, Solver
from cavein.structural.dynamic import _reduce, mass_matrix
from cavein.structural.history import run_history
from cavein.structural.model import RingModel

# Rigid joints and an elastic lining: no joint opens and no hinge forms, so the unbedded
# ring is not stopped as a mechanism while the pulse passes.
CONFIG = RingConfig(joints=Joints(model="rigid"), lining=Lining(section="elastic"),
                    loading=Loading(follower=False), soil=Soil(),
                    solver=Solver(elements=96, time_step=2e-5, damping_ratio=0.0, hht_alpha=0.0))
SPACING, SAMPLES, PEAK_AT, P = 1e-4, 21, 7, 20e3


def sampled_pulse():
    times = SPACING * np.arange(SAMPLES)
    pressure = np.zeros((SAMPLES, 12))
    pressure[PEAK_AT, 0] = P
    return times, pressure


def vertical_momentum(times, pressure):
    """Vertical momentum (N s) of the ring at the last sample, and the load's resultant F (N)."""
    model = RingModel(CONFIG)
    velocities = {}
    history = run_history(CONFIG, times, pressure, model=model, bedding=np.zeros_like(pressure),
                          on_sample=lambda k, u, v: velocities.__setitem__(k, v))
    assert history.collapse_time_s is None and len(history.time_s) == len(times)
    M = mass_matrix(model)
    e_y = np.zeros(model.mesh.n_dofs)
    e_y[1::3] = 1.0
    momentum = float(_reduce(model, e_y) @ (M @ _reduce(model, velocities[len(times) - 1])))
    p = np.zeros(12)
    p[0] = P
    force = -float(model.pressure.force(np.zeros(model.mesh.n_dofs), p, follower=False)[1::3].sum())
    return momentum, force


def test_a_single_sampled_peak_gives_the_ring_its_impulse_as_momentum():
    times, pressure = sampled_pulse()
    momentum, force = vertical_momentum(times, pressure)
    impulse = -force * (times[PEAK_AT + 1] - times[PEAK_AT - 1]) / 2
    print(f"momentum {momentum:.6e} N s, impulse {impulse:.6e} N s")
    assert momentum == pytest.approx(impulse, rel=1e-6)


def test_decimation_keeps_the_peak_and_the_ring_follows_the_kept_samples():
    times, pressure = sampled_pulse()
    # One interval of 21 samples; every 4th counted back from the last: 20, 16, 12, 8, 4, 0,
    # and the crown's peak at 7, which is not one of them.
    kept = decimate(np.ones(SAMPLES, dtype=int), pressure, 4)
    assert kept.tolist() == [0, 4, 7, 8, 12, 16, 20]
    assert pressure[kept].max() == P
    momentum, force = vertical_momentum(times[kept], pressure[kept])
    # The pulse now spans the kept neighbours, samples 4 and 8: a wider hat, more impulse.
    impulse = -force * (times[8] - times[4]) / 2
    assert momentum == pytest.approx(impulse, rel=1e-6)


def test_decimation_keeps_each_intervals_peak_of_every_sector():
    rng = np.random.default_rng(17)
    interval = np.repeat(np.arange(1, 6), 50)
    pressure = rng.uniform(0.0, 1.0, (250, 12))
    pressure[:, 5] = 0.0              # a sector without contacts: nothing to keep for it
    kept = decimate(interval, pressure, 10)
    for k in range(1, 6):
        mine = interval == k
        ours = np.isin(np.flatnonzero(mine), kept)
        np.testing.assert_array_equal(pressure[mine][ours].max(axis=0), pressure[mine].max(axis=0))
        # Every 10th counted back from the interval's last (5 of 50), and at most 11 peaks.
        assert 5 <= ours.sum() <= 5 + 11 and ours[-1]
