"""Path following through a limit point: the arc-length method finds the peak that
fine load stepping reaches and follows the descending branch after it."""
import numpy as np
import pytest

from cavein.structural.config import Joints, Layout, RingConfig, Soil, Solver
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.results import convergence
from cavein.structural.static import follow_path, newton

SHAPE = np.array([1.0, 0.8, 0.5, 0.4, 0.5, 0.8, 1.0, 0.8, 0.5, 0.4, 0.5, 0.8])


def test_limit_point_of_a_four_joint_ring():
    # four crushable joints, no soil: under hoop compression an ovalising load
    # soon finds a limit point (joint crushing together with the follower load)
    cfg = RingConfig(layout=Layout((90.0,) * 4, 0.0), soil=Soil(springs=False), solver=Solver(elements=48),
                     joints=Joints(contact_height=0.002, compression_springs=4))
    model = RingModel(cfg)
    base, target = LoadLevel.uniform(20e3), LoadLevel(40e3 * SHAPE)
    pre = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(), LoadLevel.uniform(0.0), base)
    path_log = []
    path = follow_path(model, pre.u, pre.state, base, target,
                       on_step=lambda u, ev, lam: path_log.append((lam, convergence(model.mesh, u))) and False)
    assert path.limit_point and not path.completed
    # the same peak by load stepping with ever smaller steps
    u, state, lam, step = pre.u, pre.state, 0.0, 1e-3
    while step > 1e-5:
        out = newton(model, u, state, base, target, lam + step, max_iter=12)
        if out is None:
            step /= 2
            continue
        u, ev = out
        state, lam = ev.state, lam + step
    print(f"arc-length peak {path.lam_max:.5f}, fine load stepping {lam:.5f}")
    assert path.lam_max == pytest.approx(lam, rel=0.03)
    # after the peak: the load drops while the convergence keeps growing
    lams, convs = np.array(path_log).T
    peak = int(np.argmax(lams))
    assert peak < len(lams) - 2
    assert np.all(np.diff(lams[peak:]) < 0) and np.all(np.diff(convs[peak:]) > 0)
