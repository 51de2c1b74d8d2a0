"""Elastic ring, rigid joints, no soil: against the thin-ring closed forms."""
import numpy as np
import pytest

from cavein.structural.config import Geometry, Joints, Layout, Lining, RingConfig, Soil, Solver
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.results import convergence, nodal_forces
from cavein.structural.static import follow_path


def thin_ring(elements, thickness=0.001):
    # a slender ring (R/t about 60) so shear and stretching stay out of the thin-ring formulas
    return RingConfig(geometry=Geometry(thickness=thickness), layout=Layout((60.0,) * 6, 0.0),
                      joints=Joints(model="rigid"), soil=Soil(springs=False),
                      lining=Lining(section="elastic"), solver=Solver(elements=elements, load_steps=1))


def point_loads(elements):
    cfg = thin_ring(elements)
    model = RingModel(cfg)
    g, E = cfg.geometry, cfg.lining.elastic_modulus
    R, EI = g.centre_radius, E * g.width * g.thickness ** 3 / 12
    P = 1e-4 * EI / R ** 2
    f = np.zeros(model.mesh.n_dofs)
    crown, invert = model.node_nearest(0.0), model.node_nearest(180.0)
    f[3 * crown + 1], f[3 * invert + 1] = -P, P
    path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
                       LoadLevel(np.zeros(12), 0 * f), LoadLevel(np.zeros(12), f))
    assert path.completed
    u = path.u
    unit = P * R ** 3 / EI
    right, left = model.node_nearest(90.0), model.node_nearest(270.0)
    moment, _ = nodal_forces(model, path.evaluation)
    return (convergence(model.mesh, u) / unit, (u[3 * right] - u[3 * left]) / unit,
            moment[crown] / (P * R / np.pi))


def test_two_point_loads_match_thin_ring():
    shorten, lengthen, m_load = point_loads(192)
    print(f"loaded diameter {shorten:.5f} (0.1488), other {lengthen:.5f} (0.1366), "
          f"M under load {m_load:.5f} P R / pi")
    assert shorten == pytest.approx(0.1488, rel=0.01)
    assert lengthen == pytest.approx(0.1366, rel=0.01)
    assert m_load == pytest.approx(1.0, rel=0.01)


def test_point_load_mesh_convergence():
    # exact thin-ring values: (pi/4 - 2/pi) and (2/pi - 1/2) of P R^3 / EI
    exact = np.array([np.pi / 4 - 2 / np.pi, 2 / np.pi - 0.5])
    errors = []
    for n in (24, 48, 96, 192):
        s, l, _ = point_loads(n)
        errors.append(np.abs(np.array([s, l]) - exact).max())
    print("max error of the diameter changes by mesh (24, 48, 96, 192 elements):", errors)
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 0.01 * exact.min()


def test_uniform_pressure_gives_hoop_force_and_no_moment():
    cfg = thin_ring(96, thickness=0.007)
    model = RingModel(cfg)
    q = 20e3
    path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
                       LoadLevel.uniform(0.0), LoadLevel.uniform(q))
    g = cfg.geometry
    hoop = q * g.outer_radius * g.width
    resp = path.evaluation.beam.response
    print(f"hoop force {-resp.axial.mean():.6g} N vs q R = {hoop:.6g} N; max |M| {np.abs(resp.moment).max():.3g} N m")
    assert -resp.axial == pytest.approx(np.full_like(resp.axial, hoop), rel=1e-3)
    assert np.abs(resp.moment).max() < 1e-6 * hoop * g.centre_radius
