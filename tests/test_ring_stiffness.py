"""The ring's elastic stiffness under the synthetic table's moment 1, against an independent
model and closed forms (issue 17, point 6: why moment 1 is several times the paper's 1.14 mm).

The independent model is the plane frame of ``examples/ring/independent_frame.py`` (numpy
only, no code shared with ``structural``); it is first checked against the thin-ring closed
form itself.
"""
import dataclasses
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from cavein.structural.config import Joints, Lining, RingConfig, Soil
from cavein.structural.loads import LoadTable
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.sequence import analyse
from cavein.structural.static import follow_path
from cavein.structural.tomlconfig import read_config

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "ring"
_spec = importlib.util.spec_from_file_location("independent_frame", EXAMPLES / "independent_frame.py")
independent = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(independent)
Frame, SECTORS = independent.Frame, independent.SECTORS


def paper_config(**changes):
    cfg = read_config(EXAMPLES / "paper_collapse.toml")
    for section, values in changes.items():
        cfg = dataclasses.replace(cfg, **{section: dataclasses.replace(getattr(cfg, section), **values)})
    return cfg


def moment_one():
    return LoadTable.read_csv(EXAMPLES / "paper_like_loads.csv").states[0]


def test_the_frame_is_the_thin_ring_closed_form():
    # continuous ring under p2 cos 2a (no soil): delta_D = 2 q2 R^4 / (9 E I), q2 = p2 b R_o / R
    cfg = RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False), lining=Lining(section="elastic"))
    fr = Frame(cfg)
    p2 = 500.0
    f = np.zeros(fr.ndof)
    q = p2 * np.cos(2 * np.radians(fr.ang)) * fr.b * fr.Ro / fr.R * fr.share
    f[0::3], f[1::3] = -q * fr.n[:, 0], -q * fr.n[:, 1]
    u = fr.solve(f, fixed=[3 * fr.node(0.0), 3 * fr.node(180.0), 3 * fr.node(90.0) + 1])
    exact = 2 * p2 * fr.b * fr.Ro / fr.R * fr.R ** 4 / (9 * fr.EI)
    print(f"frame {fr.convergence(u) * 1e6:.3f} um, closed form {exact * 1e6:.3f} um")
    assert fr.convergence(u) == pytest.approx(exact, rel=2e-3)


@pytest.mark.parametrize("joints, water", [("springs", True), ("springs", False), ("rigid", True)])
def test_moment_one_matches_the_independent_frame(joints, water):
    # the paper layout, E_s 1.5 MPa, compression-only bedding; elastic gypsum section
    cfg = paper_config(lining=dict(section="elastic"), joints=dict(model=joints), loading=dict(water=water))
    state = moment_one()
    ring = analyse(cfg, LoadTable((state,))).moments[0].convergence_mm * 1e-3
    fr = Frame(cfg)
    total = state.pressure_pa + (state.water_pa if water else 0.0)
    frame = fr.convergence(fr.solve(fr.load(total), fixed=[3 * fr.node(180.0)]))
    print(f"joints {joints}, water {water}: ring {ring * 5e4:.2f} mm, frame {frame * 5e4:.2f} mm prototype")
    # measured: 6.51/6.29, 4.26/4.17, 4.91/4.78 (ring geometrically nonlinear with follower loads)
    assert ring == pytest.approx(frame, rel=0.05)


def test_uniform_pressure_shortens_the_jointed_ring_as_hoop_strain_plus_joint_closure():
    # mean radial displacement = R N / (E A) + n_joints N / (k_contact b h) / (2 pi), N = p R_o b:
    # 1.03 mm prototype of the vertical diameter at the table's mean 12.23 kPa
    cfg = paper_config(lining=dict(section="elastic"))
    p = 12.23e3
    model = RingModel(cfg)
    path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(),
                       LoadLevel.uniform(0.0), LoadLevel.uniform(p))
    assert path.completed
    g, j = cfg.geometry, cfg.joints
    N = p * g.outer_radius * g.width
    closure = N / (j.contact_stiffness * g.width * j.contact_height)
    exact = g.centre_radius * N / (cfg.lining.elastic_modulus * g.width * g.thickness) \
        + len(cfg.layout.joints_deg) * closure / (2 * np.pi)
    ur = -(path.u[0::3] * model.soil.normal[0] + path.u[1::3] * model.soil.normal[1])
    print(f"mean radial shortening {ur.mean() * 1e6:.3f} um, closed form {exact * 1e6:.3f} um")
    assert ur.mean() == pytest.approx(exact, rel=0.01)
