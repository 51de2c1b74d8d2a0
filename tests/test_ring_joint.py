"""The joint spring set against its closed forms: moment-rotation, bolt-limited
opening, crushing into a plastic hinge."""
import numpy as np
import pytest
from scipy.optimize import brentq

from cavein.structural.config import Joints, RingConfig
from cavein.structural.joint import JointSprings
from cavein.structural.mesh import RingMesh


def joint_set(**kw):
    cfg = RingConfig(joints=Joints(**kw))
    return cfg, JointSprings(RingMesh.build(cfg), cfg)


def load_joint(joints, opening, rotation, state=None):
    """Forces of joint 0 for a centre opening and a relative rotation of plate B."""
    u = np.zeros(joints.n_dofs)
    phi = joints.phi[0]
    a, b = joints.pairs[0]
    u[3 * b] = opening * np.cos(phi)
    u[3 * b + 1] = opening * np.sin(phi)
    u[3 * b + 2] = rotation
    ev = joints.evaluate(u, state or joints.initial_state())
    return ev.axial[0], ev.moment[0], ev


def at_axial(joints, axial, rotation):
    """Opening that gives the compressive axial force ``axial`` at ``rotation``."""
    h = 1e-3
    return brentq(lambda d: load_joint(joints, d, rotation)[0] - axial, -h, h, xtol=1e-16)


def test_moment_rotation_matches_winkler_closed_form():
    # many springs: the joint face is a Winkler foundation of modulus kn, height h, width b
    cfg, joints = joint_set(compression_springs=400, bolt_stiffness=0.0, bolt_yield=0.0)
    j, b = cfg.joints, cfg.geometry.width
    h, kn = j.contact_height, j.contact_stiffness
    N = 30.0
    worst = 0.0
    for phi in np.geomspace(1e-5, 5e-3, 14):
        d0 = at_axial(joints, N, phi)
        _, M, _ = load_joint(joints, d0, phi)
        rho = 2 * np.sin(phi / 2)
        full = kn * b * h ** 3 / 12 * rho
        if full <= N * h / 6:  # whole face in contact
            exact = full
        else:  # contact length c: N = kn b rho c^2 / 2, resultant c/3 from the edge
            exact = N * (h / 2 - np.sqrt(2 * N / (kn * b * rho)) / 3)
        worst = max(worst, abs(M / exact - 1))
        print(f"rotation {phi:.2e} rad: M {M:.5e} N m, closed form {exact:.5e}")
    assert worst < 0.01


def test_six_springs_closed_face_is_linear():
    cfg, joints = joint_set(bolt_stiffness=0.0)
    phi = 1e-6
    d0 = at_axial(joints, 50.0, phi)
    _, M, _ = load_joint(joints, d0, phi)
    assert M == pytest.approx(joints.k @ joints.z ** 2 * 2 * np.sin(phi / 2), rel=1e-9)


def test_opening_under_tension_is_held_by_the_bolt_only():
    cfg, joints = joint_set(bolt_stiffness=3e5, bolt_yield=3.6)
    for d in (1e-6, 5e-6, 1e-5, 1e-4):
        axial, _, _ = load_joint(joints, d, 0.0)
        expected = min(3e5 * d, 3.6)
        print(f"opening {d:.0e} m: tension {-axial:.4f} N (bolt: {expected:.4f} N)")
        assert -axial == pytest.approx(expected, rel=1e-9)


def test_crushing_makes_a_plastic_hinge():
    cfg, joints = joint_set(compression_springs=200, bolt_stiffness=0.0, bolt_yield=0.0)
    b, fc, h = cfg.geometry.width, cfg.lining.compressive_strength, cfg.joints.contact_height
    N = 30.0
    phi = 0.05  # large enough that the compressed zone is crushed all through
    d0 = at_axial(joints, N, phi)
    _, M, ev = load_joint(joints, d0, phi)
    # rigid-plastic compression block of depth N / (fc b) at the edge
    plastic = N * (h / 2 - N / (2 * fc * b))
    print(f"crushed joint: M {M:.5e} N m, plastic capacity {plastic:.5e} N m, hinge {ev.hinge[0]}")
    assert ev.hinge[0] and ev.crushed[0]
    assert M == pytest.approx(plastic, rel=0.01)
    # a closed, elastic joint is no hinge
    _, _, ev0 = load_joint(joints, at_axial(joints, N, 1e-6), 1e-6)
    assert not ev0.hinge[0]
