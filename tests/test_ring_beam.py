"""The geometrically exact beam: rigid motions are strain-free, the tangent is consistent."""
import numpy as np

from cavein.structural.config import Joints, Layout, Lining, RingConfig, Soil, Solver
from cavein.structural.model import LoadLevel, RingModel


def model_of(**kw):
    cfg = RingConfig(solver=Solver(elements=36), layout=Layout((60.0,) * 6, 0.0), **kw)
    return RingModel(cfg)


def test_large_rigid_rotation_is_strain_free():
    model = model_of(joints=Joints(model="rigid"), lining=Lining(section="elastic"), soil=Soil(springs=False))
    X = model.mesh.node_xy
    u = np.zeros(model.mesh.n_dofs)
    a = 1.2  # rad: far beyond small rotations
    u[0::3] = np.cos(a) * X[0] - np.sin(a) * X[1] - X[0] + 0.01
    u[1::3] = np.sin(a) * X[0] + np.cos(a) * X[1] - X[1] - 0.02
    u[2::3] = a
    k = model.beam.kinematics(u)
    assert np.abs(k["eps"]).max() < 1e-12
    assert np.abs(k["gam"]).max() < 1e-12
    assert np.abs(k["kappa"]).max() < 1e-12


def test_tangent_matches_finite_differences():
    # layered section, spring joints, soil springs and follower pressure all in
    model = model_of()
    rng = np.random.default_rng(0)
    u = np.zeros(model.mesh.n_dofs)
    u[0::3] = 2e-5 * rng.standard_normal(model.mesh.n_nodes)
    u[1::3] = 2e-5 * rng.standard_normal(model.mesh.n_nodes)
    u[2::3] = 1e-3 * rng.standard_normal(model.mesh.n_nodes)
    state = model.initial_state()
    base, target = LoadLevel.uniform(0.0), LoadLevel.uniform(20e3)
    ev = model.evaluate(u, state, base, target, 1.0)
    K = ev.tangent.toarray()
    h = 1e-9
    worst = 0.0
    for col in rng.choice(model.n_free, 25, replace=False):
        dq = np.zeros(model.n_free)
        dq[col] = h
        du = model.T @ dq
        rp = model.evaluate(u + du, state, base, target, 1.0).residual
        rm = model.evaluate(u - du, state, base, target, 1.0).residual
        fd = (rp - rm) / (2 * h)
        worst = max(worst, np.abs(fd - K[:, col]).max() / np.abs(K[:, col]).max())
    print("worst relative tangent error", worst)
    assert worst < 1e-4
